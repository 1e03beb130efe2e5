//! Kinematics of the capture event (report section A 1.2, Figs. 1.2-1 to 1.2-4): the tether
//! tip relative to the payload over the seconds around capture, seen by an observer on the
//! payload (x local horizontal along the payload's velocity, y local vertical, up), and the
//! time the payload spends inside each capture window.
//!
//! Two paths:
//! - **elastic nominal**: the campaign's nominal flight (the tether engine, the scenario's
//!   model) against the ORB payload, the circular orbit through the nominal tip at capture.
//!   Its tip does not match the payload's speed (the rendezvous the tables imply needs a
//!   tip 90.9 km below the CM, README), so it sweeps past at the nominal relative speed.
//! - **rigid, ideal rendezvous** (what A 1.2's figures assume: "ideal, rigid-body motion of
//!   the tether-tip only"): the CM on the facility's Kepler orbit, a rigid arm turning at
//!   the spin rate, long enough that the tip meets a circular payload with zero relative
//!   velocity at perigee (arm = `Rendezvous::implied_cm_to_tip_m`). The tip then stops
//!   relative to the payload and turns back, accelerating at ω²d plus the gravity
//!   gradient, so the time inside a window of height h along the tether is about
//!   2·√(2h/a).
//!
//! "Inside the window": the payload's position relative to the nominal tip, −(r_tip − r_p),
//! lies inside the window's ellipse (the tip-frame ellipse of the capture instant, carried
//! into the payload's frame at that instant and held there). The time inside is the
//! interval around capture during which it does, its ends found by bisection on the cubic
//! Hermite interpolant of the track.

use serde::{Deserialize, Serialize};

use super::flight::Snapshot;
use crate::tether::KeplerOrbit;

/// One instant of the relative motion, payload frame (x local horizontal along the
/// payload's velocity, y local vertical, up); tip minus payload.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RelativePoint {
    /// Time from the capture instant, s.
    pub t_rel_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub vx_m_s: f64,
    pub vy_m_s: f64,
}

/// A window ellipse in the payload frame at the capture instant: centre, semi-axes and the
/// angle of `a` from x (local horizontal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowShape {
    pub label: String,
    pub centre_m: [f64; 2],
    pub a_m: f64,
    pub b_m: f64,
    pub theta_deg: f64,
}

impl WindowShape {
    /// (q − c) in ellipse coordinates, squared radius (≤ 1 inside).
    pub fn level(&self, q: [f64; 2]) -> f64 {
        let (s, c) = libm::sincos(self.theta_deg.to_radians());
        let d = [q[0] - self.centre_m[0], q[1] - self.centre_m[1]];
        let u = c * d[0] + s * d[1];
        let v = -s * d[0] + c * d[1];
        (u / self.a_m).powi(2) + (v / self.b_m).powi(2)
    }
}

/// Time inside one window along one path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeInside {
    pub window: String,
    /// Entry and exit, s from capture (None when the path never enters: the window's
    /// centre region does not hold the payload at capture).
    pub entry_s: Option<f64>,
    pub exit_s: Option<f64>,
    /// exit − entry, s; `None` when it does not enter or does not leave within the track.
    pub duration_s: Option<f64>,
}

/// One path's capture-event kinematics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathKinematics {
    pub label: String,
    /// The ±`table_half_s` points every `table_every_s` (Figs. 1.2-1 and 1.2-3).
    pub points: Vec<RelativePoint>,
    /// Displacement limits over those seconds (Fig. 1.2-2): min and max of x and y, m.
    pub x_range_m: [f64; 2],
    pub y_range_m: [f64; 2],
    /// Relative speed and acceleration at the capture instant, m/s and m/s².
    pub speed_at_capture_m_s: f64,
    pub acceleration_at_capture_m_s2: f64,
    pub time_inside: Vec<TimeInside>,
}

/// Both paths and the windows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Kinematics {
    pub table_half_s: f64,
    pub track_half_s: f64,
    pub windows: Vec<WindowShape>,
    pub elastic: PathKinematics,
    pub rigid: PathKinematics,
    /// The rigid arm (CM to tip) of the ideal rendezvous, m, and the payload radius.
    pub rigid_arm_m: f64,
    pub rigid_payload_radius_m: f64,
    /// The scene at capture in an inertial frame fixed at the capture point (x local
    /// horizontal, y local vertical there), m: the nominal tether's ballast, CM and tip at
    /// t_c, and the tip's and the payload's tracks over ±`table_half_s`.
    pub scene: Scene,
}

/// See [`Kinematics::scene`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub ballast_m: [f64; 2],
    pub cm_m: [f64; 2],
    pub tip_m: [f64; 2],
    pub tip_track_m: Vec<[f64; 2]>,
    pub payload_track_m: Vec<[f64; 2]>,
}

/// A state along a path, payload frame at each instant (position, velocity).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rel {
    t: f64,
    r: [f64; 2],
    v: [f64; 2],
}

/// The relative state of a tip (r, v) against a payload (r, v) in the payload's rotating
/// frame: basis y = r̂_p, x = ẑ × r̂_p (prograde horizontal); the frame's rotation at the
/// payload's angular rate Ω = (r_p × v_p)_z / r² is taken out of the velocity.
fn relative(t: f64, tr: [f64; 3], tv: [f64; 3], pr: [f64; 3], pv: [f64; 3]) -> Rel {
    let rp = (pr[0] * pr[0] + pr[1] * pr[1]).sqrt();
    let (ey, ex) = ([pr[0] / rp, pr[1] / rp], [-pr[1] / rp, pr[0] / rp]);
    let omega = (pr[0] * pv[1] - pr[1] * pv[0]) / (rp * rp);
    let d = [tr[0] - pr[0], tr[1] - pr[1]];
    let dv = [tv[0] - pv[0], tv[1] - pv[1]];
    // Velocity seen in the rotating frame: dv - Ω ẑ × d.
    let w = [dv[0] + omega * d[1], dv[1] - omega * d[0]];
    Rel {
        t,
        r: [ex[0] * d[0] + ex[1] * d[1], ey[0] * d[0] + ey[1] * d[1]],
        v: [ex[0] * w[0] + ex[1] * w[1], ey[0] * w[0] + ey[1] * w[1]],
    }
}

/// Cubic Hermite interpolation at `t` between (t0, r0, v0) and (t1, r1, v1) in the plane.
pub(crate) fn hermite_point(
    (t0, r0, v0): (f64, [f64; 2], [f64; 2]),
    (t1, r1, v1): (f64, [f64; 2], [f64; 2]),
    t: f64,
) -> [f64; 2] {
    let h = t1 - t0;
    if h <= 0.0 {
        return r0;
    }
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    [0, 1].map(|k| h00 * r0[k] + h10 * h * v0[k] + h01 * r1[k] + h11 * h * v1[k])
}

fn hermite(a: &Rel, b: &Rel, t: f64) -> [f64; 2] {
    hermite_point((a.t, a.r, a.v), (b.t, b.r, b.v), t)
}

/// The interval around `t0` (the capture instant, a track point) during which
/// −r(t) is inside `w`; its ends are the roots of `level(−r(t)) − 1` on the track's cubic
/// Hermite between the two track points around each, by `signal::find_root` to 1e-6 s (the
/// end returned is the one outside).
fn time_inside(
    track: &[Rel],
    t0: f64,
    w: &WindowShape,
) -> Result<TimeInside, crate::signal::RootError> {
    let inside = |q: [f64; 2]| w.level([-q[0], -q[1]]) <= 1.0;
    let k0 = track
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1.t - t0).abs().total_cmp(&(b.1.t - t0).abs()))
        .map_or(0, |(i, _)| i);
    let none = TimeInside {
        window: w.label.clone(),
        entry_s: None,
        exit_s: None,
        duration_s: None,
    };
    if track.is_empty() || !inside(track[k0].r) {
        return Ok(none);
    }
    let edge = |a: &Rel, b: &Rel| -> Result<f64, crate::signal::RootError> {
        // a inside, b outside: level - 1 goes from <= 0 to > 0 (the Hermite between the two
        // track points, in time order, is exact at both).
        let (p, q) = if a.t < b.t { (a, b) } else { (b, a) };
        let f = |t: f64| {
            let r = hermite(p, q, t);
            w.level([-r[0], -r[1]]) - 1.0
        };
        let tol = crate::signal::RootTol::width(1e-6);
        crate::signal::find_root_of(f, a.t, b.t, tol).map(|r| r.x)
    };
    let mut exit = None;
    for k in k0..track.len() - 1 {
        if !inside(track[k + 1].r) {
            exit = Some(edge(&track[k], &track[k + 1])? - t0);
            break;
        }
    }
    let mut entry = None;
    for k in (1..=k0).rev() {
        if !inside(track[k - 1].r) {
            entry = Some(edge(&track[k], &track[k - 1])? - t0);
            break;
        }
    }
    Ok(TimeInside {
        window: w.label.clone(),
        duration_s: entry.zip(exit).map(|(a, b)| b - a),
        entry_s: entry,
        exit_s: exit,
    })
}

fn path(
    label: &str,
    track: &[Rel],
    t0: f64,
    table_half_s: f64,
    windows: &[WindowShape],
) -> Result<PathKinematics, crate::signal::RootError> {
    let points: Vec<RelativePoint> = track
        .iter()
        .filter(|p| (p.t - t0).abs() <= table_half_s + 1e-9)
        .map(|p| RelativePoint {
            t_rel_s: p.t - t0,
            x_m: p.r[0],
            y_m: p.r[1],
            vx_m_s: p.v[0],
            vy_m_s: p.v[1],
        })
        .collect();
    let range = |f: &dyn Fn(&RelativePoint) -> f64| {
        points
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |m, p| {
                [m[0].min(f(p)), m[1].max(f(p))]
            })
    };
    // Speed and acceleration at capture: central differences of the velocity.
    let k = track
        .iter()
        .position(|p| (p.t - t0).abs() < 1e-9)
        .unwrap_or(track.len() / 2);
    let speed = libm::hypot(track[k].v[0], track[k].v[1]);
    let acc = if k > 0 && k + 1 < track.len() {
        let h = track[k + 1].t - track[k - 1].t;
        let a = [0, 1].map(|i| (track[k + 1].v[i] - track[k - 1].v[i]) / h);
        libm::hypot(a[0], a[1])
    } else {
        f64::NAN
    };
    Ok(PathKinematics {
        label: label.into(),
        x_range_m: range(&|p| p.x_m),
        y_range_m: range(&|p| p.y_m),
        points,
        speed_at_capture_m_s: speed,
        acceleration_at_capture_m_s2: acc,
        time_inside: windows
            .iter()
            .map(|w| time_inside(track, t0, w))
            .collect::<Result<_, _>>()?,
    })
}

/// A tip-frame ellipse (centre, semi-axes, angle from the tether axis x) of the capture
/// instant `at`, carried into the payload frame there.
pub fn shape_in_payload_frame(
    label: &str,
    at: &Snapshot,
    payload_r_m: [f64; 3],
    centre_tip_m: [f64; 2],
    a_m: f64,
    b_m: f64,
    theta_tip_deg: f64,
) -> WindowShape {
    let c = [
        at.tip_r_m[0] - at.ballast_r_m[0],
        at.tip_r_m[1] - at.ballast_r_m[1],
    ];
    let l = libm::hypot(c[0], c[1]);
    let (xt, yt) = ([c[0] / l, c[1] / l], [-c[1] / l, c[0] / l]);
    let rp = libm::hypot(payload_r_m[0], payload_r_m[1]);
    let (ey, ex) = (
        [payload_r_m[0] / rp, payload_r_m[1] / rp],
        [-payload_r_m[1] / rp, payload_r_m[0] / rp],
    );
    let to_p = |u: f64, v: f64| {
        let w = [u * xt[0] + v * yt[0], u * xt[1] + v * yt[1]];
        [ex[0] * w[0] + ex[1] * w[1], ey[0] * w[0] + ey[1] * w[1]]
    };
    let centre = to_p(centre_tip_m[0], centre_tip_m[1]);
    let (s, co) = libm::sincos(theta_tip_deg.to_radians());
    let axis = to_p(co, s);
    WindowShape {
        label: label.into(),
        centre_m: centre,
        a_m,
        b_m,
        theta_deg: libm::atan2(axis[1], axis[0]).to_degrees(),
    }
}

/// Inputs of [`kinematics`].
pub struct KinematicsInput<'a> {
    /// The nominal flight's track (evenly spaced, holding the capture instant).
    pub track: &'a [Snapshot],
    pub t_capture_s: f64,
    /// The ORB payload (circular orbit through the nominal tip at capture).
    pub payload: &'a super::flight::Payload,
    pub orbit: KeplerOrbit,
    pub spin_rate_rad_s: f64,
    /// CM-to-tip arm of the ideal rigid rendezvous, m.
    pub rigid_arm_m: f64,
    pub table_half_s: f64,
    pub windows: Vec<WindowShape>,
    /// The nominal tether at capture.
    pub at_capture: &'a Snapshot,
}

/// Both paths' kinematics.
/// Why the capture-event kinematics could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The nominal track has fewer than the 3 points a cubic Hermite needs.
    #[error(
        "capture-event kinematics: the nominal track has {points} point(s), at least 3 are \
         needed (the nominal run stopped early)"
    )]
    ShortTrack { points: usize },
    /// A window edge crossing of the `path` (elastic or rigid) could not be located.
    #[error("time inside a window ({path} path): {source}")]
    TimeInside {
        path: &'static str,
        #[source]
        source: crate::signal::RootError,
    },
}

pub fn kinematics(inp: &KinematicsInput) -> Result<Kinematics, KinematicsError> {
    let tc = inp.t_capture_s;
    if inp.track.len() < 3 {
        return Err(KinematicsError::ShortTrack {
            points: inp.track.len(),
        });
    }
    let elastic: Vec<Rel> = inp
        .track
        .iter()
        .map(|s| {
            let (pr, pv) = inp.payload.state(s.t_s);
            relative(s.t_s, s.tip_r_m, s.tip_v_m_s, pr, pv)
        })
        .collect();
    // Rigid: CM at perigee at tc (one orbit), the arm pointing down there and turning at
    // omega; the payload circular at the tip's radius through the tip at tc.
    let (w, d) = (inp.spin_rate_rad_s, inp.rigid_arm_m);
    let period = inp.orbit.period_s;
    let mu = inp.orbit.mu_m3_s2;
    let (rc0, _) = inp.orbit.state_at(tc - period);
    let r_cm0 = libm::hypot(rc0[0], rc0[1]);
    let ang0 = libm::atan2(rc0[1], rc0[0]);
    let r_pay = r_cm0 - d;
    let n_pay = (mu / r_pay.powi(3)).sqrt();
    let rigid: Vec<Rel> = inp
        .track
        .iter()
        .map(|s| {
            let t = s.t_s;
            let (rc, vc) = inp.orbit.state_at(t - period);
            let phi = ang0 + std::f64::consts::PI + w * (t - tc);
            let (sp, cp) = libm::sincos(phi);
            let tr = [rc[0] + d * cp, rc[1] + d * sp, 0.0];
            let tv = [vc[0] - w * d * sp, vc[1] + w * d * cp, 0.0];
            let a = ang0 + n_pay * (t - tc);
            let (sa, ca) = libm::sincos(a);
            let pr = [r_pay * ca, r_pay * sa, 0.0];
            let pv = [-r_pay * n_pay * sa, r_pay * n_pay * ca, 0.0];
            relative(t, tr, tv, pr, pv)
        })
        .collect();
    let half = elastic.last().map_or(0.0, |p| p.t - tc);
    let (p0, _) = inp.payload.state(tc);
    let rp = libm::hypot(p0[0], p0[1]);
    let (ey, ex) = ([p0[0] / rp, p0[1] / rp], [-p0[1] / rp, p0[0] / rp]);
    let local = |r: [f64; 3]| {
        let d = [r[0] - p0[0], r[1] - p0[1]];
        [ex[0] * d[0] + ex[1] * d[1], ey[0] * d[0] + ey[1] * d[1]]
    };
    let near = |t: f64| (t - tc).abs() <= inp.table_half_s + 1e-9;
    let at = inp.at_capture;
    let scene = Scene {
        ballast_m: local(at.ballast_r_m),
        cm_m: local(at.cm_r_m),
        tip_m: local(at.tip_r_m),
        tip_track_m: inp
            .track
            .iter()
            .filter(|s| near(s.t_s))
            .map(|s| local(s.tip_r_m))
            .collect(),
        payload_track_m: inp
            .track
            .iter()
            .filter(|s| near(s.t_s))
            .map(|s| local(inp.payload.state(s.t_s).0))
            .collect(),
    };
    let inside = |path: &'static str| move |source| KinematicsError::TimeInside { path, source };
    Ok(Kinematics {
        scene,
        table_half_s: inp.table_half_s,
        track_half_s: half,
        elastic: path(
            "elastic nominal, ORB payload",
            &elastic,
            tc,
            inp.table_half_s,
            &inp.windows,
        )
        .map_err(inside("elastic"))?,
        rigid: path(
            "rigid tip, ideal rendezvous",
            &rigid,
            tc,
            inp.table_half_s,
            &inp.windows,
        )
        .map_err(inside("rigid"))?,
        windows: inp.windows.clone(),
        rigid_arm_m: d,
        rigid_payload_radius_m: r_pay,
    })
}
