//! Operator tracking: a joystick commands pitch (tilt), yaw (azimuth) and plunge rates; the
//! command integrates them, stops at the edge of the singularity-free workspace, and the
//! actuators follow its inverse kinematics (branch by continuity) at a limited rate.
//!
//! Terminals send presses and repeats, not releases, so a press nudges a rate by one step
//! and a stop zeroes all three. Or the operator gives a target pose (tilt, azimuth, plunge)
//! and the command flies to it in a straight line of (tilt, azimuth, plunge) at the rate
//! cap. Where the command stops short, [`Operator::stop`] names the limit: an actuator at
//! its range end, a singularity measure under the margin, a leg out of reach, the plunge
//! range. Pure and deterministic: the TUI calls [`Operator::step`]
//! with the tick's dt; a test can do the same.

use super::kinematics::{self, Geometry, Pose};
use super::scenario::OperatorSpec;
use super::tracking::rate_limited_step;

use std::f64::consts::TAU;

/// The first measure under the margin, as a [`Limit`] (in the order that usually binds:
/// constraint, leg, midplane, dexterity).
fn singular(g: &Geometry, th: &[f64; 3], pose: &Pose, margin: f64) -> Result<(), Limit> {
    let m = kinematics::measures(g, th, pose);
    for (measure, value) in [
        ("constraint", m.constraint),
        ("leg", m.leg),
        ("midplane", m.midplane),
        ("dexterity", m.dexterity),
    ] {
        if value < margin {
            return Err(Limit::Singularity {
                measure,
                value,
                margin,
            });
        }
    }
    Ok(())
}

/// Which rate a key nudges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    Pitch,
    Yaw,
    Plunge,
}

/// Why the command stopped: the limit a step would have crossed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// Leg `leg` (0-based) would need θ beyond its actuator range (`theta_deg`, model angle).
    ActuatorRange { leg: usize, theta_deg: f64 },
    /// Leg `leg` cannot reach the midplane (|C/ρ| > 1).
    LegReach { leg: usize },
    /// A singularity measure would fall under the margin.
    Singularity {
        measure: &'static str,
        value: f64,
        margin: f64,
    },
    /// The plunge would leave the design's range.
    PlungeRange { plunge: f64 },
    /// Tilt 180°: no midplane.
    Undefined,
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Limit::ActuatorRange { leg, theta_deg } => write!(
                f,
                "actuator {} at its range end (would need θ {theta_deg:.1}°)",
                leg + 1
            ),
            Limit::LegReach { leg } => write!(f, "leg {} out of reach", leg + 1),
            Limit::Singularity {
                measure,
                value,
                margin,
            } => write!(f, "{measure} measure {value:.3} under the margin {margin}"),
            Limit::PlungeRange { plunge } => write!(f, "plunge {plunge:.4} outside its range"),
            Limit::Undefined => write!(f, "tilt 180°: no midplane"),
        }
    }
}

impl From<kinematics::Unreachable> for Limit {
    fn from(u: kinematics::Unreachable) -> Limit {
        match u {
            kinematics::Unreachable::LegTooShort { leg, .. } => Limit::LegReach { leg },
            kinematics::Unreachable::ActuatorLimit { leg, theta_deg } => {
                Limit::ActuatorRange { leg, theta_deg }
            }
            kinematics::Unreachable::PlungeRange { plunge } => Limit::PlungeRange { plunge },
            kinematics::Unreachable::Undefined => Limit::Undefined,
        }
    }
}

/// Where the command stopped and why (kept until the operator moves again).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// The axis that was moving (None: flying to a target).
    pub axis: Option<Axis>,
    pub limit: Limit,
}

/// A target pose: tilt, azimuth (rad) and plunge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    pub tilt: f64,
    pub azimuth: f64,
    pub plunge: f64,
}

/// The joystick and the joint following it.
#[derive(Clone, Debug, PartialEq)]
pub struct Operator {
    pub geometry: Geometry,
    pub spec: OperatorSpec,
    pub margin: f64,
    /// Commanded tilt, azimuth (rad) and plunge.
    pub tilt: f64,
    pub azimuth: f64,
    pub plunge: f64,
    /// Rates: tilt and azimuth (rad/s), plunge (length/s).
    pub rates: [f64; 3],
    /// Commanded actuator angles (IK of the command) and the follower's.
    pub command: [f64; 3],
    pub theta: [f64; 3],
    /// The last step stopped the command at the workspace edge.
    pub at_edge: bool,
    /// The last stop and its limit, kept until the next nudge, target or home.
    pub stop: Option<Stop>,
    /// The pose the command is flying to, if any.
    pub target: Option<Target>,
    /// Simulated seconds followed.
    pub time_s: f64,
}

/// The follower has converged when every actuator is within this of its command (rad).
pub const SETTLED_RAD: f64 = 1e-9;

impl Operator {
    /// Start at the home pose (tilt 0) at `plunge`. None if it is out of reach.
    pub fn new(
        geometry: Geometry,
        spec: OperatorSpec,
        margin: f64,
        plunge: f64,
    ) -> Option<Operator> {
        let pose = Pose::from_angles(0.0, 0.0, plunge)?;
        let theta = kinematics::reach(&geometry, &pose, None).ok()?;
        Some(Operator {
            geometry,
            spec,
            margin,
            tilt: 0.0,
            azimuth: 0.0,
            plunge,
            rates: [0.0; 3],
            command: theta,
            theta,
            at_edge: false,
            stop: None,
            target: None,
            time_s: 0.0,
        })
    }

    fn plunge_step(&self) -> f64 {
        self.spec
            .plunge_rate_step
            .unwrap_or(0.02 * (self.geometry.plunge_max - self.geometry.plunge_min).max(1e-9))
    }

    /// A key press: nudge one rate by ±1 step (capped).
    pub fn nudge(&mut self, axis: Axis, sign: f64) {
        let (k, step, cap) = match axis {
            Axis::Pitch => (
                0,
                self.spec.rate_step_deg_s.to_radians(),
                self.spec.rate_max_deg_s.to_radians(),
            ),
            Axis::Yaw => (
                1,
                self.spec.rate_step_deg_s.to_radians(),
                self.spec.rate_max_deg_s.to_radians(),
            ),
            Axis::Plunge => (2, self.plunge_step(), 10.0 * self.plunge_step()),
        };
        self.stop = None;
        self.target = None;
        let r = (self.rates[k] + sign * step).clamp(-cap, cap);
        // Snap near-zero sums to exactly zero (so idle means idle).
        self.rates[k] = if r.abs() < 1e-12 * step { 0.0 } else { r };
    }

    /// The stop key: every rate to zero (the follower still settles).
    pub fn halt(&mut self) {
        self.rates = [0.0; 3];
        self.target = None;
    }

    /// Fly the command to a target pose (tilt and azimuth in degrees). Refused, with the
    /// limit, when the target itself is not usable; otherwise the rates are zeroed and
    /// [`Operator::step`] moves the command there at the rate cap.
    pub fn fly_to(&mut self, tilt_deg: f64, azimuth_deg: f64, plunge: f64) -> Result<(), Limit> {
        let (t, a) = (
            tilt_deg.to_radians(),
            azimuth_deg.to_radians().rem_euclid(TAU),
        );
        let pose = Pose::from_angles(t, a, plunge).ok_or(Limit::Undefined)?;
        // The target's usability on its own (the knee-out branch, no continuity).
        let th = kinematics::reach(&self.geometry, &pose, None)?;
        singular(&self.geometry, &th, &pose, self.margin)?;
        self.rates = [0.0; 3];
        self.stop = None;
        self.target = Some(Target {
            tilt: t,
            azimuth: a,
            plunge,
        });
        Ok(())
    }

    /// Something moves: a rate is set, a target is pending or the follower has not settled.
    pub fn moving(&self) -> bool {
        self.target.is_some()
            || self.rates.iter().any(|r| *r != 0.0)
            || (0..3)
                .any(|i| kinematics::wrap_pi(self.command[i] - self.theta[i]).abs() > SETTLED_RAD)
    }

    /// Is the command pose usable (reachable and singularity-free with the margin)? If not,
    /// the limit it crosses.
    fn usable(&self, tilt: f64, azimuth: f64, plunge: f64) -> Result<[f64; 3], Limit> {
        let pose = Pose::from_angles(tilt, azimuth, plunge).ok_or(Limit::Undefined)?;
        let th = kinematics::reach(&self.geometry, &pose, Some(&self.command))?;
        singular(&self.geometry, &th, &pose, self.margin)?;
        Ok(th)
    }

    /// One step of the flight to the target: the remaining (tilt, azimuth the short way,
    /// plunge) scaled so the faster of the angular and plunge rates is at its cap.
    fn fly(&mut self, dt: f64) {
        let Some(tg) = self.target else { return };
        if dt <= 0.0 || dt.is_nan() {
            return;
        }
        let d = [
            tg.tilt - self.tilt,
            kinematics::wrap_pi(tg.azimuth - self.azimuth),
            tg.plunge - self.plunge,
        ];
        let w = self.spec.rate_max_deg_s.to_radians() * dt;
        let pv = 10.0 * self.plunge_step() * dt;
        let k = (d[0]
            .abs()
            .max(d[1].abs() * self.tilt.sin().max(tg.tilt.sin()))
            / w)
            .max(d[2].abs() / pv);
        let (t, a, p, done) = if k <= 1.0 {
            (tg.tilt, tg.azimuth, tg.plunge, true)
        } else {
            (
                self.tilt + d[0] / k,
                (self.azimuth + d[1] / k).rem_euclid(TAU),
                self.plunge + d[2] / k,
                false,
            )
        };
        match self.usable(t, a, p) {
            Ok(th) => {
                self.tilt = t;
                self.azimuth = a;
                self.plunge = p;
                self.command = th;
                if done {
                    self.target = None;
                }
            }
            Err(limit) => {
                self.target = None;
                self.at_edge = true;
                self.stop = Some(Stop { axis: None, limit });
            }
        }
    }

    /// Advance by `dt` seconds: integrate the rates (a step that would leave the usable
    /// workspace is refused for that axis, which then stops), then move the actuators toward
    /// the command at the rate limit.
    pub fn step(&mut self, dt: f64) {
        self.at_edge = false;
        self.fly(dt);
        for k in 0..3 {
            if self.rates[k] == 0.0 {
                continue;
            }
            let (mut t, mut a, mut p) = (self.tilt, self.azimuth, self.plunge);
            match k {
                0 => t += self.rates[0] * dt,
                1 => a += self.rates[1] * dt,
                _ => p += self.rates[2] * dt,
            }
            if t < 0.0 {
                // Through the pole: tilt stays positive, the azimuth flips.
                t = -t;
                a += std::f64::consts::PI;
                self.rates[0] = -self.rates[0];
            }
            a = a.rem_euclid(std::f64::consts::TAU);
            match self.usable(t, a, p) {
                Ok(th) => {
                    self.tilt = t;
                    self.azimuth = a;
                    self.plunge = p;
                    self.command = th;
                }
                Err(limit) => {
                    self.rates[k] = 0.0;
                    self.at_edge = true;
                    self.stop = Some(Stop {
                        axis: Some([Axis::Pitch, Axis::Yaw, Axis::Plunge][k]),
                        limit,
                    });
                }
            }
        }
        let max_step = self.spec.actuator_rate_limit_deg_s.to_radians() * dt;
        self.theta = rate_limited_step(&self.theta, &self.command, max_step).map(kinematics::wrap);
        self.time_s += dt;
    }

    /// The follower's pose (forward kinematics of the actuators).
    pub fn pose(&self) -> Option<Pose> {
        kinematics::forward(&self.geometry, &self.theta).ok()
    }

    /// Angle between the follower's pointing and the command (rad).
    pub fn lag(&self) -> f64 {
        let cmd = kinematics::pointing_from_angles(self.tilt, self.azimuth);
        self.pose().map_or(f64::NAN, |p| p.pointing().angle(&cmd))
    }
}
