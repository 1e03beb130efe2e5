//! Quad-trap workbench engine (issue 10): the prototype capture mechanism of report A 5.7,
//! its lab tests (A 5.1-5.8), the design checks of A 4.1 and 4.6, and P(capture).

pub mod closure;
pub mod contact;
pub mod design;
pub mod geometry;
pub mod model;
pub mod ranger;
pub mod scenario;
pub mod sensors;
pub mod shot;
pub mod stages;
pub mod stats;

pub use scenario::*;
