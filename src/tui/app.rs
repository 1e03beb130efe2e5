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
use crate::jobs::{Job, JobEvent, Progress};
use crate::scenario;

pub use super::tab::JobOut;

/// A tab and the view state the app keeps for it.
pub struct Slot {
    pub tab: Box<dyn Tab>,
    pub view: TabView,
    /// A run of this tab has finished: quitting would lose its results.
    pub ran: bool,
}

/// The running job.
pub struct Running {
    pub job: Job<JobOut>,
    /// The tab (index) and entry the job belongs to (the user may switch tabs meanwhile).
    pub tab: usize,
    pub entry: Option<usize>,
    /// Phase, fraction, ETA (paused time excluded), cancelled.
    pub progress: Progress,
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
    /// The user asked to quit while results would be lost: the status line asks, and the
    /// next key answers (y, q or Enter quits; anything else stays).
    pub confirm_quit: bool,
    /// A line of text a tab asked for ([`Cmd::Prompt`]): it takes every key until Enter or
    /// Esc.
    pub prompt: Option<Prompt>,
    /// Set when a worker panicked: the panic hook restored the terminal, so the event loop
    /// must take it back (raw mode, alternate screen) before the next frame.
    pub worker_panicked: bool,
    /// Called whenever a worker has news (the event loop's wake-up); tests use a no-op.
    wake: Arc<dyn Fn() + Send + Sync>,
}

/// A text prompt on the status line: the tab that asked, its id for the answer, the label
/// and the text typed so far.
pub struct Prompt {
    pub tab: usize,
    pub id: u16,
    pub label: String,
    pub text: String,
}

impl Prompt {
    /// What the status line shows: `label: text_`.
    pub fn line(&self) -> String {
        format!("{}: {}_  (Enter: go · Esc: drop)", self.label, self.text)
    }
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
                ran: false,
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
            confirm_quit: false,
            prompt: None,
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
        let Slot { tab, view, .. } = &mut self.tabs[slot];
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
            progress: Progress::new(&message),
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
            let (slot, entry, cancelled) = (r.tab, r.entry, r.progress.cancelled);
            let res = r.job.wait();
            self.tabs[slot].tab.poll();
            match res {
                Ok(out) => self.finish(slot, entry, out, cancelled),
                Err(e) => self.status = format!("internal error: {e}"),
            }
        }
    }

    /// The job of tab `slot` ended; `cancelled` when the user cancelled it (whatever the
    /// engine says, its results are then partial: the status says so, never "done").
    fn finish(&mut self, slot: usize, entry: Option<usize>, out: JobOut, cancelled: bool) {
        let s = &mut self.tabs[slot];
        s.ran = true;
        let status = s.tab.on_done(out, entry, &s.view);
        self.status = if cancelled {
            crate::jobs::cancelled_status(&status)
        } else {
            status
        };
    }

    /// Drain worker events; returns whether anything changed (so the screen needs a redraw).
    pub fn poll_job(&mut self) -> bool {
        let mut changed = false;
        for s in &mut self.tabs {
            changed |= s.tab.poll();
        }
        let paused = self
            .running
            .as_ref()
            .is_some_and(|r| self.tabs[r.tab].tab.paused());
        let Some(r) = &mut self.running else {
            return changed;
        };
        r.progress.set_paused(paused, Instant::now());
        let mut done = None;
        while let Ok(ev) = r.job.events.try_recv() {
            changed = true;
            match ev {
                JobEvent::Progress { fraction, message } => {
                    r.progress.update(fraction, &message, Instant::now());
                }
                JobEvent::Done(res) => done = Some(Ok(res)),
                JobEvent::Failed(m) => done = Some(Err(m)),
            }
        }
        match done {
            Some(Ok(out)) => {
                let (slot, entry, cancelled) = (r.tab, r.entry, r.progress.cancelled);
                self.running = None;
                self.tabs[slot].tab.poll();
                // Results go to the tab (and entry) that started the job.
                self.finish(slot, entry, out, cancelled);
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

    /// The picker's rows for `filter`. With no filter: the visible tab's scenarios first,
    /// then the other workbenches' in tab order, then the files that do not load; each group
    /// under its header. With a filter: the entries it matches fuzzily ([`super::fuzzy`]),
    /// best first, with no headers; a match in the file name ranks above one only in the
    /// description, name or workbench.
    pub fn picker_rows(&self, filter: &str) -> Vec<PickerRow> {
        let mut order: Vec<Option<WorkbenchId>> = vec![Some(self.tab())];
        order.extend(
            WorkbenchId::ALL
                .iter()
                .filter(|w| **w != self.tab())
                .map(|w| Some(*w)),
        );
        order.push(None);
        let group = |i: usize| {
            let w = self.entries[i].workbench();
            order.iter().position(|g| *g == w).unwrap_or(order.len())
        };
        if filter.trim().is_empty() {
            let mut rows = Vec::new();
            for (k, g) in order.iter().enumerate() {
                let members: Vec<usize> =
                    (0..self.entries.len()).filter(|&i| group(i) == k).collect();
                if !members.is_empty() {
                    rows.push(PickerRow::Header(*g));
                    rows.extend(members.into_iter().map(PickerRow::Entry));
                }
            }
            return rows;
        }
        const IN_NAME_FIRST: i64 = 1000;
        let mut ranked: Vec<(i64, usize, usize)> = (0..self.entries.len())
            .filter_map(|i| {
                let e = &self.entries[i];
                let stem = e
                    .path
                    .file_stem()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_default();
                let by_name = super::fuzzy::score(filter, &stem).map(|s| s + IN_NAME_FIRST);
                let desc = e
                    .loaded
                    .as_ref()
                    .map(|s| format!("{} {} {}", s.description(), s.name(), s.workbench().title()))
                    .unwrap_or_else(|_| "invalid".into());
                let by_desc = super::fuzzy::score(filter, &desc);
                let best = by_name.max(by_desc)?;
                Some((best, group(i), i))
            })
            .collect();
        ranked.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        ranked.into_iter().map(|r| PickerRow::Entry(r.2)).collect()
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

    /// A key while the picker is open. As in fzf and gitui's finder: typed characters
    /// filter; ↑/↓, Ctrl-p/Ctrl-n (and Ctrl-k/Ctrl-j), PgUp/PgDn, Home/End move; Enter runs;
    /// Ctrl-u clears the filter; Esc clears it, then closes the picker; `[` and `]` still
    /// switch tabs (the picker follows); `?` is help; Ctrl-C quits.
    fn picker_key(&mut self, ev: &KeyEvent) {
        let Some(mut p) = self.picker.take() else {
            return;
        };
        let n = self.picker_entries(&p.filter).len();
        let ctrl = ev.modifiers.contains(KeyModifiers::CONTROL);
        let last = n.saturating_sub(1);
        match ev.code {
            KeyCode::Char('c') if ctrl => self.quit = true,
            KeyCode::Char('u') if ctrl => {
                p.filter.clear();
                p.sel = 0;
            }
            KeyCode::Esc if !p.filter.is_empty() => {
                p.filter.clear();
                p.sel = 0;
            }
            KeyCode::Esc => {
                self.status = "picker closed: o opens it, q quits".into();
                return;
            }
            KeyCode::Backspace => {
                p.filter.pop();
                p.sel = 0;
            }
            KeyCode::Up => p.sel = p.sel.saturating_sub(1),
            KeyCode::Char('p' | 'k') if ctrl => p.sel = p.sel.saturating_sub(1),
            KeyCode::Down => p.sel = (p.sel + 1).min(last),
            KeyCode::Char('n' | 'j') if ctrl => p.sel = (p.sel + 1).min(last),
            KeyCode::PageUp => p.sel = p.sel.saturating_sub(10),
            KeyCode::PageDown => p.sel = (p.sel + 10).min(last),
            KeyCode::Home => p.sel = 0,
            KeyCode::End => p.sel = last,
            KeyCode::Char(c @ (']' | '[')) if !ctrl => {
                self.step_tab(if c == ']' { 1 } else { -1 });
                let rows = self.picker_entries(&p.filter);
                p.sel = match self.view().current {
                    Some(cur) => rows.iter().position(|&i| i == cur).unwrap_or(0),
                    None => 0,
                };
            }
            KeyCode::Enter => {
                if let Some(&i) = self.picker_entries(&p.filter).get(p.sel) {
                    self.select(i);
                    if self.entries[i].loaded.is_ok() {
                        self.start_run();
                    }
                    return;
                }
            }
            KeyCode::Char('?') => self.help = true,
            KeyCode::Char(ch) if !ctrl => {
                p.filter.push(ch);
                p.sel = 0;
            }
            _ => {}
        }
        if !self.quit {
            self.picker = Some(p);
        }
    }

    /// Move `delta` tabs (wrapping).
    fn step_tab(&mut self, delta: isize) {
        let n = self.tabs.len() as isize;
        let next = (self.active as isize + delta).rem_euclid(n) as usize;
        self.switch_to(next);
        self.status = format!("{} tab", self.tab().title());
    }

    /// The tabs whose results quitting would lose (a finished or running run).
    pub fn would_lose(&self) -> Vec<&'static str> {
        let running = self.running.as_ref().map(|r| r.tab);
        self.tabs
            .iter()
            .enumerate()
            .filter(|(k, s)| s.ran || running == Some(*k))
            .map(|(_, s)| s.tab.id().title())
            .collect()
    }

    /// Quit now, or ask first when `ask` (the status line asks; see `confirm_quit`).
    fn quit_or_ask(&mut self, ask: bool) {
        if !ask {
            self.quit = true;
            return;
        }
        self.confirm_quit = true;
        let running = if self.running.is_some() {
            "stop the running job and "
        } else {
            ""
        };
        self.status = format!(
            "quit, {running}lose the results of {}? y/q/Enter quits, any other key stays",
            self.would_lose().join(", ")
        );
    }

    // --- keys -------------------------------------------------------------------------

    pub fn on_key(&mut self, ev: KeyEvent) {
        let action = self.keymap.action(&ev);
        let ctrl_c = ev.modifiers.contains(KeyModifiers::CONTROL) && ev.code == KeyCode::Char('c');
        if ctrl_c {
            self.quit = true;
            return;
        }
        if std::mem::take(&mut self.confirm_quit) {
            if matches!(ev.code, KeyCode::Char('y' | 'Y' | 'q') | KeyCode::Enter) {
                self.quit = true;
            } else {
                self.status = "not quitting".into();
            }
            return;
        }
        if self.prompt.is_some() {
            self.prompt_key(&ev);
            return;
        }
        if self.help {
            // Any key closes help; q still quits.
            self.help = false;
            if action == Some(Action::Quit) {
                self.quit = true;
            }
            return;
        }
        if self.picker.is_some() {
            self.picker_key(&ev);
            return;
        }
        let Some(action) = action else {
            self.tab_key(&ev);
            return;
        };
        let nviews = self.views().len().max(1);
        match action {
            // q quits at once, as in gitui and yazi, unless a job is running; Esc (which
            // also closes overlays, so it is pressed twice by habit) asks whenever results
            // would be lost.
            Action::Quit => self.quit_or_ask(self.running.is_some()),
            Action::Back => self.quit_or_ask(!self.would_lose().is_empty()),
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
            Action::Cancel => match &mut self.running {
                Some(r) => {
                    r.job.cancel();
                    r.progress.cancelled = true;
                    self.tabs[r.tab].tab.on_cancel();
                    self.status = "cancelling: results will be partial".into();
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
                self.step_tab(if action == Action::NextTab { 1 } else { -1 });
                if self.view().current.is_none() {
                    // Offer the scenarios of this tab (the picker keeps `[` and `]`).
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
        let Slot { tab, view, .. } = &mut self.tabs[slot];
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
            Cmd::Prompt { id, label } => {
                self.prompt = Some(Prompt {
                    tab: self.active,
                    id,
                    label,
                    text: String::new(),
                });
            }
        }
    }

    /// A key while a prompt is open: text, Backspace, Enter (hand it to the tab that asked)
    /// or Esc (drop it).
    fn prompt_key(&mut self, ev: &KeyEvent) {
        let Some(p) = &mut self.prompt else {
            return;
        };
        match ev.code {
            KeyCode::Char(c) if !ev.modifiers.contains(KeyModifiers::CONTROL) => p.text.push(c),
            KeyCode::Backspace => {
                p.text.pop();
            }
            KeyCode::Esc => {
                self.prompt = None;
                self.status = "prompt dropped".into();
            }
            KeyCode::Enter => {
                let Some(p) = self.prompt.take() else {
                    return;
                };
                if p.tab != self.active {
                    return;
                }
                let cmd = self.with_tab(|tab, v, ctx| tab.on_text(p.id, &p.text, v, ctx));
                self.apply(cmd);
            }
            _ => {}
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
