//! Text renderings of results: a human table (the adapter trait [`Table`], implemented in
//! each workbench's own file here) and JSON (the catalogue's [`Results`], serialised). Numbers are rounded on purpose
//! (weights 4 decimals, totals 4, probabilities 3) so snapshots are stable across
//! platforms; JSON carries full precision.

pub mod ahp;
pub mod capture;
pub mod fmt;
pub mod joint;
pub mod quadtrap;
pub mod tether;

use crate::catalogue::{Member, Results};
use crate::engine::Engine;

pub use ahp::ahp_table;
pub use capture::capture_table;
pub use fmt::{check_line, fmt_opt, sig};
pub use joint::joint_table;
pub use quadtrap::quadtrap_table;
pub use tether::tether_table;

/// Output format of `mxer run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

/// A workbench's human table (`mxer run --format table`), rounded deliberately so
/// snapshots are stable. Implemented in `report/<workbench>.rs`.
pub trait Table: Engine {
    fn table(r: &Self::Results) -> String;
}

/// The results as pretty JSON (full precision), with a trailing newline.
pub fn json(r: &Results) -> String {
    let mut s = serde_json::to_string_pretty(r).unwrap_or_else(|e| error_json(&e.to_string()));
    s.push('\n');
    s
}

/// Render one workbench's results in `format` (for an adapter that holds typed results,
/// e.g. `mxer merge`); `crate::app::render` does the same for any [`Results`].
pub fn render_one<W: Table + Member>(r: W::Results, format: Format) -> String {
    match format {
        Format::Table => W::table(&r),
        Format::Json => json(&W::wrap_results(r)),
    }
}

/// `{"error": message}` as JSON, the message escaped (quotes, backslashes, newlines), so a
/// failed rendering still gives a JSON reader a valid document.
fn error_json(message: &str) -> String {
    serde_json::json!({ "error": message }).to_string()
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_json_fall_back_escapes_its_message() {
        let m = "key \"a\" at C:\\x\nsecond line";
        let text = super::error_json(m);
        let back: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(back["error"], m);
    }
}
