//! TUI state and key handling, with no terminal in it, so it can be driven and rendered in
//! tests (ratatui `TestBackend`). The app keeps what is global (the picker, help, the
//! running job, the status line, the record toggle) and one [`Tab`] per workbench, in
//! catalogue order (handed in by `crate::app`); it knows no workbench by name.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::keys::{Action, KeyMap};
use super::tab::{Cmd, Ctx, Entry, JobSpec, RunningInfo, Tab, TabView};
use crate::catalogue::WorkbenchId;
use crate::jobs::{Job, JobEvent};
use crate::scenario;

pub use super::tab::JobOut;

/// A tab and the view state the app keeps for it.
pub struct Slot {
    pub tab: Box<dyn Tab>,
    pub view: TabView,
}

/// The running job.
pub struct Running {
    pub job: Job<JobOut>,
    /// The tab (index) and entry the job belongs to (the user may switch tabs meanwhile).
    pub tab: usize,
    pub entry: Option<usize>,
    pub fraction: f64,
    pub message: String,
    pub started: Instant,
    pub batch: bool,
}

impl Running {
    fn info(&self) -> RunningInfo {
        RunningInfo {
            entry: self.entry,
            batch: self.batch,
        }
    }
}

/// The scenario picker: a filter typed by the user and the selected row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Picker {
    pub filter: String,
    /// Index into [`App::picker_rows`]'s entries (headers are not selectable).
    pub sel: usize,
}

/// One row of the picker: a group header or an entry.
#[derive(Clone, Debug, PartialEq)]
pub enum PickerRow {
    /// A group of scenarios: a workbench, or `None` for the files that do not load.
    Header(Option<WorkbenchId>),
    Entry(usize),
}

pub struct App {
    pub keymap: KeyMap,
    pub entries: Vec<Entry>,
    pub picker: Option<Picker>,
    pub help: bool,
    pub tabs: Vec<Slot>,
    /// The visible tab (index into `tabs`).
    pub active: usize,
    pub running: Option<Running>,
    pub record: bool,
    /// Folder where the record toggle writes `.rrd` files.
    pub record_dir: PathBuf,
    pub status: String,
    pub quit: bool,
    /// Set when a worker panicked: the panic hook restored the terminal, so the event loop
    /// must take it back (raw mode, alternate screen) before the next frame.
    pub worker_panicked: bool,
    /// Called whenever a worker has news (the event loop's wake-up); tests use a no-op.
    wake: Arc<dyn Fn() + Send + Sync>,
}

impl App {
    /// An app over the scenarios of `dir`, plus `extra` (a file named on the command line).
    /// With `tabs`, one per workbench in catalogue order (`crate::app::tabs`).
    pub fn new(dir: &Path, extra: Option<PathBuf>, tabs: Vec<Box<dyn Tab>>) -> App {
        let (listed, unreadable) = match scenario::list_dir(dir) {
            Ok(v) => (v, None),
            Err(e) => (Vec::new(), Some(e)),
        };
        let mut entries: Vec<Entry> = listed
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
        let status = if let Some(e) = unreadable {
            format!(
                "cannot read the scenario folder {} ({e}); pass one: mxer tui FILE",
                dir.display()
            )
        } else if entries.is_empty() {
            format!("no scenarios in {}; pass one: mxer tui FILE", dir.display())
        } else {
            "press ? for help, o to pick a scenario".to_string()
        };
        let tabs = tabs
            .into_iter()
            .map(|tab| Slot {
                view: TabView::default(),
                tab,
            })
            .collect();
        let mut app = App {
            keymap: KeyMap::default(),
            entries,
            picker: None,
            help: false,
            tabs,
            active: 0,
            running: None,
            record: false,
            record_dir: PathBuf::from("."),
            status,
            quit: false,
            worker_panicked: false,
            wake: Arc::new(|| {}),
        };
        match current {
            Some(i) => app.select(i),
            None => app.open_picker(),
        }
        app
    }

    /// Set the event loop's wake-up (called by workers with news).
    pub fn set_wake(&mut self, wake: Arc<dyn Fn() + Send + Sync>) {
        self.wake = wake;
    }

    /// The visible tab's workbench.
    pub fn tab(&self) -> WorkbenchId {
        self.tabs[self.active].tab.id()
    }

    /// The visible tab's views.
    pub fn views(&self) -> &'static [&'static str] {
        self.tabs[self.active].tab.views()
    }

    /// The visible tab's view state (current entry, view, selections).
    pub fn view(&self) -> &TabView {
        &self.tabs[self.active].view
    }

    pub fn view_mut(&mut self) -> &mut TabView {
        &mut self.tabs[self.active].view
    }

    /// The tab of type `T` (tests, and a tab file's own helpers).
    pub fn tab_as<T: Tab>(&self) -> Option<&T> {
        self.tabs
            .iter()
            .find_map(|s| s.tab.as_any().downcast_ref::<T>())
    }

    pub fn tab_as_mut<T: Tab>(&mut self) -> Option<&mut T> {
        self.tabs
            .iter_mut()
            .find_map(|s| s.tab.as_any_mut().downcast_mut::<T>())
    }

    pub fn current_entry(&self) -> Option<&Entry> {
        self.view().current.map(|i| &self.entries[i])
    }

    fn slot_of(&self, w: WorkbenchId) -> usize {
        self.tabs.iter().position(|s| s.tab.id() == w).unwrap_or(0)
    }

    /// The context tab `slot` sees: the entries, its running job, where to record.
    fn ctx(&self, slot: usize) -> Ctx<'_> {
        make_ctx(
            &self.entries,
            &self.running,
            self.record.then_some(self.record_dir.as_path()),
            &self.wake,
            slot,
            self.tabs[slot].view.current,
        )
    }

    /// Draw the visible tab's body.
    pub fn draw_tab(&self, f: &mut ratatui::Frame, area: ratatui::layout::Rect) {
        let s = &self.tabs[self.active];
        s.tab.draw(f, area, &s.view, &self.ctx(self.active));
    }

    /// Status-line extras of the visible tab's running job: (before the percentage, after).
    pub fn status_extra(&self) -> Option<(String, String, bool)> {
        let r = self.running.as_ref().filter(|r| r.tab == self.active)?;
        let t = &self.tabs[self.active].tab;
        let (a, b) = t.status_extra(&r.info());
        Some((a, b, t.paused()))
    }

    fn switch_to(&mut self, slot: usize) {
        self.active = slot;
        let n = self.views().len();
        let v = self.view_mut();
        v.view = v.view.min(n.saturating_sub(1));
    }

    /// Make entry `i` current in its workbench's tab (its results come from a run).
    pub fn select(&mut self, i: usize) {
        let Some(w) = self.entries[i].workbench() else {
            self.status = match &self.entries[i].loaded {
                Err(e) => format!("invalid: {}", e.summary()),
                Ok(_) => String::new(),
            };
            return;
        };
        let slot = self.slot_of(w);
        self.switch_to(slot);
        let r = self.record.then_some(self.record_dir.as_path());
        let Slot { tab, view } = &mut self.tabs[slot];
        view.sel.clear();
        let ctx = make_ctx(&self.entries, &self.running, r, &self.wake, slot, Some(i));
        // The tab sees the previous entry in `view.current` (to keep or reset its settings).
        tab.on_select(i, view, &ctx);
        view.current = Some(i);
        self.status = format!("{}: press Enter or r to run", self.entries[i].file_name());
    }

    /// Start a run of the visible tab's current scenario on a worker thread.
    pub fn start_run(&mut self) {
        let slot = self.active;
        let Some(i) = self.tabs[slot].view.current else {
            self.status = "no scenario: press o to pick one".into();
            return;
        };
        let scenario = match &self.entries[i].loaded {
            Ok(s) => s.clone(),
            Err(e) => {
                self.status = format!("cannot run: {}", e.summary());
                return;
            }
        };
        // The previous job must close its files before a new one may write the same
        // recording.
        self.stop_running();
        let r = self.record.then_some(self.record_dir.as_path());
        let Slot { tab, .. } = &mut self.tabs[slot];
        let ctx = make_ctx(&self.entries, &None, r, &self.wake, slot, Some(i));
        let spec = tab.run_job(&scenario, i, &ctx);
        match spec {
            Ok(spec) => self.start_job(slot, spec, false),
            Err(why) => self.status = why.to_string(),
        }
    }

    fn start_job(&mut self, slot: usize, spec: JobSpec, batch: bool) {
        self.stop_running();
        let JobSpec {
            work,
            message,
            entry,
        } = spec;
        let job = Job::spawn(work, self.wake.clone());
        self.running = Some(Running {
            job,
            tab: slot,
            entry,
            fraction: 0.0,
            message: message.clone(),
            started: Instant::now(),
            batch,
        });
        self.status = if batch {
            format!("{message}…")
        } else {
            "running…".into()
        };
    }

    /// Cancel the running job (if any) and wait briefly for it to close its files, so two
    /// workers never write the same recording.
    pub fn stop_running(&mut self) {
        if let Some(r) = self.running.take() {
            self.tabs[r.tab].tab.on_cancel();
            if !r.job.cancel_and_join(Duration::from_secs(5)) {
                self.status =
                    "the previous run did not stop within 5 s; it will end on its own".into();
            }
            self.tabs[r.tab].tab.poll();
        }
    }

    /// Run the visible tab's scenario synchronously (tests, snapshots).
    pub fn run_blocking(&mut self) {
        self.start_run();
        self.wait_blocking();
    }

    /// Wait for the running job to finish and take its results (tests).
    pub fn wait_blocking(&mut self) {
        if let Some(r) = self.running.take() {
            let (slot, entry) = (r.tab, r.entry);
            let res = r.job.wait();
            self.tabs[slot].tab.poll();
            match res {
                Ok(out) => self.finish(slot, entry, out),
                Err(e) => self.status = format!("internal error: {e}"),
            }
        }
    }

    fn finish(&mut self, slot: usize, entry: Option<usize>, out: JobOut) {
        let s = &mut self.tabs[slot];
        self.status = s.tab.on_done(out, entry, &s.view);
    }

    /// Drain worker events; returns whether anything changed (so the screen needs a redraw).
    pub fn poll_job(&mut self) -> bool {
        let mut changed = false;
        for s in &mut self.tabs {
            changed |= s.tab.poll();
        }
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
                let (slot, entry) = (r.tab, r.entry);
                self.running = None;
                self.tabs[slot].tab.poll();
                // Results go to the tab (and entry) that started the job.
                self.finish(slot, entry, out);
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

    /// How often the visible tab wants a tick (an animation or an operator rate); `None`
    /// when idle.
    pub fn tick_interval(&self) -> Option<Duration> {
        self.tabs[self.active].tab.tick_interval()
    }

    /// Advance the visible tab's animation; true when it needs a redraw.
    pub fn tick(&mut self) -> bool {
        self.tabs[self.active].tab.tick()
    }

    /// Number of selectable rows in the current view (for clamping).
    pub fn rows_in_view(&self) -> usize {
        let s = &self.tabs[self.active];
        s.tab.rows(s.view.view, &self.ctx(self.active))
    }

    fn move_sel(&mut self, delta: isize) {
        let n = self.rows_in_view();
        if n == 0 {
            return;
        }
        let v = self.view_mut();
        let k = v.view;
        // A view that shrank (a resize, a scrolled text's last page) starts from its end.
        let cur = v.sel(k).min(n - 1) as isize;
        v.set_sel(
            k,
            cur.saturating_add(delta).clamp(0, n as isize - 1) as usize,
        );
    }

    // --- the picker -----------------------------------------------------------------

    /// Open the picker on the visible tab's scenarios (the current one selected).
    pub fn open_picker(&mut self) {
        let mut p = Picker::default();
        let rows = self.picker_entries(&p.filter);
        if let Some(cur) = self.view().current {
            p.sel = rows.iter().position(|&i| i == cur).unwrap_or(0);
        }
        self.picker = Some(p);
    }

    /// The picker's rows for `filter`: the visible tab's scenarios first, then the other
    /// workbenches' in tab order, then the files that do not load; each group under its
    /// header. The filter keeps entries whose file name, description or workbench contain
    /// it (case-insensitive).
    pub fn picker_rows(&self, filter: &str) -> Vec<PickerRow> {
        let f = filter.to_lowercase();
        let keep = |e: &Entry| {
            if f.is_empty() {
                return true;
            }
            let desc = e
                .loaded
                .as_ref()
                .map(|s| format!("{} {} {}", s.description(), s.name(), s.workbench().title()))
                .unwrap_or_else(|_| "invalid".into());
            format!("{} {desc}", e.file_name())
                .to_lowercase()
                .contains(&f)
        };
        let mut order: Vec<Option<WorkbenchId>> = vec![Some(self.tab())];
        order.extend(
            WorkbenchId::ALL
                .iter()
                .filter(|w| **w != self.tab())
                .map(|w| Some(*w)),
        );
        order.push(None);
        let mut rows = Vec::new();
        for g in order {
            let members: Vec<usize> = (0..self.entries.len())
                .filter(|&i| self.entries[i].workbench() == g && keep(&self.entries[i]))
                .collect();
            if !members.is_empty() {
                rows.push(PickerRow::Header(g));
                rows.extend(members.into_iter().map(PickerRow::Entry));
            }
        }
        rows
    }

    /// The picker's selectable entries for `filter`, in display order.
    pub fn picker_entries(&self, filter: &str) -> Vec<usize> {
        self.picker_rows(filter)
            .into_iter()
            .filter_map(|r| match r {
                PickerRow::Entry(i) => Some(i),
                PickerRow::Header(_) => None,
            })
            .collect()
    }

    fn picker_key(&mut self, ev: &KeyEvent, action: Option<Action>) {
        let Some(mut p) = self.picker.take() else {
            return;
        };
        let n = self.picker_entries(&p.filter).len();
        let ctrl = ev.modifiers.contains(KeyModifiers::CONTROL);
        match ev.code {
            KeyCode::Char('c') if ctrl => self.quit = true,
            KeyCode::Esc if !p.filter.is_empty() => {
                p.filter.clear();
                p.sel = 0;
                self.picker = Some(p);
            }
            KeyCode::Esc => {}
            KeyCode::Backspace => {
                p.filter.pop();
                p.sel = 0;
                self.picker = Some(p);
            }
            KeyCode::Up => {
                p.sel = p.sel.saturating_sub(1);
                self.picker = Some(p);
            }
            KeyCode::Down => {
                p.sel = (p.sel + 1).min(n.saturating_sub(1));
                self.picker = Some(p);
            }
            KeyCode::PageUp => {
                p.sel = p.sel.saturating_sub(10);
                self.picker = Some(p);
            }
            KeyCode::PageDown => {
                p.sel = (p.sel + 10).min(n.saturating_sub(1));
                self.picker = Some(p);
            }
            KeyCode::Home => {
                p.sel = 0;
                self.picker = Some(p);
            }
            KeyCode::End => {
                p.sel = n.saturating_sub(1);
                self.picker = Some(p);
            }
            KeyCode::Enter => match self.picker_entries(&p.filter).get(p.sel) {
                Some(&i) => {
                    self.select(i);
                    if self.entries[i].loaded.is_ok() {
                        self.start_run();
                    }
                }
                None => self.picker = Some(p),
            },
            KeyCode::Char('?') => {
                self.help = true;
                self.picker = Some(p);
            }
            KeyCode::Char(ch) if !ctrl => {
                p.filter.push(ch);
                p.sel = 0;
                self.picker = Some(p);
            }
            _ => {
                self.picker = Some(p);
                let _ = action;
            }
        }
    }

    // --- keys -------------------------------------------------------------------------

    pub fn on_key(&mut self, ev: KeyEvent) {
        let action = self.keymap.action(&ev);
        if self.help {
            // Any key closes help; q still quits.
            self.help = false;
            if action == Some(Action::Quit) {
                self.quit = true;
            }
            return;
        }
        if self.picker.is_some() {
            self.picker_key(&ev, action);
            return;
        }
        let Some(action) = action else {
            self.tab_key(&ev);
            return;
        };
        let nviews = self.views().len().max(1);
        match action {
            Action::Quit | Action::Back => self.quit = true,
            Action::Help => self.help = true,
            Action::OpenPicker => self.open_picker(),
            Action::NextView => {
                let v = self.view_mut();
                v.view = (v.view + 1) % nviews;
            }
            Action::PrevView => {
                let v = self.view_mut();
                v.view = (v.view + nviews - 1) % nviews;
            }
            Action::JumpView(k) => self.view_mut().view = k.min(nviews - 1),
            Action::Up => self.move_sel(-1),
            Action::Down => self.move_sel(1),
            Action::PageUp => self.move_sel(-10),
            Action::PageDown => self.move_sel(10),
            Action::Top => self.move_sel(isize::MIN / 2),
            Action::Bottom => self.move_sel(isize::MAX / 2),
            Action::Rerun => self.start_run(),
            Action::Activate => {
                let cmd = self.with_tab(|tab, v, ctx| tab.on_activate(v, ctx));
                self.apply(cmd);
            }
            Action::Cancel => match &self.running {
                Some(r) => {
                    r.job.cancel();
                    self.tabs[r.tab].tab.on_cancel();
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
            Action::NextTab | Action::PrevTab => {
                let n = self.tabs.len();
                let next = if action == Action::NextTab {
                    (self.active + 1) % n
                } else {
                    (self.active + n - 1) % n
                };
                self.switch_to(next);
                self.status = format!("{} tab", self.tab().title());
                if self.view().current.is_none() {
                    // Offer the scenarios of this tab.
                    self.open_picker();
                }
            }
        }
    }

    /// A key that is not global: the visible tab's, if it binds it.
    fn tab_key(&mut self, ev: &KeyEvent) {
        let mods = ev.modifiers - KeyModifiers::SHIFT;
        if !mods.is_empty() {
            return;
        }
        let keys = self.tabs[self.active].tab.keys();
        let Some(k) = keys.iter().find(|k| k.code == ev.code) else {
            // Another tab's key? Say where it belongs.
            if let Some((w, k)) = self.tabs.iter().find_map(|s| {
                s.tab
                    .keys()
                    .iter()
                    .find(|k| k.code == ev.code)
                    .map(|k| (s.tab.id(), k))
            }) {
                self.status = format!(
                    "{}: a {} tab key ([ and ] switch tabs)",
                    k.describe,
                    w.title()
                );
            }
            return;
        };
        let id = k.id;
        let cmd = self.with_tab(|tab, v, ctx| tab.on_key(id, v, ctx));
        self.apply(cmd);
    }

    /// Call the visible tab with its view state and context.
    fn with_tab(&mut self, f: impl FnOnce(&mut dyn Tab, &mut TabView, &Ctx) -> Cmd) -> Cmd {
        let slot = self.active;
        let r = self.record.then_some(self.record_dir.as_path());
        let Slot { tab, view } = &mut self.tabs[slot];
        let ctx = make_ctx(
            &self.entries,
            &self.running,
            r,
            &self.wake,
            slot,
            view.current,
        );
        f(tab.as_mut(), view, &ctx)
    }

    fn apply(&mut self, cmd: Cmd) {
        match cmd {
            Cmd::None => {}
            Cmd::Status(s) => self.status = s,
            Cmd::Run => self.start_run(),
            Cmd::RunEntry(i) => {
                // Stay on the view the user picked it from.
                let view = self.view().view;
                self.select(i);
                self.view_mut().view = view;
                self.start_run();
            }
            Cmd::Job(spec) => self.start_job(self.active, spec, true),
        }
    }
}

/// The context tab `slot` sees (built from the app's fields, so a tab and the entries can
/// be borrowed at once).
fn make_ctx<'a>(
    entries: &'a [Entry],
    running: &Option<Running>,
    record_dir: Option<&Path>,
    wake: &Arc<dyn Fn() + Send + Sync>,
    slot: usize,
    current: Option<usize>,
) -> Ctx<'a> {
    let record = record_dir.map(|dir| {
        let stem = current
            .and_then(|i| entries[i].path.file_stem())
            .map(|s| s.to_string_lossy().to_string());
        dir.join(format!("{}.rrd", stem.unwrap_or_else(|| "mxer".into())))
    });
    Ctx {
        entries,
        running: running
            .as_ref()
            .filter(|r| r.tab == slot)
            .map(Running::info),
        wake: wake.clone(),
        record,
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
