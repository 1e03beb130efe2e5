//! The command line of the Joint workbench: no flags or subcommands of its own.

use super::Cli;
use crate::joint::JointBench;

impl Cli for JointBench {}
