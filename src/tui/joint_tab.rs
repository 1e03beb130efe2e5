//! The spatial-joint tab: the joint drawn from two sides under operator control (keys act
//! as a joystick), the pose table, the workspace and dexterity map, the sun-tracking
//! histories and the load sweep. Presentation only: the kinematics, the follower and every
//! number come from `crate::joint`.
//!
//! The operator's follower ticks only while something moves (a rate is set or the
//! actuators have not reached the command): idle, `tick_interval` is None and the app
//! blocks without CPU.

use std::any::Any;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::KeyCode;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::canvas::{Canvas, Line as CLine, Points};
use ratatui::widgets::{Axis, Block, Cell, Chart, Dataset, GraphType, Paragraph, Row, Table, Wrap};
use ratatui::Frame;

use super::tab::{
    done_status, Cmd, Ctx, JobOut, JobRefused, JobSpec, Tab, TabFor, TabKey, TabView,
};
use crate::catalogue::{Member, Results, Scenario, WorkbenchId};
use crate::joint::kinematics::V3;
use crate::joint::operator::{Axis as JAxis, Operator};
use crate::joint::skeleton::skeleton;
use crate::joint::{JointBench, JointResults, JointScenario};

/// The joint tab's views, in order.
pub const JOINT_VIEWS: [&str; 6] = ["Joint", "Poses", "Workspace", "Tracking", "Loads", "Thrust"];

pub mod key {
    pub const PITCH_UP: u16 = 1;
    pub const PITCH_DOWN: u16 = 2;
    pub const YAW_LEFT: u16 = 3;
    pub const YAW_RIGHT: u16 = 4;
    pub const PLUNGE_OUT: u16 = 5;
    pub const PLUNGE_IN: u16 = 6;
    pub const STOP: u16 = 7;
    pub const HOME: u16 = 8;
}

const KEYS: [TabKey; 8] = [
    TabKey::new(
        KeyCode::Char('w'),
        "w",
        key::PITCH_UP,
        "pitch rate + (tilt away)",
    ),
    TabKey::new(KeyCode::Char('s'), "s", key::PITCH_DOWN, "pitch rate −"),
    TabKey::new(
        KeyCode::Char('a'),
        "a",
        key::YAW_LEFT,
        "yaw rate − (azimuth)",
    ),
    TabKey::new(KeyCode::Char('d'), "d", key::YAW_RIGHT, "yaw rate +"),
    TabKey::new(KeyCode::Char('e'), "e", key::PLUNGE_OUT, "plunge rate +"),
    TabKey::new(KeyCode::Char('c'), "c", key::PLUNGE_IN, "plunge rate −"),
    TabKey::new(
        KeyCode::Char(' '),
        "Space",
        key::STOP,
        "stop: all rates to zero",
    ),
    TabKey::new(KeyCode::Char('b'), "b", key::HOME, "back to the home pose"),
];

/// The joint tab.
pub struct JointTab {
    pub results: Option<JointResults>,
    /// The operator's joystick and follower (from the current scenario).
    pub operator: Option<Operator>,
    last_tick: Option<Instant>,
}

impl TabFor for JointBench {
    fn tab() -> Box<dyn Tab> {
        Box::new(JointTab {
            results: None,
            operator: None,
            last_tick: None,
        })
    }
}

fn operator_for(s: &JointScenario) -> Option<Operator> {
    Operator::new(
        s.geometry.geometry(),
        s.operator.clone(),
        s.singularity_margin,
        s.geometry.plunge_nominal,
    )
}

impl JointTab {
    /// Advance the follower by `dt` seconds (the tick's measured interval).
    pub fn advance(&mut self, dt: f64) -> bool {
        match &mut self.operator {
            Some(op) if op.moving() => {
                op.step(dt);
                true
            }
            _ => false,
        }
    }
}

impl Tab for JointTab {
    fn id(&self) -> WorkbenchId {
        JointBench::ID
    }
    fn views(&self) -> &'static [&'static str] {
        &JOINT_VIEWS
    }
    fn keys(&self) -> &'static [TabKey] {
        &KEYS
    }
    fn hint(&self) -> &'static str {
        "w/s a/d e/c:joystick Space:stop b:home"
    }
    fn on_select(&mut self, entry: usize, _v: &mut TabView, ctx: &Ctx) {
        self.results = None;
        self.last_tick = None;
        self.operator = ctx.entries[entry]
            .scenario::<JointBench>()
            .and_then(operator_for);
    }
    fn run_job(&mut self, s: &Scenario, entry: usize, ctx: &Ctx) -> Result<JobSpec, JobRefused> {
        let sc = JointBench::scenario(s)
            .ok_or(JobRefused::WrongWorkbench { expected: "joint" })?
            .clone();
        if self.operator.is_none() {
            self.operator = operator_for(&sc);
        }
        Ok(super::tab::standard_job::<JointBench>(
            sc,
            entry,
            ctx.record.clone(),
            |_, _| {},
        ))
    }
    fn on_key(&mut self, id: u16, v: &mut TabView, ctx: &Ctx) -> Cmd {
        if self.operator.is_none() {
            self.operator = ctx
                .entry(v)
                .and_then(|e| e.scenario::<JointBench>())
                .and_then(operator_for);
        }
        let Some(op) = &mut self.operator else {
            return Cmd::Status("pick a joint scenario first (o)".into());
        };
        match id {
            key::PITCH_UP => op.nudge(JAxis::Pitch, 1.0),
            key::PITCH_DOWN => op.nudge(JAxis::Pitch, -1.0),
            key::YAW_LEFT => op.nudge(JAxis::Yaw, -1.0),
            key::YAW_RIGHT => op.nudge(JAxis::Yaw, 1.0),
            key::PLUNGE_OUT => op.nudge(JAxis::Plunge, 1.0),
            key::PLUNGE_IN => op.nudge(JAxis::Plunge, -1.0),
            key::STOP => op.stop(),
            key::HOME => {
                let (g, s, m, p) = (op.geometry.clone(), op.spec.clone(), op.margin, op.plunge);
                if let Some(h) = Operator::new(g, s, m, p) {
                    // The command jumps home; the actuators follow at their rate limit.
                    let theta = op.theta;
                    *op = h;
                    op.theta = theta;
                }
            }
            _ => return Cmd::None,
        }
        // Keys act on the Joint view: show it.
        v.view = 0;
        self.last_tick = None;
        let op = self.operator.as_ref().expect("set above");
        Cmd::Status(format!(
            "rates: pitch {:+.1}°/s yaw {:+.1}°/s plunge {:+.4}/s",
            op.rates[0].to_degrees(),
            op.rates[1].to_degrees(),
            op.rates[2]
        ))
    }
    fn on_done(&mut self, out: JobOut, entry: Option<usize>, v: &TabView) -> String {
        let status = done_status(out.results.as_ref(), out.recorded.as_ref());
        if entry == v.current {
            if let Some(Results::Joint(r)) = out.results {
                self.results = Some(*r);
            }
        }
        status
    }
    fn rows(&self, view: usize, _ctx: &Ctx) -> usize {
        let Some(r) = &self.results else { return 0 };
        match view {
            1 => r.poses.len(),
            2 => r.workspace.as_ref().map_or(0, |w| w.levels.len()),
            _ => 0,
        }
    }
    fn draw(&self, f: &mut Frame, area: Rect, v: &TabView, ctx: &Ctx) {
        match v.view {
            0 => draw_joint(f, area, self),
            1 => draw_poses(f, area, self, v.sel(1), ctx),
            2 => draw_workspace(f, area, self, v.sel(2), ctx),
            3 => draw_tracking(f, area, self, ctx),
            4 => draw_loads(f, area, self, ctx),
            _ => draw_thrust(f, area, self, ctx),
        }
    }
    fn tick_interval(&self) -> Option<Duration> {
        self.operator
            .as_ref()
            .filter(|op| op.moving())
            .map(|op| Duration::from_millis(op.spec.tick_ms))
    }
    fn tick(&mut self) -> bool {
        let now = Instant::now();
        let nominal = self
            .operator
            .as_ref()
            .map_or(0.033, |op| op.spec.tick_ms as f64 / 1000.0);
        // Real time, but never more than three ticks at once (a stalled terminal).
        let dt = self
            .last_tick
            .map_or(nominal, |t| now.duration_since(t).as_secs_f64())
            .clamp(0.0, 3.0 * nominal);
        self.last_tick = Some(now);
        self.advance(dt)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

fn placeholder(f: &mut Frame, area: Rect, what: &str, ctx: &Ctx) {
    let msg = if ctx.running.is_some() {
        "running…".to_string()
    } else {
        format!("{what}: press Enter (or r) to run this scenario, o to pick one")
    };
    f.render_widget(
        Paragraph::new(msg)
            .wrap(Wrap { trim: false })
            .block(Block::bordered()),
        area,
    );
}

const LEG_COLOURS: [Color; 3] = [Color::Red, Color::Green, Color::Blue];

fn draw_joint(f: &mut Frame, area: Rect, tab: &JointTab) {
    let Some(op) = &tab.operator else {
        f.render_widget(
            Paragraph::new(
                "pick a joint scenario (o): the joint appears here under joystick control",
            )
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(" joint ")),
            area,
        );
        return;
    };
    let [pics, info] = Layout::vertical([Constraint::Min(6), Constraint::Length(6)]).areas(area);
    let [left, right] =
        Layout::horizontal([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(pics);
    let g = &op.geometry;
    let sk = skeleton(g, &op.theta);
    let reach = g.base_radius + g.link_length;
    for (rect, (ax, name)) in [left, right]
        .into_iter()
        .zip([(0usize, "x"), (1usize, "y")])
    {
        let aspect = (rect.width.saturating_sub(2) as f64)
            / (2.0 * rect.height.saturating_sub(2).max(1) as f64);
        let half_h = 0.55 * (reach + g.plunge_max * 0.5 + 1.5 * g.base_radius);
        let (zlo, zhi) = (-0.35 * reach, 2.0 * half_h - 0.35 * reach);
        let half_w = (half_h * aspect).max(reach * 1.1);
        let proj = move |p: &V3| (if ax == 0 { p.x } else { p.y }, p.z);
        let canvas = Canvas::default()
            .block(Block::bordered().title(format!(
                " seen along {} ({}–z plane) ",
                if ax == 0 { "−y" } else { "+x" },
                name
            )))
            .marker(Marker::Braille)
            .x_bounds([-half_w, half_w])
            .y_bounds([zlo, zhi])
            .paint(|c| {
                let Some(s) = &sk else { return };
                let line =
                    |c: &mut ratatui::widgets::canvas::Context, a: &V3, b: &V3, col: Color| {
                        let (x1, y1) = proj(a);
                        let (x2, y2) = proj(b);
                        c.draw(&CLine {
                            x1,
                            y1,
                            x2,
                            y2,
                            color: col,
                        });
                    };
                for w in s.base_circle.windows(2) {
                    line(c, &w[0], &w[1], Color::Cyan);
                }
                for w in s.distal_circle.windows(2) {
                    line(c, &w[0], &w[1], Color::Yellow);
                }
                for (i, col) in LEG_COLOURS.iter().enumerate() {
                    line(c, &s.base_joints[i], &s.midpoints[i], *col);
                    line(c, &s.midpoints[i], &s.distal_joints[i], *col);
                }
                for i in 0..3 {
                    line(
                        c,
                        &s.midpoints[i],
                        &s.midpoints[(i + 1) % 3],
                        Color::DarkGray,
                    );
                }
                line(c, &s.centre, &s.pointing_tip, Color::White);
                let mids: Vec<(f64, f64)> = s.midpoints.iter().map(&proj).collect();
                c.draw(&Points {
                    coords: &mids,
                    color: Color::White,
                });
            });
        f.render_widget(canvas, rect);
    }
    let m = op
        .pose()
        .map(|p| crate::joint::kinematics::measures(g, &op.theta, &p));
    let deg = |x: f64| x.to_degrees();
    let readings = g.readings(&op.theta).map(deg);
    let text = vec![
        Line::from(format!(
            "command: tilt {:6.2}° az {:6.2}° plunge {:.4}   rates: pitch {:+.1}°/s yaw {:+.1}°/s plunge {:+.4}/s{}",
            deg(op.tilt),
            deg(op.azimuth),
            op.plunge,
            deg(op.rates[0]),
            deg(op.rates[1]),
            op.rates[2],
            if op.at_edge { "  [workspace edge]" } else { "" }
        )),
        Line::from(format!(
            "actuators: {:8.3}° {:8.3}° {:8.3}°   lag behind command {:.3}°   limit {}°/s",
            readings[0],
            readings[1],
            readings[2],
            deg(op.lag()),
            op.spec.actuator_rate_limit_deg_s
        )),
        Line::from(match m {
            Some(m) => format!(
                "dexterity {:.3}  leg {:.3}  midplane {:.3}  constraint {:.3}  (margin {})",
                m.dexterity, m.leg, m.midplane, m.constraint, op.margin
            ),
            None => "no distal pose".into(),
        }),
        Line::from("w/s pitch  a/d yaw  e/c plunge  Space stop  b home  (a press nudges a rate)"),
    ];
    f.render_widget(
        Paragraph::new(text).block(Block::bordered().title(" operator tracking ")),
        info,
    );
}

fn draw_poses(f: &mut Frame, area: Rect, tab: &JointTab, sel: usize, ctx: &Ctx) {
    let Some(r) = &tab.results else {
        return placeholder(f, area, "poses", ctx);
    };
    let rows: Vec<Row> = r
        .poses
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let style = if k == sel {
                Style::new().reversed()
            } else {
                Style::new()
            };
            let cells = match (&p.actuator_deg, &p.measures) {
                (Some(a), Some(m)) => vec![
                    Cell::from(p.input.clone()),
                    Cell::from(format!("{:.2} {:.2} {:.2}", a[0], a[1], a[2])),
                    Cell::from(format!(
                        "{:.1}/{:.1}",
                        p.tilt_deg.unwrap_or(f64::NAN),
                        p.azimuth_deg.unwrap_or(f64::NAN)
                    )),
                    Cell::from(format!("{:.3}", m.dexterity)),
                    Cell::from(if p.singularity_free {
                        "free"
                    } else {
                        "NEAR SING."
                    }),
                ],
                _ => vec![
                    Cell::from(p.input.clone()),
                    Cell::from(p.why.clone().unwrap_or_default()),
                    Cell::from(""),
                    Cell::from(""),
                    Cell::from("OUT"),
                ],
            };
            Row::new(cells).style(style)
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Percentage(32),
            Constraint::Percentage(34),
            Constraint::Percentage(12),
            Constraint::Percentage(8),
            Constraint::Percentage(14),
        ],
    )
    .header(Row::new(["pose", "actuators (deg)", "tilt/az", "dex", ""]).style(Style::new().bold()))
    .block(Block::bordered().title(format!(" poses of {} ", r.name)));
    f.render_widget(t, area);
}

/// Shade of a measure: ' ' out of reach, then ·:-=+*#% by value.
fn shade(m: Option<f64>, margin: f64) -> (char, Color) {
    match m {
        None => (' ', Color::Reset),
        Some(x) if x < margin => ('!', Color::Red),
        Some(x) => {
            const RAMP: [char; 7] = ['·', ':', '-', '=', '+', '*', '#'];
            let k = ((x * 10.0) as usize).min(RAMP.len() - 1);
            (RAMP[k], Color::Green)
        }
    }
}

fn draw_workspace(f: &mut Frame, area: Rect, tab: &JointTab, sel: usize, ctx: &Ctx) {
    let Some(w) = tab.results.as_ref().and_then(|r| r.workspace.as_ref()) else {
        if tab.results.is_some() {
            f.render_widget(
                Paragraph::new("this scenario has no workspace map").block(Block::bordered()),
                area,
            );
            return;
        }
        return placeholder(f, area, "workspace", ctx);
    };
    let n = w.levels.len() as u16;
    let [top, bottom] =
        Layout::vertical([Constraint::Length(n + 3), Constraint::Min(4)]).areas(area);
    let rows: Vec<Row> = w
        .levels
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let style = if k == sel {
                Style::new().reversed()
            } else {
                Style::new()
            };
            Row::new(vec![
                Cell::from(format!("{:.4}", l.plunge)),
                Cell::from(format!("{:.0}°", l.reachable_cone_deg)),
                Cell::from(format!("{:.0}°", l.free_cone_deg)),
                Cell::from(format!("{} @{:.0}°", l.limited_by, l.limiting_azimuth_deg)),
                Cell::from(
                    l.hemisphere_min
                        .map_or("-".into(), |m| format!("{:.3}", m.min())),
                ),
                Cell::from(format!("{:.3}", l.reachable_sphere_fraction)),
                Cell::from(if k == w.best { "best" } else { "" }),
            ])
            .style(style)
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Length(9),
            Constraint::Length(7),
            Constraint::Length(7),
            Constraint::Length(18),
            Constraint::Length(9),
            Constraint::Length(7),
            Constraint::Length(5),
        ],
    )
    .header(
        Row::new([
            "plunge",
            "reach",
            "free",
            "limited by",
            "hemi min",
            "sphere",
            "",
        ])
        .style(Style::new().bold()),
    )
    .block(Block::bordered().title(format!(
        " free cone: tilt singularity-free at every azimuth (margin {}) ",
        w.margin
    )));
    f.render_widget(t, top);
    // The coarse map at the nominal plunge: rows = tilt, columns = azimuth.
    let h = bottom.height.saturating_sub(2) as usize;
    let rows = w.map_min_measure.len();
    let every = rows.div_ceil(h.max(1)).max(1);
    let mut lines = Vec::new();
    for (k, row) in w.map_min_measure.iter().enumerate().step_by(every) {
        let mut spans = vec![ratatui::text::Span::raw(format!(
            "{:>4.0}° ",
            k as f64 * w.map_tilt_step_deg
        ))];
        for m in row {
            let (ch, col) = shade(*m, w.margin);
            spans.push(ratatui::text::Span::styled(
                ch.to_string(),
                Style::new().fg(col),
            ));
        }
        lines.push(Line::from(spans));
    }
    let lvl = &w.levels[w.nominal];
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(format!(
            " smallest measure at plunge {:.4}: tilt ↓ × azimuth → every {}°; ! below margin, blank out of reach ",
            lvl.plunge, w.map_azimuth_step_deg
        ))),
        bottom,
    );
}

fn chart<'a>(
    title: String,
    x: [f64; 2],
    xl: [String; 2],
    sets: Vec<Dataset<'a>>,
    ylo: f64,
    yhi: f64,
) -> Chart<'a> {
    let (lo, hi) = if (yhi - ylo).abs() < 1e-12 {
        (ylo - 1.0, yhi + 1.0)
    } else {
        (ylo, yhi)
    };
    Chart::new(sets)
        .block(Block::bordered().title(title))
        .x_axis(Axis::default().bounds(x).labels(xl))
        .y_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([format!("{lo:.1}"), format!("{hi:.1}")]),
        )
        .legend_position(Some(ratatui::widgets::LegendPosition::TopRight))
        .hidden_legend_constraints((Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)))
}

fn range(series: &[Vec<(f64, f64)>]) -> (f64, f64) {
    series
        .iter()
        .flatten()
        .filter(|p| p.1.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        })
}

fn datasets(series: &[Vec<(f64, f64)>]) -> Vec<Dataset<'_>> {
    series
        .iter()
        .enumerate()
        .map(|(i, pts)| {
            Dataset::default()
                .name(format!("{}", i + 1))
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(LEG_COLOURS[i]))
                .data(pts)
        })
        .collect()
}

fn draw_tracking(f: &mut Frame, area: Rect, tab: &JointTab, ctx: &Ctx) {
    let Some(t) = tab.results.as_ref().and_then(|r| r.tracking.as_ref()) else {
        if tab.results.is_some() {
            f.render_widget(
                Paragraph::new("this scenario has no sun tracking").block(Block::bordered()),
                area,
            );
            return;
        }
        return placeholder(f, area, "sun tracking", ctx);
    };
    let [a, b] = Layout::vertical([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(area);
    let tmax = t.period_s / 60.0;
    let pick = |k: fn(&crate::joint::tracking::TrackSample) -> [f64; 3]| -> Vec<Vec<(f64, f64)>> {
        (0..3)
            .map(|i| {
                t.samples
                    .iter()
                    .filter(|s| s.reachable)
                    .map(|s| (s.t_s / 60.0, k(s)[i]))
                    .collect()
            })
            .collect()
    };
    let ang = pick(|s| s.actuator_deg);
    let rate = pick(|s| s.rate_deg_s);
    let xl = ["0".to_string(), format!("{tmax:.1} min")];
    let (lo, hi) = range(&ang);
    f.render_widget(
        chart(
            format!(
                " actuator angles (deg) over one orbit: β {:.1}°, tilt {:.1}°, wraps: {} ",
                t.beta_deg,
                t.tilt_deg,
                if t.wraps { "YES" } else { "no" }
            ),
            [0.0, tmax],
            xl.clone(),
            datasets(&ang),
            lo,
            hi,
        ),
        a,
    );
    let (lo, hi) = range(&rate);
    f.render_widget(
        chart(
            format!(
                " actuator rates (deg/s); eclipse {:.1}% of the orbit; max follower error {:.3}° ",
                100.0 * t.eclipse_fraction,
                t.max_pointing_error_deg
            ),
            [0.0, tmax],
            xl,
            datasets(&rate),
            lo,
            hi,
        ),
        b,
    );
}

fn draw_loads(f: &mut Frame, area: Rect, tab: &JointTab, ctx: &Ctx) {
    let Some(l) = tab.results.as_ref().and_then(|r| r.loads.as_ref()) else {
        if tab.results.is_some() {
            f.render_widget(
                Paragraph::new("this scenario has no load case").block(Block::bordered()),
                area,
            );
            return;
        }
        return placeholder(f, area, "loads", ctx);
    };
    let side = l.map.is_some() || l.actuator.is_some();
    let [charts, info] = Layout::horizontal(if side {
        [Constraint::Percentage(55), Constraint::Percentage(45)]
    } else {
        [Constraint::Percentage(100), Constraint::Length(0)]
    })
    .areas(area);
    if side {
        draw_load_side(f, info, l);
    }
    let [a, b] = Layout::vertical([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(charts);
    let pick = |k: fn(&crate::joint::loads::LoadSample) -> [f64; 3]| -> Vec<Vec<(f64, f64)>> {
        (0..3)
            .map(|i| {
                l.samples
                    .iter()
                    .filter(|s| s.reachable)
                    .map(|s| (s.azimuth_deg, k(s)[i]))
                    .collect()
            })
            .collect()
    };
    let tq = pick(|s| s.torque_lbf_in);
    let fo = pick(|s| s.joint_force_lbf);
    let xl = ["0°".to_string(), "360° azimuth".to_string()];
    let (_, hi) = range(&tq);
    f.render_widget(
        chart(
            format!(
                " worst torque (lbf·in), {:.0} lbf·ft ⊥ p, tilt {}°: peak {:.0} ",
                l.moment_lbf_in / 12.0,
                l.tilt_deg,
                l.peak_torque_lbf_in
            ),
            [0.0, 360.0],
            xl.clone(),
            datasets(&tq),
            0.0,
            hi,
        ),
        a,
    );
    let (_, hi) = range(&fo);
    f.render_widget(
        chart(
            format!(
                " worst joint force per leg (lbf): peak {:.0} ",
                l.peak_force_lbf
            ),
            [0.0, 360.0],
            xl,
            datasets(&fo),
            0.0,
            hi,
        ),
        b,
    );
}

/// Beside the sweep: the actuator's verdict and the same load over the workspace.
fn draw_load_side(f: &mut Frame, area: Rect, l: &crate::joint::loads::LoadsResult) {
    let mut lines: Vec<Line> = Vec::new();
    if let Some(a) = &l.actuator {
        lines.push(Line::from(a.name.clone()).bold());
        lines.push(Line::from(format!(
            "output: cont {:.0}, stall {:.0} lbf·in (×{} η {})",
            a.motor_continuous_output_lbf_in,
            a.motor_stall_output_lbf_in,
            a.gear_ratio,
            a.gear_efficiency
        )));
        lines.push(Line::from(format!(
            "gear: rated {:.0} rep. {:.0} mom. {:.0} lbf·in",
            a.gear_rated_lbf_in, a.gear_repeated_peak_lbf_in, a.gear_momentary_peak_lbf_in
        )));
        for (k, d) in a.demands.iter().enumerate() {
            let peak = &d.lines[1];
            let case = if k == 0 {
                "90° sweep"
            } else {
                "tilt≤90 map"
            };
            let (word, col) = if d.carries {
                ("CARRIES", Color::Green)
            } else {
                ("CANNOT carry", Color::Red)
            };
            lines.push(Line::from(format!("{case}: {word} {:.0} lbf·in", d.demand_lbf_in)).fg(col));
            lines.push(Line::from(format!(
                "  vs {:.0}: margin {:+.0} %, ratio {:.0} needed",
                peak.capacity_lbf_in,
                100.0 * peak.margin,
                d.ratio_needed_at_stall
            )));
        }
        if a.source.starts_with("ASSUMPTION") {
            lines.push(Line::from("ratings are assumptions (see the scenario)").italic());
        }
    }
    let n = lines.len() as u16;
    let [top, bottom] = Layout::vertical([
        Constraint::Length(if n > 0 { n + 2 } else { 0 }),
        Constraint::Min(3),
    ])
    .areas(area);
    if n > 0 {
        f.render_widget(
            Paragraph::new(lines)
                .wrap(Wrap { trim: true })
                .block(Block::bordered().title(" actuator (repeated peak) ")),
            top,
        );
    }
    let Some(m) = &l.map else { return };
    let [table, curve] = Layout::vertical([
        Constraint::Length(m.levels.len() as u16 + 3),
        Constraint::Min(0),
    ])
    .areas(bottom);
    let pts: Vec<(f64, f64)> = m
        .torque_by_tilt
        .iter()
        .filter_map(|(t, v)| v.map(|v| (*t, v)))
        .collect();
    if curve.height >= 6 && !pts.is_empty() {
        let tmax = pts.last().map_or(90.0, |p| p.0).max(1.0);
        let (lo, hi) = pts.iter().fold((f64::INFINITY, 0.0_f64), |a, p| {
            (a.0.min(p.1), a.1.max(p.1))
        });
        let sets = vec![Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().fg(Color::Yellow))
            .data(&pts)];
        f.render_widget(
            chart(
                format!(
                    " worst τ over azimuth vs tilt, plunge {:.3} (lbf·in) ",
                    m.levels[m.sweep_level].plunge
                ),
                [0.0, tmax],
                ["0°".to_string(), format!("{tmax:.0}° tilt")],
                sets,
                lo,
                hi,
            ),
            curve,
        );
    }
    let rows: Vec<Row> = m
        .levels
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let style = if k == m.sweep_level {
                Style::new().bold()
            } else {
                Style::new()
            };
            Row::new(vec![
                Cell::from(format!("{:.3}", v.plunge)),
                Cell::from(format!(
                    "{:.0} @{:.0}/{:.0}",
                    v.hemisphere_torque.value,
                    v.hemisphere_torque.tilt_deg,
                    v.hemisphere_torque.azimuth_deg
                )),
                Cell::from(format!(
                    "{:.0} @{:.0}/{:.0}",
                    v.torque.value, v.torque.tilt_deg, v.torque.azimuth_deg
                )),
                Cell::from(format!("{:.0}", v.force.value)),
            ])
            .style(style)
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Length(7),
            Constraint::Length(15),
            Constraint::Length(15),
            Constraint::Length(6),
        ],
    )
    .header(
        Row::new(["plunge", "τ tilt≤90 @t/az", "τ all @t/az", "force"]).style(Style::new().bold()),
    )
    .block(Block::bordered().title(format!(
        " workspace worst (free poses): τ {:.0}, force {:.0} ",
        m.torque.value, m.force.value
    )));
    f.render_widget(t, table);
}

/// Thrust from torques: the amplification over tilt × azimuth, and the summary.
fn draw_thrust(f: &mut Frame, area: Rect, tab: &JointTab, ctx: &Ctx) {
    let Some(t) = tab.results.as_ref().and_then(|r| r.thrust.as_ref()) else {
        if tab.results.is_some() {
            f.render_widget(
                Paragraph::new("this scenario has no thrust study").block(Block::bordered()),
                area,
            );
            return;
        }
        return placeholder(f, area, "thrust from torques", ctx);
    };
    let [top, mid, bottom] = Layout::vertical([
        Constraint::Length(t.cells.len() as u16 + 3),
        Constraint::Length(t.cells.len() as u16 + 3),
        Constraint::Min(3),
    ])
    .areas(area);
    let na = t.cells.first().map_or(0, Vec::len);
    let mut header = vec![Cell::from("tilt\\az")];
    if let Some(row) = t.cells.first() {
        header.extend(
            row.iter()
                .map(|c| Cell::from(format!("{:.0}°", c.azimuth_deg))),
        );
    }
    let rows: Vec<Row> = t
        .cells
        .iter()
        .map(|row| {
            let mut cells = vec![Cell::from(format!(
                "{:.0}°",
                row.first().map_or(0.0, |c| c.tilt_deg)
            ))];
            cells.extend(row.iter().map(|c| match c.conditioning {
                None => Cell::from("-"),
                Some(k) => {
                    let col = if !c.singularity_free {
                        Color::Red
                    } else if k.amplification < 1.5 {
                        Color::Green
                    } else if k.amplification < 2.5 {
                        Color::Yellow
                    } else {
                        Color::Magenta
                    };
                    Cell::from(format!(
                        "{:.2}{}",
                        k.amplification,
                        if c.singularity_free { "" } else { "!" }
                    ))
                    .style(Style::new().fg(col))
                }
            }));
            Row::new(cells)
        })
        .collect();
    let mut widths = vec![Constraint::Length(8)];
    widths.extend(std::iter::repeat_n(Constraint::Length(6), na));
    let icn: Vec<Row> = t
        .cells
        .iter()
        .map(|row| {
            let mut cells = vec![Cell::from(format!(
                "{:.0}°",
                row.first().map_or(0.0, |c| c.tilt_deg)
            ))];
            cells.extend(row.iter().map(|c| {
                match c.conditioning {
                    None => Cell::from("-"),
                    Some(k) => Cell::from(format!(
                        "{:.3}{}",
                        k.inverse_condition,
                        if c.singularity_free { "" } else { "!" }
                    ))
                    .style(Style::new().fg(if c.singularity_free {
                        Color::Reset
                    } else {
                        Color::Red
                    })),
                }
            }));
            Row::new(cells)
        })
        .collect();
    f.render_widget(
        Table::new(icn, widths.clone())
            .header(Row::new(header.clone()).style(Style::new().bold()))
            .block(Block::bordered().title(
                " inverse condition number of the map [F·L, M1, M2] → torques (1 = isotropic) ",
            )),
        mid,
    );
    f.render_widget(
        Table::new(rows, widths)
            .header(Row::new(header).style(Style::new().bold()))
            .block(Block::bordered().title(format!(
                " thrust error per torque error (k): {} % torque error → k·{} % thrust error, plunge {:.3}; ! near a singularity ",
                t.torque_error_pct, t.torque_error_pct, t.plunge
            ))),
        top,
    );
    let text = vec![
        Line::from(format!(
            "singularity-free: worst k {:.2} at tilt {:.0}° az {:.0}° → {:.2} lbf thrust error, {:.1} lbf·in spurious moment ({} lbf, {} %)",
            t.worst_amplification.value,
            t.worst_amplification.tilt_deg,
            t.worst_amplification.azimuth_deg,
            t.worst_thrust_error_lbf,
            t.worst_spurious_moment_lbf_in,
            t.thrust_lbf,
            t.torque_error_pct
        )),
        Line::from(format!(
            "tilt ≤ 90°: worst k {:.2}; inverse condition number ≥ {:.3} (≥ {:.3} anywhere free)",
            t.hemisphere_worst_amplification.value,
            t.hemisphere_worst_inverse_condition.value,
            t.worst_inverse_condition.value
        )),
        Line::from(format!(
            "torques → [F, M1, M2] → torques round trip {:.1e}; largest torque for the thrust {:.0} lbf·in",
            t.round_trip, t.max_torque_lbf_in.value
        )),
    ];
    f.render_widget(
        Paragraph::new(text)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(" thrust from torques (4.7.2 gimbal) ")),
        bottom,
    );
}
