//! Trajectory generation in collision-avoidance mode, thesis 6.3.2–6.3.3: path update
//! suggestion 1 (6.56) and suggestion 2 (6.57), entered and steered through inscribed
//! circles (6.58)–(6.60) with γ_new updated at every decision, on the path types of
//! `colav_env::guidance::path`.
//!
//! The policy owns this trajectory and its own θ while it avoids (and, for suggestion 2,
//! while it rejoins the route); otherwise it follows the episode's nominal path.

use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::geometry::{wrap_angle, Vec2};
use colav_env::guidance::path::{
    along_speed, los_course, path_errors, theta_dot, PathParams, ReferencePath, WaypointRoute,
};

use crate::mode::Suggestion;

/// The policy's own path while it avoids or rejoins.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CaTrajectory {
    path: ReferencePath,
    route: WaypointRoute,
    theta: f64,
    phase: Phase,
    rejoin_next: usize,
}

/// What the trajectory is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    /// Not in use: the episode's nominal path is followed.
    Idle,
    /// Following the avoidance line at γ_ca.
    Avoiding,
    /// Suggestion 2 after the exit: a new leg to the next waypoint.
    Rejoining,
}

impl CaTrajectory {
    /// An idle trajectory for the episode `ep` (allocates the route copy once).
    pub fn new(ep: &Episode) -> Self {
        Self {
            path: *ep.path(),
            route: ep.route().clone(),
            theta: ep.theta(),
            phase: Phase::Idle,
            rejoin_next: 0,
        }
    }

    /// Back to idle for a new episode (no allocation).
    pub fn reset(&mut self, ep: &Episode) {
        self.path = *ep.path();
        self.route.copy_from(ep.route());
        self.theta = ep.theta();
        self.phase = Phase::Idle;
    }

    /// Checks a decoded trajectory (a saved state's): its route
    /// ([`WaypointRoute::validate`]) and path ([`ReferencePath::validate`]), a finite θ,
    /// and the waypoint it rejoins an index of the route.
    pub fn validate(&self) -> Result<(), String> {
        self.route.validate().map_err(|e| format!("route: {e}"))?;
        self.path.validate().map_err(|e| format!("path: {e}"))?;
        if !self.theta.is_finite() {
            return Err(format!("theta is {}, expected a finite number", self.theta));
        }
        if self.rejoin_next >= self.route.waypoints().len() {
            return Err(format!(
                "rejoins waypoint {}, expected an index below {}",
                self.rejoin_next,
                self.route.waypoints().len()
            ));
        }
        Ok(())
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Path parameters of avoidance paths: the episode's, with circles off when disabled.
    pub fn path_params(cfg: &EnvConfig, circles: bool) -> PathParams {
        PathParams {
            r_c: if circles { cfg.path.r_c } else { 0.0 },
            ..cfg.path
        }
    }

    /// Starts avoiding along γ_ca `gamma_ca` \[rad\]: suggestion 1 (6.56) starts a line at the
    /// barycenter (on its current course, turning through a circle when enabled);
    /// suggestion 2 (6.57) turns off the path being followed at its current point. θ
    /// continues from the episode's — except while rejoining after an earlier avoidance:
    /// then the path being followed is the policy's own rejoin leg, and the new avoidance
    /// line starts from it at the own θ. Starting from the nominal path instead (100–300 m
    /// away by then) would make the LOS steer back towards the nominal path, which is
    /// where the obstacle that caused the first avoidance usually is.
    pub fn begin(
        &mut self,
        ep: &Episode,
        suggestion: Suggestion,
        gamma_ca: f64,
        params: &PathParams,
    ) {
        let rejoining = self.phase == Phase::Rejoining;
        if !rejoining {
            self.theta = ep.theta();
            self.route.copy_from(ep.route());
        }
        match suggestion {
            Suggestion::One => {
                self.path = ReferencePath::new_straight(
                    ep.barycenter(),
                    ep.barycenter_course(),
                    self.theta,
                );
            }
            Suggestion::Two if rejoining => {}
            Suggestion::Two => self.path = *ep.path(),
        }
        self.path.retarget(self.theta, gamma_ca, params);
        self.phase = Phase::Avoiding;
    }

    /// Re-aims the avoidance path at the current γ_ca while it is still turning through
    /// its inscribed circle (6.3.3: "care is taken to continuously update γ_new"). Once on
    /// the straight (6.56)/(6.57), the avoidance angle is constant — the *constant*
    /// avoidance angle — so the line keeps its distance instead of spiralling in along
    /// the ever-widening cone edge.
    ///
    /// A target that has fallen behind the circle's tangent (the edge swung back: a
    /// δ-tuned α₀ shrinking, (5.31), or the obstacle passing) ends the turn on the current
    /// tangent, when `clear(tangent)` says that course is free, instead of turning back on
    /// a new circle: a reversed turn asks the rate-limited heading for an S-bend tighter
    /// than the circle (below the sweep's turning radius), for no gain in clearance.
    pub fn steer(&mut self, gamma_ca: f64, params: &PathParams, clear: impl Fn(f64) -> bool) {
        if self.phase != Phase::Avoiding || !self.path.is_turning(self.theta) {
            return;
        }
        let tangent = self.path.point(self.theta).gamma;
        let aim = match self.path.target(self.theta) {
            Some(target)
                if wrap_angle(target - tangent) * wrap_angle(gamma_ca - tangent) <= 0.0
                    && clear(tangent) =>
            {
                tangent
            }
            _ => gamma_ca,
        };
        self.path.retarget(self.theta, aim, params);
    }

    /// Re-plans the avoidance path onto γ_ca `gamma_ca` \[rad\] from its current point,
    /// through an inscribed circle (or a straight for a change of at most ε_c), whether or
    /// not a turn is running: the mode machine found the line inside a cone again
    /// (`Transition::Replan`) or escalated to the critical mode.
    pub fn replan(&mut self, gamma_ca: f64, params: &PathParams) {
        if self.phase == Phase::Avoiding {
            self.path.retarget(self.theta, gamma_ca, params);
        }
    }

    /// Whether the own path is turning on an inscribed circle at the own θ.
    pub fn is_turning(&self) -> bool {
        self.path.is_turning(self.theta)
    }

    /// The direction \[rad\] of the avoidance line being followed: the target of a running
    /// inscribed circle, else the path angle at the own θ.
    pub fn line_course(&self) -> f64 {
        self.path
            .target(self.theta)
            .unwrap_or_else(|| self.path.point(self.theta).gamma)
    }

    /// Leaves the avoidance path: suggestion 1 returns to the nominal path (idle);
    /// suggestion 2 starts a new leg from the current path point to the next waypoint.
    pub fn end(&mut self, ep: &Episode, suggestion: Suggestion, params: &PathParams) {
        match suggestion {
            Suggestion::One => self.phase = Phase::Idle,
            Suggestion::Two => {
                self.route.copy_from(ep.route());
                self.route.rejoin(&mut self.path, self.theta, params);
                self.rejoin_next = self.route.next_index();
                self.phase = Phase::Rejoining;
            }
        }
    }

    /// Advances the own θ by the update law (6.29) over `dt` \[s\] with the barycenter's
    /// current state, and (when rejoining) lets the route switch; rejoining ends when the
    /// episode's route has passed the waypoint being rejoined.
    pub fn advance(&mut self, cfg: &EnvConfig, ep: &Episode, dt: f64, params: &PathParams) {
        if self.phase == Phase::Idle || dt <= 0.0 {
            return;
        }
        let p_b = ep.barycenter();
        let pp = if self.phase == Phase::Rejoining {
            self.route.update(&mut self.path, self.theta, &p_b, params)
        } else {
            self.path.update(self.theta)
        };
        let err = path_errors(&pp, &p_b);
        let along = along_speed(&ep.barycenter_velocity(), pp.gamma);
        self.theta += dt * theta_dot(along, err.x, cfg.k_theta);
        if self.phase == Phase::Rejoining
            && (ep.route().next_index() != self.rejoin_next || ep.route().finished())
        {
            self.phase = Phase::Idle;
        }
    }

    /// LOS course (6.33) of the barycenter on the own path \[rad\], and the path angle.
    pub fn course(&self, cfg: &EnvConfig, p_b: &Vec2) -> (f64, f64) {
        let pp = self.path.point(self.theta);
        let err = path_errors(&pp, p_b);
        (los_course(&pp, &err, cfg.mu), pp.gamma)
    }

    /// The own path and θ.
    pub fn path(&self) -> (&ReferencePath, f64) {
        (&self.path, self.theta)
    }

    /// Heap bytes of the route copy.
    pub fn heap_bytes(&self) -> usize {
        self.route.heap_bytes()
    }
}
