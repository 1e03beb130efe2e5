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
    assert!(s.contains("worst (free)"), "{s}");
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

/// Drive the pitch until the command stops at the edge (ticks of 50 ms).
fn push_to_edge(a: &mut App, code: KeyCode, presses: usize) {
    for _ in 0..presses {
        key(a, code);
    }
    for _ in 0..4000 {
        tab(a).advance(0.05);
        if tab(a).operator.as_ref().unwrap().stop.is_some() {
            break;
        }
    }
}

/// Item 14: the operator's stop names its limit, on screen whole at 80×24 (the
/// "[workspace edge]" tag included), and the status line does not keep a rate that has
/// stopped. Pitch at azimuth 0 stops on a singularity measure under the margin; plunge in
/// stops at the plunge range or on a leg/actuator limit, also named.
#[test]
fn the_operator_names_the_limit_it_stopped_at() {
    let mut a = app("joint_solar_array.ron");
    push_to_edge(&mut a, KeyCode::Char('w'), 3);
    let op = tab(&mut a).operator.clone().unwrap();
    let st = op.stop.expect("stopped at the edge");
    assert_eq!(st.axis, Some(mxer::joint::operator::Axis::Pitch));
    let mxer::joint::operator::Limit::Singularity {
        measure,
        value,
        margin,
    } = st.limit
    else {
        panic!("{st:?}")
    };
    assert!(value < margin && margin == op.margin, "{st:?}");
    // The named measure really is the one under the margin one step on.
    let pose = mxer::joint::Pose::from_angles(op.tilt + 15f64.to_radians() * 0.05, 0.0, op.plunge)
        .unwrap();
    let th = mxer::joint::kinematics::inverse(&op.geometry, &pose, Some(&op.command)).unwrap();
    let m = mxer::joint::kinematics::measures(&op.geometry, &th, &pose);
    let named = match measure {
        "constraint" => m.constraint,
        "leg" => m.leg,
        "midplane" => m.midplane,
        _ => m.dexterity,
    };
    assert!(
        (named - value).abs() < 1e-12,
        "{measure}: {named} vs {value}"
    );
    while a.tick_interval().is_some() {
        tab(&mut a).advance(0.05);
    }
    let s = screen(&a, 80, 24);
    let line = s
        .lines()
        .find(|l| l.contains("[workspace edge]"))
        .unwrap_or_else(|| panic!("no edge tag at 80×24:\n{s}"));
    assert!(
        line.contains(&format!(
            "{measure} measure {value:.3} under the margin {margin}"
        )),
        "{line}"
    );
    let status = s.lines().rev().nth(1).unwrap();
    assert!(
        !s.contains("+15.0°/s") && !status.contains("°/s"),
        "stale rate:\n{s}"
    );
    assert!(s.contains("pitch +0.0°/s"), "{s}");
    // Plunge in from home: stops with a named limit too.
    key(&mut a, KeyCode::Char('b'));
    while a.tick_interval().is_some() {
        tab(&mut a).advance(0.05);
    }
    push_to_edge(&mut a, KeyCode::Char('c'), 10);
    let st = tab(&mut a)
        .operator
        .clone()
        .unwrap()
        .stop
        .expect("plunge stop");
    assert_eq!(st.axis, Some(mxer::joint::operator::Axis::Plunge));
    let s = screen(&a, 80, 24);
    assert!(s.contains(&st.limit.to_string()), "{}\n{s}", st.limit);
}

/// Item 14: fly to a pose: `t` on the Poses view's row flies the command there (exactly,
/// the follower settling on the pose's own actuator angles); a row near a singularity is
/// refused with its limit; a typed target does the same and a malformed one says how.
#[test]
fn the_operator_flies_to_a_target_pose() {
    let mut a = app("joint_solar_array.ron");
    a.run_blocking();
    a.view_mut().view = 1;
    key(&mut a, KeyCode::Char('j'));
    key(&mut a, KeyCode::Char('j')); // row 3: tilt 90°, az 90°
    key(&mut a, KeyCode::Char('t'));
    assert!(
        a.status.starts_with("flying to tilt 90.00° az 90.00°"),
        "{}",
        a.status
    );
    let mut n = 0;
    while a.tick_interval().is_some() {
        tab(&mut a).advance(0.05);
        n += 1;
        assert!(n < 4000, "never arrives");
    }
    let op = tab(&mut a).operator.clone().unwrap();
    assert!(op.stop.is_none() && op.target.is_none());
    assert!(
        (op.tilt.to_degrees() - 90.0).abs() < 1e-9 && (op.azimuth.to_degrees() - 90.0).abs() < 1e-9
    );
    let want = tab(&mut a).results.as_ref().unwrap().poses[2]
        .theta_deg
        .unwrap();
    for i in 0..3 {
        assert!(
            (op.theta[i].to_degrees() - want[i]).abs() < 1e-6,
            "{:?} vs {want:?}",
            op.theta
        );
    }
    // Row 5: tilt 100°, az 30°: near a singularity (constraint 0.028 < 0.05): refused.
    a.view_mut().view = 1;
    key(&mut a, KeyCode::Char('j'));
    key(&mut a, KeyCode::Char('j'));
    key(&mut a, KeyCode::Char('t'));
    assert!(
        a.status.contains("cannot fly to") && a.status.contains("constraint measure"),
        "{}",
        a.status
    );
    // Typed targets.
    let cmd = tab(&mut a).type_target("45, 120");
    let mxer::tui::tab::Cmd::Status(msg) = cmd else {
        panic!()
    };
    assert!(msg.starts_with("flying to tilt 45.00° az 120.00°"), "{msg}");
    while a.tick_interval().is_some() {
        tab(&mut a).advance(0.05);
    }
    let op = tab(&mut a).operator.clone().unwrap();
    assert!(
        (op.tilt.to_degrees() - 45.0).abs() < 1e-9
            && (op.azimuth.to_degrees() - 120.0).abs() < 1e-9
    );
    let mxer::tui::tab::Cmd::Status(msg) = tab(&mut a).type_target("ninety") else {
        panic!()
    };
    assert!(msg.contains("type tilt and azimuth"), "{msg}");
    let mxer::tui::tab::Cmd::Status(msg) = tab(&mut a).type_target("10 0 99") else {
        panic!()
    };
    assert!(msg.contains("plunge 99.0000 outside its range"), "{msg}");
    // The same through the keys: `T` opens a prompt on the status line, digits are text
    // there (not view keys), Backspace edits, Enter flies.
    a.view_mut().view = 0;
    key(&mut a, KeyCode::Char('T'));
    assert!(a.prompt.is_some(), "{}", a.status);
    for c in "30 6x".chars() {
        key(&mut a, KeyCode::Char(c));
    }
    key(&mut a, KeyCode::Backspace);
    key(&mut a, KeyCode::Char('0'));
    assert_eq!(a.view().view, 0, "digits in the prompt switched the view");
    let s = screen(&a, 80, 24);
    assert!(
        s.contains("target pose: tilt° az° [plunge") && s.contains("30 60_"),
        "{s}"
    );
    key(&mut a, KeyCode::Enter);
    assert!(a.prompt.is_none());
    assert!(
        a.status.starts_with("flying to tilt 30.00° az 60.00°"),
        "{}",
        a.status
    );
    while a.tick_interval().is_some() {
        tab(&mut a).advance(0.05);
    }
    let op = tab(&mut a).operator.clone().unwrap();
    assert!(
        (op.tilt.to_degrees() - 30.0).abs() < 1e-9 && (op.azimuth.to_degrees() - 60.0).abs() < 1e-9
    );
    // Esc drops a prompt without flying.
    key(&mut a, KeyCode::Char('T'));
    key(&mut a, KeyCode::Char('9'));
    key(&mut a, KeyCode::Esc);
    assert!(
        a.prompt.is_none() && a.status == "prompt dropped",
        "{}",
        a.status
    );
}

/// Items 12/13: the Thrust view's worst rows (105-120°) are reachable by scrolling (G, then g
/// back, j/k a row), the title says which rows show and that it scrolls, and at 80×24 no
/// amplification is cut (the 330° column and the '!' flags show whole).
#[test]
fn the_thrust_view_scrolls() {
    let mut a = app("joint_solar_array.ron");
    a.run_blocking();
    a.view_mut().view = 5;
    let s = screen(&a, 80, 24);
    assert!(
        s.contains("tilt 0-") && s.contains("of 0-120° (j/k PgUp/PgDn g/G)"),
        "{s}"
    );
    assert!(!s.contains("3.77!"), "{s}");
    key(&mut a, KeyCode::Char('G'));
    let s = screen(&a, 80, 24);
    assert!(s.contains("-120° of 0-120°"), "{s}");
    let row = s
        .lines()
        .find(|l| l.starts_with("│120°"))
        .unwrap_or_else(|| panic!("{s}"));
    assert_eq!(row.matches("3.77!").count(), 3, "{row}");
    let row = s.lines().find(|l| l.starts_with("│105°")).unwrap();
    assert_eq!(row.matches("3.10").count(), 6, "{row}");
    key(&mut a, KeyCode::Char('g'));
    assert!(screen(&a, 80, 24).contains("tilt 0-"));
    key(&mut a, KeyCode::Char('j'));
    assert!(screen(&a, 80, 24).contains("tilt 15-"));
    // At 120×40 every row fits: no scrolling needed, and it says so.
    key(&mut a, KeyCode::Char('g'));
    assert!(screen(&a, 120, 40).contains("all rows"));
}

/// Item 12: the Poses view shows an out-of-reach reason whole at 120 and at 80 columns
/// (wrapped, its numbers intact).
#[test]
fn the_poses_view_shows_the_reasons_whole() {
    let mut a = app("joint_demo.ron");
    a.run_blocking();
    a.view_mut().view = 1;
    let why = tab(&mut a).results.as_ref().unwrap().poses[3]
        .why
        .clone()
        .unwrap();
    assert!(why.contains("1.0497"), "{why}");
    let s = screen(&a, 120, 40);
    assert!(s.contains(&why), "{s}");
    // At 80 columns it wraps within its column: every word in order (a subsequence of the
    // screen's words, the other columns' words between them), each number a whole word.
    let s = screen(&a, 80, 24);
    let words: Vec<&str> = s
        .split(|c: char| c.is_whitespace() || c == '│')
        .filter(|w| !w.is_empty())
        .collect();
    let mut it = words.iter();
    for w in why.split_whitespace() {
        assert!(
            it.any(|x| x == &w),
            "{w} of {why} missing or cut at 80×24:\n{s}"
        );
    }
}

/// Items 8/16: the title is not doubled (headless table and recording), and the recording's
/// 2-D plots carry no legend labels (they overlapped; the colours are named in the titles).
#[cfg(feature = "rerun")]
#[test]
fn the_title_is_not_doubled_and_the_plots_have_no_legend_labels() {
    let s = mxer::scenario::load(&root().join("scenarios/joint_solar_array.ron")).unwrap();
    let r = mxer::catalogue::run(&s, &mxer::monitor::NoMonitor);
    let text = mxer::app::render(&r, mxer::report::Format::Table);
    assert!(
        text.starts_with("Spatial joint: CEV solar-array"),
        "{text:.80}"
    );
    assert!(!text.contains("Spatial joint: Spatial joint"));
    let dir = std::env::temp_dir().join(format!("mxer-joint-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("j.rrd");
    let (_, rec) = mxer::app::run_recorded(&s, &mxer::monitor::NoMonitor, &out).unwrap();
    assert!(rec.is_some());
    let c = mxer::record::read_rrd(&out).unwrap();
    assert!(
        c.entities.iter().any(|e| e.contains("torque_plot")),
        "{:?}",
        c.entities
    );
    assert!(
        !c.entities.iter().any(|e| e.contains("legend")),
        "{:?}",
        c.entities
    );
    std::fs::remove_dir_all(&dir).ok();
}
