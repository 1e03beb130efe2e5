//! A monkey at the keyboard: seeded random key sequences (thousands of keys) driven through
//! the app state with ratatui's test backend, at 80×24 and at a tiny 20×5, switching tabs,
//! opening the picker and help, typing filters, starting, pausing and cancelling runs. No
//! panic, memory stays bounded, and `q` still quits at the end.

use std::path::PathBuf;
use std::time::Instant;

use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;

use mxer::rng::Rng;
use mxer::tui::App;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Resident memory of this process, bytes (Linux /proc; 0 elsewhere).
fn rss_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .nth(1)
                .and_then(|p| p.parse::<u64>().ok())
        })
        .map_or(0, |pages| pages * 4096)
}

/// The keys a user can press: every global and tab binding, plus keys nobody binds.
fn alphabet(app: &App) -> Vec<KeyCode> {
    let mut keys: Vec<KeyCode> = app.keymap.bindings.iter().map(|b| b.code).collect();
    for s in &app.tabs {
        keys.extend(s.tab.keys().iter().map(|k| k.code));
    }
    keys.extend([
        KeyCode::Backspace,
        KeyCode::Char('w'),
        KeyCode::Char(' '),
        KeyCode::Char('é'),
        KeyCode::F(5),
        KeyCode::Insert,
    ]);
    keys.retain(|k| *k != KeyCode::Char('q'));
    keys
}

fn monkey(seed: u64, w: u16, h: u16, presses: usize) {
    let mut app = mxer::app::tui_app(&root().join("scenarios"), None);
    let mut term = Terminal::new(TestBackend::new(w, h)).unwrap();
    let keys = alphabet(&app);
    let mut rng = Rng::seed(seed);
    let rss0 = rss_bytes();
    let t0 = Instant::now();
    let (mut runs, mut helps, mut pickers) = (0usize, 0usize, 0usize);
    let mut tabs_seen = std::collections::BTreeSet::new();
    for k in 0..presses {
        let (job_before, had_help, had_picker) = (
            app.running.as_ref().map(|r| r.started),
            app.help,
            app.picker.is_some(),
        );
        // Mostly random keys, with the keys that start, stop and leave things a little
        // more often, so that runs start and get cancelled and the picker gets left.
        let code = match rng.below(40) {
            0..=1 => KeyCode::Char('x'),
            2..=3 => KeyCode::Esc,
            4..=6 => KeyCode::Enter,
            7..=8 => KeyCode::Char('r'),
            9..=10 if app.picker.is_some() => KeyCode::Backspace,
            _ => keys[rng.below(keys.len() as u64) as usize],
        };
        app.on_key(KeyEvent::new(code, KeyModifiers::NONE));
        if app.quit {
            // Esc on the bare screen quits: start again, as a user would.
            app.quit = false;
        }
        let job_after = app.running.as_ref().map(|r| r.started);
        runs += (job_after.is_some() && job_after != job_before) as usize;
        helps += (!had_help && app.help) as usize;
        pickers += (!had_picker && app.picker.is_some()) as usize;
        tabs_seen.insert(app.active);
        app.poll_job();
        if k % 7 == 0 {
            term.draw(|f| mxer::tui::draw::draw(f, &app)).unwrap();
        }
        if k % 97 == 0 {
            app.tick();
        }
    }
    app.stop_running();
    term.draw(|f| mxer::tui::draw::draw(f, &app)).unwrap();
    let grew = rss_bytes().saturating_sub(rss0);
    assert!(
        grew < 1 << 30,
        "memory grew by {} MiB over {presses} keys",
        grew >> 20
    );
    // Whatever state it is in, the app still answers: Esc closes what is open (the help,
    // the picker's filter, the picker; in the picker `q` is a letter of the filter), then
    // `q` quits.
    for _ in 0..3 {
        if app.picker.is_none() && !app.help {
            break;
        }
        app.on_key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE));
    }
    assert!(
        app.picker.is_none() && !app.help,
        "Esc does not close the overlays"
    );
    app.on_key(KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE));
    if app.confirm_quit {
        // A job still runs: q asks first (its results would be lost); y answers.
        app.on_key(KeyEvent::new(KeyCode::Char('y'), KeyModifiers::NONE));
    }
    assert!(app.quit, "q does not quit");
    eprintln!(
        "monkey seed {seed} at {w}x{h}: {presses} keys in {:.1} s; {runs} runs started, \
         help {helps}×, picker {pickers}×, {} tabs",
        t0.elapsed().as_secs_f64(),
        tabs_seen.len()
    );
    // The monkey did what it is meant to: runs, overlays, every tab.
    assert!(
        runs >= 10 && helps >= 5 && pickers >= 5,
        "{runs} {helps} {pickers}"
    );
    assert_eq!(tabs_seen.len(), app.tabs.len());
}

#[test]
fn monkey_at_80x24() {
    for seed in [1, 2, 3] {
        monkey(seed, 80, 24, 2500);
    }
}

#[test]
fn monkey_at_20x5() {
    for seed in [4, 5] {
        monkey(seed, 20, 5, 2500);
    }
}
