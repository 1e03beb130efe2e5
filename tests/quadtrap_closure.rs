//! Issue 15 item 5: a closure that cannot close is an error or a flagged shot, never a
//! closure time of 0.0 (which released the tuned trigger at apex, 1.0429 s instead of the
//! ideal 0.7152 s for case 1, and shrank the acceptance map's `t_end`, with no warning).

mod quadtrap_common;

use mxer::monitor::NoMonitor;
use mxer::quadtrap::closure::{simulate, ClosureError};
use mxer::quadtrap::shot::{ideal_release, run_shot, Outcome, ShotDraw, ShotOptions};
use mxer::quadtrap::QuadTrapScenario;

/// Case 1 at tolerances the closure's RKF45 cannot meet above its 1e-9 s smallest step.
fn unclosable() -> QuadTrapScenario {
    let mut s = quadtrap_common::load("quadtrap_case1.ron");
    s.integrator.rtol = 1e-13;
    s.integrator.atol = 1e-13;
    s.integrator.dt_min_s = 1e-15;
    s
}

#[test]
fn case1_closes_at_its_ideal_release() {
    let s = quadtrap_common::load("quadtrap_case1.ron");
    let (release, closure) = ideal_release(&s).expect("case 1 closes");
    // the values the report's case 1 is tuned with (README, quad trap): 0.7152 s release
    assert!((release - 0.7152).abs() < 5e-4, "{release}");
    assert!(closure > 0.0 && closure < 1.0, "{closure}");
}

#[test]
fn a_closure_that_cannot_close_is_an_error() {
    let s = unclosable();
    let e = simulate(&s).expect_err("no closure at rtol 1e-13 with RKF45");
    assert!(matches!(e, ClosureError::Integrate(_)), "{e}");
    assert!(e.to_string().contains("rtol"), "{e}");
    assert!(ideal_release(&s).is_err());
}

#[test]
fn a_tuned_shot_without_a_closure_is_flagged_not_released_at_apex() {
    let s = unclosable();
    let draw = ShotDraw::from_errors(&s, &Default::default());
    let r = run_shot(&s, &draw, &ShotOptions::default(), &NoMonitor, &mut |_| {});
    let f = r.failure.as_ref().expect("a flagged shot");
    assert!(f.cause.contains("no release time"), "{}", f.cause);
    assert_ne!(r.outcome, Outcome::NotReached);
    assert!(r.truth.t_release_s.is_none(), "{:?}", r.truth.t_release_s);
    assert!(!r.captured());
}

#[test]
fn the_run_shows_the_failed_closure_as_a_failed_check() {
    let s = unclosable();
    let r = mxer::quadtrap::run(&s, &NoMonitor, &mut |_| {});
    assert!(r.closure_s.is_none());
    assert!(r.ideal_release_s.is_nan(), "{}", r.ideal_release_s);
    assert!(r.shot.is_none(), "no shot at a substitute release time");
    let failed = r.checks.failed();
    assert!(
        failed.iter().any(|c| c.contains("empty-trap closure")),
        "{failed:?}"
    );
}
