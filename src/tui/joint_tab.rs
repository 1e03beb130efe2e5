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
    pub const TARGET: u16 = 9;
    pub const TYPE_TARGET: u16 = 10;
}

const KEYS: [TabKey; 10] = [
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
    TabKey::new(
        KeyCode::Char('t'),
        "t",
        key::TARGET,
        "fly to the pose selected in the Poses view",
    ),
    TabKey::new(
        KeyCode::Char('T'),
        "T",
        key::TYPE_TARGET,
        "type a target pose: tilt az [plunge]",
    ),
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
    /// A typed target pose, "tilt azimuth [plunge]" (degrees, degrees, length; the plunge
    /// defaults to the command's), separated by spaces or commas: the command flies there,
    /// or the status says why not (a parse error, or the limit the target crosses). For a
    /// text prompt: `T` opens one on the status line ([`Cmd::Prompt`]; its Enter comes back
    /// through [`Tab::on_text`]), and `t` flies to the selected Poses row.
    pub fn type_target(&mut self, text: &str) -> Cmd {
        let Some(op) = &mut self.operator else {
            return Cmd::Status("pick a joint scenario first (o)".into());
        };
        let parts: Vec<&str> = text
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|p| !p.is_empty())
            .collect();
        let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.parse::<f64>()).collect();
        let nums = match nums {
            Ok(v) if (2..=3).contains(&v.len()) && v.iter().all(|x| x.is_finite()) => v,
            _ => {
                return Cmd::Status(format!(
                    "target \"{text}\": type tilt and azimuth in degrees, and a plunge (optional), e.g. \"90 45 {:.3}\"",
                    op.plunge
                ))
            }
        };
        let plunge = nums.get(2).copied().unwrap_or(op.plunge);
        self.last_tick = None;
        Cmd::Status(match op.fly_to(nums[0], nums[1], plunge) {
            Ok(()) => format!(
                "flying to tilt {:.2}° az {:.2}° plunge {plunge:.4}",
                nums[0], nums[1]
            ),
            Err(why) => format!(
                "cannot fly to tilt {}° az {}° plunge {plunge:.4}: {why}",
                nums[0], nums[1]
            ),
        })
    }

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
        "w/s a/d e/c:joystick Space:stop b:home t:fly to pose"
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
    fn on_text(&mut self, id: u16, text: &str, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        match id {
            key::TYPE_TARGET => self.type_target(text),
            _ => Cmd::None,
        }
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
            key::STOP => op.halt(),
            key::HOME => {
                let (g, s, m, p) = (op.geometry.clone(), op.spec.clone(), op.margin, op.plunge);
                if let Some(h) = Operator::new(g, s, m, p) {
                    // The command jumps home; the actuators follow at their rate limit.
                    let theta = op.theta;
                    *op = h;
                    op.theta = theta;
                }
            }
            key::TYPE_TARGET => {
                return Cmd::Prompt {
                    id: key::TYPE_TARGET,
                    label: format!("target pose: tilt° az° [plunge, now {:.3}]", op.plunge),
                }
            }
            key::TARGET => {
                let target = self.results.as_ref().and_then(|r| r.poses.get(v.sel(1)));
                let msg = match target {
                    None => "t flies to a pose of the Poses view: run the scenario, pick a row (view 2, j/k)".to_string(),
                    Some(p) => match (p.tilt_deg, p.azimuth_deg, p.plunge) {
                        (Some(t), Some(a), Some(pl)) => match self.operator.as_mut().map(|op| op.fly_to(t, a, pl)) {
                            Some(Ok(())) => format!("flying to tilt {t:.2}° az {a:.2}° plunge {pl:.4} ({})", p.input),
                            Some(Err(why)) => format!("cannot fly to {}: {why}", p.input),
                            None => String::new(),
                        },
                        _ => format!("cannot fly to {}: out of reach", p.input),
                    },
                };
                v.view = 0;
                self.last_tick = None;
                return Cmd::Status(msg);
            }
            _ => return Cmd::None,
        }
        // Keys act on the Joint view: show it.
        v.view = 0;
        self.last_tick = None;
        // The live rates and any stop are on the Joint view's operator panel (redrawn on
        // every tick); the status line only echoes the key, so it never goes stale.
        let k = KEYS.iter().find(|k| k.id == id).map_or("", |k| k.describe);
        Cmd::Status(format!("{k}: live rates and stops in the operator panel"))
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
            // The Thrust view scrolls its tilt rows (the selection is the top row shown).
            5 => r.thrust.as_ref().map_or(0, |t| t.cells.len()),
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
            _ => draw_thrust(f, area, self, v.sel(5), ctx),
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
    // Six lines of state, framed.
    let info_h = 8;
    let [pics, info] =
        Layout::vertical([Constraint::Min(6), Constraint::Length(info_h)]).areas(area);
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
    let state = match (&op.stop, &op.target) {
        (_, Some(t)) => Line::from(format!(
            "flying to tilt {:.2}° az {:.2}° plunge {:.4}",
            deg(t.tilt),
            deg(t.azimuth),
            t.plunge
        ))
        .fg(Color::Cyan),
        (Some(st), None) => Line::from(format!(
            "[workspace edge] {} stopped: {}",
            match st.axis {
                Some(JAxis::Pitch) => "pitch",
                Some(JAxis::Yaw) => "yaw",
                Some(JAxis::Plunge) => "plunge",
                None => "flight",
            },
            st.limit
        ))
        .fg(Color::Yellow),
        (None, None) if op.moving() => Line::from("moving"),
        (None, None) => Line::from("still"),
    };
    let text = vec![
        Line::from(format!(
            "command: tilt {:.2}° az {:.2}° plunge {:.4}",
            deg(op.tilt),
            deg(op.azimuth),
            op.plunge
        )),
        Line::from(format!(
            "rates: pitch {:+.1}°/s yaw {:+.1}°/s plunge {:+.4}/s",
            deg(op.rates[0]),
            deg(op.rates[1]),
            op.rates[2]
        )),
        state,
        Line::from(format!(
            "actuators: {:.3}° {:.3}° {:.3}°; lag {:.3}°, limit {}°/s",
            readings[0],
            readings[1],
            readings[2],
            deg(op.lag()),
            op.spec.actuator_rate_limit_deg_s
        )),
        Line::from(match m {
            Some(m) => format!(
                "dexterity {:.3} leg {:.3} midplane {:.3} constraint {:.3} (margin {})",
                m.dexterity, m.leg, m.midplane, m.constraint, op.margin
            ),
            None => "no distal pose".into(),
        }),
        Line::from("w/s pitch a/d yaw e/c plunge Space stop b home t fly to a Poses row"),
    ];
    f.render_widget(
        Paragraph::new(text)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(" operator tracking ")),
        info,
    );
}

/// Word-wrap `text` into lines of at most `width` characters (a word longer than the width
/// is split: never happens for the numbers shown, whose words are short).
pub fn wrap_words(text: &str, width: usize) -> Vec<String> {
    let width = width.max(8);
    let mut lines = vec![String::new()];
    for word in text.split_whitespace() {
        let cur = lines.last_mut().expect("a line");
        let need = cur.chars().count() + usize::from(!cur.is_empty()) + word.chars().count();
        if need <= width || cur.is_empty() {
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(word);
        } else {
            lines.push(word.to_string());
        }
    }
    lines
}

fn draw_poses(f: &mut Frame, area: Rect, tab: &JointTab, sel: usize, ctx: &Ctx) {
    let Some(r) = &tab.results else {
        return placeholder(f, area, "poses", ctx);
    };
    // Fixed columns but the second, which takes the rest (and wraps an out-of-reach reason).
    let inner = area.width.saturating_sub(2);
    let fixed = [27u16, 0, 11, 5, 10];
    let spacing = 4u16;
    let second = inner
        .saturating_sub(fixed.iter().sum::<u16>() + spacing)
        .max(12);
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
            let input = wrap_words(&p.input, fixed[0] as usize);
            let (cells, lines) = match (&p.actuator_deg, &p.measures) {
                (Some(a), Some(m)) => (
                    vec![
                        Cell::from(input.join("\n")),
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
                    input.len(),
                ),
                _ => {
                    let why = wrap_words(p.why.as_deref().unwrap_or(""), second as usize);
                    let n = why.len().max(input.len());
                    (
                        vec![
                            Cell::from(input.join("\n")),
                            Cell::from(why.join("\n")),
                            Cell::from(""),
                            Cell::from(""),
                            Cell::from("OUT"),
                        ],
                        n,
                    )
                }
            };
            Row::new(cells).style(style).height(lines as u16)
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Length(fixed[0]),
            Constraint::Length(second),
            Constraint::Length(fixed[2]),
            Constraint::Length(fixed[3]),
            Constraint::Length(fixed[4]),
        ],
    )
    .column_spacing(1)
    .header(Row::new(["pose", "actuators (deg)", "tilt/az", "dex", ""]).style(Style::new().bold()))
    .block(Block::bordered().title(format!(
        " pose {} of {} (j/k PgUp/PgDn g/G) ",
        sel + 1,
        r.poses.len()
    )));
    let mut state = ratatui::widgets::TableState::default().with_selected(Some(sel));
    f.render_stateful_widget(t, area, &mut state);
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
    // A cancelled study may hold no plunge level: say so rather than index.
    let at = w.levels.get(w.nominal).map_or(
        "the nominal plunge (not reached: the study was cut short)".to_string(),
        |l| format!("plunge {:.4}", l.plunge),
    );
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(format!(
            " smallest measure at {at}: tilt ↓ × azimuth → every {}°; ! below margin, blank out of reach ",
            w.map_azimuth_step_deg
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
                " actuator angles (deg), one orbit: β {:.1}°, tilt {:.1}°: {} ",
                t.beta_deg,
                t.tilt_deg,
                match t.motion {
                    crate::joint::tracking::Motion::Returns => "each returns",
                    crate::joint::tracking::Motion::Wraps => "WRAPS",
                    crate::joint::tracking::Motion::Interrupted => "OUT OF REACH in part",
                }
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
                " actuator rates (deg/s); eclipse {:.1}%; follower error ≤ {:.3}° ",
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
                " τ (lbf·in) ⊥p, tilt {}°: peak {:.0} ",
                l.tilt_deg, l.peak_torque_lbf_in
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
            format!(" joint force (lbf): peak {:.0} ", l.peak_force_lbf),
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
    let any = &l.any_direction;
    lines.push(Line::from(format!(
        "{:.0} lbf·ft: ⊥p {:.0}, any direction {:.0} lbf·in (×{:.2}); about p alone {:.0}",
        l.moment_lbf_in / 12.0,
        l.peak_torque_lbf_in,
        any.peak_torque_lbf_in,
        any.peak_torque_lbf_in / l.peak_torque_lbf_in,
        any.peak_roll_torque_lbf_in
    )));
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
    // Rows after wrapping (a word never splits: round up per line, plus one for slack).
    let w = area.width.saturating_sub(2).max(1) as usize;
    let n = lines
        .iter()
        .map(|l| {
            let t: String = l.spans.iter().map(|s| s.content.as_ref()).collect();
            wrap_words(&t, w).len() as u16
        })
        .sum::<u16>();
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
                    " worst τ vs tilt, plunge {:.3} ",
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
    // Where each worst sits (@tilt/azimuth) only when the columns fit (46 columns).
    let wide = table.width >= 48;
    let at = |p: &crate::joint::loads::Peak| {
        if wide {
            format!("{:.0} @{:.0}/{:.0}", p.value, p.tilt_deg, p.azimuth_deg)
        } else {
            format!("{:.0}", p.value)
        }
    };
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
                Cell::from(at(&v.hemisphere_torque)),
                Cell::from(at(&v.torque)),
                Cell::from(format!("{:.0}", v.force.value)),
            ])
            .style(style)
        })
        .collect();
    let wv = if wide { 15 } else { 6 };
    let t = Table::new(
        rows,
        [
            Constraint::Length(6),
            Constraint::Length(wv),
            Constraint::Length(wv),
            Constraint::Length(5),
        ],
    )
    .header(
        Row::new(if wide {
            ["plunge", "τ tilt≤90 @t/az", "τ all @t/az", "F"]
        } else {
            ["plunge", "τ≤90°", "τ all", "F"]
        })
        .style(Style::new().bold()),
    )
    .block(Block::bordered().title(format!(
        " worst (free): τ {:.0}, F {:.0} ",
        m.torque.value, m.force.value
    )));
    f.render_widget(t, table);
}

/// The visible window of `n` rows for `height` lines, starting at the scroll offset `sel`
/// (clamped so the last page is full): (first, count).
pub fn window(n: usize, height: usize, sel: usize) -> (usize, usize) {
    let count = n.min(height);
    (sel.min(n - count), count)
}

/// A table of the thrust cells, rows `first..first + count`, with the value `f` of each cell.
fn thrust_table<'a>(
    t: &'a crate::joint::thrust::ThrustResult,
    first: usize,
    count: usize,
    f: &dyn Fn(&crate::joint::thrust::Conditioning, bool) -> (String, Color),
    title: String,
) -> Table<'a> {
    let na = t.cells.first().map_or(0, Vec::len);
    let mut header = vec![Cell::from("tilt")];
    if let Some(row) = t.cells.first() {
        header.extend(
            row.iter()
                .map(|c| Cell::from(format!("{:>5}", format!("{:.0}°", c.azimuth_deg)))),
        );
    }
    let rows: Vec<Row> = t.cells[first..first + count]
        .iter()
        .map(|row| {
            let mut cells = vec![Cell::from(format!(
                "{:.0}°",
                row.first().map_or(0.0, |c| c.tilt_deg)
            ))];
            cells.extend(row.iter().map(|c| match c.conditioning {
                None => Cell::from(format!("{:>5}", "-")),
                Some(k) => {
                    let (txt, col) = f(&k, c.singularity_free);
                    Cell::from(format!(
                        "{txt:>5}{}",
                        if c.singularity_free { "" } else { "!" }
                    ))
                    .style(Style::new().fg(col))
                }
            }));
            Row::new(cells)
        })
        .collect();
    // 5 for the tilt, 6 per azimuth (5 digits and the '!' flag), no spacing: 77 columns for
    // 12 azimuths, inside an 80-column frame.
    let mut widths = vec![Constraint::Length(5)];
    widths.extend(std::iter::repeat_n(Constraint::Length(6), na));
    Table::new(rows, widths)
        .column_spacing(0)
        .header(Row::new(header).style(Style::new().bold()))
        .block(Block::bordered().title(title))
}

/// Thrust from torques: the amplification and the inverse condition number over tilt ×
/// azimuth (both scroll together with j/k, PgUp/PgDn, g/G: `sel` is the top row), and the
/// summary.
fn draw_thrust(f: &mut Frame, area: Rect, tab: &JointTab, sel: usize, ctx: &Ctx) {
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
    let summary_h = 6;
    let [top, mid, bottom] = Layout::vertical([
        Constraint::Fill(1),
        Constraint::Fill(1),
        Constraint::Length(summary_h),
    ])
    .areas(area);
    let n = t.cells.len();
    let h = top.height.min(mid.height).saturating_sub(3) as usize;
    let (first, count) = window(n, h.max(1), sel);
    let tilt = |k: usize| t.cells[k].first().map_or(0.0, |c| c.tilt_deg);
    let span = if count == 0 {
        String::new()
    } else if count < n {
        format!(
            "tilt {:.0}-{:.0}° of {:.0}-{:.0}° (j/k PgUp/PgDn g/G)",
            tilt(first),
            tilt(first + count - 1),
            tilt(0),
            tilt(n - 1)
        )
    } else {
        format!("tilt {:.0}-{:.0}°, all rows", tilt(0), tilt(n - 1))
    };
    let k_col = |k: &crate::joint::thrust::Conditioning, free: bool| {
        let col = if !free {
            Color::Red
        } else if k.amplification < 1.5 {
            Color::Green
        } else if k.amplification < 2.5 {
            Color::Yellow
        } else {
            Color::Magenta
        };
        (format!("{:.2}", k.amplification), col)
    };
    let icn = |k: &crate::joint::thrust::Conditioning, free: bool| {
        (
            format!("{:.3}", k.inverse_condition),
            if free { Color::Reset } else { Color::Red },
        )
    };
    f.render_widget(
        thrust_table(
            t,
            first,
            count,
            &k_col,
            format!(" k (thrust error per torque error); {span} "),
        ),
        top,
    );
    f.render_widget(
        thrust_table(
            t,
            first,
            count,
            &icn,
            format!(
                " inverse condition [F·L, M1, M2] → τ; {} ",
                span.split(" (").next().unwrap_or("")
            ),
        ),
        mid,
    );
    // Four lines of at most 76 columns (an 80-column frame shows them whole).
    let text = vec![
        Line::from(format!(
            "{} % torque error → k·{} % thrust error; plunge {:.3}; ! = a measure < {}",
            t.torque_error_pct, t.torque_error_pct, t.plunge, t.margin
        )),
        Line::from(format!(
            "worst k {:.2} (tilt {:.0}° az {:.0}°): {:.2} lbf, {:.1} lbf·in for {} lbf at {} %",
            t.worst_amplification.value,
            t.worst_amplification.tilt_deg,
            t.worst_amplification.azimuth_deg,
            t.worst_thrust_error_lbf,
            t.worst_spurious_moment_lbf_in,
            t.thrust_lbf,
            t.torque_error_pct
        )),
        Line::from(format!(
            "tilt ≤ 90°: worst k {:.2}, inverse condition ≥ {:.3} (≥ {:.3} anywhere free)",
            t.hemisphere_worst_amplification.value,
            t.hemisphere_worst_inverse_condition.value,
            t.worst_inverse_condition.value
        )),
        Line::from(format!(
            "round trip τ → [F, M1, M2] → τ {:.1e}; largest τ for the thrust {:.0} lbf·in",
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
