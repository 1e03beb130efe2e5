//! The design checks of report A 4.1.3-4.1.4 and 4.6: every number the report prints that
//! follows from inputs it states, recomputed and set beside the printed value, with a flag and
//! the likely cause where they differ (units, a power of ten, a formula misapplied, a
//! contradiction between sections).
//!
//! The printed values are the report's; the recomputation uses only the inputs named on each
//! line (and, for the closure times, this scenario's mechanism model). Tolerances are half a
//! unit of the printed value's last digit ("approximately": 10 %).

use serde::{Deserialize, Serialize};

use super::closure::{
    large_angle_factor, pendulum_period, pendulum_time_to, simulate_params,
    symmetric_mode_closure_with_bearings,
};
use super::contact::nonneg;
use super::model::Params;
use super::scenario::QuadTrapScenario;
use crate::check::{CheckLine, Checks};
use crate::validate::{Checker, Validate};

pub const LB_N: f64 = 4.448_221_615_260_5;
pub const LB_KG: f64 = 0.453_592_37;
pub const SLUG_KG: f64 = 14.593_902_937;
pub const IN_M: f64 = 0.0254;
/// Standard gravity (one definition, [`crate::units`]).
pub const G0: f64 = crate::units::STANDARD_GRAVITY_M_S2;
/// g in in/s² (for lb-in-s mass units).
pub const G_IN: f64 = G0 / IN_M;

/// The report's stated inputs for the checks (its units, named in the fields).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignInputs {
    /// A 4.1.4: "L of 100 meters to the end of the tether".
    pub pendulum_length_m: f64,
    /// A 4.1.4: "g replaced by the local acceleration of 19.8 m/s2".
    pub tip_acceleration_m_s2: f64,
    /// A 4.1.4 printed: τ = 14.12 s, closure 3.53 s; 4.1.3: "around three and a half seconds".
    pub printed_period_s: f64,
    pub printed_closure_s: f64,
    /// A 4.1.4: "2K/π ≤ 1.002 for θ ≤ 10°".
    pub printed_factor_bound: f64,
    pub factor_bound_angle_deg: f64,
    /// A 4.1.4: "the payload is within the capture window about six seconds"; full closure
    /// "perhaps one-half second after CAP".
    pub printed_window_time_s: f64,
    pub printed_closure_after_cap_s: f64,
    /// Report C Table 3, case 1: semi-major axis of the error ellipse (along the tether), m.
    pub window_semi_major_m: f64,
    /// A 4.1.3 masses: spreader bar 0.67 slug, corner plate 1.86 slug.
    pub bar_mass_slug: f64,
    pub plate_mass_slug: f64,
    /// A 4.1.4: corner block 60 lb, spreader bar 80 lb (earth weights); Tbar printed 4.8 lb.
    pub block_weight_lb: f64,
    pub bar_weight_lb: f64,
    pub printed_tbar_lb: f64,
    /// Buckling: E ≈ 15e6 psi, I = 17 in⁴, L = 394 in; printed ≈16 kips, SF > 3000.
    pub modulus_psi: f64,
    pub area_moment_in4: f64,
    pub bar_length_in: f64,
    pub printed_fcr_kip: f64,
    pub printed_safety_factor: f64,
    /// A 4.1.3/4.1.4: fn = 662 kHz.
    pub printed_fn_khz: f64,
    /// Titanium alloy density for section areas, lb/in³ (Ti-6Al-4V 0.160; not in the report).
    pub titanium_density_lb_in3: f64,
    /// Capture plate: 10,000 lb, 10 ksi (4.1.4); yield 130-140 ksi (4.1.4) vs 25 ksi (4.6).
    pub plate_load_lb: f64,
    pub plate_stress_ksi: f64,
    pub yield_low_ksi: f64,
    pub yield_high_ksi: f64,
    pub yield_4_6_ksi: f64,
    /// 4.6: initial plate 200 lb; redesign 100 lb at 12 ksi; final 60 lb, max 13 ksi.
    pub plate_initial_lb: f64,
    pub plate_redesign_lb: f64,
    pub plate_redesign_ksi: f64,
    pub plate_final_lb: f64,
    pub plate_final_ksi: f64,
    /// Report C Table 2 payload masses, kg.
    pub payload_masses_kg: Vec<f64>,
    /// 4.6 ADAMS model: steel blocks 2 ft x 2 ft x 2 in, force 5600 N "under 2G loading".
    pub adams_block_side_in: f64,
    pub adams_block_thickness_in: f64,
    pub steel_density_kg_m3: f64,
    pub printed_adams_force_n: f64,
    /// 4.1.4 lanyard: M = 25 g/m, Ir = ML³/3 = 8.3333 kg m², a "~120 m" lanyard; gyro
    /// diameter 0.1016 m with IGb = ½ m R² = 0.00129 m; ωR = 1100 rpm, printed a² = 4146912.
    pub lanyard_kg_m: f64,
    pub printed_lanyard_inertia_kg_m2: f64,
    pub lanyard_length_m: f64,
    pub gyro_diameter_m: f64,
    pub printed_igb_coefficient: f64,
    pub gyro_rpm: f64,
    pub printed_a2: f64,
    /// The full-scale trap for the simulated closure: this scenario's mechanism scaled by
    /// `length_scale`, with the report's masses, on `pendulum_length_m` wires, closing
    /// passively (no springs) at the tip acceleration.
    pub length_scale: f64,
}

impl Default for DesignInputs {
    fn default() -> Self {
        Self {
            pendulum_length_m: 100.0,
            tip_acceleration_m_s2: 19.8,
            printed_period_s: 14.12,
            printed_closure_s: 3.53,
            printed_factor_bound: 1.002,
            factor_bound_angle_deg: 10.0,
            printed_window_time_s: 6.0,
            printed_closure_after_cap_s: 0.5,
            window_semi_major_m: 86.9,
            bar_mass_slug: 0.67,
            plate_mass_slug: 1.86,
            block_weight_lb: 60.0,
            bar_weight_lb: 80.0,
            printed_tbar_lb: 4.8,
            modulus_psi: 15e6,
            area_moment_in4: 17.0,
            bar_length_in: 394.0,
            printed_fcr_kip: 16.0,
            printed_safety_factor: 3000.0,
            printed_fn_khz: 662.0,
            titanium_density_lb_in3: 0.160,
            plate_load_lb: 10_000.0,
            plate_stress_ksi: 10.0,
            yield_low_ksi: 130.0,
            yield_high_ksi: 140.0,
            yield_4_6_ksi: 25.0,
            plate_initial_lb: 200.0,
            plate_redesign_lb: 100.0,
            plate_redesign_ksi: 12.0,
            plate_final_lb: 60.0,
            plate_final_ksi: 13.0,
            payload_masses_kg: vec![1000.0, 2500.0],
            adams_block_side_in: 24.0,
            adams_block_thickness_in: 2.0,
            steel_density_kg_m3: 7850.0,
            printed_adams_force_n: 5600.0,
            lanyard_kg_m: 0.025,
            printed_lanyard_inertia_kg_m2: 8.3333,
            lanyard_length_m: 120.0,
            gyro_diameter_m: 0.1016,
            printed_igb_coefficient: 0.00129,
            gyro_rpm: 1100.0,
            printed_a2: 4_146_912.0,
            length_scale: 10.0,
        }
    }
}

impl Validate for DesignInputs {
    fn validate(&self, c: &mut Checker) {
        for (f, v) in [
            ("pendulum_length_m", self.pendulum_length_m),
            ("tip_acceleration_m_s2", self.tip_acceleration_m_s2),
            ("bar_mass_slug", self.bar_mass_slug),
            ("plate_mass_slug", self.plate_mass_slug),
            ("block_weight_lb", self.block_weight_lb),
            ("bar_weight_lb", self.bar_weight_lb),
            ("modulus_psi", self.modulus_psi),
            ("area_moment_in4", self.area_moment_in4),
            ("bar_length_in", self.bar_length_in),
            ("titanium_density_lb_in3", self.titanium_density_lb_in3),
            ("plate_load_lb", self.plate_load_lb),
            ("yield_low_ksi", self.yield_low_ksi),
            ("yield_4_6_ksi", self.yield_4_6_ksi),
            ("window_semi_major_m", self.window_semi_major_m),
            ("steel_density_kg_m3", self.steel_density_kg_m3),
            ("lanyard_kg_m", self.lanyard_kg_m),
            ("lanyard_length_m", self.lanyard_length_m),
            ("gyro_diameter_m", self.gyro_diameter_m),
            ("length_scale", self.length_scale),
        ] {
            c.positive(f, v, "");
        }
        for (f, v) in [
            ("printed_tbar_lb", self.printed_tbar_lb),
            ("adams_block_side_in", self.adams_block_side_in),
            ("adams_block_thickness_in", self.adams_block_thickness_in),
            ("gyro_rpm", self.gyro_rpm),
        ] {
            nonneg(c, f, v, "");
        }
        if self
            .payload_masses_kg
            .iter()
            .any(|m| !(*m > 0.0 && m.is_finite()))
        {
            c.fail(
                "payload_masses_kg",
                format!("is {:?}", self.payload_masses_kg),
                "masses > 0 kg",
                "report C Table 2: [1000, 2500]",
            );
        }
        let open_full = self.bar_length_in * IN_M / std::f64::consts::SQRT_2;
        if self.pendulum_length_m <= open_full {
            c.fail(
                "pendulum_length_m",
                format!(
                    "is {} m, not longer than the full-scale corner radius {open_full:.2} m",
                    self.pendulum_length_m
                ),
                "a wire longer than the corner radius",
                "",
            );
        }
    }
}

/// How a recomputed number compares with the printed one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Flag {
    /// Follows from the stated inputs within the printed precision.
    Follows,
    /// Does not follow (see the cause).
    Differs,
    /// Two places of the report disagree.
    Contradiction,
    /// A figure the report does not print (recomputed for context).
    Derived,
}

impl Flag {
    pub fn label(self) -> &'static str {
        match self {
            Flag::Follows => "ok",
            Flag::Differs => "DIFFERS",
            Flag::Contradiction => "CONTRADICTS",
            Flag::Derived => "derived",
        }
    }
}

/// One line of the printed-vs-recomputed table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignLine {
    pub section: String,
    pub item: String,
    pub printed: Option<f64>,
    pub recomputed: f64,
    pub unit: String,
    /// The inputs used.
    pub inputs: String,
    pub flag: Flag,
    /// Likely cause when it differs; the basis otherwise.
    pub note: String,
}

/// Closure times: formula, symmetric mode and full model, for the prototype and full scale.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClosureRow {
    pub case: String,
    pub wire_length_m: f64,
    pub acceleration_m_s2: f64,
    pub release_angle_deg: f64,
    pub interlock_angle_deg: f64,
    /// Report's small-angle quarter period, s.
    pub quarter_period_small_s: f64,
    /// Quarter period with the elliptic correction (closure to the centre), s.
    pub quarter_period_s: f64,
    /// Simple pendulum from release to the interlock angle, s.
    pub pendulum_to_interlock_s: f64,
    /// The mechanism's symmetric mode (bars' inertia, spring) to the interlock, s.
    pub symmetric_mode_s: f64,
    /// The full 3-D model (empty trap), s.
    pub simulated_s: Option<f64>,
    /// Wire tension at release in the symmetric mode, N (< 0: the spring pulls it slack).
    pub release_tension_n: f64,
}

/// The design-check report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignReport {
    pub lines: Vec<DesignLine>,
    pub closure: Vec<ClosureRow>,
    /// Claims: one line per printed number (not gating). Checks: the model's closure against
    /// the pendulum formula where the formula is exact (gating).
    pub checks: Checks,
}

struct Lines(Vec<DesignLine>, Checks);

impl Lines {
    #[allow(clippy::too_many_arguments)]
    fn printed(
        &mut self,
        section: &str,
        item: &str,
        printed: f64,
        recomputed: f64,
        tol: f64,
        unit: &str,
        inputs: &str,
        cause: &str,
    ) {
        let ok = (recomputed - printed).abs() <= tol;
        let flag = if ok { Flag::Follows } else { Flag::Differs };
        let note = if ok {
            format!("within ±{tol} {unit} of the printed value")
        } else {
            cause.to_string()
        };
        self.1.claims.push(CheckLine::near(
            &format!("{section} {item}"),
            recomputed,
            printed,
            tol,
            unit,
            &format!("{inputs}; {note}"),
        ));
        self.0.push(DesignLine {
            section: section.into(),
            item: item.into(),
            printed: Some(printed),
            recomputed,
            unit: unit.into(),
            inputs: inputs.into(),
            flag,
            note,
        });
    }
    fn contradiction(&mut self, section: &str, item: &str, a: f64, b: f64, unit: &str, note: &str) {
        self.0.push(DesignLine {
            section: section.into(),
            item: item.into(),
            printed: Some(a),
            recomputed: b,
            unit: unit.into(),
            inputs: String::new(),
            flag: Flag::Contradiction,
            note: note.into(),
        });
    }
    fn derived(
        &mut self,
        section: &str,
        item: &str,
        value: f64,
        unit: &str,
        inputs: &str,
        note: &str,
    ) {
        self.1.fig(&format!("{section} {item}"), value, unit);
        self.0.push(DesignLine {
            section: section.into(),
            item: item.into(),
            printed: None,
            recomputed: value,
            unit: unit.into(),
            inputs: inputs.into(),
            flag: Flag::Derived,
            note: note.into(),
        });
    }
}

/// Euler buckling load of a pinned-pinned column, lb (E psi, I in⁴, L in).
pub fn euler_load_lb(e_psi: f64, i_in4: f64, l_in: f64) -> f64 {
    std::f64::consts::PI.powi(2) * e_psi * i_in4 / (l_in * l_in)
}

/// Pinned-pinned beam natural frequency of mode n, Hz: ω = (nπ/L)² sqrt(EI/m'), with m' the
/// mass per length in lb s²/in² (E psi, I in⁴, L in).
pub fn beam_frequency_hz(n: f64, e_psi: f64, i_in4: f64, l_in: f64, m_per_in: f64) -> f64 {
    (n * std::f64::consts::PI / l_in).powi(2) * (e_psi * i_in4 / m_per_in).sqrt()
        / (2.0 * std::f64::consts::PI)
}

/// The full-scale trap model: the scenario's mechanism scaled by λ in length, with the report's
/// block and bar masses, `pendulum_length_m` wires and no closing springs (passive closure).
pub fn full_scale_params(s: &QuadTrapScenario, d: &DesignInputs, bar_mass_kg: f64) -> Params {
    let mut f = s.clone();
    let l = d.length_scale;
    let t = &mut f.trap;
    t.bar_length_m *= l;
    t.bar_diameter_m *= l;
    t.open_side_m *= l;
    t.fitting_length_m *= l;
    t.tube_length_m *= l;
    t.tube_diameter_m *= l;
    t.tube_offset_m *= l;
    t.plate.flank_m *= l;
    t.plate.notch_depth_m *= l;
    t.plate.groove_radius_m *= l;
    t.plate.thickness_m *= l;
    t.plate.level_step_m *= l;
    t.block_size_m *= l;
    t.block_mass_kg = d.block_weight_lb * LB_KG;
    t.bar_mass_kg = bar_mass_kg;
    t.wire_length_m = d.pendulum_length_m;
    // Wire stiffness: keep the static stretch ratio of the prototype (EA/l scaled so that
    // stretch/length is unchanged under the new weight): k' = k (W'/W) (l/l').
    let w_proto = 4.0 * (s.trap.block_mass_kg + s.trap.bar_mass_kg) * s.gravity_m_s2;
    let w_full = 4.0 * (t.block_mass_kg + t.bar_mass_kg) * d.tip_acceleration_m_s2;
    t.wire_stiffness_n_m *= (w_full / w_proto) * (s.trap.wire_length_m / t.wire_length_m);
    t.wire_damping_n_s_m *= (w_full / w_proto).sqrt();
    t.spring_rate_n_m = 0.0;
    t.slide_damping_n_s_m = 0.0;
    t.slide_friction_n = 0.0;
    f.gravity_m_s2 = d.tip_acceleration_m_s2;
    Params::from_scenario(&f)
}

/// Run the design checks, section by section of the report, then the closure study.
pub fn run(s: &QuadTrapScenario, d: &DesignInputs) -> DesignReport {
    let mut l = Lines(Vec::new(), Checks::default());
    let th0_full = pendulum_closure(&mut l, d);
    let bar_slug_lb = masses(&mut l, d);
    let hold = hold_open(&mut l, d, th0_full);
    let fcr = buckling(&mut l, d, &hold);
    frequencies(&mut l, d, bar_slug_lb);
    bar_sections(&mut l, d, fcr, bar_slug_lb);
    capture_plate(&mut l, d);
    adams(&mut l, d);
    lanyard_and_gyro(&mut l, d);
    let closure = closure_study(&mut l, s, d);
    DesignReport {
        lines: l.0,
        closure,
        checks: l.1,
    }
}

/// Pendulum closure (A 4.1.3, 4.1.4): period, quarter period, the large-angle factor, the
/// full-scale release angle, the time in the capture window. Returns the full-scale release
/// angle θ0, rad.
fn pendulum_closure(l: &mut Lines, d: &DesignInputs) -> f64 {
    let pi = std::f64::consts::PI;
    let (lp, gp) = (d.pendulum_length_m, d.tip_acceleration_m_s2);
    let tau = 2.0 * pi * (lp / gp).sqrt();
    let inp = format!("L = {lp} m, g = {gp} m/s²");
    l.printed(
        "A 4.1.4",
        "pendulum period τ = 2π sqrt(L/g)",
        d.printed_period_s,
        tau,
        0.005,
        "s",
        &inp,
        "",
    );
    l.printed(
        "A 4.1.4",
        "closure τ/4",
        d.printed_closure_s,
        tau / 4.0,
        0.005,
        "s",
        &inp,
        "",
    );
    l.printed(
        "A 4.1.3",
        "closure \"around three and a half seconds\"",
        3.5,
        tau / 4.0,
        0.25,
        "s",
        &inp,
        "",
    );
    let fb = large_angle_factor(d.factor_bound_angle_deg.to_radians());
    l.printed(
        "A 4.1.4",
        "2K/π at θ = 10° (printed bound 1.002)",
        d.printed_factor_bound,
        fb,
        0.0005,
        "",
        "K(sin 5°), Carlson R_F",
        "",
    );
    let open_full = d.bar_length_in * IN_M; // the full-scale open square ≈ bar length
    let r_full = open_full / std::f64::consts::SQRT_2;
    let th0_full = (r_full / lp).asin();
    l.derived(
        "A 4.1.4",
        "full-scale release angle (394 in bars, 100 m wires)",
        th0_full.to_degrees(),
        "deg",
        "r = 394 in/√2 = 7.08 m",
        "well inside the printed 10° bound: the elliptic correction is +0.03 %",
    );
    l.derived(
        "A 4.1.4",
        "full-scale closure with the elliptic correction",
        pendulum_period(lp, gp, th0_full) / 4.0,
        "s",
        &inp,
        "K(sin(θ0/2)) sqrt(L/g)",
    );
    // Time in the window (C Table 3 case 1 semi-major axis along the tether).
    let t_win = 2.0 * (2.0 * d.window_semi_major_m / gp).sqrt();
    l.printed(
        "A 4.1.4",
        "time in the capture window 2 sqrt(2a/g)",
        d.printed_window_time_s,
        t_win,
        0.6,
        "s",
        &format!(
            "a = {} m (C Table 3 case 1), g = {gp} m/s²",
            d.window_semi_major_m
        ),
        "",
    );
    l.printed(
        "A 4.1.4",
        "full closure after CAP (triggered on window entry)",
        d.printed_closure_after_cap_s,
        tau / 4.0 - t_win / 2.0,
        0.1,
        "s",
        "τ/4 − (time in window)/2",
        "",
    );
    th0_full
}

/// Masses (A 4.1.3 vs 4.1.4 vs 4.6): the spreader bar and the corner plate in slug against
/// the pounds of the other sections. Returns the 0.67 slug bar in lb.
fn masses(l: &mut Lines, d: &DesignInputs) -> f64 {
    let bar_slug_lb = d.bar_mass_slug * SLUG_KG / LB_KG;
    let plate_slug_lb = d.plate_mass_slug * SLUG_KG / LB_KG;
    l.contradiction(
        "A 4.1.3 / 4.1.4",
        "spreader bar mass: 0.67 slug (4.1.3) vs 80 lb (4.1.4)",
        d.bar_weight_lb,
        bar_slug_lb,
        "lb",
        &format!(
            "0.67 slug is {bar_slug_lb:.1} lb, {:.1}x lighter than 80 lb; both are shown below",
            d.bar_weight_lb / bar_slug_lb
        ),
    );
    l.printed(
        "A 4.1.3 / 4.1.4",
        "corner plate 1.86 slug vs the 60 lb corner block",
        d.block_weight_lb,
        plate_slug_lb,
        1.0,
        "lb",
        "1 slug = 32.174 lb",
        "",
    );
    l.printed(
        "A 4.6",
        "final plate 60 lb vs 1.86 slug",
        d.plate_final_lb,
        plate_slug_lb,
        1.0,
        "lb",
        "1 slug = 32.174 lb",
        "",
    );
    bar_slug_lb
}

/// The hold-open load's geometry: the block's weight with its share of its two bars, lb,
/// and tan θ0 at the full-scale release angle.
struct HoldOpen {
    w_share: f64,
    tan_geo: f64,
}

/// Hold-open load Tbar = m g tan θ (A 4.1.4): the block alone, with its bars' share, at
/// 2 g, and per bar.
fn hold_open(l: &mut Lines, d: &DesignInputs, th0_full: f64) -> HoldOpen {
    let lp = d.pendulum_length_m;
    let tan_geo = th0_full.tan();
    let implied = |w: f64| (d.printed_tbar_lb / w).atan().to_degrees();
    l.printed(
        "A 4.1.4",
        "Tbar = m g tanθ, block only (60 lb) at the geometric θ0",
        d.printed_tbar_lb,
        d.block_weight_lb * tan_geo,
        0.05,
        "lb",
        &format!(
            "θ0 = {:.2}° (10 m square on 100 m wires)",
            th0_full.to_degrees()
        ),
        &format!(
            "4.8 lb needs tanθ = 0.08, θ = {:.2}° with the 60 lb block alone (a corner radius of \
             {:.1} m on 100 m wires: an {:.1} m square, not the 394 in = 10.0 m bars)",
            implied(d.block_weight_lb),
            lp * implied(d.block_weight_lb).to_radians().sin(),
            lp * implied(d.block_weight_lb).to_radians().sin() * std::f64::consts::SQRT_2
        ),
    );
    let w_share = d.block_weight_lb + d.bar_weight_lb; // a block and half of each of its two bars
    l.derived(
        "A 4.1.4",
        "Tbar with each block's share of its two bars (60 + 2 x 40 lb)",
        w_share * tan_geo,
        "lb",
        "θ0 from the geometry",
        &format!(
            "the bars hang on the blocks too; implied θ for 4.8 lb would be {:.2}°",
            implied(w_share)
        ),
    );
    l.derived(
        "A 4.1.4",
        "Tbar at the 2 g design acceleration (Fig. 4.1.4-1 \"2x32.2\")",
        2.0 * w_share * tan_geo,
        "lb",
        "earth weights x 2",
        "the report uses earth weights although its own figure states the 2 g environment",
    );
    l.derived(
        "A 4.1.4",
        "axial load per bar = Tbar/√2 (two bars at 90° share the radial load)",
        d.printed_tbar_lb / std::f64::consts::SQRT_2,
        "lb",
        "printed Tbar",
        "m g tanθ is the radial hold-open force on a block; each of its two bars carries 1/√2 of it",
    );
    HoldOpen { w_share, tan_geo }
}

/// Buckling (A 4.1.4): the Euler load and the safety factor, with the printed Tbar and
/// with the bars' share at 2 g. Returns the Euler load, lb.
fn buckling(l: &mut Lines, d: &DesignInputs, hold: &HoldOpen) -> f64 {
    let (w_share, tan_geo) = (hold.w_share, hold.tan_geo);
    let fcr = euler_load_lb(d.modulus_psi, d.area_moment_in4, d.bar_length_in);
    l.printed(
        "A 4.1.4",
        "Euler buckling load π²EI/L² (pinned)",
        d.printed_fcr_kip,
        fcr / 1000.0,
        0.5,
        "kip",
        "E = 15e6 psi, I = 17 in⁴, L = 394 in",
        "",
    );
    if let Some(x) = l.0.last_mut() {
        x.note
            .push_str("; the text calls Fcr a \"stress\": it is a load (lb)");
    }
    l.printed(
        "A 4.1.4",
        "safety factor Fcr/Tbar (> 3000 claimed)",
        d.printed_safety_factor,
        fcr / d.printed_tbar_lb,
        f64::INFINITY,
        "",
        "printed Tbar 4.8 lb",
        "",
    );
    // A one-sided claim: show it honestly as AtLeast.
    if let Some(c) = l.1.claims.last_mut() {
        *c = CheckLine::at_least(
            "A 4.1.4 safety factor Fcr/Tbar > 3000",
            fcr / d.printed_tbar_lb,
            d.printed_safety_factor,
            "",
            "printed Tbar 4.8 lb",
        );
    }
    if let Some(x) = l.0.last_mut() {
        x.flag = if fcr / d.printed_tbar_lb >= d.printed_safety_factor {
            Flag::Follows
        } else {
            Flag::Differs
        };
        x.note = "holds with the printed 4.8 lb".into();
    }
    let sf_2g = fcr / (2.0 * w_share * tan_geo);
    l.1.claims.push(CheckLine::at_least(
        "A 4.1.4 safety factor > 3000 with the bars' share at 2 g",
        sf_2g,
        d.printed_safety_factor,
        "",
        "Tbar = 2 x 140 lb x tanθ0: the claim fails, though the bar is still far from buckling",
    ));
    l.0.push(DesignLine {
        section: "A 4.1.4".into(),
        item: "safety factor with the bars' share at 2 g".into(),
        printed: Some(d.printed_safety_factor),
        recomputed: sf_2g,
        unit: String::new(),
        inputs: "Tbar = 2 x 140 lb x tanθ0".into(),
        flag: if sf_2g >= d.printed_safety_factor {
            Flag::Follows
        } else {
            Flag::Differs
        },
        note: "earth weights of the block alone understate the load; still a large margin".into(),
    });
    fcr
}

/// Frequencies (A 4.1.3, 4.1.4; pinned ends) for both bar masses, against the printed
/// formula that drops the 1/L².
fn frequencies(l: &mut Lines, d: &DesignInputs, bar_slug_lb: f64) {
    let pi = std::f64::consts::PI;
    let m_in = |w_lb: f64| w_lb / G_IN / d.bar_length_in; // lb s²/in per in
    let f80 = beam_frequency_hz(
        1.0,
        d.modulus_psi,
        d.area_moment_in4,
        d.bar_length_in,
        m_in(d.bar_weight_lb),
    );
    let f067 = beam_frequency_hz(
        1.0,
        d.modulus_psi,
        d.area_moment_in4,
        d.bar_length_in,
        m_in(bar_slug_lb),
    );
    // The printed formula without the 1/L² factor: ω = nπ sqrt(EI/ρA).
    let printed_form = |w_lb: f64| {
        pi * (d.modulus_psi * d.area_moment_in4 / m_in(w_lb)).sqrt() / (2.0 * pi) / 1000.0
    };
    l.printed(
        "A 4.1.3 / 4.1.4",
        "bar fundamental frequency, 0.67 slug bar",
        d.printed_fn_khz,
        f067 / 1000.0,
        0.5,
        "kHz",
        "ω1 = (π/L)² sqrt(EI/m'), m' = 0.67 slug / 394 in",
        &format!(
            "formula misapplied: the printed ω = nπ sqrt(EI/ρA) drops the 1/L² (in²/s read as \
             1/s); that form gives {:.0} kHz for the 0.67 slug bar ({:.1} % from 662); the \
             correct fundamental is {:.1} Hz",
            printed_form(bar_slug_lb),
            100.0 * (printed_form(bar_slug_lb) / d.printed_fn_khz - 1.0),
            f067
        ),
    );
    l.printed(
        "A 4.1.4",
        "bar fundamental frequency, 80 lb bar",
        d.printed_fn_khz,
        f80 / 1000.0,
        0.5,
        "kHz",
        "ω1 = (π/L)² sqrt(EI/m'), m' = 80 lb / g / 394 in",
        &format!(
            "formula misapplied (as above); with the 80 lb bar the fundamental is {f80:.2} Hz \
             (the printed form would give {:.0} kHz)",
            printed_form(d.bar_weight_lb)
        ),
    );
}

/// Sections implied by the bar masses (titanium), and the stress at the buckling load
/// against both yields (A 4.1.4 / 4.6).
fn bar_sections(l: &mut Lines, d: &DesignInputs, fcr: f64, bar_slug_lb: f64) {
    for (label, w) in [("80 lb", d.bar_weight_lb), ("0.67 slug", bar_slug_lb)] {
        let area = w / (d.titanium_density_lb_in3 * d.bar_length_in);
        let sig = fcr / area / 1000.0;
        l.derived(
            "A 4.1.4",
            &format!("section area of a {label} titanium bar"),
            area,
            "in²",
            &format!(
                "ρ = {} lb/in³ (Ti-6Al-4V, not in the report)",
                d.titanium_density_lb_in3
            ),
            &format!(
                "I = 17 in⁴ needs a depth of at least {:.1} in (all area in the flanges)",
                2.0 * (d.area_moment_in4 / area).sqrt()
            ),
        );
        l.1.claims.push(CheckLine::at_most(
            &format!("A 4.1.4 Euler stress at buckling below the 4.6 yield ({label} bar)"),
            sig,
            d.yield_4_6_ksi,
            "ksi",
            "Euler's formula holds only if the bar buckles elastically (σcr < yield)",
        ));
        l.0.push(DesignLine {
            section: "A 4.1.4 / 4.6".into(),
            item: format!("stress at the buckling load, {label} bar (elastic if < yield)"),
            printed: None,
            recomputed: sig,
            unit: "ksi".into(),
            inputs: "Fcr / A".into(),
            flag: Flag::Derived,
            note: format!(
                "{} the 130-140 ksi yield of 4.1.4, {} the 25 ksi of 4.6",
                if sig < d.yield_low_ksi {
                    "below"
                } else {
                    "above"
                },
                if sig < d.yield_4_6_ksi {
                    "below"
                } else {
                    "above"
                }
            ),
        });
    }
}

/// Capture plate (A 4.1.4 / 4.6): the plate load per payload, the titanium yields, the
/// yield margins and the redesign weight.
fn capture_plate(l: &mut Lines, d: &DesignInputs) {
    let gp = d.tip_acceleration_m_s2;
    for m in &d.payload_masses_kg {
        let load = m * gp / LB_N;
        l.printed(
            "A 4.1.4",
            &format!("plate load: a {m} kg payload at {gp} m/s²"),
            d.plate_load_lb,
            load,
            0.15 * d.plate_load_lb,
            "lb",
            "C Table 2 payload masses",
            &format!("{m} kg at the tip acceleration is {load:.0} lb: the 10,000 lb covers the 2500 kg payload, over-designs the 1000 kg one"),
        );
    }
    l.contradiction(
        "A 4.1.4 / 4.6",
        "titanium yield: 130-140 ksi (4.1.4) vs 25 ksi (4.6)",
        d.yield_low_ksi,
        d.yield_4_6_ksi,
        "ksi",
        "130-140 ksi is Ti-6Al-4V; 25 ksi is commercially pure grade-1 titanium. The margins \
         below use both",
    );
    for (item, sig) in [
        ("plate, 10,000 lb FEM", d.plate_stress_ksi),
        ("redesign (100 lb)", d.plate_redesign_ksi),
        ("final design (60 lb, max)", d.plate_final_ksi),
    ] {
        l.derived(
            "A 4.1.4 / 4.6",
            &format!("yield margin, {item}: 130 ksi / σ"),
            d.yield_low_ksi / sig,
            "",
            &format!("σ = {sig} ksi"),
            &format!("against 25 ksi it is only {:.2}", d.yield_4_6_ksi / sig),
        );
    }
    l.printed(
        "A 4.6",
        "redesign weight: \"a significant drop\" from 200 lb, as a fraction",
        0.5,
        d.plate_redesign_lb / d.plate_initial_lb,
        0.005,
        "",
        "100 lb / 200 lb",
        "",
    );
}

/// The ADAMS model of A 4.6: the 5600 N block load and the beam's diameter.
fn adams(l: &mut Lines, d: &DesignInputs) {
    let v_in3 = d.adams_block_side_in * d.adams_block_side_in * d.adams_block_thickness_in;
    let m_blk = v_in3 * IN_M.powi(3) * d.steel_density_kg_m3;
    l.printed(
        "A 4.6",
        "ADAMS: 5600 N = 2 g x one steel block (2 ft x 2 ft x 2 in)",
        d.printed_adams_force_n,
        2.0 * G0 * m_blk,
        0.1 * d.printed_adams_force_n,
        "N",
        &format!("{v_in3} in³ of steel = {m_blk:.1} kg"),
        &format!(
            "2 g on one {m_blk:.0} kg block is {:.0} N; 5600 N is 2 g on {:.0} kg, about both \
             blocks ({:.0} N, {:+.1} %) applied to each",
            2.0 * G0 * m_blk,
            d.printed_adams_force_n / (2.0 * G0),
            4.0 * G0 * m_blk,
            100.0 * (4.0 * G0 * m_blk / d.printed_adams_force_n - 1.0)
        ),
    );
    l.0.push(DesignLine {
        section: "A 4.6".into(),
        item: "ADAMS beam \"10m long ... (8' diameter)\"".into(),
        printed: Some(8.0),
        recomputed: 8.0 * 0.3048 / 10.0,
        unit: "ft (diameter/length ratio shown)".into(),
        inputs: "8 ft on a 10 m beam".into(),
        flag: Flag::Differs,
        note: "an 8 ft (2.4 m) diameter is a quarter of the beam's length: almost certainly 8 in \
               (an ABLE-type boom), a unit slip"
            .into(),
    });
}

/// Lanyard and gyroscope (A 4.1.4): the lanyard's inertia, the gyro's IGb/m and "a2".
fn lanyard_and_gyro(l: &mut Lines, d: &DesignInputs) {
    let pi = std::f64::consts::PI;
    let ir10 = d.lanyard_kg_m * 10f64.powi(3) / 3.0;
    let l_implied = (3.0 * d.printed_lanyard_inertia_kg_m2 / d.lanyard_kg_m).cbrt();
    l.printed(
        "A 4.1.4",
        &format!(
            "lanyard inertia ML³/3 for the ~{} m lanyard",
            d.lanyard_length_m
        ),
        d.printed_lanyard_inertia_kg_m2,
        d.lanyard_kg_m * d.lanyard_length_m.powi(3) / 3.0,
        0.0001,
        "kg m²",
        "M = 25 g/m",
        &format!(
            "8.3333 kg m² is ML³/3 for L = {l_implied:.2} m ({ir10:.4} at 10 m), not the ~120 m \
             lanyard of the same section"
        ),
    );
    l.printed(
        "A 4.1.4",
        "gyro IGb/m = ½ (D/2)²",
        d.printed_igb_coefficient,
        0.5 * (d.gyro_diameter_m / 2.0).powi(2),
        0.000005,
        "m²",
        "D = 0.1016 m (4 in)",
        "",
    );
    let w_rad = d.gyro_rpm * 2.0 * pi / 60.0;
    l.printed(
        "A 4.1.4",
        "\"a2 = 4146912 rad/s\" from ωR = 1100 rpm (ω², rad²/s²)",
        d.printed_a2,
        w_rad * w_rad,
        1.0,
        "rad²/s²",
        &format!("1100 rpm = {w_rad:.2} rad/s"),
        &format!(
            "not reproducible: ω = {w_rad:.1} rad/s, ω² = {:.0}; the printed number equals \
             1100 x 2π x 600 = {:.0} to {:.1e} (a unit slip in the rpm conversion, garbled in \
             the text)",
            w_rad * w_rad,
            d.gyro_rpm * 2.0 * pi * 600.0,
            (d.printed_a2 / (d.gyro_rpm * 2.0 * pi * 600.0) - 1.0).abs()
        ),
    );
}

/// Closure: formula vs symmetric mode vs the full model, for the prototype (with and without
/// its springs) and the full scale (both bar masses); the gating checks of the model against
/// the symmetric mode, and the full-scale closure against the report's 3.53 s.
fn closure_study(l: &mut Lines, s: &QuadTrapScenario, d: &DesignInputs) -> Vec<ClosureRow> {
    let mut closure = Vec::new();
    let proto = Params::from_scenario(s);
    closure.push(closure_row(
        "prototype (this scenario)",
        &proto,
        s.integrator.rtol,
        s.integrator.atol,
        true,
    ));
    let mut gravity_only = s.clone();
    gravity_only.trap.spring_rate_n_m = 0.0;
    closure.push(closure_row(
        "prototype, gravity only (springs off)",
        &Params::from_scenario(&gravity_only),
        s.integrator.rtol,
        s.integrator.atol,
        true,
    ));
    for (label, mb) in [
        ("full scale, 80 lb bars", d.bar_weight_lb * LB_KG),
        ("full scale, 0.67 slug bars", d.bar_mass_slug * SLUG_KG),
    ] {
        let fp = full_scale_params(s, d, mb);
        closure.push(closure_row(
            label,
            &fp,
            s.integrator.rtol,
            s.integrator.atol,
            true,
        ));
    }
    // Gating checks: the model against the exact pendulum where it is exact (gravity only,
    // simple-pendulum limit): the symmetric mode with the bars' inertia must match the full
    // model to the wire stretch (stretch/length ~ 1e-4, plus the interlock contact).
    for row in &closure {
        if row.case.contains("gravity only") || row.case.starts_with("full scale") {
            if let Some(sim) = row.simulated_s {
                l.1.checks.push(CheckLine::near(
                    &format!("closure, full model vs symmetric mode: {}", row.case),
                    sim,
                    row.symmetric_mode_s,
                    0.01 * row.symmetric_mode_s,
                    "s",
                    "same mechanism; they differ by the wire stretch and the 3-D model's tiny \
                     asymmetries (bars askew): 1 %",
                ));
            }
        }
    }
    if let Some(fs) = closure.iter().find(|r| r.case == "full scale, 80 lb bars") {
        l.derived(
            "A 4.1.4",
            "full-scale closure, mechanism (80 lb bars) vs report's 3.53 s",
            fs.simulated_s.unwrap_or(f64::NAN),
            "s",
            "full 3-D model, passive, to the interlock",
            &format!(
                "faster than the simple pendulum: the bars move at 1/√2 of the corners' \
                 horizontal speed (inertia factor sqrt(140/100) = 1.18) and the plates \
                 interlock before the corners meet; quarter period alone {:.2} s",
                fs.quarter_period_s
            ),
        );
    }
    closure
}

fn closure_row(case: &str, p: &Params, rtol: f64, atol: f64, simulate: bool) -> ClosureRow {
    let r0 = p.a_open * std::f64::consts::SQRT_2;
    let r1 = p.a_min * std::f64::consts::SQRT_2;
    let th0 = (r0 / p.wire_len).asin();
    let th1 = (r1 / p.wire_len).asin();
    let kspring = p.k_spring;
    let slack = p.spring_slack;
    let spring = move |side: f64| (kspring * (side - slack)).max(0.0);
    // Per corner: one block and one bar (4 bars over 4 corners).
    let (sym, t_rel) = symmetric_mode_closure_with_bearings(
        p.m_block, p.m_bar, p.wire_len, p.g, &spring, p.c_slide, p.f_slide, p.v_slide, th0, th1,
    );
    let sim = if simulate {
        // a closure that cannot close: NaN, which fails its check
        Some(simulate_params(p, rtol, atol).map_or(f64::NAN, |c| c.t_closed_s))
    } else {
        None
    };
    ClosureRow {
        case: case.into(),
        wire_length_m: p.wire_len,
        acceleration_m_s2: p.g,
        release_angle_deg: th0.to_degrees(),
        interlock_angle_deg: th1.to_degrees(),
        quarter_period_small_s: std::f64::consts::FRAC_PI_2 * (p.wire_len / p.g).sqrt(),
        quarter_period_s: pendulum_period(p.wire_len, p.g, th0) / 4.0,
        pendulum_to_interlock_s: pendulum_time_to(p.wire_len, p.g, th0, th1),
        symmetric_mode_s: sym,
        simulated_s: sim,
        release_tension_n: t_rel,
    }
}
