//! The reactive obstacles' physics step: each target ship's view of the own ship(s) and
//! of the other obstacles, and its helm ([`crate::traffic`]).

use super::{Episode, MAX_OBSTACLES};
use crate::config::EnvConfig;
use crate::geometry::Vec2;
use crate::traffic::obstacle::{Behaviour, ObstacleState};
use crate::traffic::VesselView;

impl Episode {
    /// One physics step of `dt` \[s\] of the reactive obstacles, all from the state at the
    /// step's start. A target that decides in this step (every `traffic.decision_interval`)
    /// sees the own ship(s) as one vessel — the barycenter `p_b` \[m\] with the barycenter
    /// velocity and the system radius R_sys ([`Episode::system_radius`]) — and every other
    /// obstacle, in index order (its own slot taken by the last one); between decisions a
    /// target only follows its held command, so the views are built only in a step where
    /// some target decides. They live on the stack: no allocation, no random number.
    pub(super) fn step_targets(&mut self, cfg: &EnvConfig, p_b: &Vec2, dt: f64) {
        let n = self.obstacles.len();
        let reactive = |o: &ObstacleState| o.behaviour == Behaviour::Colregs;
        let due = (0..n).any(|j| {
            self.obstacles
                .helm(j)
                .is_some_and(|h| h.controller.decision_due())
        });
        let own_velocity = if due {
            self.barycenter_velocity()
        } else {
            Vec2::zeros()
        };
        let own_radius = if due { self.system_radius(cfg) } else { 0.0 };
        let (obstacles, helms) = self.obstacles.split_mut();
        let mut views = [VesselView {
            position: *p_b,
            velocity: Vec2::zeros(),
            radius: 0.0,
        }; MAX_OBSTACLES + 1];
        if due {
            views[0].velocity = own_velocity;
            views[0].radius = own_radius;
            for (v, o) in views[1..].iter_mut().zip(obstacles.iter()) {
                *v = VesselView {
                    position: o.position(),
                    velocity: o.velocity(),
                    radius: o.radius,
                };
            }
        }
        for j in 0..n {
            if !reactive(&obstacles[j]) {
                continue;
            }
            // Obstacle j's view out, the last one in its place: its others are views[..n]
            // (read only when it decides).
            views.swap(j + 1, n);
            let mut ship = obstacles[j].ship();
            helms[j].step(&mut ship, &cfg.traffic, &views[..n], dt);
            obstacles[j].follow_ship(&ship, dt);
            views.swap(j + 1, n);
        }
    }
}
