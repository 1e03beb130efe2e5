//! `mxer`: a workbench for momentum-exchange / electrodynamic-reboost (MXER) space tethers,
//! after NASA/CR-2007-215076.
//!
//! Engines (pure: typed scenario in, typed results out): [`ahp`], [`tether`].
//! The seam: [`workbench`] (what every workbench provides) and [`registry`] (the one list
//! of workbenches: scenario and results enums, dispatch).
//! Shared: [`scenario`] (RON files, load, located errors), [`validate`] (value checks with
//! field paths), [`check`] (check lines), [`closed_form`] (closed forms), [`signal`]
//! (periods, envelopes, orders, roots), [`integrate`] (ODE methods), [`campaign`] (Monte
//! Carlo runner), [`monitor`] (progress and cancel), [`rng`] (seeded generator), [`jobs`]
//! (worker threads).
//! Adapters: [`report`] (table / JSON text), [`record`] (rerun), [`tui`] (terminal UI); the
//! binary `mxer` is the CLI.
#![forbid(unsafe_code)]

pub mod ahp;
pub mod campaign;
pub mod capture;
pub mod check;
pub mod closed_form;
pub mod integrate;
pub mod jobs;
pub mod joint;
pub mod monitor;
pub mod quadtrap;
#[cfg(feature = "rerun")]
pub mod record;
pub mod registry;
pub mod report;
pub mod rng;
pub mod scenario;
pub mod signal;
pub mod tether;
pub mod tui;
pub mod units;
pub mod validate;
pub mod workbench;
