//! Spatial-joint benchmarks (issue 11, "Speed"): `cargo bench --bench joint`.
//! harness = false; std::time::Instant; prints one table, side by side in one run.
//!
//! 1. One inverse-kinematics solve (`kinematics::reach`, the closed form with the reach and
//!    limit checks), over a fixed grid of poses, best of 5 (target <= 1 µs).
//! 2. One forward-kinematics solve, for scale.
//! 3. The 360 × 180 × 10 workspace map of the demo design (1° grid, 10 plunge levels plus the
//!    nominal one) on 2 threads and on 1 thread (target <= 2 s on 2 cores).

use std::hint::black_box;
use std::time::Instant;

use mxer::joint::kinematics::{self, Pose};
use mxer::joint::scenario::WorkspaceSpec;
use mxer::joint::{workspace, JointScenario};
use mxer::monitor::NoMonitor;
use mxer::registry::Scenario;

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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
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
}
