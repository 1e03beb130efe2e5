//! The spatial-joint scenario: the design (geometry, limits), the poses to evaluate, and
//! the optional studies (workspace map, sun tracking, loads, operator tracking).
//!
//! Lengths are in the design's `length_unit` (all lengths of one file share it); angles
//! carry `_deg`, rates `_deg_s`, loads their unit in the name.

use serde::{Deserialize, Serialize};

use super::kinematics::{self, Geometry, Pose};
use crate::validate::{Checker, Validate};

/// The unit of every length of a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    /// Dimensionless (the normalised demo design: base radius 1).
    Normalised,
    /// Inches (loads in lbf and lbf·in).
    Inch,
    /// Metres (loads converted to lbf and lbf·in for the report's units).
    Metre,
}

impl LengthUnit {
    pub fn label(self) -> &'static str {
        match self {
            LengthUnit::Normalised => "L",
            LengthUnit::Inch => "in",
            LengthUnit::Metre => "m",
        }
    }
    /// Inches per unit (normalised lengths are taken as inches for loads).
    pub fn inches(self) -> f64 {
        match self {
            LengthUnit::Normalised | LengthUnit::Inch => 1.0,
            LengthUnit::Metre => 1.0 / 0.0254,
        }
    }
}

/// The kinematic design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// Radius of the base (and distal) joint circle.
    pub base_radius: f64,
    /// Length of each link, joint axis to leg midpoint (proximal and distal alike).
    pub link_length: f64,
    /// Azimuths of the three legs on the base (deg), distinct.
    #[serde(default = "default_azimuths")]
    pub leg_azimuths_deg: Vec<f64>,
    /// Actuator zero offsets (deg): the actuator reads θ − zero, θ being the model angle
    /// (0 with the link pointing at the plate centre, 90 vertical).
    #[serde(default = "default_zeros")]
    pub actuator_zero_deg: Vec<f64>,
    /// Limits of the model angle θ (deg), every leg.
    #[serde(default = "default_theta_min")]
    pub theta_min_deg: f64,
    #[serde(default = "default_theta_max")]
    pub theta_max_deg: f64,
    /// Plunge range (distal centre distance from the base centre).
    pub plunge_min: f64,
    pub plunge_max: f64,
    /// The working plunge (tracking, loads, the TUI's start).
    pub plunge_nominal: f64,
    /// Length L in the Jacobian's task vector [ω_1, ω_2, Ṗ/L]; default: the base radius.
    #[serde(default)]
    pub characteristic_length: Option<f64>,
    /// Radius of the working-volume cylinder about the base axis that the mechanism must stay
    /// within (length unit; > 0). Default: none, no envelope check (today's behaviour). The
    /// solar-array design gives Table 10's 5.5 in.
    #[serde(default)]
    pub working_radius: Option<f64>,
}

fn default_azimuths() -> Vec<f64> {
    vec![0.0, 120.0, 240.0]
}
fn default_zeros() -> Vec<f64> {
    vec![0.0; 3]
}
fn default_theta_min() -> f64 {
    -90.0
}
fn default_theta_max() -> f64 {
    270.0
}

/// The first three values of a list (missing ones 0; validation demands exactly three).
pub fn arr3(v: &[f64]) -> [f64; 3] {
    [0, 1, 2].map(|i| v.get(i).copied().unwrap_or(0.0))
}

/// Demand exactly three values at `field`.
fn three(c: &mut Checker, field: &str, v: &[f64], what: &str) -> bool {
    if v.len() == 3 {
        true
    } else {
        c.fail(
            field,
            format!("has {} values", v.len()),
            format!("three values, one per leg ({what})"),
            "write e.g. [0.0, 120.0, 240.0]",
        );
        false
    }
}

impl GeometrySpec {
    pub fn geometry(&self) -> Geometry {
        Geometry {
            base_radius: self.base_radius,
            link_length: self.link_length,
            azimuths: arr3(&self.leg_azimuths_deg).map(f64::to_radians),
            zero: arr3(&self.actuator_zero_deg).map(f64::to_radians),
            theta_min: self.theta_min_deg.to_radians(),
            theta_max: self.theta_max_deg.to_radians(),
            plunge_min: self.plunge_min,
            plunge_max: self.plunge_max,
            char_length: self.characteristic_length.unwrap_or(self.base_radius),
        }
    }
}

/// A pose to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PoseSpec {
    /// Pointing and plunge (default plunge: the nominal one).
    Pointing {
        tilt_deg: f64,
        azimuth_deg: f64,
        #[serde(default)]
        plunge: Option<f64>,
    },
    /// Actuator readings (deg).
    Actuators { deg: Vec<f64> },
}

/// The workspace map over tilt × azimuth × plunge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceSpec {
    /// Tilt grid step (deg); tilts 0 .. 179.
    #[serde(default = "one")]
    pub tilt_step_deg: f64,
    /// Azimuth grid step (deg); azimuths 0 .. 359.
    #[serde(default = "one")]
    pub azimuth_step_deg: f64,
    /// Plunge levels, evenly over [plunge_min, plunge_max] (the nominal plunge is added).
    #[serde(default = "ten")]
    pub plunge_levels: usize,
}

fn one() -> f64 {
    1.0
}
fn ten() -> usize {
    10
}

/// A calendar date (UTC midnight), for the sun's direction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Date {
    pub year: i32,
    pub month: u32,
    pub day: u32,
}

/// Sun tracking over a circular orbit, the base normal along the orbit normal (the vehicle
/// holds the local-vertical/local-horizontal attitude).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SunSpec {
    pub altitude_km: f64,
    pub inclination_deg: f64,
    pub raan_deg: f64,
    /// The β angle (sun above the orbit plane). If absent, it follows from `date`.
    #[serde(default)]
    pub beta_deg: Option<f64>,
    #[serde(default)]
    pub date: Option<Date>,
    /// Samples per orbit.
    #[serde(default = "samples")]
    pub samples_per_orbit: usize,
    /// Plunge while tracking (default: nominal).
    #[serde(default)]
    pub plunge: Option<f64>,
    /// Actuator rate limit of the rate-limited follower (deg/s).
    #[serde(default = "rate_limit")]
    pub actuator_rate_limit_deg_s: f64,
}

fn samples() -> usize {
    720
}
fn rate_limit() -> f64 {
    1.0
}

/// The load case (kinetostatics).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Moment magnitude perpendicular to the pointing axis (lbf·ft; the report's 820).
    pub moment_lbf_ft: f64,
    /// A force on the distal centre, base frame (lbf).
    #[serde(default)]
    pub force_lbf: Vec<f64>,
    /// The tilt of the load sweep (deg; the report's 90), azimuth turning fully.
    #[serde(default = "ninety")]
    pub tilt_deg: f64,
    /// Plunge of the sweep (default: nominal).
    #[serde(default)]
    pub plunge: Option<f64>,
    /// Azimuth samples over the full turn.
    #[serde(default = "azimuths")]
    pub azimuth_samples: usize,
    /// The same load case over the whole workspace.
    #[serde(default)]
    pub workspace: Option<LoadMapSpec>,
    /// The actuator to check against the peak torques.
    #[serde(default)]
    pub actuator: Option<ActuatorSpec>,
}

/// Thrust from torques (report A 4.7.2, the joint as a thruster gimbal): recover the force
/// along the distal normal and the two moments perpendicular to it from the three measured
/// actuator torques, and map how well conditioned that is over tilt × azimuth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustSpec {
    /// The nominal thrust (lbf), along the pointing at the distal centre.
    #[serde(default = "hundred")]
    pub thrust_lbf: f64,
    /// Torque-measurement error: each torque off by up to this percentage of the largest.
    #[serde(default = "one")]
    pub torque_error_pct: f64,
    /// Map grid: tilts 0 .. max_tilt_deg by tilt_step_deg, azimuths 0 .. 359 by
    /// azimuth_step_deg.
    #[serde(default = "fifteen")]
    pub tilt_step_deg: f64,
    #[serde(default = "thirty")]
    pub azimuth_step_deg: f64,
    #[serde(default = "max_tilt")]
    pub max_tilt_deg: f64,
    /// Plunge of the map (default: nominal).
    #[serde(default)]
    pub plunge: Option<f64>,
}

fn hundred() -> f64 {
    100.0
}
fn fifteen() -> f64 {
    15.0
}
fn thirty() -> f64 {
    30.0
}
fn max_tilt() -> f64 {
    120.0
}

fn ninety() -> f64 {
    90.0
}

/// The load case over the whole workspace: tilt 0-179° × azimuth 0-359° × plunge levels
/// (evenly over the design's range, the sweep's plunge added), singularity-free poses only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadMapSpec {
    #[serde(default = "two")]
    pub tilt_step_deg: f64,
    #[serde(default = "five")]
    pub azimuth_step_deg: f64,
    #[serde(default = "seven")]
    pub plunge_levels: usize,
}

fn two() -> f64 {
    2.0
}
fn five() -> f64 {
    5.0
}
fn seven() -> usize {
    7
}

/// An actuator (motor + gear head) and its ratings, in the makers' units (N·m). The
/// gear-head output the motor can drive is motor torque × ratio × efficiency; the gear's own
/// limits are its rated (continuous), repeated-peak and momentary-peak output torques.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// What it is (e.g. "Maxon EC 90 flat + Harmonic Drive HDC-1M").
    pub name: String,
    /// Where each number comes from (datasheet, or "assumption: ...").
    #[serde(default)]
    pub source: String,
    /// Motor: largest continuous torque (N·m).
    pub motor_continuous_torque_nm: f64,
    /// Motor: stall (starting) torque at the nominal voltage (N·m).
    pub motor_stall_torque_nm: f64,
    /// Gear reduction ratio (output turns slower by this factor).
    pub gear_ratio: f64,
    /// Gear efficiency, a fraction in (0, 1].
    pub gear_efficiency: f64,
    /// Gear: rated output torque (continuous, N·m).
    pub gear_rated_torque_nm: f64,
    /// Gear: limit for repeated peak output torque (start/stop, N·m).
    pub gear_repeated_peak_torque_nm: f64,
    /// Gear: limit for momentary peak output torque (emergency, a few times in life, N·m).
    pub gear_momentary_peak_torque_nm: f64,
}
fn azimuths() -> usize {
    361
}

/// The TUI's operator tracking (joystick): rate steps, rate caps, the follower's limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorSpec {
    /// Pitch/yaw rate added per key press (deg/s).
    #[serde(default = "rate_step")]
    pub rate_step_deg_s: f64,
    /// Largest commanded pitch/yaw rate (deg/s).
    #[serde(default = "rate_cap")]
    pub rate_max_deg_s: f64,
    /// Plunge rate added per key press (length/s).
    #[serde(default)]
    pub plunge_rate_step: Option<f64>,
    /// Actuator rate limit of the follower (deg/s).
    #[serde(default = "op_rate_limit")]
    pub actuator_rate_limit_deg_s: f64,
    /// Tick of the follower (ms).
    #[serde(default = "tick")]
    pub tick_ms: u64,
}

fn rate_step() -> f64 {
    5.0
}
fn rate_cap() -> f64 {
    60.0
}
fn op_rate_limit() -> f64 {
    90.0
}
fn tick() -> u64 {
    33
}

impl Default for OperatorSpec {
    fn default() -> Self {
        OperatorSpec {
            rate_step_deg_s: rate_step(),
            rate_max_deg_s: rate_cap(),
            plunge_rate_step: None,
            actuator_rate_limit_deg_s: op_rate_limit(),
            tick_ms: tick(),
        }
    }
}

/// A spatial-joint scenario (`Joint(...)`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointScenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Where the design's numbers come from (estimates stated).
    #[serde(default)]
    pub source: String,
    pub length_unit: LengthUnit,
    pub geometry: GeometrySpec,
    /// Singularity margin: the smallest acceptable value of every measure (dexterity, leg,
    /// midplane, constraint) for a pose to count as singularity-free.
    #[serde(default = "margin")]
    pub singularity_margin: f64,
    #[serde(default)]
    pub poses: Vec<PoseSpec>,
    #[serde(default)]
    pub workspace: Option<WorkspaceSpec>,
    #[serde(default)]
    pub sun_tracking: Option<SunSpec>,
    #[serde(default)]
    pub loads: Option<LoadSpec>,
    #[serde(default)]
    pub thrust: Option<ThrustSpec>,
    #[serde(default)]
    pub operator: OperatorSpec,
}

fn margin() -> f64 {
    0.05
}

impl Validate for GeometrySpec {
    fn validate(&self, c: &mut Checker) {
        let r_ok = c.positive("base_radius", self.base_radius, "");
        let l_ok = c.positive("link_length", self.link_length, "");
        self.validate_legs(c);
        let lo = kinematics::ANGLE_LO.to_degrees();
        c.finite_in("theta_min_deg", self.theta_min_deg, lo, lo + 360.0, "deg");
        c.finite_in("theta_max_deg", self.theta_max_deg, lo, lo + 360.0, "deg");
        if self.theta_min_deg >= self.theta_max_deg {
            c.fail(
                "theta_max_deg",
                format!("is not above theta_min_deg ({})", self.theta_min_deg),
                "theta_min_deg < theta_max_deg",
                "",
            );
        }
        self.validate_plunge(c, r_ok && l_ok);
    }
}

impl GeometrySpec {
    /// The legs' azimuths (finite, at least 5° apart) and actuator zeros.
    fn validate_legs(&self, c: &mut Checker) {
        let az_ok = three(c, "leg_azimuths_deg", &self.leg_azimuths_deg, "deg");
        three(c, "actuator_zero_deg", &self.actuator_zero_deg, "deg");
        for (k, a) in self.leg_azimuths_deg.iter().enumerate() {
            c.at("leg_azimuths_deg", |c| {
                c.finite_in(&format!("[{k}]"), *a, -360.0, 360.0, "deg");
            });
        }
        for i in 0..3 {
            for j in (i + 1)..3 {
                if !az_ok {
                    break;
                }
                let d = kinematics::wrap_pi(
                    (self.leg_azimuths_deg[i] - self.leg_azimuths_deg[j]).to_radians(),
                )
                .abs()
                .to_degrees();
                if d < 5.0 {
                    c.fail(
                        &format!("leg_azimuths_deg[{j}]"),
                        format!(
                            "is {:.3}° from leg_azimuths_deg[{i}] ({}°): legs at coincident azimuths",
                            d, self.leg_azimuths_deg[i]
                        ),
                        "three azimuths at least 5° apart",
                        "the usual design has [0, 120, 240]",
                    );
                }
            }
        }
        for (k, a) in self.actuator_zero_deg.iter().enumerate() {
            c.at("actuator_zero_deg", |c| {
                c.finite_in(&format!("[{k}]"), *a, -360.0, 360.0, "deg");
            });
        }
    }

    /// The plunge range, the nominal plunge within it, and assembly: the links reach the
    /// top of the range and the home pose (tilt 0, nominal plunge) within the actuator
    /// limits. `sizes_ok`: base radius and link length passed (else only the signs are
    /// checked).
    fn validate_plunge(&self, c: &mut Checker, sizes_ok: bool) {
        let pmin = c.positive("plunge_min", self.plunge_min, "");
        let pmax = c.positive("plunge_max", self.plunge_max, "");
        let pnom = c.positive("plunge_nominal", self.plunge_nominal, "");
        if let Some(lc) = self.characteristic_length {
            c.positive("characteristic_length", lc, "");
        }
        if let Some(w) = self.working_radius {
            c.positive("working_radius", w, "");
        }
        if !(sizes_ok && pmin && pmax && pnom) {
            return;
        }
        if self.plunge_min > self.plunge_max {
            c.fail(
                "plunge_max",
                format!("is below plunge_min ({})", self.plunge_min),
                "plunge_min <= plunge_max",
                "",
            );
        }
        if self.plunge_nominal < self.plunge_min || self.plunge_nominal > self.plunge_max {
            c.fail(
                "plunge_nominal",
                format!(
                    "is {} outside [plunge_min, plunge_max] = [{}, {}]",
                    self.plunge_nominal, self.plunge_min, self.plunge_max
                ),
                "a plunge within the range",
                "",
            );
        }
        // Assembly: at zero tilt each leg reaches height h = P/2 only if h <= l.
        if self.plunge_max > 2.0 * self.link_length {
            c.fail(
                "plunge_max",
                format!(
                    "is {} but the links of length {} reach a plunge of at most 2·l = {}: the \
                     joint cannot assemble",
                    self.plunge_max,
                    self.link_length,
                    2.0 * self.link_length
                ),
                format!("plunge_max <= 2·link_length = {}", 2.0 * self.link_length),
                "lengthen the links or lower the plunge range",
            );
        } else if c.is_ok() {
            let g = self.geometry();
            let pose = Pose::from_angles(0.0, 0.0, self.plunge_nominal).expect("tilt 0");
            if let Err(e) = kinematics::inverse(&g, &pose, None) {
                c.fail(
                    "plunge_nominal",
                    format!("the home pose (tilt 0, nominal plunge) cannot assemble: {e}"),
                    "a home pose within reach and the actuator limits",
                    "check the link length and theta limits",
                );
            }
        }
    }
}

/// The sun-tracking study: orbit, beta angle (or the date it comes from), sampling.
fn validate_sun_tracking(c: &mut Checker, s: &SunSpec) {
    c.finite_in("altitude_km", s.altitude_km, 100.0, 100_000.0, "km");
    c.finite_in("inclination_deg", s.inclination_deg, 0.0, 180.0, "deg");
    c.finite_in("raan_deg", s.raan_deg, -360.0, 360.0, "deg");
    match (&s.beta_deg, &s.date) {
        (Some(b), _) => {
            c.finite_in("beta_deg", *b, -89.0, 89.0, "deg");
        }
        (None, Some(d)) => c.at("date", |c| {
            if !(1950..=2100).contains(&d.year) {
                c.fail("year", format!("is {}", d.year), "1950 to 2100", "");
            }
            if !(1..=12).contains(&d.month) {
                c.fail("month", format!("is {}", d.month), "1 to 12", "");
            }
            if !(1..=31).contains(&d.day) {
                c.fail("day", format!("is {}", d.day), "1 to 31", "");
            }
        }),
        (None, None) => c.fail(
            "beta_deg",
            "is missing and so is date",
            "beta_deg, or a date to compute it from",
            "write beta_deg: 0.0 for the report's case",
        ),
    }
    if !(8..=100_000).contains(&s.samples_per_orbit) {
        c.fail(
            "samples_per_orbit",
            format!("is {}", s.samples_per_orbit),
            "8 to 100000",
            "",
        );
    }
    if let Some(p) = s.plunge {
        c.positive("plunge", p, "");
    }
    c.positive(
        "actuator_rate_limit_deg_s",
        s.actuator_rate_limit_deg_s,
        "deg/s",
    );
}

/// The load study: the moment and force, the pose, the sampling, its map and actuator.
fn validate_loads(c: &mut Checker, l: &LoadSpec) {
    c.finite_in("moment_lbf_ft", l.moment_lbf_ft, 0.0, 1e9, "lbf·ft");
    if !l.force_lbf.is_empty() {
        three(c, "force_lbf", &l.force_lbf, "x, y, z in lbf");
    }
    for (j, f) in l.force_lbf.iter().enumerate() {
        c.at("force_lbf", |c| {
            c.finite_in(&format!("[{j}]"), *f, -1e9, 1e9, "lbf");
        });
    }
    validate_tilt(c, "tilt_deg", l.tilt_deg);
    if let Some(p) = l.plunge {
        c.positive("plunge", p, "");
    }
    if !(2..=100_000).contains(&l.azimuth_samples) {
        c.fail(
            "azimuth_samples",
            format!("is {}", l.azimuth_samples),
            "2 to 100000",
            "",
        );
    }
    if let Some(w) = &l.workspace {
        c.at("workspace", |c| {
            c.finite_in("tilt_step_deg", w.tilt_step_deg, 0.5, 45.0, "deg");
            c.finite_in("azimuth_step_deg", w.azimuth_step_deg, 0.5, 90.0, "deg");
            if w.plunge_levels == 0 || w.plunge_levels > 50 {
                c.fail(
                    "plunge_levels",
                    format!("is {}", w.plunge_levels),
                    "1 to 50",
                    "",
                );
            }
        });
    }
    if let Some(a) = &l.actuator {
        c.at("actuator", |c| a.validate(c));
    }
}

fn validate_tilt(c: &mut Checker, field: &str, tilt: f64) {
    if tilt.is_finite() && (tilt - 180.0).abs() < 1e-9 {
        c.fail(
            field,
            "is 180: the midplane (normal (ẑ + p)/|ẑ + p|) is undefined",
            "a tilt in [0, 180) deg",
            "the joint cannot point straight back at its base",
        );
    } else {
        c.finite_in(field, tilt, 0.0, 179.999, "deg");
    }
}

impl Validate for JointScenario {
    fn validate(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail("name", "is empty", "a name", "");
        }
        c.at("geometry", |c| self.geometry.validate(c));
        c.finite_in("singularity_margin", self.singularity_margin, 0.0, 0.9, "");
        for (k, p) in self.poses.iter().enumerate() {
            c.at(&format!("poses[{k}]"), |c| match p {
                PoseSpec::Pointing {
                    tilt_deg,
                    azimuth_deg,
                    plunge,
                } => {
                    validate_tilt(c, "tilt_deg", *tilt_deg);
                    c.finite_in("azimuth_deg", *azimuth_deg, -360.0, 720.0, "deg");
                    if let Some(p) = plunge {
                        c.positive("plunge", *p, "");
                    }
                }
                PoseSpec::Actuators { deg } => {
                    three(c, "deg", deg, "actuator readings, deg");
                    for (j, a) in deg.iter().enumerate() {
                        c.at("deg", |c| {
                            c.finite_in(&format!("[{j}]"), *a, -360.0, 360.0, "deg");
                        });
                    }
                }
            });
        }
        if let Some(w) = &self.workspace {
            c.at("workspace", |c| {
                c.finite_in("tilt_step_deg", w.tilt_step_deg, 0.1, 45.0, "deg");
                c.finite_in("azimuth_step_deg", w.azimuth_step_deg, 0.1, 90.0, "deg");
                if w.plunge_levels == 0 || w.plunge_levels > 100 {
                    c.fail(
                        "plunge_levels",
                        format!("is {}", w.plunge_levels),
                        "1 to 100",
                        "",
                    );
                }
            });
        }
        if let Some(s) = &self.sun_tracking {
            c.at("sun_tracking", |c| validate_sun_tracking(c, s));
        }
        if let Some(l) = &self.loads {
            c.at("loads", |c| validate_loads(c, l));
        }
        if let Some(t) = &self.thrust {
            c.at("thrust", |c| {
                c.finite_in("thrust_lbf", t.thrust_lbf, 1e-6, 1e9, "lbf");
                c.finite_in("torque_error_pct", t.torque_error_pct, 1e-6, 50.0, "%");
                c.finite_in("tilt_step_deg", t.tilt_step_deg, 0.5, 90.0, "deg");
                c.finite_in("azimuth_step_deg", t.azimuth_step_deg, 0.5, 180.0, "deg");
                validate_tilt(c, "max_tilt_deg", t.max_tilt_deg);
                if let Some(p) = t.plunge {
                    c.positive("plunge", p, "");
                }
            });
        }
        c.at("operator", |c| {
            let o = &self.operator;
            c.positive("rate_step_deg_s", o.rate_step_deg_s, "deg/s");
            c.positive("rate_max_deg_s", o.rate_max_deg_s, "deg/s");
            if let Some(p) = o.plunge_rate_step {
                c.positive("plunge_rate_step", p, "");
            }
            c.positive(
                "actuator_rate_limit_deg_s",
                o.actuator_rate_limit_deg_s,
                "deg/s",
            );
            if !(5..=1000).contains(&o.tick_ms) {
                c.fail("tick_ms", format!("is {}", o.tick_ms), "5 to 1000 ms", "");
            }
        });
    }
}

impl Validate for ActuatorSpec {
    fn validate(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail("name", "is empty", "the motor and gear, by name", "");
        }
        let cont = c.positive(
            "motor_continuous_torque_nm",
            self.motor_continuous_torque_nm,
            "N·m",
        );
        let stall = c.positive("motor_stall_torque_nm", self.motor_stall_torque_nm, "N·m");
        if cont && stall && self.motor_continuous_torque_nm > self.motor_stall_torque_nm {
            c.fail(
                "motor_stall_torque_nm",
                format!(
                    "is {} N·m, below the continuous torque ({} N·m)",
                    self.motor_stall_torque_nm, self.motor_continuous_torque_nm
                ),
                "motor_continuous_torque_nm <= motor_stall_torque_nm",
                "the stall torque is the motor's largest; check the two are not swapped",
            );
        }
        c.finite_in("gear_ratio", self.gear_ratio, 1.0, 10_000.0, "");
        if self.gear_efficiency.is_finite() && self.gear_efficiency > 1.0 {
            c.fail(
                "gear_efficiency",
                format!("is {}", self.gear_efficiency),
                "a fraction in (0, 1]",
                format!(
                    "write {} for {} %",
                    self.gear_efficiency / 100.0,
                    self.gear_efficiency
                ),
            );
        } else if !(self.gear_efficiency.is_finite() && self.gear_efficiency > 0.0) {
            c.fail(
                "gear_efficiency",
                format!("is {}", self.gear_efficiency),
                "a fraction in (0, 1]",
                "",
            );
        }
        let r = c.positive("gear_rated_torque_nm", self.gear_rated_torque_nm, "N·m");
        let p = c.positive(
            "gear_repeated_peak_torque_nm",
            self.gear_repeated_peak_torque_nm,
            "N·m",
        );
        let m = c.positive(
            "gear_momentary_peak_torque_nm",
            self.gear_momentary_peak_torque_nm,
            "N·m",
        );
        if r && p && self.gear_rated_torque_nm > self.gear_repeated_peak_torque_nm {
            c.fail(
                "gear_repeated_peak_torque_nm",
                format!(
                    "is {} N·m, below the rated torque ({} N·m)",
                    self.gear_repeated_peak_torque_nm, self.gear_rated_torque_nm
                ),
                "rated <= repeated peak <= momentary peak",
                "",
            );
        }
        if p && m && self.gear_repeated_peak_torque_nm > self.gear_momentary_peak_torque_nm {
            c.fail(
                "gear_momentary_peak_torque_nm",
                format!(
                    "is {} N·m, below the repeated peak ({} N·m)",
                    self.gear_momentary_peak_torque_nm, self.gear_repeated_peak_torque_nm
                ),
                "rated <= repeated peak <= momentary peak",
                "",
            );
        }
    }
}
