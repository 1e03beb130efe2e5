//! Tether engine benchmarks (issue 3, "Speed"): `cargo bench --bench tether`.
//! harness = false; std::time::Instant; prints tables. Single-threaded throughout.
//!
//! 1. RMA orbit, RK4, n = 100, dt = 0.1 s: wall time, time per node-RHS, FLOP count.
//! 2. Work-precision: tip-position error after the run against wall time for every
//!    integrator, on the RMA (one orbit) and on a damped, stiffer configuration.
//! 3. Scaling: time per RK4 step for n = 25 ... 800.

#![allow(clippy::needless_range_loop)]

use std::ops::ControlFlow;
use std::time::Instant;

use mxer::integrate::{integrate, IntegratorConfig, Method, OdeSystem};
use mxer::tether::{
    initial_state, Continuum, PointGravity, TetherParams, TetherScenario, TetherSystem,
};

/// Load and validate `scenarios/<name>` with the library's loader (as `mxer run` does).
fn load(name: &str) -> TetherScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)) {
        Ok(mxer::scenario::Scenario::Tether(s)) => *s,
        Ok(_) => panic!("{path}: not a tether scenario"),
        Err(e) => panic!("{e}"),
    }
}

fn params(s: &TetherScenario) -> TetherParams {
    TetherParams::from_scenario(s)
}

struct Out {
    wall: f64,
    tip_rel: [f64; 3],
    rhs: u64,
    steps: u64,
    ok: bool,
}

fn run(s: &TetherScenario, cfg: &IntegratorConfig) -> Out {
    let mu = match s.environment {
        mxer::tether::Environment::PointEarth { mu_m3_s2 } => mu_m3_s2,
        _ => 0.0,
    };
    let mut m = Continuum::new(&params(s), s.model.stencil, PointGravity { mu });
    let lay = initial_state(s, m.node_masses()).expect("layout");
    let mut y = m.state_from(&lay);
    let t0 = Instant::now();
    let r = integrate(&mut m, cfg, 0.0, &mut y, s.duration_s, &mut |_, _| {
        ControlFlow::Continue(())
    });
    let wall = t0.elapsed().as_secs_f64();
    let n = m.nodes();
    let w = m.node_masses();
    let mt: f64 = w.iter().sum();
    let mut cm = [0.0; 3];
    for i in 0..n {
        let p = m.pos(&y, i);
        for k in 0..3 {
            cm[k] += w[i] * p[k] / mt;
        }
    }
    let tip = m.pos(&y, n - 1);
    let (stats, ok) = match r {
        Ok((st, _)) => (st, true),
        Err(_) => (Default::default(), false),
    };
    Out {
        wall,
        tip_rel: [tip[0] - cm[0], tip[1] - cm[1], tip[2] - cm[2]],
        rhs: stats.rhs_evals,
        steps: stats.steps,
        ok,
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// FLOPs of one node of the 3-point continuum RHS with point gravity, counting a sqrt or a
/// division as one: D v (3 sub + 3 mul), tension (|chi|: 5, sqrt, div, N: 2, scale: 1,
/// P: 3), D P (6), 1/rho A (3), gravity (|r|^2: 5, sqrt, mul, div, scale: 1, 3 mul, 3 add).
const FLOPS_PER_NODE: f64 = 6.0 + 13.0 + 6.0 + 3.0 + 15.0;

fn main() {
    let rma = load("rma.ron");
    println!(
        "# 1. RMA orbit, RK4, n = {}, dt = {} s, {} s",
        rma.model.nodes, rma.integrator.dt_s, rma.duration_s
    );
    let mut best = f64::INFINITY;
    let mut o = run(&rma, &rma.integrator);
    for _ in 0..3 {
        let x = run(&rma, &rma.integrator);
        if x.wall < best {
            best = x.wall;
            o = x;
        }
    }
    let node_rhs = o.rhs as f64 * rma.model.nodes as f64;
    println!(
        "| wall (best of 3) | steps | rhs evals | ns per node-RHS | FLOP/node-RHS | GFLOP/s |"
    );
    println!("|---|---|---|---|---|---|");
    println!(
        "| {:.3} s | {} | {} | {:.2} | {:.0} | {:.2} |",
        o.wall,
        o.steps,
        o.rhs,
        o.wall / node_rhs * 1e9,
        FLOPS_PER_NODE,
        FLOPS_PER_NODE * node_rhs / o.wall * 1e-9
    );
    println!(
        "target <= 0.5 s: {}",
        if o.wall <= 0.5 { "met" } else { "NOT met" }
    );

    println!("\n# 2. Work-precision (tip position in the CM frame after the run)");
    for (label, mut s) in [
        ("RMA, one orbit, n = 100", rma.clone()),
        ("damped stiff: RMA n = 200, c = 0.05 s, 2000 s", {
            let mut s = rma.clone();
            s.model.nodes = 200;
            s.tether.strain_rate_damping_s = 0.05;
            s.duration_s = 2000.0;
            s
        }),
        // Overdamped fine grid: strain-rate damping c = 1 s on n = 400 puts the top axial
        // modes at decay rates ~ c (2 c_wave/ds)^2 ~ 9e3 1/s, so every explicit method is
        // held to dt ~ 3e-4 s by stability alone, while the motion worth resolving (spin,
        // orbit, the slow breathing) is smooth: the regime an implicit method is for.
        ("overdamped stiff: RMA n = 400, c = 1 s, 50 s", {
            let mut s = rma.clone();
            s.model.nodes = 400;
            s.tether.strain_rate_damping_s = 1.0;
            s.duration_s = 50.0;
            s
        }),
    ] {
        let overdamped = label.starts_with("overdamped");
        let n = s.model.nodes;
        let ds = s.tether.length_m / (n - 1) as f64;
        let c =
            (s.tether.youngs_modulus_pa * s.tether.area_m2 / s.tether.mass_per_length_kg_m).sqrt();
        // Stable and well converged: a quarter cell transit, or (overdamped) well inside
        // RK4's real-axis limit 2.785 / (c_damp (2 c/ds)^2).
        let dt_ref = if overdamped {
            0.2 * 2.785 / (s.tether.strain_rate_damping_s * (2.0 * c / ds).powi(2))
        } else {
            0.25 * ds / c
        };
        s.integrator = IntegratorConfig::new(Method::Rk4, dt_ref);
        let reference = run(&s, &s.integrator);
        println!(
            "\n## {label} (reference: RK4 dt = {dt_ref:.4} s, {:.2} s wall)",
            reference.wall
        );
        println!("| method | dt / tol | wall s | rhs evals | steps | tip error m |");
        println!("|---|---|---|---|---|---|");
        let fixed: Vec<(Method, Vec<f64>)> = if overdamped {
            // RK4 at 0.8x and 0.4x its stability limit (larger steps blow up).
            vec![(Method::Rk4, vec![4.0 * dt_ref, 2.0 * dt_ref])]
        } else {
            let k = if n == 200 { 0.5 } else { 1.0 };
            vec![
                (Method::Rk4, vec![0.2 * k, 0.1 * k, 0.05 * k]),
                (Method::Rk6, vec![0.05 * k, 0.025 * k, 0.0125 * k]),
                (Method::Abm4, vec![0.05 * k, 0.025 * k, 0.0125 * k]),
            ]
        };
        for (m, dts) in fixed {
            for dt in dts {
                let cfg = IntegratorConfig::new(m, dt);
                let x = run(&s, &cfg);
                println!(
                    "| {m:?} | {:.4} | {:.3} | {} | {} | {} |",
                    cfg.dt_s,
                    x.wall,
                    x.rhs,
                    x.steps,
                    if x.ok {
                        format!("{:.3e}", dist(x.tip_rel, reference.tip_rel))
                    } else {
                        "failed".into()
                    }
                );
            }
        }
        let adaptive: &[Method] = if overdamped {
            &[Method::Rkf45, Method::Bdf]
        } else {
            &[Method::Rkf45, Method::Rk78, Method::Bdf]
        };
        for &m in adaptive {
            for tol in [1e-6, 1e-8, 1e-10] {
                let cfg = IntegratorConfig::new(m, 0.01).with_tolerances(tol, tol);
                let x = run(&s, &cfg);
                println!(
                    "| {m:?} | {tol:.0e} | {:.3} | {} | {} | {} |",
                    x.wall,
                    x.rhs,
                    x.steps,
                    if x.ok {
                        format!("{:.3e}", dist(x.tip_rel, reference.tip_rel))
                    } else {
                        "failed".into()
                    }
                );
            }
        }
    }

    println!("\n# 3. Scaling, RK4 dt = 0.02 s, 1000 steps");
    println!("| n | s per step | ns per node-RHS |");
    println!("|---|---|---|");
    for n in [25usize, 50, 100, 200, 400, 800] {
        let mut s = rma.clone();
        s.model.nodes = n;
        s.duration_s = 20.0;
        let cfg = IntegratorConfig::new(Method::Rk4, 0.02);
        let x = run(&s, &cfg);
        println!(
            "| {n} | {:.3e} | {:.2} |",
            x.wall / x.steps as f64,
            x.wall / (x.rhs as f64 * n as f64) * 1e9
        );
    }
    let _ = OdeSystem::dim(&Continuum::new(
        &params(&rma),
        rma.model.stencil,
        PointGravity { mu: 1.0 },
    ));
}
