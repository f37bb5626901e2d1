//! The bounds of a sound state ([`NUMERICAL_LIMITS`]) and the check the step loop runs
//! after every physics step, which ends a diverging episode before non-finite numbers
//! reach the view, the metrics and the reward.

use super::Episode;

/// Bounds of a sound state, beyond which an episode ends with
/// [`EpisodeMetrics::numerical`](super::EpisodeMetrics::numerical): |position| (vessels and obstacles) at most 1e8 m (ten
/// times the waypoint limit), speed at most 1e3 m/s, |yaw rate| at most 1e3 rad/s, and
/// every state and θ finite. No valid config gets near them; they catch a diverging
/// integration before it turns into ±∞ and NaN.
pub const NUMERICAL_LIMITS: NumericalLimits = NumericalLimits {
    position: 1e8,
    speed: 1e3,
    yaw_rate: 1e3,
};

/// See [`NUMERICAL_LIMITS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericalLimits {
    /// Largest |north|, |east| \[m\].
    pub position: f64,
    /// Largest |u|, |v| of a vessel and speed of an obstacle [m/s].
    pub speed: f64,
    /// Largest |r| [rad/s].
    pub yaw_rate: f64,
}

impl Episode {
    /// Whether every vessel and obstacle state and θ are finite and within
    /// [`NUMERICAL_LIMITS`].
    pub(super) fn state_is_sound(&self) -> bool {
        let l = &NUMERICAL_LIMITS;
        let vessels = self.usvs[..self.num_vessels].iter().all(|u| {
            let s = &u.state;
            s.x.abs() <= l.position
                && s.y.abs() <= l.position
                && s.psi.is_finite()
                && s.u.abs() <= l.speed
                && s.v.abs() <= l.speed
                && s.r.abs() <= l.yaw_rate
                && u.jets.rpm.is_finite()
                && u.jets.nozzle.is_finite()
        });
        let obstacles =
            self.obstacles.states().iter().all(|o| {
                o.x.abs() <= l.position && o.y.abs() <= l.position && o.u.abs() <= l.speed
            });
        vessels && obstacles && self.theta.is_finite()
    }
}
