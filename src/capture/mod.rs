//! Monte Carlo capture windows (issue 9; report section C, the capture-error-window paper,
//! Tables 1-3, eqs. 12-18, Figs. 1-6, and section A 1.2).
//!
//! Each sample is a run of the tether engine (`crate::tether`): the section C system of
//! Table 2 with the Table 1 parameters dispersed (normal, sigma = 1/3 of the maximum
//! variation, read as percent), started one facility orbit before capture with the CM at
//! perigee (by default in the report's uniform 0.4 % strain; the quasi-static, settled and
//! residual-ring starts and the spin-rate or angular-momentum convention are in `start`),
//! and flown to the end of the closest-approach search. Error sources beyond Table 1 are in
//! `sources`, the ring's definition in `ring`, the Sobol decomposition in `decomposition`.
//! Samples go through the shared campaign runner (`crate::campaign`: per-index streams,
//! index order, failures kept, shards). The three capture definitions (EOP, CAP, ORB) come
//! from one flight per sample, located on the integrator's dense output
//! (`crate::integrate::integrate_dense`).
//!
//! Choices where the report is silent (also in the README and the scenarios):
//! - Table 2's orbit is flown by the facility's centre of mass (ballast, tether and
//!   capture mass), starting at perigee; capture is one orbit later (11,176 s with
//!   mu = 3.986e14), when the CM is back at perigee.
//! - Start spin phase: the engine lays the tether along the local vertical; we turn it by
//!   phi about the CM, phi = -omega t_c first, then corrected by nominal runs until the
//!   nominal tip points straight down from the CM at t_c (its lowest point).
//! - Zero error: the nominal tip at t_c. EOP's and CAP's payload is that fixed point;
//!   ORB's is a point mass on the circular orbit through it (prograde, circular speed).
//! - Search window: t_c +- half a spin period (pi / omega = 226 s), one tip pass.
//! - Tip frame: x along the sample's own chord from ballast to tip at its capture instant,
//!   y = z x x (orbit plane); the error is the vector from the payload to the tip.
//! - Mass moment of inertia: drawn but not felt (point-mass end bodies).

mod bench;
pub mod budget;
pub mod decomposition;
pub mod ellipse;
pub mod ensemble;
pub mod error;
pub mod export;
pub mod export_check;
pub mod flight;
pub mod kinematics;
pub mod ring;
pub mod scenario;
pub mod shard;
pub mod sobol;
pub mod sources;
pub mod start;
pub mod window;

pub use bench::{CaptureBench, CaptureLive};
pub use ellipse::{CovarianceEllipse, ReportEllipse};
pub use error::CaptureError;
pub use flight::{fly, Flight, FlightPlan, Payload, SampleParams};
pub use scenario::{
    AreaMassCoupling, CampaignConfig, CaptureModel, CaptureScenario, CaptureSystem,
    ConvergenceConfig, Dispersions, SearchConfig, MAX_SAMPLES, PARAMETERS,
};
pub use window::{
    study, CaptureResults, Definition, Nominal, SampleOutcome, Table2, TipError, Window,
};
