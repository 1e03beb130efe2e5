//! TUI state and key handling, with no terminal in it, so it can be driven and rendered in
//! tests (ratatui `TestBackend`). Each workbench tab keeps its own scenario, results, view
//! and selections; switching tabs swaps them.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::KeyEvent;

use super::keys::{Action, KeyMap};
use crate::ahp::matrix::PriorityMethod;
use crate::integrate::Method;
use crate::jobs::{Job, JobEvent};
use crate::run::{Results, SeriesRow};
use crate::scenario::{self, Checker, LoadError, Scenario, Validate, Workbench};
use crate::tether::{CaseReport, Sample, TetherScenario};

/// The AHP tab's views, in order.
pub const AHP_VIEWS: [&str; 6] = [
    "Criteria",
    "Concepts",
    "Printed",
    "Audit",
    "Sensitivity",
    "Genealogy",
];
/// The tether tab's views, in order.
pub const TETHER_VIEWS: [&str; 4] = ["Setup", "Live", "Shape", "Validation"];
const MAX_VIEWS: usize = 6;

/// How the concept table is sorted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortKey {
    Method(PriorityMethod),
    Printed,
    Name,
}

impl SortKey {
    pub fn label(self) -> &'static str {
        match self {
            SortKey::Method(m) => m.label(),
            SortKey::Printed => "printed total",
            SortKey::Name => "name",
        }
    }
    fn next(self) -> SortKey {
        match self {
            SortKey::Method(PriorityMethod::Eigenvector) => {
                SortKey::Method(PriorityMethod::GeometricMean)
            }
            SortKey::Method(PriorityMethod::GeometricMean) => {
                SortKey::Method(PriorityMethod::ColumnAverage)
            }
            SortKey::Method(PriorityMethod::ColumnAverage) => SortKey::Printed,
            SortKey::Printed => SortKey::Name,
            SortKey::Name => SortKey::Method(PriorityMethod::Eigenvector),
        }
    }
}

/// A scenario file known to the picker.
pub struct Entry {
    pub path: PathBuf,
    pub loaded: Result<Scenario, LoadError>,
}

impl Entry {
    pub fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default()
    }
    pub fn tether(&self) -> Option<&TetherScenario> {
        match &self.loaded {
            Ok(Scenario::Tether(t)) => Some(t),
            _ => None,
        }
    }
}

/// What a worker streams while it runs (tether runs).
pub enum LiveMsg {
    Row(SeriesRow),
    Shape(Box<Sample>),
    Case(usize, Result<Box<CaseReport>, String>),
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

/// What a worker hands back: results (none for a batch, whose reports stream as
/// `LiveMsg::Case`) and, with the record toggle on, where the recording went.
pub struct JobOut {
    pub results: Option<Results>,
    pub recorded: Option<Result<String, String>>,
}

pub struct Running {
    pub job: Job<JobOut>,
    /// The tab and entry the job belongs to (the user may switch tabs while it runs).
    pub tab: Workbench,
    pub entry: Option<usize>,
    pub fraction: f64,
    pub message: String,
    pub started: Instant,
    pub controls: Arc<Controls>,
    /// The run is a batch of validation cases (the table fills as they finish).
    pub batch: bool,
}

/// UI-side changes to a tether scenario (made in the Setup view, not in the file).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub method: Option<Method>,
    pub nodes: Option<usize>,
    pub dt_s: Option<f64>,
    pub duration_s: Option<f64>,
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
        t
    }
}

/// Per-tab state.
#[derive(Default)]
struct TabState {
    current: Option<usize>,
    results: Option<Results>,
    view: usize,
    sel: [usize; MAX_VIEWS],
}

pub struct App {
    pub keymap: KeyMap,
    pub entries: Vec<Entry>,
    /// Picker open, with its selected row.
    pub picker: Option<usize>,
    pub help: bool,
    pub tab: Workbench,
    /// Index into `entries` of the scenario shown in this tab.
    pub current: Option<usize>,
    pub results: Option<Results>,
    pub running: Option<Running>,
    pub view: usize,
    /// Selected row per view.
    pub sel: [usize; MAX_VIEWS],
    stash: HashMap<&'static str, TabState>,
    pub sort: SortKey,
    pub record: bool,
    /// Folder where the record toggle writes `.rrd` files.
    pub record_dir: PathBuf,
    pub status: String,
    pub quit: bool,
    /// Set when a worker panicked: the panic hook restored the terminal, so the event loop
    /// must take it back (raw mode, alternate screen) before the next frame.
    pub worker_panicked: bool,
    // Tether tab.
    pub overrides: Overrides,
    pub live: Live,
    live_rx: Option<Receiver<LiveMsg>>,
    /// Validation table: per entry index, the last case report (or error).
    pub cases: HashMap<usize, Result<Box<CaseReport>, String>>,
    pub zoom: f64,
    /// Follow-live speed (simulated s per wall s); 0 = as fast as possible.
    pub speed: f64,
}

fn tab_key(w: Workbench) -> &'static str {
    w.title()
}

impl App {
    /// An app over the scenarios of `dir`, plus `extra` (a file named on the command line).
    pub fn new(dir: &Path, extra: Option<PathBuf>) -> App {
        let mut entries: Vec<Entry> = scenario::list_dir(dir)
            .unwrap_or_default()
            .into_iter()
            .map(|(path, loaded)| Entry { path, loaded })
            .collect();
        let mut current = None;
        if let Some(p) = extra {
            let pos = entries.iter().position(|e| same_file(&e.path, &p));
            current = Some(pos.unwrap_or_else(|| {
                let loaded = scenario::load(&p);
                entries.push(Entry { path: p, loaded });
                entries.len() - 1
            }));
        }
        let status = if entries.is_empty() {
            format!("no scenarios in {}; pass one: mxer tui FILE", dir.display())
        } else {
            "press ? for help, o to pick a scenario".to_string()
        };
        let mut app = App {
            keymap: KeyMap::default(),
            entries,
            picker: None,
            help: false,
            tab: Workbench::Ahp,
            current: None,
            results: None,
            running: None,
            view: 0,
            sel: [0; MAX_VIEWS],
            stash: HashMap::new(),
            sort: SortKey::Method(PriorityMethod::Eigenvector),
            record: false,
            record_dir: PathBuf::from("."),
            status,
            quit: false,
            worker_panicked: false,
            overrides: Overrides::default(),
            live: Live::default(),
            live_rx: None,
            cases: HashMap::new(),
            zoom: 1.0,
            speed: 0.0,
        };
        match current {
            Some(i) => app.select(i),
            None => app.picker = Some(0),
        }
        app
    }

    pub fn views(&self) -> &'static [&'static str] {
        match self.tab {
            Workbench::Ahp => &AHP_VIEWS,
            Workbench::Tether => &TETHER_VIEWS,
        }
    }

    pub fn current_entry(&self) -> Option<&Entry> {
        self.current.map(|i| &self.entries[i])
    }

    /// The tether scenario of this tab with the UI's overrides applied.
    pub fn tether_scenario(&self) -> Option<TetherScenario> {
        self.current_entry()
            .and_then(Entry::tether)
            .map(|t| self.overrides.apply(t))
    }

    /// Indices of the entries that are validation cases, in file order.
    pub fn case_entries(&self) -> Vec<usize> {
        (0..self.entries.len())
            .filter(|&i| self.entries[i].tether().is_some_and(|t| t.case.is_some()))
            .collect()
    }

    fn switch_tab(&mut self, w: Workbench) {
        if w == self.tab {
            return;
        }
        let mine = TabState {
            current: self.current.take(),
            results: self.results.take(),
            view: self.view,
            sel: self.sel,
        };
        self.stash.insert(tab_key(self.tab), mine);
        let next = self.stash.remove(tab_key(w)).unwrap_or_default();
        self.tab = w;
        self.current = next.current;
        self.results = next.results;
        self.view = next.view.min(self.views().len() - 1);
        self.sel = next.sel;
    }

    /// Make entry `i` current (its results are computed by `start_run`).
    fn select(&mut self, i: usize) {
        if let Ok(s) = &self.entries[i].loaded {
            self.switch_tab(s.workbench());
        }
        if self.current != Some(i) {
            self.overrides = Overrides::default();
        }
        self.current = Some(i);
        self.results = None;
        self.sel = [0; MAX_VIEWS];
        if let Some(pos) = self.case_entries().iter().position(|&c| c == i) {
            self.sel[3] = pos; // the validation table opens on this case
        }
        match &self.entries[i].loaded {
            Ok(s) => {
                if let Scenario::Ahp(study) = s {
                    self.sort = SortKey::Method(study.priority_method);
                }
                self.status = format!("{}: press Enter or r to run", self.entries[i].file_name());
            }
            Err(e) => {
                self.status = format!("invalid: {}", e.summary());
            }
        }
    }

    /// Start a run of the current scenario on a worker thread. `wake` is called whenever
    /// the worker has news.
    pub fn start_run(&mut self, wake: Arc<dyn Fn() + Send + Sync>) {
        let Some(entry) = self.current_entry() else {
            self.status = "no scenario: press o to pick one".into();
            return;
        };
        let scenario = match &entry.loaded {
            Ok(Scenario::Tether(_)) => match self.tether_scenario() {
                Some(t) => {
                    let mut c = Checker::new();
                    t.validate(&mut c);
                    if let Some(v) = c.violations.first() {
                        self.status = format!("the changed settings are invalid: {v} (undo with the opposite key, or o + Enter reloads the file)");
                        return;
                    }
                    Scenario::Tether(Box::new(t))
                }
                None => return,
            },
            Ok(s) => s.clone(),
            Err(e) => {
                self.status = format!("cannot run: {}", e.summary());
                return;
            }
        };
        self.stop_running();
        let controls = Arc::new(Controls {
            paused: AtomicBool::new(false),
            speed: AtomicU64::new(self.speed.to_bits()),
        });
        let (tx, rx) = channel();
        self.live = Live::default();
        if let Scenario::Tether(t) = &scenario {
            self.live.t_end_s = t.duration_s;
        }
        self.live_rx = Some(rx);
        let ctl = controls.clone();
        let w2 = wake.clone();
        let record = if self.record {
            Some(self.record_path())
        } else {
            None
        };
        let job = Job::spawn(
            move |m| work(&scenario, m, &ctl, &tx, &*w2, record.as_deref()),
            wake,
        );
        self.running = Some(Running {
            job,
            tab: self.tab,
            entry: self.current,
            fraction: 0.0,
            message: "starting".into(),
            started: Instant::now(),
            controls,
            batch: false,
        });
        self.status = "running…".into();
    }

    /// Cancel the running job (if any) and wait briefly for it to close its files, so two
    /// workers never write the same recording.
    pub fn stop_running(&mut self) {
        if let Some(r) = self.running.take() {
            r.controls.paused.store(false, Ordering::Relaxed);
            if !r.job.cancel_and_join(Duration::from_secs(5)) {
                self.status =
                    "the previous run did not stop within 5 s; it will end on its own".into();
            }
        }
    }

    fn record_path(&self) -> PathBuf {
        let stem = self
            .current_entry()
            .and_then(|e| e.path.file_stem().map(|s| s.to_string_lossy().to_string()));
        self.record_dir
            .join(format!("{}.rrd", stem.unwrap_or_else(|| "mxer".into())))
    }

    /// Run every validation case in one job; the table fills as they finish.
    pub fn start_all_cases(&mut self, wake: Arc<dyn Fn() + Send + Sync>) {
        let cases: Vec<(usize, TetherScenario)> = self
            .case_entries()
            .into_iter()
            .filter_map(|i| self.entries[i].tether().map(|t| (i, t.clone())))
            .collect();
        if cases.is_empty() {
            self.status = "no validation cases among the scenarios".into();
            return;
        }
        self.stop_running();
        let (tx, rx) = channel();
        self.live_rx = Some(rx);
        let controls = Arc::new(Controls {
            paused: AtomicBool::new(false),
            speed: AtomicU64::new(0),
        });
        let w2 = wake.clone();
        let n = cases.len();
        let job = Job::spawn(
            move |m| {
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
                    let r = crate::tether::validate_case(s, &sub)
                        .map(Box::new)
                        .map_err(|e| e.to_string());
                    let _ = tx.send(LiveMsg::Case(*i, r));
                    w2();
                }
                JobOut {
                    results: None,
                    recorded: None,
                }
            },
            wake,
        );
        self.running = Some(Running {
            job,
            tab: self.tab,
            entry: None,
            fraction: 0.0,
            message: "validation table".into(),
            started: Instant::now(),
            controls,
            batch: true,
        });
        self.status = format!("running {n} validation cases…");
    }

    /// Run synchronously (tests, snapshots).
    pub fn run_blocking(&mut self) {
        self.start_run(Arc::new(|| {}));
        if let Some(r) = self.running.take() {
            let res = r.job.wait();
            self.drain_live();
            match res {
                Ok(out) => {
                    if let Some(res) = out.results {
                        self.finish(res, out.recorded);
                    }
                }
                Err(e) => self.status = format!("internal error: {e}"),
            }
        }
    }

    fn drain_live(&mut self) -> bool {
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

    /// Drain worker events; returns whether anything changed (so the screen needs a redraw).
    pub fn poll_job(&mut self) -> bool {
        let mut changed = self.drain_live();
        let Some(r) = &mut self.running else {
            return changed;
        };
        let mut done = None;
        while let Ok(ev) = r.job.events.try_recv() {
            changed = true;
            match ev {
                JobEvent::Progress { fraction, message } => {
                    r.fraction = fraction;
                    r.message = message;
                }
                JobEvent::Done(res) => done = Some(Ok(res)),
                JobEvent::Failed(m) => done = Some(Err(m)),
            }
        }
        match done {
            Some(Ok(out)) => {
                let (batch, tab, entry) = (r.batch, r.tab, r.entry);
                self.running = None;
                self.drain_live();
                match out.results {
                    Some(res) => {
                        // Results go to the tab (and entry) that started the job.
                        let visible = self.tab;
                        self.switch_tab(tab);
                        if self.current == entry {
                            self.finish(res, out.recorded);
                        }
                        self.switch_tab(visible);
                    }
                    None if batch => {
                        let n = self
                            .cases
                            .values()
                            .filter(|c| matches!(c, Ok(k) if k.passed))
                            .count();
                        self.status =
                            format!("validation table: {n} of {} cases pass", self.cases.len());
                    }
                    None => {}
                }
            }
            Some(Err(m)) => {
                self.running = None;
                self.worker_panicked = true;
                self.status = format!("internal error in the worker: {m}; `mxer run FILE` reproduces the run headless");
            }
            None => {}
        }
        changed
    }

    fn finish(&mut self, res: Results, recorded: Option<Result<String, String>>) {
        let cancelled = match &res {
            Results::Ahp(a) => !a.sensitivity.monte_carlo.complete,
            Results::Tether(t) => t.summary.as_ref().is_some_and(|s| s.cancelled),
        };
        self.status = if cancelled {
            "cancelled: results are partial".into()
        } else {
            "done".into()
        };
        if let Results::Tether(t) = &res {
            if let Some(e) = &t.error {
                self.status = format!("stopped: {e}");
            }
            if let (Some(i), Some(c)) = (self.current, &t.case) {
                self.cases.insert(i, Ok(Box::new(c.clone())));
            }
            if let Some(last) = &t.last {
                self.live.shape = Some(last.clone());
            }
            if self.live.rows.is_empty() {
                self.live.rows = t.series.clone();
            }
        }
        #[cfg(feature = "rerun")]
        if self.record {
            let scen = self
                .current_entry()
                .and_then(|e| e.loaded.as_ref().ok())
                .map(|s| s.name().to_string())
                .unwrap_or_default();
            if let Results::Ahp(a) = &res {
                let out = self.record_path();
                self.status = match crate::record::record_ahp(a, &scen, &out) {
                    Ok(s) => format!("{}; recorded {}", self.status, s.path.display()),
                    Err(e) => format!("{}; recording failed: {e}", self.status),
                };
            }
        }
        match recorded {
            Some(Ok(p)) => self.status = format!("{}; recorded {p}", self.status),
            Some(Err(e)) => self.status = format!("{}; recording failed: {e}", self.status),
            None => {}
        }
        self.results = Some(res);
    }

    /// Number of selectable rows in the current view (for clamping).
    pub fn rows_in_view(&self) -> usize {
        if self.tab == Workbench::Tether {
            return if self.view == 3 {
                self.case_entries().len()
            } else {
                0
            };
        }
        let Some(Results::Ahp(a)) = &self.results else {
            return 0;
        };
        match self.view {
            0 => a.criteria.labels.len(),
            1 => a.concepts.len(),
            2 => a.printed.as_ref().map_or(0, |p| p.concepts.len()),
            3 => a.audit.len(),
            4 => a.criteria.labels.len(),
            5 => a.genealogy.as_ref().map_or(0, |g| g.tree.len()),
            _ => 0,
        }
    }

    fn move_sel(&mut self, delta: isize) {
        let n = self.rows_in_view();
        if n == 0 {
            return;
        }
        let cur = self.sel[self.view] as isize;
        self.sel[self.view] = (cur.saturating_add(delta)).clamp(0, n as isize - 1) as usize;
    }

    pub fn on_key(&mut self, ev: KeyEvent, wake: Arc<dyn Fn() + Send + Sync>) {
        let Some(action) = self.keymap.action(&ev) else {
            return;
        };
        if self.help {
            // Any key closes help; q still quits.
            self.help = false;
            if action == Action::Quit {
                self.quit = true;
            }
            return;
        }
        if let Some(sel) = self.picker {
            let n = self.entries.len();
            match action {
                Action::Quit => self.quit = true,
                Action::Back | Action::OpenPicker => {
                    let any_loaded =
                        self.current.is_some() || self.stash.values().any(|t| t.current.is_some());
                    if any_loaded || action == Action::OpenPicker {
                        self.picker = None;
                    } else {
                        self.quit = true;
                    }
                }
                Action::Up => self.picker = Some(sel.saturating_sub(1)),
                Action::Down => self.picker = Some((sel + 1).min(n.saturating_sub(1))),
                Action::PageUp => self.picker = Some(sel.saturating_sub(10)),
                Action::PageDown => self.picker = Some((sel + 10).min(n.saturating_sub(1))),
                Action::Top => self.picker = Some(0),
                Action::Bottom => self.picker = Some(n.saturating_sub(1)),
                Action::Help => self.help = true,
                Action::NextTab | Action::PrevTab => {
                    // Leave the picker and switch tabs as outside it.
                    self.picker = None;
                    self.on_key(ev, wake);
                }
                Action::Activate if n > 0 => {
                    self.picker = None;
                    self.select(sel);
                    if self.entries[sel].loaded.is_ok() {
                        self.start_run(wake);
                    }
                }
                _ => {}
            }
            return;
        }
        let nviews = self.views().len();
        match action {
            Action::Quit | Action::Back => self.quit = true,
            Action::Help => self.help = true,
            Action::OpenPicker => self.picker = Some(self.current.unwrap_or(0)),
            Action::NextView => self.view = (self.view + 1) % nviews,
            Action::PrevView => self.view = (self.view + nviews - 1) % nviews,
            Action::JumpView(k) => self.view = k.min(nviews - 1),
            Action::Up => self.move_sel(-1),
            Action::Down => self.move_sel(1),
            Action::PageUp => self.move_sel(-10),
            Action::PageDown => self.move_sel(10),
            Action::Top => self.move_sel(isize::MIN / 2),
            Action::Bottom => self.move_sel(isize::MAX / 2),
            Action::Rerun => self.start_run(wake),
            Action::Activate => self.activate(wake),
            Action::Cancel => match &self.running {
                Some(r) => {
                    r.job.cancel();
                    r.controls.paused.store(false, Ordering::Relaxed);
                    self.status = "cancelling…".into();
                }
                None => self.status = "nothing is running".into(),
            },
            Action::ToggleRecord => {
                if cfg!(feature = "rerun") {
                    self.record = !self.record;
                    self.status = if self.record {
                        format!(
                            "recording on: each run writes an .rrd into {}",
                            self.record_dir.display()
                        )
                    } else {
                        "recording off".into()
                    };
                } else {
                    self.status = "built without the rerun feature: recording unavailable".into();
                }
            }
            Action::CycleSort => {
                self.sort = self.sort.next();
                if self.sort == SortKey::Printed
                    && !matches!(&self.results, Some(Results::Ahp(a)) if a.printed.is_some())
                {
                    self.sort = self.sort.next();
                }
                self.status = format!("concepts sorted by {}", self.sort.label());
            }
            Action::NextTab | Action::PrevTab => {
                let all = Workbench::ALL;
                let k = all.iter().position(|w| *w == self.tab).unwrap_or(0);
                let next = if action == Action::NextTab {
                    (k + 1) % all.len()
                } else {
                    (k + all.len() - 1) % all.len()
                };
                self.switch_tab(all[next]);
                self.status = format!("{} tab", self.tab.title());
                if self.current.is_none() {
                    // Offer the scenarios of this tab.
                    let w = self.tab;
                    self.picker = self
                        .entries
                        .iter()
                        .position(|e| e.loaded.as_ref().is_ok_and(|s| s.workbench() == w));
                }
            }
            a if a.is_tether() => self.tether_key(a, wake),
            _ => {}
        }
    }

    fn tether_key(&mut self, a: Action, wake: Arc<dyn Fn() + Send + Sync>) {
        if self.tab != Workbench::Tether {
            self.status = format!(
                "{}: a tether-tab key (press ] for the tether tab)",
                a.describe()
            );
            return;
        }
        let Some(base) = self.current_entry().and_then(Entry::tether).cloned() else {
            if a == Action::RunAllCases {
                self.start_all_cases(wake);
            } else {
                self.status = "pick a tether scenario first (o)".into();
            }
            return;
        };
        let cur = self.overrides.apply(&base);
        match a {
            Action::Pause => match &self.running {
                Some(r) if r.batch => {
                    self.status = "the validation batch cannot pause; x cancels it".into()
                }
                Some(r) => {
                    let was = r.controls.paused.fetch_xor(true, Ordering::Relaxed);
                    self.status = if was {
                        "resumed".into()
                    } else {
                        "paused (p resumes)".into()
                    };
                }
                None => self.status = "nothing is running".into(),
            },
            Action::Faster | Action::Slower => {
                self.speed = match (a, self.speed) {
                    (Action::Faster, 0.0) => 0.0,
                    (Action::Faster, s) if s >= 1e4 => 0.0,
                    (Action::Faster, s) => s * 10.0,
                    (Action::Slower, 0.0) => 1e4,
                    (Action::Slower, s) => (s / 10.0).max(1.0),
                    _ => self.speed,
                };
                if let Some(r) = &self.running {
                    r.controls
                        .speed
                        .store(self.speed.to_bits(), Ordering::Relaxed);
                }
                self.status = if self.speed == 0.0 {
                    "speed: as fast as possible".into()
                } else {
                    format!("speed: {}× real time", self.speed)
                };
            }
            Action::CycleIntegrator => {
                const ORDER: [Method; 6] = Method::ALL;
                let k = ORDER
                    .iter()
                    .position(|m| *m == cur.integrator.method)
                    .unwrap_or(0);
                self.overrides.method = Some(ORDER[(k + 1) % ORDER.len()]);
                self.status = format!("integrator: {:?} (r runs)", ORDER[(k + 1) % ORDER.len()]);
            }
            Action::MoreNodes | Action::FewerNodes => {
                let seg = cur.model.nodes.saturating_sub(1).max(1);
                let seg = if a == Action::MoreNodes {
                    (seg * 2).min(3200)
                } else {
                    (seg / 2).max(2)
                };
                self.overrides.nodes = Some(seg + 1);
                self.status = format!("nodes: {} (r runs)", seg + 1);
            }
            Action::LongerStep | Action::ShorterStep => {
                let f = if a == Action::LongerStep { 2.0 } else { 0.5 };
                self.overrides.dt_s = Some(cur.integrator.dt_s * f);
                self.status = format!("Δt: {} s (r runs)", cur.integrator.dt_s * f);
            }
            Action::LongerRun | Action::ShorterRun => {
                let f = if a == Action::LongerRun { 2.0 } else { 0.5 };
                self.overrides.duration_s = Some(cur.duration_s * f);
                self.status = format!("run length: {} s (r runs)", cur.duration_s * f);
            }
            Action::ZoomIn => self.zoom = (self.zoom * 2.0).min(1e6),
            Action::ZoomOut => self.zoom = (self.zoom / 2.0).max(1.0),
            Action::RunAllCases => self.start_all_cases(wake),
            _ => {}
        }
    }

    /// Enter: run when there are no results yet; in the genealogy, jump to the linked
    /// concept; in the validation table, run the selected case.
    fn activate(&mut self, wake: Arc<dyn Fn() + Send + Sync>) {
        if self.tab == Workbench::Tether {
            if self.view == 3 {
                if let Some(&i) = self.case_entries().get(self.sel[3]) {
                    self.select(i);
                    self.view = 3;
                    self.sel[3] = self
                        .case_entries()
                        .iter()
                        .position(|&x| x == i)
                        .unwrap_or(0);
                }
            }
            self.start_run(wake);
            return;
        }
        let Some(Results::Ahp(a)) = &self.results else {
            self.start_run(wake);
            return;
        };
        if self.view == 5 {
            if let Some(t) = a
                .genealogy
                .as_ref()
                .and_then(|g| g.tree.get(self.sel[5]))
                .and_then(|r| r.trade.clone())
            {
                let order = self.concept_order();
                if let Some(pos) = order.iter().position(|&j| a.concepts[j].name == t.concept) {
                    self.view = 1;
                    self.sel[1] = pos;
                    self.status = format!("{}: rank {} with {:.4}", t.concept, t.rank, t.total);
                }
            }
        } else {
            self.start_run(wake);
        }
    }

    /// Concept indices in the current sort order.
    pub fn concept_order(&self) -> Vec<usize> {
        let Some(Results::Ahp(a)) = &self.results else {
            return vec![];
        };
        match self.sort {
            SortKey::Method(m) => a.order_by(m),
            SortKey::Name => {
                let mut idx: Vec<usize> = (0..a.concepts.len()).collect();
                idx.sort_by_key(|&j| a.concepts[j].name.to_lowercase());
                idx
            }
            SortKey::Printed => {
                let printed = |j: usize| {
                    a.printed
                        .as_ref()
                        .and_then(|p| p.concepts.iter().find(|c| c.name == a.concepts[j].name))
                        .and_then(|c| crate::ahp::study::printed_value(&c.total.printed))
                        .unwrap_or(f64::NEG_INFINITY)
                };
                let mut idx: Vec<usize> = (0..a.concepts.len()).collect();
                idx.sort_by(|&x, &y| printed(y).total_cmp(&printed(x)));
                idx
            }
        }
    }
}

/// The worker: run the scenario; tether runs stream their rows (every sample) and their
/// shape (at most ~20 times a second) to the UI, honour pause and the follow-live speed,
/// and feed the recorder when the toggle is on.
fn work(
    s: &Scenario,
    m: &dyn crate::monitor::Monitor,
    ctl: &Controls,
    tx: &Sender<LiveMsg>,
    wake: &(dyn Fn() + Send + Sync),
    record: Option<&Path>,
) -> JobOut {
    let Scenario::Tether(t) = s else {
        return JobOut {
            results: Some(crate::run::run(s, m)),
            recorded: None,
        };
    };
    #[cfg(feature = "rerun")]
    let (mut rec, mut recorded) =
        match record.map(|p| crate::record::TetherRecording::create(p, &crate::run::base_run(t))) {
            Some(Ok(r)) => (Some(r), None),
            Some(Err(e)) => (None, Some(Err(e.to_string()))),
            None => (None, None),
        };
    #[cfg(not(feature = "rerun"))]
    let recorded: Option<Result<String, String>> =
        record.map(|_| Err("built without the rerun feature".to_string()));
    let mut first: Option<Sample> = None;
    let mut last_shape = Instant::now() - Duration::from_secs(1);
    // Follow-live pacing is anchored at the sample where the speed was last changed, so a
    // new speed applies from now on rather than to the whole run.
    let mut anchor: Option<(f64, Instant, u64)> = None;
    let mut sink = |smp: &Sample| {
        let f = first.get_or_insert_with(|| smp.clone());
        let _ = tx.send(LiveMsg::Row(SeriesRow::from_sample(smp, f)));
        if last_shape.elapsed() >= Duration::from_millis(50) {
            let _ = tx.send(LiveMsg::Shape(Box::new(smp.clone())));
            last_shape = Instant::now();
        }
        #[cfg(feature = "rerun")]
        if let Some(r) = rec.as_mut() {
            r.sample(smp);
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
    let res = crate::tether::run_scenario(t, m, &mut sink);
    #[cfg(feature = "rerun")]
    if let Some(r) = rec {
        recorded = Some(
            r.finish()
                .map(|s| s.path.display().to_string())
                .map_err(|e| e.to_string()),
        );
    }
    JobOut {
        results: Some(Results::Tether(Box::new(res))),
        recorded,
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
