//! Spatial-joint runs as rerun entities: the joint in 3D (base plate, legs, midplane
//! triangle, distal plate, pointing axis) over each study's timeline, the sun vector while
//! tracking, the worst-case moment as an arrow along the load sweep, and the histories as
//! scalar series, one view per quantity and unit.
//!
//! Timelines: `pose` (the scenario's poses, by index), `orbit_time` (sun tracking, seconds
//! from orbit noon), `load_azimuth_deg` (the load sweep, by azimuth in whole degrees
//! ×10, i.e. tenths of a degree).

use std::path::{Path, PathBuf};

use super::layout::{Node, View};
use super::{RecordError, RecordSummary, Recorder, RecordingFile};
use crate::joint::kinematics::{self, V3};
use crate::joint::skeleton::{skeleton, Skeleton};
use crate::joint::{JointBench, JointResults};
use crate::workbench::Recording;

/// At most this many tracking frames are logged.
pub const MAX_FRAMES: usize = 720;

fn f(p: &V3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// The layout: the 3D views (tabs) on the left, the series on the right.
pub fn layout(r: &JointResults) -> Node {
    let u = &r.design.length_unit;
    let mut three = vec![];
    if r.tracking.is_some() {
        three.push(
            View::spatial3d(
                &format!("joint while sun tracking, sun as arrow ({u})"),
                "/tracking/joint",
            )
            .into(),
        );
    }
    if r.loads.is_some() {
        three.push(
            View::spatial3d(
                &format!("joint along the load sweep, worst moment as arrow ({u})"),
                "/loads/joint",
            )
            .into(),
        );
    }
    if !r.poses.is_empty() {
        three.push(View::spatial3d(&format!("the scenario's poses ({u})"), "/poses/joint").into());
    }
    let mut series: Vec<Node> = vec![];
    if r.tracking.is_some() {
        series.push(
            View::time_series("actuator angle while tracking (deg)", "/tracking/angle").into(),
        );
        series.push(
            View::time_series("actuator rate while tracking (deg/s)", "/tracking/rate").into(),
        );
        series.push(View::time_series("follower pointing error (deg)", "/tracking/error").into());
    }
    if r.loads.is_some() {
        series.push(
            View::time_series(
                "actuator torque, worst moment direction (lbf·in) vs azimuth ×10",
                "/loads/torque",
            )
            .into(),
        );
        series.push(
            View::time_series(
                "joint force through each leg (lbf) vs azimuth ×10",
                "/loads/force",
            )
            .into(),
        );
    }
    series.push(View::text("report", "/report").into());
    let left = if three.is_empty() {
        View::text("report", "/report").into()
    } else {
        Node::tabs(three)
    };
    Node::horizontal([left, Node::grid(series)]).with_shares([1.2, 1.0])
}

fn log_skeleton(r: &mut Recorder, root: &str, s: &Skeleton) -> Result<(), String> {
    let legs: Vec<Vec<[f32; 3]>> = (0..3)
        .map(|i| {
            vec![
                f(&s.base_joints[i]),
                f(&s.midpoints[i]),
                f(&s.distal_joints[i]),
            ]
        })
        .collect();
    r.log(
        &format!("{root}/legs"),
        &rerun::LineStrips3D::new(legs)
            .with_colors([
                rerun::Color::from_rgb(230, 80, 80),
                rerun::Color::from_rgb(80, 200, 80),
                rerun::Color::from_rgb(80, 120, 240),
            ])
            .with_labels(["leg 1", "leg 2", "leg 3"]),
    )?;
    r.log(
        &format!("{root}/distal_plate"),
        &rerun::LineStrips3D::new([s.distal_circle.iter().map(f).collect::<Vec<_>>()])
            .with_colors([rerun::Color::from_rgb(240, 200, 60)]),
    )?;
    let m = &s.midpoints;
    r.log(
        &format!("{root}/midplane"),
        &rerun::LineStrips3D::new([vec![f(&m[0]), f(&m[1]), f(&m[2]), f(&m[0])]])
            .with_colors([rerun::Color::from_rgb(160, 160, 160)]),
    )?;
    r.log(
        &format!("{root}/pointing"),
        &rerun::Arrows3D::from_vectors([f(&(s.pointing_tip - s.centre))])
            .with_origins([f(&s.centre)])
            .with_colors([rerun::Color::from_rgb(255, 255, 255)]),
    )?;
    Ok(())
}

fn log_base(r: &mut Recorder, root: &str, s: &Skeleton) -> Result<(), String> {
    r.log_static(
        &format!("{root}/base_plate"),
        &rerun::LineStrips3D::new([s.base_circle.iter().map(f).collect::<Vec<_>>()])
            .with_colors([rerun::Color::from_rgb(120, 160, 220)]),
    )
}

fn series_names(r: &mut Recorder, group: &str, unit: &str) -> Result<(), String> {
    for i in 1..=3 {
        r.log_static(
            &format!("{group}/leg{i}"),
            &rerun::SeriesLines::new().with_names([format!("actuator {i} [{unit}]")]),
        )?;
    }
    Ok(())
}

pub fn log(r: &mut Recorder, res: &JointResults) -> Result<(), String> {
    let d = &res.design;
    let g = crate::joint::Geometry {
        base_radius: d.base_radius,
        link_length: d.link_length,
        azimuths: d.leg_azimuths_deg.map(f64::to_radians),
        zero: d.actuator_zero_deg.map(f64::to_radians),
        theta_min: d.theta_range_deg[0].to_radians(),
        theta_max: d.theta_range_deg[1].to_radians(),
        plunge_min: d.plunge_range[0],
        plunge_max: d.plunge_range[1],
        char_length: d.characteristic_length,
    };
    // Static rows first (names, plates), one flush, then the timed rows.
    let home = kinematics::Pose::from_angles(0.0, 0.0, d.plunge_nominal)
        .and_then(|p| kinematics::inverse(&g, &p, None).ok())
        .and_then(|t| skeleton(&g, &t));
    if let Some(h) = &home {
        for root in ["tracking/joint", "loads/joint", "poses/joint"] {
            log_base(r, root, h)?;
        }
    }
    if res.tracking.is_some() {
        series_names(r, "tracking/angle", "deg")?;
        series_names(r, "tracking/rate", "deg/s")?;
        r.log_static(
            "tracking/error/follower",
            &rerun::SeriesLines::new().with_names(["pointing error [deg]"]),
        )?;
    }
    if res.loads.is_some() {
        series_names(r, "loads/torque", "lbf·in")?;
        series_names(r, "loads/force", "lbf")?;
    }
    r.log_static(
        "report",
        &rerun::TextDocument::new(format!("```\n{}```\n", crate::report::joint_table(res)))
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    r.flush();

    for (k, p) in res.poses.iter().enumerate() {
        r.rec.set_time_sequence("pose", k as i64);
        if let Some(th) = p.theta_deg {
            if let Some(s) = skeleton(&g, &th.map(f64::to_radians)) {
                log_skeleton(r, "poses/joint", &s)?;
            }
        }
    }
    r.rec.reset_time();

    if let Some(t) = &res.tracking {
        let every = t.samples.len().div_ceil(MAX_FRAMES).max(1);
        for s in t.samples.iter().step_by(every) {
            r.rec.set_duration_secs("orbit_time", s.t_s);
            if s.reachable {
                let th = g.from_readings(&s.follower_deg.map(f64::to_radians));
                if let Some(sk) = skeleton(&g, &th) {
                    log_skeleton(r, "tracking/joint", &sk)?;
                    let sun = V3::new(s.sun[0], s.sun[1], s.sun[2]) * (2.0 * g.base_radius);
                    let colour = if s.eclipse {
                        rerun::Color::from_rgb(90, 90, 90)
                    } else {
                        rerun::Color::from_rgb(255, 220, 0)
                    };
                    r.log(
                        "tracking/joint/sun",
                        &rerun::Arrows3D::from_vectors([f(&sun)])
                            .with_origins([f(&sk.centre)])
                            .with_colors([colour])
                            .with_labels([if s.eclipse { "sun (eclipse)" } else { "sun" }]),
                    )?;
                }
                for i in 0..3 {
                    r.log(
                        &format!("tracking/angle/leg{}", i + 1),
                        &rerun::Scalars::single(s.actuator_deg[i]),
                    )?;
                    r.log(
                        &format!("tracking/rate/leg{}", i + 1),
                        &rerun::Scalars::single(s.rate_deg_s[i]),
                    )?;
                }
                r.log(
                    "tracking/error/follower",
                    &rerun::Scalars::single(s.pointing_error_deg),
                )?;
            }
        }
        r.rec.reset_time();
    }

    if let Some(l) = &res.loads {
        let scale = 1.5 * g.base_radius / l.moment_lbf_in.max(1e-300);
        for s in &l.samples {
            r.rec
                .set_time_sequence("load_azimuth_deg", (s.azimuth_deg * 10.0).round() as i64);
            if !s.reachable {
                continue;
            }
            // the engine's pose and worst moment direction (no kinematics here)
            if let Some(sk) = skeleton(&g, &s.actuator_rad) {
                log_skeleton(r, "loads/joint", &sk)?;
                let mv = V3::from(s.worst_moment_dir) * (l.moment_lbf_in * scale);
                r.log(
                    "loads/joint/moment",
                    &rerun::Arrows3D::from_vectors([f(&mv)])
                        .with_origins([f(&sk.centre)])
                        .with_colors([rerun::Color::from_rgb(255, 60, 200)])
                        .with_labels([format!("{:.0} lbf·ft", l.moment_lbf_in / 12.0)]),
                )?;
            }
            for i in 0..3 {
                r.log(
                    &format!("loads/torque/leg{}", i + 1),
                    &rerun::Scalars::single(s.torque_lbf_in[i]),
                )?;
                r.log(
                    &format!("loads/force/leg{}", i + 1),
                    &rerun::Scalars::single(s.joint_force_lbf[i]),
                )?;
            }
        }
        r.rec.reset_time();
    }
    Ok(())
}

/// A joint recording: the output path is checked at the start; the file is written at the
/// end, when the results (and so the layout) are known. The run streams nothing.
pub struct JointRecording {
    out: PathBuf,
    name: String,
}

impl JointRecording {
    pub fn create(
        out: &Path,
        scenario_name: &str,
    ) -> Result<Box<dyn Recording<JointBench>>, RecordError> {
        RecordingFile::check_path(out)?;
        Ok(Box::new(JointRecording {
            out: out.to_path_buf(),
            name: scenario_name.to_string(),
        }))
    }
}

impl Recording<JointBench> for JointRecording {
    fn live(&mut self, msg: &std::convert::Infallible) {
        match *msg {}
    }
    fn finish(self: Box<Self>, r: &JointResults) -> Result<RecordSummary, RecordError> {
        let mut f = RecordingFile::create(&self.out, &self.name, layout(r))?;
        match log(&mut f.recorder, r) {
            Ok(()) => f.finish(),
            Err(e) => Err(f.abandon(format!("logging failed: {e}"))),
        }
    }
}
