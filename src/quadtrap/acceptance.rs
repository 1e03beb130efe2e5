//! The trap's acceptance region: which arrival conditions it captures, mapped by campaign over
//! the few axes that matter (in-plane offset of the boom, arrival speed, trigger timing; the
//! rest at nominal, noise off), refined adaptively near the boundary.
//!
//! Refinement: a base grid of `points` per axis (spacing 2^L on the finest integer lattice);
//! every cell (hypercube of 2^d corners) whose corners disagree is split into 2^d sub-cells by
//! evaluating its new lattice points, level by level, up to `refine_levels` levels or
//! `max_shots` shots. Each level's new points run as one campaign (parallel, bit-identical
//! for any thread count: the shots are deterministic functions of their point). A lookup
//! descends to the smallest evaluated cell containing the point: a cell whose corners agree
//! gives 0 or 1, a boundary cell at the finest level gives the multilinear interpolation of
//! its corners and is flagged, so P(capture) can carry a map-resolution bound.

use std::collections::BTreeMap;

use serde::Serialize;

use super::scenario::{AcceptanceStudy, Axis, AxisRange, QuadTrapScenario, ShotErrors};
use super::shot::{launch, run_shot, ShotDraw, ShotOptions};
use crate::campaign;
use crate::monitor::Monitor;
use std::convert::Infallible;

/// One evaluated point of the map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapPoint {
    /// Position on the finest lattice.
    pub key: Vec<u32>,
    /// Axis values.
    pub x: Vec<f64>,
    pub captured: bool,
    pub outcome: String,
}

/// The map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AcceptanceMap {
    pub axes: Vec<AxisRange>,
    pub refine_levels: u32,
    /// Points on the finest lattice per axis.
    pub lattice: Vec<u32>,
    /// Every evaluated point, in lattice order.
    pub points: Vec<MapPoint>,
    /// Shots per level (level 0 = the base grid).
    pub shots_per_level: Vec<usize>,
    /// Boundary cells left at the finest level reached.
    pub boundary_cells: usize,
    /// The shot budget stopped the refinement early.
    pub truncated: bool,
    pub complete: bool,
    /// Captured fraction of the base grid.
    pub base_capture_fraction: f64,
}

/// The outcome of a lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lookup {
    /// Capture probability estimate (0, 1, or the multilinear value in a boundary cell).
    pub p: f64,
    /// The point lies in an unresolved boundary cell.
    pub mixed: bool,
    /// The point lies outside the map.
    pub outside: bool,
}

/// The shot setup of a map point: launch errors at nominal except the mapped ones, and the
/// release time relative to the ideal one for that arrival speed.
pub fn shot_for(
    s: &QuadTrapScenario,
    axes: &[AxisRange],
    x: &[f64],
) -> (QuadTrapScenario, ShotErrors, f64) {
    let mut sc = s.clone();
    let mut e = ShotErrors {
        offset_x_m: Some(0.0),
        offset_y_m: Some(0.0),
        velocity_x_m_s: Some(0.0),
        velocity_y_m_s: Some(0.0),
        speed_error_m_s: Some(0.0),
        tilt_x_deg: Some(0.0),
        tilt_y_deg: Some(0.0),
        tilt_rate_x_deg_s: Some(0.0),
        tilt_rate_y_deg_s: Some(0.0),
        timing_s: Some(0.0),
        trigger_error_s: Some(0.0),
        seed: 0,
    };
    let mut timing = 0.0;
    for (a, v) in axes.iter().zip(x) {
        match a.axis {
            Axis::OffsetX => e.offset_x_m = Some(*v),
            Axis::OffsetY => e.offset_y_m = Some(*v),
            Axis::ArrivalSpeed => sc.launch.apex_above_plates_m = v * v / (2.0 * s.gravity_m_s2),
            Axis::TriggerTiming => timing = *v,
        }
    }
    // The mean launch timing error is part of the nominal launch.
    sc.launch.timing_s = super::scenario::Dist::Fixed(0.0);
    (sc, e, timing)
}

fn value(a: &AxisRange, k: u32, lattice: u32) -> f64 {
    a.lo + (a.hi - a.lo) * k as f64 / (lattice - 1) as f64
}

/// Build the map.
pub fn build(
    s: &QuadTrapScenario,
    study: &AcceptanceStudy,
    monitor: &dyn Monitor,
) -> Result<AcceptanceMap, super::closure::ClosureError> {
    let d = study.axes.len();
    let levels = study.refine_levels;
    let step0 = 1u32 << levels;
    let lattice: Vec<u32> = study
        .axes
        .iter()
        .map(|a| (a.points as u32 - 1) * step0 + 1)
        .collect();
    // The closure time does not depend on the launch: simulate it once.
    let closure = super::closure::simulate(s)?.t_closed_s;
    let mut evaluated: BTreeMap<Vec<u32>, (bool, String)> = BTreeMap::new();
    let mut shots_per_level = Vec::new();
    let mut truncated = false;
    let mut complete = true;
    // Level 0: the base grid.
    let mut todo: Vec<Vec<u32>> = Vec::new();
    let counts: Vec<u32> = study.axes.iter().map(|a| a.points as u32).collect();
    for_each_index(&counts, &mut |idx| {
        todo.push(idx.iter().map(|i| i * step0).collect());
    });
    // Cells to examine at the current level: origins with their size.
    let mut cells: Vec<Vec<u32>> = Vec::new();
    let cell_counts: Vec<u32> = counts.iter().map(|c| c - 1).collect();
    for_each_index(&cell_counts, &mut |idx| {
        cells.push(idx.iter().map(|i| i * step0).collect());
    });
    // Never sharded: no campaign hash.
    let hash = campaign::UNSHARDED;
    let mut level = 0u32;
    loop {
        // Evaluate `todo`.
        todo.sort();
        todo.dedup();
        todo.retain(|k| !evaluated.contains_key(k));
        let budget = study.max_shots.saturating_sub(evaluated.len());
        if todo.len() > budget {
            todo.truncate(budget);
            truncated = true;
        }
        let keys = todo.clone();
        let axes = study.axes.clone();
        let lat = lattice.clone();
        let m = crate::monitor::Labelled {
            inner: monitor,
            label: "acceptance map",
        };
        let c = campaign::run(hash, 0, keys.len(), 0..keys.len(), &m, &|_| {}, |i, _| {
            let x: Vec<f64> = keys[i]
                .iter()
                .zip(&axes)
                .zip(&lat)
                .map(|((k, a), l)| value(a, *k, *l))
                .collect();
            let (sc, e, timing) = shot_for(s, &axes, &x);
            let t_rel = launch(&sc).t_apex_s - closure + timing;
            let tu = super::scaling::TrapScale::of(&sc).time;
            let opts = ShotOptions {
                keep_record: false,
                noiseless: true,
                release_at_s: Some(t_rel),
                // 3 closures + 3 T, at least 6 T (T the trap's time unit, 1 s for the
                // prototype in the lab): the outcome is read from the state at the end.
                t_end_s: Some(
                    (t_rel + (3.0 * closure + 3.0 * tu).max(6.0 * tu)).min(sc.sensors.record_s()),
                ),
                ..Default::default()
            };
            let draw = ShotDraw::from_errors(&sc, &e);
            let r = run_shot(&sc, &draw, &opts, &crate::monitor::NoMonitor, &mut |_| {});
            Ok::<_, Infallible>((r.captured(), r.outcome.label().to_string()))
        });
        if !c.complete {
            complete = false;
        }
        shots_per_level.push(c.samples.len());
        for smp in c.samples {
            if let Ok(v) = smp.outcome {
                evaluated.insert(keys[smp.index].clone(), v);
            }
        }
        if !complete || truncated || level >= levels {
            break;
        }
        // Split the disagreeing cells of this level.
        let size = step0 >> level;
        let half = size / 2;
        let mut next_cells = Vec::new();
        let mut next_todo = Vec::new();
        for origin in &cells {
            if corners_agree(&evaluated, origin, size, d) != Some(true) {
                // Sub-cells and their lattice points.
                for_each_index(&vec![2; d], &mut |idx| {
                    next_cells.push(origin.iter().zip(idx).map(|(o, i)| o + i * half).collect());
                });
                for_each_index(&vec![3; d], &mut |idx| {
                    next_todo.push(origin.iter().zip(idx).map(|(o, i)| o + i * half).collect());
                });
            }
        }
        if next_cells.is_empty() {
            break;
        }
        cells = next_cells;
        todo = next_todo;
        level += 1;
        if monitor.is_cancelled() {
            complete = false;
            break;
        }
    }
    let size = step0 >> level.min(levels);
    let boundary_cells = cells
        .iter()
        .filter(|o| corners_agree(&evaluated, o, size, d) == Some(false))
        .count();
    let base_n = counts.iter().product::<u32>() as usize;
    let base_captured = evaluated
        .iter()
        .filter(|(k, v)| k.iter().all(|x| x % step0 == 0) && v.0)
        .count();
    Ok(AcceptanceMap {
        axes: study.axes.clone(),
        refine_levels: levels,
        lattice: lattice.clone(),
        points: evaluated
            .into_iter()
            .map(|(key, (captured, outcome))| MapPoint {
                x: key
                    .iter()
                    .zip(&study.axes)
                    .zip(&lattice)
                    .map(|((k, a), l)| value(a, *k, *l))
                    .collect(),
                key,
                captured,
                outcome,
            })
            .collect(),
        shots_per_level,
        boundary_cells,
        truncated,
        complete,
        base_capture_fraction: base_captured as f64 / base_n.max(1) as f64,
    })
}

/// Some(true) if all 2^d corners of the cell are evaluated and equal, Some(false) if they are
/// evaluated and differ, None if some corner is missing.
fn corners_agree(
    ev: &BTreeMap<Vec<u32>, (bool, String)>,
    origin: &[u32],
    size: u32,
    d: usize,
) -> Option<bool> {
    let mut first: Option<bool> = None;
    let mut agree = true;
    let mut missing = false;
    for_each_index(&vec![2; d], &mut |idx| {
        let k: Vec<u32> = origin.iter().zip(idx).map(|(o, i)| o + i * size).collect();
        match ev.get(&k) {
            Some((c, _)) => match first {
                None => first = Some(*c),
                Some(f) if f != *c => agree = false,
                _ => {}
            },
            None => missing = true,
        }
    });
    if missing {
        None
    } else {
        Some(agree)
    }
}

/// Call `f` with every index vector in the box `0..counts[i]` (last axis fastest).
pub fn for_each_index(counts: &[u32], f: &mut dyn FnMut(&[u32])) {
    let d = counts.len();
    if d == 0 || counts.contains(&0) {
        return;
    }
    let mut idx = vec![0u32; d];
    loop {
        f(&idx);
        let mut k = d;
        loop {
            if k == 0 {
                return;
            }
            k -= 1;
            idx[k] += 1;
            if idx[k] < counts[k] {
                break;
            }
            idx[k] = 0;
        }
    }
}

impl AcceptanceMap {
    fn index(&self) -> BTreeMap<Vec<u32>, bool> {
        self.points
            .iter()
            .map(|p| (p.key.clone(), p.captured))
            .collect()
    }

    /// Capture probability at `x` (axis values in the map's axis order).
    pub fn lookup(&self, x: &[f64]) -> Lookup {
        self.lookup_in(&self.index(), x)
    }

    /// [`Self::lookup`] with a prebuilt index (for many lookups).
    pub fn lookup_in(&self, ev: &BTreeMap<Vec<u32>, bool>, x: &[f64]) -> Lookup {
        let d = self.axes.len();
        // Fractional lattice coordinates.
        let mut u = Vec::with_capacity(d);
        for ((a, l), v) in self.axes.iter().zip(&self.lattice).zip(x) {
            let f = (v - a.lo) / (a.hi - a.lo) * (*l - 1) as f64;
            if !(f >= 0.0 && f <= (*l - 1) as f64) {
                return Lookup {
                    p: 0.0,
                    mixed: false,
                    outside: true,
                };
            }
            u.push(f);
        }
        let mut size = 1u32 << self.refine_levels;
        loop {
            let origin: Vec<u32> = u
                .iter()
                .zip(&self.lattice)
                .map(|(f, l)| {
                    ((f / size as f64).floor() as u32 * size).min(l - 1 - size.min(l - 1))
                })
                .collect();
            let mut vals = Vec::with_capacity(1 << d);
            let mut all = true;
            for_each_index(&vec![2; d], &mut |idx| {
                let k: Vec<u32> = origin.iter().zip(idx).map(|(o, i)| o + i * size).collect();
                match ev.get(&k) {
                    Some(c) => vals.push(if *c { 1.0 } else { 0.0 }),
                    None => all = false,
                }
            });
            if !all {
                return Lookup {
                    p: 0.0,
                    mixed: true,
                    outside: false,
                };
            }
            let agree = vals.iter().all(|v| *v == vals[0]);
            let refined = size > 1 && {
                // Refined if the cell's centre lattice point was evaluated.
                let centre: Vec<u32> = origin.iter().map(|o| o + size / 2).collect();
                ev.contains_key(&centre)
            };
            if agree && !refined {
                return Lookup {
                    p: vals[0],
                    mixed: false,
                    outside: false,
                };
            }
            if !refined {
                // Boundary cell at the finest level reached: multilinear interpolation.
                let t: Vec<f64> = u
                    .iter()
                    .zip(&origin)
                    .map(|(f, o)| ((f - *o as f64) / size as f64).clamp(0.0, 1.0))
                    .collect();
                let mut p = 0.0;
                let mut k = 0;
                for_each_index(&vec![2; d], &mut |idx| {
                    let w: f64 = idx
                        .iter()
                        .zip(&t)
                        .map(|(i, ti)| if *i == 1 { *ti } else { 1.0 - ti })
                        .product();
                    p += w * vals[k];
                    k += 1;
                });
                return Lookup {
                    p,
                    mixed: true,
                    outside: false,
                };
            }
            size /= 2;
        }
    }

    /// The evaluated points as an index for [`Self::lookup_in`].
    pub fn evaluated(&self) -> BTreeMap<Vec<u32>, bool> {
        self.index()
    }
}
