//! Quad-trap engine benchmarks (issue 10, "Speed"): `cargo bench --bench quadtrap`.
//! harness = false; std::time::Instant; prints tables.
//!
//! 1. One shot: the 30 s record of the case-1 shot and of the QT1 nominal shot, best of 3,
//!    with steps and right-hand-side evaluations (target <= 100 ms).
//! 2. A 1,000-shot QT1 campaign on 2 threads and on 1 thread, side by side: wall and
//!    speed-up (target <= 60 s on 2 cores). `QUADTRAP_BENCH_SHOTS=N` changes the count; the
//!    1,000-shot wall is then extrapolated linearly (and says so).

use std::time::Instant;

use mxer::monitor::NoMonitor;
use mxer::quadtrap::shot::{ideal_release, run_shot, ShotDraw, ShotOptions};
use mxer::quadtrap::{series, QuadTrapScenario, ShotErrors, Study};

/// A shipped scenario through the library's loader (parse + validation, as `mxer run`).
fn load(name: &str) -> QuadTrapScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)).expect("scenario loads") {
        mxer::catalogue::Scenario::QuadTrap(s) => *s,
        _ => panic!("{name} is not a quad-trap scenario"),
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

fn main() {
    println!("# quad-trap benchmarks (load average {})", load_average());
    println!("\n## 1. One 30 s shot (best of 3)");
    println!("| shot | outcome | wall ms | goal | steps | rejected | rhs evals | segments |");
    println!("|---|---|---|---|---|---|---|---|");
    for (label, file, errors, goal_ms) in [
        (
            "case 1 (bar 3, bar 2)",
            "quadtrap_case1.ron",
            None,
            Some(100.0),
        ),
        (
            "QT1 nominal (centred)",
            "quadtrap_qt1.ron",
            Some(ShotErrors::default()),
            Some(100.0),
        ),
        (
            "full scale, 0.25 m offset (no goal)",
            "quadtrap_fullscale_capture.ron",
            Some(ShotErrors {
                offset_x_m: Some(0.25),
                ..Default::default()
            }),
            None,
        ),
    ] {
        let s = load(file);
        let e = match (&s.study, errors) {
            (_, Some(e)) => e,
            (Study::Shot(e), None) => e.clone(),
            _ => ShotErrors::default(),
        };
        let d = ShotDraw::from_errors(&s, &e);
        let opts = ShotOptions {
            keep_record: true,
            ideal_release_s: Some(ideal_release(&s).expect("the empty trap closes").0),
            ..Default::default()
        };
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            let r = run_shot(&s, &d, &opts, &NoMonitor, &mut |_| {});
            best = best.min(t0.elapsed().as_secs_f64());
            last = Some(r);
        }
        let r = last.expect("ran");
        let goal = match goal_ms {
            Some(g) if best * 1e3 <= g => format!("<= {g} ms: met"),
            Some(g) => format!("<= {g} ms: NOT met"),
            None => "-".into(),
        };
        println!(
            "| {label} | {} | {:.1} | {goal} | {} | {} | {} | {} |",
            r.outcome.label(),
            best * 1e3,
            r.work.steps,
            r.work.rejected,
            r.work.rhs_evals,
            r.work.segments
        );
    }

    let shots: usize = std::env::var("QUADTRAP_BENCH_SHOTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    println!(
        "\n## 2. QT1 campaign, {shots} shots (load average {})",
        load_average()
    );
    println!("| threads | wall s | shots/s | captured | unfinished |");
    println!("|---|---|---|---|---|");
    let s = load("quadtrap_qt1.ron");
    let mut walls = Vec::new();
    for threads in [2usize, 1] {
        let pool = mxer::campaign::thread_pool(threads);
        let t0 = Instant::now();
        let r = pool.install(|| series::run(&s, shots, 2005, 0, &NoMonitor, &mut |_| {}));
        let wall = t0.elapsed().as_secs_f64();
        walls.push(wall);
        println!(
            "| {threads} | {wall:.1} | {:.1} | {} of {} | {} |",
            shots as f64 / wall,
            r.capture.successes,
            r.capture.trials,
            r.unfinished.len()
        );
    }
    // A scaled-down campaign (QUADTRAP_BENCH_SHOTS < 1000) is extrapolated linearly: the
    // shots are independent draws of the same distributions, so the wall time per shot of a
    // few dozen shots estimates the 1,000's (to the spread of the per-shot cost).
    let wall_1000 = walls[0] * 1000.0 / shots as f64;
    println!(
        "2-thread speed-up: {:.2}; 1,000 shots on 2 threads: {wall_1000:.1} s{}; target <= 60 s \
         on 2 cores: {}",
        walls[1] / walls[0],
        if shots == 1000 {
            " (measured)".to_string()
        } else {
            format!(" (extrapolated from {shots})")
        },
        if wall_1000 <= 60.0 { "met" } else { "NOT met" }
    );
}
