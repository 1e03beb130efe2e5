//! Quad-trap workbench end to end on the seam: the headless tables of a fast shot and of the
//! design checks (insta snapshots in `snapshots/`, floats rounded by the renderer), and the
//! TUI tab's views after a run, at 80×24 and 120×40.

mod tui_common;
use tui_common::*;

use ratatui::crossterm::event::KeyCode;

use mxer::app::render;
use mxer::catalogue::WorkbenchId;
use mxer::monitor::NoMonitor;
use mxer::report::Format;
use mxer::tui::app::App;
use mxer::tui::quadtrap_tab::{QuadTrapTab, QUADTRAP_VIEWS};

fn app_on(file: &str) -> App {
    let mut app = mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join(format!("scenarios/{file}"))),
    );
    app.run_blocking();
    app
}

fn tab(app: &App) -> &QuadTrapTab {
    app.tab_as::<QuadTrapTab>().expect("the quad-trap tab")
}

#[test]
fn headless_quadtrap_tables() {
    for name in ["quadtrap_case1", "quadtrap_design_checks"] {
        let s = mxer::scenario::load(&root().join(format!("scenarios/{name}.ron"))).unwrap();
        assert_eq!(s.workbench(), WorkbenchId::QuadTrap);
        let r = mxer::catalogue::run(&s, &NoMonitor);
        assert!(
            r.failed_checks().is_empty(),
            "{name}: {:?}",
            r.failed_checks()
        );
        let t = render(&r, Format::Table);
        settings().bind(|| insta::assert_snapshot!(format!("run_{name}"), t));
        // JSON carries the same results at full precision.
        let j = render(&r, Format::Json);
        let v: serde_json::Value = serde_json::from_str(&j).unwrap();
        assert!(v.get("QuadTrap").is_some(), "JSON names the workbench");
    }
}

#[test]
fn tui_quadtrap_shot_views() {
    let mut app = app_on("quadtrap_case1.ron");
    assert_eq!(app.tab(), WorkbenchId::QuadTrap);
    let t = tab(&app);
    assert!(t.results.is_some(), "results arrived");
    // Frames every 10 ms over the 30 s record.
    assert!(t.frames.len() > 2900, "{} frames", t.frames.len());
    let (a, b) = t.window();
    assert!(a < b && t.frame >= a && t.frame <= b);
    for (k, view) in QUADTRAP_VIEWS.iter().enumerate().take(3) {
        app.view_mut().view = k;
        for (w, h) in [(80, 24), (120, 40)] {
            let name = format!("tui_quadtrap_{}_{}_{w}x{h}", k + 1, view.to_lowercase());
            settings().bind(|| insta::assert_snapshot!(name, screen(&app, w, h)));
        }
    }
    // Issue 18 item 13: the numbers at 80×24 are the 160-column ones rounded, none cut.
    for (k, view) in QUADTRAP_VIEWS.iter().enumerate() {
        app.view_mut().view = k;
        let bad = numbers_uncut(&screen(&app, 80, 24), &screen(&app, 160, 24));
        assert!(bad.is_empty(), "{view}: {bad:#?}");
    }
    // The tab's keys: step, play (ticks advance the frame), zoom.
    app.view_mut().view = 1;
    let f0 = tab(&app).frame;
    key(&mut app, KeyCode::Char('.'));
    assert_eq!(tab(&app).frame, f0 + 5);
    key(&mut app, KeyCode::Char(','));
    assert_eq!(tab(&app).frame, f0);
    key(&mut app, KeyCode::Char('p'));
    assert!(tab(&app).playing);
    assert!(app.tick_interval().is_some());
    let before = tab(&app).frame;
    app.tick();
    assert_eq!(tab(&app).frame, before + 1);
    key(&mut app, KeyCode::Char('p'));
    assert!(!tab(&app).playing && app.tick_interval().is_none());
    key(&mut app, KeyCode::Char('z'));
    assert!(tab(&app).whole_record);
}

#[test]
fn tui_quadtrap_design_view() {
    let mut app = app_on("quadtrap_design_checks.ron");
    app.view_mut().view = 4;
    for (w, h) in [(80, 24), (120, 40)] {
        settings().bind(|| {
            insta::assert_snapshot!(format!("tui_quadtrap_5_design_{w}x{h}"), screen(&app, w, h))
        });
    }
    let bad = numbers_uncut(&screen(&app, 80, 24), &screen(&app, 160, 24));
    assert!(bad.is_empty(), "Design: {bad:#?}");
    // Scrolling moves through the table, and says it can.
    let s0 = screen(&app, 120, 40);
    assert!(s0.contains("rows 1-") && s0.contains("j/k"), "{s0}");
    key(&mut app, KeyCode::Char('j'));
    assert_ne!(s0, screen(&app, 120, 40));
}
