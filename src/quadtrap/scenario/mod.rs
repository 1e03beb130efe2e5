//! The quad-trap scenario file (`scenarios/quadtrap_*.ron`, top-level `QuadTrap(...)`): SI
//! units in field names, report values where the report gives them and documented estimates
//! (with their basis, in these doc comments and in the module's choices list) where it does
//! not, validated after parsing with field paths, ranges and hints.
//!
//! The schema is here; `validate.rs` holds the checks after parsing and `read.rs` the
//! loader's reading of the side files a scenario names (window exports).

mod read;
mod validate;

pub use read::resolve_window_export;

use serde::{Deserialize, Serialize};

use super::contact::{nonneg, ContactLaw, Friction};
use super::design::DesignInputs;
use super::ranger::Ranger;
use crate::validate::Checker;

/// One quad-trap study: the mechanism, the payload, the launch and its errors, the trigger,
/// the instruments, and what to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadTrapScenario {
    /// Short identifier shown in lists.
    pub name: String,
    /// One line: what this scenario is for.
    pub description: String,
    /// What to run.
    pub study: Study,
    /// Acceleration of the frame the trap hangs in, m/s² (lab: gravity 9.80665; in orbit the
    /// tip's acceleration, about 2 g = 19.8 m/s², report A 4.1.4).
    pub gravity_m_s2: f64,
    /// The mechanism.
    pub trap: Trap,
    /// The payload and its boom.
    pub payload: Payload,
    /// Contact laws.
    pub contact: ContactModel,
    /// The payload launch (report A 5.4) and its errors.
    pub launch: Launch,
    /// How the solenoids are fired.
    pub trigger: Trigger,
    /// Accelerometers (report A 5.6, 5.8.1, 5.8.3). Default: [`Sensors::default`].
    #[serde(default)]
    pub sensors: Sensors,
    /// Shot integrator. Default: [`ShotIntegrator::default`].
    #[serde(default)]
    pub integrator: ShotIntegrator,
}

/// What a scenario runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Study {
    /// One shot with every launch error at the value given (default: every distribution at
    /// its mean), with its full traces: the two cases of report A 5.8.3.
    Shot(ShotErrors),
    /// A series of `shots` shots with dispersed launch errors and trigger delays (QT1-QT4).
    Series {
        shots: usize,
        seed: u64,
        /// Also rerun a few shots at half the tolerances and report how much the peak g and
        /// the impact times move (0 = skip). Default 0.
        #[serde(default)]
        convergence_shots: usize,
    },
    /// The design checks of report A 4.1.3-4.1.4 and 4.6, with the pendulum closure time
    /// against the simulated closure of this trap.
    DesignChecks(DesignInputs),
    /// The acceptance map over the axes that matter, refined near its boundary.
    Acceptance(AcceptanceStudy),
    /// P(capture) for a window of arrival errors, from the acceptance map.
    Capture(CaptureStudy),
    /// How closure time, peak g and capture move with the estimated inputs (wire length,
    /// spring rate, boom, trap height) and the contact parameters.
    Sensitivity(SensitivityStudy),
}

/// The launch errors of one shot. Unset fields take the mean of the launch distribution.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShotErrors {
    #[serde(default)]
    pub offset_x_m: Option<f64>,
    #[serde(default)]
    pub offset_y_m: Option<f64>,
    #[serde(default)]
    pub velocity_x_m_s: Option<f64>,
    #[serde(default)]
    pub velocity_y_m_s: Option<f64>,
    #[serde(default)]
    pub speed_error_m_s: Option<f64>,
    #[serde(default)]
    pub tilt_x_deg: Option<f64>,
    #[serde(default)]
    pub tilt_y_deg: Option<f64>,
    #[serde(default)]
    pub tilt_rate_x_deg_s: Option<f64>,
    #[serde(default)]
    pub tilt_rate_y_deg_s: Option<f64>,
    #[serde(default)]
    pub timing_s: Option<f64>,
    /// The trigger's own error: the fixed delay's offset from its mean, s (fixed delays only).
    #[serde(default)]
    pub trigger_error_s: Option<f64>,
    /// Seed for the sensor noise and the ranger's sampling phase. Default 0.
    #[serde(default)]
    pub seed: u64,
}

/// A random input: fixed, normal or uniform.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Dist {
    Fixed(f64),
    Normal { mean: f64, sd: f64 },
    Uniform { lo: f64, hi: f64 },
}

impl Dist {
    pub fn mean(&self) -> f64 {
        match *self {
            Dist::Fixed(x) => x,
            Dist::Normal { mean, .. } => mean,
            Dist::Uniform { lo, hi } => 0.5 * (lo + hi),
        }
    }
    /// One draw (one or two uniforms from `rng`; a `Fixed` draws nothing).
    pub fn sample(&self, rng: &mut crate::rng::Rng) -> f64 {
        match *self {
            Dist::Fixed(x) => x,
            Dist::Normal { mean, sd } => mean + sd * rng.normal(),
            Dist::Uniform { lo, hi } => lo + (hi - lo) * rng.uniform(),
        }
    }
    /// Standard deviation.
    pub fn sd(&self) -> f64 {
        match *self {
            Dist::Fixed(_) => 0.0,
            Dist::Normal { sd, .. } => sd,
            Dist::Uniform { lo, hi } => (hi - lo) / 12f64.sqrt(),
        }
    }
    fn validate_in(&self, c: &mut Checker, field: &str, lo: f64, hi: f64, unit: &str) {
        c.at(field, |c| match *self {
            Dist::Fixed(x) => {
                c.finite_in("", x, lo, hi, unit);
            }
            Dist::Normal { mean, sd } => {
                c.finite_in("mean", mean, lo, hi, unit);
                nonneg(c, "sd", sd, unit);
            }
            Dist::Uniform { lo: a, hi: b } => {
                let ok = c.finite_in("lo", a, lo, hi, unit) & c.finite_in("hi", b, lo, hi, unit);
                if ok && b < a {
                    c.fail(
                        "hi",
                        format!("is {b}, below lo = {a}"),
                        "hi >= lo",
                        "swap lo and hi",
                    );
                }
            }
        });
    }
}

/// The mechanism (report A 5.7.1; Figs. 5.7.1-1 to 5, App. D). Lengths between centres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trap {
    /// Spreader bar length, m (report: 1 m).
    pub bar_length_m: f64,
    /// Spreader bar outer diameter, m (report: 2.5 cm).
    pub bar_diameter_m: f64,
    /// Mass of one bar with its end fittings and internal spring, kg. Estimate: 1 m of
    /// 25 x 1.6 mm aluminium tube is 0.32 kg; fittings, spring and cable ~0.13 kg => 0.45.
    pub bar_mass_kg: f64,
    /// Mass of one corner block with its two bearing tubes, solenoid, plate and
    /// accelerometer, kg. Estimate 0.9 kg (two ~0.15 kg bearing tubes, a ~0.2 kg solenoid, a
    /// ~0.3 kg 6 mm aluminium plate, angle and fasteners).
    pub block_mass_kg: f64,
    /// Side of the cube whose inertia stands for a block's, m. Estimate 0.10.
    pub block_size_m: f64,
    /// Distance between the centres of adjacent blocks when open, m. The report's "open
    /// square 1 m wide" with 1 m bars: estimate 0.9 (the end fittings take ~5 cm at each end).
    pub open_side_m: f64,
    /// End-fitting length: a block stops this far from a bar's end, m. Estimate 0.05.
    pub fitting_length_m: f64,
    /// Bearing tube length and outer diameter, m (contact shapes of the blocks). Estimates
    /// 0.10 and 0.04.
    pub tube_length_m: f64,
    pub tube_diameter_m: f64,
    /// Vertical offset between the two bars through a block ("askew" tubes, A 5.7.1), m. The
    /// y-bars (2, 4) run this far above the x-bars (1, 3). Estimate 0.045 (one tube diameter
    /// plus clearance).
    pub tube_offset_m: f64,
    /// Guy-wire length from the attachment point (tether tip) to a block centre, m. Not in
    /// the text. Estimate 1.0 m: the "tether cam" at the junction sees the whole 1 m square
    /// (a ~70° lens needs ~0.7-1 m of height), the trap "has a natural tendency to swing
    /// closed", and 5.8.3.3.1's stage 2 (z reading ~0 at release) needs a large release angle.
    pub wire_length_m: f64,
    /// Effective axial stiffness of one guy wire, N/m. The attachment point is held fixed
    /// (the report's "tether tip as the inertial reference frame", A 5.1), so the winch cable
    /// it hangs from is lumped in series here. Estimate 5e4 N/m: a 1/16 in 7x7 steel guy wire
    /// (~1.2 mm² at ~100 GPa over 1 m: 1.2e5 N/m) in series, in the trap's vertical mode, with
    /// ~5 m of 3/16 in winch cable (~2e5 N/m shared by the four wires at cos²θ ≈ 0.6).
    pub wire_stiffness_n_m: f64,
    /// Axial damping of one wire, N s/m. Estimate 60 (about 10 % of critical for a block and
    /// its bar on one wire; cable strands and the winch add friction).
    pub wire_damping_n_s_m: f64,
    /// Closing spring inside each bar (A 5.7.1, Fig. 5.7.1-4): tension pulling the bar's two
    /// blocks together = `spring_rate_n_m` x (block spacing − `spring_slack_side_m`), >= 0.
    /// Not in the text. Estimate 10 N/m, slack at 0.1 m: 8 N at the 0.9 m open side, enough to
    /// drop the wire tension to ~0 at release (stage 2 of 5.8.3.3.1: the z reading "goes to
    /// zero") and to make the trap "snap shut faster" than on gravity alone.
    pub spring_rate_n_m: f64,
    pub spring_slack_side_m: f64,
    /// Viscous damping of each block-on-bar roller bearing, N s/m. The report "added damping
    /// to mimic the friction introduced by the bearings" without a value (5.8.3.3.2).
    /// Estimate 1.0.
    pub slide_damping_n_s_m: f64,
    /// Rolling friction force of each block-on-bar bearing, N (regularised Coulomb).
    /// Estimate 0.2 N.
    pub slide_friction_n: f64,
    /// Time from the trigger signal to the plungers leaving their detents, s. Estimate 0.02.
    pub solenoid_delay_s: f64,
    /// The corner plates.
    pub plate: Plate,
}

/// A corner plate: a flat plate below the bars whose inner edge is a V (concave towards the
/// trap centre) from a point `flank_m` along each bar from the block to the notch
/// `notch_depth_m` from the block along the inward diagonal. Plates of corners 1, 3 and of 2, 4
/// sit `level_step_m` apart so that their flanks overlap ("interlock") when closed. The trap
/// stops closing when the four notches close to a groove of radius `groove_radius_m` round the
/// centre (half-side at closure `(notch_depth + groove_radius)/√2`). The drawings (App. C/D)
/// are not in the text: every number here is an estimate, chosen so that the plate does what
/// A 5.7.1 says (directs the boom away from the bars into the notch; the closed plates trap
/// it in the groove they form).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plate {
    /// Estimate 0.25 m.
    pub flank_m: f64,
    /// Estimate 0.10 m.
    pub notch_depth_m: f64,
    /// Estimate 0.015 m (the 12.7 mm boom and the 6 mm plate edge fit; the 25 mm knob rests).
    pub groove_radius_m: f64,
    /// Estimate 0.006 m (1/4 in plate).
    pub thickness_m: f64,
    /// Estimate 0.008 m.
    pub level_step_m: f64,
    /// Once the plates interlock they stay meshed: the trap cannot open by more than this, m.
    /// The report calls the closed plates "interlocked" and its ADAMS model treated the
    /// closure as an inelastic collision (5.8.3.3.2). Estimate 0.005 m.
    pub latch_play_m: f64,
}

/// The payload (report A 5.5: 4.5 kg, ~15 cm diameter, ~31 cm tall) and its boom: a rigid rod
/// on the top plate carrying a knob (the boom's stop) at its tip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// Body mass, kg (report 4.5).
    pub mass_kg: f64,
    pub diameter_m: f64,
    pub height_m: f64,
    /// Boom length above the top plate, m. Not in the text. Estimate 0.6 m (the payload cam on
    /// the top plate looks "upward towards the boom"; the body must stay clear below the bars
    /// while the knob is above the plates near apex).
    pub boom_length_m: f64,
    /// Estimate 0.0127 m (1/2 in aluminium rod; "some plastic deformation was observed").
    pub boom_diameter_m: f64,
    /// Estimate 0.21 kg (0.6 m of 1/2 in aluminium rod).
    pub boom_mass_kg: f64,
    /// Yield strength of the boom's material, Pa. Default 276e6: 6061-T6 aluminium (ASM /
    /// MIL-HDBK-5 minimum tensile yield, 40 ksi). The boom is rigid in the model; its root
    /// bending moment under each contact is checked against the yield moment σ_y π d³/32 and
    /// the fully plastic moment σ_y d³/6 (the report saw "some degree of plastic deformation"
    /// of the boom, A 5.8.3.3.3).
    #[serde(default = "default_boom_yield")]
    pub boom_yield_strength_pa: f64,
    /// Young's modulus of the boom, Pa. Default 68.9e9 (6061-T6 aluminium). The rigid boom's
    /// contacts are compared with its bending stiffness at the contact, 3EI/s³ (s from the
    /// root; 1.2 kN/m at the tip of the 0.6 m, 1/2 in estimate), the softest element in the
    /// load path of a hit.
    #[serde(default = "default_boom_modulus")]
    pub boom_modulus_pa: f64,
    /// Radius of the knob at the boom tip, m. Estimate 0.025 (wider than the groove).
    pub knob_radius_m: f64,
    /// Estimate 0.05 kg.
    pub knob_mass_kg: f64,
    /// Spin angular momentum of the gyroscopic payload's flywheel about the payload axis,
    /// kg m²/s (A 5.5; 0 for the base payload). Estimate for the gyro payload: a ~1e-3 kg m²
    /// commercial flywheel at the 1000 rpm motor's speed: 0.1.
    #[serde(default)]
    pub flywheel_angular_momentum_kg_m2_s: f64,
    /// Aerodynamic drag area Cd·A, m² (quadratic drag, air at 1.2 kg/m³). Estimate
    /// 0.8 x π(0.075 m)² = 0.014 m²; 0 turns drag off.
    #[serde(default)]
    pub drag_area_m2: f64,
}

/// Contact laws: the boom, knob and body against bars, tubes and plate edges, and the
/// mechanism's own hard stops (end fittings, plate interlock).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactModel {
    /// Payload against trap. Estimate: ADAMS IMPACT, e = 1.5, k from the bending compliance
    /// of the 1/2 in boom and the 25 mm bars in series (~1e3-3e4 N/m at mm penetrations):
    /// k = 2e5 N/m^1.5, c = 20 N s/m at 1 mm.
    pub payload: ContactLaw,
    /// Coulomb friction of payload against trap (aluminium on aluminium, dry: μ ~ 0.3-0.4).
    pub friction: Friction,
    /// End-fitting stops of the bars (metal on metal). Estimate ADAMS IMPACT e = 1.5,
    /// k = 1e7 N/m^1.5, c = 3000 N s/m at 0.5 mm.
    pub stop: ContactLaw,
    /// The plates' interlock (and its latch), acting on the half-sides: the plates meet, and
    /// the blocks, bearings and bars behind them give. Estimate: linear (e = 1) k = 2e5 N/m
    /// (the series compliance of the plate mounts, the roller bearings and the bars'
    /// overhangs), near-critical damping c = 1500 N s/m at 1 mm: an inelastic closure, as the
    /// report's ADAMS model had (5.8.3.3.2).
    pub interlock: ContactLaw,
}

/// The launch (report A 5.1, 5.4): the payload leaves the launcher platform at the top of its
/// stroke and flies up against gravity towards the trap, near apex when it reaches it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Launch {
    /// Height of the plates above the payload's base at separation, m. Not in the text.
    /// Estimate 2.5 m (an 8 m room, a winch "to a workable height", the IR ranger's 1.5 m
    /// reach must fire well before the boom arrives).
    pub trap_height_m: f64,
    /// Nominal apex of the knob's centre above the plates of the *closed* trap hanging at rest
    /// (the plates drop as the corners swing in), m. Sets the launch speed; the knob meets the
    /// closed plate level at sqrt(2 g apex). Estimate 0.08 m (a soft landing on the plates).
    pub apex_above_plates_m: f64,
    /// Launcher stroke at constant acceleration, m (two 2.13 m rails; estimate 1.2 m).
    pub stroke_m: f64,
    /// From the fire command to the platform starting to move (valves, cylinders), s.
    /// Estimate 0.05.
    pub valve_delay_s: f64,
    /// Payload offset from the trap axis at separation, m (drawn per shot).
    pub offset_x_m: Dist,
    pub offset_y_m: Dist,
    /// Horizontal velocity errors at separation, m/s.
    pub velocity_x_m_s: Dist,
    pub velocity_y_m_s: Dist,
    /// Error of the vertical launch speed, m/s (air pressure).
    pub speed_error_m_s: Dist,
    /// Tilt of the payload axis about lab x and y at separation, deg ("payloads were
    /// considerably off-pitch", A 5.5).
    pub tilt_x_deg: Dist,
    pub tilt_y_deg: Dist,
    /// Tilt rates at separation, deg/s.
    pub tilt_rate_x_deg_s: Dist,
    pub tilt_rate_y_deg_s: Dist,
    /// Launcher timing jitter (fire command to separation), s.
    pub timing_s: Dist,
}

/// How the solenoids are fired (report A 5.8.1: a LABVIEW delay; A 5.7.3: the ACCS).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Trigger {
    /// Fire `delay_s` after the launch command (QT1-QT3; "delay time is varied for each test
    /// to represent the positioning tolerance").
    FixedDelay { delay_s: Dist },
    /// Fire at the nominally ideal delay (the trap closes as the knob reaches apex, from this
    /// scenario's own model) plus `offset_s` (the lab's "dialled-in" delay plus its variation).
    TunedDelay { offset_s: Dist },
    /// The ACCS (5.7.3): a Sharp GP2Y0A02YK IR ranger on the launch pad, fired when the
    /// payload's aft end is read at the preset range.
    Ranger(Ranger),
}

/// Accelerometers: triplets at the centres of mass of corner nodes 1 and 3 and one in the
/// payload (report A 5.8.3), sampled by the DAQ (A 5.8.1: 500 Hz, 15,000 samples = 30 s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Which axes exist. Default `Triplets` (5.8.3 and its figures: X, Y, Z at nodes 1 and 3).
    #[serde(default = "default_layout")]
    pub layout: SensorLayout,
    /// DAQ sample rate, Hz. Default 500 (A 5.8.1).
    #[serde(default = "default_rate")]
    pub sample_rate_hz: f64,
    /// Samples per record. Default 15,000 (A 5.8.1), i.e. 30 s at 500 Hz.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Sensor bandwidth: a one-pole low-pass at this corner frequency before sampling, Hz.
    /// Estimate 200 Hz (an analogue MEMS accelerometer's output filter). 0 = no filter.
    #[serde(default = "default_bandwidth")]
    pub bandwidth_hz: f64,
    /// White noise added to each sample, g (rms). Estimate 0.01 g.
    #[serde(default = "default_noise")]
    pub noise_g: f64,
}

/// Which accelerometer axes the prototype carried. The report contradicts itself: A 5.6 has two
/// single-axis sensors in the plane per instrumented block plus a vertical one in the payload
/// (five, as 5.8.1's "all five accelerometers"); A 5.8.3 has "six accelerometers in three-axis
/// triplets" on the trap, and its figures plot X, Y and Z per node (QT2's "8+ channels").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SensorLayout {
    /// x, y, z at nodes 1 and 3 and z in the payload (A 5.8.3). The default.
    Triplets,
    /// x, y at nodes 1 and 3 and z in the payload (A 5.6, 5.8.1).
    PlanarPairs,
}

fn default_boom_modulus() -> f64 {
    68.9e9
}

fn default_boom_yield() -> f64 {
    276e6
}

fn default_layout() -> SensorLayout {
    SensorLayout::Triplets
}
fn default_rate() -> f64 {
    500.0
}
fn default_samples() -> usize {
    15_000
}
fn default_bandwidth() -> f64 {
    200.0
}
fn default_noise() -> f64 {
    0.01
}

impl Default for Sensors {
    fn default() -> Self {
        Self {
            layout: default_layout(),
            sample_rate_hz: default_rate(),
            samples: default_samples(),
            bandwidth_hz: default_bandwidth(),
            noise_g: default_noise(),
        }
    }
}

impl Sensors {
    /// Record length, s.
    pub fn record_s(&self) -> f64 {
        self.samples as f64 / self.sample_rate_hz
    }
}

/// The shot integrator: adaptive RKF45 (the shared `integrate` module) with these tolerances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShotIntegrator {
    /// Relative tolerance. Default 1e-7.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance, in the trap's own units (`quadtrap::scaling`: positions in L =
    /// bar length / 1 m, velocities in L/T with T = sqrt(L g0 / g), angles in rad, rates in
    /// 1/T; for the prototype's 1 m bars in the lab, m, m/s, rad, rad/s). Default 1e-7.
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// Smallest step before the shot is reported as failed (step collapse), s. Default 1e-9.
    #[serde(default = "default_dt_min")]
    pub dt_min_s: f64,
    /// Work cap: a shot taking more accepted steps than this stops with its time and cause
    /// (chatter). Default 2,000,000.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
}

fn default_rtol() -> f64 {
    1e-7
}
fn default_atol() -> f64 {
    1e-7
}
fn default_dt_min() -> f64 {
    1e-9
}
fn default_max_steps() -> u64 {
    2_000_000
}

impl Default for ShotIntegrator {
    fn default() -> Self {
        Self {
            rtol: default_rtol(),
            atol: default_atol(),
            dt_min_s: default_dt_min(),
            max_steps: default_max_steps(),
        }
    }
}

/// An acceptance-map axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    /// In-plane offset of the boom from the trap axis along x (along bars 1 and 3), m.
    OffsetX,
    /// In-plane offset along y, m.
    OffsetY,
    /// Upward speed of the knob as it reaches the plates, m/s (sets the apex).
    ArrivalSpeed,
    /// Trigger timing error: release later (+) or earlier (−) than ideal, s.
    TriggerTiming,
}

impl Axis {
    pub fn label(self) -> &'static str {
        match self {
            Axis::OffsetX => "offset x m",
            Axis::OffsetY => "offset y m",
            Axis::ArrivalSpeed => "arrival speed m/s",
            Axis::TriggerTiming => "trigger timing s",
        }
    }
}

/// One axis of an acceptance map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisRange {
    pub axis: Axis,
    pub lo: f64,
    pub hi: f64,
    /// Grid points on the base level (>= 2).
    pub points: usize,
}

/// The acceptance map: shots on a grid over 1-3 axes (the others at nominal, no noise),
/// refined `refine_levels` times in the cells whose corners disagree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcceptanceStudy {
    pub axes: Vec<AxisRange>,
    pub refine_levels: u32,
    /// Cap on shots over all levels.
    pub max_shots: usize,
}

/// A window of arrival errors for P(capture).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum WindowSource {
    /// A normal error ellipse: σ along the tether (axial) and across it (transverse, in the
    /// orbit plane), its centre and orientation (report C Table 3 gives these per case).
    Gaussian {
        label: String,
        sigma_axial_m: f64,
        sigma_transverse_m: f64,
        #[serde(default)]
        centroid_axial_m: f64,
        #[serde(default)]
        centroid_transverse_m: f64,
        /// Angle of the major axis from the tether axis, deg.
        #[serde(default)]
        angle_deg: f64,
    },
    /// Error samples (axial, transverse), m, e.g. from the capture-window workbench's export.
    Samples {
        label: String,
        points: Vec<(f64, f64)>,
    },
    /// One window of the capture-window workbench's export file (`mxer run
    /// scenarios/capture_*.ron --window-out F.json`, format `mxer-capture-window` v1). The
    /// scenario loader reads the file and fills `resolved`; the engine only sees the samples.
    /// The export's frame is the tip frame at each sample's capture instant: x along the tether
    /// chord from ballast to tip (axial), y = z × x in the orbit plane (transverse); the error
    /// is tip − payload. Here x is the axial error (e_ax > 0: the payload rises further past the
    /// tip, the apex moves up into the trap) and y the transverse one (an in-plane offset of
    /// the boom): see [`super::capture`].
    Export {
        /// The export's path, relative to the directory of the scenario file.
        file: String,
        /// Which window definition of report C: "EOP", "CAP" or "ORB".
        definition: String,
        /// Which variance scaling of the dispersions, % (the export holds e.g. 100, 200, 333).
        variance_scale_pct: f64,
        /// Filled in by the loader from the file (leave out of scenario files).
        #[serde(default)]
        resolved: Option<ResolvedExport>,
    },
}

/// What the loader took from a window export.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedExport {
    /// The export's capture scenario and campaign hash (provenance).
    pub scenario_name: String,
    pub campaign_hash: String,
    /// (axial, transverse) errors of the window's samples, m.
    pub points: Vec<(f64, f64)>,
    /// Samples of the campaign that failed (not in `points`).
    pub failed: usize,
    /// The nominal tip's acceleration and relative speed at capture in the export's run.
    pub tip_acceleration_m_s2: f64,
    pub nominal_relative_speed_m_s: f64,
}

/// The export definitions a window may name.
pub const WINDOW_DEFINITIONS: [&str; 3] = ["EOP", "CAP", "ORB"];

/// P(capture) of the MXER design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureStudy {
    /// The window (errors of the tip relative to the payload at closest approach).
    pub window: WindowSource,
    /// A second window evaluated on the same map, for comparison (e.g. the report's Gaussian
    /// beside the export's samples). Default none.
    #[serde(default)]
    pub compare_with: Option<WindowSource>,
    /// Samples drawn from a Gaussian window (ignored for `Samples`).
    pub draws: usize,
    pub seed: u64,
    /// Trigger timing error of the MXER trap, s (rms), drawn independently of the window.
    pub trigger_sigma_s: f64,
    /// The map over (offset, arrival speed, trigger timing) on this scenario's trap.
    pub map: AcceptanceStudy,
    /// Trap size factors (Froude scaling at fixed acceleration, lengths x λ, times x √λ)
    /// for the P(capture)-vs-size table.
    pub size_factors: Vec<f64>,
    /// Trigger sigmas, s, for the P(capture)-vs-timing table.
    pub trigger_sigmas_s: Vec<f64>,
    /// Window scale factors (timing/positioning accuracy), for the table that finds the
    /// accuracy reaching 99.7 %.
    pub window_scales: Vec<f64>,
}

/// The sensitivity study: one nominal shot per variation (and, if `shots` > 0, a short
/// series for the capture rate).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityStudy {
    /// The errors of the reference shot (an off-centre shot that hits a bar).
    pub shot: ShotErrors,
    /// Factors applied to each estimated input in turn.
    pub factors: Vec<f64>,
    /// Shots per variation for a capture rate (0 = single shots only).
    pub shots: usize,
    pub seed: u64,
}

/// Maximum shots in one series or map (a guard against a typo that would run for days).
pub const MAX_SHOTS: usize = 100_000;
