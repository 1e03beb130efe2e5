//! The quad-trap tab: the set-up that matters (geometry, estimates, launch, trigger), the
//! trap from above and from the side (ratatui canvas) animated through the shot, the
//! accelerometer traces with the stages marked, the series table with a capture-rate gauge
//! and its interval, the design checks with their flags, the acceptance map with P(capture),
//! and the sensitivity table. Presentation only: every number comes from `QuadTrapResults`
//! and the frames the engine streams.

use std::any::Any;
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Circle, Line as CLine};
use ratatui::widgets::{Axis, Block, Chart, Dataset, Gauge, GraphType, Paragraph, Wrap};
use ratatui::Frame;

use super::scroll::{self, Viewport};
use super::tab::{
    done_status, standard_job, Cmd, Ctx, JobOut, JobRefused, JobSpec, Tab, TabFor, TabKey, TabView,
};
use crate::catalogue::{Member, Results, Scenario, WorkbenchId};
use crate::engine::Engine;
use crate::quadtrap::sensors::CHANNELS;
use crate::quadtrap::{
    shot, QuadTrapBench, QuadTrapResults, QuadTrapScenario, ShotFrame, ShotResult, Study, Trigger,
};
use crate::report::quadtrap as text;
use crate::report::sig;

/// The quad-trap tab's views, in order.
pub const QUADTRAP_VIEWS: [&str; 7] = [
    "Setup",
    "Shot",
    "Traces",
    "Series",
    "Design",
    "Map",
    "Sensitivity",
];

mod key {
    pub const PLAY: u16 = 1;
    pub const BACK: u16 = 2;
    pub const FORWARD: u16 = 3;
    pub const ZOOM: u16 = 4;
}

const KEYS: [TabKey; 4] = [
    TabKey::new(KeyCode::Char('p'), "p", key::PLAY, "play / pause the shot"),
    TabKey::new(KeyCode::Char(','), ",", key::BACK, "shot: 50 ms back"),
    TabKey::new(KeyCode::Char('.'), ".", key::FORWARD, "shot: 50 ms on"),
    TabKey::new(
        KeyCode::Char('z'),
        "z",
        key::ZOOM,
        "traces: whole record / around the capture",
    ),
];

/// Frames per animation tick (10 ms of simulated time each) and the tick: 10 ms of
/// simulated time per 40 ms of wall time, a quarter of real time.
const TICK: Duration = Duration::from_millis(40);

/// The quad-trap tab.
pub struct QuadTrapTab {
    pub results: Option<QuadTrapResults>,
    /// The frames of the shot shown (streamed while it runs).
    pub frames: Vec<ShotFrame>,
    rx: Option<Receiver<ShotFrame>>,
    /// The frame shown.
    pub frame: usize,
    pub playing: bool,
    /// Traces: the whole record instead of the capture window.
    pub whole_record: bool,
    /// Inner width of the last text view drawn (the design table wraps to it).
    text_width: std::cell::Cell<usize>,
    /// What each text view (Setup, Series, Design, Map, Sensitivity) showed at the last
    /// frame, for scrolling.
    vp: [Viewport; 7],
}

impl TabFor for QuadTrapBench {
    fn tab() -> Box<dyn Tab> {
        Box::new(QuadTrapTab {
            results: None,
            frames: Vec::new(),
            rx: None,
            frame: 0,
            playing: false,
            whole_record: false,
            vp: Default::default(),
            text_width: std::cell::Cell::new(118),
        })
    }
}

impl QuadTrapTab {
    /// The shot with traces: the single shot, or the series' example shot.
    pub fn shot(&self) -> Option<&ShotResult> {
        let r = self.results.as_ref()?;
        r.shot
            .as_ref()
            .or(r.series.as_ref().and_then(|s| s.example.as_ref()))
    }

    /// The part of the shot worth watching: from 0.3 s before release to 1.5 s after
    /// closure (or 3 s after release), as frame indices.
    pub fn window(&self) -> (usize, usize) {
        let n = self.frames.len();
        if n == 0 {
            return (0, 0);
        }
        let Some(s) = self.shot() else {
            return (0, n - 1);
        };
        let t_rel = s.truth.t_release_s.unwrap_or(self.frames[0].t_s);
        let t_end = s.truth.t_closed_s.map_or(t_rel + 3.0, |t| t + 1.5);
        let i0 = self.frames.partition_point(|f| f.t_s < t_rel - 0.3);
        let i1 = self.frames.partition_point(|f| f.t_s <= t_end);
        (i0.min(n - 1), i1.saturating_sub(1).max(i0).min(n - 1))
    }

    /// Show the frame at the most telling moment (closure, else the first impact, else the
    /// window's end) without playing: what a snapshot shows.
    pub fn show_closure(&mut self) {
        let t = self
            .shot()
            .and_then(|s| s.truth.t_closed_s.or(s.first_impact().map(|i| i.t_s)));
        self.playing = false;
        self.frame = match t {
            Some(t) => self
                .frames
                .partition_point(|f| f.t_s < t)
                .min(self.frames.len().saturating_sub(1)),
            None => self.window().1,
        };
    }
}

impl Tab for QuadTrapTab {
    fn id(&self) -> WorkbenchId {
        QuadTrapBench::ID
    }
    fn views(&self) -> &'static [&'static str] {
        &QUADTRAP_VIEWS
    }
    fn keys(&self) -> &'static [TabKey] {
        &KEYS
    }
    fn hint(&self) -> &'static str {
        "p:play ,/.:step z:zoom"
    }
    fn on_select(&mut self, _entry: usize, _v: &mut TabView, _ctx: &Ctx) {
        self.results = None;
        self.frames.clear();
        self.frame = 0;
        self.playing = false;
    }
    fn run_job(&mut self, s: &Scenario, entry: usize, ctx: &Ctx) -> Result<JobSpec, JobRefused> {
        let sc = QuadTrapBench::scenario(s)
            .ok_or(JobRefused::WrongWorkbench {
                expected: "quad-trap",
            })?
            .clone();
        let (tx, rx) = channel();
        self.rx = Some(rx);
        self.frames.clear();
        self.frame = 0;
        self.playing = false;
        let wake = ctx.wake.clone();
        let mut n = 0usize;
        Ok(standard_job::<QuadTrapBench>(
            sc,
            entry,
            ctx.record.clone(),
            move |f: &ShotFrame, _m| {
                let _ = tx.send(f.clone());
                n += 1;
                if n.is_multiple_of(10) {
                    wake();
                }
            },
        ))
    }
    fn on_key(&mut self, id: u16, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        match id {
            key::PLAY => {
                if self.frames.is_empty() {
                    return Cmd::Status("no shot to play: this study has none, or r runs".into());
                }
                self.playing = !self.playing;
                if self.playing {
                    let (a, b) = self.window();
                    if self.frame >= b || self.frame < a {
                        self.frame = a;
                    }
                }
                Cmd::Status(if self.playing {
                    "playing at 1/4 real time (p pauses)".into()
                } else {
                    "paused".into()
                })
            }
            key::BACK | key::FORWARD => {
                self.playing = false;
                let n = self.frames.len();
                if n > 0 {
                    self.frame = if id == key::BACK {
                        self.frame.saturating_sub(5)
                    } else {
                        (self.frame + 5).min(n - 1)
                    };
                }
                Cmd::None
            }
            key::ZOOM => {
                self.whole_record = !self.whole_record;
                Cmd::Status(if self.whole_record {
                    "traces: the whole record".into()
                } else {
                    "traces: around the capture".into()
                })
            }
            _ => Cmd::None,
        }
    }
    fn poll(&mut self) -> bool {
        let Some(rx) = &self.rx else {
            return false;
        };
        let before = self.frames.len();
        self.frames.extend(rx.try_iter());
        if self.frames.len() != before {
            // Follow the run live.
            self.frame = self.frames.len() - 1;
            true
        } else {
            false
        }
    }
    fn on_done(&mut self, out: JobOut, entry: Option<usize>, v: &TabView) -> String {
        self.poll();
        self.rx = None;
        let mut status = done_status(out.results.as_ref(), out.recorded.as_ref());
        if entry == v.current {
            if let Some(Results::QuadTrap(r)) = out.results {
                let fails = QuadTrapBench::failed_checks(&r);
                if !fails.is_empty() {
                    status = format!("{status}; FAILED: {}", fails.join("; "));
                }
                self.results = Some(*r);
                self.show_closure();
            }
        }
        status
    }
    fn rows(&self, view: usize, _ctx: &Ctx) -> usize {
        // The text views scroll (their selection is the first line shown).
        self.vp.get(view).map_or(0, Viewport::rows)
    }
    fn draw(&self, f: &mut Frame, area: Rect, v: &TabView, ctx: &Ctx) {
        let sc = ctx.entry(v).and_then(|e| e.scenario::<QuadTrapBench>());
        match v.view {
            0 => setup(f, area, sc, self.results.as_ref(), v.sel(0), &self.vp[0]),
            1 => shot_view(f, area, self),
            2 => traces(f, area, self),
            k => self.text_view(f, area, k, v.sel(k)),
        }
    }
    fn tick_interval(&self) -> Option<Duration> {
        (self.playing && !self.frames.is_empty()).then_some(TICK)
    }
    fn tick(&mut self) -> bool {
        if !self.playing {
            return false;
        }
        let (_, b) = self.window();
        if self.frame >= b {
            self.playing = false;
        } else {
            self.frame += 1;
        }
        true
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl QuadTrapTab {
    /// The text of the table views (Series, Design, Map, Sensitivity).
    fn view_text(&self, view: usize, width: usize) -> Option<String> {
        let r = self.results.as_ref()?;
        let mut o = String::new();
        match view {
            3 => text::series(&mut o, r.series.as_ref()?),
            4 => {
                text::design_at(&mut o, r.design.as_ref()?, width);
                if !r.checks.checks.is_empty() {
                    o.push_str("\nchecks (gating):\n");
                    for k in &r.checks.checks {
                        o.push_str(&crate::report::check_line(k));
                        o.push('\n');
                    }
                }
            }
            5 => {
                if let Some(c) = &r.capture {
                    text::capture(&mut o, c);
                } else {
                    text::acceptance(&mut o, r.acceptance.as_ref()?);
                }
            }
            6 => text::sensitivity(&mut o, r.sensitivity.as_ref()?),
            _ => return None,
        }
        if view == 3 && !r.checks.claims.is_empty() {
            o.push_str("\nthe report's claims (checked, not gating):\n");
            for k in &r.checks.claims {
                o.push_str(&crate::report::check_line(k));
                o.push('\n');
            }
        }
        Some(o.trim_start_matches('\n').to_string())
    }

    fn text_view(&self, f: &mut Frame, area: Rect, view: usize, sel: usize) {
        let title = format!(" {} ", QUADTRAP_VIEWS[view].to_lowercase());
        let width = area.width.saturating_sub(2) as usize;
        self.text_width.set(width);
        let Some(t) = self.view_text(view, width) else {
            let msg = match &self.results {
                None => "no results yet: press r to run (o picks a scenario)".to_string(),
                Some(_) => format!(
                    "this scenario's study has no {} part; o picks another (QT1-QT4: Series, \
                     design_checks: Design, fullscale_capture: Map, sensitivity: Sensitivity)",
                    QUADTRAP_VIEWS[view].to_lowercase()
                ),
            };
            f.render_widget(
                Paragraph::new(msg)
                    .wrap(Wrap { trim: false })
                    .block(Block::bordered().title(title)),
                area,
            );
            return;
        };
        let mut body = area;
        // A gauge on top: the series' capture rate, or P(capture).
        let gauge = self.results.as_ref().and_then(|r| match view {
            3 => r.series.as_ref().map(|s| {
                let p = &s.capture;
                (
                    p.rate,
                    format!(
                        "capture {} of {} = {:.1} %  (95 % Wilson {:.1}-{:.1} %)",
                        p.successes,
                        p.trials,
                        100.0 * p.rate,
                        100.0 * p.wilson.0,
                        100.0 * p.wilson.1
                    ),
                )
            }),
            5 => r.capture.as_ref().map(|c| {
                (
                    c.nominal.p,
                    format!(
                        "P(capture) {:.4}  (Wilson {:.4}-{:.4}; bounds {:.4}-{:.4})",
                        c.nominal.p,
                        c.nominal.wilson.0,
                        c.nominal.wilson.1,
                        c.nominal.lower,
                        c.nominal.upper
                    ),
                )
            }),
            _ => None,
        });
        if let Some((p, label)) = gauge {
            let [g, rest] =
                Layout::vertical([Constraint::Length(3), Constraint::Min(1)]).areas(area);
            let colour = if p >= 0.75 { Color::Green } else { Color::Red };
            f.render_widget(
                Gauge::default()
                    .block(Block::bordered())
                    .gauge_style(Style::new().fg(colour))
                    .ratio(if p.is_finite() {
                        p.clamp(0.0, 1.0)
                    } else {
                        0.0
                    })
                    .label(label),
                g,
            );
            body = rest;
        }
        let lines: Vec<Line> = t
            .lines()
            .map(|l| {
                let s = l.to_string();
                if s.starts_with("FAIL") || s.contains("DIFFERS") || s.contains("CONTRADICTS") {
                    Line::from(s).fg(Color::Red)
                } else if s.starts_with("PASS") {
                    Line::from(s).fg(Color::Green)
                } else if s.starts_with("--") || s.ends_with(':') {
                    Line::from(s).add_modifier(Modifier::BOLD)
                } else {
                    Line::from(s)
                }
            })
            .collect();
        scroll::text(
            f,
            body,
            Block::bordered().title(title),
            lines,
            sel,
            &self.vp[view],
        );
    }
}

fn kv(k: &str, v: String) -> Line<'static> {
    Line::from(vec![
        Span::styled(format!("{k:<16}"), Style::new().bold()),
        Span::raw(v),
    ])
}

fn study_text(s: &QuadTrapScenario) -> String {
    match &s.study {
        Study::Shot(_) => "one shot with its traces".into(),
        Study::Series { shots, seed, .. } => format!("series of {shots} shots, seed {seed}"),
        Study::DesignChecks(_) => "design checks (A 4.1.3-4.1.4, 4.6)".into(),
        Study::Acceptance(a) => format!("acceptance map over {} axes", a.axes.len()),
        Study::Capture(k) => format!("P(capture), {} window draws", k.draws),
        Study::Sensitivity(k) => format!("sensitivity, factors {:?}", k.factors),
    }
}

fn trigger_text(s: &QuadTrapScenario) -> String {
    match &s.trigger {
        Trigger::FixedDelay { delay_s } => format!(
            "fixed delay {} s (sd {} s)",
            sig(delay_s.mean()),
            sig(delay_s.sd())
        ),
        Trigger::TunedDelay { offset_s } => format!(
            "tuned delay: ideal + {} s (sd {} s)",
            sig(offset_s.mean()),
            sig(offset_s.sd())
        ),
        Trigger::Ranger(r) => format!(
            "IR ranger GP2Y0A02YK fires at {} m ({} Hz)",
            sig(r.threshold_m),
            sig(1.0 / r.period_s)
        ),
    }
}

fn setup(
    f: &mut Frame,
    area: Rect,
    sc: Option<&QuadTrapScenario>,
    r: Option<&QuadTrapResults>,
    first: usize,
    vp: &Viewport,
) {
    let Some(s) = sc else {
        f.render_widget(
            Paragraph::new("press o to pick a quad-trap scenario (quadtrap_*.ron)")
                .block(Block::bordered().title(" setup ")),
            area,
        );
        return;
    };
    let l = shot::launch(s);
    let t = &s.trap;
    let p = &s.payload;
    let mut lines = vec![
        Line::from(s.description.clone()).italic(),
        kv("study", study_text(s)),
        kv(
            "frame accel.",
            format!(
                "{} m/s² ({:.2} g)",
                sig(s.gravity_m_s2),
                s.gravity_m_s2 / crate::units::STANDARD_GRAVITY_M_S2
            ),
        ),
        kv(
            "trap",
            format!(
                "bars {} m x {} m, {} kg; blocks {} kg; open side {} m",
                sig(t.bar_length_m),
                sig(t.bar_diameter_m),
                sig(t.bar_mass_kg),
                sig(t.block_mass_kg),
                sig(t.open_side_m)
            ),
        ),
        kv(
            "wires (est.)",
            format!(
                "{} m, {} N/m, release angle {:.1}°",
                sig(t.wire_length_m),
                sig(t.wire_stiffness_n_m),
                l.release_angle_deg
            ),
        ),
        kv(
            "springs (est.)",
            format!(
                "{} N/m, slack at {} m; bearings {} N s/m, {} N",
                sig(t.spring_rate_n_m),
                sig(t.spring_slack_side_m),
                sig(t.slide_damping_n_s_m),
                sig(t.slide_friction_n)
            ),
        ),
        kv(
            "payload",
            format!(
                "{} kg, boom {} m (est.), knob {} m",
                sig(p.mass_kg),
                sig(p.boom_length_m),
                sig(p.knob_radius_m)
            ),
        ),
        kv(
            "launch",
            format!(
                "trap height {} m (est.), {:.3} m/s, apex {} m above the closed plates",
                sig(s.launch.trap_height_m),
                l.speed_m_s,
                sig(s.launch.apex_above_plates_m)
            ),
        ),
        kv(
            "timing",
            format!(
                "separation {:.3} s, knob apex {:.3} s, above plates {:.3} s",
                l.t_separation_s, l.t_apex_s, l.time_above_plates_s
            ),
        ),
        kv("trigger", trigger_text(s)),
        kv(
            "sensors",
            format!(
                "{:?} at {} Hz x {} samples ({} s), {} Hz bandwidth, {} g noise",
                s.sensors.layout,
                sig(s.sensors.sample_rate_hz),
                s.sensors.samples,
                sig(s.sensors.record_s()),
                sig(s.sensors.bandwidth_hz),
                sig(s.sensors.noise_g)
            ),
        ),
        kv(
            "integrator",
            format!(
                "RKF45 (BDF when quiet), rtol {} atol {}",
                sig(s.integrator.rtol),
                sig(s.integrator.atol)
            ),
        ),
    ];
    if let Some(r) = r {
        lines.push(kv(
            "closure",
            format!(
                "empty trap closes in {} s; ideal release {:.4} s",
                r.closure_s.map_or("-".into(), |c| format!("{c:.4}")),
                r.ideal_release_s
            ),
        ));
    }
    let block = Block::bordered().title(format!(" {} · setup ", s.name));
    scroll::text(f, area, block, lines, first, vp);
}

/// Draw a frame in one projection: `(u, v)` picks the axes (0 x, 1 y, 2 z).
fn projection<'a>(
    fr: &'a ShotFrame,
    title: String,
    u: usize,
    v: usize,
    ub: [f64; 2],
    vb: [f64; 2],
) -> Canvas<'a, impl Fn(&mut ratatui::widgets::canvas::Context) + 'a> {
    Canvas::default()
        .block(Block::bordered().title(title))
        .marker(Marker::Braille)
        .x_bounds(ub)
        .y_bounds(vb)
        .paint(move |ctx| {
            let line =
                |ctx: &mut ratatui::widgets::canvas::Context, a: &[f64; 3], b: &[f64; 3], c| {
                    ctx.draw(&CLine {
                        x1: a[u],
                        y1: a[v],
                        x2: b[u],
                        y2: b[v],
                        color: c,
                    })
                };
            let origin = [0.0; 3];
            for b in &fr.blocks {
                line(ctx, &origin, b, Color::DarkGray);
            }
            for p in &fr.plates {
                line(ctx, &p[0], &p[1], Color::Green);
                line(ctx, &p[1], &p[2], Color::Green);
            }
            let bar = if fr.released {
                Color::Yellow
            } else {
                Color::Gray
            };
            for b in &fr.bars {
                line(ctx, &b[0], &b[1], bar);
            }
            line(ctx, &fr.payload_base, &fr.payload_top, Color::Red);
            line(ctx, &fr.payload_top, &fr.knob, Color::LightYellow);
            ctx.draw(&Circle {
                x: fr.knob[u],
                y: fr.knob[v],
                radius: fr.knob_radius_m,
                color: Color::LightYellow,
            });
            for (p, fv) in &fr.contacts {
                let tip = [
                    p[0] + fv[0] * 1e-3,
                    p[1] + fv[1] * 1e-3,
                    p[2] + fv[2] * 1e-3,
                ];
                line(ctx, p, &tip, Color::Magenta);
            }
            for (k, b) in fr.blocks.iter().enumerate() {
                ctx.print(b[u], b[v], format!("{}", k + 1));
            }
        })
}

fn shot_view(f: &mut Frame, area: Rect, tab: &QuadTrapTab) {
    let Some(fr) = tab.frames.get(tab.frame) else {
        let msg = if tab.results.is_some() {
            "this study runs no single shot to show (Series, Shot and the QT files do)"
        } else {
            "no shot yet: press r to run"
        };
        f.render_widget(
            Paragraph::new(msg).block(Block::bordered().title(" shot ")),
            area,
        );
        return;
    };
    let [pics, info] =
        Layout::horizontal([Constraint::Percentage(68), Constraint::Percentage(32)]).areas(area);
    let [top, side] =
        Layout::horizontal([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(pics);
    // Bounds from the first frame (the open trap): the corner radius sets the scale.
    let f0 = &tab.frames[0];
    let reach = f0
        .blocks
        .iter()
        .map(|b| b[0].abs().max(b[1].abs()))
        .fold(0.1, f64::max)
        * 1.5;
    let zb = f0.blocks[0][2];
    let aspect = |r: Rect| {
        (r.width.saturating_sub(2) as f64) / (2.0 * r.height.saturating_sub(2).max(1) as f64)
    };
    let at = aspect(top);
    f.render_widget(
        projection(
            fr,
            format!(" from above (x, y), t = {:.2} s ", fr.t_s),
            0,
            1,
            [-reach * at.max(1.0), reach * at.max(1.0)],
            [-reach / at.min(1.0), reach / at.min(1.0)],
        ),
        top,
    );
    let as_ = aspect(side);
    let span = 2.0 * reach;
    let zc = zb - 0.4 * span;
    f.render_widget(
        projection(
            fr,
            " from the side (x, z) ".into(),
            0,
            2,
            [-span * as_.max(1.0) / 1.0, span * as_.max(1.0)],
            [zc - span, zc + span],
        ),
        side,
    );
    let mut lines = vec![
        kv("t", format!("{:.3} s", fr.t_s)),
        kv(
            "state",
            if fr.released {
                "released".into()
            } else {
                "held open".into()
            },
        ),
        kv(
            "half-sides",
            format!("a {:.3} m, b {:.3} m", fr.a_m, fr.b_m),
        ),
        kv(
            "node 1 (g)",
            format!(
                "{:+.2} {:+.2} {:+.2}",
                fr.accel_g[0], fr.accel_g[1], fr.accel_g[2]
            ),
        ),
        kv(
            "node 3 (g)",
            format!(
                "{:+.2} {:+.2} {:+.2}",
                fr.accel_g[3], fr.accel_g[4], fr.accel_g[5]
            ),
        ),
        kv("payload z (g)", format!("{:+.2}", fr.accel_g[8])),
        kv("contacts", format!("{}", fr.contacts.len())),
    ];
    if let Some(s) = tab.shot() {
        lines.push(Line::from(""));
        lines.push(kv("outcome", s.outcome.label().into()));
        lines.push(kv(
            "release",
            s.truth
                .t_release_s
                .map_or("-".into(), |t| format!("{t:.4} s")),
        ));
        lines.push(kv(
            "closed",
            s.truth
                .t_closed_s
                .map_or("-".into(), |t| format!("{t:.4} s")),
        ));
        lines.push(Line::from("impacts:").bold());
        for i in s.impacts.iter().take(8) {
            let style = if i.t_s <= fr.t_s {
                Style::new().fg(Color::Yellow)
            } else {
                Style::new()
            };
            lines.push(Line::styled(
                format!(
                    " {:.4} s {} / {} {:.2} m/s",
                    i.t_s, i.trap_part, i.payload_part, i.speed_m_s
                ),
                style,
            ));
        }
        lines.push(kv(
            "peak (impacts)",
            format!(
                "trap {:.2} g, payload {:.2} g",
                s.peaks.impacts.node_true_g, s.peaks.impacts.payload_true_g
            ),
        ));
    }
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(" p play · ,/. step ")),
        info,
    );
}

/// Min and max of each of `width` buckets of `values[k0..k1]`, as chart points (keeps the
/// spikes that plain decimation would drop).
fn envelope(values: &[f64], rate: f64, k0: usize, k1: usize, width: usize) -> Vec<(f64, f64)> {
    let n = k1.saturating_sub(k0);
    if n == 0 {
        return vec![];
    }
    let buckets = width.max(1).min(n);
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let a = k0 + b * n / buckets;
        let e = (k0 + (b + 1) * n / buckets).max(a + 1);
        let (mut lo, mut hi, mut klo, mut khi) = (f64::INFINITY, f64::NEG_INFINITY, a, a);
        for (k, &v) in values.iter().enumerate().take(e).skip(a) {
            if v < lo {
                lo = v;
                klo = k;
            }
            if v > hi {
                hi = v;
                khi = k;
            }
        }
        let (p, q) = if klo <= khi {
            ((klo, lo), (khi, hi))
        } else {
            ((khi, hi), (klo, lo))
        };
        out.push((p.0 as f64 / rate, p.1));
        out.push((q.0 as f64 / rate, q.1));
    }
    out
}

fn traces(f: &mut Frame, area: Rect, tab: &QuadTrapTab) {
    let Some((s, rec)) = tab.shot().and_then(|s| s.record.as_ref().map(|r| (s, r))) else {
        f.render_widget(
            Paragraph::new(if tab.results.is_some() {
                "this study keeps no accelerometer record (Shot and Series studies do)"
            } else {
                "no traces yet: press r to run"
            })
            .block(Block::bordered().title(" traces ")),
            area,
        );
        return;
    };
    let t_rel = s.truth.t_release_s.unwrap_or(0.0);
    let (t0, t1) = if tab.whole_record || rec.is_empty() {
        (0.0, rec.len() as f64 / rec.rate_hz)
    } else {
        // From just before release to 1 s after closure (2 s after release if it never
        // closes): the stages 2-4; `z` shows the whole record with stage 5.
        let end = s.truth.t_closed_s.map_or(t_rel + 2.0, |t| t + 1.0);
        ((t_rel - 0.2).max(0.0), end)
    };
    let k0 = ((t0 * rec.rate_hz) as usize).min(rec.len());
    let k1 = ((t1 * rec.rate_hz).ceil() as usize).min(rec.len());
    let rows = Layout::vertical([
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
        Constraint::Ratio(1, 3),
    ])
    .split(area);
    let colours = [Color::Red, Color::Green, Color::Cyan];
    let st = &s.stages;
    let marks: Vec<(f64, &str)> = [
        (st.release, "2"),
        (st.first_impact, "3"),
        (st.second_impact, "4"),
        (st.settled, "5"),
    ]
    .into_iter()
    .filter_map(|(t, n)| t.map(|t| (t, n)))
    .filter(|(t, _)| *t >= t0 && *t <= t1)
    .collect();
    for (row, (name, chans)) in rows.iter().zip([
        ("node 1", [0usize, 1, 2]),
        ("node 3", [3, 4, 5]),
        ("payload", [6, 7, 8]),
    ]) {
        let width = row.width.saturating_sub(8) as usize;
        let data: Vec<(usize, Vec<(f64, f64)>)> = chans
            .iter()
            .filter(|c| rec.present.contains(c))
            .map(|&c| (c, envelope(&rec.values[c], rec.rate_hz, k0, k1, width)))
            .collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (_, d) in &data {
            for p in d {
                lo = lo.min(p.1);
                hi = hi.max(p.1);
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        let pad = 0.05 * (hi - lo).max(0.1);
        let (lo, hi) = (lo - pad, hi + pad);
        let mark_lines: Vec<[(f64, f64); 2]> =
            marks.iter().map(|(t, _)| [(*t, lo), (*t, hi)]).collect();
        let mut ds: Vec<Dataset> = data
            .iter()
            .map(|(c, d)| {
                Dataset::default()
                    .name(CHANNELS[*c].rsplit(' ').next().unwrap_or("").to_string())
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(colours[c % 3]))
                    .data(d)
            })
            .collect();
        for m in &mark_lines {
            ds.push(
                Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(Color::DarkGray))
                    .data(m),
            );
        }
        let stage_txt: Vec<String> = marks.iter().map(|(t, n)| format!("{n}@{t:.2}")).collect();
        let chart = Chart::new(ds)
            .block(Block::bordered().title(format!(
                " {name} specific force, DAQ (g) · stages {} · z: zoom ",
                stage_txt.join(" ")
            )))
            .x_axis(
                Axis::default()
                    .bounds([t0, t1])
                    .labels([format!("{t0:.2} s"), format!("{t1:.2} s")]),
            )
            .y_axis(
                Axis::default()
                    .bounds([lo, hi])
                    .labels([format!("{lo:.1}"), format!("{hi:.1}")]),
            );
        f.render_widget(chart, *row);
    }
}
