//! [`Episode::validate`]: whether a decoded episode (a saved state's,
//! `colav_vec_env::state`) is a state the step loop can run from under a config — what a
//! checksum cannot prove of bytes another program wrote. Every index the step reads
//! through is in range, every count within the config's limits, the finite values the
//! step relies on finite, and the counters consistent; a state that passes steps without
//! a panic.

use super::{max_physics_steps, Collision, Episode, MAX_EVALUATED, MAX_OBSTACLES};
use crate::config::{EnvConfig, SweepModel};
use crate::evaluation::Situation;
use crate::limits::check_num_vessels;

/// `Err("{what} is {v}, expected a finite number")` unless every value is finite.
fn finite(what: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{what} is {v}, expected a finite number")),
        None => Ok(()),
    }
}

impl Episode {
    /// Checks this episode against `cfg`, the config of the batch it is restored into.
    /// The error names the field and what was expected: `num_vessels` (1 or 2, the
    /// config's), the obstacles ([`ObstacleSet::validate`](crate::traffic::ObstacleSet::validate)),
    /// the evaluator slot table (each evaluated obstacle in range, slots below
    /// [`MAX_EVALUATED`] handed out in order, each to one obstacle), the collision's
    /// vessel and obstacle indices, the route
    /// ([`WaypointRoute::validate`](crate::guidance::path::WaypointRoute::validate)) and
    /// the reference path, the cable (towed exactly when the config and the vessel count
    /// say so, its nodes sound), the time and step counters (`max_steps` the one of the
    /// duration and `dt`, `steps` at most that many), and the vessel and obstacle states
    /// within the numerical limits.
    pub fn validate(&self, cfg: &EnvConfig) -> Result<(), String> {
        check_num_vessels(self.num_vessels).map_err(|e| e.to_string())?;
        if self.num_vessels != cfg.num_vessels {
            return Err(format!(
                "num_vessels is {}, expected {} (the config's)",
                self.num_vessels, cfg.num_vessels
            ));
        }
        self.obstacles
            .validate()
            .map_err(|e| format!("obstacles: {e}"))?;
        let m = self.obstacles.len();
        self.validate_evaluators(m)?;
        match self.metrics.collision {
            Collision::Hull { vessel, obstacle }
                if usize::from(vessel) >= self.num_vessels || usize::from(obstacle) >= m =>
            {
                return Err(format!(
                    "the collision names vessel {vessel} and obstacle {obstacle}, expected \
                     indices below {} and {m}",
                    self.num_vessels
                ))
            }
            Collision::Sweep { obstacle } if usize::from(obstacle) >= m => {
                return Err(format!(
                    "the collision names obstacle {obstacle}, expected an index below {m}"
                ))
            }
            Collision::InterVessel if self.num_vessels < 2 => {
                return Err("an inter-vessel collision with one vessel".into())
            }
            _ => {}
        }
        self.route.validate().map_err(|e| format!("route: {e}"))?;
        self.path
            .validate()
            .map_err(|e| format!("reference path: {e}"))?;
        finite(
            "theta, route_length, u_d, duration, t, the course or the formation angle",
            &[
                self.theta,
                self.route_length,
                self.u_d,
                self.duration,
                self.t,
                self.prev_course,
                self.formation_gamma,
            ],
        )?;
        if !(self.route_length > 0.0 && self.duration > 0.0 && self.t >= 0.0) {
            return Err(format!(
                "route_length {} m, duration {} s and time {} s, expected a positive length \
                 and duration and a time of at least 0",
                self.route_length, self.duration, self.t
            ));
        }
        let max_steps = max_physics_steps(self.duration, cfg.dt);
        if self.max_steps != max_steps || self.steps > max_steps {
            return Err(format!(
                "{} of {} physics steps taken, expected at most {max_steps} (duration {} s \
                 at dt {} s)",
                self.steps, self.max_steps, self.duration, cfg.dt
            ));
        }
        // The time is the sum of the steps' dt (rounding aside); every agent step takes at
        // least one physics step.
        let elapsed = self.steps as f64 * cfg.dt;
        if (self.t - elapsed).abs() > 1e-6 * (1.0 + elapsed)
            || self.metrics.agent_steps > self.steps
        {
            return Err(format!(
                "time and steps disagree: {} s after {} physics steps of {} s and {} agent \
                 steps (expected the time of the steps, and at most one agent step per \
                 physics step)",
                self.t, self.steps, cfg.dt, self.metrics.agent_steps
            ));
        }
        let towing = cfg.sweep == SweepModel::Cable && self.num_vessels == 2;
        if self.towing != towing {
            return Err(format!(
                "towing is {}, expected {towing} (sweep {:?} with {} vessels)",
                self.towing, cfg.sweep, self.num_vessels
            ));
        }
        if towing {
            self.cable
                .validate(&cfg.cable)
                .map_err(|e| format!("cable: {e}"))?;
        }
        let view = &self.view;
        finite(
            "the guidance view",
            &[
                view.point.p.x,
                view.point.p.y,
                view.point.gamma,
                view.point.kappa,
                view.errors.x,
                view.errors.y,
                view.chi_los,
            ],
        )?;
        let velocities: Vec<f64> = self.velocities.iter().flat_map(|v| [v.x, v.y]).collect();
        finite("a vessel velocity", &velocities)?;
        // The heading sines and cosines are a cache of the hulls' headings: exactly them.
        for (i, (sc, usv)) in self.headings.iter().zip(&self.usvs).enumerate() {
            if *sc != crate::math::sin_cos(usv.state.psi) {
                return Err(format!(
                    "vessel {i}: the saved sine and cosine of the heading are not those of \
                     its heading ψ = {} rad",
                    usv.state.psi
                ));
            }
        }
        let loads: Vec<f64> = self.loads.iter().flatten().copied().collect();
        finite("a cable load", &loads)?;
        if !self.state_is_sound() {
            return Err(
                "a vessel or obstacle state is not finite or beyond the numerical limits \
                 (NUMERICAL_LIMITS)"
                    .into(),
            );
        }
        Ok(())
    }

    /// The evaluator slot table of `m` obstacles: slots `0..k` handed out in order, one
    /// per obstacle, each to an obstacle with a situation; none beyond the obstacles.
    fn validate_evaluators(&self, m: usize) -> Result<(), String> {
        let mut taken = [false; MAX_EVALUATED];
        for (j, &k) in self.evaluator_of.iter().enumerate() {
            if k == u8::MAX {
                continue;
            }
            let slot = usize::from(k);
            if j >= m || slot >= MAX_EVALUATED || taken[slot] {
                return Err(format!(
                    "evaluator_of[{j}] is {k}, expected u8::MAX or a slot below \
                     {MAX_EVALUATED} not used by another obstacle, for an obstacle index \
                     below {m} (of at most {MAX_OBSTACLES})"
                ));
            }
            if self.situations[j] == Situation::None {
                return Err(format!(
                    "obstacle {j} has evaluator slot {k} but no situation"
                ));
            }
            taken[slot] = true;
        }
        let used = taken.iter().filter(|&&t| t).count();
        if taken[..used].iter().any(|&t| !t) {
            return Err(format!(
                "the evaluator slots in use are not 0..{used} (they are handed out in order)"
            ));
        }
        Ok(())
    }
}
