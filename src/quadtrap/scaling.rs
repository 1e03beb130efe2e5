//! Froude scaling, written once (issue 16 item 5): every dimensional quantity of a quad-trap
//! scenario by its dimensions, and the trap's own length and time units that every hard-coded
//! rule of the shot (quiet-phase times, step caps, event tolerances, margins, clamps) and the
//! integrator's per-component tolerances are measured in.
//!
//! A Froude copy at length ratio λ keeps the acceleration field g and every dimensionless
//! group (g t²/L, restitution, friction coefficients, strains): [L] ×λ, [M] ×λ³, [T] ×λ^½.
//! Derived: velocities ×λ^½, accelerations ×1 (the readings in g are unchanged), forces ×λ³,
//! torques ×λ⁴, inertias ×λ⁵, angular rates and sample rates ×λ^−½, angular momenta ×λ^(9/2),
//! spring and wire rates (N/m) ×λ², linear dampings (N s/m) ×λ^(5/2), moduli and stresses
//! (Pa) ×λ, areas ×λ², a contact law F = k δ^e: k ×λ^(3−e), Hunt-Crossley α (s/m) ×λ^−½.
//!
//! The trap's own units ([`TrapScale`]): length L = bar length / 1 m (the prototype's bars,
//! A 5.7.1) and time T = sqrt(L g₀ / g), so the prototype in the lab is L = T = 1 exactly and
//! every rule reads as it always did there (same bits), while a copy at λ reads every rule
//! ×λ in length and ×λ^½ in time. The shot's integrator works on the state divided by these
//! units component by component (positions /L, velocities /(L/T), angles ×1, angular rates
//! ×T), which is a per-component absolute tolerance: positions atol·L, velocities atol·L/T,
//! angles atol, angular rates atol/T.

use super::contact::{ContactLaw, Friction};
use super::model::{N_STATE, O, PQ, PR, PV, PW, Q, S, SD, V, W};
use super::scenario::{Axis, Dist, QuadTrapScenario, ShotErrors, Study, Trigger};
use crate::integrate::OdeSystem;
use crate::units::STANDARD_GRAVITY_M_S2 as G0;

/// The prototype's bar length, m (A 5.7.1: "four 1 m spreader bars"): the length unit L = 1.
pub const PROTOTYPE_BAR_M: f64 = 1.0;

/// A trap's own length and time units (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrapScale {
    /// L: the trap's length unit in m (bar length / 1 m).
    pub len: f64,
    /// T: the trap's time unit in s, sqrt(L g₀ / g).
    pub time: f64,
}

impl TrapScale {
    /// The units of a trap with bars `bar_len` m long in acceleration `g` m/s².
    pub fn new(bar_len: f64, g: f64) -> Self {
        let len = bar_len / PROTOTYPE_BAR_M;
        Self {
            len,
            time: (len * G0 / g).sqrt(),
        }
    }

    /// The units of a scenario's trap.
    pub fn of(s: &QuadTrapScenario) -> Self {
        Self::new(s.trap.bar_length_m, s.gravity_m_s2)
    }

    /// The velocity unit L/T, m/s.
    pub fn speed(&self) -> f64 {
        self.len / self.time
    }

    /// The integrator's unit of each state component: positions L (frame origin, half-sides
    /// and slides, payload CM), velocities L/T, quaternions 1, angular rates 1/T.
    pub fn state_units(&self) -> [f64; N_STATE] {
        let mut u = [1.0; N_STATE];
        let v = self.speed();
        for x in &mut u[O..O + 3] {
            *x = self.len;
        }
        for x in &mut u[Q..Q + 4] {
            *x = 1.0;
        }
        for x in &mut u[S..S + 6] {
            *x = self.len;
        }
        for x in &mut u[V..V + 3] {
            *x = v;
        }
        for x in &mut u[W..W + 3] {
            *x = 1.0 / self.time;
        }
        for x in &mut u[SD..SD + 6] {
            *x = v;
        }
        for x in &mut u[PR..PR + 3] {
            *x = self.len;
        }
        for x in &mut u[PQ..PQ + 4] {
            *x = 1.0;
        }
        for x in &mut u[PV..PV + 3] {
            *x = v;
        }
        for x in &mut u[PW..PW + 3] {
            *x = 1.0 / self.time;
        }
        u
    }

    /// True for the prototype's units (L = T = 1): the scaled integration is skipped.
    pub fn is_unit(&self) -> bool {
        self.len == 1.0 && self.time == 1.0
    }
}

/// A system integrated in the trap's own units: the integrator sees z = y / u component by
/// component (u = [`TrapScale::state_units`]), so its absolute tolerance is per component
/// (positions atol·L, velocities atol·L/T, angles atol, rates atol/T). With u = 1 (the
/// prototype) z = y and every operation gives the same bits as the unscaled system.
pub(crate) struct Scaled<'a> {
    pub sys: &'a mut dyn OdeSystem,
    pub units: [f64; N_STATE],
    y: [f64; N_STATE],
    dy: [f64; N_STATE],
}

impl<'a> Scaled<'a> {
    pub fn new(sys: &'a mut dyn OdeSystem, units: [f64; N_STATE]) -> Self {
        Self {
            sys,
            units,
            y: [0.0; N_STATE],
            dy: [0.0; N_STATE],
        }
    }
}

/// z = y / u.
pub(crate) fn to_units(y: &[f64], u: &[f64; N_STATE], z: &mut [f64]) {
    for ((z, y), u) in z.iter_mut().zip(y).zip(u) {
        *z = y / u;
    }
}

/// y = z u.
pub(crate) fn from_units(z: &[f64], u: &[f64; N_STATE], y: &mut [f64]) {
    for ((y, z), u) in y.iter_mut().zip(z).zip(u) {
        *y = z * u;
    }
}

impl OdeSystem for Scaled<'_> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&mut self, t: f64, z: &[f64], dz: &mut [f64]) {
        from_units(z, &self.units, &mut self.y);
        self.sys.rhs(t, &self.y, &mut self.dy);
        to_units(&self.dy, &self.units, dz);
    }
    fn bandwidth(&self) -> Option<(usize, usize)> {
        self.sys.bandwidth()
    }
}

/// Why a scenario has no exact Froude copy.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FroudeError {
    /// λ must be a positive finite number.
    #[error("Froude ratio λ = {0} is not a positive finite number: give λ > 0")]
    Ratio(f64),
    /// The IR ranger's voltage curve is a physical sensor's (0.2-1.5 m): it does not scale.
    #[error(
        "the IR ranger trigger has no Froude copy (the GP2Y0A02YK's 0.2-1.5 m curve does not \
         scale): use a FixedDelay or TunedDelay trigger"
    )]
    Ranger,
    /// A study whose inputs are not a trap's (design checks, windows) is not copied.
    #[error(
        "the {0} study has no Froude copy (its inputs are not the trap's): copy a Shot, \
         Series or Acceptance scenario"
    )]
    Study(&'static str),
}

/// Scale factors of one λ, by dimension.
#[derive(Clone, Copy)]
struct F {
    l: f64,
    m: f64,
    t: f64,
}

impl F {
    fn v(self) -> f64 {
        self.l / self.t
    }
    /// Force: M L T⁻².
    fn force(self) -> f64 {
        self.m * self.l / (self.t * self.t)
    }
    /// Spring rate N/m: M T⁻².
    fn rate(self) -> f64 {
        self.m / (self.t * self.t)
    }
    /// Linear damping N s/m: M T⁻¹.
    fn damping(self) -> f64 {
        self.m / self.t
    }
    /// Pressure, modulus: M L⁻¹ T⁻².
    fn pressure(self) -> f64 {
        self.m / (self.l * self.t * self.t)
    }
    /// Angular momentum: M L² T⁻¹.
    fn ang_momentum(self) -> f64 {
        self.m * self.l * self.l / self.t
    }
    fn law(self, c: &ContactLaw) -> ContactLaw {
        match *c {
            ContactLaw::AdamsImpact {
                stiffness_n_m_e,
                exponent,
                max_damping_n_s_m,
                penetration_m,
            } => ContactLaw::AdamsImpact {
                // k = F / δ^e
                stiffness_n_m_e: stiffness_n_m_e * self.force() / self.l.powf(exponent),
                exponent,
                max_damping_n_s_m: max_damping_n_s_m * self.damping(),
                penetration_m: penetration_m * self.l,
            },
            ContactLaw::HuntCrossley {
                stiffness_n_m_e,
                exponent,
                damping_s_m,
            } => ContactLaw::HuntCrossley {
                stiffness_n_m_e: stiffness_n_m_e * self.force() / self.l.powf(exponent),
                exponent,
                // α: s/m
                damping_s_m: damping_s_m / self.v(),
            },
        }
    }
    fn friction(self, f: &Friction) -> Friction {
        Friction {
            static_coefficient: f.static_coefficient,
            dynamic_coefficient: f.dynamic_coefficient,
            stiction_velocity_m_s: f.stiction_velocity_m_s * self.v(),
            transition_velocity_m_s: f.transition_velocity_m_s * self.v(),
        }
    }
}

/// A distribution times a factor (its mean and spread alike).
fn dist(d: &Dist, k: f64) -> Dist {
    match *d {
        Dist::Fixed(x) => Dist::Fixed(x * k),
        Dist::Normal { mean, sd } => Dist::Normal {
            mean: mean * k,
            sd: sd * k,
        },
        Dist::Uniform { lo, hi } => Dist::Uniform {
            lo: lo * k,
            hi: hi * k,
        },
    }
}

fn shot_errors(e: &ShotErrors, f: F) -> ShotErrors {
    let m = |x: Option<f64>, k: f64| x.map(|v| v * k);
    ShotErrors {
        offset_x_m: m(e.offset_x_m, f.l),
        offset_y_m: m(e.offset_y_m, f.l),
        velocity_x_m_s: m(e.velocity_x_m_s, f.v()),
        velocity_y_m_s: m(e.velocity_y_m_s, f.v()),
        speed_error_m_s: m(e.speed_error_m_s, f.v()),
        tilt_x_deg: e.tilt_x_deg,
        tilt_y_deg: e.tilt_y_deg,
        tilt_rate_x_deg_s: m(e.tilt_rate_x_deg_s, 1.0 / f.t),
        tilt_rate_y_deg_s: m(e.tilt_rate_y_deg_s, 1.0 / f.t),
        timing_s: m(e.timing_s, f.t),
        trigger_error_s: m(e.trigger_error_s, f.t),
        seed: e.seed,
    }
}

/// The exact Froude copy of a scenario at length ratio `lambda` (g unchanged): every
/// dimensional field by its dimensions (module docs). Dimensionless fields (exponents,
/// friction coefficients, tilts, the sensor noise in g, rtol and atol, which are in the
/// trap's own units, counts and seeds) are unchanged.
pub fn froude_copy(s: &QuadTrapScenario, lambda: f64) -> Result<QuadTrapScenario, FroudeError> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return Err(FroudeError::Ratio(lambda));
    }
    let f = F {
        l: lambda,
        m: lambda.powi(3),
        t: lambda.sqrt(),
    };
    let mut c = s.clone();
    c.study = match &s.study {
        Study::Shot(e) => Study::Shot(shot_errors(e, f)),
        st @ Study::Series { .. } => st.clone(),
        Study::Acceptance(a) => {
            let mut a = a.clone();
            for ax in &mut a.axes {
                let k = match ax.axis {
                    Axis::OffsetX | Axis::OffsetY => f.l,
                    Axis::ArrivalSpeed => f.v(),
                    Axis::TriggerTiming => f.t,
                };
                ax.lo *= k;
                ax.hi *= k;
            }
            Study::Acceptance(a)
        }
        Study::DesignChecks(_) => return Err(FroudeError::Study("DesignChecks")),
        Study::Capture(_) => return Err(FroudeError::Study("Capture")),
        Study::Sensitivity(_) => return Err(FroudeError::Study("Sensitivity")),
    };
    let t = &mut c.trap;
    for x in [
        &mut t.bar_length_m,
        &mut t.bar_diameter_m,
        &mut t.block_size_m,
        &mut t.open_side_m,
        &mut t.fitting_length_m,
        &mut t.tube_length_m,
        &mut t.tube_diameter_m,
        &mut t.tube_offset_m,
        &mut t.wire_length_m,
        &mut t.spring_slack_side_m,
        &mut t.plate.flank_m,
        &mut t.plate.notch_depth_m,
        &mut t.plate.groove_radius_m,
        &mut t.plate.thickness_m,
        &mut t.plate.level_step_m,
        &mut t.plate.latch_play_m,
    ] {
        *x *= f.l;
    }
    t.bar_mass_kg *= f.m;
    t.block_mass_kg *= f.m;
    t.wire_stiffness_n_m *= f.rate();
    t.spring_rate_n_m *= f.rate();
    t.wire_damping_n_s_m *= f.damping();
    t.slide_damping_n_s_m *= f.damping();
    t.slide_friction_n *= f.force();
    t.solenoid_delay_s *= f.t;
    let p = &mut c.payload;
    for x in [
        &mut p.diameter_m,
        &mut p.height_m,
        &mut p.boom_length_m,
        &mut p.boom_diameter_m,
        &mut p.knob_radius_m,
    ] {
        *x *= f.l;
    }
    p.mass_kg *= f.m;
    p.boom_mass_kg *= f.m;
    p.knob_mass_kg *= f.m;
    p.boom_yield_strength_pa *= f.pressure();
    p.boom_modulus_pa *= f.pressure();
    p.flywheel_angular_momentum_kg_m2_s *= f.ang_momentum();
    p.drag_area_m2 *= f.l * f.l;
    let k = &mut c.contact;
    k.payload = f.law(&s.contact.payload);
    k.stop = f.law(&s.contact.stop);
    k.interlock = f.law(&s.contact.interlock);
    k.friction = f.friction(&s.contact.friction);
    let l = &mut c.launch;
    l.trap_height_m *= f.l;
    l.apex_above_plates_m *= f.l;
    l.stroke_m *= f.l;
    l.valve_delay_s *= f.t;
    l.offset_x_m = dist(&s.launch.offset_x_m, f.l);
    l.offset_y_m = dist(&s.launch.offset_y_m, f.l);
    l.velocity_x_m_s = dist(&s.launch.velocity_x_m_s, f.v());
    l.velocity_y_m_s = dist(&s.launch.velocity_y_m_s, f.v());
    l.speed_error_m_s = dist(&s.launch.speed_error_m_s, f.v());
    l.tilt_rate_x_deg_s = dist(&s.launch.tilt_rate_x_deg_s, 1.0 / f.t);
    l.tilt_rate_y_deg_s = dist(&s.launch.tilt_rate_y_deg_s, 1.0 / f.t);
    l.timing_s = dist(&s.launch.timing_s, f.t);
    c.trigger = match &s.trigger {
        Trigger::FixedDelay { delay_s } => Trigger::FixedDelay {
            delay_s: dist(delay_s, f.t),
        },
        Trigger::TunedDelay { offset_s } => Trigger::TunedDelay {
            offset_s: dist(offset_s, f.t),
        },
        Trigger::Ranger(_) => return Err(FroudeError::Ranger),
    };
    c.sensors.sample_rate_hz /= f.t;
    c.sensors.bandwidth_hz /= f.t;
    c.integrator.dt_min_s *= f.t;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prototype_units_are_exactly_one() {
        let u = TrapScale::new(1.0, G0);
        assert!(u.is_unit());
        assert!(u.state_units().iter().all(|&x| x == 1.0));
        let c = TrapScale::new(20.0, G0);
        assert!((c.time - 20f64.sqrt()).abs() < 1e-15 * c.time);
        assert!((c.speed() - 20f64.sqrt()).abs() < 1e-14);
    }
}
