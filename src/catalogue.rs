//! The catalogue: the engine-level list of workbenches. The scenario enum (a file's first
//! word), the results enum and the workbench ids follow from it; the scenario loader and the
//! fuzz target parse into it. It names engines only: the composition of each engine with its
//! adapters (table, recording, command line, tab) is `crate::app`, one layer up.
//!
//! **Why a declarative macro, not trait objects.** Each engine has its own typed scenario,
//! results and live-message types (associated types of [`Engine`]). Scenario files must
//! deserialise into one of them by their first word, and results must serialise with their
//! workbench's name: serde derives exactly that for an enum. Trait objects would need
//! type-erased serde (a second registry of deserialisers keyed by name) and `Any` downcasts at
//! every adapter. The macro writes the enums and the `match` arms once, from the list below.
//!
//! Adding a workbench: see README "Adding a workbench" (its files, one line here, one line in
//! `src/app/mod.rs`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::engine::{Engine, ResolveError};
use crate::monitor::Monitor;
use crate::validate::{Checker, Validate};

/// Declares the catalogued engines. Each line: doc comment, the scenario file's first word
/// (which is also the id and enum variant), `=>`, the type implementing [`Engine`].
macro_rules! catalogue {
    ($( $(#[$doc:meta])* $id:ident => $bench:ty ),+ $(,)?) => {
        /// The catalogued workbenches, in tab order.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum WorkbenchId {
            $( $(#[$doc])* $id ),+
        }

        impl WorkbenchId {
            /// Every workbench, in tab order.
            pub const ALL: &'static [WorkbenchId] = &[$(WorkbenchId::$id),+];
            /// Tab title and `mxer list` label.
            pub fn title(self) -> &'static str {
                match self { $(WorkbenchId::$id => <$bench as Engine>::TITLE),+ }
            }
            /// The report section the workbench implements.
            pub fn section(self) -> &'static str {
                match self { $(WorkbenchId::$id => <$bench as Engine>::SECTION),+ }
            }
            /// One line for the README's workbench table.
            pub fn summary(self) -> &'static str {
                match self { $(WorkbenchId::$id => <$bench as Engine>::SUMMARY),+ }
            }
            /// The first word of its scenario files, e.g. `Tether`.
            pub fn keyword(self) -> &'static str {
                match self { $(WorkbenchId::$id => stringify!($id)),+ }
            }
        }

        /// A scenario file's content: which workbench, and its typed input.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        pub enum Scenario {
            $( $(#[$doc])* $id(Box<<$bench as Engine>::Scenario>) ),+
        }

        impl Scenario {
            pub fn workbench(&self) -> WorkbenchId {
                match self { $(Scenario::$id(_) => WorkbenchId::$id),+ }
            }
            pub fn name(&self) -> &str {
                match self { $(Scenario::$id(s) => <$bench as Engine>::name(s)),+ }
            }
            pub fn description(&self) -> &str {
                match self { $(Scenario::$id(s) => <$bench as Engine>::description(s)),+ }
            }
            /// Read the side files the scenario names, relative to `dir` ([`Engine::resolve`]).
            pub fn resolve(&mut self, dir: &Path) -> Result<(), ResolveError> {
                match self { $(Scenario::$id(s) => <$bench as Engine>::resolve(s, dir)),+ }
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
            $( $id(Box<<$bench as Engine>::Results>) ),+
        }

        impl Results {
            pub fn workbench(&self) -> WorkbenchId {
                match self { $(Results::$id(_) => WorkbenchId::$id),+ }
            }
            /// What did not pass: failed checks, or an engine error. Empty = all good.
            pub fn failed_checks(&self) -> Vec<String> {
                match self { $(Results::$id(r) => <$bench as Engine>::failed_checks(r)),+ }
            }
            /// The run was cancelled and the results are partial.
            pub fn cancelled(&self) -> bool {
                match self { $(Results::$id(r) => <$bench as Engine>::cancelled(r)),+ }
            }
        }

        /// A catalogued engine: converts between its own types and the enums.
        pub trait Member: Engine {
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

        /// Run a validated scenario on its engine (nothing streamed, nothing recorded).
        pub fn run(s: &Scenario, monitor: &dyn Monitor) -> Results {
            match s {
                $(Scenario::$id(x) => Results::$id(Box::new(
                    <$bench as Engine>::run(x, monitor, &mut |_| {})
                ))),+
            }
        }
    };
}

catalogue! {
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
