//! Text renderings of [`Results`]: a human table and JSON. Numbers are rounded on purpose
//! (weights 4 decimals, totals 4, probabilities 3) so snapshots are stable across
//! platforms; JSON carries full precision.

pub mod ahp;
pub mod capture;
pub mod fmt;
pub mod joint;
pub mod quadtrap;
pub mod tether;

use crate::registry::Results;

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

/// Render results as text in `format`.
pub fn render(r: &Results, format: Format) -> String {
    match format {
        Format::Table => r.table(),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(r)
                .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
            s.push('\n');
            s
        }
    }
}
