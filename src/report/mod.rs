//! Text renderings of [`Results`]: a human table and JSON. Numbers are rounded on purpose
//! (weights 4 decimals, totals 4, probabilities 3) so snapshots are stable across
//! platforms; JSON carries full precision.

pub mod ahp;
pub mod capture;
pub mod joint;
pub mod quadtrap;
pub mod tether;

use crate::registry::Results;

pub use ahp::{ahp_table, fmt_opt};
pub use capture::capture_table;
pub use joint::joint_table;
pub use quadtrap::quadtrap_table;
pub use tether::{check_line, sig, tether_table};

/// Output format of `mxer run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    Json,
}

/// Render results as text in `format`.
pub fn render(r: &Results, format: Format) -> String {
    match format {
        Format::Table => r.table(),
        Format::Json => {
            let mut s =
                serde_json::to_string_pretty(r).unwrap_or_else(|e| error_json(&e.to_string()));
            s.push('\n');
            s
        }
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
