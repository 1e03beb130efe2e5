//! Spatial joint studies: orbit and eclipse closed forms, the tracking histories against
//! finite differences, the workspace map's determinism, the shipped scenarios end to end,
//! and the operator's follower through the tab API.

use std::path::PathBuf;

use mxer::catalogue::Scenario;
use mxer::joint::kinematics::{self, Pose};
use mxer::joint::scenario::{SunSpec, WorkspaceSpec};
use mxer::joint::{tracking, workspace, JointScenario};
use mxer::monitor::NoMonitor;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(name: &str) -> JointScenario {
    match mxer::scenario::load(&root().join("scenarios").join(name)) {
        Ok(Scenario::Joint(s)) => *s,
        other => panic!("{name}: {other:?}"),
    }
}

fn sun(beta: f64) -> SunSpec {
    SunSpec {
        altitude_km: 400.0,
        inclination_deg: 51.6,
        raan_deg: 0.0,
        beta_deg: Some(beta),
        date: None,
        samples_per_orbit: 3600,
        plunge: None,
        actuator_rate_limit_deg_s: 1.0,
    }
}

/// 400 km: period 2π√(r³/μ) = 92.56 min; the eclipse vanishes above β* = asin(R_E/r) =
/// 70.2°; the sampled eclipse fraction matches the closed form to one sample (1/3600).
#[test]
fn orbit_period_and_eclipse_closed_forms() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let t = tracking::track(&g, &sun(0.0), s.geometry.plunge_nominal, None);
    assert!(
        (t.period_s / 60.0 - 92.56).abs() < 0.005,
        "{}",
        t.period_s / 60.0
    );
    let r = tracking::EARTH_RADIUS_KM + 400.0;
    let beta_star = (tracking::EARTH_RADIUS_KM / r).asin().to_degrees();
    assert!((beta_star - 70.2).abs() < 0.05, "{beta_star}");
    assert_eq!(
        tracking::eclipse_fraction((beta_star + 0.01).to_radians(), r),
        0.0
    );
    assert!(tracking::eclipse_fraction((beta_star - 1.0).to_radians(), r) > 0.0);
    for beta in [0.0, 30.0, 60.0] {
        let t = tracking::track(&g, &sun(beta), s.geometry.plunge_nominal, None);
        assert!(
            (t.eclipse_fraction - t.eclipse_fraction_sampled).abs() <= 1.0 / 3600.0 + 1e-12,
            "β {beta}: {} vs {}",
            t.eclipse_fraction,
            t.eclipse_fraction_sampled
        );
    }
    // β = 0 at 400 km: R_E/r = 0.940987, (1/π) acos(√(1 − 0.885457)) = (1/π) acos(0.338442)
    // = 0.39010.
    assert!(
        (t.eclipse_fraction - 0.39010).abs() < 5e-5,
        "{}",
        t.eclipse_fraction
    );
}

/// β from a date: the sun's declination at the June solstice is +23.44°, so an equatorial
/// orbit (i = 0) has β = δ; and a polar orbit with the RAAN at the sun's RA has β = 0.
#[test]
fn beta_from_a_date() {
    let d = mxer::joint::scenario::Date {
        year: 2026,
        month: 6,
        day: 21,
    };
    let (ra, dec) = tracking::sun_ra_dec(tracking::julian_date(&d));
    assert!(
        (dec.to_degrees() - 23.44).abs() < 0.02,
        "{}",
        dec.to_degrees()
    );
    assert!((tracking::beta_angle(0.0, 0.0, ra, dec) - dec).abs() < 1e-12);
    assert!(tracking::beta_angle(std::f64::consts::FRAC_PI_2, ra, ra, dec).abs() < 1e-12);
    // J2000.0 epoch: JD 2451545.0 at 2000-01-01 12h, so 0h is 2451544.5.
    let j = tracking::julian_date(&mxer::joint::scenario::Date {
        year: 2000,
        month: 1,
        day: 1,
    });
    assert_eq!(j, 2_451_544.5);
}

/// The report's case (β = 0: tilt 90° while the azimuth turns fully) with the demo design:
/// reachable over the whole orbit; the actuator rates from the Jacobian match central
/// differences of the angle histories (O(dt²): bound 1e-3 of the peak rate); no actuator
/// wraps (each returns to its start after oscillating); the follower's pointing error
/// stays below the orbital rate × one sample (0.1° at 3600 samples).
#[test]
fn sun_tracking_at_beta_zero() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let t = tracking::track(&g, &sun(0.0), s.geometry.plunge_nominal, None);
    assert!(t.all_reachable);
    assert!((t.tilt_deg - 90.0).abs() < 1e-12);
    let dt = t.samples[1].t_s - t.samples[0].t_s;
    let peak = t.max_rate_deg_s.iter().fold(0.0_f64, |a, x| a.max(*x));
    for k in 1..t.samples.len() - 1 {
        for i in 0..3 {
            let fd = kinematics::wrap_pi(
                (t.samples[k + 1].actuator_deg[i] - t.samples[k - 1].actuator_deg[i]).to_radians(),
            )
            .to_degrees()
                / (2.0 * dt);
            assert!(
                (fd - t.samples[k].rate_deg_s[i]).abs() < 1e-3 * peak,
                "sample {k} leg {i}: {fd} vs {}",
                t.samples[k].rate_deg_s[i]
            );
        }
    }
    assert!(!t.wraps);
    for i in 0..3 {
        assert!(t.net_turn_deg[i].abs() < 1e-6, "{:?}", t.net_turn_deg);
    }
    let orbital = 360.0 / t.period_s * dt;
    assert!(
        t.max_pointing_error_deg <= orbital * 1.01 + 1e-9,
        "{} vs {orbital}",
        t.max_pointing_error_deg
    );
}

/// The workspace map gives the same bits on 1 and 2 threads.
#[test]
fn workspace_map_is_deterministic() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let w = WorkspaceSpec {
        tilt_step_deg: 3.0,
        azimuth_step_deg: 15.0,
        plunge_levels: 3,
    };
    let run = |n| mxer::campaign::on_threads(n, || workspace::map(&g, &w, 0.05, 3.3, &NoMonitor));
    let (a, b) = (run(1), run(2));
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

/// The free cone is the largest tilt whose every grid point (every azimuth) is reachable
/// with all measures ≥ margin: check the defining property directly on the map.
#[test]
fn the_free_cone_is_what_it_says() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let w = WorkspaceSpec {
        tilt_step_deg: 1.0,
        azimuth_step_deg: 10.0,
        plunge_levels: 1,
    };
    let r = workspace::map(&g, &w, 0.05, 3.3, &NoMonitor);
    let l = &r.levels[0];
    assert_eq!(l.plunge, 3.3);
    let cone = l.free_cone_deg;
    for a in 0..36 {
        for t in 0..=(cone as usize) {
            let m = workspace::point(
                &g,
                (t as f64).to_radians(),
                (a as f64 * 10.0).to_radians(),
                3.3,
            )
            .unwrap();
            assert!(m.min() >= 0.05);
        }
    }
    let az = l.limiting_azimuth_deg.to_radians();
    let next = workspace::point(&g, (cone + 1.0).to_radians(), az, 3.3);
    assert!(next.is_none_or(|m| m.min() < 0.05));
}

/// Every shipped joint scenario runs with no failed check.
#[test]
fn shipped_joint_scenarios_run() {
    for name in ["joint_demo.ron", "joint_solar_array.ron"] {
        let s = load(name);
        let r = mxer::joint::run(&s, &NoMonitor);
        assert!(!r.cancelled);
        assert!(mxer::catalogue::Results::Joint(Box::new(r.clone()))
            .failed_checks()
            .is_empty());
        assert!(!r.poses.is_empty());
    }
}

/// A pose out of reach is a result (reported per pose), not an error.
#[test]
fn out_of_reach_is_a_result() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let r = mxer::joint::evaluate(
        &g,
        &mxer::joint::PoseSpec::Pointing {
            tilt_deg: 170.0,
            azimuth_deg: 0.0,
            plunge: None,
        },
        3.3,
        0.05,
    );
    assert!(!r.reachable && r.why.is_some());
    let pose = Pose::from_angles(170.0_f64.to_radians(), 0.0, 3.3).unwrap();
    assert!(kinematics::inverse(&g, &pose, None).is_err());
}

/// The load sweep carries its poses (actuator angles) and the worst moment direction, so
/// the recorder draws them without solving kinematics: FK of the stored angles gives the
/// sweep's tilt and azimuth, and the direction is a unit vector perpendicular to the
/// pointing (the report's moment case, A 4.7.1).
#[test]
fn load_samples_carry_their_pose_and_moment_direction() {
    let s = load("joint_solar_array.ron");
    let r = mxer::joint::run(&s, &NoMonitor);
    let l = r.loads.expect("the solar-array scenario has a load sweep");
    let g = s.geometry.geometry();
    let mut checked = 0;
    for x in l.samples.iter().filter(|x| x.reachable) {
        let pose = kinematics::forward(&g, &x.actuator_rad).expect("FK of the stored angles");
        let p = pose.pointing();
        let want =
            kinematics::pointing_from_angles(l.tilt_deg.to_radians(), x.azimuth_deg.to_radians());
        assert!(
            (p - want).norm() < 1e-9,
            "az {}: pointing {p:?} vs {want:?}",
            x.azimuth_deg
        );
        let d = nalgebra::Vector3::from(x.worst_moment_dir);
        assert!((d.norm() - 1.0).abs() < 1e-12);
        assert!(d.dot(&p).abs() < 1e-12);
        checked += 1;
    }
    assert!(checked > 10, "only {checked} reachable samples");
}

/// Item 18: "greater than hemispherical" off the grid, at the nominal plunge and at the best
/// plunge of a 1-D search. The refined cone has its defining property at the limiting
/// azimuth (free just below it, not just above), lies within one tilt step of the grid's
/// cone, and the search's best beats every grid level and its own neighbours.
#[test]
fn the_hemisphere_claim_at_the_nominal_and_the_searched_plunge() {
    let s = load("joint_demo.ron");
    let g = s.geometry.geometry();
    let w = WorkspaceSpec {
        tilt_step_deg: 1.0,
        azimuth_step_deg: 5.0,
        plunge_levels: 4,
    };
    let r = workspace::map(&g, &w, 0.05, 3.3, &NoMonitor);
    let tol = workspace::CONE_TOL_DEG;
    let free = |t: f64, az: f64, p: f64| {
        workspace::point(&g, t.to_radians(), az.to_radians(), p).is_some_and(|m| m.min() >= 0.05)
    };
    let nom = r.nominal_cone.clone().expect("nominal cone");
    assert_eq!(nom.plunge, 3.3);
    assert!(free(nom.cone_deg - 2.0 * tol, nom.azimuth_deg, 3.3));
    assert!(!free(nom.cone_deg + 2.0 * tol, nom.azimuth_deg, 3.3));
    let grid = r.levels[r.nominal].free_cone_deg;
    assert!(
        nom.cone_deg >= grid - tol && nom.cone_deg < grid + w.tilt_step_deg,
        "{nom:?} vs {grid}"
    );
    assert!(nom.cone_deg > 90.0 && nom.cone_deg < 91.0, "{nom:?}");
    let best = r.best_cone.clone().expect("best cone");
    for l in &r.levels {
        assert!(
            best.cone_deg >= l.free_cone_deg,
            "{best:?} vs grid level {l:?}"
        );
    }
    let span = g.plunge_max - g.plunge_min;
    for dp in [-0.01, 0.01] {
        let c = workspace::free_cone(&g, best.plunge + dp * span, 0.05, 5.0);
        assert!(best.cone_deg >= c.cone_deg - tol, "{best:?} vs {c:?}");
    }
    assert!(best.cone_deg > 99.0, "{best:?}");
    // The claims name the plunge and the margin, and measure the excess over 90°.
    let claims = workspace::claims(&r);
    assert_eq!(claims.len(), 2);
    assert!(
        claims[0].name.contains("nominal plunge 3.3000") && claims[0].name.contains("margin 0.05")
    );
    assert!((claims[0].measured - (nom.cone_deg - 90.0)).abs() < 1e-12);
    assert!(claims[1]
        .name
        .contains(&format!("plunge {:.4}", best.plunge)));
    assert!(claims.iter().all(|c| c.passed));
}

/// Item 8: a sun-tracking orbit partly out of reach does not claim that each actuator
/// "oscillates and returns" (β = −20° on the solar-array design: tilt 110°, with net turns
/// of −33° and −140° over the reachable arcs); the fully reachable β = 0 orbit does.
#[test]
fn the_tracking_summary_says_what_the_actuators_do() {
    let s = load("joint_solar_array.ron");
    let g = s.geometry.geometry();
    let mut sp = s.sun_tracking.clone().unwrap();
    sp.beta_deg = Some(-20.0);
    let t = tracking::track(&g, &sp, s.geometry.plunge_nominal, None);
    assert!(!t.all_reachable && t.unreachable_samples > 0);
    assert_eq!(t.motion, tracking::Motion::Interrupted);
    assert!(
        t.net_turn_deg.iter().any(|x| x.abs() > 1.0),
        "{:?}",
        t.net_turn_deg
    );
    let mut sc = s.clone();
    sc.sun_tracking = Some(sp);
    sc.workspace = None;
    sc.loads = None;
    sc.thrust = None;
    let text = mxer::report::joint::joint_table(&mxer::joint::run(&sc, &NoMonitor));
    assert!(!text.contains("oscillates and returns"), "{text}");
    assert!(text.contains("OUT OF REACH"));
    sc.sun_tracking.as_mut().unwrap().beta_deg = Some(0.0);
    let r = mxer::joint::run(&sc, &NoMonitor);
    assert_eq!(
        r.tracking.as_ref().unwrap().motion,
        tracking::Motion::Returns
    );
    assert!(mxer::report::joint::joint_table(&r).contains("oscillates and returns"));
}

/// Item 19: the solar-array envelope over the β = 0 orbit against closed forms from the
/// actuator ranges: the lowest knee is at l·sin θ_max (θ_max = 206.7° > 180°: 2.36 in below
/// the base plane); θ passes 180° (a link horizontal, pointing out), so the knees reach
/// r_b + l = 7.00 in from the axis, outside Table 10's 5.5 in; the distal centre's lateral
/// reach at 90° tilt is P·sin 45° = 4.08 in. Both flags are raised and the claim fails.
#[test]
fn the_solar_array_envelope() {
    let s = load("joint_solar_array.ron");
    let mut sc = s.clone();
    sc.workspace = None;
    sc.loads = None;
    sc.thrust = None;
    let r = mxer::joint::run(&sc, &NoMonitor);
    let t = r.tracking.as_ref().unwrap();
    let e = &t.envelope;
    let (rb, l) = (s.geometry.base_radius, s.geometry.link_length);
    let zero = s.geometry.actuator_zero_deg[0];
    let th_max = t
        .actuator_range_deg
        .iter()
        .map(|x| x[1])
        .fold(f64::MIN, f64::max)
        + zero;
    let th_min = t
        .actuator_range_deg
        .iter()
        .map(|x| x[0])
        .fold(f64::MAX, f64::min)
        + zero;
    assert!(th_max > 180.0 && th_min < 180.0);
    assert!(
        (e.knee_lowest_z - l * th_max.to_radians().sin()).abs() < 1e-9,
        "{e:?}"
    );
    assert!((e.knee_lowest_z + 2.36).abs() < 0.005);
    // Sampled at 720 per orbit: within the sampling's O(Δθ²) of the closed form.
    assert!((e.max_radius - (rb + l)).abs() < 1e-3, "{e:?}");
    assert!(e.max_radius_part.starts_with("knee"));
    let p = s.geometry.plunge_nominal;
    assert!((e.centre_lateral_reach - p * 0.5f64.sqrt()).abs() < 1e-9);
    assert!(e.below_base() && e.outside_working_radius());
    assert_eq!(e.working_radius, Some(5.5));
    let text = mxer::report::joint::joint_table(&r);
    for want in [
        "BELOW THE BASE PLANE by 2.36",
        "OUTSIDE by 1.50",
        "lateral reach of the distal centre 4.08",
    ] {
        assert!(text.contains(want), "{want}: {text}");
    }
    let claim = r
        .claims
        .iter()
        .find(|c| c.name.contains("farthest point"))
        .unwrap();
    assert!(!claim.passed && claim.bound == 5.5);
}
