//! The recorder writes a complete recording under the final name only, and the file decodes
//! (with rerun's own decoder) to the entities and time points the results imply.
#![cfg(feature = "rerun")]

use std::path::PathBuf;

use mxer::app;
use mxer::catalogue::Results;
use mxer::monitor::NoMonitor;
use mxer::record::RecordOutcome;

/// Run `s` recorded to `out`: the results and the entities written.
fn record(s: &mxer::scenario::Scenario, out: &std::path::Path) -> (Results, usize) {
    match app::run_recorded(s, &NoMonitor, out).unwrap() {
        (r, Some(RecordOutcome::Written { entities, .. })) => (r, entities),
        (_, other) => panic!("not recorded: {other:?}"),
    }
}

#[test]
fn ahp_recording_decodes_to_the_expected_entities() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = mxer::scenario::load(&root.join("scenarios/ahp_capture_trade_study.ron")).unwrap();
    let dir = std::env::temp_dir().join(format!("mxer-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("study.rrd");
    let (r, entities) = record(&s, &out);
    assert!(matches!(r, Results::Ahp(_)));
    assert!(out.is_file());
    assert!(
        !dir.join("study.rrd.partial").exists(),
        "the partial file is renamed away"
    );
    let c = mxer::record::read_rrd(&out).unwrap();
    assert!(c.has_blueprint, "a default layout is sent");
    // Every entity logged, plus rerun's `/__properties` (the recording's name).
    assert!(c.entities.iter().any(|e| e == "/__properties"));
    assert_eq!(c.entities.len(), entities + 1);
    for e in [
        "/ahp/weights",
        "/ahp/totals",
        "/ahp/genealogy",
        "/ahp/report",
        "/ahp/monte_carlo",
    ] {
        assert!(c.entities.iter().any(|x| x == e), "missing {e}");
    }
    // 7 criteria × 22 concepts series.
    let series = c
        .entities
        .iter()
        .filter(|e| e.starts_with("/ahp/sensitivity/"))
        .count();
    assert_eq!(series, 7 * 22);
    // The sweep timeline has exactly `sweep_points` time points; no wall-clock timeline.
    assert_eq!(c.timelines.get("weight_step").map(Vec::len), Some(41));
    assert!(!c.timelines.contains_key("log_time"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_output_paths_are_refused_cleanly() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = mxer::scenario::load(&root.join("scenarios/ahp_leader_example.ron")).unwrap();
    // Refused before anything runs, as bad input (exit 2).
    let refused = |out: &std::path::Path| match app::run_recorded(&s, &NoMonitor, out) {
        Err(RecordOutcome::Failed { message, bad_input }) => {
            assert!(bad_input, "{message}");
            message
        }
        _ => panic!("{} was accepted", out.display()),
    };
    let e = refused(std::path::Path::new("/no/such/folder/x.rrd"));
    assert!(e.contains("does not exist"), "{e}");
    let e = refused(&std::env::temp_dir());
    assert!(e.contains("directory"), "{e}");
}

/// A short tether run streams into the file: the tether in both frames, the end bodies, the
/// Earth, the CM track and every diagnostic; one `sim_time` point per sample.
#[test]
fn tether_recording_decodes_to_entities_and_time_points() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut s = match mxer::scenario::load(&root.join("scenarios/case5c.ron")).unwrap() {
        mxer::scenario::Scenario::Tether(t) => t,
        _ => panic!(),
    };
    s.case = None;
    s.duration_s = 40.0;
    s.sample_interval_s = 1.0;
    let scen = mxer::scenario::Scenario::Tether(s);
    let dir = std::env::temp_dir().join(format!("mxer-rec-t-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tether.rrd");
    let (res, _) = record(&scen, &out);
    let Results::Tether(t) = res else { panic!() };
    assert!(t.error.is_none(), "{:?}", t.error);
    let c = mxer::record::read_rrd(&out).unwrap();
    assert!(c.has_blueprint);
    for e in [
        "/earth",
        "/orbit/track",
        "/tether/eci/line",
        "/tether/eci/nodes",
        "/tether/eci/end_bodies",
        "/tether/cm/line",
        "/tether/cm/nodes",
        "/diagnostics/length/stretched_length_m",
        "/diagnostics/energy/energy_change_j",
        "/diagnostics/tension/max_tension_n",
    ] {
        assert!(
            c.entities.iter().any(|x| x == e),
            "missing {e}: {:?}",
            c.entities
        );
    }
    // 0, 1, ..., 40 s: 41 samples, each one time point (well under the decimation cap).
    assert_eq!(t.series.len(), 41);
    assert_eq!(c.timelines.get("sim_time").map(Vec::len), Some(41));
    assert!(!c.timelines.contains_key("log_time"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Two recordings of the same scenario hold the same chunks in the same order (what `rerun
/// rrd compare` checks): the layout's ids come from the scenario, and chunks are cut by
/// explicit flushes, not by the wall clock. One scenario per workbench, each recorded twice.
#[test]
fn a_scenario_recorded_twice_gives_the_same_recording() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("mxer-rec-twice-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut covered = std::collections::BTreeSet::new();
    for name in [
        "ahp_capture_trade_study.ron",
        "steady_rotation.ron",
        "capture_quick.ron",
        "quadtrap_case1.ron",
        "joint_solar_array.ron",
    ] {
        let s = mxer::scenario::load(&root.join("scenarios").join(name)).unwrap();
        covered.insert(s.workbench().keyword());
        let a = dir.join("a.rrd");
        let b = dir.join("b.rrd");
        record(&s, &a);
        record(&s, &b);
        let (ca, cb) = (
            mxer::record::read_rrd(&a).unwrap(),
            mxer::record::read_rrd(&b).unwrap(),
        );
        assert!(!ca.chunks.is_empty() && !ca.blueprint_chunks.is_empty());
        assert_eq!(ca.chunks.len(), cb.chunks.len(), "{name}: chunk count");
        for (k, (x, y)) in ca.chunks.iter().zip(&cb.chunks).enumerate() {
            assert!(x == y, "{name}: chunk {k} differs:\n{:.300}\n{:.300}", x, y);
        }
        let mut bx = ca.blueprint_chunks.clone();
        let mut by = cb.blueprint_chunks.clone();
        // The layout's chunks are all static one-row rows; rerun may send them in any order.
        bx.sort();
        by.sort();
        assert_eq!(bx, by, "{name}: layout");
    }
    // Every catalogued workbench has a scenario in the list above.
    let all: std::collections::BTreeSet<&str> = mxer::catalogue::WorkbenchId::ALL
        .iter()
        .map(|w| w.keyword())
        .collect();
    assert_eq!(
        covered, all,
        "add a scenario of each new workbench to the list"
    );
    std::fs::remove_dir_all(&dir).ok();
}
