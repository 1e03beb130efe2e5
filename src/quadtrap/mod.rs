//! Quad-trap workbench engine (issue 10): the prototype capture mechanism of report A 5.7, its
//! lab tests (A 5.1-5.8), the design checks of A 4.1.3-4.1.4 and 4.6, and P(capture) for the
//! MXER design from a capture window (report C).
//!
//! Report: `/work/shared/seed/NASA-CR-2007-215076-MXER-capture-and-dynamics.txt`, section A
//! 4.1 (lines ~1366-1640), 4.5-4.6, 5.1-5.8, section D.
//!
//! Pure engine: a typed [`QuadTrapScenario`] in, typed Serialize [`QuadTrapResults`] out
//! ([`run`]); no terminal, files or recorder; deterministic for any thread count.
//!
//! | module | what |
//! |---|---|
//! | [`scenario`] | the RON scenario, its validation |
//! | [`model`] | reduced-coordinate multibody equations (trap frame + shape + slides; payload) |
//! | [`contact`], [`geometry`] | ADAMS-IMPACT / Hunt-Crossley laws, Coulomb friction; capsules |
//! | [`sensors`], [`ranger`] | the DAQ (filter, sampling, noise); the GP2Y0A02YK ranger + MCU |
//! | [`shot`] | one shot: timeline, integration, events, outcome, peaks |
//! | [`stages`] | the five capture stages found on the traces (A 5.8.3.3.1) |
//! | [`series`] | a test series on the campaign runner, capture rate with intervals |
//! | [`closure`] | pendulum closure with elliptic integrals, symmetric mode, simulated closure |
//! | [`design`] | the report's printed numbers recomputed (A 4.1.3-4.1.4, 4.6) |
//! | [`acceptance`], [`capture`] | the acceptance map; P(capture) from a window |
//! | [`sensitivity`] | results against the estimated inputs and contact parameters |
//! | [`stats`] | Wilson and Clopper-Pearson intervals, summaries |
//!
//! ## Choices (where the report is silent or contradicts itself)
//! - **Model**: our own reduced-coordinate model on nalgebra, not rapier3d-f64 (first-order
//!   integrator, soft 30 Hz contacts, events only to the step, no accelerations, glam types
//!   from 0.32 on; design/dependencies.md): the mechanism's closed loops are satisfied by the
//!   coordinates (frame pose, half-sides a and b, four bar slides), wires are tension-only
//!   springs, contacts are analytic capsule pairs (no parry3d needed).
//! - **Integration**: the shared adaptive RKF45 through flight, closing and impacts (segments
//!   end on every time discontinuity; conservative advancement and a no-tunnelling step cap);
//!   once quiet (1 s after release, 0.5 s after the last contact onset) the cheaper of BDF
//!   and RKF45, measured, takes over. Contact onsets and releases and the interlock are
//!   located by the shared event location on the dense output (the cubic Hermite
//!   interpolant of the gap in the quiet phase).
//! - **Numbering** (Fig. 5.8.3-1 is not in the text): node k in quadrant k, counter-clockwise
//!   from (+x, +y); bar k joins nodes k and k+1. Then the report's case 1 (first impact on bar
//!   3, second on bar 2, A 5.8.3.3.1) is a capture in quadrant 3, as 5.8.3.1 says, not
//!   quadrant 1 as 5.8.3's list says; case 2 is taken in quadrant 4 (5.8.3.2) rather than 3
//!   (5.8.3's list).
//! - **Accelerometers**: triplets at nodes 1 and 3 (5.8.3 and its X, Y, Z figures), not the two
//!   single-axis sensors per block of 5.6; both layouts are available (`SensorLayout`).
//! - **Interlock**: the closed plates latch (5.7.1 "interlock", 5.8.3.3.2 "inelastic"), with a
//!   small play; without a latch the pendulum swings the trap open again.
//! - **Apex**: the knob's apex is set relative to the *closed* plates (they drop as the
//!   corners swing in: 0.22 m for the prototype estimate).
//! - Every other estimate (wire length, wire stiffness, springs, boom, trap height, masses,
//!   plate shape, contact laws, sensor bandwidth and noise, ranger curve) is documented at its
//!   field in [`scenario`] with its basis.

pub mod acceptance;
pub mod bench;
pub mod capture;
pub mod closure;
pub mod contact;
pub mod design;
pub mod error;
pub mod geometry;
pub mod model;
pub mod ranger;
pub mod scaling;
pub mod scenario;
pub mod sensitivity;
pub mod sensors;
pub mod series;
pub mod shot;
pub mod stages;
pub mod stats;

use serde::Serialize;

pub use bench::QuadTrapBench;
pub use scenario::*;
pub use shot::{ShotFrame, ShotResult};

use crate::check::Checks;
use crate::monitor::Monitor;

/// Everything a quad-trap scenario produces. The part for the scenario's study is filled in.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuadTrapResults {
    pub name: String,
    pub description: String,
    /// Launch set-up (geometry, speeds, nominal times).
    pub launch: shot::Launch,
    /// The empty trap's simulated closure and the ideal release it gives, s.
    pub closure_s: Option<f64>,
    pub ideal_release_s: f64,
    pub shot: Option<ShotResult>,
    pub series: Option<series::SeriesResults>,
    pub design: Option<design::DesignReport>,
    pub acceptance: Option<acceptance::AcceptanceMap>,
    pub capture: Option<capture::CaptureResults>,
    pub sensitivity: Option<sensitivity::SensitivityResults>,
    /// Gating checks (the model's own, e.g. closure against the pendulum where exact) and the
    /// report's claims (checked, not gating).
    pub checks: Checks,
    /// Cancelled before the study finished: the parts present are partial.
    pub cancelled: bool,
}

/// Run a validated scenario. `live` receives frames of the shot being shown (single shots,
/// and a series' example shot) for animation.
pub fn run(
    s: &QuadTrapScenario,
    monitor: &dyn Monitor,
    live: &mut dyn FnMut(&ShotFrame),
) -> QuadTrapResults {
    let launch = shot::launch(s);
    let release = shot::ideal_release(s);
    let (ideal, closure) = *release.as_ref().unwrap_or(&(f64::NAN, f64::NAN));
    let mut out = QuadTrapResults {
        name: s.name.clone(),
        description: s.description.clone(),
        launch,
        closure_s: (closure > 0.0).then_some(closure),
        ideal_release_s: ideal,
        shot: None,
        series: None,
        design: None,
        acceptance: None,
        capture: None,
        sensitivity: None,
        checks: Checks::default(),
        cancelled: false,
    };
    if let Err(e) = release {
        // No closure, no ideal release: a failed gating check, and no study.
        out.checks.checks.push(e.failed_check());
        return out;
    }
    match &s.study {
        Study::Shot(e) => {
            let draw = shot::ShotDraw::from_errors(s, e);
            let opts = shot::ShotOptions {
                frame_dt_s: Some(0.01),
                ideal_release_s: Some(ideal),
                ..Default::default()
            };
            let r = shot::run_shot(s, &draw, &opts, monitor, live);
            out.cancelled = r.cancelled;
            out.shot = Some(r);
        }
        Study::Series {
            shots,
            seed,
            convergence_shots,
        } => {
            let r = series::run(s, *shots, *seed, *convergence_shots, monitor, live);
            out.cancelled = !r.campaign.complete;
            out.checks.claims.extend(r.claims.claims.iter().cloned());
            out.series = Some(r);
        }
        Study::DesignChecks(d) => {
            let r = design::run(s, d);
            out.checks.checks.extend(r.checks.checks.iter().cloned());
            out.checks.claims.extend(r.checks.claims.iter().cloned());
            out.checks.figures.extend(r.checks.figures.iter().cloned());
            out.design = Some(r);
        }
        Study::Acceptance(a) => match acceptance::build(s, a, monitor) {
            Ok(m) => {
                out.cancelled = !m.complete;
                out.acceptance = Some(m);
            }
            Err(e) => out.checks.checks.push(e.failed_check()),
        },
        Study::Capture(k) => match capture::run(s, k, monitor) {
            Ok(r) => {
                out.cancelled = !r.map.complete;
                out.capture = Some(r);
            }
            Err(e) => out.checks.checks.push(e.failed_check()),
        },
        Study::Sensitivity(k) => {
            let r = sensitivity::run(s, k, monitor);
            out.cancelled = !r.complete;
            out.sensitivity = Some(r);
        }
    }
    monitor.report(1.0, "done");
    out
}
