//! The fused fixed-step RK4 path of the staggered and the 3-point continuum tether
//! (`src/tether/fast.rs`, issue 9 "Speed") against the generic RK4 path (`integrate` on
//! [`Staggered`] / [`Continuum`], and [`run_with_model`]), which stays the reference.
//!
//! Bound: the fast path performs, element by element, the same IEEE-754 operations in the
//! same order on the same operands as the generic one (stage states y + (h a_i) k_i, the
//! step y + (h b_1) k_1 + ... + (h b_4) k_4 left to right, the kernel's P_j, chi_dot_j,
//! dv_i and point gravity as `Staggered::rhs` writes them); only the memory layout and the
//! loop order differ, and neither rustc nor LLVM reassociates or contracts floating point
//! without being told to. Each operation is correctly rounded in scalar and packed form
//! alike, so every intermediate is the same double and the derived bound on the difference
//! is exactly 0 for any number of steps (the generic "a few ulps x steps x condition" bound
//! of a reordered computation does not arise). The tests assert that: measured max |dy| = 0
//! after a full RMA orbit (111,763 steps) and 5000 s of case 5b (250,000 steps), on both
//! schemes.

mod tether_common;

use mxer::integrate::{integrate, IntegratorConfig, KernelPath, Method};
use mxer::monitor::NoMonitor;
use mxer::tether::*;

/// The RMA (Table 3: n = 100, RK4, 0.1 s, one orbit) on the staggered scheme.
fn rma_staggered() -> TetherScenario {
    let mut s = tether_common::load("rma.ron");
    s.model.formulation = TetherModel::ContinuumStaggered;
    s
}

fn mu_of(s: &TetherScenario) -> Option<f64> {
    match s.environment {
        Environment::PointEarth { mu_m3_s2 } => Some(mu_m3_s2),
        Environment::FreeSpace => None,
    }
}

/// Final state after `s.duration_s` on the generic and on the fused path, with the step
/// and RHS counts of both (the scenario's formulation: staggered or 3-point continuum).
fn both<F: ForceModel>(s: &TetherScenario, force: F) -> (Vec<f64>, Vec<f64>, u64, u64) {
    let p = TetherParams::from_scenario(s);
    if s.model.formulation == TetherModel::Continuum {
        let mut m = Continuum::new(&p, s.model.stencil, force);
        let lay = initial_state(s, m.node_masses()).expect("layout");
        let y0 = m.state_from(&lay);
        let fast = FastRk4::new_three(&m).expect("the fast path covers this model");
        return both_with(s, &mut m, fast, y0);
    }
    let mut m = Staggered::new(&p, force);
    let lay = initial_state(s, m.node_masses()).expect("layout");
    let y0 = m.state_from(&lay);
    let fast = FastRk4::new(&m).expect("the fast path covers this model");
    both_with(s, &mut m, fast, y0)
}

fn both_with(
    s: &TetherScenario,
    m: &mut dyn mxer::integrate::OdeSystem,
    mut fast: FastRk4,
    y0: Vec<f64>,
) -> (Vec<f64>, Vec<f64>, u64, u64) {
    let cfg = IntegratorConfig::new(Method::Rk4, s.integrator.dt_s);
    let mut yg = y0.clone();
    let (sg, tg) = integrate(m, &cfg, 0.0, &mut yg, s.duration_s, &mut |_, _| {
        std::ops::ControlFlow::Continue(())
    })
    .expect("generic");
    let mut yf = y0;
    let (sf, tf) = fast
        .propagate(&mut yf, s.integrator.dt_s, s.duration_s)
        .expect("fast");
    assert_eq!(tg.to_bits(), tf.to_bits(), "end time");
    assert_eq!(sg.steps, sf.steps);
    assert_eq!(sg.rhs_evals, sf.rhs_evals);
    (yg, yf, sg.steps, sg.rhs_evals)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn assert_same_bits(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len());
    let d = max_diff(a, b);
    let first = a
        .iter()
        .zip(b)
        .position(|(x, y)| x.to_bits() != y.to_bits());
    assert!(
        first.is_none(),
        "{what}: fast path differs from the generic RK4 path (max |dy| = {d:e}, first at entry {first:?})"
    );
}

#[test]
fn rma_orbit_same_bits_as_generic_rk4() {
    let s = rma_staggered();
    assert!(uses_fast_path(&s));
    let (yg, yf, steps, rhs) = both(
        &s,
        PointGravity {
            mu: mu_of(&s).unwrap(),
        },
    );
    // Table 3: 11,176.25 s at 0.1 s: 111,762 full steps and a 0.05 s last one
    assert_eq!(steps, 111_763);
    assert_eq!(rhs, 4 * 111_763);
    assert_same_bits(&yg, &yf, "RMA staggered, one orbit");
    eprintln!(
        "RMA staggered, one orbit: max |dy| = {:e}",
        max_diff(&yg, &yf)
    );
}

/// The report's own RMA configuration (`scenarios/rma.ron`: 3-point collocated, n = 100).
#[test]
fn rma_three_point_orbit_same_bits_as_generic_rk4() {
    let s = tether_common::load("rma.ron");
    assert!(uses_fast_path(&s));
    let (yg, yf, steps, _) = both(
        &s,
        PointGravity {
            mu: mu_of(&s).unwrap(),
        },
    );
    assert_eq!(steps, 111_763);
    assert_same_bits(&yg, &yf, "RMA 3-point, one orbit");
}

/// Case 5b as shipped (3-point, n = 23, 5000 s) and on the staggered scheme.
#[test]
fn case5b_three_point_same_bits_as_generic_rk4() {
    let s = tether_common::load("case5b.ron");
    assert!(uses_fast_path(&s));
    let (yg, yf, steps, _) = both(&s, NoForce);
    assert_eq!(steps, 250_000);
    assert_same_bits(&yg, &yf, "case 5b 3-point, 5000 s");
}

#[test]
fn case5b_same_bits_as_generic_rk4() {
    let mut s = tether_common::load("case5b.ron");
    s.model.formulation = TetherModel::ContinuumStaggered;
    assert!(uses_fast_path(&s));
    let (yg, yf, steps, _) = both(&s, NoForce);
    assert_eq!(steps, 250_000);
    assert_same_bits(&yg, &yf, "case 5b staggered, 5000 s");
}

/// Fixed ends (case 1's string) and a free end plus interior design nodes.
#[test]
fn fixed_ends_and_design_nodes_same_bits() {
    let mut s = tether_common::load("case1_string.ron");
    s.model.formulation = TetherModel::ContinuumStaggered;
    assert!(uses_fast_path(&s));
    let (yg, yf, _, _) = both(&s, NoForce);
    assert_same_bits(&yg, &yf, "case 1 staggered (fixed ends)");
    let s3 = tether_common::load("case1_string.ron");
    assert!(uses_fast_path(&s3));
    let (yg3, yf3, _, _) = both(&s3, NoForce);
    assert_same_bits(&yg3, &yf3, "case 1 3-point (fixed ends)");
    // Fixed ends do not move.
    let n = s.model.nodes;
    let m = Staggered::new(&TetherParams::from_scenario(&s), NoForce);
    let y0 = m.state_from(&initial_state(&s, m.node_masses()).expect("layout"));
    assert_eq!(&yf[0..6], &y0[0..6]);
    assert_eq!(
        &yf[9 * (n - 1)..9 * (n - 1) + 6],
        &y0[9 * (n - 1)..9 * (n - 1) + 6]
    );

    let mut s = rma_staggered();
    s.duration_s = 500.0;
    s.end_1 = EndBody::Mass(0.0);
    s.design_nodes = vec![
        DesignNode {
            node: 30,
            mass_kg: 40.0,
        },
        DesignNode {
            node: 70,
            mass_kg: 15.0,
        },
    ];
    let (yg, yf, _, _) = both(
        &s,
        PointGravity {
            mu: mu_of(&s).unwrap(),
        },
    );
    assert_same_bits(&yg, &yf, "RMA staggered with design nodes, free tip");
}

/// The whole run flow: `run` (which selects the fast path) and `run_with_model` (generic)
/// emit the same samples and the same summary, to the bit.
#[test]
fn run_selects_fast_path_with_identical_samples_and_summary() {
    for (name, s) in [
        ("case 6", tether_common::load("case6.ron")),
        ("case 5b (3-point)", tether_common::load("case5b.ron")),
        ("RMA 3-point, 2000 s", {
            let mut s = tether_common::load("rma.ron");
            s.duration_s = 2000.0;
            s
        }),
        ("RMA staggered, 2000 s", {
            let mut s = rma_staggered();
            s.duration_s = 2000.0;
            s
        }),
    ] {
        assert!(uses_fast_path(&s), "{name}");
        let mut a = Vec::new();
        let ra = run(&s, &NoMonitor, &mut |x| a.push(x.clone())).expect("run");
        let p = TetherParams::from_scenario(&s);
        let mut b = Vec::new();
        let mut sink = |x: &Sample| b.push(x.clone());
        let three = s.model.formulation == TetherModel::Continuum;
        let st = s.model.stencil;
        let rb = match (mu_of(&s), three) {
            (Some(mu), false) => run_with_model(
                &s,
                Staggered::new(&p, PointGravity { mu }),
                &NoMonitor,
                &mut sink,
            ),
            (None, false) => run_with_model(&s, Staggered::new(&p, NoForce), &NoMonitor, &mut sink),
            (Some(mu), true) => run_with_model(
                &s,
                Continuum::new(&p, st, PointGravity { mu }),
                &NoMonitor,
                &mut sink,
            ),
            (None, true) => {
                run_with_model(&s, Continuum::new(&p, st, NoForce), &NoMonitor, &mut sink)
            }
        }
        .expect("generic run");
        assert_eq!(a.len(), b.len(), "{name}: sample count");
        assert!(a == b, "{name}: samples differ");
        // the summaries say which path ran (issue 17 item 5), and agree in everything else
        assert_eq!(ra.stats.path, KernelPath::Fused, "{name}");
        assert_eq!(ra.stats.isa, mxer::simd::detected(), "{name}");
        assert_eq!(ra.not_fast, None, "{name}");
        assert_eq!(rb.stats.path, KernelPath::Generic, "{name}");
        assert_eq!(rb.not_fast, Some(NotFast::Requested), "{name}");
        let mut rb = rb;
        rb.stats.path = ra.stats.path;
        rb.stats.isa = ra.stats.isa;
        rb.not_fast = None;
        assert!(ra == rb, "{name}: summaries differ");
    }
}

/// What stays on the generic path: damping, slack, other methods, other formulations.
#[test]
fn selection_rule() {
    let s = rma_staggered();
    assert!(uses_fast_path(&s));
    let mut d = s.clone();
    d.tether.strain_rate_damping_s = 0.01;
    assert_eq!(fast_path(&d), Err(NotFast::Damping));
    let mut d = s.clone();
    d.tether.slack = true;
    assert_eq!(fast_path(&d), Err(NotFast::Slack));
    let mut d = s.clone();
    d.tether.area_moment_m4 = 1e-12;
    assert_eq!(fast_path(&d), Err(NotFast::Bending));
    let mut d = s.clone();
    d.integrator.method = Method::Rk6;
    assert_eq!(fast_path(&d), Err(NotFast::Method));
    let mut five = tether_common::load("rma.ron");
    five.model.stencil = Stencil::Five;
    assert_eq!(fast_path(&five), Err(NotFast::FivePointStencil));
    let mut bead = tether_common::load("rma.ron");
    bead.model.formulation = TetherModel::BeadSpring;
    assert_eq!(fast_path(&bead), Err(NotFast::Formulation));
    // the run's summary names the reason and the generic path
    let mut d = s.clone();
    d.tether.strain_rate_damping_s = 0.01;
    d.duration_s = 10.0;
    let r = run(&d, &NoMonitor, &mut |_| {}).expect("damped run");
    assert_eq!(r.stats.path, KernelPath::Generic);
    assert_eq!(r.stats.isa, mxer::simd::Isa::baseline());
    assert_eq!(r.not_fast, Some(NotFast::Damping));
    // the model-level gate agrees: damping is refused by FastRk4::new too
    let mut p = TetherParams::from_scenario(&s);
    p.damping_c = 0.01;
    assert!(FastRk4::new(&Staggered::new(&p, NoForce)).is_none());
}

/// A step far above the stability bound blows up: both paths fail the same way, at the
/// same time, with the same last good state.
#[test]
fn blow_up_is_reported_like_the_generic_path() {
    let mut s = tether_common::load("case6.ron");
    s.integrator.dt_s = 0.2;
    s.duration_s = 200.0;
    let ea = run(&s, &NoMonitor, &mut |_| {}).expect_err("unstable");
    let p = TetherParams::from_scenario(&s);
    let g = PointGravity {
        mu: mu_of(&s).expect("case 6 orbits the Earth"),
    };
    let eb =
        run_with_model(&s, Staggered::new(&p, g), &NoMonitor, &mut |_| {}).expect_err("unstable");
    assert_eq!(format!("{ea}"), format!("{eb}"));
}

/// Issue 17 item 5: the RMA scenario and the capture campaigns take the fused path, on the
/// widest instruction set, and say so.
#[test]
fn rma_and_capture_campaigns_take_the_fused_path() {
    let mut s = tether_common::load("rma.ron");
    assert_eq!(fast_path(&s), Ok(()));
    s.duration_s = 50.0;
    let r = run(&s, &NoMonitor, &mut |_| {}).expect("rma");
    assert_eq!(r.stats.path, KernelPath::Fused);
    assert_eq!(r.stats.isa, mxer::simd::detected());
    assert_eq!(r.not_fast, None);
    for name in [
        "capture_quick.ron",
        "capture_table2.ron",
        "capture_convergence.ron",
    ] {
        let sc = capture_scenario(name);
        let plan = mxer::capture::window::base_plan(&sc).expect("plan");
        let k =
            mxer::capture::flight::kernel_of(&plan, &mxer::capture::window::nominal_params(&sc));
        assert_eq!(k.orbit, KernelPath::Fused, "{name}: {:?}", k.not_fast);
        assert_eq!(k.isa, mxer::simd::detected(), "{name}");
    }
}

fn capture_scenario(name: &str) -> mxer::capture::CaptureScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)) {
        Ok(mxer::scenario::Scenario::Capture(s)) => *s,
        Ok(_) => panic!("{path}: not a capture scenario"),
        Err(e) => panic!("{e}"),
    }
}

/// Issue 17 item 1: every instruction set this machine has gives the baseline's bits on the
/// RMA orbit (both schemes, one whole orbit) and on a capture sample's tether (the Table 2
/// campaign's nominal sample, 2000 s). Bound 0: see `mxer::simd` (IEEE operations are
/// correctly rounded at every width; no contraction, no approximate reciprocals, no
/// reordered reductions).
#[test]
fn every_isa_gives_the_baseline_bits() {
    use mxer::simd::{available, Isa};
    let sc = capture_scenario("capture_table2.ron");
    let plan = mxer::capture::window::base_plan(&sc).expect("plan");
    let mut cap =
        mxer::capture::flight::tether_scenario(&plan, &mxer::capture::window::nominal_params(&sc));
    cap.duration_s = 2000.0;
    let mut rma3 = tether_common::load("rma.ron");
    rma3.duration_s = 3000.0;
    let mut rmas = rma_staggered();
    rmas.duration_s = 3000.0;
    for (name, s) in [
        ("RMA staggered", rmas),
        ("RMA 3-point", rma3),
        ("capture sample", cap),
    ] {
        let p = TetherParams::from_scenario(&s);
        let g = PointGravity {
            mu: mu_of(&s).expect("orbit"),
        };
        let (fast, y0) = if s.model.formulation == TetherModel::Continuum {
            let m = Continuum::new(&p, s.model.stencil, g);
            let lay = initial_state(&s, m.node_masses()).expect("layout");
            (FastRk4::new_three(&m).expect("fused"), m.state_from(&lay))
        } else {
            let m = Staggered::new(&p, g);
            let lay = initial_state(&s, m.node_masses()).expect("layout");
            (FastRk4::new(&m).expect("fused"), m.state_from(&lay))
        };
        let mut base = y0.clone();
        let mut f = fast.clone().with_isa(Isa::baseline()).expect("baseline");
        let (st, _) = f
            .propagate(&mut base, s.integrator.dt_s, s.duration_s)
            .expect("run");
        assert_eq!(st.isa, Isa::baseline());
        for isa in available() {
            let mut y = y0.clone();
            let mut f = fast.clone().with_isa(isa).expect("available");
            let (st, _) = f
                .propagate(&mut y, s.integrator.dt_s, s.duration_s)
                .expect("run");
            assert_eq!(st.isa, isa);
            assert_same_bits(&base, &y, &format!("{name} on {isa}"));
        }
    }
}

/// Issue 17 item 1: the widest instruction set the CPU reports (`/proc/cpuinfo` flags, read
/// independently of `is_x86_feature_detected!`) is the one that runs.
#[test]
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn the_widest_isa_of_the_cpu_runs() {
    use mxer::simd::Isa;
    let info = std::fs::read_to_string("/proc/cpuinfo").expect("/proc/cpuinfo");
    let flags: Vec<&str> = info
        .lines()
        .find(|l| l.starts_with("flags"))
        .expect("a flags line")
        .split_whitespace()
        .collect();
    let want = if flags.contains(&"avx512f") {
        Isa::Avx512
    } else if flags.contains(&"avx2") {
        Isa::Avx2
    } else {
        Isa::Sse2
    };
    assert_eq!(mxer::simd::detected(), want);
    let mut s = rma_staggered();
    s.duration_s = 10.0;
    let r = run(&s, &NoMonitor, &mut |_| {}).expect("rma");
    assert_eq!(r.stats.isa, want);
    // a variant the CPU lacks is refused, not silently replaced
    for isa in [Isa::Avx2, Isa::Avx512] {
        if isa > want {
            assert!(!mxer::simd::available().contains(&isa));
            assert!(mxer::simd::run_on(isa, Nop).is_err());
        }
    }
}

#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
struct Nop;
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
impl mxer::simd::Kernel for Nop {
    type Output = ();
    fn run(self) {}
}

/// Solo fused integrators and start states of `count` dispersed samples of a capture
/// campaign (stream i at 333 % variance scaling: lengths, masses, modulus, area and mass
/// per length differ per lane, and so do the start states).
fn capture_lanes(
    name: &str,
    count: usize,
) -> (mxer::capture::flight::FlightPlan, Vec<(FastRk4, Vec<f64>)>) {
    use mxer::capture::window::{base_plan, deviations, perturbed};
    let sc = capture_scenario(name);
    let plan = base_plan(&sc).expect("plan");
    let solo = (0..count)
        .map(|i| {
            let p = perturbed(&sc, &deviations(&sc, i, 333.0));
            let s = mxer::capture::flight::tether_scenario(&plan, &p);
            let m = Staggered::new(
                &TetherParams::from_scenario(&s),
                PointGravity {
                    mu: mu_of(&s).expect("orbit"),
                },
            );
            let lay = initial_state(&s, m.node_masses()).expect("layout");
            (FastRk4::new(&m).expect("fused"), m.state_from(&lay))
        })
        .collect();
    (plan, solo)
}

/// Every lane of `LanesRk4::<W>` over `solo` (in groups of W, the last one short) against
/// its solo fused run to `t_end`: max |Δ| = 0 (each lane performs the solo operations, see
/// `mxer::tether::LanesRk4`).
fn lanes_match_solo<const W: usize>(solo: &[(FastRk4, Vec<f64>)], dt: f64, t_end: f64) {
    let cfg = IntegratorConfig::new(Method::Rk4, dt);
    for (g, group) in solo.chunks(W).enumerate() {
        let fast: Vec<FastRk4> = group.iter().map(|(f, _)| f.clone()).collect();
        let mut lanes = LanesRk4::<W>::new(&fast).expect("one ensemble");
        let mut ys: Vec<Vec<f64>> = group.iter().map(|(_, y)| y.clone()).collect();
        let mut refs: Vec<&mut [f64]> = ys.iter_mut().map(|y| y.as_mut_slice()).collect();
        let res = lanes.integrate(&cfg, &mut refs, t_end, &mut || {
            std::ops::ControlFlow::Continue(())
        });
        for (l, ((f, y0), y)) in group.iter().zip(&ys).enumerate() {
            let mut yref = y0.clone();
            let (st, t) = f.clone().propagate(&mut yref, dt, t_end).expect("solo");
            let (sl, tl) = res[l].as_ref().expect("lane");
            assert_eq!((sl.steps, sl.path), (st.steps, KernelPath::Ensemble));
            assert_eq!(tl.to_bits(), t.to_bits());
            assert_same_bits(y, &yref, &format!("W = {W}, group {g}, lane {l}"));
        }
    }
}

/// Issue 17 item 2: ensemble lanes give every sample its solo fused bits, at W = 1, 4, 8
/// and with a remainder (5 samples at W = 4), over the whole pre-window orbit of the quick
/// campaign (n = 13, the `fly_fast` step count) and 1000 s of the Table 2 campaign's tether
/// (n = 100).
#[test]
fn ensemble_lanes_give_each_sample_its_solo_bits() {
    let (plan, solo) = capture_lanes("capture_quick.ron", 8);
    let dt = plan.integrator.dt_s;
    let lo = plan.t_capture_s - plan.half_window_s;
    let t_switch = ((lo - dt) / dt).floor() * dt;
    assert!(t_switch > 1000.0, "a whole pre-window orbit: {t_switch} s");
    lanes_match_solo::<1>(&solo[..3], dt, t_switch);
    lanes_match_solo::<4>(&solo, dt, t_switch);
    lanes_match_solo::<8>(&solo, dt, t_switch);
    lanes_match_solo::<4>(&solo[..5], dt, t_switch);
    let (plan, solo) = capture_lanes("capture_table2.ron", 5);
    lanes_match_solo::<4>(&solo, plan.integrator.dt_s, 1000.0);
    assert_eq!(
        LanesRk4::<4>::new(&[]).map(|_| ()),
        Err(LanesError::Count { w: 4, got: 0 })
    );
}
