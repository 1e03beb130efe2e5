//! The application layer: the one place that composes every engine with its adapters (the
//! table, the recorder, the command line, the TUI tab). `src/main.rs` calls it; integration
//! tests reach it too. Dependencies point one way: app → adapters (`report`, `record`, `cli`,
//! `tui`) → engines → the shared core; the engine-level list is [`crate::catalogue`], and
//! this module's list must name the same workbenches (each `match` below is exhaustive over
//! the catalogue's enums, so a workbench missing here does not compile).
//!
//! Adding a workbench: see README "Adding a workbench" (its files, one line in the
//! catalogue, one line here).

use std::path::Path;

use crate::catalogue::{Member, Results, Scenario, WorkbenchId};
use crate::cli::{Cli, CliError};
use crate::monitor::Monitor;
use crate::record::RecordOutcome;
use crate::report::{Format, Table};

/// Declares the composition. Each line: the catalogue's id, `=>`, the engine type (which
/// implements every adapter trait in its adapter files).
macro_rules! app {
    ($( $id:ident => $bench:ty ),+ $(,)?) => {
        /// The human table of any results (`mxer run --format table`).
        pub fn table(r: &Results) -> String {
            match r { $(Results::$id(x) => <$bench as Table>::table(x)),+ }
        }

        /// Run a scenario and record it to `out`; `Err` when the recording cannot be opened
        /// (nothing is run then).
        pub fn run_recorded(
            s: &Scenario,
            monitor: &dyn Monitor,
            out: &Path,
        ) -> Result<(Results, Option<RecordOutcome>), RecordOutcome> {
            match s {
                $(Scenario::$id(x) => crate::record::run_recorded::<$bench>(
                    x, monitor, Some(out), true, &mut |_| {},
                ).map(|(r, o)| (<$bench as Member>::wrap_results(r), o))),+
            }
        }

        /// One TUI tab per workbench, in catalogue order.
        #[cfg(feature = "tui")]
        pub fn tabs() -> Vec<Box<dyn crate::tui::tab::Tab>> {
            let tabs = vec![$( <$bench as crate::tui::tab::TabFor>::tab() ),+];
            debug_assert!(tabs.iter().map(|t| t.id()).eq(WorkbenchId::ALL.iter().copied()));
            tabs
        }

        /// Extra `mxer run` flags workbench `w` understands.
        pub fn run_args_of(w: WorkbenchId) -> Vec<clap::Arg> {
            match w { $(WorkbenchId::$id => <$bench as Cli>::run_args()),+ }
        }

        /// Extra subcommands workbench `w` adds.
        pub fn commands_of(w: WorkbenchId) -> Vec<clap::Command> {
            match w { $(WorkbenchId::$id => <$bench as Cli>::commands()),+ }
        }

        /// Run workbench `w`'s extra subcommand `name`.
        pub fn command(w: WorkbenchId, name: &str, args: &clap::ArgMatches) -> Result<String, CliError> {
            match w { $(WorkbenchId::$id => <$bench as Cli>::command(name, args)),+ }
        }

        /// Apply the workbench's own `mxer run` flags before the run.
        pub fn before_run(s: &mut Scenario, args: &clap::ArgMatches) -> Result<(), CliError> {
            match s { $(Scenario::$id(x) => <$bench as Cli>::before_run(x, args)),+ }
        }

        /// Whether a cancelled run of this scenario's workbench keeps its finished work.
        pub fn keeps_partial(s: &Scenario) -> bool {
            match s { $(Scenario::$id(_) => <$bench as Cli>::keeps_partial()),+ }
        }

        /// Act on the workbench's own `mxer run` flags after the run.
        pub fn after_run(s: &Scenario, r: &Results, args: &clap::ArgMatches) -> Result<Vec<String>, CliError> {
            match (s, r) {
                $((Scenario::$id(s), Results::$id(r)) => <$bench as Cli>::after_run(s, r, args),)+
                #[allow(unreachable_patterns)]
                _ => Err(CliError::internal("results of another workbench")),
            }
        }
    };
}

app! {
    Ahp => crate::ahp::AhpBench,
    Tether => crate::tether::TetherBench,
    Capture => crate::capture::CaptureBench,
    QuadTrap => crate::quadtrap::QuadTrapBench,
    Joint => crate::joint::JointBench,
}

/// Render results as text in `format`.
pub fn render(r: &Results, format: Format) -> String {
    match format {
        Format::Table => table(r),
        Format::Json => crate::report::json(r),
    }
}

/// Every extra `mxer run` flag of every workbench, each once (by id), with the workbenches
/// that understand it.
pub fn run_args() -> Vec<(clap::Arg, Vec<WorkbenchId>)> {
    let mut out: Vec<(clap::Arg, Vec<WorkbenchId>)> = Vec::new();
    for &w in WorkbenchId::ALL {
        for a in run_args_of(w) {
            match out.iter_mut().find(|(b, _)| b.get_id() == a.get_id()) {
                Some((b, ws)) => {
                    // one flag, several meanings: the help says each one
                    if let (Some(h0), Some(h1)) = (b.get_help(), a.get_help()) {
                        let joined = format!("{h0}; {h1}");
                        *b = b.clone().help(joined);
                    }
                    ws.push(w);
                }
                None => out.push((a, vec![w])),
            }
        }
    }
    out
}

/// Every extra subcommand, with the workbench that owns it (the first, if two declare the
/// same name).
pub fn commands() -> Vec<(clap::Command, WorkbenchId)> {
    let mut out: Vec<(clap::Command, WorkbenchId)> = Vec::new();
    for &w in WorkbenchId::ALL {
        for c in commands_of(w) {
            if !out.iter().any(|(d, _)| d.get_name() == c.get_name()) {
                out.push((c, w));
            }
        }
    }
    out
}

/// The TUI's app over the scenarios in `dir` (optionally starting on `extra`), with every
/// workbench's tab.
#[cfg(feature = "tui")]
pub fn tui_app(dir: &Path, extra: Option<std::path::PathBuf>) -> crate::tui::App {
    crate::tui::App::new(dir, extra, tabs())
}

/// Open the TUI over the scenarios in `dir`, optionally starting on `initial`.
#[cfg(feature = "tui")]
pub fn run_tui(
    dir: &Path,
    initial: Option<std::path::PathBuf>,
) -> Result<(), crate::tui::TuiError> {
    crate::tui::run(dir, initial, tabs())
}
