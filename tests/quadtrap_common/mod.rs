//! Test helper: load `scenarios/<file>` as a quad-trap scenario. The library's loader does not
//! know the workbench until the seam lands, so this parses `QuadTrap(...)` with the loader's
//! RON options (UNWRAP_VARIANT_NEWTYPES | IMPLICIT_SOME) and validates it. Delete when
//! `mxer::scenario::load` knows `QuadTrap`.
#![allow(dead_code)]

use mxer::quadtrap::QuadTrapScenario;
use mxer::validate::{Checker, Validate};
use serde::Deserialize;

#[derive(Deserialize)]
enum File {
    QuadTrap(Box<QuadTrapScenario>),
}

fn options() -> ron::Options {
    use ron::extensions::Extensions;
    ron::Options::default()
        .with_default_extension(Extensions::UNWRAP_VARIANT_NEWTYPES)
        .with_default_extension(Extensions::IMPLICIT_SOME)
}

/// Parse RON text; Err holds the parse error or the violations' paths and messages.
pub fn parse(text: &str) -> Result<QuadTrapScenario, String> {
    let File::QuadTrap(s) = options()
        .from_str::<File>(text)
        .map_err(|e| e.to_string())?;
    let mut c = Checker::new();
    s.validate(&mut c);
    if c.violations.is_empty() {
        Ok(*s)
    } else {
        Err(c
            .violations
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join("\n"))
    }
}

/// Load `scenarios/<file>` through the library's loader (parse, validation, and the files a
/// scenario names, e.g. a capture study's window export).
pub fn load(file: &str) -> QuadTrapScenario {
    let path = format!("{}/scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)) {
        Ok(mxer::catalogue::Scenario::QuadTrap(s)) => *s,
        Ok(_) => panic!("{path}: not a quad-trap scenario"),
        Err(e) => panic!("{path}: {e}"),
    }
}
