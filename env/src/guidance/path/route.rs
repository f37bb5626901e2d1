//! The waypoint route (6.51) and its along-track switching rule (6.55): which waypoint is
//! next, when to switch, and how the reference path is turned towards it.

use crate::error::{check_range_with, ConfigError, Result};
use crate::geometry::{angle_of, wrap_angle, Vec2};
use crate::math;

use super::{PathParams, PathPoint, ReferencePath, Waypoints};

/// Largest |coordinate| of a waypoint [m] that validation accepts (10 000 km); beyond it
/// the f64 path arithmetic would lose centimetre resolution.
const WAYPOINT_LIMIT_M: f64 = 1.0e7;

/// Consecutive waypoints closer than this [m] coincide: their leg has no direction.
const MIN_LEG_LENGTH_M: f64 = 1.0e-3;

/// A route of waypoints (6.51) with the along-track switching rule (6.55). It owns the
/// path while the vessels are in normal path following: [`WaypointRoute::update`] switches
/// waypoints and turns the path on inscribed circles towards the next one.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaypointRoute {
    waypoints: Waypoints,
    /// Index of the next waypoint to reach, in 1..len.
    next: usize,
    /// Start of the current route leg [m]: the last waypoint reached, or the path point
    /// where the path was last re-aimed at the next waypoint ([`WaypointRoute::rejoin`]).
    leg_start: Vec2,
    finished: bool,
}

impl WaypointRoute {
    /// A route over `waypoints` [m, NED], heading for waypoint 1; see
    /// [`WaypointRoute::validate_waypoints`] for what is accepted.
    pub fn new(waypoints: impl Into<Waypoints>) -> Result<Self> {
        let waypoints = waypoints.into();
        Self::validate_waypoints(waypoints.as_slice())?;
        let leg_start = waypoints.as_slice()[0];
        Ok(Self {
            waypoints,
            next: 1,
            leg_start,
            finished: false,
        })
    }

    /// A route over waypoints already validated (those of a
    /// [`Scenario`](crate::scenario::Scenario): at least two, see
    /// [`WaypointRoute::validate_waypoints`]), heading for waypoint 1.
    pub fn from_validated(waypoints: Waypoints) -> Self {
        debug_assert!(
            Self::validate_waypoints(waypoints.as_slice()).is_ok(),
            "unvalidated waypoints"
        );
        let leg_start = waypoints.as_slice()[0];
        Self {
            waypoints,
            next: 1,
            leg_start,
            finished: false,
        }
    }

    /// Checks a waypoint list: at least 2 waypoints, every coordinate finite and within
    /// ±1e7 m, consecutive waypoints at least 1 mm apart. Errors name the waypoint index
    /// (`waypoints[3].east`, `waypoints[1], waypoints[2]`).
    pub fn validate_waypoints(waypoints: &[Vec2]) -> Result<()> {
        Self::validate_waypoints_with(waypoints.len(), |i| waypoints[i])
    }

    /// [`WaypointRoute::validate_waypoints`] over `n` waypoints given by `waypoint(i)`, so a
    /// caller holding them in another form validates without allocating.
    pub fn validate_waypoints_with(n: usize, waypoint: impl Fn(usize) -> Vec2) -> Result<()> {
        if n < 2 {
            return Err(ConfigError::OutOfRange {
                field: "waypoints.len".to_owned(),
                value: n as f64,
                expected: "at least 2 waypoints".to_owned(),
            });
        }
        for i in 0..n {
            let w = waypoint(i);
            check_range_with(
                || format!("waypoints[{i}].north"),
                w.x,
                -WAYPOINT_LIMIT_M,
                WAYPOINT_LIMIT_M,
            )?;
            check_range_with(
                || format!("waypoints[{i}].east"),
                w.y,
                -WAYPOINT_LIMIT_M,
                WAYPOINT_LIMIT_M,
            )?;
            if i > 0 {
                let d = (w - waypoint(i - 1)).norm();
                if d < MIN_LEG_LENGTH_M {
                    return Err(ConfigError::Inconsistent {
                        fields: format!("waypoints[{}], waypoints[{i}]", i - 1),
                        reason: format!(
                            "consecutive waypoints are {d} m apart \
                             (at least {MIN_LEG_LENGTH_M} m expected)"
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks a decoded route (a saved state's): its waypoints as
    /// [`WaypointRoute::validate_waypoints`] accepts them, the next waypoint's index in
    /// `1..len`, and a finite leg start.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let w = self.waypoints.as_slice();
        Self::validate_waypoints(w).map_err(|e| e.to_string())?;
        if !(1..w.len()).contains(&self.next) {
            return Err(format!(
                "next waypoint {}, expected an index in 1..{}",
                self.next,
                w.len()
            ));
        }
        if !(self.leg_start.x.is_finite() && self.leg_start.y.is_finite()) {
            return Err("the leg start is not finite".into());
        }
        Ok(())
    }

    /// Replaces the waypoints by already validated ones (those of a
    /// [`Scenario`](crate::scenario::Scenario)) and starts over: a shared list is shared,
    /// an owned one copied into this route's buffer ([`Waypoints::assign`]). At least two
    /// waypoints are required (validation guarantees it).
    pub fn assign_validated(&mut self, waypoints: &Waypoints) {
        debug_assert!(waypoints.len() >= 2, "a route needs at least two waypoints");
        self.waypoints.assign(waypoints);
        self.reset();
    }

    /// Makes this route a copy of `other` (waypoints and progress), reusing the allocation
    /// (sharing a shared list).
    pub fn copy_from(&mut self, other: &WaypointRoute) {
        self.waypoints.assign(&other.waypoints);
        self.next = other.next;
        self.leg_start = other.leg_start;
        self.finished = other.finished;
    }

    /// Starts the route over again from waypoint 0 (the waypoints are kept; no allocation).
    pub fn reset(&mut self) {
        self.next = 1;
        self.leg_start = self.waypoints.as_slice()[0];
        self.finished = false;
    }

    /// The initial reference path: the straight (6.52) from waypoint 0 towards waypoint 1,
    /// with θ = 0 at waypoint 0 (erratum E2: the angle is atan2(Δeast, Δnorth)).
    pub fn initial_path(&self) -> ReferencePath {
        let w = self.waypoints.as_slice();
        let (w0, w1) = (w[0], w[1]);
        ReferencePath::new_straight(w0, angle_of(&(w1 - w0)), 0.0)
    }

    /// Heap bytes of the waypoint buffer this route owns alone (0 for a shared list:
    /// [`Waypoints::heap_bytes`]).
    pub fn heap_bytes(&self) -> usize {
        self.waypoints.heap_bytes()
    }

    /// The waypoints \[m\], NED.
    pub fn waypoints(&self) -> &[Vec2] {
        self.waypoints.as_slice()
    }

    /// Index of the next waypoint to reach (the last one once finished).
    #[inline]
    pub fn next_index(&self) -> usize {
        self.next
    }

    /// The next waypoint to reach \[m\].
    #[inline]
    pub fn next_waypoint(&self) -> Vec2 {
        self.waypoints.as_slice()[self.next]
    }

    /// Start of the current route leg \[m\] (see [`WaypointRoute::rejoin`]).
    #[inline]
    pub fn leg_start(&self) -> Vec2 {
        self.leg_start
    }

    /// Whether the barycenter has passed the last waypoint along track.
    #[inline]
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Remaining along-track distance \[m\] of `p_b` to the next waypoint, measured along the
    /// current route leg: the left side of (6.55), leg length − along-track distance from
    /// the leg start. Negative once `p_b` is abreast of or past the waypoint.
    #[inline]
    pub fn remaining(&self, p_b: &Vec2) -> f64 {
        let w = self.next_waypoint();
        let leg = w - self.leg_start;
        if leg.norm() < MIN_LEG_LENGTH_M {
            // A rejoin exactly at the waypoint leaves no leg to measure along: reached.
            return 0.0;
        }
        (w - p_b).dot(&leg) / leg.norm()
    }

    /// Switching distance R_switch \[m\] of (6.55) at the next waypoint: the configured one,
    /// else r_c·tan(|Δγ|/2) for the turn there — the distance from the corner at which an
    /// inscribed circle touches both legs (0 without circles, and at the last waypoint) —
    /// either capped at half the shorter of the two legs. The cap keeps a waypoint from being
    /// "reached" before the barycenter has covered half its leg, and leaves at least half
    /// the next leg ahead of it: a sharp turn (tan → ∞ as |Δγ| → 180°) capped at the whole
    /// leg would switch at the leg's start, and on a there-and-back route finish the route
    /// on the first step.
    pub fn switch_distance(&self, params: &PathParams) -> f64 {
        let wps = self.waypoints.as_slice();
        if self.next + 1 >= wps.len() {
            return params.r_switch.unwrap_or(0.0);
        }
        let w = wps[self.next];
        let after = wps[self.next + 1];
        let cap = 0.5 * (w - self.leg_start).norm().min((after - w).norm());
        if let Some(r_switch) = params.r_switch {
            return r_switch.min(cap);
        }
        if !params.circles() {
            return 0.0;
        }
        let turn = wrap_angle(angle_of(&(after - w)) - angle_of(&(w - self.leg_start)));
        let tangent = params.r_c * math::tan(0.5 * turn.abs());
        tangent.min(cap)
    }

    /// One step of waypoint guidance at θ with the barycenter at `p_b` \[m\]; returns the path
    /// point at θ afterwards (same position as before: switching never moves the path).
    ///
    /// (a) Switching (6.55): while the remaining along-track distance to the next waypoint
    /// is at most [`WaypointRoute::switch_distance`], that waypoint is reached and the path
    /// is retargeted from its current point towards the waypoint after it. While the path
    /// turns, γ_new is re-aimed every call at the next waypoint from the current path
    /// point, so the turn ends on the line through that waypoint even when the switch came
    /// late (a coarse step, a barycenter lagging the path). (b) The route is finished once
    /// `p_b` is along track abreast of or past the last waypoint; the path then goes on
    /// straight.
    ///
    /// Call it only while the route owns the path (not while a policy avoids a collision).
    /// A waypoint closer than 2·r_c across the turn can leave it inside the circle, where
    /// the tangent never aims at it; the circle then keeps turning until the along-track
    /// rule switches on.
    pub fn update(
        &mut self,
        path: &mut ReferencePath,
        theta: f64,
        p_b: &Vec2,
        params: &PathParams,
    ) -> PathPoint {
        let mut here = path.update(theta);
        let last = self.waypoints.len() - 1;
        while !self.finished {
            let remaining = self.remaining(p_b);
            if self.next == last {
                self.finished = remaining <= 0.0;
                break;
            }
            if remaining > self.switch_distance(params) {
                break;
            }
            self.leg_start = self.waypoints.as_slice()[self.next];
            self.next += 1;
            path.retarget(theta, angle_of(&(self.next_waypoint() - here.p)), params);
            here = path.point(theta);
        }
        if path.is_turning(theta) {
            path.retarget(theta, angle_of(&(self.next_waypoint() - here.p)), params);
            here = path.point(theta);
        }
        here
    }

    /// Suggestion 2 on leaving collision avoidance (6.3.2.2): a new route leg from the
    /// current path point at θ to the next waypoint, entered through an inscribed circle
    /// that [`WaypointRoute::update`] keeps aimed at the waypoint.
    pub fn rejoin(&mut self, path: &mut ReferencePath, theta: f64, params: &PathParams) {
        let here = path.update(theta);
        self.leg_start = here.p;
        path.retarget(theta, angle_of(&(self.next_waypoint() - here.p)), params);
    }
}
