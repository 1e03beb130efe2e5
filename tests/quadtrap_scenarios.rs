//! Every quad-trap scenario file parses (RON, `QuadTrap(...)`), validates and round-trips; the
//! dialled-in delays and presets in the files agree with the model they were derived from.

mod quadtrap_common;

use mxer::quadtrap::shot::{ideal_release, launch};
use mxer::quadtrap::{Study, Trigger};

const FILES: [&str; 10] = [
    "quadtrap_case1.ron",
    "quadtrap_case2.ron",
    "quadtrap_design_checks.ron",
    "quadtrap_fullscale_capture.ron",
    "quadtrap_fullscale_quasi_static.ron",
    "quadtrap_qt1.ron",
    "quadtrap_qt2.ron",
    "quadtrap_qt3.ron",
    "quadtrap_qt4.ron",
    "quadtrap_sensitivity.ron",
];

#[test]
fn every_quadtrap_file_parses_validates_and_round_trips() {
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|f| f.starts_with("quadtrap_") && f.ends_with(".ron"))
        .collect();
    on_disk.sort();
    assert_eq!(
        on_disk,
        FILES.to_vec(),
        "scenarios/ and this test's list differ"
    );
    for f in FILES {
        let s = quadtrap_common::load(f);
        assert!(!s.name.is_empty() && !s.description.contains('\n'), "{f}");
        // Round trip through RON keeps every value.
        let text = ron::ser::to_string(&s).unwrap();
        let back: mxer::quadtrap::QuadTrapScenario = ron::from_str(&text).unwrap();
        assert_eq!(back, s, "{f}");
    }
}

#[test]
fn dialled_in_delays_match_the_model() {
    // QT2/QT3 carry the model's ideal fixed delay (trigger = ideal release - solenoid delay).
    for f in ["quadtrap_qt2.ron", "quadtrap_qt3.ron"] {
        let s = quadtrap_common::load(f);
        let (rel, _) = ideal_release(&s).expect("the empty trap closes");
        let Trigger::FixedDelay { delay_s } = &s.trigger else {
            panic!("{f}: fixed delay expected");
        };
        let ideal = rel - s.trap.solenoid_delay_s;
        assert!(
            (delay_s.mean() - ideal).abs() < 0.005,
            "{f}: {} vs {ideal}",
            delay_s.mean()
        );
    }
    // The series files' apex leaves the knob above the closed plates for at least 0.2 s.
    let s = quadtrap_common::load("quadtrap_qt1.ron");
    let l = launch(&s);
    assert!(l.time_above_plates_s > 0.2, "{l:?}");
    assert!(matches!(s.study, Study::Series { shots: 50, .. }));
}

/// The full-scale study's window is the capture workbench's export, read by the loader: its
/// CAP window at 100 % with every sample of the file (read here independently with
/// serde_json), and the report's Gaussian beside it.
#[test]
fn the_fullscale_window_is_read_from_the_export() {
    let s = quadtrap_common::load("quadtrap_fullscale_capture.ron");
    let Study::Capture(k) = &s.study else {
        panic!("a capture study")
    };
    let mxer::quadtrap::WindowSource::Export {
        file,
        definition,
        variance_scale_pct,
        resolved: Some(r),
    } = &k.window
    else {
        panic!("an export window, resolved: {:?}", k.window)
    };
    assert_eq!((definition.as_str(), *variance_scale_pct), ("CAP", 100.0));
    let path = format!("{}/scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let w = j["windows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["definition"] == "CAP" && w["variance_scale_pct"].as_f64() == Some(100.0))
        .unwrap();
    let pts: Vec<(f64, f64)> = w["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["x_axial_m"].as_f64().unwrap(),
                p["y_transverse_m"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(r.points, pts);
    assert_eq!(r.campaign_hash, j["campaign_hash"].as_str().unwrap());
    assert!(matches!(
        k.compare_with,
        Some(mxer::quadtrap::WindowSource::Gaussian { .. })
    ));
}
