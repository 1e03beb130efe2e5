//! A shot's launch: the drawn launch and trigger errors, the options of a run, and the
//! launch geometry and timing of a scenario (closed forms with quadratic drag).

use serde::Serialize;

use crate::quadtrap::model::Params;
use crate::quadtrap::scenario::{QuadTrapScenario, ShotErrors, Trigger};
use crate::rng::Rng;

/// The drawn launch errors and trigger error of one shot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotDraw {
    pub offset_x_m: f64,
    pub offset_y_m: f64,
    pub velocity_x_m_s: f64,
    pub velocity_y_m_s: f64,
    pub speed_error_m_s: f64,
    pub tilt_x_deg: f64,
    pub tilt_y_deg: f64,
    pub tilt_rate_x_deg_s: f64,
    pub tilt_rate_y_deg_s: f64,
    pub timing_s: f64,
    /// Fixed/tuned delays: the delay's offset from its mean, s.
    pub trigger_error_s: f64,
    /// Seed of the sensor noise and the ranger phase.
    pub seed: u64,
}

impl ShotDraw {
    /// One shot's errors drawn from the launch distributions (a fixed order of draws).
    pub fn draw(s: &QuadTrapScenario, rng: &mut Rng) -> Self {
        let l = &s.launch;
        let trig = match &s.trigger {
            Trigger::FixedDelay { delay_s } => delay_s.sample(rng) - delay_s.mean(),
            Trigger::TunedDelay { offset_s } => offset_s.sample(rng) - offset_s.mean(),
            Trigger::Ranger(_) => 0.0,
        };
        Self {
            offset_x_m: l.offset_x_m.sample(rng),
            offset_y_m: l.offset_y_m.sample(rng),
            velocity_x_m_s: l.velocity_x_m_s.sample(rng),
            velocity_y_m_s: l.velocity_y_m_s.sample(rng),
            speed_error_m_s: l.speed_error_m_s.sample(rng),
            tilt_x_deg: l.tilt_x_deg.sample(rng),
            tilt_y_deg: l.tilt_y_deg.sample(rng),
            tilt_rate_x_deg_s: l.tilt_rate_x_deg_s.sample(rng),
            tilt_rate_y_deg_s: l.tilt_rate_y_deg_s.sample(rng),
            timing_s: l.timing_s.sample(rng),
            trigger_error_s: trig,
            seed: rng.next_u64(),
        }
    }

    /// The errors given (unset fields at the distributions' means).
    pub fn from_errors(s: &QuadTrapScenario, e: &ShotErrors) -> Self {
        let l = &s.launch;
        Self {
            offset_x_m: e.offset_x_m.unwrap_or(l.offset_x_m.mean()),
            offset_y_m: e.offset_y_m.unwrap_or(l.offset_y_m.mean()),
            velocity_x_m_s: e.velocity_x_m_s.unwrap_or(l.velocity_x_m_s.mean()),
            velocity_y_m_s: e.velocity_y_m_s.unwrap_or(l.velocity_y_m_s.mean()),
            speed_error_m_s: e.speed_error_m_s.unwrap_or(l.speed_error_m_s.mean()),
            tilt_x_deg: e.tilt_x_deg.unwrap_or(l.tilt_x_deg.mean()),
            tilt_y_deg: e.tilt_y_deg.unwrap_or(l.tilt_y_deg.mean()),
            tilt_rate_x_deg_s: e.tilt_rate_x_deg_s.unwrap_or(l.tilt_rate_x_deg_s.mean()),
            tilt_rate_y_deg_s: e.tilt_rate_y_deg_s.unwrap_or(l.tilt_rate_y_deg_s.mean()),
            timing_s: e.timing_s.unwrap_or(l.timing_s.mean()),
            trigger_error_s: e.trigger_error_s.unwrap_or(0.0),
            seed: e.seed,
        }
    }
}

/// What to keep and show of a shot.
#[derive(Clone, Debug)]
pub struct ShotOptions {
    /// Keep the sampled record in the result.
    pub keep_record: bool,
    /// Emit a [`ShotFrame`] every this many seconds of simulated time (None: no frames).
    pub frame_dt_s: Option<f64>,
    /// Multiplies rtol and atol (1 = the scenario's; 0.5 for the convergence check).
    pub tolerance_scale: f64,
    /// End of the simulated time, s (None: the DAQ record).
    pub t_end_s: Option<f64>,
    /// Overrides the trigger: release exactly at this time, s (acceptance maps).
    pub release_at_s: Option<f64>,
    /// Sensor noise off (acceptance maps and convergence checks).
    pub noiseless: bool,
    /// The scenario's ideal release time ([`ideal_release`]), when the caller has it (a
    /// campaign computes it once, not per shot).
    pub ideal_release_s: Option<f64>,
    /// The quiet phase (BDF or RKF45 with long steps, looser tolerances, onsets located
    /// between steps) once the trap has had time to close. False: RKF45 with every event
    /// located to the end of the run (the reference the quiet phase is tested against).
    pub quiet_phase: bool,
}

impl Default for ShotOptions {
    fn default() -> Self {
        Self {
            keep_record: true,
            frame_dt_s: None,
            tolerance_scale: 1.0,
            t_end_s: None,
            release_at_s: None,
            noiseless: false,
            ideal_release_s: None,
            quiet_phase: true,
        }
    }
}

/// The launch geometry and timing of a scenario (no errors).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Launch {
    /// Depth of the block plane below the attachment point, hanging open, m.
    pub hang_depth_m: f64,
    /// Wire tension hanging open, N.
    pub hang_tension_n: f64,
    /// Release angle of the wires from the vertical, deg.
    pub release_angle_deg: f64,
    /// Lab z of the upper plate level (open, and closed), and of the launch pad (payload base at
    /// separation), m.
    pub z_plates_m: f64,
    pub z_plates_closed_m: f64,
    pub z_pad_m: f64,
    /// Nominal separation speed, m/s.
    pub speed_m_s: f64,
    /// Launcher acceleration over the stroke, m/s².
    pub stroke_accel_m_s2: f64,
    /// Nominal separation time and time of the knob's apex, s from the launch command.
    pub t_separation_s: f64,
    pub t_apex_s: f64,
    /// Upward speed of the knob at the closed plate level, m/s.
    pub arrival_speed_m_s: f64,
    /// Time the knob spends above the closed plate level, s.
    pub time_above_plates_s: f64,
}

/// Launch set-up for a scenario (closed forms with quadratic drag, vertical motion).
pub fn launch(s: &QuadTrapScenario) -> Launch {
    let p = Params::from_scenario(s);
    let (h, t_hang) = crate::quadtrap::model::hanging_equilibrium(&p);
    let r = p.a_open * std::f64::consts::SQRT_2;
    let z_plates = -h + p.z_plate[0];
    let (h_closed, _) = crate::quadtrap::model::hanging_equilibrium_at(&p, p.a_min);
    let z_plates_closed = -h_closed + p.z_plate[0];
    let z_pad = z_plates - s.launch.trap_height_m;
    let knob0 = z_pad + s.payload.height_m + s.payload.boom_length_m;
    let rise = (z_plates_closed + s.launch.apex_above_plates_m - knob0).max(0.0);
    let g = p.g;
    let (m, k) = (p.m_pay, p.drag_k);
    let v0 = if k > 0.0 {
        ((m * g / k) * ((2.0 * k * rise / m).exp() - 1.0)).sqrt()
    } else {
        (2.0 * g * rise).sqrt()
    };
    let t_up = if k > 0.0 {
        (m / (g * k)).sqrt() * (v0 * (k / (m * g)).sqrt()).atan()
    } else {
        v0 / g
    };
    let stroke_a = v0 * v0 / (2.0 * s.launch.stroke_m);
    let t_stroke = if v0 > 0.0 {
        2.0 * s.launch.stroke_m / v0
    } else {
        0.0
    };
    let t_sep = s.launch.valve_delay_s + s.launch.timing_s.mean() + t_stroke;
    let apex = s.launch.apex_above_plates_m.max(0.0);
    Launch {
        hang_depth_m: h,
        hang_tension_n: t_hang,
        release_angle_deg: (r / p.wire_len).min(1.0).asin().to_degrees(),
        z_plates_m: z_plates,
        z_plates_closed_m: z_plates_closed,
        z_pad_m: z_pad,
        speed_m_s: v0,
        stroke_accel_m_s2: stroke_a,
        t_separation_s: t_sep,
        t_apex_s: t_sep + t_up,
        arrival_speed_m_s: (2.0 * g * apex).sqrt(),
        time_above_plates_s: 2.0 * (2.0 * apex / g).sqrt(),
    }
}
