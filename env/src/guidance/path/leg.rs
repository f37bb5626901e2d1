//! The reference path as a function of θ: one [`Leg`] at a time, a straight line or an
//! inscribed circle, and the [`ReferencePath`] rule that replaces the leg when the desired
//! path angle changes (6.52), (6.56)–(6.60).

use std::f64::consts::FRAC_PI_2;

use crate::geometry::{unit, wrap_angle, Vec2};

use super::{PathParams, PathPoint};

/// One piece of the reference path, a pure function of θ. `Copy`, so a policy can save the
/// current leg and restore it later ([`ReferencePath::set_leg`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Leg {
    /// Straight line `p(θ) = origin + (θ − θ0)·e(γ)`: the waypoint leg (6.52) and the
    /// avoidance lines (6.56)/(6.57), with the thesis' reset of θ replaced by `theta0`.
    Straight {
        /// Path point at θ = θ0 \[m\], NED.
        origin: Vec2,
        /// Path angle γ_p \[rad\], wrapped.
        gamma: f64,
        /// The unit vector e(γ_p) [-], evaluated once when the leg is made (every path
        /// point of the leg reads it).
        direction: Vec2,
        /// θ at which the leg starts [m of θ].
        theta0: f64,
    },
    /// Inscribed circle (6.58)–(6.59) from the path point at θ0, turning towards
    /// `gamma_new`; at `theta_exit` its tangent reaches `gamma_new` (6.60 with zero error)
    /// and, past it, the leg continues as the straight from the exit point at `gamma_new`.
    Circle {
        /// Circle centre (6.58a) \[m\], NED.
        centre: Vec2,
        /// Path angle γ_p,entrance at θ0 \[rad\], wrapped.
        gamma_entrance: f64,
        /// Turning direction sgn(γ_new − γ_p,entrance) of (6.58b): +1 starboard, −1 port.
        dir: f64,
        /// θ at the circle entrance [m of θ].
        theta0: f64,
        /// Circle update frequency f_c [1/m].
        f_c: f64,
        /// Circle radius R_c \[m\], > 0.
        r_c: f64,
        /// The angle γ_new \[rad\] the circle turns towards, wrapped; updatable.
        gamma_new: f64,
        /// θ at which the tangent reaches `gamma_new` [m of θ], ≥ θ0.
        theta_exit: f64,
    },
}

impl Leg {
    /// A straight leg from `origin` \[m\] at angle `gamma` \[rad\] starting at θ = `theta0`.
    /// Eq. (6.52) (unit speed in θ), (6.56) and (6.57).
    #[inline]
    pub fn straight(origin: Vec2, gamma: f64, theta0: f64) -> Self {
        let gamma = wrap_angle(gamma);
        Leg::Straight {
            origin,
            gamma,
            direction: unit(gamma),
            theta0,
        }
    }

    /// The inscribed circle entered at `from` (the path point at θ = `theta`) and turning
    /// the shorter way towards `gamma_new` \[rad\], with radius `r_c` \[m\] > 0 and frequency
    /// `f_c` [1/m] > 0. Eq. (6.58): the centre lies abeam at `r_c` on the side of the turn.
    pub fn enter_circle(from: &PathPoint, theta: f64, gamma_new: f64, r_c: f64, f_c: f64) -> Self {
        let gamma_new = wrap_angle(gamma_new);
        let diff = wrap_angle(gamma_new - from.gamma);
        // sgn(0) never occurs through `retarget` (it goes straight); +1 keeps it defined.
        let dir = if diff < 0.0 { -1.0 } else { 1.0 };
        Leg::Circle {
            centre: from.p + unit(from.gamma + dir * FRAC_PI_2) * r_c,
            gamma_entrance: from.gamma,
            dir,
            theta0: theta,
            f_c,
            r_c,
            gamma_new,
            theta_exit: theta + diff.abs() / f_c,
        }
    }

    /// θ at which this leg starts [m of θ].
    #[inline]
    pub fn theta0(&self) -> f64 {
        match *self {
            Leg::Straight { theta0, .. } | Leg::Circle { theta0, .. } => theta0,
        }
    }

    /// Whether θ lies on the circular part of a circle leg (before its exit).
    #[inline]
    pub fn turning_at(&self, theta: f64) -> bool {
        matches!(*self, Leg::Circle { theta_exit, .. } if theta < theta_exit)
    }

    /// The path point at θ. A circle past its exit continues as the straight tangent at
    /// γ_new, so the value is continuous in θ at the exit, whatever the step in θ.
    #[inline]
    pub fn point(&self, theta: f64) -> PathPoint {
        match *self {
            Leg::Straight {
                origin,
                gamma,
                direction,
                theta0,
            } => PathPoint {
                p: origin + direction * (theta - theta0),
                gamma,
                kappa: 0.0,
            },
            Leg::Circle {
                centre,
                gamma_entrance,
                dir,
                theta0,
                f_c,
                r_c,
                gamma_new,
                theta_exit,
            } => {
                if theta <= theta_exit {
                    circle_point(&centre, r_c, dir, gamma_entrance, (theta - theta0) * f_c)
                } else {
                    let exit = circle_point(
                        &centre,
                        r_c,
                        dir,
                        gamma_entrance,
                        (theta_exit - theta0) * f_c,
                    );
                    PathPoint {
                        p: exit.p + unit(gamma_new) * (theta - theta_exit),
                        gamma: gamma_new,
                        kappa: 0.0,
                    }
                }
            }
        }
    }

    /// The straight leg this leg has become at θ: a circle past its exit turns into the
    /// straight from its exit point; anything else is returned unchanged.
    fn settled(self, theta: f64) -> Self {
        match self {
            Leg::Circle {
                gamma_new,
                theta_exit,
                ..
            } if theta >= theta_exit => Leg::Straight {
                origin: self.point(theta_exit).p,
                gamma: gamma_new,
                direction: unit(gamma_new),
                theta0: theta_exit,
            },
            leg => leg,
        }
    }
}

/// A point of the circle of radius `r_c` [m] around `centre` entered at path angle
/// `gamma_entrance` [rad], after turning by `turned` = (θ − θ0)·f_c [rad] in direction `dir`.
/// Eq. (6.59): ξ_c = γ_entrance + dir·(−π/2 + turned) and γ_p = γ_entrance + dir·turned,
/// the tangent of the circle at ξ_c.
#[inline]
fn circle_point(centre: &Vec2, r_c: f64, dir: f64, gamma_entrance: f64, turned: f64) -> PathPoint {
    let xi = gamma_entrance + dir * (turned - FRAC_PI_2);
    PathPoint {
        p: centre + unit(xi) * r_c,
        gamma: wrap_angle(gamma_entrance + dir * turned),
        kappa: dir / r_c,
    }
}

/// The stateful reference path of the barycenter: the current [`Leg`] and the rule that
/// replaces it when the desired path angle changes. Every change starts the new leg at the
/// current path point, so the path position is continuous in θ; its angle is continuous
/// too, except for jumps of at most ε_c (and for every jump when circles are disabled).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferencePath {
    leg: Leg,
}

impl ReferencePath {
    /// A straight path from `origin` \[m\] at angle `gamma` \[rad\], starting at θ = `theta`.
    pub fn new_straight(origin: Vec2, gamma: f64, theta: f64) -> Self {
        Self {
            leg: Leg::straight(origin, gamma, theta),
        }
    }

    /// Checks a decoded path (a saved state's): every number of its leg finite, and of a
    /// circle a radius and an update frequency above 0, a direction of ±1 and an exit at
    /// or after its entrance.
    pub fn validate(&self) -> Result<(), String> {
        match self.leg {
            Leg::Straight {
                origin,
                gamma,
                direction,
                theta0,
            } => {
                if ![origin.x, origin.y, gamma, theta0]
                    .iter()
                    .all(|v| v.is_finite())
                {
                    Err("a straight leg with a number that is not finite".into())
                } else if direction != unit(gamma) {
                    // The cached e(γ_p) is what every path point reads.
                    Err("a straight leg whose direction is not the unit vector of its angle".into())
                } else {
                    Ok(())
                }
            }
            Leg::Circle {
                dir,
                theta0,
                f_c,
                r_c,
                theta_exit,
                ..
            } => {
                // The centre and the two angles are finite where the points on the
                // circle's entrance, exit and continuation are.
                let points = [theta0, theta_exit, theta_exit + 1.0].map(|t| self.point(t));
                let finite = points
                    .iter()
                    .all(|p| p.p.x.is_finite() && p.p.y.is_finite() && p.gamma.is_finite());
                if finite
                    && [theta0, f_c, r_c, theta_exit].iter().all(|v| v.is_finite())
                    && r_c > 0.0
                    && f_c > 0.0
                    && dir.abs() == 1.0
                    && theta_exit >= theta0
                {
                    Ok(())
                } else {
                    Err(format!(
                        "a circle leg of radius {r_c} m, frequency {f_c} 1/m, direction {dir}, \
                         θ from {theta0} to {theta_exit} m (expected finite numbers, a positive \
                         radius and frequency, a direction of ±1 and an exit after the entrance)"
                    ))
                }
            }
        }
    }

    /// A path that follows `leg`.
    pub fn from_leg(leg: Leg) -> Self {
        Self { leg }
    }

    /// The current leg, e.g. to restore it later (suggestion 1 returns to the waypoint path
    /// at the grown θ, 6.3.2.1).
    #[inline]
    pub fn leg(&self) -> Leg {
        self.leg
    }

    /// Replaces the current leg; the path then is `leg.point(θ)`. Continuity is the
    /// caller's business (suggestion 1 jumps on purpose).
    #[inline]
    pub fn set_leg(&mut self, leg: Leg) {
        self.leg = leg;
    }

    /// Starts a straight at `origin` \[m\] with angle `gamma` \[rad\] at θ = `theta`, without a
    /// circle: suggestion 1's avoidance line from the barycenter. Eq. (6.56).
    pub fn restart(&mut self, origin: Vec2, gamma: f64, theta: f64) {
        self.leg = Leg::straight(origin, gamma, theta);
    }

    /// The path point at θ (pure; see [`Leg::point`]).
    #[inline]
    pub fn point(&self, theta: f64) -> PathPoint {
        self.leg.point(theta)
    }

    /// Commits a finished turn (a circle past its exit becomes its straight continuation)
    /// and returns the path point at θ, which is the same as before the commit.
    #[inline]
    pub fn update(&mut self, theta: f64) -> PathPoint {
        self.leg = self.leg.settled(theta);
        self.leg.point(theta)
    }

    /// Whether θ lies on a running inscribed circle.
    #[inline]
    pub fn is_turning(&self, theta: f64) -> bool {
        self.leg.turning_at(theta)
    }

    /// The angle γ_new \[rad\] of a running turn at θ, `None` on a straight.
    pub fn target(&self, theta: f64) -> Option<f64> {
        match self.leg {
            Leg::Circle {
                gamma_new,
                theta_exit,
                ..
            } if theta < theta_exit => Some(gamma_new),
            _ => None,
        }
    }

    /// Turns the path from its point at θ towards `gamma_new` \[rad\] (eqs. (6.57)–(6.60)):
    /// - circles disabled, or |wrap(γ_new − γ_p(θ))| ≤ ε_c: a straight at γ_new from the
    ///   current path point (an angle jump of at most ε_c with circles);
    /// - on a running circle whose tangent has not yet reached γ_new: keep the circle and
    ///   only move its target and exit, so calling this every step with a drifting γ_new
    ///   ("care is taken to continuously update γ_new", 6.3.3) leaves the path smooth;
    /// - otherwise (a new turn, or the target moved more than ε_c behind the tangent of a
    ///   running circle): a new circle from the current path point, turning the shorter way.
    ///
    /// The circle's exit is exact: at θ_exit its tangent equals γ_new and the path goes on
    /// along the straight from there, so (6.60) holds with zero error.
    pub fn retarget(&mut self, theta: f64, gamma_new: f64, params: &PathParams) {
        let here = self.update(theta);
        let gamma_new = wrap_angle(gamma_new);
        let diff = wrap_angle(gamma_new - here.gamma);
        if !params.circles() {
            self.leg = Leg::straight(here.p, gamma_new, theta);
            return;
        }
        if let Leg::Circle {
            dir,
            f_c,
            gamma_new: ref mut target,
            ref mut theta_exit,
            ..
        } = self.leg
        {
            // `update` settled any finished circle, so this one is still turning at θ.
            let remaining = dir * diff;
            if remaining > 0.0 {
                *target = gamma_new;
                *theta_exit = theta + remaining / f_c;
                return;
            }
        }
        self.leg = if diff.abs() <= params.eps_c {
            Leg::straight(here.p, gamma_new, theta)
        } else {
            Leg::enter_circle(
                &here,
                theta,
                gamma_new,
                params.r_c,
                params.circle_frequency(),
            )
        };
    }
}
