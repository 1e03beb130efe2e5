//! The registry: the one list of workbenches. The scenario enum (a file's first word), the
//! results enum, the workbench ids and tab order, and every dispatch from the CLI, the TUI
//! and the recorder follow from it.
//!
//! **Why a declarative macro, not trait objects.** Each workbench has its own typed
//! scenario, results and live-message types (associated types of
//! [`crate::workbench::Workbench`]). Scenario files must deserialise into one of them by
//! their first word, and results must serialise with their workbench's name: serde derives
//! exactly that for an enum. Trait objects would need type-erased serde (a second
//! registry of deserialisers keyed by name) and `Any` downcasts at every adapter. The macro
//! writes the enums and the `match` arms once, from the list below, so there is still only
//! one list, and every adapter stays typed and exhaustive.
//!
//! Adding a workbench: see README "Adding a workbench". In short, a module tree with an
//! `impl Workbench`, a tab file with `impl TabFor`, a recorder file, a report file, and one
//! line here.

use serde::{Deserialize, Serialize};

use crate::monitor::Monitor;
use crate::validate::{Checker, Validate};
use crate::workbench::{CliError, RecordOutcome, Workbench};

/// Declares the registered workbenches. Each line: doc comment, the scenario file's first
/// word (which is also the id and enum variant), `=>`, the type implementing `Workbench`.
macro_rules! registry {
    ($( $(#[$doc:meta])* $id:ident => $bench:ty ),+ $(,)?) => {
        /// The registered workbenches, in tab order.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum WorkbenchId {
            $( $(#[$doc])* $id ),+
        }

        impl WorkbenchId {
            /// Every workbench, in tab order.
            pub const ALL: &'static [WorkbenchId] = &[$(WorkbenchId::$id),+];
            /// Tab title and `mxer list` label.
            pub fn title(self) -> &'static str {
                match self { $(WorkbenchId::$id => <$bench as Workbench>::TITLE),+ }
            }
            /// The report section the workbench implements.
            pub fn section(self) -> &'static str {
                match self { $(WorkbenchId::$id => <$bench as Workbench>::SECTION),+ }
            }
            /// One line for the README's workbench table.
            pub fn summary(self) -> &'static str {
                match self { $(WorkbenchId::$id => <$bench as Workbench>::SUMMARY),+ }
            }
            /// The first word of its scenario files, e.g. `Tether`.
            pub fn keyword(self) -> &'static str {
                match self { $(WorkbenchId::$id => stringify!($id)),+ }
            }
            /// Extra `mxer run` flags this workbench understands.
            pub fn run_args(self) -> Vec<clap::Arg> {
                match self { $(WorkbenchId::$id => <$bench as Workbench>::run_args()),+ }
            }
            /// Extra subcommands this workbench adds.
            pub fn commands(self) -> Vec<clap::Command> {
                match self { $(WorkbenchId::$id => <$bench as Workbench>::commands()),+ }
            }
            /// Run this workbench's extra subcommand `name`.
            pub fn command(self, name: &str, args: &clap::ArgMatches) -> Result<String, CliError> {
                match self { $(WorkbenchId::$id => <$bench as Workbench>::command(name, args)),+ }
            }
        }

        /// A scenario file's content: which workbench, and its typed input.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        pub enum Scenario {
            $( $(#[$doc])* $id(Box<<$bench as Workbench>::Scenario>) ),+
        }

        impl Scenario {
            pub fn workbench(&self) -> WorkbenchId {
                match self { $(Scenario::$id(_) => WorkbenchId::$id),+ }
            }
            pub fn name(&self) -> &str {
                match self { $(Scenario::$id(s) => <$bench as Workbench>::name(s)),+ }
            }
            pub fn description(&self) -> &str {
                match self { $(Scenario::$id(s) => <$bench as Workbench>::description(s)),+ }
            }
            /// Apply the workbench's own `mxer run` flags before the run.
            pub fn before_run(&mut self, args: &clap::ArgMatches) -> Result<(), CliError> {
                match self { $(Scenario::$id(s) => <$bench as Workbench>::before_run(s, args)),+ }
            }
            /// Act on the workbench's own `mxer run` flags after the run.
            pub fn after_run(&self, r: &Results, args: &clap::ArgMatches) -> Result<Vec<String>, CliError> {
                match (self, r) {
                    $((Scenario::$id(s), Results::$id(r)) => <$bench as Workbench>::after_run(s, r, args),)+
                    #[allow(unreachable_patterns)]
                    _ => Err(CliError::internal("results of another workbench")),
                }
            }
        }

        impl Validate for Scenario {
            fn validate(&self, c: &mut Checker) {
                match self { $(Scenario::$id(s) => s.validate(c)),+ }
            }
        }

        /// The typed outcome of a scenario run.
        #[derive(Clone, Debug, PartialEq, Serialize)]
        pub enum Results {
            $( $id(Box<<$bench as Workbench>::Results>) ),+
        }

        impl Results {
            pub fn workbench(&self) -> WorkbenchId {
                match self { $(Results::$id(_) => WorkbenchId::$id),+ }
            }
            /// What did not pass: failed checks, or an engine error. Empty = all good.
            pub fn failed_checks(&self) -> Vec<String> {
                match self { $(Results::$id(r) => <$bench as Workbench>::failed_checks(r)),+ }
            }
            /// The run was cancelled and the results are partial.
            pub fn cancelled(&self) -> bool {
                match self { $(Results::$id(r) => <$bench as Workbench>::cancelled(r)),+ }
            }
            /// The human table (`mxer run --format table`).
            pub fn table(&self) -> String {
                match self { $(Results::$id(r) => <$bench as Workbench>::table(r)),+ }
            }
        }

        /// A workbench in the registry: converts between its own types and the enums.
        pub trait Member: Workbench {
            const ID: WorkbenchId;
            fn scenario(s: &Scenario) -> Option<&Self::Scenario>;
            fn results(r: &Results) -> Option<&Self::Results>;
            fn wrap_scenario(s: Self::Scenario) -> Scenario;
            fn wrap_results(r: Self::Results) -> Results;
        }

        $(
            impl Member for $bench {
                const ID: WorkbenchId = WorkbenchId::$id;
                fn scenario(s: &Scenario) -> Option<&Self::Scenario> {
                    #[allow(unreachable_patterns)]
                    match s { Scenario::$id(x) => Some(x), _ => None }
                }
                fn results(r: &Results) -> Option<&Self::Results> {
                    #[allow(unreachable_patterns)]
                    match r { Results::$id(x) => Some(x), _ => None }
                }
                fn wrap_scenario(s: Self::Scenario) -> Scenario {
                    Scenario::$id(Box::new(s))
                }
                fn wrap_results(r: Self::Results) -> Results {
                    Results::$id(Box::new(r))
                }
            }
        )+

        /// Run a validated scenario on its workbench (nothing streamed, nothing recorded).
        pub fn run(s: &Scenario, monitor: &dyn Monitor) -> Results {
            match s {
                $(Scenario::$id(x) => Results::$id(Box::new(
                    <$bench as Workbench>::run(x, monitor, &mut |_| {})
                ))),+
            }
        }

        /// Run a scenario and record it to `out`; `Err` when the recording cannot be opened
        /// (nothing is run then).
        pub fn run_recorded(
            s: &Scenario,
            monitor: &dyn Monitor,
            out: &std::path::Path,
        ) -> Result<(Results, Option<RecordOutcome>), RecordOutcome> {
            match s {
                $(Scenario::$id(x) => crate::workbench::run_recorded::<$bench>(
                    x, monitor, Some(out), true, &mut |_| {},
                ).map(|(r, o)| (Results::$id(Box::new(r)), o))),+
            }
        }

        /// One TUI tab per workbench, in registry order.
        pub fn tabs() -> Vec<Box<dyn crate::tui::tab::Tab>> {
            vec![$( <$bench as crate::tui::tab::TabFor>::tab() ),+]
        }
    };
}

registry! {
    /// AHP capture-concept trade study (report section A 2-3).
    Ahp => crate::ahp::AhpBench,
    /// Tether propagation and its validation matrix (report section B).
    Tether => crate::tether::TetherBench,
    /// Monte Carlo capture windows (report section C, A 1.2).
    Capture => crate::capture::CaptureBench,
    /// Quad-trap capture mechanism, lab tests, design checks, P(capture) (report section A 4-5).
    QuadTrap => crate::quadtrap::QuadTrapBench,
    /// The 3-DOF spatial pointing joint (report section A 4.7).
    Joint => crate::joint::JointBench,
}

/// Every extra `mxer run` flag of every workbench, each once (by id), with the workbenches
/// that understand it.
pub fn run_args() -> Vec<(clap::Arg, Vec<WorkbenchId>)> {
    let mut out: Vec<(clap::Arg, Vec<WorkbenchId>)> = Vec::new();
    for &w in WorkbenchId::ALL {
        for a in w.run_args() {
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
        for c in w.commands() {
            if !out.iter().any(|(d, _)| d.get_name() == c.get_name()) {
                out.push((c, w));
            }
        }
    }
    out
}
