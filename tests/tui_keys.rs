//! The TUI keeps its keys (issue 18, items 10-13): the picker moves with arrows and
//! Ctrl-n/Ctrl-p, keeps the tab keys, ranks fuzzy matches best first and does not swallow a
//! tab switch; quitting asks when results would be lost; cancelling says "cancelled:
//! results are partial" everywhere, never "done"; the status line shows one ETA and one
//! "x cancel"; table views scroll and say so; numbers are not cut at 80×24.

mod tui_common;
use tui_common::*;

use std::time::{Duration, Instant};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use mxer::catalogue::WorkbenchId;
use mxer::tui::app::App;
use mxer::tui::tether_tab::TetherTab;

fn ctrl(app: &mut App, c: char) {
    app.on_key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL));
}

fn typ(app: &mut App, s: &str) {
    for c in s.chars() {
        key(app, KeyCode::Char(c));
    }
}

fn sel(app: &App) -> usize {
    app.picker.as_ref().expect("the picker is open").sel
}

fn picker_app() -> App {
    let app = mxer::app::tui_app(&root().join("scenarios"), None);
    assert!(app.picker.is_some(), "no scenario given: the picker opens");
    app
}

fn on(file: &str) -> App {
    mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join("scenarios").join(file)),
    )
}

/// Poll the running job until `done` holds or `secs` pass.
fn poll_until(app: &mut App, secs: u64, done: impl Fn(&App) -> bool) {
    let t0 = Instant::now();
    while !done(app) && t0.elapsed() < Duration::from_secs(secs) {
        app.poll_job();
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn the_picker_moves_with_arrows_and_ctrl_n_p_and_letters_filter() {
    let mut app = picker_app();
    assert_eq!(sel(&app), 0);
    key(&mut app, KeyCode::Down);
    ctrl(&mut app, 'n');
    assert_eq!(sel(&app), 2);
    ctrl(&mut app, 'p');
    key(&mut app, KeyCode::Up);
    assert_eq!(sel(&app), 0);
    // Letters are the filter (as in fzf), `q` included; Ctrl-u clears it.
    typ(&mut app, "jq");
    assert!(!app.quit);
    assert_eq!(app.picker.as_ref().unwrap().filter, "jq");
    ctrl(&mut app, 'u');
    assert_eq!(app.picker.as_ref().unwrap().filter, "");
}

#[test]
fn tab_keys_switch_tabs_with_the_picker_open() {
    let mut app = picker_app();
    let first = app.active;
    for k in 1..=3 {
        key(&mut app, KeyCode::Char(']'));
        assert_eq!(app.active, (first + k) % app.tabs.len(), "`]` #{k}");
        let p = app.picker.as_ref().expect("the picker follows the tab");
        assert_eq!(p.filter, "", "`]` became filter text");
    }
    key(&mut app, KeyCode::Char('['));
    assert_eq!(app.active, (first + 2) % app.tabs.len());
    // The picker lists the visible tab's scenarios first.
    let s = screen(&app, 80, 24);
    let tab = app.tab().title();
    let first_group = s.lines().find(|l| l.contains("── ")).unwrap_or("");
    assert!(first_group.contains(tab), "{tab} first\n{s}");
}

#[test]
fn opening_the_picker_on_an_empty_tab_does_not_swallow_the_next_switch() {
    let mut app = on("ahp_leader_example.ron");
    assert!(app.picker.is_none());
    key(&mut app, KeyCode::Char(']'));
    assert_eq!(app.tab(), WorkbenchId::Tether);
    assert!(app.picker.is_some(), "the empty tab offers its scenarios");
    key(&mut app, KeyCode::Char(']'));
    assert_eq!(
        app.tab(),
        WorkbenchId::Capture,
        "the second `]` was swallowed"
    );
}

#[test]
fn the_fuzzy_filter_ranks_rma_first_and_enter_runs_it() {
    let mut app = picker_app();
    typ(&mut app, "rma");
    let rows = app.picker_entries("rma");
    let names: Vec<String> = rows.iter().map(|&i| app.entries[i].file_name()).collect();
    assert_eq!(names[0], "rma.ron", "{names:?}");
    assert!(names.contains(&"case2_rma_convergence.ron".to_string()));
    // Fuzzy: the letters in order, not only a substring.
    let qt = app.picker_entries("qtcase1");
    assert_eq!(app.entries[qt[0]].file_name(), "quadtrap_case1.ron");
    key(&mut app, KeyCode::Enter);
    assert_eq!(app.current_entry().unwrap().file_name(), "rma.ron");
    assert!(app.running.is_some(), "Enter runs it");
    // Item 11: cancelling a tether case is "cancelled: results are partial", never
    // "done", and the validation table says cancelled, not "not run".
    key(&mut app, KeyCode::Char('x'));
    assert!(app.status.contains("partial"), "{}", app.status);
    app.wait_blocking();
    assert!(
        app.status.starts_with("cancelled: results are partial"),
        "{}",
        app.status
    );
    assert!(!app.status.contains("done"), "{}", app.status);
    let entry = app.view().current.unwrap();
    assert!(app
        .tab_as::<TetherTab>()
        .unwrap()
        .cancelled
        .contains(&entry));
    key(&mut app, KeyCode::Char('4'));
    let s = screen(&app, 80, 24);
    let row = s.lines().find(|l| l.contains("▶rma")).expect("rma's row");
    assert!(row.contains("cancelled"), "{s}");
    assert!(s.contains("cancelled: results are partial"), "{s}");
}

#[test]
fn quitting_asks_only_when_results_would_be_lost() {
    // Nothing to lose: Esc on the bare screen and q quit at once.
    let mut app = on("ahp_leader_example.ron");
    key(&mut app, KeyCode::Esc);
    assert!(app.quit);
    let mut app = on("ahp_leader_example.ron");
    key(&mut app, KeyCode::Char('q'));
    assert!(app.quit);
    // With results: Esc asks, any other key stays, y quits.
    let mut app = on("ahp_leader_example.ron");
    app.run_blocking();
    key(&mut app, KeyCode::Esc);
    assert!(!app.quit && app.confirm_quit);
    let s = screen(&app, 80, 24);
    assert!(s.contains("lose the results of AHP"), "{s}");
    key(&mut app, KeyCode::Char('j'));
    assert!(!app.quit && !app.confirm_quit);
    key(&mut app, KeyCode::Esc);
    key(&mut app, KeyCode::Char('y'));
    assert!(app.quit);
    // q quits a finished session at once (gitui, yazi), but asks while a job runs.
    let mut app = on("rma.ron");
    app.start_run();
    key(&mut app, KeyCode::Char('q'));
    assert!(!app.quit && app.confirm_quit, "{}", app.status);
    key(&mut app, KeyCode::Char('q'));
    assert!(app.quit);
    app.stop_running();
}

#[test]
fn capture_shows_one_eta_and_one_cancel_and_cancel_is_partial() {
    let mut app = on("capture_quick.ron");
    app.start_run();
    poll_until(&mut app, 60, |a| {
        a.running
            .as_ref()
            .is_some_and(|r| r.progress.fraction > 0.02 && r.progress.fraction < 0.9)
    });
    for (w, h) in [(80, 24), (120, 40)] {
        let s = screen(&app, w, h);
        let status = s.lines().rev().nth(1).unwrap();
        assert!(status.matches("ETA").count() <= 1, "{status}");
        assert!(status.matches("x cancel").count() <= 1, "{status}");
        if w == 120 {
            assert_eq!(status.matches("ETA").count(), 1, "{status}");
            assert_eq!(status.matches("x cancel").count(), 1, "{status}");
        }
    }
    key(&mut app, KeyCode::Char('x'));
    app.wait_blocking();
    assert!(
        app.status.starts_with("cancelled: results are partial"),
        "{}",
        app.status
    );
}

#[test]
fn ahp_tables_scroll_with_the_same_keys_and_numbers_are_not_cut() {
    let mut app = on("ahp_capture_trade_study.ron");
    app.run_blocking();
    // The concept table (22 rows) at 80×24: a scrollbar tag, then G reaches the last row.
    key(&mut app, KeyCode::Char('2'));
    let s = screen(&app, 80, 24);
    assert!(s.contains("rows 1-"), "{s}");
    key(&mut app, KeyCode::Char('G'));
    let s = screen(&app, 80, 24);
    assert!(s.contains("-22 of 22"), "{s}");
    key(&mut app, KeyCode::PageUp);
    key(&mut app, KeyCode::Char('g'));
    assert!(screen(&app, 80, 24).contains("rows 1-"));
    // Every view: the numbers at 80×24 are the 160-column ones rounded, none cut.
    for k in 0..app.views().len() {
        app.view_mut().view = k;
        let bad = numbers_uncut(&screen(&app, 80, 24), &screen(&app, 160, 24));
        assert!(bad.is_empty(), "AHP view {}: {bad:#?}", k + 1);
    }
}

#[test]
fn the_top_line_never_cuts_the_scenario_name() {
    let mut app = on("case2_rma_convergence.ron");
    key(&mut app, KeyCode::Esc);
    let s = screen(&app, 80, 24);
    let top = s.lines().next().unwrap();
    assert!(
        top.contains("case2_rma_convergence")
            || top.contains(app.current_entry().unwrap().loaded.as_ref().unwrap().name()),
        "{top}"
    );
}

#[test]
fn the_number_check_catches_a_cut_exponent_and_a_cut_decimal() {
    // The check itself: it fails on what issue 18 saw at 80×24.
    let wide = "│ |H−H0|/|H0| -1.00e-12 │ elastic 15.14 s │";
    assert!(!numbers_uncut("│ |H−H0|/|H0| -1.00e-1│", wide).is_empty());
    assert!(!numbers_uncut("│ elastic 15.│", wide).is_empty());
    assert!(numbers_uncut("│ |H−H0|/|H0| -1.0e-12 │ elastic 15.1 s│", wide).is_empty());
}

#[test]
fn tether_views_keep_their_numbers_at_80x24() {
    let mut app = on("steady_rotation.ron");
    app.run_blocking();
    for k in 0..app.views().len() {
        app.view_mut().view = k;
        let narrow = screen(&app, 80, 24);
        let bad = numbers_uncut(&narrow, &screen(&app, 160, 24));
        assert!(bad.is_empty(), "Tether view {}: {bad:#?}\n{narrow}", k + 1);
    }
    // The live charts label time with its unit.
    app.view_mut().view = 1;
    assert!(
        screen(&app, 80, 24).contains(" s│"),
        "{}",
        screen(&app, 80, 24)
    );
}
