//! Operator tracking: a joystick commands pitch (tilt), yaw (azimuth) and plunge rates; the
//! command integrates them, stops at the edge of the singularity-free workspace, and the
//! actuators follow its inverse kinematics (branch by continuity) at a limited rate.
//!
//! Terminals send presses and repeats, not releases, so a press nudges a rate by one step
//! and a stop zeroes all three. Pure and deterministic: the TUI calls [`Operator::step`]
//! with the tick's dt; a test can do the same.

use super::kinematics::{self, Geometry, Pose};
use super::scenario::OperatorSpec;
use super::tracking::rate_limited_step;

/// Which rate a key nudges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    Pitch,
    Yaw,
    Plunge,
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
        let r = (self.rates[k] + sign * step).clamp(-cap, cap);
        // Snap near-zero sums to exactly zero (so idle means idle).
        self.rates[k] = if r.abs() < 1e-12 * step { 0.0 } else { r };
    }

    /// The stop key: every rate to zero (the follower still settles).
    pub fn stop(&mut self) {
        self.rates = [0.0; 3];
    }

    /// Something moves: a rate is set or the follower has not settled.
    pub fn moving(&self) -> bool {
        self.rates.iter().any(|r| *r != 0.0)
            || (0..3)
                .any(|i| kinematics::wrap_pi(self.command[i] - self.theta[i]).abs() > SETTLED_RAD)
    }

    /// Is the command pose usable (reachable and singularity-free with the margin)?
    fn usable(&self, tilt: f64, azimuth: f64, plunge: f64) -> Option<[f64; 3]> {
        let pose = Pose::from_angles(tilt, azimuth, plunge)?;
        let th = kinematics::reach(&self.geometry, &pose, Some(&self.command)).ok()?;
        (kinematics::measures(&self.geometry, &th, &pose).min() >= self.margin).then_some(th)
    }

    /// Advance by `dt` seconds: integrate the rates (a step that would leave the usable
    /// workspace is refused for that axis, which then stops), then move the actuators toward
    /// the command at the rate limit.
    pub fn step(&mut self, dt: f64) {
        self.at_edge = false;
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
                Some(th) => {
                    self.tilt = t;
                    self.azimuth = a;
                    self.plunge = p;
                    self.command = th;
                }
                None => {
                    self.rates[k] = 0.0;
                    self.at_edge = true;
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
