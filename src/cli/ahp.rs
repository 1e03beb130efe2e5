//! The command line of the Ahp workbench: no flags or subcommands of its own.

use super::Cli;
use crate::ahp::AhpBench;

impl Cli for AhpBench {}
