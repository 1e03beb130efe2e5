//! Quad-trap runs as rerun entities. A shot (a single shot, or a series' example shot) is
//! streamed frame by frame (every 10 ms of simulated time) on the `sim_time` timeline: the
//! four spreader bars, the corner blocks, the guy wires to the attachment point (the origin),
//! the corner plates, the payload body, boom and knob, and the contact forces on the payload
//! as arrows; the half-sides of the square as a time series (m). At the end, the DAQ's
//! accelerometer record (what the report's figures show, 500 Hz, g) is logged as time
//! series, one view per sensor (node 1, node 3, payload), with the stage marks found on the
//! traces; the table of the run as a text document; an acceptance map as points.

use super::layout::{Node, View};
use super::{Record, Recording};
use super::{RecordError, RecordSummary, Recorder, RecordingFile};
use crate::quadtrap::acceptance::AcceptanceMap;
use crate::quadtrap::sensors::CHANNELS;
use crate::quadtrap::{QuadTrapBench, QuadTrapResults, QuadTrapScenario, ShotFrame, Study};
use std::path::Path;

/// Newtons to metres for the contact-force arrows (1 mm per N: a 100 N hit draws 10 cm).
const FORCE_SCALE_M_PER_N: f32 = 1e-3;

/// Sensor views: (entity group, view title, channels).
const SENSORS: [(&str, &str, [usize; 3]); 3] = [
    ("node1", "node 1 accelerometer, DAQ (g)", [0, 1, 2]),
    ("node3", "node 3 accelerometer, DAQ (g)", [3, 4, 5]),
    ("payload", "payload accelerometer, DAQ (g)", [6, 7, 8]),
];

fn shows_shot(s: &QuadTrapScenario) -> bool {
    matches!(s.study, Study::Shot(_) | Study::Series { .. })
}

fn shows_map(s: &QuadTrapScenario) -> bool {
    matches!(s.study, Study::Acceptance(_) | Study::Capture(_))
}

/// The layout for a scenario's study.
pub fn layout(s: &QuadTrapScenario) -> Node {
    let text = View::text("results table", "/report").into();
    if shows_shot(s) {
        // The traces open on the event (the knob's pass over the plates and the closure,
        // ~0.5-2 s), not the whole record (30 s): from before the knob reaches the plates to
        // 1.5 s after it falls back below them, as the TUI's traces window does around
        // release and closure. The viewer zooms out to the whole record.
        let l = crate::quadtrap::shot::launch(s);
        let t0 = (l.t_apex_s - 0.5 * l.time_above_plates_s - 0.5).max(0.0);
        let t1 = l.t_apex_s + 0.5 * l.time_above_plates_s + 1.5;
        let series = |title: &str, origin: &str| -> Node {
            View::time_series(title, origin)
                .with_time_window(t0, t1)
                .into()
        };
        let mut ts: Vec<Node> = SENSORS
            .iter()
            .map(|(g, title, _)| series(title, &format!("/accel/{g}")))
            .collect();
        ts.push(series("half-sides of the square a, b (m)", "/shape"));
        ts.push(series(
            "stage marks on the node traces (stage no.)",
            "/stages",
        ));
        Node::horizontal([
            Node::vertical([
                View::spatial3d("trap and payload, lab frame, z up (m)", "/")
                    .with_contents(["+ /trap/**", "+ /payload/**", "+ /contacts/**"])
                    .into(),
                text,
            ])
            .with_shares([3.0, 1.0]),
            Node::grid(ts),
        ])
        .with_shares([1.2, 1.0])
    } else if shows_map(s) {
        Node::horizontal([
            View::spatial2d("acceptance map: captured (green), missed (red)", "/map").into(),
            text,
        ])
    } else {
        Node::vertical([text])
    }
}

fn v3(p: &[f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

/// A quad-trap recording fed while the run goes.
pub struct QuadTrapRecording {
    file: RecordingFile,
    bar_radius: f32,
    wire_radius: f32,
    block_radius: f32,
    boom_radius: f32,
    failed: Option<String>,
}

impl QuadTrapRecording {
    pub fn create(out: &std::path::Path, s: &QuadTrapScenario) -> Result<Self, RecordError> {
        let mut file = RecordingFile::create(out, &s.name, layout(s))?;
        let r = &mut file.recorder;
        let statics = (|| -> Result<(), super::LogError> {
            if shows_shot(s) {
                for (g, _, chans) in SENSORS {
                    for c in chans {
                        r.log_static(
                            &format!("accel/{g}/{}", axis_name(c)),
                            &rerun::SeriesLines::new().with_names([format!("{} [g]", CHANNELS[c])]),
                        )?;
                    }
                }
                for (n, label) in [("a", "a, x half-side [m]"), ("b", "b, y half-side [m]")] {
                    r.log_static(
                        &format!("shape/{n}"),
                        &rerun::SeriesLines::new().with_names([label]),
                    )?;
                }
                r.log_static(
                    "stages/marks",
                    &rerun::SeriesPoints::new().with_names(["stage (2 release .. 5 settled)"]),
                )?;
            }
            Ok(())
        })();
        if let Err(e) = statics {
            return Err(file.abandon(e.to_string()));
        }
        file.recorder.flush();
        Ok(Self {
            file,
            bar_radius: (s.trap.bar_diameter_m / 2.0) as f32,
            wire_radius: (s.trap.bar_diameter_m / 10.0) as f32,
            block_radius: (s.trap.block_size_m / 2.0) as f32,
            boom_radius: (s.payload.boom_diameter_m / 2.0) as f32,
            failed: None,
        })
    }

    fn frame(&mut self, f: &ShotFrame) -> Result<(), super::LogError> {
        let r = &mut self.file.recorder;
        r.rec.set_duration_secs("sim_time", f.t_s);
        let bars: Vec<Vec<[f32; 3]>> = f.bars.iter().map(|b| vec![v3(&b[0]), v3(&b[1])]).collect();
        let bar_colour = if f.released {
            rerun::Color::from_rgb(230, 150, 40)
        } else {
            rerun::Color::from_rgb(160, 160, 170)
        };
        r.log(
            "trap/bars",
            &rerun::LineStrips3D::new(bars)
                .with_radii([self.bar_radius])
                .with_colors([bar_colour])
                .with_labels(["bar 1", "bar 2", "bar 3", "bar 4"]),
        )?;
        let wires: Vec<Vec<[f32; 3]>> = f
            .blocks
            .iter()
            .map(|b| vec![[0.0, 0.0, 0.0], v3(b)])
            .collect();
        r.log(
            "trap/wires",
            &rerun::LineStrips3D::new(wires)
                .with_radii([self.wire_radius])
                .with_colors([rerun::Color::from_rgb(200, 200, 200)]),
        )?;
        r.log(
            "trap/blocks",
            &rerun::Points3D::new(f.blocks.iter().map(v3))
                .with_radii([self.block_radius])
                .with_colors([rerun::Color::from_rgb(90, 120, 200)])
                .with_labels(["node 1", "node 2", "node 3", "node 4"]),
        )?;
        let plates: Vec<Vec<[f32; 3]>> = f
            .plates
            .iter()
            .zip(&f.blocks)
            .map(|(p, b)| vec![v3(b), v3(&p[0]), v3(&p[1]), v3(&p[2]), v3(b)])
            .collect();
        r.log(
            "trap/plates",
            &rerun::LineStrips3D::new(plates)
                .with_radii([0.004])
                .with_colors([rerun::Color::from_rgb(120, 200, 120)]),
        )?;
        r.log(
            "payload/body",
            &rerun::LineStrips3D::new([vec![v3(&f.payload_base), v3(&f.payload_top)]])
                .with_radii([f.payload_radius_m as f32])
                .with_colors([rerun::Color::from_rgb(200, 80, 80)]),
        )?;
        r.log(
            "payload/boom",
            &rerun::LineStrips3D::new([vec![v3(&f.payload_top), v3(&f.knob)]])
                .with_radii([self.boom_radius])
                .with_colors([rerun::Color::from_rgb(240, 220, 80)]),
        )?;
        r.log(
            "payload/knob",
            &rerun::Points3D::new([v3(&f.knob)])
                .with_radii([f.knob_radius_m as f32])
                .with_colors([rerun::Color::from_rgb(240, 220, 80)]),
        )?;
        let (o, v): (Vec<[f32; 3]>, Vec<[f32; 3]>) = f
            .contacts
            .iter()
            .map(|(p, fv)| {
                (
                    v3(p),
                    [
                        fv[0] as f32 * FORCE_SCALE_M_PER_N,
                        fv[1] as f32 * FORCE_SCALE_M_PER_N,
                        fv[2] as f32 * FORCE_SCALE_M_PER_N,
                    ],
                )
            })
            .unzip();
        r.log(
            "contacts/forces",
            &rerun::Arrows3D::from_vectors(v)
                .with_origins(o)
                .with_colors([rerun::Color::from_rgb(255, 60, 200)]),
        )?;
        r.log("shape/a", &rerun::Scalars::single(f.a_m))?;
        r.log("shape/b", &rerun::Scalars::single(f.b_m))?;
        Ok(())
    }

    fn finish_inner(&mut self, res: &QuadTrapResults) -> Result<(), super::LogError> {
        let r = &mut self.file.recorder;
        // The frames' rows go out before the record's (one kind of row per flush).
        r.flush();
        let shot = res
            .shot
            .as_ref()
            .or(res.series.as_ref().and_then(|s| s.example.as_ref()));
        if let Some(s) = shot {
            if let Some(rec) = &s.record {
                let t_rel = s.truth.t_release_s.unwrap_or(0.0);
                let dense = (t_rel - 0.5, t_rel + 4.0);
                for k in 0..rec.len() {
                    let t = rec.time(k);
                    if !(t >= dense.0 && t <= dense.1) && k % 10 != 0 {
                        continue;
                    }
                    r.rec.set_duration_secs("sim_time", t);
                    for (g, _, chans) in SENSORS {
                        for c in chans {
                            if rec.present.contains(&c) {
                                r.log(
                                    &format!("accel/{g}/{}", axis_name(c)),
                                    &rerun::Scalars::single(rec.values[c][k]),
                                )?;
                            }
                        }
                    }
                }
                r.flush();
                let st = &s.stages;
                for (n, t) in [
                    (2.0, st.release),
                    (3.0, st.first_impact),
                    (4.0, st.second_impact),
                    (5.0, st.settled),
                ] {
                    if let Some(t) = t {
                        r.rec.set_duration_secs("sim_time", t);
                        r.log("stages/marks", &rerun::Scalars::single(n))?;
                    }
                }
                r.flush();
            }
        }
        r.rec.reset_time();
        if let Some(m) = res
            .acceptance
            .as_ref()
            .or(res.capture.as_ref().map(|c| &c.map))
        {
            log_map(r, m)?;
        }
        r.log_static(
            "report",
            &rerun::TextDocument::new(crate::report::quadtrap_table(res)),
        )?;
        Ok(())
    }
}

fn axis_name(c: usize) -> &'static str {
    ["x", "y", "z"][c % 3]
}

/// The map's evaluated points in its first two axes (a third axis: the points at its value
/// nearest 0), green captured, red missed.
fn log_map(r: &mut Recorder, m: &AcceptanceMap) -> Result<(), super::LogError> {
    if m.axes.len() < 2 || m.points.is_empty() {
        return Ok(());
    }
    let z0 = if m.axes.len() > 2 {
        m.points
            .iter()
            .map(|p| p.x[2])
            .min_by(|a, b| a.abs().total_cmp(&b.abs()))
    } else {
        None
    };
    let pts: Vec<_> = m
        .points
        .iter()
        .filter(|p| z0.is_none_or(|z| p.x[2] == z))
        .collect();
    // Scale each axis to [0, 100] so offsets in m and speeds in m/s share a square view.
    let (a, b) = (&m.axes[0], &m.axes[1]);
    let sx = |x: f64| (100.0 * (x - a.lo) / (a.hi - a.lo)) as f32;
    let sy = |y: f64| (100.0 * (b.hi - y) / (b.hi - b.lo)) as f32;
    r.log_static(
        "map/points",
        &rerun::Points2D::new(pts.iter().map(|p| [sx(p.x[0]), sy(p.x[1])]))
            .with_radii([0.8])
            .with_colors(pts.iter().map(|p| {
                if p.captured {
                    rerun::Color::from_rgb(60, 200, 80)
                } else {
                    rerun::Color::from_rgb(220, 60, 60)
                }
            })),
    )?;
    r.log_static(
        "map/axes",
        &rerun::TextDocument::new(format!(
            "x: {} from {} to {}; y (up): {} from {} to {}{}",
            a.axis.label(),
            a.lo,
            a.hi,
            b.axis.label(),
            b.lo,
            b.hi,
            z0.map_or(String::new(), |z| format!(
                "; {} = {z}",
                m.axes[2].axis.label()
            ))
        )),
    )?;
    Ok(())
}

impl Recording<QuadTrapBench> for QuadTrapRecording {
    fn live(&mut self, f: &ShotFrame) {
        if self.failed.is_none() {
            if let Err(e) = self.frame(f) {
                self.failed = Some(e.to_string());
            }
        }
    }
    fn finish(mut self: Box<Self>, r: &QuadTrapResults) -> Result<RecordSummary, RecordError> {
        if let Some(e) = self.failed.take() {
            return Err(self.file.abandon(format!("logging failed: {e}")));
        }
        match self.finish_inner(r) {
            Ok(()) => self.file.finish(),
            Err(e) => Err(self.file.abandon(format!("logging failed: {e}"))),
        }
    }
}

impl Record for QuadTrapBench {
    fn recording(
        s: &QuadTrapScenario,
        out: &Path,
    ) -> Result<Box<dyn Recording<Self>>, RecordError> {
        Ok(Box::new(QuadTrapRecording::create(out, s)?))
    }
}
