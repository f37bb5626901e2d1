//! colav-baselines: the thesis' constant avoidance angle (CAA) method with COLREGs,
//! critical mode and CPA hysteresis, run from the barycenter inside the NSB scheme, as a
//! reference policy for every colavgym episode; and the chapter-7 bounds.
//!
//! Built in the baseline issue; this crate exists so the workspace has its final shape.

pub mod bounds;
pub mod caa;
pub mod colregs;

pub use colav_env;
