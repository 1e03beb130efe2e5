//! Sun tracking over a circular orbit.
//!
//! The vehicle holds the local-vertical/local-horizontal attitude and the joint's base
//! normal lies along the orbit normal. In that frame the (inertially fixed) sun turns once
//! per orbit about the base normal at the sun's elevation β above the orbit plane: with u
//! the orbit angle from orbit noon, s = (cos β·cos u, −cos β·sin u, sin β). The commanded
//! pointing is s, so the tilt is 90° − β and the azimuth turns fully each orbit (β = 0 is the
//! report's "pitched to 90 degrees while rotating fully").
//!
//! - β from a date: the sun's right ascension and declination by the Astronomical
//!   Almanac's low-precision formulas (≈0.01°), then
//!   sin β = cos δ·sin i·sin(Ω − α) + sin δ·cos i.
//! - Eclipse: cylindrical Earth shadow (in shadow when r·ŝ < 0 and |r × ŝ| < R_E); per
//!   orbit the fraction is (1/π)·acos(√(1 − (R_E/r)²)/cos β) when |β| < asin(R_E/r).
//! - The joint keeps tracking through eclipse (ready at sunrise); pointing errors are
//!   quoted in sunlight.
//! - The follower: actuators commanded at every sample with the inverse kinematics of the
//!   sun direction (zero-order hold, one sample of latency), moving at most at the rate
//!   limit (all three scaled together, so the joint-space path is straight).

use serde::{Deserialize, Serialize};

use super::kinematics::{self, Geometry, Pose, V3};
use super::scenario::{Date, SunSpec};
use crate::check::CheckLine;

/// Earth's gravitational parameter (km³/s², EGM96/WGS-84).
pub const MU_EARTH_KM3_S2: f64 = 398_600.441_8;
/// Earth's equatorial radius (km, WGS-84).
pub const EARTH_RADIUS_KM: f64 = 6_378.137;

/// One sample of the orbit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackSample {
    pub t_s: f64,
    /// Orbit angle from orbit noon (deg).
    pub u_deg: f64,
    /// Sun direction in the base frame.
    pub sun: [f64; 3],
    pub eclipse: bool,
    pub reachable: bool,
    /// Commanded actuator readings from the inverse kinematics (deg).
    pub actuator_deg: [f64; 3],
    /// Their rates from the Jacobian (deg/s).
    pub rate_deg_s: [f64; 3],
    /// The rate-limited follower's readings (deg).
    pub follower_deg: [f64; 3],
    /// Angle between the follower's pointing and the sun (deg).
    pub pointing_error_deg: f64,
    pub dexterity: f64,
}

/// The tracking study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingResult {
    pub altitude_km: f64,
    pub inclination_deg: f64,
    pub raan_deg: f64,
    pub beta_deg: f64,
    /// "given" or "from <date>".
    pub beta_source: String,
    pub period_s: f64,
    /// Eclipse fraction of the orbit: closed form, and counted over the samples.
    pub eclipse_fraction: f64,
    pub eclipse_fraction_sampled: f64,
    pub plunge: f64,
    pub tilt_deg: f64,
    pub samples: Vec<TrackSample>,
    pub all_reachable: bool,
    pub min_dexterity: f64,
    /// Per actuator: [min, max] reading over the orbit (deg).
    pub actuator_range_deg: [[f64; 2]; 3],
    /// Per actuator: largest |rate| (deg/s).
    pub max_rate_deg_s: [f64; 3],
    /// Per actuator: net rotation over one orbit (deg; 0 = it only oscillates, ±360 = it
    /// wraps once).
    pub net_turn_deg: [f64; 3],
    pub wraps: bool,
    /// Samples of the orbit out of reach (the actuators cannot follow it there).
    pub unreachable_samples: usize,
    /// What the actuators do over the orbit, from the above.
    pub motion: Motion,
    pub rate_limit_deg_s: f64,
    /// Largest follower pointing error in sunlight (deg).
    pub max_pointing_error_deg: f64,
    /// Where the mechanism goes over the orbit (length unit of the geometry).
    pub envelope: Envelope,
}

/// The space the mechanism sweeps over the orbit (reachable samples), in the geometry's
/// length unit, base frame (base plane z = 0, axis = ẑ through the base centre).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// Lowest knee (leg midpoint) height; negative: below the base plane.
    pub knee_lowest_z: f64,
    /// Orbit angle (deg) and leg (0-based) of it.
    pub knee_lowest_u_deg: f64,
    pub knee_lowest_leg: usize,
    /// Largest distance from the base axis of any point of the mechanism (knees, distal
    /// joints, distal plate rim), and which part.
    pub max_radius: f64,
    pub max_radius_part: String,
    pub max_radius_u_deg: f64,
    /// Largest distance from the axis of the distal centre (its lateral reach).
    pub centre_lateral_reach: f64,
    /// The working radius checked against (the scenario's), if any.
    pub working_radius: Option<f64>,
}

impl Envelope {
    /// The knees dip below the base plane.
    pub fn below_base(&self) -> bool {
        self.knee_lowest_z < 0.0
    }
    /// Some part leaves the working-radius cylinder.
    pub fn outside_working_radius(&self) -> bool {
        self.working_radius.is_some_and(|w| self.max_radius > w)
    }
    /// Take in one pose at orbit angle `u_deg`.
    fn offer(&mut self, g: &Geometry, theta: &[f64; 3], pose: &Pose, u_deg: f64) {
        let m = g.midpoints(theta);
        for (i, k) in m.iter().enumerate() {
            if k.z < self.knee_lowest_z {
                self.knee_lowest_z = k.z;
                self.knee_lowest_u_deg = u_deg;
                self.knee_lowest_leg = i;
            }
        }
        let mut far = |r: f64, part: &str| {
            if r > self.max_radius {
                self.max_radius = r;
                self.max_radius_part = part.to_string();
                self.max_radius_u_deg = u_deg;
            }
        };
        for (i, k) in m.iter().enumerate() {
            far(k.xy().norm(), &format!("knee {}", i + 1));
        }
        for (i, leg) in g.legs().iter().enumerate() {
            far(
                pose.mirror(&leg.base).xy().norm(),
                &format!("distal joint {}", i + 1),
            );
        }
        // The distal plate's rim (radius r_b), 72 points.
        for k in 0..72 {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            let x = pose.mirror(&(V3::new(a.cos(), a.sin(), 0.0) * g.base_radius));
            far(x.xy().norm(), "distal plate rim");
        }
        self.centre_lateral_reach = self.centre_lateral_reach.max(pose.centre().xy().norm());
    }
}

/// What the actuators do over one orbit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Motion {
    /// Every sample reachable and every net turn zero: each actuator oscillates and returns.
    Returns,
    /// Every sample reachable and some actuator turns a full turn or more (cable wrap).
    Wraps,
    /// Part of the orbit is out of reach: the actuators cannot follow it, so the path is not
    /// closed and the net turns (over the reachable arcs, joined across the gaps) say nothing
    /// about oscillating or wrapping.
    Interrupted,
}

impl Motion {
    /// One line for people.
    pub fn describe(&self) -> &'static str {
        match self {
            Motion::Returns => "no actuator wraps: each oscillates and returns (net turn 0)",
            Motion::Wraps => "an actuator WRAPS (net turn of a full turn or more per orbit)",
            Motion::Interrupted => {
                "part of the orbit is OUT OF REACH: the actuators cannot follow it, so no claim of oscillating or wrapping"
            }
        }
    }
}

/// Julian date at 0h UTC of a calendar date ([`crate::sun::julian_date`]).
pub fn julian_date(d: &Date) -> f64 {
    crate::sun::julian_date(d.year, d.month, d.day)
}

pub use crate::sun::{beta_angle, sun_ra_dec};

/// Sun direction in the base frame at orbit angle u from orbit noon.
pub fn sun_in_base(beta: f64, u: f64) -> V3 {
    let (sb, cb) = beta.sin_cos();
    let (su, cu) = u.sin_cos();
    V3::new(cb * cu, -cb * su, sb)
}

/// In the cylindrical shadow at orbit angle u (radius r_km).
pub fn in_eclipse(beta: f64, u: f64, r_km: f64) -> bool {
    let c = beta.cos() * u.cos();
    c < 0.0 && r_km * r_km * (1.0 - c * c) < EARTH_RADIUS_KM * EARTH_RADIUS_KM
}

/// Eclipse fraction of a circular orbit (closed form).
pub fn eclipse_fraction(beta: f64, r_km: f64) -> f64 {
    let x = (1.0 - (EARTH_RADIUS_KM / r_km).powi(2)).sqrt() / beta.cos().abs();
    if x >= 1.0 {
        0.0
    } else {
        x.acos() / std::f64::consts::PI
    }
}

/// Move `from` toward `to` by at most `max_step` (rad) on the largest axis, all scaled.
pub fn rate_limited_step(from: &[f64; 3], to: &[f64; 3], max_step: f64) -> [f64; 3] {
    let d = [0, 1, 2].map(|i| kinematics::wrap_pi(to[i] - from[i]));
    let big = d.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let k = if big > max_step { max_step / big } else { 1.0 };
    [0, 1, 2].map(|i| from[i] + d[i] * k)
}

/// Track the sun over one orbit; `working_radius` (the scenario's) is what the envelope is
/// checked against.
pub fn track(
    g: &Geometry,
    s: &SunSpec,
    plunge_nominal: f64,
    working_radius: Option<f64>,
) -> TrackingResult {
    let r_km = EARTH_RADIUS_KM + s.altitude_km;
    let period = std::f64::consts::TAU * (r_km.powi(3) / MU_EARTH_KM3_S2).sqrt();
    let (beta, source) = match (s.beta_deg, &s.date) {
        (Some(b), _) => (b.to_radians(), "given".to_string()),
        (None, Some(d)) => {
            let (ra, dec) = sun_ra_dec(julian_date(d));
            (
                beta_angle(
                    s.inclination_deg.to_radians(),
                    s.raan_deg.to_radians(),
                    ra,
                    dec,
                ),
                format!("from {:04}-{:02}-{:02} 0h UTC", d.year, d.month, d.day),
            )
        }
        (None, None) => (0.0, "default 0".into()),
    };
    let plunge = s.plunge.unwrap_or(plunge_nominal);
    let n = s.samples_per_orbit;
    let dt = period / n as f64;
    let rate = std::f64::consts::TAU / period;
    let max_step = s.actuator_rate_limit_deg_s.to_radians() * dt;
    let mut samples = Vec::with_capacity(n + 1);
    let mut prev: Option<[f64; 3]> = None;
    let mut follower: Option<[f64; 3]> = None;
    let mut cmd_prev: Option<[f64; 3]> = None;
    let mut unwrapped = [0.0_f64; 3];
    let mut start = [0.0_f64; 3];
    let mut range = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
    let mut max_rate = [0.0_f64; 3];
    let mut all_reachable = true;
    let mut min_dex = f64::INFINITY;
    let mut max_err = 0.0_f64;
    let mut eclipsed = 0usize;
    let mut envelope = Envelope {
        knee_lowest_z: f64::INFINITY,
        working_radius,
        ..Envelope::default()
    };
    for k in 0..=n {
        let t = k as f64 * dt;
        let u = rate * t;
        let sun = sun_in_base(beta, u);
        let eclipse = in_eclipse(beta, u, r_km);
        if eclipse && k < n {
            eclipsed += 1;
        }
        let pose = Pose::from_pointing(&sun, plunge);
        let solved = pose.and_then(|p| {
            kinematics::reach(g, &p, prev.as_ref())
                .ok()
                .map(|th| (p, th))
        });
        let mut sample = TrackSample {
            t_s: t,
            u_deg: u.to_degrees(),
            sun: [sun.x, sun.y, sun.z],
            eclipse,
            reachable: solved.is_some(),
            actuator_deg: [f64::NAN; 3],
            rate_deg_s: [f64::NAN; 3],
            follower_deg: [f64::NAN; 3],
            pointing_error_deg: f64::NAN,
            dexterity: f64::NAN,
        };
        match solved {
            None => all_reachable = false,
            Some((pose, theta)) => {
                let pdot = V3::new(-beta.cos() * u.sin(), -beta.cos() * u.cos(), 0.0) * rate;
                let omega = kinematics::omega_from_pointing_rate(&pose, &pdot);
                let rates = kinematics::actuator_rates(g, &theta, &pose, &omega, 0.0);
                let reading = g.readings(&theta);
                for i in 0..3 {
                    match prev {
                        None => {
                            unwrapped[i] = reading[i];
                            start[i] = reading[i];
                        }
                        Some(p) => unwrapped[i] += kinematics::wrap_pi(theta[i] - p[i]),
                    }
                    range[i][0] = range[i][0].min(reading[i].to_degrees());
                    range[i][1] = range[i][1].max(reading[i].to_degrees());
                    max_rate[i] = max_rate[i].max(rates[i].abs().to_degrees());
                }
                let m = kinematics::measures(g, &theta, &pose);
                min_dex = min_dex.min(m.dexterity);
                envelope.offer(g, &theta, &pose, u.to_degrees());
                // Follower: commanded with the previous sample's solution (one sample late).
                let f = match (follower, cmd_prev) {
                    (Some(f), Some(c)) => rate_limited_step(&f, &c, max_step),
                    _ => theta,
                };
                follower = Some(f);
                cmd_prev = Some(theta);
                let err = kinematics::forward(g, &f)
                    .map(|fp| fp.pointing().angle(&sun).to_degrees())
                    .unwrap_or(f64::NAN);
                if !eclipse {
                    max_err = max_err.max(err);
                }
                sample.actuator_deg = reading.map(f64::to_degrees);
                sample.rate_deg_s = rates.map(f64::to_degrees);
                sample.follower_deg = g.readings(&f).map(f64::to_degrees);
                sample.pointing_error_deg = err;
                sample.dexterity = m.dexterity;
                prev = Some(theta);
            }
        }
        samples.push(sample);
    }
    let net = [0, 1, 2].map(|i| (unwrapped[i] - start[i]).to_degrees());
    let unreachable_samples = samples.iter().filter(|s| !s.reachable).count();
    let wraps = all_reachable && net.iter().any(|x| x.abs() > 180.0);
    let motion = if !all_reachable {
        Motion::Interrupted
    } else if wraps {
        Motion::Wraps
    } else {
        Motion::Returns
    };
    TrackingResult {
        altitude_km: s.altitude_km,
        inclination_deg: s.inclination_deg,
        raan_deg: s.raan_deg,
        beta_deg: beta.to_degrees(),
        beta_source: source,
        period_s: period,
        eclipse_fraction: eclipse_fraction(beta, r_km),
        eclipse_fraction_sampled: eclipsed as f64 / n as f64,
        plunge,
        tilt_deg: 90.0 - beta.to_degrees(),
        samples,
        all_reachable,
        min_dexterity: if min_dex.is_finite() { min_dex } else { 0.0 },
        actuator_range_deg: range,
        max_rate_deg_s: max_rate,
        net_turn_deg: net,
        wraps,
        unreachable_samples,
        motion,
        rate_limit_deg_s: s.actuator_rate_limit_deg_s,
        max_pointing_error_deg: max_err,
        envelope,
    }
}

/// The report's tracking claim: the wrist pitched to 90° while rotating fully; and, with a
/// working radius, Table 10's working volume over the same orbit (`unit`: the length unit's
/// label).
pub fn claims(t: &TrackingResult, unit: &str) -> Vec<CheckLine> {
    let reach =
        t.samples.iter().filter(|s| s.reachable).count() as f64 / t.samples.len().max(1) as f64;
    let mut out = vec![CheckLine::at_least(
        &format!(
            "sun tracking at tilt {:.1}° (β {:.1}°): fraction of the orbit reachable",
            t.tilt_deg, t.beta_deg
        ),
        reach,
        1.0,
        "",
        "report A 4.7.1: \"wrist pitched to 90 degrees while rotating fully\"",
    )];
    let e = &t.envelope;
    if let Some(w) = e.working_radius {
        out.push(CheckLine::at_most(
            &format!(
                "sun tracking: farthest point of the mechanism from the base axis ({} at u {:.1}°)",
                e.max_radius_part, e.max_radius_u_deg
            ),
            e.max_radius,
            w,
            unit,
            "report Table 10: \"Working Volume 5.5 inch radius cylinder\"",
        ));
    }
    out
}
