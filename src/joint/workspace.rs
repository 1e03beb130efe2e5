//! The workspace map: over tilt 0-179° × azimuth 0-359° × plunge levels, whether each pose
//! is reachable (knee-out inverse kinematics within the actuator limits) and how far it is
//! from each singularity (dexterity, leg, midplane, constraint measures).
//!
//! The figure of merit is the singularity-free cone: the largest tilt T such that at every
//! azimuth every tilt up to T is reachable with all four measures at or above the margin.
//! "Greater than hemispherical, singularity-free" (report A 4.7.1) means T > 90° at some
//! plunge. Work is split by (plunge, azimuth) column over rayon and collected in index
//! order, so the result is the same on any thread count.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::kinematics::{self, Geometry, Measures, Pose};
use super::scenario::WorkspaceSpec;
use crate::check::CheckLine;
use crate::monitor::Monitor;

/// One plunge level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Level {
    pub plunge: f64,
    /// Largest tilt reachable without a gap at every azimuth (deg; grid resolution).
    pub reachable_cone_deg: f64,
    /// Largest tilt reachable and singularity-free (every measure ≥ margin) without a gap at
    /// every azimuth (deg).
    pub free_cone_deg: f64,
    /// The measure that ends the free cone at its worst azimuth ("reach", "dexterity",
    /// "leg", "midplane", "constraint"; "none" when the grid's last tilt is still free).
    pub limited_by: String,
    /// Azimuth (deg) where the free cone is smallest.
    pub limiting_azimuth_deg: f64,
    /// Solid-angle fraction of the sphere of pointings that is reachable.
    pub reachable_sphere_fraction: f64,
    /// Smallest of each measure over the hemisphere (tilt ≤ 90°), when all of it is
    /// reachable.
    pub hemisphere_min: Option<Measures>,
    /// Per azimuth of the grid: the free tilt (deg).
    pub free_tilt_by_azimuth_deg: Vec<f64>,
}

/// The map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceResult {
    pub tilt_step_deg: f64,
    pub azimuth_step_deg: f64,
    pub tilts: usize,
    pub azimuths: usize,
    pub margin: f64,
    pub levels: Vec<Level>,
    /// Index of the level with the largest free cone (the first of equals).
    pub best: usize,
    /// Index of the level nearest the nominal plunge.
    pub nominal: usize,
    /// A coarse map at the nominal level: tilts every `map_tilt_step_deg`, azimuths every
    /// `map_azimuth_step_deg`; each cell the smallest measure, None when out of reach.
    pub map_tilt_step_deg: f64,
    pub map_azimuth_step_deg: f64,
    pub map_min_measure: Vec<Vec<Option<f64>>>,
    /// Same cells: the dexterity alone.
    pub map_dexterity: Vec<Vec<Option<f64>>>,
    /// The free cone refined off the grid (tilt and azimuth searched to
    /// [`CONE_TOL_DEG`]): at the nominal plunge, and at the best plunge of a 1-D search over
    /// the plunge range (None when cancelled).
    pub nominal_cone: Option<FreeCone>,
    pub best_cone: Option<FreeCone>,
    pub cancelled: bool,
}

/// The free cone at one plunge, off the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FreeCone {
    pub plunge: f64,
    /// Largest tilt free at every azimuth (deg, to [`CONE_TOL_DEG`]).
    pub cone_deg: f64,
    /// The azimuth where it is smallest (deg) and what ends it there.
    pub azimuth_deg: f64,
    pub limited_by: String,
}

/// Resolution of the refined free cone (deg of tilt, of azimuth, and the plunge search's
/// relative bracket).
pub const CONE_TOL_DEG: f64 = 1e-3;

/// Evaluate one grid point: None when out of reach.
pub fn point(g: &Geometry, tilt: f64, azimuth: f64, plunge: f64) -> Option<Measures> {
    let pose = Pose::from_angles(tilt, azimuth, plunge)?;
    let theta = kinematics::inverse(g, &pose, None).ok()?;
    Some(kinematics::measures(g, &theta, &pose))
}

fn limiting(m: &Option<Measures>, margin: f64) -> &'static str {
    match m {
        None => "reach",
        Some(m) if m.constraint < margin => "constraint",
        Some(m) if m.leg < margin => "leg",
        Some(m) if m.midplane < margin => "midplane",
        Some(m) if m.dexterity < margin => "dexterity",
        Some(_) => "none",
    }
}

struct Column {
    reach_tilt: f64,
    free_tilt: f64,
    limited_by: &'static str,
    reach_weight: f64,
    total_weight: f64,
    hemisphere_min: Option<Measures>,
    coarse: Vec<Option<Measures>>,
}

fn grid(step: f64, span: f64) -> Vec<f64> {
    let n = ((span / step) - 1e-9).floor() as usize + 1;
    (0..n).map(|k| k as f64 * step).collect()
}

/// The plunge levels of a map: `n` evenly over the design's range (the nominal alone for
/// n = 1), with `nominal` added where it is not among them; and the nominal's index.
pub fn plunge_levels(g: &Geometry, n: usize, nominal: f64) -> (Vec<f64>, usize) {
    let mut plunges: Vec<f64> = (0..n)
        .map(|k| {
            if n == 1 {
                nominal
            } else {
                g.plunge_min + (g.plunge_max - g.plunge_min) * k as f64 / (n - 1) as f64
            }
        })
        .collect();
    if !plunges
        .iter()
        .any(|p| (p - nominal).abs() <= 1e-12 * nominal.abs())
    {
        plunges.push(nominal);
        plunges.sort_by(f64::total_cmp);
    }
    let at = plunges
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - nominal).abs().total_cmp(&(b.1 - nominal).abs()))
        .map_or(0, |(k, _)| k);
    (plunges, at)
}

/// One meridian of the map at one plunge: the tilts from the pole down at azimuth `az`
/// (rad), with the reachable and singularity-free tilts, their solid-angle weights, the
/// measures' minimum over the upper hemisphere, and the points `coarse(k)` keeps for the
/// coarse map.
fn meridian(
    g: &Geometry,
    w: &WorkspaceSpec,
    tilts: &[f64],
    az: f64,
    plunge: f64,
    margin: f64,
    coarse: impl Fn(usize) -> bool,
) -> Column {
    let mut col = Column {
        reach_tilt: -1.0,
        free_tilt: -1.0,
        limited_by: "none",
        reach_weight: 0.0,
        total_weight: 0.0,
        hemisphere_min: None,
        coarse: Vec::new(),
    };
    let mut reach_open = true;
    let mut free_open = true;
    let mut hemi: Option<Measures> = Some(Measures {
        dexterity: f64::INFINITY,
        leg: f64::INFINITY,
        midplane: f64::INFINITY,
        constraint: f64::INFINITY,
    });
    for (k, t) in tilts.iter().enumerate() {
        let m = point(g, t.to_radians(), az, plunge);
        // Solid-angle weight of the cell (sin tilt; the pole cell by its cap).
        let wgt = if k == 0 {
            (1.0 - (0.5 * w.tilt_step_deg).to_radians().cos()) / w.tilt_step_deg.to_radians()
        } else {
            t.to_radians().sin()
        };
        col.total_weight += wgt;
        if m.is_some() {
            col.reach_weight += wgt;
        }
        if reach_open {
            if m.is_some() {
                col.reach_tilt = *t;
            } else {
                reach_open = false;
            }
        }
        if free_open {
            let lim = limiting(&m, margin);
            if lim == "none" {
                col.free_tilt = *t;
            } else {
                free_open = false;
                col.limited_by = lim;
            }
        }
        if *t <= 90.0 + 1e-9 {
            hemi = match (hemi, &m) {
                (Some(h), Some(m)) => Some(Measures {
                    dexterity: h.dexterity.min(m.dexterity),
                    leg: h.leg.min(m.leg),
                    midplane: h.midplane.min(m.midplane),
                    constraint: h.constraint.min(m.constraint),
                }),
                _ => None,
            };
        }
        if coarse(k) {
            col.coarse.push(m);
        }
    }
    // The rest of the sphere beyond tilt 179°: the cap around −ẑ, never reachable.
    col.hemisphere_min = hemi;
    col
}

/// One plunge level of the map from its meridians `c` (one per azimuth of `azs`): the
/// reachable and free cones (the worst azimuth limits), the reachable fraction of the sphere
/// and the hemisphere's minimum measures.
fn level(c: &[Column], plunge: f64, tilts: &[f64], azs: &[f64], w: &WorkspaceSpec) -> Level {
    let (worst, _) = c
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.free_tilt.total_cmp(&y.1.free_tilt))
        .expect("azimuths");
    let reach_cone = c.iter().map(|x| x.reach_tilt).fold(f64::INFINITY, f64::min);
    let hemi = c.iter().try_fold(
        Measures {
            dexterity: f64::INFINITY,
            leg: f64::INFINITY,
            midplane: f64::INFINITY,
            constraint: f64::INFINITY,
        },
        |h, x| {
            x.hemisphere_min.map(|m| Measures {
                dexterity: h.dexterity.min(m.dexterity),
                leg: h.leg.min(m.leg),
                midplane: h.midplane.min(m.midplane),
                constraint: h.constraint.min(m.constraint),
            })
        },
    );
    let reach_w: f64 = c.iter().map(|x| x.reach_weight).sum();
    let total_w: f64 = c.iter().map(|x| x.total_weight).sum();
    // The grid stops at 179°: the missing cap (179°, 180°] holds (1 − cos 1°)/2 ...
    // of the sphere; count it as unreachable by scaling with the covered fraction.
    let covered = (1.0
        - (tilts.last().copied().unwrap_or(0.0) + 0.5 * w.tilt_step_deg)
            .min(180.0)
            .to_radians()
            .cos())
        / 2.0;
    Level {
        plunge,
        reachable_cone_deg: reach_cone.max(-1.0),
        free_cone_deg: c[worst].free_tilt,
        limited_by: c[worst].limited_by.to_string(),
        limiting_azimuth_deg: azs[worst],
        reachable_sphere_fraction: reach_w / total_w * covered,
        hemisphere_min: hemi,
        free_tilt_by_azimuth_deg: c.iter().map(|x| x.free_tilt).collect(),
    }
}

/// Map the workspace.
pub fn map(
    g: &Geometry,
    w: &WorkspaceSpec,
    margin: f64,
    plunge_nominal: f64,
    monitor: &dyn Monitor,
) -> WorkspaceResult {
    let tilts = grid(w.tilt_step_deg, 179.0 + 1e-6);
    let azs = grid(w.azimuth_step_deg, 360.0 - 1e-6);
    let (plunges, nominal) = plunge_levels(g, w.plunge_levels, plunge_nominal);
    let nl = plunges.len();
    let map_ts = (5.0 / w.tilt_step_deg).round().max(1.0) as usize;
    let map_as = (10.0 / w.azimuth_step_deg).round().max(1.0) as usize;
    let jobs: Vec<(usize, usize)> = (0..nl)
        .flat_map(|l| (0..azs.len()).map(move |a| (l, a)))
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let cancelled = std::sync::atomic::AtomicBool::new(false);
    let columns: Vec<Option<Column>> = jobs
        .par_iter()
        .map(|&(l, a)| {
            if cancelled.load(std::sync::atomic::Ordering::Relaxed) || monitor.is_cancelled() {
                cancelled.store(true, std::sync::atomic::Ordering::Relaxed);
                return None;
            }
            let col = meridian(g, w, &tilts, azs[a].to_radians(), plunges[l], margin, |k| {
                l == nominal && k % map_ts == 0 && a % map_as == 0
            });
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if n.is_multiple_of(64) {
                monitor.report(0.05 + 0.6 * n as f64 / jobs.len() as f64, "workspace map");
            }
            Some(col)
        })
        .collect();
    let was_cancelled = columns.iter().any(Option::is_none);
    let mut levels = Vec::new();
    let mut map_min = Vec::new();
    let mut map_dex = Vec::new();
    if !was_cancelled {
        let cols: Vec<Column> = columns.into_iter().flatten().collect();
        for (l, plunge) in plunges.iter().enumerate() {
            let c = &cols[l * azs.len()..(l + 1) * azs.len()];
            levels.push(level(c, *plunge, &tilts, &azs, w));
            if l == nominal {
                let nt = c
                    .iter()
                    .find(|x| !x.coarse.is_empty())
                    .map_or(0, |x| x.coarse.len());
                for k in 0..nt {
                    let row: Vec<&Option<Measures>> = c
                        .iter()
                        .filter(|x| !x.coarse.is_empty())
                        .map(|x| &x.coarse[k])
                        .collect();
                    map_min.push(row.iter().map(|m| m.map(|m| m.min())).collect());
                    map_dex.push(row.iter().map(|m| m.map(|m| m.dexterity)).collect());
                }
            }
        }
    }
    let best = levels
        .iter()
        .enumerate()
        .fold(None::<(usize, f64)>, |b, (k, l)| match b {
            Some((_, v)) if v >= l.free_cone_deg => b,
            _ => Some((k, l.free_cone_deg)),
        })
        .map_or(0, |(k, _)| k);
    WorkspaceResult {
        tilt_step_deg: w.tilt_step_deg,
        azimuth_step_deg: w.azimuth_step_deg,
        tilts: tilts.len(),
        azimuths: azs.len(),
        margin,
        levels,
        best,
        nominal,
        map_tilt_step_deg: map_ts as f64 * w.tilt_step_deg,
        map_azimuth_step_deg: map_as as f64 * w.azimuth_step_deg,
        map_min_measure: map_min,
        map_dexterity: map_dex,
        nominal_cone: (!was_cancelled)
            .then(|| free_cone(g, plunge_nominal, margin, w.azimuth_step_deg)),
        best_cone: (!was_cancelled).then(|| best_plunge(g, margin, w.azimuth_step_deg)),
        cancelled: was_cancelled,
    }
}

/// The free tilt at one azimuth (rad): the first tilt where the pose is out of reach or a
/// measure falls under the margin, walking from the pole in 1° steps, then bisected to
/// [`CONE_TOL_DEG`]; and what ends it ("none" when 179° is still free).
pub fn free_tilt(g: &Geometry, azimuth: f64, plunge: f64, margin: f64) -> (f64, &'static str) {
    let ok = |t: f64| limiting(&point(g, t, azimuth, plunge), margin);
    let step = 1.0_f64.to_radians();
    let mut lo = 0.0;
    let mut t = step;
    while t <= 179.0_f64.to_radians() + 1e-12 {
        let why = ok(t);
        if why != "none" {
            let (mut a, mut b, mut lim) = (lo, t, why);
            while b - a > CONE_TOL_DEG.to_radians() {
                let mid = 0.5 * (a + b);
                match ok(mid) {
                    "none" => a = mid,
                    w => {
                        b = mid;
                        lim = w;
                    }
                }
            }
            return (a, lim);
        }
        lo = t;
        t += step;
    }
    (lo, "none")
}

/// Golden-section search of a unimodal function's minimum on [a, b] to `tol`.
fn golden_min(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc < fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// The free cone at `plunge`, off the grid: the free tilt at every azimuth of an
/// `az_step_deg` grid (rayon, order-independent minimum), then the worst azimuth refined by
/// a golden-section search over the neighbouring grid cells.
pub fn free_cone(g: &Geometry, plunge: f64, margin: f64, az_step_deg: f64) -> FreeCone {
    let azs = grid(az_step_deg, 360.0 - 1e-6);
    let tilts: Vec<(f64, &'static str)> = azs
        .par_iter()
        .map(|a| free_tilt(g, a.to_radians(), plunge, margin))
        .collect();
    let (k, _) = tilts
        .iter()
        .enumerate()
        .min_by(|x, y| x.1 .0.total_cmp(&y.1 .0))
        .expect("azimuths");
    let f = |az: f64| free_tilt(g, az, plunge, margin).0;
    let centre = azs[k].to_radians();
    let step = az_step_deg.to_radians();
    let (az, t) = golden_min(&f, centre - step, centre + step, CONE_TOL_DEG.to_radians());
    let (az, t, lim) = if t < tilts[k].0 {
        (az, t, free_tilt(g, az, plunge, margin).1)
    } else {
        (centre, tilts[k].0, tilts[k].1)
    };
    FreeCone {
        plunge,
        cone_deg: t.to_degrees(),
        azimuth_deg: az.to_degrees().rem_euclid(360.0),
        limited_by: lim.to_string(),
    }
}

/// The plunge with the largest free cone: a scan of 16 plunges over the design's range,
/// then a golden-section search of the bracket around the best of them (the cone is a
/// function of the plunge, not of a grid).
pub fn best_plunge(g: &Geometry, margin: f64, az_step_deg: f64) -> FreeCone {
    let (lo, hi) = (g.plunge_min, g.plunge_max);
    let n = 16;
    let ps: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let cones: Vec<f64> = ps
        .iter()
        .map(|p| free_cone(g, *p, margin, az_step_deg).cone_deg)
        .collect();
    let (k, _) = cones
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.total_cmp(y.1).then(y.0.cmp(&x.0)))
        .expect("plunges");
    let (a, b) = (ps[k.saturating_sub(1)], ps[(k + 1).min(n - 1)]);
    let f = |p: f64| -free_cone(g, p, margin, az_step_deg).cone_deg;
    let (p, v) = golden_min(&f, a, b, 1e-4 * (hi - lo));
    let p = if -v >= cones[k] { p } else { ps[k] };
    free_cone(g, p, margin, az_step_deg)
}

/// The report's claim, checked off the grid: a singularity-free cone greater than a
/// hemisphere (tilt > 90° at every azimuth with every measure ≥ the margin) at the nominal
/// plunge, and at the best plunge of the 1-D search. Measured: the cone's excess over 90°,
/// which must be at least the search's resolution ("greater than").
pub fn claims(w: &WorkspaceResult) -> Vec<CheckLine> {
    let basis = "report A 4.7.1: \"greater-than hemispherical, singularity-free workspace\"";
    let mut out = Vec::new();
    for (what, c) in [
        ("nominal", &w.nominal_cone),
        ("best (1-D search)", &w.best_cone),
    ] {
        let Some(c) = c else { continue };
        out.push(CheckLine::at_least(
            &format!(
                "singularity-free cone beyond a hemisphere, {what} plunge {:.4} (all measures ≥ margin {}): cone {:.3}°, limited by {} at az {:.1}°; excess over 90°",
                c.plunge, w.margin, c.cone_deg, c.limited_by, c.azimuth_deg
            ),
            c.cone_deg - 90.0,
            CONE_TOL_DEG,
            "deg",
            basis,
        ));
    }
    out
}
