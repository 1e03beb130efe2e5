//! Error sources beyond the tether's Table 1 parameters (issue 16 item 2; README "Capture
//! windows"). The report closes by saying that other error sources exist "in initial
//! conditions or on-orbit properties" (section C); none is modelled there. Each source
//! here is switchable (`None` = off, the default), has a default sigma whose basis is
//! written at its field, and draws on its own stream `Rng::for_source(seed, sample, id)`
//! (ids fixed forever, [`SourceId`]), so switching one on or off changes no other source's
//! draws and none of the Table 1 draws. Sample i of every variance scaling uses the same
//! draws (common random numbers, as the Table 1 deviations do); the scalings scale the
//! Table 1 variance only.
//!
//! How each enters a sample (all additive, so a zero sigma gives exactly the samples of
//! the source switched off):
//! - facility orbit knowledge: the facility's true CM state at capture differs from its
//!   estimate by (δr, δv); the payload is aimed at the estimated tip, so in the tether's
//!   frame the payload is off by (−δr, −δv);
//! - spin phase and rate knowledge: the true start phase and spin rate differ from what
//!   the campaign aims with by (δφ, δω) (the knowledge at the last update, one orbit
//!   before capture in this model; a rate error accumulates over the orbit);
//! - payload delivery at rendezvous: position δr_p, velocity δv_p, timing δt_p (the
//!   payload passes the nominal point δt_p late);
//! - capture timing: the tip controller closes δt_c after the definition's instant; the
//!   error then moves by the relative velocity times δt_c (linear: the tip's acceleration,
//!   16 m/s², adds 8 µm at 1 ms).
//!
//! CAP's payload is a fixed point: it takes the position offsets only; ORB's takes all;
//! EOP's fixed-time point moves with ORB's offset at the capture time.

use serde::{Deserialize, Serialize};

use super::flight::{FlightPlan, Payload};
use super::window::TipError;
use crate::rng::Rng;
use crate::validate::{Checker, Validate};

/// Stream ids of the sources (never renumber: they name streams).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SourceId {
    FacilityOrbit = 1,
    SpinKnowledge = 2,
    PayloadDelivery = 3,
    CaptureTiming = 4,
    /// The residual ring's phase (`StartState::ResidualRing`).
    RingPhase = 5,
}

/// The sources of a campaign (scenario field `errors`). Each `None` (off) by default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ErrorSources {
    #[serde(default)]
    pub facility_orbit: Option<OrbitKnowledge>,
    #[serde(default)]
    pub spin_knowledge: Option<SpinKnowledge>,
    #[serde(default)]
    pub payload_delivery: Option<PayloadDelivery>,
    #[serde(default)]
    pub capture_timing: Option<CaptureTiming>,
}

/// The facility's orbit determination (GPS class), per axis, 1 sigma.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitKnowledge {
    /// Position, m (0..=1e4). Default 3 m: the GPS SPS Performance Standard (5th ed.,
    /// 2020) bounds a single-frequency user's position error by 9 m horizontal and 15 m
    /// vertical at 95 % (about 4.6 m and 7.7 m 1 sigma); an onboard orbit filter over many
    /// fixes does better: 3 m per axis is the stated assumption.
    #[serde(default = "d_orbit_r")]
    pub position_sigma_m: f64,
    /// Velocity, m/s (0..=10). Default 0.01 m/s: the same filter's velocity, the
    /// position sigma over the ~300 s a fix arc spans (3 m / 300 s); assumption.
    #[serde(default = "d_orbit_v")]
    pub velocity_sigma_m_s: f64,
}

/// The facility's spin knowledge (star-tracker class), 1 sigma.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpinKnowledge {
    /// Spin phase, rad (0..=0.1). Default 5e-5 rad (10 arcsec): star trackers' cross-axis
    /// accuracy is a few arcsec 1 sigma; 10 arcsec allows for the spin (about 0.8
    /// deg/s at the hub) smearing the star images. Assumption of this class.
    #[serde(default = "d_phase")]
    pub phase_sigma_rad: f64,
    /// Spin rate, rad/s (0..=1e-3). Default 1.6e-7 rad/s: two phase fixes a spin period
    /// (452 s) apart, sqrt(2) x 5e-5 / 452.
    #[serde(default = "d_rate")]
    pub rate_sigma_rad_s: f64,
}

/// The payload's delivered state at rendezvous, per axis, 1 sigma.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadDelivery {
    /// Position, m (0..=1e4). Default 5 m. A launch vehicle's insertion accuracy is
    /// kilometre-class (orbit-element tolerances of km in perigee and apogee in launch
    /// vehicles' user's guides), far outside any tether window, so a payload needs terminal
    /// guidance of its own after insertion; the default is the relative-GPS navigation
    /// class of such guidance (metres, centimetres per second). Assumption.
    #[serde(default = "d_pay_r")]
    pub position_sigma_m: f64,
    /// Velocity, m/s (0..=10). Default 0.05 m/s (same basis).
    #[serde(default = "d_pay_v")]
    pub velocity_sigma_m_s: f64,
    /// Arrival timing, s (0..=100). Default 0.05 s: the position sigma over the payload's
    /// ~100 m/s closing speed on the nominal tip.
    #[serde(default = "d_pay_t")]
    pub timing_sigma_s: f64,
}

/// The tip controller's capture timing, 1 sigma.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureTiming {
    /// Closing-time error, s (0..=1). Default 1 ms: a grapple actuated by a solenoid or
    /// pyrotechnic release fires within a millisecond of its command; assumption.
    #[serde(default = "d_cap_t")]
    pub sigma_s: f64,
}

fn d_orbit_r() -> f64 {
    3.0
}
fn d_orbit_v() -> f64 {
    0.01
}
fn d_phase() -> f64 {
    5e-5
}
fn d_rate() -> f64 {
    1.6e-7
}
fn d_pay_r() -> f64 {
    5.0
}
fn d_pay_v() -> f64 {
    0.05
}
fn d_pay_t() -> f64 {
    0.05
}
fn d_cap_t() -> f64 {
    1e-3
}

impl Validate for ErrorSources {
    fn validate(&self, c: &mut Checker) {
        if let Some(o) = &self.facility_orbit {
            c.at("facility_orbit", |c| {
                c.finite_in("position_sigma_m", o.position_sigma_m, 0.0, 1e4, "m");
                c.finite_in("velocity_sigma_m_s", o.velocity_sigma_m_s, 0.0, 10.0, "m/s");
            });
        }
        if let Some(o) = &self.spin_knowledge {
            c.at("spin_knowledge", |c| {
                c.finite_in("phase_sigma_rad", o.phase_sigma_rad, 0.0, 0.1, "rad");
                c.finite_in("rate_sigma_rad_s", o.rate_sigma_rad_s, 0.0, 1e-3, "rad/s");
            });
        }
        if let Some(o) = &self.payload_delivery {
            c.at("payload_delivery", |c| {
                c.finite_in("position_sigma_m", o.position_sigma_m, 0.0, 1e4, "m");
                c.finite_in("velocity_sigma_m_s", o.velocity_sigma_m_s, 0.0, 10.0, "m/s");
                c.finite_in("timing_sigma_s", o.timing_sigma_s, 0.0, 100.0, "s");
            });
        }
        if let Some(o) = &self.capture_timing {
            c.at("capture_timing", |c| {
                c.finite_in("sigma_s", o.sigma_s, 0.0, 1.0, "s");
            });
        }
    }
}

/// One sample's draws (zeros for sources that are off).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Draws {
    /// Payload offset relative to the tether (delivery minus facility knowledge), m, m/s.
    pub payload_dr_m: [f64; 3],
    pub payload_dv_m_s: [f64; 3],
    /// Payload arrival delay, s.
    pub payload_delay_s: f64,
    pub phase_error_rad: f64,
    pub rate_error_rad_s: f64,
    pub capture_delay_s: f64,
    pub ring_phase_rad: f64,
    /// Whether any payload source is on (the payloads are then rebuilt).
    pub payload_on: bool,
}

fn normals3(r: &mut Rng, s: f64) -> [f64; 3] {
    [r.normal() * s, r.normal() * s, r.normal() * s]
}

impl ErrorSources {
    /// Every source off (serde's `skip_serializing_if`: the campaign hash of a scenario
    /// without sources is the one it had before this field).
    pub fn all_off(&self) -> bool {
        *self == ErrorSources::default()
    }

    /// The sources switched on, in [`SourceId`] order.
    pub fn enabled(&self) -> Vec<SourceId> {
        let mut v = Vec::new();
        if self.facility_orbit.is_some() {
            v.push(SourceId::FacilityOrbit);
        }
        if self.spin_knowledge.is_some() {
            v.push(SourceId::SpinKnowledge);
        }
        if self.payload_delivery.is_some() {
            v.push(SourceId::PayloadDelivery);
        }
        if self.capture_timing.is_some() {
            v.push(SourceId::CaptureTiming);
        }
        v
    }

    /// The draws of sample `index` (its stream index: `index % samples`) of a campaign
    /// seeded `seed`; the ring phase is drawn for every sample (used only by a residual
    /// ring start).
    pub fn draw(&self, seed: u64, index: usize) -> Draws {
        self.draw_with(seed, |_| index)
    }

    /// The draws with each source's stream index chosen by `index_of` (the variance
    /// decomposition's mixed rows take one source from another row).
    pub fn draw_with(&self, seed: u64, index_of: impl Fn(SourceId) -> usize) -> Draws {
        let stream = |id: SourceId| Rng::for_source(seed, index_of(id) as u64, id as u64);
        let mut d = Draws {
            ring_phase_rad: 2.0 * std::f64::consts::PI * stream(SourceId::RingPhase).uniform(),
            ..Draws::default()
        };
        if let Some(o) = &self.facility_orbit {
            let mut r = stream(SourceId::FacilityOrbit);
            let dr = normals3(&mut r, o.position_sigma_m);
            let dv = normals3(&mut r, o.velocity_sigma_m_s);
            for k in 0..3 {
                d.payload_dr_m[k] -= dr[k];
                d.payload_dv_m_s[k] -= dv[k];
            }
            d.payload_on = true;
        }
        if let Some(o) = &self.payload_delivery {
            let mut r = stream(SourceId::PayloadDelivery);
            let dr = normals3(&mut r, o.position_sigma_m);
            let dv = normals3(&mut r, o.velocity_sigma_m_s);
            for k in 0..3 {
                d.payload_dr_m[k] += dr[k];
                d.payload_dv_m_s[k] += dv[k];
            }
            d.payload_delay_s = r.normal() * o.timing_sigma_s;
            d.payload_on = true;
        }
        if let Some(o) = &self.spin_knowledge {
            let mut r = stream(SourceId::SpinKnowledge);
            d.phase_error_rad = r.normal() * o.phase_sigma_rad;
            d.rate_error_rad_s = r.normal() * o.rate_sigma_rad_s;
        }
        if let Some(o) = &self.capture_timing {
            d.capture_delay_s = stream(SourceId::CaptureTiming).normal() * o.sigma_s;
        }
        d
    }
}

impl Draws {
    /// The payloads (CAP fixed point, ORB circular) moved by the payload offsets; the
    /// nominal ones when no payload source is on.
    pub fn payloads(&self, nominal: [Payload; 2]) -> [Payload; 2] {
        if !self.payload_on {
            return nominal;
        }
        let cap = match nominal[0] {
            Payload::Fixed { r } => Payload::Fixed {
                r: [
                    r[0] + self.payload_dr_m[0],
                    r[1] + self.payload_dr_m[1],
                    r[2] + self.payload_dr_m[2],
                ],
            },
            other => other,
        };
        let orb = match nominal[1] {
            Payload::Circular {
                radius_m,
                angle_at_ref_rad,
                t_ref_s,
                mean_motion_rad_s,
            } => Payload::CircularShifted {
                radius_m,
                angle_at_ref_rad,
                t_ref_s,
                mean_motion_rad_s,
                dr_m: self.payload_dr_m,
                dv_m_s: self.payload_dv_m_s,
                delay_s: self.payload_delay_s,
            },
            other => other,
        };
        [cap, orb]
    }

    /// The plan a sample flies: the spin knowledge errors and ring phase in its start,
    /// its payloads moved.
    pub fn plan(&self, plan: &FlightPlan, payloads: &[Payload; 2]) -> FlightPlan {
        let mut q = plan.clone();
        q.start.phase_error_rad = self.phase_error_rad;
        q.start.rate_error_rad_s = self.rate_error_rad_s;
        q.start.ring_phase_rad = self.ring_phase_rad;
        if self.payload_on {
            q.payloads = payloads.to_vec();
        }
        q
    }

    /// The capture-timing error applied to one definition's error: the tip and the
    /// payload move apart at the relative velocity for `capture_delay_s`.
    pub fn timed(&self, e: TipError) -> TipError {
        if self.capture_delay_s == 0.0 {
            // Exactly the untimed error (the source off, or its sigma zero).
            return e;
        }
        let x = e.x_m + e.vx_m_s * self.capture_delay_s;
        let y = e.y_m + e.vy_m_s * self.capture_delay_s;
        // The out-of-plane part of the distance is unchanged (no out-of-plane velocity).
        let z2 = (e.distance_m * e.distance_m - e.x_m * e.x_m - e.y_m * e.y_m).max(0.0);
        TipError {
            t_s: e.t_s + self.capture_delay_s,
            x_m: x,
            y_m: y,
            distance_m: (x * x + y * y + z2).sqrt(),
            ..e
        }
    }
}
