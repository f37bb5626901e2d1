//! Values of the thesis that more than one layer reads, each named once here so that the
//! policy, the evaluator and the sampler cannot drift apart. Like `limits`, this module
//! imports nothing of the crate: every layer may use it.

/// The collision-avoidance activation distance d_ca of the thesis \[m\]: 300 m, the
/// chapter-8 value (simulation parameters). Read as the CAA baseline's default `d_ca`
/// (5.12b), the COLREGs evaluator's default `crossing_ahead_range` (farther ahead a
/// crossing is not close quarters) and the encounter sampler's default
/// `min_start_distance` (an encounter starts outside the policy's activation range).
pub const THESIS_D_CA: f64 = 300.0;
