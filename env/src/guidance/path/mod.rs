//! Reference paths of the barycenter, LOS guidance and the θ update law (thesis 6.2.3, 6.3).
//!
//! The path parameter θ is global: the update law (6.29) integrates it for the whole
//! episode and nothing ever resets it. Where the thesis resets θ — the avoidance lines
//! (6.56)/(6.57) and the inscribed circles (6.59b) — every [`Leg`] instead stores the θ at
//! which it starts (`theta0`), so a new leg begins exactly at the current path point and
//! the path stays a continuous function of θ across every update.
//!
//! - [`Leg`]: one piece of path, a straight line (6.52)/(6.56)/(6.57) or an inscribed circle
//!   (6.58)–(6.59) that, past its exit (6.60), continues as the tangent straight.
//! - [`ReferencePath`]: the current leg and the rule that changes it
//!   ([`ReferencePath::retarget`]): small heading changes jump to a new straight, larger
//!   ones turn on a circle of fixed radius whose target angle can be updated every step.
//! - [`WaypointRoute`]: the waypoints (6.51) and the along-track switching rule (6.55),
//!   over [`Waypoints`] owned or shared between routes.
//! - Free functions: path-following errors (6.23), lookahead (6.34), LOS course (6.33),
//!   and the θ update law (6.29)–(6.30).
//!
//! One concern per module, all re-exported here: `leg` ([`Leg`], [`ReferencePath`]),
//! `route` ([`WaypointRoute`]), `waypoints` ([`Waypoints`]) and `los` (the free functions); this module holds the
//! [`PathPoint`] and the [`PathParams`] they share.
//!
//! θ has the unit of arc length \[m\] on straight legs; on a circle the path advances
//! `r_c·f_c` metres per unit θ (one metre with the default `f_c = 1/r_c`, design spec §5).
//!
//! One guidance step, in this order (nothing here allocates):
//! 1. `route.update(&mut path, theta, &p_b, &params)` (or `path.update(theta)` while a
//!    policy owns the path) gives the path point `pp` at θ;
//! 2. `err = path_errors(&pp, &p_b)`, `chi_d = los_course(&pp, &err, mu)`;
//! 3. `theta += dt * theta_dot(mean_along_speed, err.x, k_theta)`.

mod leg;
mod los;
mod route;
mod waypoints;

pub use leg::{Leg, ReferencePath};
pub use los::{along_speed, f_theta, lookahead, los_course, path_errors, theta_dot};
pub use route::WaypointRoute;
pub use waypoints::Waypoints;

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, Result};
use crate::geometry::Vec2;

/// The desired barycenter state on the path at one value of θ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PathPoint {
    /// Position on the path \[m\], NED `[north, east]`.
    pub p: Vec2,
    /// Path-tangential angle γ_p \[rad\] in (−π, π], from north, clockwise positive.
    pub gamma: f64,
    /// Signed curvature κ [1/m]: positive when the path turns to starboard (clockwise in
    /// NED), 0 on straight legs, ±1/r_c on inscribed circles.
    pub kappa: f64,
}

/// Parameters of path generation: inscribed circles (6.58)–(6.60) and waypoint switching
/// (6.55). Immutable during an episode; validate once with [`PathParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PathParams {
    /// Inscribed circle radius R_c \[m\], typically 50–200 (thesis: 125); 0 disables the
    /// circles, so every heading change becomes a corner of the path.
    pub r_c: f64,
    /// Circle update frequency f_c [rad per unit θ, i.e. 1/m]; `None` means 1/r_c, which
    /// makes θ the arc length on circles too (design spec §5). The thesis used 0.01 with r_c = 125.
    pub f_c: Option<f64>,
    /// Exit tolerance ε_c of (6.60) \[rad\], typically 0.005–0.05: a heading change of at most
    /// ε_c is applied as a new straight leg without a circle, as is a target that has moved
    /// back by at most ε_c behind the tangent of a running circle.
    pub eps_c: f64,
    /// Switching distance R_switch of (6.55) \[m\]; `None` means automatic: r_c·tan(|Δγ|/2)
    /// for the turn at the next waypoint, so that the inscribed circle starts and ends on
    /// the two legs (0 without circles: switch abreast of the waypoint).
    pub r_switch: Option<f64>,
}

impl Default for PathParams {
    /// The thesis' circle radius (chapter 8), f_c = 1/r_c (design spec §5), ε_c = 0.01 rad and the
    /// automatic switching distance.
    fn default() -> Self {
        Self {
            r_c: 125.0,
            f_c: None,
            eps_c: 0.01,
            r_switch: None,
        }
    }
}

impl PathParams {
    /// Checks every field; errors name the field as `path.<field>`.
    pub fn validate(&self) -> Result<()> {
        check_range("path.r_c", self.r_c, 0.0, 1.0e4)?;
        if let Some(f_c) = self.f_c {
            check_positive("path.f_c", f_c, 1.0e3)?;
        }
        check_range("path.eps_c", self.eps_c, 0.0, 0.5)?;
        if let Some(r_switch) = self.r_switch {
            check_range("path.r_switch", r_switch, 0.0, 1.0e5)?;
        }
        Ok(())
    }

    /// Whether heading changes are smoothed by inscribed circles (r_c > 0).
    #[inline]
    pub fn circles(&self) -> bool {
        self.r_c > 0.0
    }

    /// The effective circle update frequency f_c [1/m]: the configured one, else 1/r_c.
    #[inline]
    pub fn circle_frequency(&self) -> f64 {
        self.f_c.unwrap_or(1.0 / self.r_c)
    }
}

#[cfg(test)]
mod tests;
