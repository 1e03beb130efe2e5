//! Every scenario file parses (RON, `Tether(...)` with UNWRAP_VARIANT_NEWTYPES), validates,
//! names its modulus source, and round-trips; bad input gives typed violations with paths.

mod tether_common;

use mxer::scenario::{Checker, Validate};
use mxer::tether::{TetherError, TetherScenario};

const FILES: [&str; 11] = [
    "case1_string.ron",
    "case2_rma_convergence.ron",
    "case3_rk4_vs_abm4.ron",
    "case4_3pt_vs_5pt.ron",
    "case5a.ron",
    "case5b.ron",
    "case5c.ron",
    "case6.ron",
    "reel_in_spin_up.ron",
    "rma.ron",
    "steady_rotation.ron",
];

fn violations(s: &TetherScenario) -> Vec<String> {
    let mut c = Checker::new();
    s.validate(&mut c);
    c.violations.iter().map(|v| v.path.clone()).collect()
}

#[test]
fn every_scenario_file_parses_validates_and_names_its_modulus() {
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    // Tether files only: the folder also holds the other workbenches' scenarios.
    on_disk.retain(|f| {
        f.ends_with(".ron")
            && std::fs::read_to_string(format!("{dir}/{f}"))
                .is_ok_and(|t| t.lines().any(|l| l.trim_start().starts_with("Tether(")))
    });
    on_disk.sort();
    let mut listed: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "scenarios/ and this test's list differ");
    for f in FILES {
        let s = tether_common::load(f);
        assert!(
            !s.name.is_empty() && !s.description.is_empty(),
            "{f}: name/description"
        );
        assert!(
            !s.description.contains('\n'),
            "{f}: description must be one line"
        );
        assert!(s.case.is_some(), "{f}: names its validation case");
        assert!(
            s.tether.modulus_source.len() > 40,
            "{f}: modulus source is a real citation"
        );
        assert_eq!(violations(&s), Vec::<String>::new(), "{f}");
        // RON round trip through the struct
        let text = ron::to_string(&s).expect("serialize");
        let back: TetherScenario = ron::from_str(&text).expect("re-parse");
        assert_eq!(back, s, "{f}: round trip");
    }
}

#[test]
fn table3_numbers_are_in_the_rma_file() {
    let s = tether_common::load("rma.ron");
    assert_eq!(s.tether.length_m, 90_000.0);
    assert_eq!(s.tether.area_m2, 1.9635e-5);
    // rho A = 970 kg/m^3 * 1.9635e-5 m^2
    assert!((s.tether.mass_per_length_kg_m - 970.0 * 1.9635e-5).abs() < 1e-12);
    assert_eq!(s.end_0, mxer::tether::EndBody::Mass(10_000.0));
    assert_eq!(s.end_1, mxer::tether::EndBody::Mass(500.0));
    let o = s.initial.orbit.clone().expect("orbit");
    assert_eq!(
        (o.perigee_radius_m, o.apogee_radius_m),
        (6_785_136.0, 14_823_136.0)
    );
    assert_eq!(s.initial.rotation_rate_rad_s.abs(), 0.013881192);
}

#[test]
fn unknown_fields_and_bad_values_are_rejected_with_paths() {
    let good = std::fs::read_to_string(format!(
        "{}/scenarios/case5c.ron",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("read");
    let typo = good.replace("length_m: 10000.0", "lenght_m: 10000.0");
    let e = mxer::scenario::parse(&typo, "typo.ron").expect_err("deny_unknown_fields");
    assert!(e.to_string().contains("lenght_m"), "{e}");

    let mut s = tether_common::load("case5c.ron");
    s.tether.length_m = -1.0;
    s.tether.youngs_modulus_pa = f64::NAN;
    s.model.nodes = 2;
    s.integrator.dt_s = 0.0;
    s.tether.modulus_source = " ".into();
    let v = violations(&s);
    for p in [
        "tether.length_m",
        "tether.youngs_modulus_pa",
        "model.nodes",
        "integrator.dt_s",
        "tether.modulus_source",
    ] {
        assert!(v.iter().any(|x| x == p), "missing violation at {p}: {v:?}");
    }
    // the run API returns the typed error, it does not panic
    let r = mxer::tether::run(&s, &mxer::monitor::NoMonitor, &mut |_| {});
    assert!(matches!(r, Err(TetherError::Invalid(_))));
}

#[test]
fn consistency_rules() {
    // orbit without gravity, gravity without orbit, design nodes in the continuum,
    // StringMode with free ends, 5-point with too few nodes
    let mut s = tether_common::load("case5c.ron");
    s.initial.orbit = Some(mxer::tether::OrbitSpec {
        perigee_radius_m: 7e6,
        apogee_radius_m: 8e6,
    });
    assert!(violations(&s).contains(&"initial.orbit".to_string()));
    let mut s = tether_common::load("case6.ron");
    s.initial.orbit = None;
    assert!(violations(&s).contains(&"initial.orbit".to_string()));
    let mut s = tether_common::load("case5c.ron");
    s.design_nodes.push(mxer::tether::DesignNode {
        node: 5,
        mass_kg: 10.0,
    });
    assert!(violations(&s).contains(&"design_nodes".to_string()));
    s.model.formulation = mxer::tether::TetherModel::BeadSpring;
    assert!(violations(&s).is_empty());
    s.design_nodes[0].node = 22;
    assert!(violations(&s).contains(&"design_nodes[0].node".to_string()));
    let mut s = tether_common::load("case5c.ron");
    s.initial.shape = mxer::tether::InitialShape::StringMode {
        strain: 0.01,
        amplitude_m: 1.0,
    };
    assert!(violations(&s).contains(&"initial.shape".to_string()));
    let mut s = tether_common::load("reel_in_spin_up.ron");
    assert!(violations(&s).is_empty());
    s.model.formulation = mxer::tether::TetherModel::BeadSpring;
    assert!(violations(&s).contains(&"reeling".to_string()));
    let mut s = tether_common::load("reel_in_spin_up.ron");
    s.end_0 = mxer::tether::EndBody::Fixed;
    assert!(violations(&s).contains(&"reeling.rate_0_m_s".to_string()));
    s.end_0 = mxer::tether::EndBody::Mass(1000.0);
    s.duration_s = 9000.0; // 10 km - 9 km leaves 1 km < 20 %
    assert!(violations(&s).contains(&"reeling".to_string()));
    let mut s = tether_common::load("case5c.ron");
    s.model.stencil = mxer::tether::Stencil::Five;
    s.model.nodes = 8;
    assert!(violations(&s).contains(&"model.nodes".to_string()));
}

#[test]
fn defaults_are_the_documented_ones() {
    let text = r#"Tether(
        name: "min", description: "minimal",
        tether: (length_m: 100.0, mass_per_length_kg_m: 1.0, youngs_modulus_pa: 1e9, area_m2: 1e-6,
                 modulus_source: "test value"),
        end_0: Mass(1.0), end_1: Mass(1.0),
        model: (formulation: Continuum, nodes: 5),
        initial: (shape: UniformStrain(strain: 0.0)),
        integrator: (method: Rk4, dt_s: 0.01),
        duration_s: 1.0,
    )"#;
    let s = tether_common::parse(text);
    assert_eq!(s.model.stencil, mxer::tether::Stencil::Three);
    assert_eq!(s.environment, mxer::tether::Environment::FreeSpace);
    assert_eq!(s.sample_interval_s, 1.0);
    assert_eq!(s.max_strain, 0.05);
    assert_eq!(s.tether.strain_rate_damping_s, 0.0);
    assert!(!s.tether.slack);
    assert_eq!(s.tether.area_moment_m4, 0.0);
    assert_eq!(s.initial.rotation_rate_rad_s, 0.0);
    assert!(s.case.is_none() && s.design_nodes.is_empty());
    assert_eq!(s.max_steps, 10_000_000);
}

/// Issue 8 §4: runs that would never end in practice are refused by validation, each with
/// its field path; the step cap has an explicit override. (The tests/bad/ corpus checks the
/// messages and exit code 2 of `mxer check`.)
#[test]
fn endless_runs_are_refused_and_the_cap_can_be_raised() {
    use mxer::integrate::Method;
    let base = tether_common::load("case5b.ron");
    // 3e5 s at 0.02 s = 1.5e7 RK4 steps: above the default cap of 1e7
    let mut s = base.clone();
    s.duration_s = 3e5;
    s.sample_interval_s = 100.0;
    assert_eq!(violations(&s), vec!["duration_s".to_string()]);
    s.max_steps = 20_000_000;
    assert!(violations(&s).is_empty(), "{:?}", violations(&s));
    // duration 1e300 (issue 8: ran forever)
    let mut s = base.clone();
    s.duration_s = 1e300;
    assert_eq!(violations(&s), vec!["duration_s".to_string()]);
    // sample interval 1e-9 (issue 8: stalled)
    let mut s = base.clone();
    s.sample_interval_s = 1e-9;
    assert_eq!(violations(&s), vec!["sample_interval_s".to_string()]);
    s.sample_interval_s = s.integrator.dt_s;
    assert!(violations(&s).is_empty());
    // adaptive: the worst case duration / dt_min_s is held to the cap
    let mut s = base.clone();
    s.integrator.method = Method::Rkf45;
    assert_eq!(violations(&s), vec!["integrator.dt_min_s".to_string()]);
    s.integrator.dt_min_s = s.duration_s / s.max_steps as f64;
    assert!(violations(&s).is_empty(), "{:?}", violations(&s));
    // memory: BDF's banded Jacobian at 100,000 nodes with the 5-point stencil, damping and
    // bending: 9e5 unknowns x (2 x 349 band rows + history) x 8 B = 5.1 GiB > 4 GiB
    let mut s = base.clone();
    s.model.nodes = 100_000;
    s.model.stencil = mxer::tether::Stencil::Five;
    s.tether.strain_rate_damping_s = 0.01;
    s.tether.area_moment_m4 = 1e-12;
    s.integrator.method = Method::Bdf;
    s.integrator.dt_min_s = 0.01;
    s.duration_s = 10.0;
    assert_eq!(violations(&s), vec!["model.nodes".to_string()]);
    let gib = s.memory_estimate_bytes() / 1024f64.powi(3);
    assert!((5.0..5.3).contains(&gib), "{gib}");
    s.integrator.method = Method::Rk4;
    assert!(
        violations(&s).is_empty(),
        "RK4 needs 20 state vectors: 0.13 GiB"
    );
}

/// `mxer run scenarios/rma.ron --format json` holds the orbit set-up figures (issue 8 §3):
/// Table 3's derived values with both mu, the rigid rendezvous and its claims.
#[test]
fn rma_json_holds_the_orbit_setup() {
    let path = format!("{}/scenarios/rma.ron", env!("CARGO_MANIFEST_DIR"));
    let s = mxer::scenario::load(std::path::Path::new(&path)).expect("load");
    let r = mxer::catalogue::run(&s, &mxer::monitor::NoMonitor);
    let json = mxer::app::render(&r, mxer::report::Format::Json);
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    let g = &v["Tether"]["orbit_setup"];
    for k in ["mu_printed", "mu_tables"] {
        for f in [
            "period_s",
            "eccentricity",
            "semi_major_axis_m",
            "perigee_speed_m_s",
            "apogee_speed_m_s",
        ] {
            assert!(g[k]["orbit"][f].is_number(), "{k}.orbit.{f} missing");
        }
        assert!(g[k]["tip_radius_m"].is_number());
    }
    let vp = g["mu_tables"]["orbit"]["perigee_speed_m_s"]
        .as_f64()
        .unwrap();
    assert!((vp - 8977.690593).abs() < 5e-7, "{vp}");
    assert_eq!(g["claims"].as_array().map(|a| a.len()), Some(3));
    let table = mxer::app::render(&r, mxer::report::Format::Table);
    assert!(table.contains("== Orbit set-up"), "{table}");
    assert!(table.contains("8977.690593"));
}

/// Issue 8 §3: a case-5b mutant with a zero rotation rate is refused by validation (exit 2
/// from `mxer check`/`run`), naming the case's requirement, instead of failing at run time
/// with "steady rotation with zero rotation rate".
#[test]
fn case5b_with_zero_rotation_rate_is_a_validation_error() {
    let mut s = tether_common::load("case5b.ron");
    s.initial.rotation_rate_rad_s = 0.0;
    let mut c = Checker::new();
    s.validate(&mut c);
    assert_eq!(c.violations.len(), 1, "{:?}", c.violations);
    let v = &c.violations[0];
    assert_eq!(v.path, "initial.rotation_rate_rad_s");
    assert!(v.hint.contains("Case5b is a tether rotating"), "{}", v.hint);
    // and the engine refuses it with the typed error before running
    let e = mxer::tether::validate_case(&s, &mxer::monitor::NoMonitor).unwrap_err();
    assert!(matches!(e, TetherError::Invalid(_)), "{e}");
    // a plain run without `case` is fine: a non-rotating tether from uniform strain
    s.case = None;
    assert!(violations(&s).is_empty());
    // SteadyRotation with a zero rate is refused whatever the case
    s.initial.shape = mxer::tether::InitialShape::SteadyRotation;
    assert_eq!(
        violations(&s),
        vec!["initial.rotation_rate_rad_s".to_string()]
    );
}

/// Issue 8 §1: `mxer run scenarios/case5b.ron` prints the per-cycle evidence and the
/// verdict, in the table and in JSON. (Shortened to 1400 s here, which holds the first three
/// dips, at 376 s, 797 s and 1188-1263 s, the fewest the verdict calls an exchange;
/// tests/tether_cases.rs runs the full 5000 s study.)
#[test]
fn case5b_table_and_json_hold_the_per_cycle_evidence() {
    let mut s = tether_common::load("case5b.ron");
    s.duration_s = 1400.0;
    let r = mxer::catalogue::run(
        &mxer::scenario::Scenario::Tether(Box::new(s)),
        &mxer::monitor::NoMonitor,
    );
    let table = mxer::app::render(&r, mxer::report::Format::Table);
    for want in [
        "== Beating (cases 5b/5c): physical exchange",
        "verdict: physical",
        "dip: a cycle",
        "dips per run",
        "bead-spring n = 89, dt = 0.005 s: 376:",
        "per-cycle swing, first 60 cycles",
    ] {
        assert!(table.contains(want), "table lacks {want:?}:\n{table}");
    }
    let json = mxer::app::render(&r, mxer::report::Format::Json);
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    let b = &v["Tether"]["beating"];
    assert_eq!(b["class"], "Physical");
    let runs = b["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 10);
    for run in runs.iter().take(5) {
        assert_eq!(
            run["dips"].as_array().map(|d| d.len()),
            Some(3),
            "{}",
            run["label"]
        );
        // complete windows of 15.036 s in 1400 s
        assert!(run["cycles"].as_array().is_some_and(|c| c.len() == 93));
    }
}
