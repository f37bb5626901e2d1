//! colav-vec-env: N colavgym episodes stepped in parallel (rayon) into contiguous,
//! preallocated batch buffers, with the CAA/NSB reference policy for every episode.
//!
//! Built in the vec_env issue; this crate exists so the workspace has its final shape.

pub use colav_baselines;
pub use colav_env;
