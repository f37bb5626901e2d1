//! colav-env: one colavgym episode.
//!
//! The plant of two (or one) FFI water-jet USVs, Odin and Frigg (3-DOF Fossen model with
//! the Appendix A coefficients of the thesis), their water jets, the autopilot chain of
//! thesis chapter 4, moving circular obstacles, and — in later modules — the NSB formation
//! guidance, paths, scenarios and the `Episode` itself.
//!
//! Conventions, used everywhere in the workspace:
//! - NED frame: `x` north [m], `y` east [m], angles from north, clockwise positive [rad].
//! - Every angle difference is wrapped to (−π, π] with [`geometry::wrap_angle`] before use
//!   (erratum E7).
//! - Equation numbers `(3.10)` etc. refer to the thesis in `shared/reference/thesis.md`;
//!   `E3` etc. refer to the errata in SPEC section 9.

pub mod config;
pub mod control;
pub mod error;
pub mod geometry;
pub mod guidance;
pub mod model;
pub mod plant;

pub use error::{ConfigError, Result};
