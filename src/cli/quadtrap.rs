//! The command line of the QuadTrap workbench: no flags or subcommands of its own.

use super::Cli;
use crate::quadtrap::QuadTrapBench;

impl Cli for QuadTrapBench {}
