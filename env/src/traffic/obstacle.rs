//! Moving circular obstacles, thesis (3.20)–(3.23) (design spec §2.3).
//!
//! An obstacle is a circle of radius R_o whose centre moves with speed u_o along heading
//! ψ_o; heading rate r_o and acceleration a_o are bounded (Assumption 3.4) and the speed
//! stays in [0, u_o,max] (Assumption 3.5). The heading is not observable: observers use the
//! course of [`ObstacleState::velocity`] (Assumption 5.1), which here equals the heading
//! since obstacles do not crab.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, Result};
use crate::geometry::{unit, wrap_angle, Vec2};
use crate::traffic::target_ship::TargetShipState;

crate::named_enum! {
    ("behaviour", "obstacle behaviour", serde);
    /// How an obstacle moves. Names and parsing: [`vocabulary`](crate::vocabulary).
    #[derive(Default)]
    pub enum Behaviour {
        /// Does not move (land, buoys): u_o = 0.
        #[default]
        Static,
        /// Keeps course and speed, ignoring everyone (the thesis' simulations): r_o = a_o = 0.
        ConstantVelocity,
        /// Piecewise-constant random heading rate and acceleration, redrawn every
        /// `maneuver_period` seconds, uniformly in the bounds of Assumption 3.4.
        RandomManeuver,
        /// A reactive target ship ([`crate::traffic`]): Nomoto heading dynamics steered by its
        /// own rule-based COLREGs logic towards the own ship(s) and the other obstacles. The
        /// episode steps it (not [`ObstacleState::step`]); its bounds are the ship's
        /// (`traffic.small_craft`, `traffic.coaster`), not [`ObstacleParams`].
        Colregs,
    }
}

/// Bounds of the obstacle motion, Assumptions 3.4–3.5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObstacleParams {
    /// Heading-rate bound r_o,max [rad/s] (3.21); 0.02 rad/s ≈ 1.1°/s, a gentle turn.
    pub r_max: f64,
    /// Acceleration bound a_o,max [m/s²] (3.22).
    pub a_max: f64,
    /// Speed bound u_o,max [m/s] (3.23); below the USV speed, as the CAA guarantee needs.
    pub u_max: f64,
    /// Period between redraws of r_o and a_o for `random_maneuver` \[s\].
    pub maneuver_period: f64,
}

impl Default for ObstacleParams {
    fn default() -> Self {
        Self {
            r_max: 0.02,
            a_max: 0.05,
            u_max: 4.0,
            maneuver_period: 20.0,
        }
    }
}

impl ObstacleParams {
    /// Validates the bounds (all finite and non-negative, period positive).
    pub fn validate(&self) -> Result<()> {
        check_range("obstacle.r_max", self.r_max, 0.0, 1.0)?;
        check_range("obstacle.a_max", self.a_max, 0.0, 10.0)?;
        check_range("obstacle.u_max", self.u_max, 0.0, 50.0)?;
        check_positive("obstacle.maneuver_period", self.maneuver_period, 1e6)
    }
}

/// State of one obstacle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObstacleState {
    /// Centre, north \[m\].
    pub x: f64,
    /// Centre, east \[m\].
    pub y: f64,
    /// Heading ψ_o \[rad\] (not observable).
    pub psi: f64,
    /// Forward speed u_o [m/s].
    pub u: f64,
    /// Heading rate r_o [rad/s], currently applied.
    pub r: f64,
    /// Acceleration a_o [m/s²], currently applied.
    pub a: f64,
    /// Radius R_o \[m\].
    pub radius: f64,
    /// How it moves.
    pub behaviour: Behaviour,
    /// Time until the next manoeuvre redraw \[s\] (`random_maneuver` only).
    pub next_maneuver: f64,
    /// Unit vector of the heading, kept with ψ_o so that moving and observing the obstacle
    /// costs no trigonometry while it does not turn.
    heading_unit: Vec2,
}

impl ObstacleState {
    /// A new obstacle at `position` \[m\] with course `course` \[rad\], speed `speed` [m/s],
    /// radius `radius` \[m\]. A static obstacle has speed 0 whatever is given.
    pub fn new(position: Vec2, course: f64, speed: f64, radius: f64, behaviour: Behaviour) -> Self {
        Self {
            x: position.x,
            y: position.y,
            psi: wrap_angle(course),
            u: if behaviour == Behaviour::Static {
                0.0
            } else {
                speed
            },
            r: 0.0,
            a: 0.0,
            radius,
            behaviour,
            next_maneuver: 0.0,
            heading_unit: unit(wrap_angle(course)),
        }
    }

    /// Centre position \[m\].
    #[inline]
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Velocity over ground [m/s] in NED, (3.20a)–(3.20b).
    #[inline]
    pub fn velocity(&self) -> Vec2 {
        self.heading_unit * self.u
    }

    /// One physics step of (3.20) by forward Euler, `dt` \[s\]. `random_maneuver` redraws
    /// r_o, a_o from `rng` every `maneuver_period`; the speed is held in [0, u_o,max].
    #[inline]
    pub fn step<R: Rng>(&mut self, params: &ObstacleParams, rng: &mut R, dt: f64) {
        match self.behaviour {
            // A reactive target is stepped by the episode through its ship model.
            Behaviour::Static | Behaviour::Colregs => return,
            Behaviour::ConstantVelocity => {}
            Behaviour::RandomManeuver => {
                self.next_maneuver -= dt;
                if self.next_maneuver <= 0.0 {
                    self.next_maneuver += params.maneuver_period;
                    self.r = params.r_max * (2.0 * rng.random::<f64>() - 1.0);
                    self.a = params.a_max * (2.0 * rng.random::<f64>() - 1.0);
                }
            }
        }
        self.x += dt * self.u * self.heading_unit.x;
        self.y += dt * self.u * self.heading_unit.y;
        if self.r != 0.0 {
            self.psi = wrap_angle(self.psi + dt * self.r);
            self.heading_unit = unit(self.psi);
        }
        if self.a != 0.0 {
            // Only a manoeuvring obstacle changes speed; a scenario's constant speed is kept.
            self.u = (self.u + dt * self.a).clamp(0.0, params.u_max);
        }
    }

    /// The obstacle as a target ship (position, heading, turn rate, speed, radius), for
    /// the reactive traffic model to step; a copy, no trigonometry.
    #[inline]
    pub fn ship(&self) -> TargetShipState {
        TargetShipState::from_parts(
            Vec2::new(self.x, self.y),
            self.psi,
            self.heading_unit,
            self.r,
            self.u,
            self.radius,
        )
    }

    /// Takes over the motion of the target ship `ship` after its step: position, heading
    /// (and its unit vector), turn rate r_o [rad/s], speed u_o [m/s]; the acceleration a_o
    /// [m/s²] is the speed change over the step `dt` \[s\].
    #[inline]
    pub fn follow_ship(&mut self, ship: &TargetShipState, dt: f64) {
        self.a = (ship.u - self.u) / dt;
        self.x = ship.x;
        self.y = ship.y;
        self.psi = ship.psi;
        self.heading_unit = ship.heading_unit();
        self.r = ship.r;
        self.u = ship.u;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn rng() -> rand_chacha::ChaCha8Rng {
        rand_chacha::ChaCha8Rng::seed_from_u64(7)
    }

    #[test]
    fn constant_velocity_moves_on_a_straight_line() {
        let mut o = ObstacleState::new(
            Vec2::new(0.0, 0.0),
            0.5,
            3.0,
            5.0,
            Behaviour::ConstantVelocity,
        );
        let p = ObstacleParams::default();
        let mut r = rng();
        for _ in 0..1000 {
            o.step(&p, &mut r, 0.1);
        }
        let expected = unit(0.5) * 300.0;
        assert!((o.position() - expected).norm() < 1e-9);
    }

    #[test]
    fn static_never_moves_and_random_maneuver_stays_in_bounds() {
        let p = ObstacleParams::default();
        let mut r = rng();
        let mut s = ObstacleState::new(Vec2::new(1.0, 2.0), 0.0, 3.0, 5.0, Behaviour::Static);
        s.step(&p, &mut r, 0.1);
        assert_eq!(s.position(), Vec2::new(1.0, 2.0));
        assert_eq!(s.velocity(), Vec2::zeros());
        let mut o = ObstacleState::new(Vec2::zeros(), 0.0, 3.0, 5.0, Behaviour::RandomManeuver);
        let mut psi_prev = o.psi;
        let mut turned = false;
        for _ in 0..100_000 {
            o.step(&p, &mut r, 0.1);
            assert!(o.u >= 0.0 && o.u <= p.u_max);
            assert!(o.r.abs() <= p.r_max && o.a.abs() <= p.a_max);
            let d = wrap_angle(o.psi - psi_prev).abs();
            assert!(d <= p.r_max * 0.1 + 1e-12);
            turned |= d > 0.0;
            psi_prev = o.psi;
        }
        assert!(turned && o.position().iter().all(|v| v.is_finite()));
    }
}
