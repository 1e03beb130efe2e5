//! The joint tab through the app and tab API: keys act as a joystick, the follower moves
//! on ticks and stops asking for them when everything is still (idle = no CPU), and the
//! views draw at 80×24 with and without results.

mod tui_common;
use tui_common::*;

use ratatui::crossterm::event::KeyCode;

use mxer::catalogue::WorkbenchId;
use mxer::tui::app::App;
use mxer::tui::joint_tab::JointTab;

fn app(file: &str) -> App {
    mxer::app::tui_app(
        &root().join("scenarios"),
        Some(root().join(format!("scenarios/{file}"))),
    )
}

fn tab(app: &mut App) -> &mut JointTab {
    app.tab_as_mut::<JointTab>().expect("the joint tab")
}

/// Idle at start (no tick); `w` sets a pitch rate of one step (5°/s) and asks for ticks;
/// 1 s of 33 ms steps tilts the command by 5° (to 1e-9) and the follower, rate limited at
/// 60°/s, keeps up within one step; `Space` zeroes the rates, the follower settles, and
/// the tab stops asking for ticks.
#[test]
fn the_joystick_drives_the_joint_and_idle_means_no_tick() {
    let mut a = app("joint_solar_array.ron");
    assert_eq!(a.tab(), WorkbenchId::Joint);
    assert!(a.tick_interval().is_none(), "idle at start");
    key(&mut a, KeyCode::Char('w'));
    let op = tab(&mut a).operator.clone().expect("an operator");
    assert!((op.rates[0].to_degrees() - 5.0).abs() < 1e-12);
    assert_eq!(
        a.tick_interval(),
        Some(std::time::Duration::from_millis(33))
    );
    let dt = 0.033;
    let steps = (1.0 / dt) as usize;
    for _ in 0..steps {
        assert!(tab(&mut a).advance(dt));
    }
    let op = tab(&mut a).operator.clone().unwrap();
    let want = 5.0 * dt * steps as f64;
    assert!(
        (op.tilt.to_degrees() - want).abs() < 1e-9,
        "{} vs {want}",
        op.tilt.to_degrees()
    );
    assert!(
        op.lag().to_degrees() < 5.0 * dt + 1e-9,
        "lag {}",
        op.lag().to_degrees()
    );
    key(&mut a, KeyCode::Char(' '));
    assert_eq!(tab(&mut a).operator.as_ref().unwrap().rates, [0.0; 3]);
    let mut n = 0;
    while a.tick_interval().is_some() {
        tab(&mut a).advance(dt);
        n += 1;
        assert!(n < 100, "the follower does not settle");
    }
    assert!(!tab(&mut a).advance(dt), "idle: nothing to do");
    // Yaw and plunge nudges; b brings the command home.
    key(&mut a, KeyCode::Char('d'));
    key(&mut a, KeyCode::Char('e'));
    let op = tab(&mut a).operator.clone().unwrap();
    assert!(op.rates[1] > 0.0 && op.rates[2] > 0.0);
    key(&mut a, KeyCode::Char('b'));
    let op = tab(&mut a).operator.clone().unwrap();
    assert_eq!((op.tilt, op.rates), (0.0, [0.0; 3]));
}

/// Pushing the pitch past the singularity-free edge stops the command there: the rate goes
/// to zero and the command keeps every measure ≥ the margin.
#[test]
fn the_command_stops_at_the_workspace_edge() {
    let mut a = app("joint_demo.ron");
    for _ in 0..12 {
        key(&mut a, KeyCode::Char('w'));
    }
    let mut edge = false;
    for _ in 0..2000 {
        tab(&mut a).advance(0.05);
        edge |= tab(&mut a).operator.as_ref().unwrap().at_edge;
        if edge {
            break;
        }
    }
    let op = tab(&mut a).operator.clone().unwrap();
    assert!(
        edge && op.rates[0] == 0.0,
        "never reached the edge: tilt {}",
        op.tilt.to_degrees()
    );
    assert!(
        op.tilt.to_degrees() > 90.0,
        "edge at {}°",
        op.tilt.to_degrees()
    );
    let g = &op.geometry;
    let pose = mxer::joint::Pose::from_angles(op.tilt, op.azimuth, op.plunge).unwrap();
    let th = mxer::joint::kinematics::inverse(g, &pose, None).unwrap();
    assert!(mxer::joint::kinematics::measures(g, &th, &pose).min() >= op.margin);
}

/// Every view draws, before and after a run, at 80×24 and 120×40; the Loads view shows the
/// actuator's verdict and the workspace worst, the Thrust view its table.
#[test]
fn every_view_draws() {
    let mut a = app("joint_solar_array.ron");
    for w in [(80, 24), (120, 40)] {
        for v in 0..6 {
            a.view_mut().view = v;
            let s = screen(&a, w.0, w.1);
            assert!(s.contains("Spatial joint"), "{s}");
        }
    }
    a.run_blocking();
    assert!(tab(&mut a).results.is_some());
    for w in [(80, 24), (120, 40)] {
        for v in 0..6 {
            a.view_mut().view = v;
            let _ = screen(&a, w.0, w.1);
        }
    }
    a.view_mut().view = 2;
    assert!(screen(&a, 120, 40).contains("free cone"));
    // Loads: the actuator's verdict and the workspace worst beside the 90° sweep.
    a.view_mut().view = 4;
    let s = screen(&a, 120, 40);
    assert!(s.contains("CANNOT carry 9798"), "{s}");
    assert!(s.contains("workspace worst"), "{s}");
    // Thrust: the amplification table, 1.00 at tilt 0.
    a.view_mut().view = 5;
    let s = screen(&a, 120, 40);
    assert!(s.contains("thrust error per torque error"), "{s}");
    assert!(s.contains("1.00"), "{s}");
}

/// The headless tables of both designs (rounded by the renderer).
#[test]
fn headless_joint_tables() {
    for name in ["joint_demo", "joint_solar_array"] {
        let s = mxer::scenario::load(&root().join(format!("scenarios/{name}.ron"))).unwrap();
        let r = mxer::catalogue::run(&s, &mxer::monitor::NoMonitor);
        assert!(r.failed_checks().is_empty());
        let mut st = insta::Settings::clone_current();
        st.set_snapshot_path(root().join("snapshots"));
        st.set_prepend_module_to_snapshot(false);
        st.bind(|| {
            insta::assert_snapshot!(
                format!("run_{name}"),
                mxer::app::render(&r, mxer::report::Format::Table)
            )
        });
    }
}
