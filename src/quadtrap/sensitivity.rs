//! How the results move with the estimated inputs (wire length, spring rate, boom length,
//! trap height, masses, wire stiffness) and the contact parameters the peak g depends on
//! (stiffness, exponent, damping, friction, interlock, sensor bandwidth): one reference shot
//! per variation, and optionally a short series for its capture rate.

use serde::Serialize;

use super::error::QuadTrapError;
use super::scenario::{QuadTrapScenario, SensitivityStudy};
use super::shot::{ideal_release, run_shot, ShotDraw, ShotOptions};
use super::stats::Proportion;
use crate::campaign;
use crate::monitor::Monitor;

/// One variation's results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensitivityRow {
    pub input: String,
    pub factor: f64,
    /// The varied input's value and unit.
    pub value: f64,
    pub unit: String,
    pub closure_s: Option<f64>,
    pub release_angle_deg: f64,
    pub outcome: String,
    pub first_impact_s: Option<f64>,
    pub first_part: Option<String>,
    pub node_impacts_true_g: f64,
    pub node_impacts_sampled_g: f64,
    pub node_closure_true_g: f64,
    pub node_closure_sampled_g: f64,
    pub payload_landing_true_g: f64,
    /// The half-sides' closing speed into the interlock at the closure's node peak, m/s
    /// (None when the trap did not close).
    pub interlock_closing_m_s: Option<f64>,
    pub capture: Option<Proportion>,
}

/// The study's results: the reference (factor 1) first.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensitivityResults {
    pub rows: Vec<SensitivityRow>,
    pub complete: bool,
}

type Vary = fn(&mut QuadTrapScenario, f64) -> f64;

/// The inputs varied: name, unit, and how a factor applies (returns the new value).
pub fn inputs() -> Vec<(&'static str, &'static str, Vary)> {
    vec![
        ("wire length", "m", |s, f| {
            s.trap.wire_length_m *= f;
            s.trap.wire_length_m
        }),
        ("spring rate", "N/m", |s, f| {
            s.trap.spring_rate_n_m *= f;
            s.trap.spring_rate_n_m
        }),
        ("boom length", "m", |s, f| {
            s.payload.boom_length_m *= f;
            s.payload.boom_mass_kg *= f;
            s.payload.boom_length_m
        }),
        ("trap height", "m", |s, f| {
            s.launch.trap_height_m *= f;
            s.launch.trap_height_m
        }),
        ("apex above plates", "m", |s, f| {
            s.launch.apex_above_plates_m *= f;
            s.launch.apex_above_plates_m
        }),
        ("bar mass", "kg", |s, f| {
            s.trap.bar_mass_kg *= f;
            s.trap.bar_mass_kg
        }),
        ("block mass", "kg", |s, f| {
            s.trap.block_mass_kg *= f;
            s.trap.block_mass_kg
        }),
        ("wire stiffness", "N/m", |s, f| {
            s.trap.wire_stiffness_n_m *= f;
            s.trap.wire_stiffness_n_m
        }),
        ("contact stiffness", "N/m^e", |s, f| {
            s.contact.payload = s.contact.payload.with_stiffness_scaled(f);
            s.contact.payload.stiffness_and_exponent().0
        }),
        ("contact exponent (k re-based at 3 mm)", "", |s, f| {
            let (_, e) = s.contact.payload.stiffness_and_exponent();
            s.contact.payload = s.contact.payload.with_exponent(e * f, 0.003);
            e * f
        }),
        ("contact damping", "", |s, f| {
            s.contact.payload = s.contact.payload.with_damping_scaled(f);
            f
        }),
        ("friction coefficient", "", |s, f| {
            s.contact.friction.static_coefficient *= f;
            s.contact.friction.dynamic_coefficient *= f;
            s.contact.friction.dynamic_coefficient
        }),
        ("interlock stiffness", "N/m^e", |s, f| {
            s.contact.interlock = s.contact.interlock.with_stiffness_scaled(f);
            s.contact.interlock.stiffness_and_exponent().0
        }),
        ("sensor bandwidth", "Hz", |s, f| {
            s.sensors.bandwidth_hz *= f;
            s.sensors.bandwidth_hz
        }),
    ]
}

/// The estimates the report leaves open whose range is known, at fixed factors beside the
/// study's grid (issue 16 item 7): the interlock's damping, which carries most of the
/// interlock's peak force at impact (1500 N s/m estimated; 150, 500 and 4500 N s/m, i.e.
/// ×0.1, ×1/3 and ×3), and the wire length, on which the closing speed hangs (1 m estimated;
/// 2 and 3 m).
pub fn estimate_ranges() -> Vec<(&'static str, &'static str, Vec<f64>, Vary)> {
    vec![
        (
            "interlock damping",
            "N s/m",
            vec![0.1, 1.0 / 3.0, 3.0],
            |s, f| {
                s.contact.interlock = s.contact.interlock.with_damping_scaled(f);
                match s.contact.interlock {
                    super::contact::ContactLaw::AdamsImpact {
                        max_damping_n_s_m, ..
                    } => max_damping_n_s_m,
                    super::contact::ContactLaw::HuntCrossley { damping_s_m, .. } => damping_s_m,
                }
            },
        ),
        (
            "wire length (estimate range)",
            "m",
            vec![2.0, 3.0],
            |s, f| {
                s.trap.wire_length_m *= f;
                s.trap.wire_length_m
            },
        ),
    ]
}

/// Run the study.
pub fn run(
    s: &QuadTrapScenario,
    k: &SensitivityStudy,
    monitor: &dyn Monitor,
) -> SensitivityResults {
    let ins = inputs();
    let mut cases: Vec<(String, String, f64, Option<Vary>)> =
        vec![("reference".into(), String::new(), 1.0, None)];
    for (name, unit, f) in &ins {
        for fac in &k.factors {
            cases.push((name.to_string(), unit.to_string(), *fac, Some(*f)));
        }
    }
    for (name, unit, facs, f) in estimate_ranges() {
        for fac in facs {
            cases.push((name.to_string(), unit.to_string(), fac, Some(f)));
        }
    }
    // Never sharded: no campaign hash.
    let hash = campaign::UNSHARDED;
    let c = campaign::run(
        hash,
        k.seed,
        cases.len(),
        0..cases.len(),
        monitor,
        &|_| {},
        |i, _| {
            let (name, unit, fac, vary) = &cases[i];
            let mut sc = s.clone();
            let value = match vary {
                Some(v) => v(&mut sc, *fac),
                None => 1.0,
            };
            let mut chk = crate::validate::Checker::new();
            crate::validate::Validate::validate(&sc, &mut chk);
            if !chk.is_ok() {
                return Err(QuadTrapError::InvalidCase {
                    case: format!("{name} x {fac}"),
                    violations: chk.violations,
                });
            }
            let (ideal, closure) = ideal_release(&sc).map_err(|source| QuadTrapError::Closure {
                case: format!("{name} x {fac}"),
                source,
            })?;
            let opts = ShotOptions {
                keep_record: false,
                noiseless: true,
                ideal_release_s: Some(ideal),
                ..Default::default()
            };
            let draw = ShotDraw::from_errors(&sc, &k.shot);
            let r = run_shot(&sc, &draw, &opts, &crate::monitor::NoMonitor, &mut |_| {});
            let capture = if k.shots > 0 {
                let mut n_ok = 0;
                let mut n = 0;
                for j in 0..k.shots {
                    let mut rng = crate::rng::Rng::for_sample(k.seed, j as u64);
                    let d = ShotDraw::draw(&sc, &mut rng);
                    let rr = run_shot(&sc, &d, &opts, &crate::monitor::NoMonitor, &mut |_| {});
                    if rr.failure.is_none() {
                        n += 1;
                        if rr.captured() {
                            n_ok += 1;
                        }
                    }
                }
                Some(Proportion::new(n_ok, n, 0.95))
            } else {
                None
            };
            let p = super::model::Params::from_scenario(&sc);
            Ok(SensitivityRow {
                input: name.clone(),
                factor: *fac,
                value,
                unit: unit.clone(),
                closure_s: (closure > 0.0).then_some(closure),
                release_angle_deg: (p.a_open * std::f64::consts::SQRT_2 / p.wire_len)
                    .min(1.0)
                    .asin()
                    .to_degrees(),
                outcome: r.outcome.label().into(),
                first_impact_s: r.first_impact().map(|x| x.t_s),
                first_part: r.first_impact().map(|x| x.trap_part.clone()),
                node_impacts_true_g: r.peaks.impacts.node_true_g,
                node_impacts_sampled_g: r.peaks.impacts.node_sampled_g,
                node_closure_true_g: r.peaks.closure.node_true_g,
                node_closure_sampled_g: r.peaks.closure.node_sampled_g,
                payload_landing_true_g: r.peaks.landing.payload_true_g,
                interlock_closing_m_s: r
                    .peaks
                    .closure
                    .cause
                    .as_ref()
                    .map(|c| c.sample.interlock_rate_m_s),
                capture,
            })
        },
    );
    let complete = c.complete;
    let rows = c
        .samples
        .into_iter()
        .map(|smp| match smp.outcome {
            Ok(r) => r,
            Err(e) => SensitivityRow {
                input: cases[smp.index].0.clone(),
                factor: cases[smp.index].2,
                value: f64::NAN,
                unit: cases[smp.index].1.clone(),
                closure_s: None,
                release_angle_deg: f64::NAN,
                outcome: e.message,
                first_impact_s: None,
                first_part: None,
                node_impacts_true_g: f64::NAN,
                node_impacts_sampled_g: f64::NAN,
                node_closure_true_g: f64::NAN,
                node_closure_sampled_g: f64::NAN,
                payload_landing_true_g: f64::NAN,
                interlock_closing_m_s: None,
                capture: None,
            },
        })
        .collect();
    SensitivityResults { rows, complete }
}
