//! Tether propagation engine (issue 3): the elastic continuum tether of report section B
//! (eqs. 8-25, BC 1a-c, sections 1.2-1.5), a bead-and-spring cross-check (section 1.3), the
//! rigid-body-relative form (section 1.4), reeling (section 1.2.6), the initial states of
//! section 5.0 / Fig. 3.1-7, the Kepler set-up of Table 3, a decimated run API and the
//! validation matrix of section B Table 2 with the beating study of cases 5b/5c.
//!
//! Report: `/work/shared/seed/NASA-CR-2007-215076-MXER-capture-and-dynamics.txt`, section B
//! (about line 3100 on). Equation numbers below refer to that section.
//!
//! Pure engine: no printing, no files, deterministic. Entry points for adapters:
//! [`run`] (stream [`Sample`]s, get a [`RunSummary`]), [`validate_case`] ([`CaseReport`] of
//! [`CheckLine`]s), [`beating_study`] ([`BeatingVerdict`]), [`cfl_estimate`]
//! ([`CflEstimate`]), [`KeplerOrbit`]. Everything returned is `Serialize`.
//!
//! Modelling choices where the report is silent or wrong (each is repeated at its code):
//! - Young's modulus: none in the report. HMPE (Spectra 2000) 113 GPa, the low end of the
//!   113-124 GPa datasheet range. Cases 5-6 (mass per length only): EA = 8.8e5 N inferred from
//!   the report's own case-5b figures (15 s, 8 m p-p); case 5a's "13 s" is inconsistent with
//!   it (free-free period 1.48 s) and is reported as a failed claim.
//! - mu: the tables' derived entries need mu = 3.9860044e14, not the printed 3.986e14
//!   (`kepler.rs`); scenarios run with the printed value.
//! - Sign of omega: Table 3's -0.013881192 rad/s is prograde in our frame (`+z` orbit normal).
//! - Boundary closures: same-order one-sided stencils were unstable (energy growth, 5-point
//!   blew up in 10 s); we use summation-by-parts operators with the end bodies as SAT rows,
//!   which conserve the discrete energy exactly (`stencil.rs`, `continuum.rs`). The 3-point
//!   boundary row is the 1st-order difference of Fig. 3.1-4; global orders 2 and 3.
//! - Damping sign: N = EA(eps + c eps_dot) (the report prints a minus: anti-damping).
//! - Bending: Euler-Bernoulli -(EI r'')'' instead of eq. 24's eta/kappa factors (O(eps)).
//! - Interior design nodes: bead-spring and staggered only (chi = r' jumps at a point mass,
//!   which the collocated stencils cannot represent; on the staggered grid chi lives on
//!   segments and may jump at a node).
//! - Slack (N >= 0): optional, off by default (the report lets N < 0).
//! - Reeling: constant rates, recoil rho A rate^2 and mass transfer in the end-body rows.
//! - The collocated r-v-chi central differences have an odd-even null space through which
//!   r decouples from chi: a numerical effect (the whole-run swing grows with n) on top of
//!   the report's case-5b "beating", which is physical: the per-cycle swing dips the same
//!   way at every resolution in the bead-spring and staggered schemes ([`beating_study`]);
//!   [`Diagnostics::compatibility_residual`] watches the decoupling. The staggered scheme
//!   ([`Staggered`]) has no such null space; long runs use it (cases 5a and 6; 5b/5c keep
//!   the report's scheme, whose beating is their point; the RMA keeps the report's
//!   "100 nodes, 3-point, 0.1 s" configuration and its rigid-relative cross-check).
//! - Beating verdict: per-cycle envelope in windows of one closed-form longitudinal
//!   period; a dip is a cycle whose swing is below half the run's median swing.
//! - Orbit set-up ([`rendezvous`], [`orbit_setup`]): the tables' omega and payload orbit
//!   imply a tip 90,860 m below the CM, longer than the tether; the rigid tip with the
//!   tables' masses is ~80 km below the CM, so the report's rendezvous is a claim that
//!   fails by ~10 km (shown, not gating).
//! - Run guards ([`TetherScenario::max_steps`], [`MEMORY_LIMIT_BYTES`]): a step cap of
//!   1e7 by default (fixed steps duration/dt; adaptive duration/dt_min), sample interval
//!   at least the step, 4 GiB planned memory: validation errors, not endless runs.
//!
//! Frames and sign conventions (the report is silent or inconsistent, so we fix them here):
//! - ECI, Earth centre at the origin; the initial CM sits on the +x axis at perigee, moving
//!   along +y, so the orbit normal is +z.
//! - Material coordinate s runs from end body 0 (s = 0) to end body 1 (s = L). The tether is
//!   laid along the local radial, pointing *down*: s = 0 is the outer end (the ballast /
//!   facility of the RMA) and s = L the lower end (the capture tip).
//! - Rotation rates are about +z (prograde positive). The report's Table 3 prints
//!   omega = -0.013881192 rad/s; that value is (v_payload - v_perigee)/(r_p - r_payload), i.e.
//!   a rate whose sign says "the lower tip moves slower than the CM". In our frame that motion
//!   is a *prograde* rotation, so the scenario files carry +0.013881192.

mod bead;
mod beating;
mod bench;
#[allow(clippy::disallowed_methods)]
// validation references (closed forms, orders), off the state paths
mod cases;
mod continuum;
mod error;
mod fast;
mod force;
mod init;
mod kepler;
mod orbit;
mod relative;
mod results;
mod rigid;
mod run;
mod scenario;
mod staggered;
mod stencil;
mod system;

pub use crate::check::{CheckLine, Figure, Rule};
pub use crate::closed_form::longitudinal_period;
pub use bead::BeadSpring;
pub use beating::{beating_study, BeatingClass, BeatingRun, BeatingVerdict, Cycle, SwingDip};
pub use bench::TetherBench;
pub use cases::{validate_case, CaseReport};
pub use continuum::{Continuum, TetherParams};
pub use error::TetherError;
pub use fast::{FastRk4, LanesError, LanesRk4, NotFast};
pub use force::{
    point_gravity, point_gravity_difference, Carrier, EnvironmentForce, ForceModel, ForcePoint,
    NoForce, Parts, PointGravity, StateView, Sum, EARTH_RADIUS_M,
};
pub use init::{
    initial_state, steady_rotation_profile, steady_rotation_profile_tidal, InitialLayout,
    SteadyProfile,
};
pub use kepler::{
    circular_speed_and_period, payload_radius_for_rate, KeplerOrbit, MU_EARTH_REPORT,
    MU_EARTH_TABLES,
};
pub use orbit::{
    orbit_setup, rendezvous, OrbitSetup, PrintedOrbitTable, Rendezvous, RigidTetherSpec,
    PRINTED_TABLE,
};
pub use relative::RigidRelative;
pub use results::{base_run, run_scenario, run_tether, validate_into, SeriesRow, TetherResults};
pub use rigid::{rigid_state, RigidTether};
pub use run::{
    cfl_estimate, diagnostics, fast_path, run, run_with_model, uses_fast_path, CflEstimate,
    Diagnostics, OrbitElements, RunSummary, Sample,
};
pub use scenario::{
    DesignNode, EndBody, Environment, InitialShape, InitialState, ModelConfig, OrbitSpec, Reeling,
    Stencil, TetherModel, TetherProperties, TetherScenario, ValidationCase, DEFAULT_MAX_STEPS,
    MAX_STEPS_LIMIT, MEMORY_LIMIT_BYTES,
};
pub use staggered::Staggered;

pub use system::{TensionLocation, TetherSystem};
