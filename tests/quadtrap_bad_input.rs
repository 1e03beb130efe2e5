//! Bad quad-trap input: each gets a violation naming the field, what is wrong and what is
//! accepted (the CLI turns these into exit 2 once the workbench is registered).

mod quadtrap_common;

fn text(file: &str) -> String {
    std::fs::read_to_string(format!("{}/scenarios/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn bad(file: &str, from: &str, to: &str) -> String {
    let t = text(file);
    assert!(t.contains(from), "{file} has no `{from}`");
    match quadtrap_common::parse(&t.replacen(from, to, 1)) {
        Ok(_) => panic!("{file}: `{to}` was accepted"),
        Err(e) => e,
    }
}

#[test]
fn each_bad_value_is_named_with_its_range() {
    let cases = [
        ("quadtrap_qt1.ron", "block_mass_kg: 0.9,", "block_mass_kg: -0.9,", "`trap.block_mass_kg` is -0.9; expected a finite number > 0 kg"),
        ("quadtrap_qt1.ron", "bar_length_m: 1.0,", "bar_length_m: -1.0,", "`trap.bar_length_m` is -1"),
        ("quadtrap_qt1.ron", "wire_stiffness_n_m: 5.0e4,", "wire_stiffness_n_m: -5.0e4,", "`trap.wire_stiffness_n_m` is -50000"),
        ("quadtrap_qt1.ron", "wire_length_m: 1.0,", "wire_length_m: 0.6,", "`trap.wire_length_m` is 0.6 m: the open corners are 0.636 m from the axis"),
        ("quadtrap_qt1.ron", "exponent: 1.5, max_damping_n_s_m: 20.0,", "exponent: 0.0, max_damping_n_s_m: 20.0,", "`contact.payload.exponent` is 0; expected a finite number in (0, 4]"),
        ("quadtrap_qt4.ron", "Ranger(threshold_m: 0.71)", "Ranger(threshold_m: 1.8)", "`trigger.threshold_m` is 1.8 m; expected a range within the GP2Y0A02YK's rated 0.2-1.5 m"),
        ("quadtrap_qt2.ron", "mean: 0.695, sd: 0.05", "mean: 45.0, sd: 0.05", "`trigger.delay_s` has mean 45 s, not shorter than the record"),
        ("quadtrap_qt1.ron", "mass_kg: 4.5, ", "mass_kg: -4.5, ", "`payload.mass_kg` is -4.5"),
        ("quadtrap_qt1.ron", "Series(shots: 50,", "Series(shots: 0,", "`study.shots` is 0"),
        ("quadtrap_qt1.ron", "apex_above_plates_m: 0.08,", "apex_above_plates_m: 0.9,", "the payload body would rise into the plates"),
    ];
    for (file, from, to, want) in cases {
        let e = bad(file, from, to);
        assert!(e.contains(want), "{to}:\n  got {e}\n  want {want}");
    }
}

#[test]
fn unknown_fields_and_wrong_types_are_parse_errors() {
    let e = bad(
        "quadtrap_qt1.ron",
        "bar_length_m: 1.0,",
        "bar_lenght_m: 1.0,",
    );
    assert!(e.contains("bar_lenght_m"), "{e}");
    let e = bad(
        "quadtrap_qt1.ron",
        "bar_length_m: 1.0,",
        "bar_length_m: \"1 m\",",
    );
    assert!(e.to_lowercase().contains("expected"), "{e}");
}

/// Issue 18 item 8: static friction below dynamic was accepted.
#[test]
fn static_friction_below_dynamic_is_refused() {
    let e = bad(
        "quadtrap_qt1.ron",
        "static_coefficient: 0.35, dynamic_coefficient: 0.3,",
        "static_coefficient: 0.2, dynamic_coefficient: 0.3,",
    );
    assert!(
        e.contains("`contact.friction.static_coefficient` is 0.2, below dynamic_coefficient = 0.3"),
        "{e}"
    );
}

/// Issue 18 item 8: a shot the integrator cannot finish says so in the quad trap's own
/// fields, not the shared integrator's (`dt_s`, `method Bdf`, `bandwidth()`).
#[test]
fn a_failed_shot_names_the_quad_traps_own_fields() {
    use mxer::monitor::NoMonitor;
    use mxer::quadtrap::shot::{ideal_release, run_shot, ShotDraw, ShotOptions};
    let mut s = quadtrap_common::load("quadtrap_case1.ron");
    // A smallest step the contacts cannot live with: the shot fails at the first stiff spot.
    s.integrator.dt_min_s = 1e-3;
    let mxer::quadtrap::Study::Shot(e) = &s.study else {
        unreachable!()
    };
    let draw = ShotDraw::from_errors(&s, e);
    let opts = ShotOptions {
        ideal_release_s: Some(ideal_release(&s).expect("the closure uses its own steps").0),
        ..Default::default()
    };
    let r = run_shot(&s, &draw, &opts, &NoMonitor, &mut |_| {});
    let f = r.failure.expect("a failed shot");
    assert!(f.cause.contains("integrator.dt_min_s"), "{}", f.cause);
    for foreign in ["dt_s ", "method Bdf", "bandwidth()"] {
        assert!(!f.cause.contains(foreign), "`{foreign}` in: {}", f.cause);
    }
}
