//! The capture tab after a whole quick campaign: every view draws at 80×24 and 120×40, and
//! the survey view (section C Fig. 4) shows each surveyed sample's EOP distance and its CAP
//! distance rebuilt from the path beside the campaign's, as the results hold them.

mod tui_common;
use tui_common::*;

use mxer::catalogue::WorkbenchId;
use mxer::tui::capture_tab::{CaptureTab, CAPTURE_VIEWS};

#[test]
fn tui_capture_views_after_a_campaign() {
    let mut app = mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join("scenarios/capture_quick.ron")),
    );
    app.run_blocking();
    assert_eq!(app.tab(), WorkbenchId::Capture);
    let r = app
        .tab_as::<CaptureTab>()
        .and_then(|t| t.results.clone())
        .expect("results arrived");
    assert_eq!(r.tip_paths.len(), 12, "the survey flies 12 samples");
    for (k, view) in CAPTURE_VIEWS.iter().enumerate() {
        app.view_mut().view = k;
        for (w, h) in [(80, 24), (120, 40)] {
            let s = screen(&app, w, h);
            assert!(s.contains(view), "{view} at {w}x{h}: tab bar\n{s}");
            assert!(
                !s.contains("yet ("),
                "{view} at {w}x{h}: a view still waits\n{s}"
            );
        }
    }
    // Issue 18 item 13: at 80×24 every number is the 160-column one rounded, none cut (the
    // event table's "15." for 15.14 s).
    for (k, view) in CAPTURE_VIEWS.iter().enumerate() {
        app.view_mut().view = k;
        let bad = numbers_uncut(&screen(&app, 80, 24), &screen(&app, 160, 24));
        assert!(bad.is_empty(), "{view}: {bad:#?}");
    }
    // Item 12: Ellipses (view 2) and Set-up (view 6) scroll with j/k, PgUp/PgDn, g/G and
    // say so; G reaches the last line (the goodness-of-fit rows, the warnings).
    for (view, last) in [("Ellipses", None), ("Set-up", r.warnings.last())] {
        let k = CAPTURE_VIEWS.iter().position(|v| *v == view).unwrap();
        key(
            &mut app,
            ratatui::crossterm::event::KeyCode::Char((b'1' + k as u8) as char),
        );
        let s = screen(&app, 80, 24);
        assert!(s.contains("rows 1-") && s.contains("j/k"), "{view}\n{s}");
        key(&mut app, ratatui::crossterm::event::KeyCode::Char('G'));
        let s = screen(&app, 80, 24);
        let tag = s
            .lines()
            .find_map(|l| l.split("rows ").nth(1))
            .expect("a position tag");
        let (range, total) = tag.split_once(" of ").unwrap();
        let total: String = total.chars().take_while(|c| c.is_ascii_digit()).collect();
        assert_eq!(range.rsplit('-').next().unwrap(), total, "{view} ends\n{s}");
        if let Some(w) = last {
            // The last warning's last words are on screen.
            let tail: String = w.split_whitespace().last().unwrap().to_string();
            assert!(s.contains(&tail), "{view}: {tail}\n{s}");
        }
        key(&mut app, ratatui::crossterm::event::KeyCode::PageUp);
        key(&mut app, ratatui::crossterm::event::KeyCode::Char('k'));
        key(&mut app, ratatui::crossterm::event::KeyCode::Char('g'));
        assert!(screen(&app, 80, 24).contains("rows 1-"), "{view}: g");
        key(&mut app, ratatui::crossterm::event::KeyCode::PageDown);
        key(&mut app, ratatui::crossterm::event::KeyCode::Char('j'));
        assert!(!screen(&app, 80, 24).contains("rows 1-"), "{view}: PgDn j");
    }
    let survey = CAPTURE_VIEWS.iter().position(|v| *v == "Survey").unwrap();
    app.view_mut().view = survey;
    let s = screen(&app, 120, 40);
    settings().bind(|| insta::assert_snapshot!("tui_capture_survey_120x40", s.clone()));
    // Each sample's row: index, EOP distance, CAP rebuilt, CAP campaign, as printed.
    for p in &r.tip_paths {
        let row = s
            .lines()
            .filter_map(|l| l.rsplit('│').nth(1))
            .map(|c| c.split_whitespace().collect::<Vec<_>>())
            .find(|c| c.len() == 5 && c[0] == p.index.to_string())
            .unwrap_or_else(|| panic!("sample {} has no row\n{s}", p.index));
        let num = |i: usize| row[i].parse::<f64>().unwrap();
        assert!((num(1) - p.eop_distance_m).abs() <= 0.05 + 1e-9, "{row:?}");
        assert!(
            (num(2) - p.cap_distance_rebuilt_m).abs() <= 0.005 + 1e-9,
            "{row:?}"
        );
        assert!(
            (num(3) - p.cap_distance_campaign_m).abs() <= 0.005 + 1e-9,
            "{row:?}"
        );
        // The rebuilt and the root-found CAP distances agree to the print (< 1 mm apart).
        assert!((num(2) - num(3)).abs() <= 0.011, "{row:?}");
    }
}
