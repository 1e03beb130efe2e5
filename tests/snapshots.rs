//! Snapshots (insta, stored in top-level `snapshots/`): the headless `run` tables and the
//! TUI screens rendered on ratatui's `TestBackend` at 80×24 and 120×40. Floats in these
//! outputs are rounded on purpose by the renderers (4 decimals for weights and totals).

mod tui_common;
use tui_common::*;

use ratatui::crossterm::event::KeyCode;

use mxer::app::render;
use mxer::catalogue::WorkbenchId;
use mxer::monitor::NoMonitor;
use mxer::report::Format;
use mxer::tether::{TetherBench, TetherScenario};
use mxer::tui::ahp_tab::{AhpTab, AHP_VIEWS};
use mxer::tui::app::App;
use mxer::tui::tether_tab::TetherTab;

fn ahp(app: &App) -> &AhpTab {
    app.tab_as::<AhpTab>().expect("the AHP tab")
}

fn tether(app: &App) -> &TetherTab {
    app.tab_as::<TetherTab>().expect("the tether tab")
}

/// The tether tab's scenario for its next run: the file's, with the tab's overrides.
fn tether_scenario(app: &App) -> TetherScenario {
    let file = app
        .current_entry()
        .and_then(|e| e.scenario::<TetherBench>())
        .expect("a tether scenario");
    tether(app).overrides.apply(file)
}

fn study_app() -> App {
    let mut app = mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join("scenarios/ahp_capture_trade_study.ron")),
    );
    app.run_blocking();
    app
}

#[test]
fn headless_tables() {
    for name in ["ahp_capture_trade_study", "ahp_leader_example"] {
        let s = mxer::scenario::load(&root().join(format!("scenarios/{name}.ron"))).unwrap();
        let r = mxer::catalogue::run(&s, &NoMonitor);
        settings()
            .bind(|| insta::assert_snapshot!(format!("run_{name}"), render(&r, Format::Table)));
    }
}

#[test]
fn tui_every_ahp_view_at_two_sizes() {
    let mut app = study_app();
    for (k, view) in AHP_VIEWS.iter().enumerate() {
        app.view_mut().view = k;
        for (w, h) in [(80, 24), (120, 40)] {
            let name = format!("tui_ahp_{}_{}_{w}x{h}", k + 1, view.to_lowercase());
            settings().bind(|| insta::assert_snapshot!(name, screen(&app, w, h)));
        }
    }
}

#[test]
fn tui_overlays_and_navigation() {
    let mut app = mxer::app::tui_app(&root().join("scenarios"), None);
    // No scenario given: the picker is open.
    assert!(app.picker.is_some());
    settings().bind(|| insta::assert_snapshot!("tui_picker_80x24", screen(&app, 80, 24)));
    key(&mut app, KeyCode::Char('?'));
    assert!(app.help);
    settings().bind(|| insta::assert_snapshot!("tui_help_80x24", screen(&app, 80, 24)));
    // Every action in the key map, and every key of the visible tab, appears in the help.
    let help = screen(&app, 80, 24);
    for b in &app.keymap.bindings {
        assert!(
            help.contains(b.action.describe()),
            "help lacks {:?}",
            b.action
        );
    }
    for k in app.tabs[app.active].tab.keys() {
        assert!(help.contains(k.describe), "help lacks {}", k.describe);
    }
    key(&mut app, KeyCode::Esc);
    assert!(!app.help && app.picker.is_some());
}

#[test]
fn tui_keys_drive_the_views() {
    let mut app = study_app();
    key(&mut app, KeyCode::Tab);
    assert_eq!(app.view().view, 1);
    key(&mut app, KeyCode::Char('h'));
    assert_eq!(app.view().view, 0);
    key(&mut app, KeyCode::Char('6'));
    assert_eq!(app.view().view, 5);
    // In the genealogy, move to the Quadra-Trap and press Enter: the concept table opens
    // with it selected.
    let a = ahp(&app).results.as_ref().expect("AHP results");
    let row = a
        .genealogy
        .as_ref()
        .unwrap()
        .tree
        .iter()
        .position(|t| t.name == "Quadra-Trap")
        .unwrap();
    for _ in 0..row {
        key(&mut app, KeyCode::Char('j'));
    }
    key(&mut app, KeyCode::Enter);
    assert_eq!(app.view().view, 1);
    let order = ahp(&app).concept_order();
    let a = ahp(&app).results.as_ref().expect("AHP results");
    assert_eq!(a.concepts[order[app.view().sel(1)]].name, "quad trap");
    // Sorting cycles through the methods, the printed totals and names.
    let before = ahp(&app).sort;
    for _ in 0..5 {
        key(&mut app, KeyCode::Char('s'));
    }
    assert_eq!(ahp(&app).sort, before);
    key(&mut app, KeyCode::Char('q'));
    assert!(app.quit);
}

/// The README's key tables list every global action and every tab's keys (help is
/// generated from the key maps; the README is written by hand, so this keeps them in step).
#[test]
fn readme_lists_every_key_action() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let mut lines = mxer::tui::keys::KeyMap::default().help_lines();
    for tab in mxer::app::tabs() {
        lines.extend(mxer::tui::keys::tab_help_lines(tab.keys()));
    }
    for (keys, what) in lines {
        // The README row: every key in backticks, then the action, e.g. | `Tab` `→` `l` | next view |
        let cell = if keys == "1-9" {
            "`1`-`9`".to_string()
        } else {
            keys.split(' ')
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let row = format!("| {cell} | {what} |");
        assert!(
            readme.contains(&row),
            "README key table lacks the row {row:?}"
        );
    }
}

#[test]
fn headless_tether_tables() {
    for name in ["steady_rotation", "case1_string"] {
        let s = mxer::scenario::load(&root().join(format!("scenarios/{name}.ron"))).unwrap();
        let r = mxer::catalogue::run(&s, &NoMonitor);
        assert!(
            r.failed_checks().is_empty(),
            "{name}: {:?}",
            r.failed_checks()
        );
        settings()
            .bind(|| insta::assert_snapshot!(format!("run_{name}"), render(&r, Format::Table)));
    }
}

fn tether_app(file: &str) -> App {
    mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join(format!("scenarios/{file}"))),
    )
}

#[test]
fn tui_tether_setup_before_a_run() {
    let app = tether_app("rma.ron");
    assert_eq!(app.tab(), WorkbenchId::Tether);
    for (w, h) in [(80, 24), (160, 48)] {
        settings().bind(|| {
            insta::assert_snapshot!(format!("tui_tether_1_setup_{w}x{h}"), screen(&app, w, h))
        });
    }
}

#[test]
fn tui_tether_live_shape_and_validation_after_a_run() {
    let mut app = tether_app("steady_rotation.ron");
    app.run_blocking();
    assert!(!tether(&app).live.rows.is_empty() && tether(&app).live.shape.is_some());
    for (k, view) in ["live", "shape", "validation"].iter().enumerate() {
        app.view_mut().view = k + 1;
        for (w, h) in [(80, 24), (160, 48)] {
            settings().bind(|| {
                insta::assert_snapshot!(
                    format!("tui_tether_{}_{view}_{w}x{h}", k + 2),
                    screen(&app, w, h)
                )
            });
        }
    }
}

#[test]
fn tui_tether_keys_change_the_next_run_only() {
    let mut app = tether_app("case5c.ron");
    let base = tether_scenario(&app);
    key(&mut app, KeyCode::Char('n'));
    key(&mut app, KeyCode::Char('i'));
    key(&mut app, KeyCode::Char('T'));
    let s = tether_scenario(&app);
    assert_eq!(s.model.nodes - 1, 2 * (base.model.nodes - 1));
    assert_ne!(s.integrator.method, base.integrator.method);
    assert_eq!(s.duration_s, base.duration_s / 2.0);
    // The file's scenario is untouched.
    assert_eq!(
        app.current_entry()
            .unwrap()
            .scenario::<TetherBench>()
            .unwrap(),
        &base
    );
    // Doubling Δt until it passes the explicit bound turns the setup's CFL line into a warning.
    let mut app = tether_app("case5c.ron");
    let stable = mxer::tether::cfl_estimate(&base)
        .stable_dt_s
        .expect("RK4 has a bound");
    while tether_scenario(&app).integrator.dt_s <= stable {
        key(&mut app, KeyCode::Char('d'));
    }
    let scr = screen(&app, 120, 40);
    assert!(scr.contains("EXCEEDS"), "{scr}");
    assert!(mxer::tether::cfl_estimate(&tether_scenario(&app)).exceeds);
}

/// A run finishes into the tab that started it, even when the user has moved on.
#[test]
fn results_land_in_the_tab_that_ran_them() {
    let mut app = mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join("scenarios/ahp_leader_example.ron")),
    );
    app.start_run();
    key(&mut app, KeyCode::Char(']'));
    assert_eq!(app.tab(), WorkbenchId::Tether);
    let t0 = std::time::Instant::now();
    while app.running.is_some() && t0.elapsed() < std::time::Duration::from_secs(30) {
        app.poll_job();
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert!(
        tether(&app).results.is_none(),
        "the tether tab got no AHP results"
    );
    key(&mut app, KeyCode::Esc); // close the tether tab's picker
    key(&mut app, KeyCode::Char('['));
    assert_eq!(app.tab(), WorkbenchId::Ahp);
    assert!(ahp(&app).results.is_some());
}
