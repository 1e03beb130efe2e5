//! `mxer`: a workbench for momentum-exchange / electrodynamic-reboost (MXER) space tethers,
//! after NASA/CR-2007-215076.
//!
//! Layers, each depending only on those below it:
//! - **app** ([`app`]): composes every engine with its adapters; `main.rs` calls it.
//! - **adapters**: [`report`] (table / JSON text), [`record`] (rerun, `rerun` feature),
//!   [`cli`] (each workbench's flags and subcommands), `tui` (terminal UI, `tui` feature).
//! - **engines** (pure: typed scenario in, typed results out): [`ahp`], [`tether`],
//!   [`capture`], [`quadtrap`], [`joint`]; an engine may build on another (capture on
//!   tether, the quad trap on capture's window export), never on an adapter.
//! - **shared core**: the seam [`engine`] (what every engine provides) and [`catalogue`] (the
//!   engine-level list: scenario and results enums, ids), and the pieces below.
//!
//! Shared: [`files`] (capped reads, refused devices, atomic writes), [`scenario`] (RON files, load, located errors), [`validate`] (value checks with
//! field paths), [`check`] (check lines), [`closed_form`] (closed forms), [`signal`]
//! (periods, envelopes, orders, the one root finder), [`sun`] (the Sun's direction),
//! [`units`] (standard gravity), [`integrate`] (ODE methods, event location), [`campaign`]
//! (Monte Carlo runner), [`monitor`] (progress and cancel), [`eta`] (time left), [`rng`] (seeded generator),
//! [`jobs`] (worker threads).
#![forbid(unsafe_code)]

pub mod ahp;
pub mod app;
pub mod campaign;
pub mod capture;
pub mod catalogue;
pub mod check;
pub mod cli;
pub mod closed_form;
pub mod engine;
pub mod eta;
pub mod files;
pub mod integrate;
pub mod jobs;
pub mod joint;
pub mod monitor;
pub mod quadtrap;
pub mod record;
pub mod report;
pub mod rng;
pub mod scenario;
pub mod signal;
pub mod sun;
pub mod tether;
#[cfg(feature = "tui")]
pub mod tui;
pub mod units;
pub mod validate;
