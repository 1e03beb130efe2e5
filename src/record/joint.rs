//! Spatial-joint runs as rerun entities: the joint in 3D (base plate, legs, midplane
//! triangle, distal plate, pointing axis), the sun vector while tracking, the worst-case
//! moment as an arrow, and the histories, one view per quantity and unit.
//!
//! Every view reads in the default blueprint whatever the selected timeline: the only
//! timed data are the sun-tracking ones (timeline `orbit_time`, seconds from orbit noon) and
//! the load sweep's animation (timeline `load_azimuth_deg`, tenths of a degree), drawn
//! beside the sweep's static worst pose. The scenario's poses stand side by side (static);
//! the load curves (torque and joint force against azimuth, worst torque against tilt over
//! the workspace map) and the thrust study's conditioning are static 2-D plots with their
//! axes, ticks and legends drawn as lines and labelled points (a time-series view only
//! shows data on the selected timeline, and these are functions of an angle, not of time).

use std::path::{Path, PathBuf};

use super::layout::{Node, View};
use super::{Record, Recording};
use super::{RecordError, RecordSummary, Recorder, RecordingFile};
use crate::joint::kinematics::{self, V3};
use crate::joint::loads::LoadsResult;
use crate::joint::skeleton::{skeleton, Skeleton};
use crate::joint::thrust::ThrustResult;
use crate::joint::tracking::TrackingResult;
use crate::joint::{Design, Geometry, JointBench, JointResults, JointScenario, PoseResult};

/// At most this many tracking frames are logged.
pub const MAX_FRAMES: usize = 720;

/// The load case's moment as an arrow at the distal centre (magenta).
fn moment_arrow(mv: &V3, centre: &V3, label: String) -> rerun::Arrows3D {
    rerun::Arrows3D::from_vectors([f(mv)])
        .with_origins([f(centre)])
        .with_colors([rerun::Color::from_rgb(255, 60, 200)])
        .with_labels([label])
}

fn f(p: &V3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// The layout: the 3D views (tabs) on the left; on the right the tracking series over the
/// orbit, the static load and thrust plots, and the report.
pub fn layout(r: &JointResults) -> Node {
    let u = &r.design.length_unit;
    let d = &r.design;
    let reach = (d.base_radius + d.link_length) as f32;
    let spacing = 2.5 * reach;
    let zc = 0.5 * d.plunge_nominal as f32;
    // A camera looking at `target` from the front-right, above, `dist` away.
    let eye = |target: [f32; 3], dist: f32| -> ([f32; 3], [f32; 3]) {
        let dir = [0.55_f32, -0.75, 0.37];
        (
            [
                target[0] + dir[0] * dist,
                target[1] + dir[1] * dist,
                target[2] + dir[2] * dist,
            ],
            target,
        )
    };
    let mut three = vec![];
    if r.tracking.is_some() {
        three.push(
            View::spatial3d(
                &format!("joint while sun tracking, sun as arrow ({u})"),
                "/tracking/joint",
            )
            .with_eye(eye([0.0, 0.0, zc], 3.2 * reach).0, [0.0, 0.0, zc])
            .into(),
        );
    }
    if r.loads.is_some() {
        three.push(
            View::spatial3d(
                &format!(
                    "worst pose of the load sweep, moment as arrow; right: the sweep on timeline load_azimuth_deg ({u})"
                ),
                "/loads/joint",
            )
            .with_eye(
                [0.3 * spacing + 1.2 * reach, -4.6 * reach, zc + 1.6 * reach],
                [0.3 * spacing, 0.0, zc],
            )
            .into(),
        );
    }
    if !r.poses.is_empty() {
        let n = r.poses.len();
        let cols = pose_columns(n);
        let rows_n = n.div_ceil(cols);
        let row_height = 1.3 * (d.plunge_range[1] + 2.5 * d.base_radius) as f32;
        let width = spacing * (cols - 1) as f32 + 2.0 * reach;
        let height = row_height * rows_n as f32;
        let target = [
            0.5 * spacing * (cols - 1) as f32,
            0.0,
            zc - 0.5 * row_height * (rows_n - 1) as f32,
        ];
        let dist = 1.9 * width.max(height);
        three.push(
            View::spatial3d(
                &format!("the scenario's poses in order, left to right, top to bottom ({u})"),
                "/poses/joint",
            )
            .with_eye(
                [
                    target[0] + 0.25 * dist,
                    target[1] - 0.93 * dist,
                    target[2] + 0.27 * dist,
                ],
                target,
            )
            .into(),
        );
    }
    let mut rows: Vec<Node> = vec![];
    if r.tracking.is_some() {
        rows.push(Node::horizontal([
            View::time_series("actuator angle while tracking (deg)", "/tracking/angle").into(),
            View::time_series("actuator rate while tracking (deg/s)", "/tracking/rate").into(),
            View::time_series("follower pointing error (deg)", "/tracking/error").into(),
        ]));
    }
    if let Some(l) = &r.loads {
        let mut plots: Vec<Node> = vec![
            plot_view(
                &format!(
                    "worst actuator torque (lbf·in) vs azimuth (deg), {:.0} lbf·ft ⊥ pointing, tilt {}°; {LEGS}",
                    l.moment_lbf_in / 12.0,
                    l.tilt_deg
                ),
                "/loads/torque_plot",
            )
            .into(),
            plot_view(
                &format!("worst joint force per leg (lbf) vs azimuth (deg); {LEGS}"),
                "/loads/force_plot",
            )
            .into(),
        ];
        if l.map.is_some() {
            plots.push(
                plot_view(
                    &format!(
                        "workspace map: worst torque over azimuth (lbf·in) vs tilt (deg), singularity-free, plunge {:.3}",
                        l.map.as_ref().map_or(0.0, |m| m.levels[m.sweep_level].plunge)
                    ),
                    "/loads/tilt_plot",
                )
                .into(),
            );
        }
        rows.push(Node::horizontal(plots));
    }
    let mut last: Vec<Node> = vec![];
    if r.thrust.is_some() {
        last.push(
            plot_view(
                "thrust from torques: amplification k (thrust error per torque error) vs tilt (deg); red worst azimuth, green best",
                "/thrust/plot",
            )
            .into(),
        );
    }
    last.push(View::text("report", "/report").into());
    rows.push(Node::horizontal(last));
    let left = if three.is_empty() {
        View::text("report", "/report").into()
    } else {
        Node::tabs(three)
    };
    Node::horizontal([left, Node::vertical(rows)]).with_shares([1.0, 1.6])
}

/// The legs' colours, for the plots' titles (the plots carry no legend labels).
const LEGS: &str = "red leg 1, green leg 2, blue leg 3";

/// A 2D view of a [`Plot`]: its frame and the tick labels left and below.
fn plot_view(name: &str, origin: &str) -> View {
    View::spatial2d(name, origin).with_bounds2d([-90.0, W + 50.0], [-H - 25.0, 45.0])
}

/// A static 2-D plot at `root`: a frame of `W` × `H` plot units with grid lines and labelled
/// ticks, and one labelled polyline per series. y grows upward (the view's y points down).
struct Plot {
    x: [f64; 2],
    y: [f64; 2],
}

/// One plotted series: its legend, colour and points.
type Series = (String, rerun::Color, Vec<(f64, f64)>);

const W: f64 = 360.0;
const H: f64 = 200.0;

impl Plot {
    fn new(x: [f64; 2], y: [f64; 2]) -> Plot {
        let (lo, hi) = if (y[1] - y[0]).abs() < 1e-12 * y[1].abs().max(1.0) {
            (y[0] - 1.0, y[1] + 1.0)
        } else {
            (y[0], y[1])
        };
        Plot { x, y: [lo, hi] }
    }
    fn at(&self, x: f64, y: f64) -> [f32; 2] {
        [
            ((x - self.x[0]) / (self.x[1] - self.x[0]) * W) as f32,
            (-(y - self.y[0]) / (self.y[1] - self.y[0]) * H) as f32,
        ]
    }
    /// Round tick values covering [lo, hi], at most four of them (labels stay apart at the
    /// default view size: ≥ H/4 plot units).
    fn ticks(lo: f64, hi: f64) -> Vec<f64> {
        let raw = (hi - lo) / 3.0;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 2.5, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let mut v = Vec::new();
        let mut t = (lo / step).ceil() * step;
        while t <= hi + 1e-9 * step {
            v.push(t);
            t += step;
        }
        v
    }
    fn draw(
        &self,
        r: &mut Recorder,
        root: &str,
        xticks: &[f64],
        xunit: &str,
        series: &[Series],
    ) -> Result<(), super::LogError> {
        let grey = rerun::Color::from_rgb(110, 110, 110);
        let frame = vec![
            self.at(self.x[0], self.y[0]),
            self.at(self.x[1], self.y[0]),
            self.at(self.x[1], self.y[1]),
            self.at(self.x[0], self.y[1]),
            self.at(self.x[0], self.y[0]),
        ];
        r.log_static(
            &format!("{root}/frame"),
            &rerun::LineStrips2D::new([frame]).with_colors([rerun::Color::from_rgb(200, 200, 200)]),
        )?;
        let yt = Plot::ticks(self.y[0], self.y[1]);
        let mut grid: Vec<Vec<[f32; 2]>> = Vec::new();
        for x in xticks {
            grid.push(vec![self.at(*x, self.y[0]), self.at(*x, self.y[1])]);
        }
        for y in &yt {
            grid.push(vec![self.at(self.x[0], *y), self.at(self.x[1], *y)]);
        }
        r.log_static(
            &format!("{root}/grid"),
            &rerun::LineStrips2D::new(grid)
                .with_colors([grey])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )?;
        let xl: Vec<[f32; 2]> = xticks
            .iter()
            .map(|x| {
                let p = self.at(*x, self.y[0]);
                [p[0], p[1] + 24.0]
            })
            .collect();
        r.log_static(
            &format!("{root}/x_ticks"),
            &rerun::Points2D::new(xl)
                .with_labels(xticks.iter().map(|x| format!("{x:.0}{xunit}")))
                .with_colors([grey])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )?;
        let yl: Vec<[f32; 2]> = yt
            .iter()
            .map(|y| {
                let p = self.at(self.x[0], *y);
                [p[0] - 48.0, p[1]]
            })
            .collect();
        r.log_static(
            &format!("{root}/y_ticks"),
            &rerun::Points2D::new(yl)
                .with_labels(yt.iter().map(|y| format!("{y}")))
                .with_colors([grey])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )?;
        for (k, (_, col, pts)) in series.iter().enumerate() {
            let strip: Vec<[f32; 2]> = pts
                .iter()
                .filter(|p| p.1.is_finite())
                .map(|p| self.at(p.0, p.1))
                .collect();
            r.log_static(
                &format!("{root}/series{k}"),
                &rerun::LineStrips2D::new([strip])
                    .with_colors([*col])
                    .with_radii([rerun::Radius::new_ui_points(1.5)]),
            )?;
            // No legend labels in the plot (they overlapped each other and the curves at
            // the default view size): the view's title names each colour.
        }
        Ok(())
    }
}

const LEG_RGB: [(u8, u8, u8); 3] = [(230, 80, 80), (80, 200, 80), (80, 120, 240)];

fn leg_colour(i: usize) -> rerun::Color {
    let (r, g, b) = LEG_RGB[i];
    rerun::Color::from_rgb(r, g, b)
}

/// Columns of the poses' wall (facing −y, first row on top).
fn pose_columns(n: usize) -> usize {
    ((n as f64).sqrt().ceil() as usize).max(1)
}

/// Where pose `k` of `n` stands: columns along x, rows downward in z.
fn pose_offset(k: usize, n: usize, spacing: f64, g: &crate::joint::Geometry) -> V3 {
    let cols = pose_columns(n);
    let row_height = 1.3 * (g.plunge_max + 2.5 * g.base_radius);
    V3::new(
        spacing * (k % cols) as f64,
        0.0,
        -row_height * (k / cols) as f64,
    )
}

/// A skeleton moved by `d`.
fn shifted(s: &Skeleton, d: &V3) -> Skeleton {
    let m = |v: &V3| v + d;
    Skeleton {
        base_circle: s.base_circle.iter().map(m).collect(),
        distal_circle: s.distal_circle.iter().map(m).collect(),
        base_joints: s.base_joints.map(|v| v + d),
        midpoints: s.midpoints.map(|v| v + d),
        distal_joints: s.distal_joints.map(|v| v + d),
        centre: s.centre + d,
        pointing_tip: s.pointing_tip + d,
    }
}

fn log_skeleton(
    r: &mut Recorder,
    root: &str,
    s: &Skeleton,
    fixed: bool,
) -> Result<(), super::LogError> {
    let log = |r: &mut Recorder, path: String, arch: &dyn rerun::AsComponents| {
        if fixed {
            r.log_static(&path, arch)
        } else {
            r.log(&path, arch)
        }
    };
    let legs: Vec<Vec<[f32; 3]>> = (0..3)
        .map(|i| {
            vec![
                f(&s.base_joints[i]),
                f(&s.midpoints[i]),
                f(&s.distal_joints[i]),
            ]
        })
        .collect();
    log(
        r,
        format!("{root}/legs"),
        &rerun::LineStrips3D::new(legs)
            .with_colors([leg_colour(0), leg_colour(1), leg_colour(2)])
            .with_labels(["leg 1", "leg 2", "leg 3"]),
    )?;
    log(
        r,
        format!("{root}/distal_plate"),
        &rerun::LineStrips3D::new([s.distal_circle.iter().map(f).collect::<Vec<_>>()])
            .with_colors([rerun::Color::from_rgb(240, 200, 60)]),
    )?;
    let m = &s.midpoints;
    log(
        r,
        format!("{root}/midplane"),
        &rerun::LineStrips3D::new([vec![f(&m[0]), f(&m[1]), f(&m[2]), f(&m[0])]])
            .with_colors([rerun::Color::from_rgb(160, 160, 160)]),
    )?;
    log(
        r,
        format!("{root}/pointing"),
        &rerun::Arrows3D::from_vectors([f(&(s.pointing_tip - s.centre))])
            .with_origins([f(&s.centre)])
            .with_colors([rerun::Color::from_rgb(255, 255, 255)]),
    )?;
    Ok(())
}

fn log_base(r: &mut Recorder, root: &str, s: &Skeleton) -> Result<(), super::LogError> {
    r.log_static(
        &format!("{root}/base_plate"),
        &rerun::LineStrips3D::new([s.base_circle.iter().map(f).collect::<Vec<_>>()])
            .with_colors([rerun::Color::from_rgb(120, 160, 220)]),
    )
}

fn series_names(r: &mut Recorder, group: &str, unit: &str) -> Result<(), super::LogError> {
    for i in 1..=3 {
        r.log_static(
            &format!("{group}/leg{i}"),
            &rerun::SeriesLines::new().with_names([format!("actuator {i} [{unit}]")]),
        )?;
    }
    Ok(())
}

/// What every part of a joint recording draws with: the joint's geometry, the spacing of
/// side-by-side joints, and the skeleton of the home pose.
struct Scene {
    g: Geometry,
    spacing: f64,
    home: Option<Skeleton>,
}

impl Scene {
    fn of(d: &Design) -> Self {
        let g = Geometry {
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
        // Side-by-side spacing of drawn joints: clear of each other's reach.
        let spacing = 2.5 * (g.base_radius + g.link_length);
        let home = kinematics::Pose::from_angles(0.0, 0.0, d.plunge_nominal)
            .and_then(|p| kinematics::inverse(&g, &p, None).ok())
            .and_then(|t| skeleton(&g, &t));
        Self { g, spacing, home }
    }
}

/// Log a joint run: static rows first (names, plates, plots, poses), one flush, then the
/// timed rows (the tracking orbit, the load sweep).
pub fn log(r: &mut Recorder, res: &JointResults) -> Result<(), super::LogError> {
    let scene = Scene::of(&res.design);
    let spacing = scene.spacing;
    if let Some(h) = &scene.home {
        log_base(r, "tracking/joint", h)?;
        log_base(
            r,
            "loads/joint/sweep",
            &shifted(h, &V3::new(spacing, 0.0, 0.0)),
        )?;
    }
    if res.tracking.is_some() {
        series_names(r, "tracking/angle", "deg")?;
        series_names(r, "tracking/rate", "deg/s")?;
        r.log_static(
            "tracking/error/follower",
            &rerun::SeriesLines::new().with_names(["pointing error [deg]"]),
        )?;
    }
    r.log_static(
        "report",
        &rerun::TextDocument::new(format!("```\n{}```\n", crate::report::joint_table(res)))
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    // The poses, side by side in order, each labelled.
    log_poses(r, &scene, &res.poses)?;
    if let Some(l) = &res.loads {
        log_load_plots(r, &scene.g, l)?;
    }
    if let Some(t) = &res.thrust {
        log_thrust_plot(r, t)?;
    }
    r.flush();

    if let Some(t) = &res.tracking {
        log_tracking(r, &scene.g, t)?;
    }

    if let Some(l) = &res.loads {
        log_sweep(r, &scene, l)?;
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

/// The poses, side by side in order, each labelled (out of reach: the base alone).
fn log_poses(r: &mut Recorder, scene: &Scene, poses: &[PoseResult]) -> Result<(), super::LogError> {
    let (g, spacing) = (&scene.g, scene.spacing);
    for (k, p) in poses.iter().enumerate() {
        let off = pose_offset(k, poses.len(), spacing, g);
        let root = format!("poses/joint/pose{}", k + 1);
        let label = format!("{}. {}", k + 1, p.input);
        let sk = p
            .theta_deg
            .and_then(|th| skeleton(g, &th.map(f64::to_radians)));
        match sk {
            Some(s) => {
                let s = shifted(&s, &off);
                log_base(r, &root, &s)?;
                log_skeleton(r, &root, &s, true)?;
            }
            None => {
                if let Some(h) = &scene.home {
                    log_base(r, &root, &shifted(h, &off))?;
                }
            }
        }
        r.log_static(
            &format!("{root}/label"),
            &rerun::Points3D::new([f(&(off - V3::z() * (0.6 * g.base_radius)))])
                .with_labels([if p.reachable {
                    label
                } else {
                    format!("{label}: OUT OF REACH")
                }])
                .with_radii([rerun::Radius::new_ui_points(2.0)]),
        )?;
    }
    Ok(())
}

/// The loads' static rows: the sweep's worst pose with its moment, torque and joint force
/// against azimuth, and the worst torque against tilt over the workspace map.
fn log_load_plots(r: &mut Recorder, g: &Geometry, l: &LoadsResult) -> Result<(), super::LogError> {
    // The worst pose of the sweep, static, with its moment.
    let scale = 1.5 * g.base_radius / l.moment_lbf_in.max(1e-300);
    if let Some(w) = l.samples.iter().filter(|s| s.reachable).max_by(|a, b| {
        let m = |s: &crate::joint::loads::LoadSample| {
            s.torque_lbf_in.iter().fold(0.0_f64, |x, y| x.max(*y))
        };
        m(a).total_cmp(&m(b))
    }) {
        if let Some(sk) = skeleton(g, &w.actuator_rad) {
            log_base(r, "loads/joint/worst", &sk)?;
            log_skeleton(r, "loads/joint/worst", &sk, true)?;
            let mv = V3::from(w.worst_moment_dir) * (l.moment_lbf_in * scale);
            r.log_static(
                "loads/joint/worst/moment",
                &moment_arrow(
                    &mv,
                    &sk.centre,
                    format!(
                        "{:.0} lbf·ft; peak torque {:.0} lbf·in at az {:.0}°",
                        l.moment_lbf_in / 12.0,
                        l.peak_torque_lbf_in,
                        w.azimuth_deg
                    ),
                ),
            )?;
        }
    }
    let pick = |k: fn(&crate::joint::loads::LoadSample) -> [f64; 3]| {
        (0..3)
            .map(|i| {
                (
                    format!("leg {}", i + 1),
                    leg_colour(i),
                    l.samples
                        .iter()
                        .filter(|s| s.reachable)
                        .map(|s| (s.azimuth_deg, k(s)[i]))
                        .collect::<Vec<_>>(),
                )
            })
            .collect::<Vec<_>>()
    };
    let top = |v: &[Series]| {
        v.iter()
            .flat_map(|x| x.2.iter().map(|p| p.1))
            .fold(0.0_f64, f64::max)
    };
    let az_ticks = [0.0, 120.0, 240.0, 360.0];
    let tq = pick(|s| s.torque_lbf_in);
    Plot::new([0.0, 360.0], [0.0, top(&tq)]).draw(r, "loads/torque_plot", &az_ticks, "°", &tq)?;
    let fo = pick(|s| s.joint_force_lbf);
    Plot::new([0.0, 360.0], [0.0, top(&fo)]).draw(r, "loads/force_plot", &az_ticks, "°", &fo)?;
    if let Some(m) = &l.map {
        let pts: Vec<(f64, f64)> = m
            .torque_by_tilt
            .iter()
            .filter_map(|(t, v)| v.map(|v| (*t, v)))
            .collect();
        let tmax = pts.last().map_or(90.0, |p| p.0).max(1.0);
        let hi = pts.iter().fold(0.0_f64, |a, p| a.max(p.1));
        let xt: Vec<f64> = (0..=3)
            .map(|k| 30.0 * k as f64)
            .filter(|t| *t <= tmax + 1e-9)
            .collect();
        Plot::new([0.0, tmax], [0.0, hi]).draw(
            r,
            "loads/tilt_plot",
            &xt,
            "°",
            &[(
                format!("plunge {:.3}", m.levels[m.sweep_level].plunge),
                rerun::Color::from_rgb(240, 200, 60),
                pts,
            )],
        )?;
    }
    Ok(())
}

/// The thrust conditioning: best and worst amplification per tilt row against tilt.
fn log_thrust_plot(r: &mut Recorder, t: &ThrustResult) -> Result<(), super::LogError> {
    // per tilt row whose every cell is singularity-free: (tilt, best, worst) amplification
    let rows: Vec<(f64, f64, f64)> = t
        .cells
        .iter()
        .filter_map(|row| {
            let ks: Vec<f64> = row
                .iter()
                .filter(|c| c.singularity_free)
                .filter_map(|c| c.conditioning.map(|k| k.amplification))
                .collect();
            (ks.len() == row.len()).then(|| {
                (
                    row[0].tilt_deg,
                    ks.iter().copied().fold(f64::INFINITY, f64::min),
                    ks.iter().copied().fold(0.0_f64, f64::max),
                )
            })
        })
        .collect();
    let worst: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.2)).collect();
    let best: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1)).collect();
    let tmax = worst.last().map_or(90.0, |p| p.0).max(1.0);
    let hi = worst.iter().fold(1.0_f64, |a, p| a.max(p.1));
    let xt: Vec<f64> = (0..=4)
        .map(|k| 30.0 * k as f64)
        .filter(|x| *x <= tmax + 1e-9)
        .collect();
    Plot::new([0.0, tmax], [0.0, hi.ceil()]).draw(
        r,
        "thrust/plot",
        &xt,
        "°",
        &[
            (
                "worst az".to_string(),
                rerun::Color::from_rgb(230, 80, 80),
                worst,
            ),
            (
                "best az".to_string(),
                rerun::Color::from_rgb(80, 200, 80),
                best,
            ),
        ],
    )?;
    Ok(())
}

/// The Sun-tracking animation over orbit time: the follower's pose and the Sun, and the
/// actuator angles, rates and pointing error.
fn log_tracking(r: &mut Recorder, g: &Geometry, t: &TrackingResult) -> Result<(), super::LogError> {
    let every = t.samples.len().div_ceil(MAX_FRAMES).max(1);
    for s in t.samples.iter().step_by(every) {
        r.rec.set_duration_secs("orbit_time", s.t_s);
        if s.reachable {
            let th = g.from_readings(&s.follower_deg.map(f64::to_radians));
            if let Some(sk) = skeleton(g, &th) {
                log_skeleton(r, "tracking/joint", &sk, false)?;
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
    Ok(())
}

/// The load sweep's animation over azimuth, beside the static worst pose.
fn log_sweep(r: &mut Recorder, scene: &Scene, l: &LoadsResult) -> Result<(), super::LogError> {
    let (g, spacing) = (&scene.g, scene.spacing);
    // The sweep's animation, beside the static worst pose.
    let scale = 1.5 * g.base_radius / l.moment_lbf_in.max(1e-300);
    let off = V3::new(spacing, 0.0, 0.0);
    for s in &l.samples {
        r.rec
            .set_time_sequence("load_azimuth_deg", (s.azimuth_deg * 10.0).round() as i64);
        if !s.reachable {
            continue;
        }
        // the engine's pose and worst moment direction (no kinematics here)
        if let Some(sk) = skeleton(g, &s.actuator_rad) {
            let sk = shifted(&sk, &off);
            log_skeleton(r, "loads/joint/sweep", &sk, false)?;
            let mv = V3::from(s.worst_moment_dir) * (l.moment_lbf_in * scale);
            r.log(
                "loads/joint/sweep/moment",
                &moment_arrow(
                    &mv,
                    &sk.centre,
                    format!(
                        "az {:.0}°: worst torque {:.0} lbf·in",
                        s.azimuth_deg,
                        s.torque_lbf_in.iter().fold(0.0_f64, |a, x| a.max(*x))
                    ),
                ),
            )?;
        }
    }
    r.rec.reset_time();
    Ok(())
}

impl Record for JointBench {
    fn recording(s: &JointScenario, out: &Path) -> Result<Box<dyn Recording<Self>>, RecordError> {
        JointRecording::create(out, &s.name)
    }
}
