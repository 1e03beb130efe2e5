//! The TUI seam: one [`Tab`] per workbench, in the manner of gitui's components. A tab
//! owns everything of its workbench (its results, live view, tab-local keys and settings,
//! its worker's side of a run); the [`App`](super::app::App) owns only what is global (the
//! picker, help, the running job, the status line, the record toggle) and the tabs, and
//! knows no workbench by name.
//!
//! A tab file implements [`Tab`] for its tab type and [`TabFor`] for its workbench type;
//! the app module then lists it (`crate::app::tabs`).

use std::any::Any;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use ratatui::layout::Rect;
use ratatui::Frame;

use crate::catalogue::{Member, Results, Scenario, WorkbenchId};
use crate::monitor::Monitor;
use crate::record::RecordOutcome;

/// A scenario file known to the picker.
pub struct Entry {
    pub path: PathBuf,
    pub loaded: Result<Scenario, crate::scenario::LoadError>,
}

impl Entry {
    pub fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default()
    }
    /// The typed scenario when this entry is a valid file of workbench `W`.
    pub fn scenario<W: Member>(&self) -> Option<&W::Scenario> {
        self.loaded.as_ref().ok().and_then(W::scenario)
    }
    /// The entry's workbench, if it loaded.
    pub fn workbench(&self) -> Option<WorkbenchId> {
        self.loaded.as_ref().ok().map(Scenario::workbench)
    }
}

/// Why a tab did not start a job; shown as the status line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum JobRefused {
    /// The app handed the tab a scenario of another workbench (an internal slip).
    #[error("internal error: not a {expected} scenario")]
    WrongWorkbench { expected: &'static str },
    /// The tab's changed settings do not validate.
    #[error("the changed settings are invalid: {violation} ({hint})")]
    InvalidSettings { violation: String, hint: String },
}

/// A tab-local key binding: shown in the help overlay's tab column and in the README.
#[derive(Clone, Copy, Debug)]
pub struct TabKey {
    pub code: KeyCode,
    /// How help shows the key, e.g. `+`.
    pub label: &'static str,
    /// The tab's own action id (the tab's constants).
    pub id: u16,
    pub describe: &'static str,
}

impl TabKey {
    pub const fn new(code: KeyCode, label: &'static str, id: u16, describe: &'static str) -> Self {
        Self {
            code,
            label,
            id,
            describe,
        }
    }
}

/// The per-tab view state the app keeps for every tab: the current entry, the view shown
/// and the selected row of each view.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TabView {
    /// Index into the app's entries of the scenario shown in this tab.
    pub current: Option<usize>,
    pub view: usize,
    /// Selected row per view.
    pub sel: Vec<usize>,
}

impl TabView {
    /// The selected row of view `k` (0 when none was chosen).
    pub fn sel(&self, k: usize) -> usize {
        self.sel.get(k).copied().unwrap_or(0)
    }
    pub fn set_sel(&mut self, k: usize, row: usize) {
        if self.sel.len() <= k {
            self.sel.resize(k + 1, 0);
        }
        self.sel[k] = row;
    }
}

/// What the app tells a tab about the world outside it.
pub struct Ctx<'a> {
    pub entries: &'a [Entry],
    /// A job of this tab is running (and whether it can pause).
    pub running: Option<RunningInfo>,
    /// Wake the event loop (for jobs a tab starts).
    pub wake: Arc<dyn Fn() + Send + Sync>,
    /// Where a run should be recorded (the record toggle is on), per entry.
    pub record: Option<PathBuf>,
}

impl Ctx<'_> {
    /// The entry shown in the tab.
    pub fn entry(&self, v: &TabView) -> Option<&Entry> {
        v.current.and_then(|i| self.entries.get(i))
    }
}

/// About the running job, for the tab that owns it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunningInfo {
    pub entry: Option<usize>,
    /// A batch job (no single entry's results).
    pub batch: bool,
}

/// What a worker hands back: results (none for a batch, whose output streams to the tab)
/// and, with the record toggle on, what became of the recording.
pub struct JobOut {
    pub results: Option<Results>,
    pub recorded: Option<RecordOutcome>,
}

/// The body of a worker: runs with a monitor (progress, cancel), returns its output.
pub type Work = Box<dyn FnOnce(&dyn Monitor) -> JobOut + Send>;

/// A job a tab wants run on a worker thread.
pub struct JobSpec {
    pub work: Work,
    /// First status message.
    pub message: String,
    /// The entry whose results it produces (None for a batch).
    pub entry: Option<usize>,
}

/// What a tab asks the app to do after a key.
pub enum Cmd {
    None,
    Status(String),
    /// Run the tab's current entry (`r`, or Enter).
    Run,
    /// Make entry `i` current (in this tab) and run it.
    RunEntry(usize),
    /// Start a tab-defined job (replacing any running one).
    Job(JobSpec),
    /// Ask the user for a line of text (the status line becomes `label: text`): every key
    /// goes to the prompt until Enter hands the text to [`Tab::on_text`] with `id`, or Esc
    /// drops it. Digits and letters are text there, not view or tab keys.
    Prompt {
        id: u16,
        label: String,
    },
}

/// One workbench tab.
pub trait Tab: Any {
    fn id(&self) -> WorkbenchId;
    /// The tab's views, in order (view bar, `Tab`, `1`-`9`).
    fn views(&self) -> &'static [&'static str];
    /// Tab-local keys (their own help column). They must not reuse a global key.
    fn keys(&self) -> &'static [TabKey] {
        &[]
    }
    /// Short hint for the bottom line, e.g. `s:sort`.
    fn hint(&self) -> &'static str {
        ""
    }
    /// Entry `entry` becomes current (`v.current` still holds the previous one); reset
    /// per-scenario state, preset selections.
    fn on_select(&mut self, _entry: usize, _v: &mut TabView, _ctx: &Ctx) {}
    /// The job that runs the current entry's scenario `s` (after the tab's own overrides).
    /// `Err` is shown as the status (e.g. "the changed settings are invalid: ...").
    fn run_job(&mut self, s: &Scenario, entry: usize, ctx: &Ctx) -> Result<JobSpec, JobRefused>;
    /// A tab-local key was pressed.
    fn on_key(&mut self, _id: u16, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        Cmd::None
    }
    /// The text of a [`Cmd::Prompt`] the tab asked for, after Enter.
    fn on_text(&mut self, _id: u16, _text: &str, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        Cmd::None
    }
    /// Enter: by default, run the current entry.
    fn on_activate(&mut self, _v: &mut TabView, _ctx: &Ctx) -> Cmd {
        Cmd::Run
    }
    /// Drain what the worker streamed; true when the screen needs a redraw.
    fn poll(&mut self) -> bool {
        false
    }
    /// The tab's job finished. `entry` is the entry it ran (None for a batch); drop results
    /// meant for an entry no longer current. Returns the status line.
    fn on_done(&mut self, out: JobOut, entry: Option<usize>, v: &TabView) -> String;
    /// The user cancelled the tab's job (release a pause, so it can stop).
    fn on_cancel(&mut self) {}
    /// Selectable rows in `view` (for clamping the selection).
    fn rows(&self, _view: usize, _ctx: &Ctx) -> usize {
        0
    }
    /// Extra text for the status line while the tab's job runs (simulated time, keys).
    fn status_extra(&self, _running: &RunningInfo) -> (String, String) {
        (String::new(), String::new())
    }
    /// The job is paused (shown in the status line).
    fn paused(&self) -> bool {
        false
    }
    fn draw(&self, f: &mut Frame, area: Rect, v: &TabView, ctx: &Ctx);
    /// While something moves (an animation, an operator rate), how often to call
    /// [`Tab::tick`]; `None` when idle, so the app blocks and uses no CPU.
    fn tick_interval(&self) -> Option<Duration> {
        None
    }
    /// Advance the animation; true when the screen needs a redraw.
    fn tick(&mut self) -> bool {
        false
    }
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

/// The tab of a registered workbench (implemented in the tab file).
pub trait TabFor {
    fn tab() -> Box<dyn Tab>;
}

/// The usual job of a tab: run `s` on its workbench, recording it when the toggle is on,
/// with every live message handed to `forward` on the worker thread (to stream into the
/// tab's channel, to pace, to pause).
pub fn standard_job<W: Member + crate::record::Record>(
    s: W::Scenario,
    entry: usize,
    record: Option<PathBuf>,
    mut forward: impl FnMut(&W::Live, &dyn Monitor) + Send + 'static,
) -> JobSpec {
    JobSpec {
        work: Box::new(move |m: &dyn Monitor| {
            let run = crate::record::run_recorded::<W>(
                &s,
                m,
                record.as_deref(),
                false,
                &mut |l: &W::Live| forward(l, m),
            );
            match run {
                Ok((r, recorded)) => JobOut {
                    results: Some(W::wrap_results(r)),
                    recorded,
                },
                Err(recorded) => JobOut {
                    results: None,
                    recorded: Some(recorded),
                },
            }
        }),
        message: "starting".into(),
        entry: Some(entry),
    }
}

/// The status after a run: done / cancelled / stopped, plus what became of the recording.
pub fn done_status(r: Option<&Results>, recorded: Option<&RecordOutcome>) -> String {
    let mut s = match r {
        Some(r) if r.cancelled() => "cancelled: results are partial".to_string(),
        _ => "done".to_string(),
    };
    if let Some(o) = recorded {
        s = format!("{s}; {o}");
    }
    s
}
