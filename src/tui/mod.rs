//! The terminal UI (ratatui + crossterm): one tab per available workbench, a scenario picker,
//! a status bar with a progress gauge, and a help overlay generated from the key map.
//!
//! The event loop blocks on one channel fed by an input thread (key presses, resizes) and
//! by the worker (progress, results), so it uses no CPU when nothing happens and redraws
//! only on events, at most ~10 times a second while a job reports progress. A tab that
//! animates or follows an operator asks for ticks (`Tab::tick_interval`) only while
//! something moves. The terminal is restored on exit, on error and on panic (ratatui's hook).

pub mod ahp_tab;
pub mod app;
pub mod capture_tab;
pub mod draw;
pub mod fuzzy;
pub mod joint_tab;
pub mod keys;
pub mod number;
pub mod quadtrap_tab;
pub mod scroll;
pub mod tab;
pub mod tether_tab;

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{self, Event, KeyEventKind};

pub use app::App;

/// Why the terminal UI stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum TuiError {
    #[error(
        "cannot open the terminal UI ({source})\n  hint: use `mxer run FILE` for a headless run"
    )]
    Open { source: std::io::Error },
    #[error("cannot start the input thread ({source})")]
    InputThread { source: std::io::Error },
    #[error("drawing failed ({source})")]
    Draw { source: std::io::Error },
    #[error("terminal input closed ({cause})")]
    InputClosed { cause: String },
}

enum Msg {
    Input(Event),
    Wake,
    InputClosed(String),
}

/// Open the TUI over the scenarios in `dir`, optionally starting on `initial`.
pub fn run(
    dir: &Path,
    initial: Option<PathBuf>,
    tabs: Vec<Box<dyn tab::Tab>>,
) -> Result<(), TuiError> {
    let mut app = App::new(dir, initial, tabs);
    let mut terminal = ratatui::try_init().map_err(|source| TuiError::Open { source })?;
    let result = event_loop(&mut terminal, &mut app);
    ratatui::restore();
    result
}

fn event_loop(terminal: &mut ratatui::DefaultTerminal, app: &mut App) -> Result<(), TuiError> {
    let (tx, rx) = channel::<Msg>();
    let input_tx = tx.clone();
    std::thread::Builder::new()
        .name("mxer-input".into())
        .spawn(move || loop {
            match event::read() {
                Ok(ev) => {
                    if input_tx.send(Msg::Input(ev)).is_err() {
                        break;
                    }
                }
                Err(e) => {
                    let _ = input_tx.send(Msg::InputClosed(e.to_string()));
                    break;
                }
            }
        })
        .map_err(|source| TuiError::InputThread { source })?;
    let wake_tx = std::sync::Mutex::new(tx);
    let wake: Arc<dyn Fn() + Send + Sync> = Arc::new(move || {
        if let Ok(t) = wake_tx.lock() {
            let _ = t.send(Msg::Wake);
        }
    });
    app.set_wake(wake);
    if app.view().current.is_some() && app.picker.is_none() {
        app.start_run();
    }
    const FRAME: Duration = Duration::from_millis(100);
    let mut last_draw = Instant::now() - FRAME;
    let mut dirty = true;
    loop {
        if dirty && (app.running.is_none() || last_draw.elapsed() >= FRAME) {
            terminal
                .draw(|f| draw::draw(f, app))
                .map_err(|source| TuiError::Draw { source })?;
            last_draw = Instant::now();
            dirty = false;
        }
        if app.quit {
            // Let a running job close its files (a recording in progress) before exiting.
            app.stop_running();
            return Ok(());
        }
        // Block until something happens; while a frame is pending, only until it is due;
        // while a job runs, at most half a second (the status line's clock and ETA tick);
        // while the tab animates, until its next tick.
        let tick = app.tick_interval();
        let wait = match (dirty, app.running.is_some(), tick) {
            (true, _, _) => Some(FRAME.saturating_sub(last_draw.elapsed())),
            (false, true, t) => Some(t.map_or(Duration::from_millis(500), |t| {
                t.min(Duration::from_millis(500))
            })),
            (false, false, t) => t,
        };
        let msg = match wait {
            Some(w) => match rx.recv_timeout(w) {
                Ok(m) => Some(m),
                Err(RecvTimeoutError::Timeout) => {
                    if tick.is_some() {
                        dirty |= app.tick();
                    }
                    dirty |= app.running.is_some();
                    None
                }
                Err(RecvTimeoutError::Disconnected) => return Ok(()),
            },
            None => match rx.recv() {
                Ok(m) => Some(m),
                Err(_) => return Ok(()),
            },
        };
        let Some(msg) = msg else { continue };
        for m in std::iter::once(msg).chain(rx.try_iter()) {
            match m {
                Msg::Input(Event::Key(k)) if k.kind != KeyEventKind::Release => {
                    app.on_key(k);
                    dirty = true;
                }
                Msg::Input(Event::Resize(..)) => dirty = true,
                Msg::Input(_) => {}
                Msg::Wake => dirty |= app.poll_job(),
                Msg::InputClosed(cause) => return Err(TuiError::InputClosed { cause }),
            }
        }
        if app.running.is_some() {
            dirty |= app.poll_job();
        }
        if std::mem::take(&mut app.worker_panicked) {
            // The panic hook left the alternate screen; take the terminal back.
            use ratatui::crossterm::{execute, terminal};
            let _ = terminal::enable_raw_mode();
            let _ = execute!(std::io::stdout(), terminal::EnterAlternateScreen);
            let _ = terminal.clear();
            dirty = true;
        }
    }
}
