//! Spatial-joint benchmarks (issue 11, "Speed"): `cargo bench --bench joint`.
//! harness = false; std::time::Instant; prints one table, side by side in one run.
//!
//! 1. One inverse-kinematics solve (`kinematics::reach`, the closed form with the reach and
//!    limit checks), over a fixed grid of poses, best of 5 (target <= 1 µs).
//! 2. One forward-kinematics solve, for scale.
//! 3. The 360 × 180 × 10 workspace map of the demo design (1° grid, 10 plunge levels plus the
//!    nominal one) on 2 threads and on 1 thread (target <= 2 s on 2 cores).
//! 4. The 820 lbf·ft load case over the workspace map of the solar-array scenario (its own
//!    grid) on 2 threads and on 1 thread.
//! 5. The TUI: one operator tick (the follower's IK at the rate limit) plus one full render
//!    of the app on the joint tab's Joint view to ratatui's TestBackend at 120×40, with a
//!    yaw rate held at 60° tilt (the joint keeps moving on every tick); the updates per
//!    second that allows (target >= 30), the tick and the render apart, and the cells a
//!    frame changes (what a terminal over SSH has to carry). Also one render of each
//!    results view.

use std::hint::black_box;
use std::time::Instant;

use mxer::catalogue::Scenario;
use mxer::joint::kinematics::{self, Pose};
use mxer::joint::scenario::WorkspaceSpec;
use mxer::joint::{loads, workspace, JointScenario};
use mxer::monitor::NoMonitor;
use mxer::tui::app::App;
use mxer::tui::joint_tab::JointTab;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;

fn load(name: &str) -> JointScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)).expect("scenario") {
        Scenario::Joint(s) => *s,
        _ => panic!("{name} is not a joint scenario"),
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

fn main() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    println!(
        "# spatial-joint benchmarks (load average {})",
        load_average()
    );
    // a grid of poses inside the hemisphere at the nominal plunge
    let poses: Vec<Pose> = (0..90)
        .flat_map(|t| (0..36).map(move |a| (t, a)))
        .filter_map(|(t, a)| {
            Pose::from_angles((t as f64).to_radians(), (10.0 * a as f64).to_radians(), 3.3)
        })
        .collect();
    let thetas: Vec<[f64; 3]> = poses
        .iter()
        .filter_map(|p| kinematics::reach(&g, p, None).ok())
        .collect();
    let best = |f: &dyn Fn() -> usize| -> (f64, usize) {
        let mut b = f64::INFINITY;
        let mut n = 0;
        for _ in 0..5 {
            let t0 = Instant::now();
            let mut k = 0;
            for _ in 0..20 {
                k += f();
            }
            b = b.min(t0.elapsed().as_secs_f64());
            n = k;
        }
        (b, n)
    };
    let (t_ik, n_ik) = best(&|| {
        poses
            .iter()
            .filter(|p| kinematics::reach(&g, black_box(p), None).is_ok())
            .count()
    });
    let (t_fk, n_fk) = best(&|| {
        thetas
            .iter()
            .filter(|t| kinematics::forward(&g, black_box(t)).is_ok())
            .count()
    });
    println!("| measure | value | target |");
    println!("|---|---|---|");
    let ik_ns = t_ik * 1e9 / (20.0 * poses.len() as f64);
    println!(
        "| IK solve (reach), {} poses ({} reachable) | {ik_ns:.0} ns | <= 1000 ns: {} |",
        poses.len(),
        n_ik / 20,
        if ik_ns <= 1000.0 { "met" } else { "not met" }
    );
    println!(
        "| FK solve, {} poses | {:.0} ns | - |",
        n_fk / 20,
        t_fk * 1e9 / (20.0 * thetas.len() as f64)
    );
    let w = WorkspaceSpec {
        tilt_step_deg: 1.0,
        azimuth_step_deg: 1.0,
        plunge_levels: 10,
    };
    let mut walls = Vec::new();
    for threads in [2, 1] {
        let pool = mxer::campaign::thread_pool(threads);
        let t0 = Instant::now();
        let m = pool.install(|| workspace::map(&g, &w, 0.05, 3.3, &NoMonitor));
        let wall = t0.elapsed().as_secs_f64();
        black_box(&m);
        walls.push(wall);
        println!(
            "| workspace map 360 × 180 × 10 (+ nominal), {threads} thread(s) | {wall:.2} s | <= 2 s on 2 cores: {} |",
            if threads == 2 && wall <= 2.0 { "met" } else if threads == 2 { "not met" } else { "-" }
        );
    }
    println!(
        "| map speed-up, 2 vs 1 threads | {:.2}× | - |",
        walls[1] / walls[0]
    );

    // 4. The load case over the workspace.
    let sa = load("joint_solar_array.ron");
    let ga = sa.geometry.geometry();
    let la = sa.loads.clone().expect("loads");
    let spec = la.workspace.clone().expect("a load map");
    let mut lwalls = Vec::new();
    for threads in [2, 1] {
        let pool = mxer::campaign::thread_pool(threads);
        let t0 = Instant::now();
        let m = pool.install(|| {
            loads::workspace_map(
                &ga,
                &la,
                &spec,
                sa.singularity_margin,
                sa.geometry.plunge_nominal,
                sa.length_unit,
            )
        });
        let wall = t0.elapsed().as_secs_f64();
        let poses: usize = m.levels.iter().map(|l| l.poses).sum();
        black_box(&m);
        lwalls.push(wall);
        println!(
            "| load map {}° × {}° × {} levels (+ sweep's), {poses} free poses, {threads} thread(s) | {wall:.2} s | - |",
            spec.tilt_step_deg, spec.azimuth_step_deg, spec.plunge_levels
        );
    }
    println!(
        "| load map speed-up, 2 vs 1 threads | {:.2}× | - |",
        lwalls[1] / lwalls[0]
    );

    // 5. The TUI: operator tick + full render at 120×40.
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut app = mxer::app::tui_app(
        &root.join("scenarios"),
        Some(root.join("scenarios/joint_solar_array.ron")),
    );
    app.run_blocking();
    let press = |app: &mut App, c: char| {
        app.on_key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    };
    // Pitch at +3 × 5°/s to a tilt of 60°, then a yaw rate of +2 × 5°/s held: the
    // command turns in azimuth at 60° tilt and the actuators follow on every tick.
    let dt = 0.033;
    for _ in 0..3 {
        press(&mut app, 'w');
    }
    while app
        .tab_as::<JointTab>()
        .and_then(|t| t.operator.as_ref())
        .is_some_and(|op| op.tilt.to_degrees() < 60.0)
    {
        app.tab_as_mut::<JointTab>().unwrap().advance(dt);
    }
    for _ in 0..3 {
        press(&mut app, 's');
    }
    press(&mut app, 'd');
    press(&mut app, 'd');
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let ticks = 1500;
    let (mut t_tick, mut t_draw) = (0.0, 0.0);
    let mut changed = 0usize;
    let mut prev = term.backend().buffer().clone();
    let mut moved = 0;
    for _ in 0..ticks {
        let t0 = Instant::now();
        let tab = app.tab_as_mut::<JointTab>().expect("the joint tab");
        if tab.advance(dt) {
            moved += 1;
        }
        let t1 = Instant::now();
        term.draw(|f| mxer::tui::draw::draw(f, &app)).unwrap();
        let t2 = Instant::now();
        t_tick += (t1 - t0).as_secs_f64();
        t_draw += (t2 - t1).as_secs_f64();
        let buf = term.backend().buffer();
        changed += buf.diff(&prev).len();
        prev = buf.clone();
    }
    let per = (t_tick + t_draw) / ticks as f64;
    println!(
        "| TUI: operator tick + full render, Joint view, 120×40, {ticks} ticks ({moved} moving) | {:.3} ms = {:.0} updates/s | >= 30 updates/s: {} |",
        per * 1e3,
        1.0 / per,
        if 1.0 / per >= 30.0 { "met" } else { "not met" }
    );
    println!(
        "| TUI: of which the operator tick / the render | {:.1} µs / {:.3} ms | - |",
        t_tick / ticks as f64 * 1e6,
        t_draw / ticks as f64 * 1e3
    );
    println!(
        "| TUI: cells changed per frame (of 4800), at 30 frames/s | {:.0} cells, ~{:.0} kB/s at ~12 B/cell | - |",
        changed as f64 / ticks as f64,
        changed as f64 / ticks as f64 * 30.0 * 12.0 / 1000.0
    );
    for (v, name) in [
        (1, "Poses"),
        (2, "Workspace"),
        (3, "Tracking"),
        (4, "Loads"),
        (5, "Thrust"),
    ] {
        app.view_mut().view = v;
        let n = 50;
        let t0 = Instant::now();
        for _ in 0..n {
            term.draw(|f| mxer::tui::draw::draw(f, &app)).unwrap();
        }
        let ms = t0.elapsed().as_secs_f64() / n as f64 * 1e3;
        println!("| TUI: one render of the {name} view, 120×40 | {ms:.3} ms | - |");
    }
}
