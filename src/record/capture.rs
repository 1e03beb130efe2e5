//! Capture-window campaigns as rerun entities, logged at the end in sample-index order (the
//! samples finish in any order; logging them as they come would make two recordings of one
//! scenario differ): per definition a 2-D view of the error points in the tip frame (one
//! colour per variance scaling) with the report's ellipse and the 99.73 % covariance
//! ellipse as line strips, the capture event (A 1.2: the tip seen from the payload with the
//! windows), the phase portraits and the text table.

use super::layout::{Node, View};
use super::Recorder;
use super::{Record, RecordError, RecordSummary, Recording, RecordingFile};
use crate::campaign::Campaign;
use crate::capture::ellipse::outline;
use crate::capture::kinematics::Kinematics;
use crate::capture::window::{PortraitCase, SampleOutcome, TipPath};
use crate::capture::{CaptureBench, CaptureLive, CaptureScenario};
use crate::capture::{CaptureResults, Definition};
use std::path::{Path, PathBuf};

/// Colours per variance scaling (100 %, 200 %, 333 %, ...).
const SCALING_COLOURS: [(u8, u8, u8); 5] = [
    (230, 60, 60),
    (60, 120, 230),
    (40, 170, 90),
    (200, 140, 30),
    (120, 60, 200),
];

fn colour(k: usize) -> rerun::Color {
    let (r, g, b) = SCALING_COLOURS[k % SCALING_COLOURS.len()];
    rerun::Color::from_rgb(r, g, b)
}

/// The layout: the three windows side by side, the capture event and the tip-path survey,
/// the portraits, the table below. The survey view is zoomed on its EOP points (the paths
/// themselves are 15 km long).
pub fn layout(res: &CaptureResults) -> Node {
    let reach = res
        .tip_paths
        .iter()
        .filter_map(|p| p.points.iter().find(|q| q.0.abs() < 1e-9))
        .map(|q| q.1[0].abs().max(q.1[1].abs()))
        .fold(1.0f64, f64::max)
        * 1.5;
    let win = |d: Definition| -> Node {
        let k = Definition::ALL.iter().position(|x| *x == d).unwrap_or(0);
        let f = window_stretch(res, k);
        let scale = match f {
            [fx, _] if fx > 1.0 => format!(", x drawn ×{fx} (not to scale)"),
            [_, fy] if fy > 1.0 => format!(", y drawn ×{fy} (not to scale)"),
            _ => String::new(),
        };
        View::spatial2d(
            &format!(
                "{} window, tip frame: x along the tether, y normal{scale} (m)",
                d.label()
            ),
            &format!("/window/{}", d.label().to_lowercase()),
        )
        .into()
    };
    let portrait = |label: &str| -> Node {
        View::spatial2d(
            &format!("{label}-error sample: mean strain rate (1/s, x1e4) vs mean strain (x1e4), grey before capture"),
            &format!("/portraits/{label}"),
        )
        .into()
    };
    let event = |path: &str, label: &str| -> Node {
        View::spatial2d(
            &format!("capture event (A 1.2), {label}: tip seen from the payload over +-5 s, x local horizontal, y local vertical (m), windows reflected through the payload"),
            &format!("/event/{path}"),
        )
        .into()
    };
    Node::vertical([
        Node::horizontal(Definition::ALL.map(win)),
        Node::horizontal([
            event("elastic", "elastic nominal"),
            event("rigid", "rigid ideal rendezvous"),
            View::spatial2d(
                "the scene at capture: the nominal tether (ballast, CM, tip) and the tip's and payload's tracks over +-5 s, inertial, x local horizontal, y local vertical at the capture point (km)",
                "/scene",
            )
            .into(),
            View::spatial2d(
                "tip-path survey (C Fig. 4): tips of 12 samples over +-1 s (the tip flies past at 7.8 km/s), nominal tip frame (m); dots at t_c (EOP)",
                "/survey",
            )
            .with_bounds2d([-reach, reach], [-reach, reach])
            .into(),
        ]),
        Node::horizontal(["minimum", "median", "maximum"].map(portrait)),
        View::text("campaign table", "/report").into(),
    ])
    .with_shares([3.0, 2.0, 2.0, 1.0])
    // Everything is logged static: no timeline to scrub.
    .without_time()
}

/// How much a window's shorter axis is stretched when drawn, as `[x factor, y factor]`
/// (one of them 1): the windows are ~15:1 and would be slivers at equal metres. The
/// largest of 2, 5, 10, 20, ... that leaves the drawn window at most 1.5:1 elongated; both 1
/// (equal metres) when it already is. The view's title says so.
pub fn window_stretch(res: &CaptureResults, k: usize) -> [f64; 2] {
    let d = Definition::ALL[k];
    let mut ext = [0.0f64; 2];
    let mut add = |p: [f64; 2]| {
        for i in 0..2 {
            if p[i].is_finite() {
                ext[i] = ext[i].max(p[i].abs());
            }
        }
    };
    for w in res.windows.iter().filter(|w| w.definition == d) {
        if let Some(e) = w.report.as_ref().filter(|e| e.a_m.is_finite()) {
            outline(e.centroid_m, e.a_m, e.b_m, e.theta_deg, 48)
                .into_iter()
                .for_each(&mut add);
        }
        if let Some(e) = &w.covariance {
            outline(e.mean_m, e.a_m, e.b_m, e.theta_deg, 48)
                .into_iter()
                .for_each(&mut add);
        }
    }
    if let Some(c) = &res.campaign {
        c.ok()
            .for_each(|(_, o)| add([o.errors[k].x_m, o.errors[k].y_m]));
    }
    let factor = |long: f64, short: f64| {
        let ratio = long / short.max(f64::MIN_POSITIVE);
        [2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0]
            .into_iter()
            .filter(|step| ratio / step >= 1.5)
            .fold(1.0, f64::max)
    };
    if ext[0] >= ext[1] {
        [1.0, factor(ext[0], ext[1])]
    } else {
        [factor(ext[1], ext[0]), 1.0]
    }
}

/// Log the whole campaign.
pub fn log(
    r: &mut Recorder,
    res: &CaptureResults,
    scalings: &[f64],
) -> Result<(), super::LogError> {
    r.log_static(
        "report",
        &rerun::TextDocument::new(crate::report::capture_table(res)),
    )?;
    log_portraits(r, &res.portraits)?;
    log_tip_paths(r, &res.tip_paths)?;
    if let Some(k) = &res.kinematics {
        log_kinematics(r, k)?;
    }
    let Some(c) = &res.campaign else {
        return Ok(());
    };
    for (k, d) in Definition::ALL.iter().enumerate() {
        log_window(r, res, c, scalings, k, d)?;
    }
    Ok(())
}

/// Phase portraits, scaled by 1e4 so strain and strain rate read as numbers of order 1.
fn log_portraits(r: &mut Recorder, portraits: &[PortraitCase]) -> Result<(), super::LogError> {
    for p in portraits {
        for (part, pts, col) in [
            (
                "before",
                &p.portrait.before,
                rerun::Color::from_rgb(150, 150, 150),
            ),
            (
                "after",
                &p.portrait.after,
                rerun::Color::from_rgb(230, 60, 60),
            ),
        ] {
            let xy: Vec<[f32; 2]> = pts
                .iter()
                .map(|q| {
                    [
                        (q.mean_strain * 1e4) as f32,
                        (q.mean_strain_rate_per_s * 1e4) as f32,
                    ]
                })
                .collect();
            r.log_static(
                &format!("portraits/{}/{part}", p.label),
                &rerun::LineStrips2D::new([xy]).with_colors([col]),
            )?;
        }
    }
    Ok(())
}

/// The tip-path survey: each sample's path and its point at capture, and the zero error.
fn log_tip_paths(r: &mut Recorder, paths: &[TipPath]) -> Result<(), super::LogError> {
    for (j, p) in paths.iter().enumerate() {
        let path: Vec<[f32; 2]> = p
            .points
            .iter()
            .map(|q| [q.1[0] as f32, q.1[1] as f32])
            .collect();
        let col = rerun::Color::from_rgb(60 + (15 * j % 160) as u8, 90, 200 - (12 * j % 150) as u8);
        r.log_static(
            &format!("survey/sample_{}/path", p.index),
            &rerun::LineStrips2D::new([path]).with_colors([col]),
        )?;
        if let Some(q) = p.points.iter().find(|q| q.0.abs() < 1e-9) {
            r.log_static(
                &format!("survey/sample_{}/at_capture", p.index),
                &rerun::Points2D::new([[q.1[0] as f32, q.1[1] as f32]])
                    .with_colors([col])
                    .with_radii([rerun::Radius::new_ui_points(4.0)]),
            )?;
        }
    }
    if !paths.is_empty() {
        r.log_static(
            "survey/zero_error",
            &rerun::Points2D::new([[0.0f32, 0.0]])
                .with_colors([rerun::Color::from_rgb(0, 0, 0)])
                .with_radii([rerun::Radius::new_ui_points(5.0)]),
        )?;
    }
    Ok(())
}

/// Section A 1.2's scene (tether, ends, tracks) and each path's capture event with the
/// windows that fit its scale.
fn log_kinematics(r: &mut Recorder, k: &Kinematics) -> Result<(), super::LogError> {
    // rerun's 2-D views draw +y downwards (image convention): y is negated in the
    // scene and event views so that "up" (local vertical) is up on screen.
    let km = |v: &[f64; 2]| [(v[0] / 1e3) as f32, (-v[1] / 1e3) as f32];
    let sc = &k.scene;
    r.log_static(
        "scene/tether",
        &rerun::LineStrips2D::new([[km(&sc.ballast_m), km(&sc.tip_m)]])
            .with_colors([rerun::Color::from_rgb(90, 90, 90)])
            .with_radii([rerun::Radius::new_ui_points(2.0)]),
    )?;
    r.log_static(
        "scene/ends",
        &rerun::Points2D::new([km(&sc.ballast_m), km(&sc.cm_m), km(&sc.tip_m)])
            .with_colors([
                rerun::Color::from_rgb(40, 40, 40),
                rerun::Color::from_rgb(230, 140, 20),
                rerun::Color::from_rgb(230, 60, 60),
            ])
            .with_radii([rerun::Radius::new_ui_points(5.0)]),
    )?;
    // Labels on anchors of their own, set off the points they name: the CM sits near the
    // ballast and the payload meets the tip, so labels on the points overlap. Offsets are
    // fractions of the tether's drawn length, on opposite sides.
    let (b, c, t) = (km(&sc.ballast_m), km(&sc.cm_m), km(&sc.tip_m));
    let len = ((t[0] - b[0]).powi(2) + (t[1] - b[1]).powi(2))
        .sqrt()
        .max(1e-3);
    // The unit normal to the tether on screen.
    let n = [-(t[1] - b[1]) / len, (t[0] - b[0]) / len];
    let off = |p: [f32; 2], s: f32| [p[0] + s * len * n[0], p[1] + s * len * n[1]];
    let payload_start = sc.payload_track_m.first().map(km).unwrap_or(t);
    r.log_static(
        "scene/labels",
        &rerun::Points2D::new([
            off(b, 0.08),
            off(c, -0.08),
            off(t, 0.08),
            off(payload_start, -0.08),
        ])
        .with_radii([rerun::Radius::new_ui_points(0.5)])
        .with_colors([
            rerun::Color::from_rgb(40, 40, 40),
            rerun::Color::from_rgb(230, 140, 20),
            rerun::Color::from_rgb(230, 60, 60),
            rerun::Color::from_rgb(200, 0, 200),
        ])
        .with_labels(["ballast", "CM", "tip", "payload at -5 s"]),
    )?;
    r.log_static(
        "scene/tip_track",
        &rerun::LineStrips2D::new([sc.tip_track_m.iter().map(km).collect::<Vec<_>>()])
            .with_colors([rerun::Color::from_rgb(230, 60, 60)]),
    )?;
    r.log_static(
        "scene/payload_track",
        &rerun::LineStrips2D::new([sc.payload_track_m.iter().map(km).collect::<Vec<_>>()])
            .with_colors([rerun::Color::from_rgb(200, 0, 200)]),
    )?;
    for (name, p) in [("elastic", &k.elastic), ("rigid", &k.rigid)] {
        let path: Vec<[f32; 2]> = p
            .points
            .iter()
            .map(|q| [q.x_m as f32, -q.y_m as f32])
            .collect();
        // The tip's label at the path's start, not its middle (where the payload is).
        let start = path.first().copied().unwrap_or([0.0, 0.0]);
        r.log_static(
            &format!("event/{name}/tip_path"),
            &rerun::LineStrips2D::new([path])
                .with_colors([rerun::Color::from_rgb(20, 20, 20)])
                .with_radii([rerun::Radius::new_ui_points(2.0)]),
        )?;
        r.log_static(
            &format!("event/{name}/tip_label"),
            &rerun::Points2D::new([start])
                .with_colors([rerun::Color::from_rgb(20, 20, 20)])
                .with_radii([rerun::Radius::new_ui_points(0.5)])
                .with_labels([format!("tip, {:.1} m/s at capture", p.speed_at_capture_m_s)]),
        )?;
        r.log_static(
            &format!("event/{name}/payload"),
            &rerun::Points2D::new([[0.0f32, 0.0]])
                .with_colors([rerun::Color::from_rgb(200, 0, 200)])
                .with_radii([rerun::Radius::new_ui_points(5.0)])
                .with_labels(["payload"]),
        )?;
        // Only the windows that fit the path's scale (a 5 km ellipse would hide a 200 m
        // path): those no longer than 5 times the path's extent; the table has them all.
        let extent = (p.x_range_m[1] - p.x_range_m[0]).max(p.y_range_m[1] - p.y_range_m[0]);
        for (j, w) in k.windows.iter().enumerate() {
            if w.a_m > 5.0 * extent {
                continue;
            }
            let o: Vec<[f32; 2]> = outline(
                [-w.centre_m[0], -w.centre_m[1]],
                w.a_m,
                w.b_m,
                w.theta_deg,
                96,
            )
            .iter()
            .map(|q| [q[0] as f32, -q[1] as f32])
            .collect();
            // Entity names say which window (no labels: five would cover the path).
            let slug: String = w
                .label
                .split(" (")
                .next()
                .unwrap_or("window")
                .to_lowercase()
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect();
            r.log_static(
                &format!("event/{name}/window_{slug}"),
                &rerun::LineStrips2D::new([o]).with_colors([colour(j)]),
            )?;
        }
    }
    Ok(())
}

/// One definition's window: the campaign's error points per scaling with the report's and
/// the covariance ellipse, and the zero error.
fn log_window(
    r: &mut Recorder,
    res: &CaptureResults,
    c: &Campaign<SampleOutcome>,
    scalings: &[f64],
    k: usize,
    d: &Definition,
) -> Result<(), super::LogError> {
    let base = format!("window/{}", d.label().to_lowercase());
    // The shorter axis stretched as the view's title says (see `window_stretch`).
    let f = window_stretch(res, k);
    let xy = |p: [f64; 2]| [(p[0] * f[0]) as f32, (p[1] * f[1]) as f32];
    for (j, s) in scalings.iter().enumerate() {
        let pts: Vec<[f32; 2]> = c
            .ok()
            .filter(|(_, o)| o.scaling_pct == *s)
            .map(|(_, o)| xy([o.errors[k].x_m, o.errors[k].y_m]))
            .collect();
        let name = format!("{base}/points_{:.0}pct", s);
        r.log_static(
            &name,
            &rerun::Points2D::new(pts)
                .with_colors([colour(j)])
                .with_radii([rerun::Radius::new_ui_points(2.5)]),
        )?;
        if let Some(w) = res
            .windows
            .iter()
            .find(|w| w.definition == *d && w.scaling_pct == *s)
        {
            if let Some(e) = &w.report {
                if e.a_m.is_finite() {
                    let o: Vec<[f32; 2]> = outline(e.centroid_m, e.a_m, e.b_m, e.theta_deg, 96)
                        .into_iter()
                        .map(xy)
                        .collect();
                    r.log_static(
                        &format!("{base}/report_ellipse_{:.0}pct", s),
                        &rerun::LineStrips2D::new([o]).with_colors([colour(j)]),
                    )?;
                }
            }
            if let Some(e) = &w.covariance {
                let o: Vec<[f32; 2]> = outline(e.mean_m, e.a_m, e.b_m, e.theta_deg, 96)
                    .into_iter()
                    .map(xy)
                    .collect();
                r.log_static(
                    &format!("{base}/covariance_ellipse_{:.0}pct", s),
                    &rerun::LineStrips2D::new([o])
                        .with_colors([rerun::Color::from_rgb(120, 120, 120)]),
                )?;
            }
        }
    }
    r.log_static(
        &format!("{base}/zero_error"),
        &rerun::Points2D::new([[0.0f32, 0.0]])
            .with_colors([rerun::Color::from_rgb(0, 0, 0)])
            .with_radii([rerun::Radius::new_ui_points(5.0)]),
    )?;
    Ok(())
}

/// A capture-campaign recording: the path is checked at the start, the file written at
/// the end in sample-index order (samples finish in any order; see `record/capture.rs`).
pub struct CaptureRecording {
    out: PathBuf,
    name: String,
    scalings: Vec<f64>,
}

impl CaptureRecording {
    pub fn create(out: &Path, s: &CaptureScenario) -> Result<Self, RecordError> {
        RecordingFile::check_path(out)?;
        Ok(CaptureRecording {
            out: out.to_path_buf(),
            name: s.name.clone(),
            scalings: s.campaign.variance_scalings_pct.clone(),
        })
    }
}

impl Recording<CaptureBench> for CaptureRecording {
    fn live(&mut self, _msg: &CaptureLive) {}
    fn finish(self: Box<Self>, r: &CaptureResults) -> Result<RecordSummary, RecordError> {
        let mut f = RecordingFile::create(&self.out, &self.name, layout(r))?;
        match log(&mut f.recorder, r, &self.scalings) {
            Ok(()) => f.finish(),
            Err(e) => Err(f.abandon(format!("logging failed: {e}"))),
        }
    }
}

impl Record for CaptureBench {
    fn recording(s: &CaptureScenario, out: &Path) -> Result<Box<dyn Recording<Self>>, RecordError> {
        Ok(Box::new(CaptureRecording::create(out, s)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 18 item 16: the windows were drawn as 15:1 slivers. Drawn with the stated
    /// stretch, every window of the quick campaign is at most 4:1 (the 1-2-5 steps leave up
    /// to 1.5 × 2.5), and a window that is not elongated keeps equal metres.
    #[test]
    fn windows_are_drawn_wide_enough_to_read() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let s = crate::scenario::load(&root.join("scenarios/capture_quick.ron")).unwrap();
        let crate::catalogue::Results::Capture(r) =
            crate::catalogue::run(&s, &crate::monitor::NoMonitor)
        else {
            panic!("not a capture result");
        };
        let mut stretched = 0;
        for (k, d) in Definition::ALL.iter().enumerate() {
            let f = window_stretch(&r, k);
            assert!(
                f[0] == 1.0 || f[1] == 1.0,
                "{d:?}: one axis keeps its metres"
            );
            let mut ext = [0.0f64; 2];
            for w in r.windows.iter().filter(|w| w.definition == *d) {
                if let Some(e) = &w.covariance {
                    for p in outline(e.mean_m, e.a_m, e.b_m, e.theta_deg, 48) {
                        for i in 0..2 {
                            ext[i] = ext[i].max((p[i] * f[i]).abs());
                        }
                    }
                }
            }
            let aspect = ext[0].max(ext[1]) / ext[0].min(ext[1]);
            assert!(aspect <= 4.0, "{d:?}: drawn {aspect:.1}:1 with {f:?}");
            stretched += (f != [1.0, 1.0]) as usize;
        }
        assert!(stretched >= 1, "the quick campaign's windows are elongated");
    }
}
