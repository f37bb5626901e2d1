//! Constant avoidance angle (CAA) geometry, thesis 5.1, 5.5 and 5.6, computed for the
//! barycenter of the formation (6.2.3.3). One concern per module, all re-exported here:
//!
//! - `cone`: arcs of NED courses ([`Cone`]) and the thesis' edge index j ([`Side`]).
//! - `vision`: the extended vision cone of one obstacle seen from the barycenter,
//!   [`VisionCone`] (5.11), with the exact tangent (erratum E5) and the safety angle α₀ (constant, or
//!   from a minimum distance δ by (5.28)–(5.31), see [`alpha0_from_min_distance`] and
//!   [`alpha0_dynamic`]).
//! - `compensation`: the obstacle-velocity compensation [`compensate_edge`] /
//!   [`compensate`] (5.1)–(5.10) by the vector identity of erratum E6, giving the
//!   [`CompensatedCone`] V_c of (5.12).
//! - `fallback`: what the baseline steers where the thesis' CAA has no answer — the arc of
//!   collision courses when Assumption 5.1 fails ([`collision_courses`]) and the best
//!   passing course when no course is free ([`best_passing_course`]).
//! - `merge`: the multiple-obstacle merge of 5.6, [`merge_cones`], into at most
//!   [`MAX_CONES`] [`MergedCone`]s, allocation-free.
//!
//! This module itself holds the constants the modules share and the system radius.
//!
//! # Conventions
//! NED angles from north, clockwise positive, wrapped to (−π, π] (erratum E7). An arc of courses
//! ([`Cone`]) runs *clockwise* from its port edge to its starboard edge. The thesis' edge
//! index is kept: **j = 1 is the port edge** χ⁽¹⁾ (the smaller angle, γ_o − γ_t − α₀ by
//! (5.11b)–(5.11c)) and **j = 2 the starboard edge** χ⁽²⁾ (γ_o + γ_t + α₀). This is the
//! only reading consistent with the rest of chapter 5: the exit test (5.14) leaves the cone
//! through χ⁽¹⁾ by χ_d − χ⁽¹⁾ ≤ 0 (to port of it) and through χ⁽²⁾ by χ_d − χ⁽²⁾ ≥ 0, the
//! head-on rule (5.19) calls j = 2 "the starboard turn … in the clockwise direction", and the
//! overtaking rule (5.25) calls j = 1 "a counterclockwise turn". See [`Side`].
//!
//! The edges themselves count as outside the cone: a course exactly on χ⁽ʲ⁾ is the
//! avoidance course, and (5.14) exits with equality.
//!
//! Radii: every function here takes the *inflated* radius R = R_o + R_sys, the obstacle
//! radius plus the system radius of [`system_radius`] (design spec §6), so the barycenter can be
//! treated as a point.

mod compensation;
mod cone;
mod fallback;
mod merge;
mod vision;

pub use compensation::{
    compensate, compensate_edge, compensate_edge_with, compensate_with, CompensatedCone,
    CompensatedEdge, Compensation,
};
pub use cone::{clockwise_offset, Cone, Side};
pub use fallback::{best_passing_course, collision_courses};
pub use merge::{default_min_gap, merge_cones, passage_too_narrow, MergedCone, MergedCones};
pub use vision::{alpha0_dynamic, alpha0_from_min_distance, CpaReading, VisionCone};

use std::f64::consts::PI;

/// Most obstacle cones [`merge_cones`] takes; further ones are ignored and flagged.
pub const MAX_CONES: usize = 8;

/// The thesis' safety angle α₀ = π/8 \[rad\] (chapters 8 and 9).
pub const THESIS_ALPHA0: f64 = PI / 8.0;

/// The thesis' safety angle of the critical mode (5.26)–(5.27), α₀ = 7π/24 \[rad\], i.e.
/// π/8 + π/6 (chapter 8).
pub const THESIS_CRITICAL_ALPHA0: f64 = 7.0 * PI / 24.0;

/// Relative speeds below this [m/s] mean "no relative motion": no collision course, and
/// no velocity to compensate.
const REL_SPEED_EPS: f64 = 1e-9;

/// Radius R_sys \[m\] of the formation treated as one system: the environment's
/// definition, the one the episode's metrics and observation use.
pub use colav_env::geometry::system_radius;

#[cfg(test)]
mod tests {
    use super::*;
    use colav_env::geometry::Vec2;
    use colav_env::EpisodeRng;
    use rand::Rng;

    /// A vector with both components uniform in [−r, r).
    pub(super) fn random_vec(rng: &mut EpisodeRng, r: f64) -> Vec2 {
        Vec2::new(rng.random_range(-r..r), rng.random_range(-r..r))
    }

    #[test]
    fn system_radius_is_half_the_spacing_plus_a_hull() {
        let r = system_radius(&Vec2::new(0.0, -20.0), &Vec2::new(0.0, 20.0), 5.0);
        assert_eq!(r, 25.0);
        assert_eq!(default_min_gap(r), 50.0);
    }
}
