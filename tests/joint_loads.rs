//! Spatial joint, loads and thrust: the exact worst over the moment direction against its
//! closed form, the load case's scale law (a pure moment costs the same torques at any
//! size, joint forces scale as 1/length), the workspace load map (its defining property,
//! its agreement with the 90° sweep, the same bits on 1 and 2 threads), the actuator
//! ratings by hand, and thrust from torques (round trip, virtual work, the worst-case
//! error bound attained, the symmetric pose's closed form, the legs' 3-fold symmetry).

use std::path::PathBuf;

use mxer::catalogue::Scenario;
use mxer::joint::kinematics::{self, Pose, V3};
use mxer::joint::scenario::{ActuatorSpec, LoadMapSpec};
use mxer::joint::{loads, thrust, JointScenario};
use mxer::monitor::NoMonitor;
use mxer::rng::Rng;

fn load(name: &str) -> JointScenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    match mxer::scenario::load(&p) {
        Ok(Scenario::Joint(s)) => *s,
        other => panic!("{name}: {other:?}"),
    }
}

/// With no constant term, max over χ of |b cos χ + c sin χ| is the larger singular value of
/// [b c]: √(λ_max of the 2×2 Gram matrix). With one, the result is never below a dense
/// 100 000-point sampling and exceeds it by at most the sampling's O(Δχ²) error.
#[test]
fn the_worst_moment_direction_is_exact() {
    let mut rng = Rng::seed(11);
    let v = |r: &mut Rng| V3::new(r.normal(), r.normal(), r.normal());
    for _ in 0..200 {
        let (b, c) = (v(&mut rng), v(&mut rng));
        let (bb, cc, bc) = (b.dot(&b), c.dot(&c), b.dot(&c));
        let lmax = 0.5 * (bb + cc) + (0.25 * (bb - cc).powi(2) + bc * bc).sqrt();
        let (got, _) = loads::max_on_circle(&V3::zeros(), &b, &c);
        assert!(
            (got - lmax.sqrt()).abs() < 1e-12 * lmax.sqrt(),
            "{got} vs {}",
            lmax.sqrt()
        );
        let a = v(&mut rng);
        let (got, chi) = loads::max_on_circle(&a, &b, &c);
        let n = 100_000;
        let dense = (0..n)
            .map(|k| {
                let x = std::f64::consts::TAU * k as f64 / n as f64;
                (a + b * x.cos() + c * x.sin()).norm()
            })
            .fold(0.0_f64, f64::max);
        let scale = a.norm() + b.norm() + c.norm();
        assert!(got >= dense - 1e-12 * scale, "{got} < {dense}");
        assert!(got - dense < 1e-8 * scale, "{got} vs {dense}");
        assert!(((a + b * chi.cos() + c * chi.sin()).norm() - got).abs() < 1e-12 * scale);
    }
}

/// Dimensional analysis: the solar-array design is the demo ×1.75 (legs turned by 90°). A
/// pure moment costs the same actuator torques and bearing bending moments at any scale;
/// the joint forces scale as 1/length. Over the 90° pitch with a full azimuth turn both
/// peaks must agree to round-off (the 1° sweep maps onto itself under the 90° turn).
#[test]
fn the_load_case_obeys_its_scale_law() {
    let (d, s) = (load("joint_demo.ron"), load("joint_solar_array.ron"));
    let (xd, xs) = (
        mxer::joint::run(&d, &NoMonitor),
        mxer::joint::run(&s, &NoMonitor),
    );
    // Thrust from torques is scale-free too (k and the inverse condition number of the map
    // from [F·L, M1, M2]); over tilt ≤ 90° both designs reach every cell of the 30° grid,
    // which the 90° turn of the legs maps onto itself.
    let (td, ts) = (xd.thrust.unwrap(), xs.thrust.unwrap());
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(
        rel(
            td.hemisphere_worst_amplification.value,
            ts.hemisphere_worst_amplification.value
        ) < 1e-9
    );
    assert!(
        rel(
            td.hemisphere_worst_inverse_condition.value,
            ts.hemisphere_worst_inverse_condition.value
        ) < 1e-9
    );
    let (rd, rs) = (
        xd.loads.expect("demo loads"),
        xs.loads.expect("solar loads"),
    );
    assert!(rel(rd.peak_torque_lbf_in, rs.peak_torque_lbf_in) < 1e-9);
    assert!(rel(rd.peak_base_moment_lbf_in, rs.peak_base_moment_lbf_in) < 1e-9);
    assert!(rel(rd.peak_distal_moment_lbf_in, rs.peak_distal_moment_lbf_in) < 1e-9);
    assert!(rel(rd.peak_force_lbf, 1.75 * rs.peak_force_lbf) < 1e-9);
    // The peak torque is about the applied moment: the 820 lbf·ft = 9840 lbf·in case
    // gives 9798 (within 1 %, not a calibration: nothing was fitted).
    assert!(rel(rs.peak_torque_lbf_in, 9840.0) < 0.01);
}

/// The workspace load map: the same bits on 1 and 2 threads; at the sweep's plunge and
/// tilt 90° its worst over azimuth (5° grid, which holds the sweep's peak azimuth 30°)
/// equals the sweep's peak; no grid pose evaluated directly exceeds its level's peak.
#[test]
fn the_workspace_load_map() {
    let s = load("joint_solar_array.ron");
    let g = s.geometry.geometry();
    let l = s.loads.clone().unwrap();
    let spec = LoadMapSpec {
        tilt_step_deg: 6.0,
        azimuth_step_deg: 5.0,
        plunge_levels: 3,
    };
    let run = |n| {
        mxer::campaign::on_threads(n, || {
            loads::workspace_map(
                &g,
                &l,
                &spec,
                s.singularity_margin,
                s.geometry.plunge_nominal,
                s.length_unit,
            )
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    let sweep = loads::sweep(&g, &l, s.geometry.plunge_nominal, s.length_unit);
    let at90 = a
        .torque_by_tilt
        .iter()
        .find(|(t, _)| *t == 90.0)
        .and_then(|(_, v)| *v)
        .expect("tilt 90 on the grid, all azimuths free");
    assert!(
        (at90 - sweep.peak_torque_lbf_in).abs() < 1e-9 * at90,
        "{at90} vs {}",
        sweep.peak_torque_lbf_in
    );
    let lvl = &a.levels[a.sweep_level];
    assert_eq!(lvl.plunge, s.geometry.plunge_nominal);
    let mut rng = Rng::seed(3);
    let mut checked = 0;
    while checked < 100 {
        let tilt = 6.0 * rng.below(30) as f64;
        let az = 5.0 * rng.below(72) as f64;
        let Some(pose) = Pose::from_angles(tilt.to_radians(), az.to_radians(), lvl.plunge) else {
            continue;
        };
        let Ok(th) = kinematics::reach(&g, &pose, None) else {
            continue;
        };
        if kinematics::measures(&g, &th, &pose).min() < s.singularity_margin {
            continue;
        }
        let (w, _) = loads::worst_case(&g, &th, &pose, l.moment_lbf_ft * 12.0, &V3::zeros())
            .expect("free pose");
        for i in 0..3 {
            assert!(w.torque_lbf_in[i] <= lvl.torque.value * (1.0 + 1e-12));
            assert!(w.joint_force_lbf[i] <= lvl.force.value * (1.0 + 1e-12));
            if tilt <= 90.0 {
                assert!(w.torque_lbf_in[i] <= lvl.hemisphere_torque.value * (1.0 + 1e-12));
            }
        }
        checked += 1;
    }
}

/// The ratings by hand: 1 lbf·in = 0.112 984 829 N·m; output = motor torque × ratio × η;
/// each capacity is the lesser of the motor's and the gear's; margin = capacity/demand − 1;
/// the verdict flips where the demand crosses the repeated-peak capacity.
#[test]
fn actuator_ratings_by_hand() {
    assert!((loads::NM_PER_LBF_IN - 0.112_984_829).abs() < 1e-9);
    let a = ActuatorSpec {
        name: "test".into(),
        source: String::new(),
        motor_continuous_torque_nm: 0.5,
        motor_stall_torque_nm: 5.0,
        gear_ratio: 100.0,
        gear_efficiency: 0.8,
        gear_rated_torque_nm: 30.0,
        gear_repeated_peak_torque_nm: 300.0,
        gear_momentary_peak_torque_nm: 600.0,
    };
    // Motor: 0.5·100·0.8 = 40 N·m continuous (gear rated 30 limits), 400 N·m at stall
    // (gear repeated peak 300 limits; momentary 600 does not, so the stall's 400 does).
    let k = 1.0 / 0.112_984_829_027_616_7;
    let cap = 300.0 * k;
    let c = loads::rate(
        &a,
        &[
            ("at".into(), cap * (1.0 - 1e-9)),
            ("over".into(), 2.0 * cap),
        ],
    );
    assert!((c.motor_continuous_output_lbf_in - 40.0 * k).abs() < 1e-9);
    assert!((c.motor_stall_output_lbf_in - 400.0 * k).abs() < 1e-9);
    let lines = &c.demands[1].lines;
    assert_eq!(lines[0].limited_by, "gear rated");
    assert!((lines[0].capacity_lbf_in - 30.0 * k).abs() < 1e-9);
    assert_eq!(lines[1].limited_by, "gear repeated peak");
    assert!((lines[1].margin + 0.5).abs() < 1e-12);
    assert_eq!(lines[2].limited_by, "motor stall");
    assert!((lines[2].capacity_lbf_in - 400.0 * k).abs() < 1e-9);
    assert!(c.demands[0].carries && !c.demands[1].carries);
    // ratio needed at stall: demand / (stall · η) = 2·300 N·m / 4 N·m = 150.
    assert!((c.demands[1].ratio_needed_at_stall - 150.0).abs() < 1e-9);
}

/// Thrust from torques, 300 random singularity-free poses of the solar-array design:
/// a known wrench [F along p, M ⊥ p] goes through the full-chain statics and comes back to
/// round-off; for arbitrary measured torques the recovered wrench does the same virtual
/// work as the torques along each actuator's finite-difference motion
/// (Σ τ_i θ̇_i + M·ω + F·ċ = 0, an independent path through the forward kinematics); the
/// worst-case thrust error bound k·ε·F is attained at the box corner sign(r_F) and no
/// random error in the box exceeds it; k ≥ 1.
#[test]
fn thrust_from_torques_round_trip_and_virtual_work() {
    let s = load("joint_solar_array.ron");
    let g = s.geometry.geometry();
    let mut rng = Rng::seed(17);
    let h = 1e-6;
    let mut tested = 0;
    while tested < 300 {
        let tilt = rng.uniform() * 105.0_f64.to_radians();
        let az = rng.uniform() * std::f64::consts::TAU;
        let plunge = g.plunge_min + (g.plunge_max - g.plunge_min) * rng.uniform();
        let Some(pose) = Pose::from_angles(tilt, az, plunge) else {
            continue;
        };
        let Ok(th) = kinematics::reach(&g, &pose, None) else {
            continue;
        };
        if kinematics::measures(&g, &th, &pose).min() < 0.05 {
            continue;
        }
        let (p, e1, e2) = thrust::basis(&pose);
        assert!(e1.dot(&p).abs() < 1e-14 && e2.dot(&p).abs() < 1e-14);
        let w = [
            100.0 * rng.normal(),
            300.0 * rng.normal(),
            300.0 * rng.normal(),
        ];
        let st = loads::full_chain(&g, &th, &pose, &(e1 * w[1] + e2 * w[2]), &(p * w[0])).unwrap();
        let back = thrust::thrust_from_torques(&g, &th, &pose, &st.torque).unwrap();
        let scale = w[0].abs() + (w[1].abs() + w[2].abs()) / g.char_length;
        let err = (back[0] - w[0]).abs()
            + ((back[1] - w[1]).abs() + (back[2] - w[2]).abs()) / g.char_length;
        assert!(err < 1e-10 * scale, "round trip {err:e} (scale {scale})");
        // Arbitrary measured torques: virtual work of the recovered wrench.
        let tau = [rng.normal(), rng.normal(), rng.normal()].map(|x| 1000.0 * x);
        let wr = thrust::thrust_from_torques(&g, &th, &pose, &tau).unwrap();
        let (f, m) = (p * wr[0], e1 * wr[1] + e2 * wr[2]);
        let tscale = tau.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        for j in 0..3 {
            let (mut a, mut b) = (th, th);
            a[j] += h;
            b[j] -= h;
            let (pa, pb) = (
                kinematics::forward(&g, &a).unwrap(),
                kinematics::forward(&g, &b).unwrap(),
            );
            let omega = 2.0 * pose.n.cross(&((pa.n - pb.n) / (2.0 * h)));
            let cdot = (pa.centre() - pb.centre()) / (2.0 * h);
            let power = tau[j] + m.dot(&omega) + f.dot(&cdot);
            let sc = tscale + m.norm() + f.norm() * g.link_length;
            assert!(
                power.abs() < 1e-6 * sc,
                "virtual work {power:e} (scale {sc})"
            );
        }
        // The error bound, attained and not exceeded.
        let c = thrust::conditioning(&g, &th, &pose).unwrap();
        assert!(c.amplification >= 1.0 - 1e-12);
        let a = thrust::gimbal_map(&g, &th, &pose).unwrap();
        let inv = a.try_inverse().unwrap();
        let f0 = 100.0;
        let t0 = c.torque_per_thrust.map(|x| x * f0);
        let tmax = t0.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let eps = 0.01;
        let corner: [f64; 3] = [0, 1, 2].map(|i| t0[i] + eps * tmax * inv[(0, i)].signum());
        let got = thrust::thrust_from_torques(&g, &th, &pose, &corner).unwrap()[0] - f0;
        let bound = eps * c.amplification * f0;
        assert!((got - bound).abs() < 1e-9 * bound, "{got} vs {bound}");
        for _ in 0..20 {
            let t: [f64; 3] = [0, 1, 2].map(|i| t0[i] + eps * tmax * (2.0 * rng.uniform() - 1.0));
            let e = thrust::thrust_from_torques(&g, &th, &pose, &t).unwrap()[0] - f0;
            assert!(e.abs() <= bound * (1.0 + 1e-9));
            let wr = thrust::thrust_from_torques(&g, &th, &pose, &t).unwrap();
            assert!(wr[1].hypot(wr[2]) <= eps * c.moment_arm * f0 * (1.0 + 1e-9));
        }
        tested += 1;
    }
}

/// At tilt 0 the three legs share the thrust alike (τ_i = t, r_F = [1, 1, 1]/(3t)), so the
/// amplification is exactly 1; the three legs at 120° make the map 120°-periodic in
/// azimuth: k(tilt, az) = k(tilt, az + 120°). Both on the shipped map (30° azimuth grid).
#[test]
fn thrust_conditioning_symmetries() {
    let s = load("joint_solar_array.ron");
    let r = mxer::joint::run(&s, &NoMonitor).thrust.expect("thrust");
    assert!(r.round_trip < 1e-12, "{}", r.round_trip);
    for c in &r.cells[0] {
        let k = c.conditioning.unwrap().amplification;
        assert!((k - 1.0).abs() < 1e-12, "{k}");
    }
    let na = r.cells[0].len();
    assert_eq!(na, 12);
    let mut compared = 0;
    for row in &r.cells {
        for a in 0..na {
            let (x, y) = (row[a].conditioning, row[(a + 4) % na].conditioning);
            assert_eq!(x.is_some(), y.is_some(), "tilt {}", row[a].tilt_deg);
            if let (Some(x), Some(y)) = (x, y) {
                assert!((x.amplification - y.amplification).abs() < 1e-9 * x.amplification);
                assert!((x.inverse_condition - y.inverse_condition).abs() < 1e-9);
                compared += 1;
            }
        }
    }
    assert!(compared > 60, "{compared}");
}

/// The distal plate's angular velocity from finite differences of the kinematics alone:
/// ω× ≈ (R(θ + h e_j) − R(θ − h e_j)) R(θ)ᵀ / 2h, R the mirrored plate's orientation from
/// forward kinematics (no Jacobian, no statics).
fn omega_fd(g: &kinematics::Geometry, th: &[f64; 3], j: usize, h: f64) -> V3 {
    let (mut a, mut b) = (*th, *th);
    a[j] += h;
    b[j] -= h;
    let r = |t: &[f64; 3]| kinematics::forward(g, t).unwrap().rotation();
    let w = (r(&a) - r(&b)) * r(th).transpose() / (2.0 * h);
    V3::new(
        0.5 * (w[(2, 1)] - w[(1, 2)]),
        0.5 * (w[(0, 2)] - w[(2, 0)]),
        0.5 * (w[(1, 0)] - w[(0, 1)]),
    )
}

/// Item 17: a roll moment about the pointing axis p is not carried by the constraints.
/// Virtual work with the plate's rotation from finite differences of the forward
/// kinematics (independent of the Jacobian and of the statics code) gives the torques of a
/// unit moment about p, τ_j = −p·ω_j; the full chain must agree. At tilt 90°, azimuth 0
/// (demo design, legs at 0/120/240°) they are (0, 0.80, −0.80) per unit moment, not zero;
/// only the moment about the midplane normal n is free.
#[test]
fn a_moment_about_the_pointing_axis_costs_actuator_torque() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let mut rng = Rng::seed(17);
    let mut tested = 0;
    let mut poses = vec![(90.0_f64, 0.0_f64, 3.3_f64)];
    while poses.len() < 60 {
        poses.push((
            5.0 + 95.0 * rng.uniform(),
            360.0 * rng.uniform(),
            3.0 + 0.6 * rng.uniform(),
        ));
    }
    for (k, (tilt, az, plunge)) in poses.into_iter().enumerate() {
        let pose = Pose::from_angles(tilt.to_radians(), az.to_radians(), plunge).unwrap();
        let Ok(th) = kinematics::reach(&g, &pose, None) else {
            continue;
        };
        if kinematics::measures(&g, &th, &pose).min() < 0.05 {
            continue;
        }
        let p = pose.pointing();
        let full = loads::full_chain(&g, &th, &pose, &p, &V3::zeros()).unwrap();
        let vw = [0, 1, 2].map(|j| -p.dot(&omega_fd(&g, &th, j, 1e-6)));
        for j in 0..3 {
            assert!(
                (full.torque[j] - vw[j]).abs() < 1e-6,
                "tilt {tilt} az {az}: full chain {:?} vs virtual work {vw:?}",
                full.torque
            );
        }
        // The roll moment's torques are those of its part ⊥ n: p − (p·n) n.
        let perp = p - pose.n * p.dot(&pose.n);
        let fp = loads::full_chain(&g, &th, &pose, &perp, &V3::zeros()).unwrap();
        assert!((0..3).all(|j| (fp.torque[j] - full.torque[j]).abs() < 1e-9));
        assert!(perp.norm() > 0.04, "p ∦ n at tilt {tilt}");
        if k == 0 {
            let want = [0.0, 0.80, -0.80];
            for j in 0..3 {
                assert!(
                    (vw[j] - want[j]).abs() < 0.005,
                    "tilt 90 az 0: {vw:?} vs {want:?}"
                );
            }
        }
        tested += 1;
    }
    assert!(tested > 30, "{tested} poses tested");
}

/// The moment in any direction: the sweep's worst torque per leg is |τ_F| + |(T1, T2, Tp)|
/// (exact), never below the ⊥-pointing case, and attained by the direction it reports;
/// the solar-array design's 820 lbf·ft case gives 12,002 lbf·in against 9,798 (×1.22).
#[test]
fn the_moment_in_any_direction() {
    let s = load("joint_solar_array.ron");
    let r = mxer::joint::run(&s, &NoMonitor);
    let l = r.loads.unwrap();
    let a = &l.any_direction;
    assert!((a.peak_torque_lbf_in - 12_002.0).abs() < 0.5, "{a:?}");
    assert!((l.peak_torque_lbf_in - 9_798.0).abs() < 0.5);
    assert!((a.peak_torque_lbf_in / l.peak_torque_lbf_in - 1.22).abs() < 0.005);
    for smp in l.samples.iter().filter(|x| x.reachable) {
        for i in 0..3 {
            assert!(smp.torque_any_lbf_in[i] >= smp.torque_lbf_in[i] - 1e-9);
            assert!(smp.joint_force_any_lbf[i] >= smp.joint_force_lbf[i] - 1e-6);
        }
    }
    // The reported direction attains the peak: evaluate it through the full chain.
    let k = l
        .samples
        .iter()
        .position(|x| x.reachable && x.azimuth_deg == a.peak_torque_azimuth_deg)
        .unwrap();
    let smp = &l.samples[k];
    let g = loads::in_inches(&s.geometry.geometry(), s.length_unit);
    let pose = kinematics::forward(&g, &smp.actuator_rad).unwrap();
    let d = V3::from(smp.worst_any_dir);
    assert!((d.norm() - 1.0).abs() < 1e-12);
    let st = loads::full_chain(
        &g,
        &smp.actuator_rad,
        &pose,
        &(d * l.moment_lbf_in),
        &V3::zeros(),
    )
    .unwrap();
    let got = st.torque[a.peak_torque_leg].abs();
    assert!(
        (got - a.peak_torque_lbf_in).abs() < 1e-6 * got,
        "{got} vs {a:?}"
    );
}

/// max |a + B m| over the unit sphere: against dense sampling (a Fibonacci sphere of
/// 200 000 points: never above the exact value, below it by at most the sampling error);
/// with a = 0 it is B's largest singular value.
#[test]
fn the_worst_direction_on_the_sphere_is_exact() {
    let mut rng = Rng::seed(19);
    let v = |r: &mut Rng| V3::new(r.normal(), r.normal(), r.normal());
    let n = 200_000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let dirs: Vec<V3> = (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            V3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect();
    for case in 0..40 {
        let b = [v(&mut rng), v(&mut rng), v(&mut rng)];
        let a = if case % 4 == 0 {
            V3::zeros()
        } else {
            v(&mut rng) * (0.1 + 3.0 * rng.uniform())
        };
        let (got, m) = loads::max_on_sphere(&a, &b);
        let bm = nalgebra::Matrix3::from_columns(&b);
        assert!((m.norm() - 1.0).abs() < 1e-9);
        assert!(((a + bm * m).norm() - got).abs() < 1e-12 * got);
        let dense = dirs
            .iter()
            .map(|d| (a + bm * d).norm())
            .fold(0.0_f64, f64::max);
        let scale = a.norm() + bm.norm();
        assert!(got >= dense - 1e-12 * scale, "{got} < {dense}");
        assert!(got - dense < 1e-4 * scale, "case {case}: {got} vs {dense}");
        if case % 4 == 0 {
            let smax = bm.singular_values().max();
            assert!((got - smax).abs() < 1e-12 * smax);
        }
    }
}
