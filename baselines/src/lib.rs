//! colav-baselines: the thesis' constant avoidance angle (CAA) method with COLREGs,
//! critical mode and CPA hysteresis, run from the barycenter inside the NSB scheme, as a
//! reference policy for every colavgym episode; and the chapter-7 bounds.
//!
//! Modules: `caa` (vision cones, compensation, merging), `colregs` (classifier and turn
//! rules), `mode` (the mode machine), `trajectory` (path updates), `policy`
//! ([`policy::CaaNsbPolicy`]), `bounds` (chapter 7), `record` (one scenario run and
//! recorded, for the CLI's `run` and the reproduction set), `reproduction` (the thesis
//! set), `rollout` (one encounter run to its end), `avoidability` (could a simple
//! manoeuvre have avoided an encounter's collision?).

pub mod avoidability;
pub mod bounds;
pub mod caa;
pub mod colregs;
pub mod mode;
pub mod policy;
pub mod record;
pub mod reproduction;
pub mod rollout;
pub mod scenario_file;
pub mod trajectory;

pub use colav_env;
