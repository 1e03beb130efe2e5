//! The tether tab: the parameters that matter before a run (with the explicit stability
//! bound), live charts, the tether shape in 2D, and the validation table. Presentation only:
//! every number comes from the engine (`tether::cfl_estimate`, samples, case reports).

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Circle, Points};
use ratatui::widgets::{Axis, Block, Cell, Chart, Dataset, GraphType, Paragraph, Row, Table, Wrap};
use ratatui::Frame;

use std::any::Any;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::KeyCode;

use super::number::fit;
use super::tab::{
    done_status, standard_job, Cmd, Ctx, Entry, JobOut, JobRefused, JobSpec, RunningInfo, Tab,
    TabFor, TabKey, TabView,
};
use crate::catalogue::{Member, Results, Scenario, WorkbenchId};
use crate::integrate::Method;
use crate::monitor::Monitor;
use crate::report::{check_line, sig};
use crate::tether::{
    self, CaseReport, EndBody, InitialShape, Rule, Sample, SeriesRow, TetherBench, TetherResults,
    TetherScenario,
};
use crate::validate::{Checker, Validate};

/// The tether tab's views, in order.
pub const TETHER_VIEWS: [&str; 4] = ["Setup", "Live", "Shape", "Validation"];

/// UI-side changes to a tether scenario (made in the Setup view, not in the file).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub method: Option<Method>,
    pub nodes: Option<usize>,
    pub dt_s: Option<f64>,
    pub duration_s: Option<f64>,
    /// Set with an adaptive method when the file's `dt_min_s` would break the step cap.
    pub dt_min_s: Option<f64>,
}

impl Overrides {
    pub fn apply(&self, s: &TetherScenario) -> TetherScenario {
        let mut t = s.clone();
        if let Some(m) = self.method {
            t.integrator.method = m;
        }
        if let Some(n) = self.nodes {
            t.model.nodes = n;
        }
        if let Some(d) = self.dt_s {
            t.integrator.dt_s = d;
        }
        if let Some(d) = self.duration_s {
            t.duration_s = d;
        }
        if let Some(d) = self.dt_min_s {
            t.integrator.dt_min_s = d;
        }
        t
    }
}

/// What the worker streams while it runs.
pub enum LiveMsg {
    Row(SeriesRow),
    Shape(Box<Sample>),
    Case(usize, Result<Box<CaseReport>, tether::TetherError>),
}

/// Live view of a running (or finished) tether run.
#[derive(Default)]
pub struct Live {
    pub rows: Vec<SeriesRow>,
    pub shape: Option<Sample>,
    pub t_end_s: f64,
}

/// Shared controls of a running tether job.
pub struct Controls {
    pub paused: AtomicBool,
    /// Simulated seconds per wall second while following live, as f64 bits; 0 = no pacing.
    pub speed: AtomicU64,
}

impl Controls {
    fn new(speed: f64) -> Arc<Controls> {
        Arc::new(Controls {
            paused: AtomicBool::new(false),
            speed: AtomicU64::new(speed.to_bits()),
        })
    }
}

mod key {
    pub const PAUSE: u16 = 1;
    pub const FASTER: u16 = 2;
    pub const SLOWER: u16 = 3;
    pub const INTEGRATOR: u16 = 4;
    pub const MORE_NODES: u16 = 5;
    pub const FEWER_NODES: u16 = 6;
    pub const LONGER_STEP: u16 = 7;
    pub const SHORTER_STEP: u16 = 8;
    pub const LONGER_RUN: u16 = 9;
    pub const SHORTER_RUN: u16 = 10;
    pub const ZOOM_IN: u16 = 11;
    pub const ZOOM_OUT: u16 = 12;
    pub const ALL_CASES: u16 = 13;
}

const KEYS: [TabKey; 14] = [
    TabKey::new(KeyCode::Char('p'), "p", key::PAUSE, "pause / resume"),
    TabKey::new(
        KeyCode::Char('+'),
        "+",
        key::FASTER,
        "follow live faster (×10)",
    ),
    TabKey::new(
        KeyCode::Char('='),
        "=",
        key::FASTER,
        "follow live faster (×10)",
    ),
    TabKey::new(
        KeyCode::Char('-'),
        "-",
        key::SLOWER,
        "follow live slower (÷10)",
    ),
    TabKey::new(KeyCode::Char('i'), "i", key::INTEGRATOR, "next integrator"),
    TabKey::new(
        KeyCode::Char('n'),
        "n",
        key::MORE_NODES,
        "more nodes (segments ×2)",
    ),
    TabKey::new(
        KeyCode::Char('N'),
        "N",
        key::FEWER_NODES,
        "fewer nodes (segments ÷2)",
    ),
    TabKey::new(KeyCode::Char('d'), "d", key::LONGER_STEP, "double Δt"),
    TabKey::new(KeyCode::Char('D'), "D", key::SHORTER_STEP, "halve Δt"),
    TabKey::new(
        KeyCode::Char('t'),
        "t",
        key::LONGER_RUN,
        "double the run length",
    ),
    TabKey::new(
        KeyCode::Char('T'),
        "T",
        key::SHORTER_RUN,
        "halve the run length",
    ),
    TabKey::new(
        KeyCode::Char('z'),
        "z",
        key::ZOOM_IN,
        "zoom in (shape view)",
    ),
    TabKey::new(
        KeyCode::Char('Z'),
        "Z",
        key::ZOOM_OUT,
        "zoom out (shape view)",
    ),
    TabKey::new(
        KeyCode::Char('a'),
        "a",
        key::ALL_CASES,
        "run all validation cases",
    ),
];

/// The most segments `n` will make (the memory and run time grow with them).
pub const MAX_SEGMENTS: usize = 3200;

/// The tether tab: UI overrides of the next run, the live view, the validation table.
pub struct TetherTab {
    pub overrides: Overrides,
    pub live: Live,
    live_rx: Option<Receiver<LiveMsg>>,
    /// Validation table: per entry index, the last case report (or error).
    pub cases: HashMap<usize, Result<Box<CaseReport>, tether::TetherError>>,
    pub results: Option<TetherResults>,
    pub zoom: f64,
    /// Follow-live speed (simulated s per wall s); 0 = as fast as possible.
    pub speed: f64,
    controls: Arc<Controls>,
    /// The user cancelled the running job (set by `on_cancel`, read by `on_done`).
    cancelling: bool,
    /// What the Setup view showed at the last frame, for scrolling.
    setup_vp: super::scroll::Viewport,
    /// Entries whose last run was cancelled (the validation table says so, not "not run").
    pub cancelled: std::collections::HashSet<usize>,
}

impl TabFor for TetherBench {
    fn tab() -> Box<dyn Tab> {
        Box::new(TetherTab {
            overrides: Overrides::default(),
            live: Live::default(),
            live_rx: None,
            cases: HashMap::new(),
            results: None,
            zoom: 1.0,
            speed: 0.0,
            controls: Controls::new(0.0),
            cancelling: false,
            setup_vp: Default::default(),
            cancelled: Default::default(),
        })
    }
}

/// Indices of the entries that are validation cases, in file order.
pub fn case_entries(entries: &[Entry]) -> Vec<usize> {
    (0..entries.len())
        .filter(|&i| {
            entries[i]
                .scenario::<TetherBench>()
                .is_some_and(|t| t.case.is_some())
        })
        .collect()
}

impl TetherTab {
    /// The current entry's tether scenario with the UI's overrides applied.
    pub fn scenario(&self, v: &TabView, ctx: &Ctx) -> Option<TetherScenario> {
        ctx.entry(v)
            .and_then(Entry::scenario::<TetherBench>)
            .map(|t| self.overrides.apply(t))
    }

    fn all_cases_job(&mut self, ctx: &Ctx) -> Cmd {
        let cases: Vec<(usize, TetherScenario)> = case_entries(ctx.entries)
            .into_iter()
            .filter_map(|i| {
                ctx.entries[i]
                    .scenario::<TetherBench>()
                    .map(|t| (i, t.clone()))
            })
            .collect();
        if cases.is_empty() {
            return Cmd::Status("no validation cases among the scenarios".into());
        }
        let (tx, rx) = channel();
        self.live_rx = Some(rx);
        self.controls = Controls::new(0.0);
        let wake = ctx.wake.clone();
        let n = cases.len();
        Cmd::Job(JobSpec {
            work: Box::new(move |m: &dyn Monitor| {
                for (k, (i, s)) in cases.iter().enumerate() {
                    if m.is_cancelled() {
                        break;
                    }
                    m.report(
                        k as f64 / n as f64,
                        &format!("case {} of {n}: {}", k + 1, s.name),
                    );
                    let sub = crate::monitor::Scaled {
                        inner: m,
                        lo: k as f64 / n as f64,
                        span: 1.0 / n as f64,
                    };
                    let r = tether::validate_case(s, &sub).map(Box::new);
                    let _ = tx.send(LiveMsg::Case(*i, r));
                    wake();
                }
                JobOut {
                    results: None,
                    recorded: None,
                }
            }),
            message: format!("running {n} validation cases"),
            entry: None,
        })
    }
}

impl Tab for TetherTab {
    fn id(&self) -> WorkbenchId {
        TetherBench::ID
    }
    fn views(&self) -> &'static [&'static str] {
        &TETHER_VIEWS
    }
    fn keys(&self) -> &'static [TabKey] {
        &KEYS
    }
    fn hint(&self) -> &'static str {
        "p:pause a:all"
    }
    fn on_select(&mut self, entry: usize, v: &mut TabView, ctx: &Ctx) {
        if v.current != Some(entry) {
            // Another file: its own settings (the overrides apply to one file's next run).
            self.overrides = Overrides::default();
        }
        self.results = None;
        if let Some(pos) = case_entries(ctx.entries).iter().position(|&c| c == entry) {
            v.set_sel(3, pos); // the validation table opens on this case
        }
    }
    fn run_job(&mut self, s: &Scenario, entry: usize, ctx: &Ctx) -> Result<JobSpec, JobRefused> {
        let file =
            TetherBench::scenario(s).ok_or(JobRefused::WrongWorkbench { expected: "tether" })?;
        let t = self.overrides.apply(file);
        let mut c = Checker::new();
        t.validate(&mut c);
        if let Some(v) = c.violations.first() {
            return Err(JobRefused::InvalidSettings {
                violation: v.to_string(),
                hint: "undo with the opposite key, or o + Enter reloads the file".into(),
            });
        }
        let (tx, rx) = channel();
        self.live = Live {
            t_end_s: t.duration_s,
            ..Live::default()
        };
        self.live_rx = Some(rx);
        self.cancelling = false;
        self.controls = Controls::new(self.speed);
        let ctl = self.controls.clone();
        let wake = ctx.wake.clone();
        let mut first: Option<Sample> = None;
        let mut last_shape = Instant::now() - Duration::from_secs(1);
        // Follow-live pacing is anchored at the sample where the speed was last changed, so
        // a new speed applies from now on rather than to the whole run.
        let mut anchor: Option<(f64, Instant, u64)> = None;
        let forward = move |smp: &Sample, m: &dyn Monitor| {
            let f = first.get_or_insert_with(|| smp.clone());
            let _ = tx.send(LiveMsg::Row(SeriesRow::from_sample(smp, f)));
            if last_shape.elapsed() >= Duration::from_millis(50) {
                let _ = tx.send(LiveMsg::Shape(Box::new(smp.clone())));
                last_shape = Instant::now();
            }
            wake();
            // Pause, and pace simulated time when following live.
            loop {
                if m.is_cancelled() {
                    break;
                }
                if ctl.paused.load(Ordering::Relaxed) {
                    anchor = None; // pacing restarts from here after the pause
                    std::thread::sleep(Duration::from_millis(30));
                    continue;
                }
                let bits = ctl.speed.load(Ordering::Relaxed);
                let speed = f64::from_bits(bits);
                if speed > 0.0 {
                    let (t_a, wall_a, _) = *anchor.get_or_insert((smp.t_s, Instant::now(), bits));
                    if anchor.is_some_and(|a| a.2 != bits) {
                        anchor = Some((smp.t_s, Instant::now(), bits));
                        continue;
                    }
                    let due = Duration::from_secs_f64(((smp.t_s - t_a) / speed).max(0.0));
                    let el = wall_a.elapsed();
                    if el < due {
                        std::thread::sleep((due - el).min(Duration::from_millis(30)));
                        continue;
                    }
                } else {
                    anchor = None;
                }
                break;
            }
        };
        Ok(standard_job::<TetherBench>(
            t,
            entry,
            ctx.record.clone(),
            forward,
        ))
    }
    fn on_key(&mut self, id: u16, v: &mut TabView, ctx: &Ctx) -> Cmd {
        let Some(cur) = self.scenario(v, ctx) else {
            return if id == key::ALL_CASES {
                self.all_cases_job(ctx)
            } else {
                Cmd::Status("pick a tether scenario first (o)".into())
            };
        };
        match id {
            key::PAUSE => match &ctx.running {
                Some(r) if r.batch => {
                    Cmd::Status("the validation batch cannot pause; x cancels it".into())
                }
                Some(_) => {
                    let was = self.controls.paused.fetch_xor(true, Ordering::Relaxed);
                    Cmd::Status(if was {
                        "resumed".into()
                    } else {
                        "paused (p resumes)".into()
                    })
                }
                None => Cmd::Status("nothing is running".into()),
            },
            key::FASTER | key::SLOWER => {
                self.speed = match (id, self.speed) {
                    (key::FASTER, 0.0) => 0.0,
                    (key::FASTER, s) if s >= 1e4 => 0.0,
                    (key::FASTER, s) => s * 10.0,
                    (key::SLOWER, 0.0) => 1e4,
                    (key::SLOWER, s) => (s / 10.0).max(1.0),
                    _ => self.speed,
                };
                self.controls
                    .speed
                    .store(self.speed.to_bits(), Ordering::Relaxed);
                Cmd::Status(if self.speed == 0.0 {
                    "speed: as fast as possible".into()
                } else {
                    format!("speed: {}× real time", self.speed)
                })
            }
            key::INTEGRATOR => {
                const ORDER: [Method; 6] = Method::ALL;
                let k = ORDER
                    .iter()
                    .position(|m| *m == cur.integrator.method)
                    .unwrap_or(0);
                let next = ORDER[(k + 1) % ORDER.len()];
                self.overrides.method = Some(next);
                let mut status = format!("integrator: {next:?} (r runs)");
                // An adaptive method's smallest step must keep duration/dt_min within the
                // scenario's step cap (the endless-run guard): raise it if the file's is
                // below that, and say so.
                let floor = cur.duration_s / cur.max_steps as f64;
                if next.is_adaptive() && cur.integrator.dt_min_s < floor {
                    self.overrides.dt_min_s = Some(floor);
                    status.push_str(&format!(
                        "; dt_min_s raised to {} s (duration / max_steps)",
                        sig(floor)
                    ));
                } else {
                    self.overrides.dt_min_s = None;
                }
                Cmd::Status(status)
            }
            key::MORE_NODES | key::FEWER_NODES => {
                let seg = cur.model.nodes.saturating_sub(1).max(1);
                let seg = if id == key::MORE_NODES {
                    (seg * 2).min(MAX_SEGMENTS)
                } else {
                    (seg / 2).max(2)
                };
                self.overrides.nodes = Some(seg + 1);
                Cmd::Status(format!("nodes: {} (r runs)", seg + 1))
            }
            key::LONGER_STEP | key::SHORTER_STEP => {
                let f = if id == key::LONGER_STEP { 2.0 } else { 0.5 };
                self.overrides.dt_s = Some(cur.integrator.dt_s * f);
                Cmd::Status(format!("Δt: {} s (r runs)", cur.integrator.dt_s * f))
            }
            key::LONGER_RUN | key::SHORTER_RUN => {
                let f = if id == key::LONGER_RUN { 2.0 } else { 0.5 };
                self.overrides.duration_s = Some(cur.duration_s * f);
                Cmd::Status(format!("run length: {} s (r runs)", cur.duration_s * f))
            }
            key::ZOOM_IN => {
                self.zoom = (self.zoom * 2.0).min(1e6);
                Cmd::None
            }
            key::ZOOM_OUT => {
                self.zoom = (self.zoom / 2.0).max(1.0);
                Cmd::None
            }
            key::ALL_CASES => self.all_cases_job(ctx),
            _ => Cmd::None,
        }
    }
    /// Enter: in the validation table, run the selected case (its base run fills the
    /// charts, then its checks fill the table); elsewhere, run.
    fn on_activate(&mut self, v: &mut TabView, ctx: &Ctx) -> Cmd {
        if v.view == 3 {
            let cases = case_entries(ctx.entries);
            if let Some(&i) = cases.get(v.sel(3)) {
                return Cmd::RunEntry(i);
            }
        }
        Cmd::Run
    }
    fn poll(&mut self) -> bool {
        let Some(rx) = &self.live_rx else {
            return false;
        };
        let mut changed = false;
        for msg in rx.try_iter() {
            changed = true;
            match msg {
                LiveMsg::Row(r) => self.live.rows.push(r),
                LiveMsg::Shape(s) => self.live.shape = Some(*s),
                LiveMsg::Case(i, r) => {
                    self.cases.insert(i, r);
                }
            }
        }
        changed
    }
    fn on_done(&mut self, out: JobOut, entry: Option<usize>, v: &TabView) -> String {
        let Some(entry) = entry else {
            // The validation batch: its reports streamed into the table.
            let n = self
                .cases
                .values()
                .filter(|c| matches!(c, Ok(k) if k.passed))
                .count();
            return format!("validation table: {n} of {} cases pass", self.cases.len());
        };
        let mut status = done_status(out.results.as_ref(), None);
        if std::mem::take(&mut self.cancelling) {
            self.cancelled.insert(entry);
            status = "cancelled: results are partial".into();
        } else {
            self.cancelled.remove(&entry);
        }
        if let Some(Results::Tether(t)) = out.results {
            if let Some(e) = &t.error {
                status = format!("stopped: {e}");
            }
            if Some(entry) == v.current {
                if let Some(c) = &t.case {
                    self.cases.insert(entry, Ok(Box::new(c.clone())));
                }
                if let Some(last) = &t.last {
                    self.live.shape = Some(last.clone());
                }
                if self.live.rows.is_empty() {
                    self.live.rows = t.series.clone();
                }
                self.results = Some(*t);
            }
        }
        if let Some(o) = &out.recorded {
            status = format!("{status}; {o}");
        }
        status
    }
    fn on_cancel(&mut self) {
        self.cancelling = true;
        self.controls.paused.store(false, Ordering::Relaxed);
    }
    fn rows(&self, view: usize, ctx: &Ctx) -> usize {
        match view {
            0 => self.setup_vp.rows(),
            3 => case_entries(ctx.entries).len(),
            _ => 0,
        }
    }
    fn status_extra(&self, r: &RunningInfo) -> (String, String) {
        let sim = match self.live.rows.last() {
            Some(row) if !r.batch => format!(" · t {:.0}/{:.0} s", row.t_s, self.live.t_end_s),
            _ => String::new(),
        };
        (sim, " · p pause".into())
    }
    fn paused(&self) -> bool {
        self.controls.paused.load(Ordering::Relaxed)
    }
    fn draw(&self, f: &mut Frame, area: Rect, v: &TabView, ctx: &Ctx) {
        let mut sel = [0usize; 9];
        for (k, s) in sel.iter_mut().enumerate() {
            *s = v.sel(k);
        }
        let app = Screen {
            tab: self,
            scenario: self.scenario(v, ctx),
            entry: ctx.entry(v),
            entries: ctx.entries,
            current: v.current,
            view: v.view,
            sel,
        };
        draw_body(f, area, &app);
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// What the drawing code reads.
struct Screen<'a> {
    tab: &'a TetherTab,
    scenario: Option<TetherScenario>,
    entry: Option<&'a Entry>,
    entries: &'a [Entry],
    current: Option<usize>,
    view: usize,
    sel: [usize; 9],
}

fn draw_body(f: &mut Frame, area: Rect, app: &Screen) {
    match app.view {
        0 => setup(f, area, app),
        1 => live(f, area, app),
        2 => shape(f, area, app),
        _ => validation(f, area, app),
    }
}

/// Four significant digits, for narrow table cells and axis labels.
fn num4(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() {
        format!("{x}")
    } else if (1e-2..1e5).contains(&a) {
        let d = (3 - a.log10().floor() as i32).clamp(0, 5) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.2e}")
    }
}

fn changed(on: bool) -> Span<'static> {
    if on {
        Span::styled(" *", Style::new().fg(Color::Yellow).bold())
    } else {
        Span::raw("")
    }
}

fn end_text(b: &EndBody) -> String {
    match b {
        EndBody::Mass(m) if *m == 0.0 => "free end".into(),
        EndBody::Mass(m) => format!("{} kg", sig(*m)),
        EndBody::Fixed => "fixed".into(),
    }
}

fn kv(k: &str, v: String) -> Line<'static> {
    Line::from(vec![
        Span::styled(format!("{k:<18}"), Style::new().bold()),
        Span::raw(v),
    ])
}

fn setup(f: &mut Frame, area: Rect, app: &Screen) {
    let Some(s) = app.scenario.clone() else {
        no_setup(f, area, app);
        return;
    };
    let cfl = tether::cfl_estimate(&s);
    let o = &app.tab.overrides;
    // What decides a run first (fits 80×24): model, step, length, stability; then the
    // physical set-up.
    let mut lines = vec![
        Line::from(s.description.clone()).italic(),
        Line::from(vec![
            Span::styled(format!("{:<18}", "model"), Style::new().bold()),
            Span::raw(format!(
                "{:?}, {:?}-point stencil, n = {} nodes",
                s.model.formulation, s.model.stencil, s.model.nodes
            )),
            changed(o.nodes.is_some()),
        ]),
        kv(
            "Δs",
            format!("{} m (L = {} m)", sig(cfl.ds_m), sig(s.tether.length_m)),
        ),
    ];
    lines.extend(run_lines(&s, o));
    lines.push(stability_line(&cfl));
    if !cfl.note.is_empty() {
        lines.push(Line::from(cfl.note.clone()).dim());
    }
    lines.push(kv(
        "axial wave",
        format!(
            "c = {} m/s, Δs/c = {} s, ω_max = {} rad/s",
            sig(cfl.wave_speed_m_s),
            sig(cfl.courant_dt_s),
            sig(cfl.omega_max_rad_s)
        ),
    ));
    if let Some(c) = &s.case {
        lines.push(kv(
            "validation case",
            format!("{c:?} (Enter runs it: base run charts, then the checks)"),
        ));
    }
    lines.push(
        Line::from(
            "i integrator · n/N nodes · d/D Δt · t/T run length · * = changed here · r runs",
        )
        .dim(),
    );
    // In orbit: the Table 3 set-up and the rendezvous it implies (last: it is context).
    lines.extend(orbit_lines(&s));
    lines.extend(physical_lines(&s));
    let block = Block::bordered().title(format!(" setup · {} ", s.name));
    super::scroll::text(f, area, block, lines, app.sel[0], &app.tab.setup_vp);
}

/// The setup view without a tether scenario: why (the file does not load, or is another
/// workbench's), or what to press.
fn no_setup(f: &mut Frame, area: Rect, app: &Screen) {
    let msg = match app.entry {
        Some(e) => match &e.loaded {
            Err(err) => format!("this file does not load:\n\n{err}"),
            Ok(_) => "not a tether scenario".into(),
        },
        None => "press o to pick a tether scenario (or a to run the validation table)".into(),
    };
    f.render_widget(
        Paragraph::new(msg)
            .wrap(Wrap { trim: false })
            .block(Block::bordered()),
        area,
    );
}

/// The integrator and the run length, with the overrides marked.
fn run_lines(s: &TetherScenario, o: &Overrides) -> [Line<'static>; 2] {
    [
        Line::from(vec![
            Span::styled(format!("{:<18}", "integrator"), Style::new().bold()),
            Span::raw(format!("{:?}", s.integrator.method)),
            changed(o.method.is_some()),
            Span::raw(format!(", Δt {} s", sig(s.integrator.dt_s))),
            changed(o.dt_s.is_some()),
            Span::raw(format!(
                ", rtol {} atol {}",
                sig(s.integrator.rtol),
                sig(s.integrator.atol)
            )),
        ]),
        Line::from(vec![
            Span::styled(format!("{:<18}", "run length"), Style::new().bold()),
            Span::raw(format!(
                "{} s, a sample every {} s",
                sig(s.duration_s),
                sig(s.sample_interval_s)
            )),
            changed(o.duration_s.is_some()),
        ]),
    ]
}

/// The explicit step's stability bound (CFL), red when the step exceeds it.
fn stability_line(cfl: &tether::CflEstimate) -> Line<'static> {
    let stab = match cfl.stable_dt_s {
        Some(d) => format!("stable explicit Δt ≤ {} s", sig(d)),
        None => "adaptive / implicit: the method picks its step".into(),
    };
    let st = if cfl.exceeds {
        Style::new().fg(Color::White).bg(Color::Red).bold()
    } else {
        Style::new().fg(Color::Green)
    };
    Line::from(vec![
        Span::styled(format!("{:<18}", "stability (CFL)"), Style::new().bold()),
        Span::styled(
            if cfl.exceeds {
                format!(" Δt {} s EXCEEDS {stab} ", sig(cfl.dt_s))
            } else {
                stab
            },
            st,
        ),
    ])
}

/// In orbit: the Table 3 set-up and the rendezvous it implies (none in free space).
fn orbit_lines(s: &TetherScenario) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    match tether::orbit_setup(s) {
        Some(Ok(o)) => {
            let k = &o.mu_printed.orbit;
            lines.push(kv(
                "orbit (Table 3)",
                format!(
                    "P {} s, e {}, v_p {} m/s, v_a {} m/s (μ {} as printed; the tables' digits need μ 3.9860044e14)",
                    sig(k.period_s),
                    sig(k.eccentricity),
                    sig(k.perigee_speed_m_s),
                    sig(k.apogee_speed_m_s),
                    sig(k.mu_m3_s2)
                ),
            ));
            let r = &o.mu_printed;
            lines.push(kv(
                "rendezvous",
                format!(
                    "payload orbit r {} m; rigid tip {} m above it, {} m/s faster; elastic tip {} m above it",
                    sig(o.payload_radius_m),
                    sig(r.tip_radius_m - o.payload_radius_m),
                    sig(r.speed_mismatch_m_s),
                    sig(o.elastic_tip_radius_m - o.payload_radius_m)
                ),
            ));
        }
        Some(Err(e)) => lines.push(kv("orbit set-up", format!("cannot compute: {e}"))),
        None => {}
    }
    lines
}

/// The physical set-up: the tether's properties, damping, end bodies, environment and the
/// initial state.
fn physical_lines(s: &TetherScenario) -> Vec<Line<'static>> {
    let t = &s.tether;
    vec![
        kv(
            "tether",
            format!(
                "ρA {} kg/m, E {} Pa, A {} m², EA {} N",
                sig(t.mass_per_length_kg_m),
                sig(t.youngs_modulus_pa),
                sig(t.area_m2),
                sig(t.youngs_modulus_pa * t.area_m2)
            ),
        ),
        kv("modulus source", t.modulus_source.clone()),
        kv(
            "damping / slack",
            format!(
                "c = {} s, slack {}, EI {} N m²",
                sig(t.strain_rate_damping_s),
                if t.slack { "on" } else { "off" },
                sig(t.youngs_modulus_pa * t.area_moment_m4)
            ),
        ),
        kv(
            "end bodies",
            format!(
                "s = 0: {}; s = L: {}; design nodes {}",
                end_text(&s.end_0),
                end_text(&s.end_1),
                s.design_nodes.len()
            ),
        ),
        kv(
            "environment",
            match s.environment.central_mu() {
                None => s.environment.name().into(),
                Some(mu) => format!("{}, μ = {} m³/s²", s.environment.name(), sig(mu)),
            },
        ),
        kv(
            "initial",
            format!(
                "{}, ω = {} rad/s{}",
                match &s.initial.shape {
                    InitialShape::UniformStrain { strain } =>
                        format!("uniform strain {}", sig(*strain)),
                    InitialShape::SteadyRotation => "steady rotation (section 5.0)".into(),
                    InitialShape::StringMode {
                        strain,
                        amplitude_m,
                    } => format!(
                        "string mode, strain {}, amplitude {} m",
                        sig(*strain),
                        sig(*amplitude_m)
                    ),
                },
                sig(s.initial.rotation_rate_rad_s),
                s.initial.orbit.as_ref().map_or(String::new(), |o| format!(
                    ", CM at perigee of rp {} m, ra {} m",
                    sig(o.perigee_radius_m),
                    sig(o.apogee_radius_m)
                ))
            ),
        ),
    ]
}

/// One chart line: legend name, colour, points.
type Series<'a> = (&'a str, Color, Vec<(f64, f64)>);

/// Min/max of a series, padded so a flat line still shows.
fn bounds(vals: impl Iterator<Item = f64>) -> [f64; 2] {
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        if v.is_finite() {
            (lo.min(v), hi.max(v))
        } else {
            (lo, hi)
        }
    });
    if !lo.is_finite() {
        return [0.0, 1.0];
    }
    let pad = ((hi - lo) * 0.05)
        .max(hi.abs().max(lo.abs()) * 1e-9)
        .max(1e-12);
    [lo - pad, hi + pad]
}

/// At most ~2 points per braille column: decimate long series for drawing.
fn thin(rows: &[SeriesRow], width: u16) -> Vec<&SeriesRow> {
    let max = (width as usize * 2).max(2);
    let step = rows.len().div_ceil(max).max(1);
    rows.iter().step_by(step).chain(rows.last()).collect()
}

/// A small line chart over `xb` (in `x_unit`: "s" for time, "" for a fraction).
fn small_chart(
    f: &mut Frame,
    area: Rect,
    title: &str,
    series: &[Series],
    xb: [f64; 2],
    x_unit: &str,
) {
    let yb = bounds(series.iter().flat_map(|s| s.2.iter().map(|p| p.1)));
    let datasets: Vec<Dataset> = series
        .iter()
        .map(|(name, c, pts)| {
            let d = Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(*c))
                .data(pts);
            if series.len() > 1 {
                d.name(name.to_string())
            } else {
                d
            }
        })
        .collect();
    // ratatui gives the labels left of the y axis a third of the inner width: fit them to
    // it (fewer digits, never a cut exponent: "-1.0e-12", not "-1.00e-1"). The x axis is
    // time, with its unit on the labels.
    let budget = (area.width.saturating_sub(2) / 3).max(4) as usize;
    let t_label = |t: f64| {
        if x_unit.is_empty() {
            fit(t, budget)
        } else {
            format!(
                "{} {x_unit}",
                fit(t, budget.saturating_sub(1 + x_unit.len()))
            )
        }
    };
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(format!(" {title} ")))
        .x_axis(
            Axis::default()
                .bounds(xb)
                .labels([t_label(xb[0]), t_label(xb[1])]),
        )
        .y_axis(
            Axis::default()
                .bounds(yb)
                .labels([fit(yb[0], budget), fit(yb[1], budget)]),
        )
        .legend_position(Some(ratatui::widgets::LegendPosition::TopRight))
        .hidden_legend_constraints((Constraint::Ratio(1, 1), Constraint::Ratio(1, 2)));
    f.render_widget(chart, area);
}

fn live(f: &mut Frame, area: Rect, app: &Screen) {
    let rows = &app.tab.live.rows;
    if rows.is_empty() {
        f.render_widget(
            Paragraph::new("no samples yet: press r (or Enter) to run")
                .block(Block::bordered().title(" live ")),
            area,
        );
        return;
    }
    let [top, bottom] =
        Layout::vertical([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(area);
    let [a, b, c] = Layout::horizontal([Constraint::Ratio(1, 3); 3]).areas(top);
    let [d, e, g] = Layout::horizontal([Constraint::Ratio(1, 3); 3]).areas(bottom);
    // At most ~2 points per Braille column, each bucket's lowest and highest: the drawn
    // extremes (and so the axis labels) are the data's, at any width.
    let step = rows.len().div_ceil((a.width as usize * 2).max(2)).max(1);
    let xb = [
        rows[0].t_s,
        rows.last().map_or(1.0, |r| r.t_s).max(rows[0].t_s + 1e-9),
    ];
    let pts = |fx: fn(&SeriesRow) -> f64| {
        rows.chunks(step)
            .flat_map(|ch| {
                let by = |a: &&SeriesRow, b: &&SeriesRow| fx(a).total_cmp(&fx(b));
                let lo = ch.iter().enumerate().min_by(|x, y| by(&x.1, &y.1));
                let hi = ch.iter().enumerate().max_by(|x, y| by(&x.1, &y.1));
                let mut two: Vec<(usize, &SeriesRow)> = lo.into_iter().chain(hi).collect();
                two.sort_by_key(|p| p.0);
                two.dedup_by_key(|p| p.0);
                two.into_iter()
                    .map(|(_, r)| (r.t_s, fx(r)))
                    .collect::<Vec<_>>()
            })
            .collect::<Vec<_>>()
    };
    small_chart(
        f,
        a,
        "stretched length, m",
        &[("L", Color::Cyan, pts(|r| r.stretched_length_m))],
        xb,
        "s",
    );
    small_chart(
        f,
        b,
        "mean strain",
        &[("ε", Color::Cyan, pts(|r| r.mean_strain))],
        xb,
        "s",
    );
    small_chart(
        f,
        c,
        "transverse, m",
        &[
            ("mid", Color::Yellow, pts(|r| r.transverse_mid_m)),
            ("quarter", Color::Magenta, pts(|r| r.transverse_quarter_m)),
        ],
        xb,
        "s",
    );
    small_chart(
        f,
        d,
        "energy E−E0, J",
        &[("ΔE", Color::Green, pts(|r| r.energy_change_j))],
        xb,
        "s",
    );
    small_chart(
        f,
        e,
        "|H−H0|/|H0|",
        &[("ΔH", Color::Green, pts(|r| r.angular_momentum_drift_rel))],
        xb,
        "s",
    );
    match &app.tab.live.shape {
        Some(s) if !s.tension_n.is_empty() => {
            let n = s.tension_n.len();
            let tp: Vec<(f64, f64)> = s
                .tension_n
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    // s/L of the value: nodes sit at i/(n-1), segment values at their midpoints.
                    let x = match s.tension_location {
                        tether::TensionLocation::Nodes => i as f64 / (n - 1).max(1) as f64,
                        tether::TensionLocation::Segments => (i as f64 + 0.5) / n as f64,
                    };
                    (x, *t)
                })
                .collect();
            small_chart(
                f,
                g,
                &format!("tension, N at t={} s (s/L)", sig(s.t_s)),
                &[("N", Color::Red, tp)],
                [0.0, 1.0],
                "",
            );
        }
        _ => f.render_widget(Block::bordered().title(" tension "), g),
    }
}

fn shape(f: &mut Frame, area: Rect, app: &Screen) {
    let Some(s) = &app.tab.live.shape else {
        f.render_widget(
            Paragraph::new("no tether shape yet: press r to run")
                .block(Block::bordered().title(" shape ")),
            area,
        );
        return;
    };
    let [left, right] =
        Layout::horizontal([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(area);
    // Aspect: a terminal cell is about twice as tall as wide.
    let aspect = |r: Rect| {
        (r.width.saturating_sub(2) as f64) / (2.0 * r.height.saturating_sub(2).max(1) as f64)
    };
    let reach = s
        .positions_cm_m
        .iter()
        .map(|p| p[0].hypot(p[1]))
        .fold(1.0, f64::max)
        * 1.1
        / app.tab.zoom;
    let ax = aspect(left);
    let pts: Vec<(f64, f64)> = s.positions_cm_m.iter().map(|p| (p[0], p[1])).collect();
    let cm = Canvas::default()
        .block(Block::bordered().title(format!(
            " CM-relative, t = {} s · zoom {}× (z/Z) ",
            sig(s.t_s),
            app.tab.zoom
        )))
        .marker(Marker::Braille)
        .x_bounds([-reach * ax, reach * ax])
        .y_bounds([-reach, reach])
        .paint(|ctx| {
            super::draw::polyline(ctx, &pts, Color::Cyan);
            ctx.draw(&Points {
                coords: &pts,
                color: Color::White,
            });
            if let (Some(a), Some(b)) = (pts.first(), pts.last()) {
                ctx.draw(&Points {
                    coords: &[*a],
                    color: Color::Yellow,
                });
                ctx.draw(&Points {
                    coords: &[*b],
                    color: Color::Green,
                });
            }
            ctx.print(0.0, 0.0, "+");
        });
    f.render_widget(cm, left);

    // The CM on its orbit around the Earth (free space: the CM track only).
    let track: Vec<(f64, f64)> = thin(&app.tab.live.rows, right.width)
        .iter()
        .map(|r| (r.cm_x_m, r.cm_y_m))
        .collect();
    let cmp = s.diagnostics.cm_position_m;
    let in_orbit = s.diagnostics.orbit.is_some();
    let far = if in_orbit {
        track
            .iter()
            .map(|p| p.0.hypot(p.1))
            .fold(tether::EARTH_RADIUS_M, f64::max)
            * 1.1
    } else {
        track
            .iter()
            .map(|p| (p.0 - cmp[0]).hypot(p.1 - cmp[1]))
            .fold(reach, f64::max)
            * 1.1
    };
    let half = far / app.tab.zoom;
    let (cx, cy) = if in_orbit && app.tab.zoom <= 1.0 {
        (0.0, 0.0)
    } else {
        (cmp[0], cmp[1])
    };
    let ax = aspect(right);
    let eci: Vec<(f64, f64)> = s.positions_eci_m.iter().map(|p| (p[0], p[1])).collect();
    let orbit = Canvas::default()
        .block(Block::bordered().title(if in_orbit {
            " CM orbit and Earth (ECI) "
        } else {
            " CM track (free space) "
        }))
        .marker(Marker::Braille)
        .x_bounds([cx - half * ax, cx + half * ax])
        .y_bounds([cy - half, cy + half])
        .paint(|ctx| {
            if in_orbit {
                ctx.draw(&Circle {
                    x: 0.0,
                    y: 0.0,
                    radius: tether::EARTH_RADIUS_M,
                    color: Color::Blue,
                });
            }
            ctx.draw(&Points {
                coords: &track,
                color: Color::DarkGray,
            });
            super::draw::polyline(ctx, &eci, Color::Cyan);
            ctx.draw(&Points {
                coords: &[(cmp[0], cmp[1])],
                color: Color::Yellow,
            });
        });
    f.render_widget(orbit, right);
}

fn validation(f: &mut Frame, area: Rect, app: &Screen) {
    let cases = case_entries(app.entries);
    if cases.is_empty() {
        f.render_widget(
            Paragraph::new("no validation-case scenarios found").block(Block::bordered()),
            area,
        );
        return;
    }
    let [top, bottom] =
        Layout::vertical([Constraint::Min(5), Constraint::Percentage(45)]).areas(area);
    let wide = area.width >= 110;
    let rows: Vec<Row> = cases.iter().map(|&i| case_row(app, i, wide)).collect();
    let name_w = area.width.saturating_sub(52).clamp(12, 44);
    let t = Table::new(
        rows,
        [
            Constraint::Length(name_w),
            Constraint::Length(16),
            Constraint::Length(18),
            Constraint::Length(12),
        ],
    )
    .header(Row::new(["case", "measured", "bound", "verdict"]).bold())
    .row_highlight_style(Style::new().add_modifier(Modifier::REVERSED))
    .highlight_symbol("▶");
    super::scroll::table(
        f,
        top,
        Block::bordered()
            .title(" validation matrix (section B Table 2) · Enter runs one · a runs all "),
        t,
        1,
        app.sel[3],
        cases.len(),
    );

    let i = cases[app.sel[3].min(cases.len() - 1)];
    let lines = case_lines(app, i);
    let title =
        app.entries[i]
            .scenario::<TetherBench>()
            .map_or(String::new(), |t: &TetherScenario| {
                format!(
                    " {} ",
                    t.description
                        .chars()
                        .take((area.width as usize).saturating_sub(6))
                        .collect::<String>()
                )
            });
    f.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(title)),
        bottom,
    );
}

/// One row of the validation matrix: the case's name (its file name when narrow), the
/// first failing (else the first) check's measured figure and bound, and the verdict.
fn case_row<'a>(app: &Screen, i: usize, wide: bool) -> Row<'a> {
    let e = &app.entries[i];
    let name = e
        .scenario::<TetherBench>()
        .map_or(String::new(), |t| t.name.clone());
    let (fig, bound, verdict, st) = if app.tab.cancelled.contains(&i) {
        (
            "-".to_string(),
            "-".to_string(),
            "cancelled".to_string(),
            Style::new().fg(Color::Yellow),
        )
    } else {
        case_cells(app.tab.cases.get(&i))
    };
    let mut cells = vec![Cell::from(if wide {
        name
    } else {
        e.file_name().trim_end_matches(".ron").to_string()
    })];
    cells.extend([
        Cell::from(fig),
        Cell::from(bound),
        Cell::from(verdict).style(st),
    ]);
    Row::new(cells)
}

/// The measured figure, bound, verdict and verdict style of a case's cells.
fn case_cells(
    k: Option<&Result<Box<CaseReport>, tether::TetherError>>,
) -> (String, String, String, Style) {
    match k {
        None => (
            "-".to_string(),
            "-".to_string(),
            "not run".to_string(),
            Style::new().dim(),
        ),
        Some(Err(err)) => (
            "-".into(),
            "-".into(),
            format!(
                "ERROR {}",
                err.to_string().chars().take(30).collect::<String>()
            ),
            Style::new().fg(Color::Red),
        ),
        Some(Ok(k)) => {
            let first = k.checks.iter().find(|c| !c.passed).or(k.checks.first());
            let (m, b) = first.map_or(("-".into(), "-".into()), |c| {
                let u = if c.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", c.unit)
                };
                let bound = match &c.rule {
                    Rule::AtMost => format!("≤ {}{u}", num4(c.bound)),
                    Rule::AtLeast => format!("≥ {}{u}", num4(c.bound)),
                    Rule::Near { target } => {
                        format!("{}±{}{u}", num4(*target), num4(c.bound))
                    }
                };
                (format!("{}{u}", num4(c.measured)), bound)
            });
            let pass = k.checks.iter().filter(|c| c.passed).count();
            let v = format!(
                "{} {}/{}",
                if k.passed { "PASS" } else { "FAIL" },
                pass,
                k.checks.len()
            );
            (
                m,
                b,
                v,
                if k.passed {
                    Style::new().fg(Color::Green)
                } else {
                    Style::new().fg(Color::Red)
                },
            )
        }
    }
}

/// The selected case's detail: its checks, the report's claims and figures (the beating
/// study's verdict first, when the current run has one), or why there are none.
fn case_lines(app: &Screen, i: usize) -> Vec<Line<'static>> {
    let mut lines: Vec<Line> = Vec::new();
    if app.tab.cancelled.contains(&i) {
        lines.push(
            Line::from("cancelled: results are partial (Enter runs this case again)")
                .fg(Color::Yellow),
        );
        return lines;
    }
    match app.tab.cases.get(&i) {
        None => lines
            .push(Line::from("not run yet: Enter runs this case, a runs the whole table").dim()),
        Some(Err(e)) => lines.push(Line::from(format!("error: {e}")).fg(Color::Red)),
        Some(Ok(k)) => {
            for c in &k.checks {
                let l = check_line(c);
                lines.push(if c.passed {
                    Line::from(l)
                } else {
                    Line::from(l).fg(Color::Red)
                });
            }
            for c in &k.claims {
                lines.push(
                    Line::from(format!(
                        "report claim: {}",
                        check_line(c)
                            .replacen("PASS", "holds", 1)
                            .replacen("FAIL", "fails", 1)
                    ))
                    .dim(),
                );
            }
            for fg in &k.figures {
                lines.push(Line::from(format!("{}: {} {}", fg.name, sig(fg.value), fg.unit)).dim());
            }
        }
    }
    let is_beating_case = app.entries[i].scenario::<TetherBench>().is_some_and(|t| {
        matches!(
            t.case,
            Some(tether::ValidationCase::Case5b | tether::ValidationCase::Case5c)
        )
    });
    let mut beating_shown = false;
    if let Some(tr) = &app.tab.results {
        if app.current == Some(i) {
            if let Some(e) = &tr.error {
                lines.insert(0, Line::from(format!("error: {e}")).fg(Color::Red));
            }
            if let Some(b) = &tr.beating {
                beating_shown = true;
                let mut v = beating_lines(b);
                v.extend(std::mem::take(&mut lines));
                lines = v;
            }
        }
    }
    if is_beating_case && !beating_shown {
        lines.push(Line::from("beating verdict: Enter on this case runs the beating study (refinement and both formulations)").dim());
    }
    lines
}

/// The beating study's verdict: header, verdict, dip criterion, the refinement table (one
/// line per run) and the evidence.
fn beating_lines(b: &tether::BeatingVerdict) -> Vec<Line<'static>> {
    let mut v = vec![
        Line::from(format!("beating: {}", b.header)).bold(),
        Line::from(b.verdict.clone()),
        Line::from(format!("dip: {}", b.dip_criterion)).dim(),
    ];
    // The refinement table, one line per run of the study.
    for r in &b.runs {
        let first = r
            .dips
            .first()
            .map_or("-".to_string(), |d| format!("{:.0} s", d.t_s));
        v.push(Line::from(format!(
            "  {:<28} median swing {:>7} m · {:>2} dips, first {first:>7} · deepest {:>6} m · whole run {:>7} m",
            r.label,
            num4(r.median_swing_m),
            r.dips.len(),
            num4(r.min_swing_m),
            num4(r.whole_run_swing_m),
        )));
    }
    v.extend(b.evidence.iter().map(|e| Line::from(format!("· {e}"))));
    v
}
