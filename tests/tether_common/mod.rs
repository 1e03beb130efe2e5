//! Shared helpers of the tether tests: load `scenarios/*.ron` through the library's own
//! loader (parse + validation, the same path as `mxer run`).
#![allow(dead_code)]

use mxer::scenario::{self, Scenario};
use mxer::tether::TetherScenario;

/// Parse and validate a scenario file's text.
pub fn parse(text: &str) -> TetherScenario {
    match scenario::parse(text, "test.ron") {
        Ok(Scenario::Tether(s)) => *s,
        Ok(other) => panic!("not a tether scenario: {}", other.name()),
        Err(e) => panic!("scenario does not load: {e}"),
    }
}

/// Load and validate `scenarios/<name>`.
pub fn load(name: &str) -> TetherScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match scenario::load(std::path::Path::new(&path)) {
        Ok(Scenario::Tether(s)) => *s,
        Ok(other) => panic!("{path}: not a tether scenario: {}", other.name()),
        Err(e) => panic!("{e}"),
    }
}
