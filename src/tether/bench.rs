//! The tether engine as a registered workbench (glue only: the engine is
//! [`super::run_scenario`]).

use super::{Sample, SeriesRow, TetherResults, TetherScenario};
use crate::monitor::Monitor;
use crate::workbench::{CliError, Workbench};

/// The tether-propagation workbench (report section B).
pub struct TetherBench;

impl Workbench for TetherBench {
    const TITLE: &'static str = "Tether";
    const SECTION: &'static str = "B";
    const SUMMARY: &'static str = "tether propagation (continuum and bead-spring tethers, \
        RK4/RK6/RKF45/RK78/ABM4/BDF, validation matrix)";
    type Scenario = TetherScenario;
    type Results = TetherResults;
    /// Every sample of the (base) run, as it is produced.
    type Live = Sample;

    fn name(s: &TetherScenario) -> &str {
        &s.name
    }
    fn description(s: &TetherScenario) -> &str {
        &s.description
    }
    fn run(
        s: &TetherScenario,
        monitor: &dyn Monitor,
        live: &mut dyn FnMut(&Sample),
    ) -> TetherResults {
        super::run_scenario(s, monitor, live)
    }
    /// The engine's error, then the names of the failed gating checks of a case.
    fn failed_checks(t: &TetherResults) -> Vec<String> {
        let mut v: Vec<String> = t.error.iter().cloned().collect();
        if let Some(c) = &t.case {
            v.extend(
                c.checks
                    .iter()
                    .filter(|k| !k.passed)
                    .map(|k| k.name.clone()),
            );
        }
        v
    }
    fn cancelled(t: &TetherResults) -> bool {
        t.summary.as_ref().is_some_and(|s| s.cancelled)
    }
    fn table(t: &TetherResults) -> String {
        crate::report::tether_table(t)
    }
    #[cfg(feature = "rerun")]
    fn recording(
        s: &TetherScenario,
        out: &std::path::Path,
    ) -> Result<Box<dyn crate::workbench::Recording<Self>>, crate::record::RecordError> {
        Ok(Box::new(crate::record::TetherRecording::create(
            out,
            &super::base_run(s),
        )?))
    }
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
        let mut text = String::from(SeriesRow::CSV_HEADER);
        text.push('\n');
        for row in &t.series {
            text.push_str(&row.csv());
            text.push('\n');
        }
        std::fs::write(path, text).map_err(|e| {
            CliError::bad_input(format!(
                "{}: cannot write the CSV: {e}\n  hint: check the folder exists and is writable",
                path.display()
            ))
        })?;
        Ok(vec![format!(
            "wrote {} rows to {}",
            t.series.len(),
            path.display()
        )])
    }
}
