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
//! [`jobs`] (worker threads), [`simd`] (runtime SIMD dispatch).
// No unsafe code but in `simd` (runtime SIMD dispatch: `#[target_feature]` trampolines,
// each call with its safety argument; the decision is written there and in the README).
#![deny(unsafe_code)]
// Issue 17: the std transcendental methods (clippy.toml `disallowed-methods`) are banned on
// every path that feeds a sample or a state (tether, capture, integrate, campaign, rng,
// signal): those call the pure-Rust `libm` crate, the same bits on every CPU. The modules
// below marked `allow` are off those paths (adapters, and engines that keep the system
// libm for now).
#![deny(clippy::disallowed_methods)]

#[allow(clippy::disallowed_methods)]
pub mod ahp;
#[allow(clippy::disallowed_methods)]
pub mod app;
pub mod campaign;
pub mod capture;
pub mod catalogue;
#[allow(clippy::disallowed_methods)]
pub mod check;
#[allow(clippy::disallowed_methods)]
pub mod cli;
#[allow(clippy::disallowed_methods)]
pub mod closed_form;
pub mod engine;
pub mod eta;
pub mod files;
pub mod integrate;
pub mod jobs;
#[allow(clippy::disallowed_methods)]
pub mod joint;
pub mod monitor;
#[allow(clippy::disallowed_methods)]
pub mod quadtrap;
#[allow(clippy::disallowed_methods)]
pub mod record;
#[allow(clippy::disallowed_methods)]
pub mod report;
pub mod rng;
pub mod scenario;
pub mod signal;
pub mod simd;
#[allow(clippy::disallowed_methods)]
pub mod sun;
pub mod tether;
#[cfg(feature = "tui")]
#[allow(clippy::disallowed_methods)]
pub mod tui;
pub mod units;
pub mod validate;
