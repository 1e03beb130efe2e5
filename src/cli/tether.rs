//! The command line of the tether workbench: `mxer run --csv FILE` writes the decimated
//! diagnostics time series.

use super::{Cli, CliError};
use crate::tether::{TetherBench, TetherResults, TetherScenario};

impl Cli for TetherBench {
    fn run_args() -> Vec<clap::Arg> {
        vec![clap::Arg::new("csv")
            .long("csv")
            .value_name("FILE")
            .value_parser(clap::value_parser!(std::path::PathBuf))
            .help("Tether scenarios: also write the decimated diagnostics time series as CSV")]
    }
    fn after_run(
        _s: &TetherScenario,
        t: &TetherResults,
        args: &clap::ArgMatches,
    ) -> Result<Vec<String>, CliError> {
        let Some(path) = args.get_one::<std::path::PathBuf>("csv") else {
            return Ok(Vec::new());
        };
        let fail = |e: &dyn std::fmt::Display| {
            CliError::bad_input(format!(
                "{}: cannot write the CSV: {e}\n  hint: check the folder exists and is writable",
                path.display()
            ))
        };
        // Header and rows from `SeriesRow`'s Serialize impl; floats as shortest round-trip.
        let mut w = csv::Writer::from_path(path).map_err(|e| fail(&e))?;
        for row in &t.series {
            w.serialize(row).map_err(|e| fail(&e))?;
        }
        w.flush().map_err(|e| fail(&e))?;
        Ok(vec![format!(
            "wrote {} rows to {}",
            t.series.len(),
            path.display()
        )])
    }
}
