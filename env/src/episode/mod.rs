//! `Episode`: the state of one scenario and its step loop (design spec §7).
//!
//! One agent step runs `decision_interval / dt` physics steps. In each, the action enters
//! at the configured [`ActionLevel`](crate::config::ActionLevel) (decoded and scaled in
//! [`action`]), the layers below it run (NSB (6.9)–(6.11) by the command chain
//! [`crate::guidance::nsb::formation_commands`], autopilot chapter 4,
//! jets (3.11)–(3.18)), the hulls integrate (3.10), the obstacles move (3.20), θ advances
//! (6.29); then [`monitor`] measures the new state (collisions, metrics, the COLREGs
//! evaluators), [`reward`] weighs the measurement, and the loop here decides the end.
//! `step` allocates nothing and cannot fail; a finished episode ignores further steps
//! until `reset`.
//!
//! The concerns, one module each:
//! - [`action`]: action sizes and scaling (design spec §7.1), both directions.
//! - [`observation`]: the observation (design spec §7.2) — its field table is declared once there
//!   (and rendered in `docs/observation.md`); every entry is its raw value divided by its
//!   field's scale and clipped to its field's range.
//! - [`reward`]: the reward terms (design spec §7.3), weights in
//!   [`RewardWeights`](crate::config::RewardWeights).
//! - [`monitor`]: collision detection, [`EpisodeMetrics`] (design spec §7.4), the evaluators.
//! - `targets`: the reactive obstacles' step (their views of the others, their helms).
//! - `soundness`: the bounds of a sound state ([`NUMERICAL_LIMITS`]) and their check.
//! - [`agents`]: the formation as two agents — the per-vessel observation (its own field
//!   tables) and the per-vessel reward terms, beside the single-agent ones.
//!
//! # Episode end
//! Terminated on a collision ([`Collision`]) or on reaching the last waypoint
//! (along-track abreast of it), or on a numerical failure ([`NUMERICAL_LIMITS`]).
//! Truncated when the scenario's `duration` has elapsed.

pub mod action;
pub mod agents;
pub mod monitor;
pub mod observation;
pub mod reward;
mod soundness;
mod sweep;
mod targets;
mod validate;

pub use crate::traffic::ObstacleSet;
pub use action::{action_dim, scale_centered, unscale_centered};
pub use monitor::{Collision, CollisionKind, EpisodeMetrics};
pub use observation::{
    observation_dim, observation_layout, ObsEntry, ObsField, ObsGroup, OBS_HEADER, OBS_PER_OBSTACLE,
};
pub use soundness::{NumericalLimits, NUMERICAL_LIMITS};

use rand::Rng;

use crate::config::EnvConfig;
use crate::evaluation::{EncounterEvaluator, Situation};
use crate::geometry::{self, angle_of, Vec2};
use crate::guidance::nsb::{formation_commands, SurgeHeading, VesselMotion};
use crate::guidance::path::{
    along_speed, los_course, path_errors, theta_dot, PathPoint, ReferencePath, WaypointRoute,
};
use crate::plant::cable::CableState;
use crate::plant::vessel::VesselState;
use crate::plant::Usv;
use crate::scenario::Scenario;
use crate::traffic::obstacle::ObstacleState;
use crate::traffic::TargetHelm;
use crate::EpisodeRng;
use action::Decoded;

pub use crate::limits::{MAX_EVALUATED, MAX_OBSTACLES, MAX_VESSELS};

/// The observation document (`docs/observation.md`): the single-agent field tables, then
/// the per-vessel tables of the multi-agent env.
pub fn observation_markdown() -> String {
    observation::single_agent_markdown() + &agents::agent_observation_markdown()
}

/// What one agent step returned.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    /// Reward of this agent step.
    pub reward: f64,
    /// The episode ended (collision, goal, or a numerical failure:
    /// [`EpisodeMetrics::numerical`]).
    pub terminated: bool,
    /// The episode ran out of time.
    pub truncated: bool,
}

/// The guidance quantities of the current state, shared by the observation, the metrics
/// and the reference policy.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GuidanceView {
    /// Path point at θ.
    pub point: PathPoint,
    /// Along/cross-track errors of the barycenter \[m\] (6.23).
    pub errors: Vec2,
    /// Nominal LOS course χ_LOS \[rad\] (6.33).
    pub chi_los: f64,
}

/// The state of one scenario.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Episode {
    num_vessels: usize,
    usvs: [Usv; MAX_VESSELS],
    /// The obstacles, with the ship handling and watch officer of each reactive one.
    obstacles: ObstacleSet,
    situations: [Situation; MAX_OBSTACLES],
    evaluators: [EncounterEvaluator; MAX_EVALUATED],
    /// Evaluator slot of each obstacle (`u8::MAX`: not evaluated).
    evaluator_of: [u8; MAX_OBSTACLES],
    route: WaypointRoute,
    route_length: f64,
    path: ReferencePath,
    theta: f64,
    u_d: f64,
    duration: f64,
    t: f64,
    /// Physics steps taken; the episode is truncated after `max_steps` of them (counted,
    /// not compared as accumulated floating-point time).
    steps: u64,
    max_steps: u64,
    rng: EpisodeRng,
    terminated: bool,
    truncated: bool,
    metrics: EpisodeMetrics,
    view: GuidanceView,
    /// NED velocity of each vessel [m/s], refreshed with the view (one sin_cos per vessel
    /// and step instead of one per use).
    velocities: [Vec2; MAX_VESSELS],
    /// Sine and cosine of each vessel's heading ψ in the current state: evaluated once
    /// after each hull step ([`Episode::refresh_headings`]) and read by the cable's tow
    /// points, the velocities and the next hull step.
    headings: [(f64, f64); MAX_VESSELS],
    prev_course: f64,
    formation_gamma: f64,
    /// The towed cable (in use with `sweep = "cable"` and two vessels).
    cable: CableState,
    /// The cable's generalised force on each hull [surge N, sway N, yaw N·m] of the last
    /// cable step: what the next hull step feels and its autopilot feeds forward.
    loads: [[f64; 3]; MAX_VESSELS],
    /// Whether this episode tows the cable.
    towing: bool,
}

impl Episode {
    /// A new episode of `scenario` under `cfg` (the config it was validated under), with
    /// its own RNG.
    pub fn new(cfg: &EnvConfig, scenario: &Scenario, rng: EpisodeRng) -> Self {
        let route = WaypointRoute::from_validated(scenario.waypoints().clone());
        let path = route.initial_path();
        let usv = Usv::trimmed(&cfg.usv, VesselState::default());
        let mut ep = Self {
            num_vessels: scenario.num_vessels(),
            usvs: [usv; MAX_VESSELS],
            obstacles: ObstacleSet::default(),
            situations: [Situation::None; MAX_OBSTACLES],
            evaluators: [EncounterEvaluator::IDLE; MAX_EVALUATED],
            evaluator_of: [u8::MAX; MAX_OBSTACLES],
            route,
            route_length: 0.0,
            path,
            theta: 0.0,
            u_d: scenario.desired_speed(),
            duration: scenario.duration(),
            t: 0.0,
            steps: 0,
            max_steps: 1,
            rng,
            terminated: false,
            truncated: false,
            metrics: EpisodeMetrics::default(),
            view: GuidanceView {
                point: path.point(0.0),
                errors: Vec2::zeros(),
                chi_los: 0.0,
            },
            velocities: [Vec2::zeros(); MAX_VESSELS],
            headings: [(0.0, 1.0); MAX_VESSELS],
            prev_course: 0.0,
            formation_gamma: 0.0,
            cable: CableState::default(),
            loads: [[0.0; 3]; MAX_VESSELS],
            towing: false,
        };
        let rng = ep.rng.clone();
        ep.reset(cfg, scenario, rng);
        ep
    }

    /// Starts `scenario` (validated under `cfg`) over with the RNG `rng` (from
    /// [`crate::episode_rng`]). Cannot fail: every check was made when the [`Scenario`]
    /// was built. Allocates nothing when the scenario's waypoints are shared, or owned
    /// and no more than the route's buffer holds.
    pub fn reset(&mut self, cfg: &EnvConfig, scenario: &Scenario, rng: EpisodeRng) {
        self.route.assign_validated(scenario.waypoints());
        self.route_length = scenario.route_length();
        self.path = self.route.initial_path();
        self.theta = 0.0;
        self.num_vessels = scenario.num_vessels();
        self.u_d = scenario.desired_speed();
        self.duration = scenario.duration();
        self.t = 0.0;
        self.steps = 0;
        self.max_steps = max_physics_steps(self.duration, cfg.dt);
        self.rng = rng;
        self.terminated = false;
        self.truncated = false;
        self.metrics = EpisodeMetrics::default();

        let psi = scenario.start_heading();
        for (usv, p) in self.usvs.iter_mut().zip(scenario.start_positions()) {
            let state = VesselState {
                x: p.x,
                y: p.y,
                psi,
                u: self.u_d,
                v: 0.0,
                r: 0.0,
            };
            *usv = Usv::trimmed(&cfg.usv, state);
        }
        self.refresh_headings();
        self.lay_cable(cfg);
        self.obstacles = *scenario.obstacles();
        for o in self.obstacles.states_mut() {
            // Desynchronise the manoeuvre clocks of random obstacles, reproducibly.
            o.next_maneuver = self.rng.random::<f64>() * cfg.obstacle.maneuver_period;
        }
        self.situations = [Situation::None; MAX_OBSTACLES];
        self.evaluators = [EncounterEvaluator::IDLE; MAX_EVALUATED];
        self.evaluator_of = [u8::MAX; MAX_OBSTACLES];
        self.formation_gamma = scenario.first_leg_angle();
        self.refresh_view(cfg);
        self.prev_course = self.barycenter_course();
        let measured = self.monitor(cfg, 0.0);
        self.check_end(measured.finished);
    }

    /// One agent step: `cfg.substeps()` physics steps with `action` (length
    /// [`action_dim`]; missing components count as 0, extra ones are ignored). Returns the
    /// reward and the end flags. A finished episode returns a zero outcome with its flags.
    pub fn step(&mut self, cfg: &EnvConfig, action: &[f32]) -> StepOutcome {
        self.step_observed(cfg, action, |_| {})
    }

    /// [`Episode::step`], calling `each(&self)` after every physics step (trajectory
    /// recording for the CLI and figures; `step` passes a no-op, which compiles away).
    pub fn step_observed(
        &mut self,
        cfg: &EnvConfig,
        action: &[f32],
        each: impl FnMut(&Episode),
    ) -> StepOutcome {
        self.step_measured(cfg, action, each, |_, _| {})
    }

    /// The step loop of [`Episode::step_observed`], calling `measured(&self, m)` after
    /// every physics step whose state is sound with what the monitor measured (the
    /// per-vessel rewards of [`agents`]), before `each`. Not called for a finished episode.
    fn step_measured(
        &mut self,
        cfg: &EnvConfig,
        action: &[f32],
        mut each: impl FnMut(&Episode),
        mut measured: impl FnMut(&Episode, &monitor::Measured),
    ) -> StepOutcome {
        if self.is_done() {
            return StepOutcome {
                reward: 0.0,
                terminated: self.terminated,
                truncated: self.truncated,
            };
        }
        let decoded = Decoded::new(cfg.action_level, action);
        let n = cfg.substeps();
        let mut reward = 0.0;
        for _ in 0..n {
            reward += self.physics_step(cfg, &decoded, &mut measured) / n as f64;
            each(self);
            if self.terminated {
                break;
            }
        }
        let reward = reward::agent_step(&cfg.reward, reward, &self.metrics, self.terminated);
        if !self.terminated && self.steps >= self.max_steps {
            self.truncated = true;
        }
        self.metrics.episode_return += reward;
        self.metrics.agent_steps += 1;
        StepOutcome {
            reward,
            terminated: self.terminated,
            truncated: self.truncated,
        }
    }

    /// One physics step; returns the per-step reward terms (before averaging), after
    /// passing what the monitor measured to `measured` (not called on a numerical
    /// failure, whose reward is 0).
    fn physics_step(
        &mut self,
        cfg: &EnvConfig,
        action: &Decoded,
        measured: &mut impl FnMut(&Episode, &monitor::Measured),
    ) -> f64 {
        let dt = cfg.dt;
        let p_b = self.barycenter();
        let pp = self
            .route
            .update(&mut self.path, self.theta, &p_b, &cfg.path);
        // The view of the last step already holds the errors and LOS course at this θ and
        // state; only a waypoint switch or a re-aimed turn moves the path point.
        let (err, chi_los) = if pp == self.view.point {
            (self.view.errors, self.view.chi_los)
        } else {
            let err = path_errors(&pp, &p_b);
            (err, los_course(&pp, &err, cfg.mu))
        };
        let cmds = self.commands(cfg, action, &pp, chi_los);
        // θ law (6.29) with the velocities of this step's start, as the errors.
        let mut along = 0.0;
        for vel in &self.velocities[..self.num_vessels] {
            along += along_speed(vel, pp.gamma);
        }
        along /= self.num_vessels as f64;
        if self.obstacles.num_reactive() > 0 {
            self.step_targets(cfg, &p_b, dt);
        }
        let hulls = self.usvs.iter_mut().zip(&cmds).zip(&self.headings);
        if self.towing {
            for (((usv, cmd), &sc), load) in hulls.zip(&self.loads) {
                usv.step_at(&cfg.usv, cmd, Some(load), dt, sc);
            }
            self.refresh_headings();
            self.step_cable(cfg, dt);
        } else {
            for ((usv, cmd), &sc) in hulls.take(self.num_vessels) {
                usv.step_at(&cfg.usv, cmd, None, dt, sc);
            }
            self.refresh_headings();
        }
        for o in self.obstacles.states_mut() {
            o.step(&cfg.obstacle, &mut self.rng, dt);
        }
        self.theta += dt * theta_dot(along, err.x, cfg.k_theta);
        self.steps += 1;
        // Elapsed time stays the accumulated sum (policies and the thesis reproduction
        // read it); only the truncation counts steps.
        self.t += dt;
        if !self.state_is_sound() || !self.cable_is_sound(cfg) {
            // A diverging integration: end here, before non-finite numbers reach the
            // view, the metrics and the reward.
            self.metrics.numerical = true;
            self.metrics.time = self.t;
            self.terminated = true;
            return 0.0;
        }
        self.refresh_view(cfg);
        let m = self.monitor(cfg, dt);
        self.check_end(m.finished);
        measured(self, &m);
        reward::physics_step(&cfg.reward, self.u_d, &m)
    }

    /// Terminates on a collision or on reaching the last waypoint (then the goal's
    /// metrics: time to goal, full progress).
    fn check_end(&mut self, finished: bool) {
        let m = &mut self.metrics;
        if m.collision != Collision::None {
            self.terminated = true;
        } else if finished {
            self.terminated = true;
            m.time_to_goal = Some(self.t);
            m.progress = 1.0;
        }
    }

    /// Evaluates the sine and cosine of each vessel's heading (after a hull step or reset).
    fn refresh_headings(&mut self) {
        for (sc, usv) in self.headings.iter_mut().zip(&self.usvs) {
            *sc = crate::math::sin_cos(usv.state.psi);
        }
    }

    /// The velocities, path point, errors and LOS course of the current state.
    fn refresh_view(&mut self, cfg: &EnvConfig) {
        for ((v, usv), &sc) in self
            .velocities
            .iter_mut()
            .zip(&self.usvs)
            .zip(&self.headings)
        {
            *v = usv.state.velocity_ned_at(sc);
        }
        let p_b = self.barycenter();
        let point = self.path.point(self.theta);
        let errors = path_errors(&point, &p_b);
        self.view = GuidanceView {
            point,
            errors,
            chi_los: los_course(&point, &errors, cfg.mu),
        };
    }

    // ---- read access for the reference policy, the metrics and the bindings ----

    /// Number of vessels (1 or 2).
    pub fn num_vessels(&self) -> usize {
        self.num_vessels
    }
    /// The vessels (only the first `num_vessels()` are in use).
    pub fn usvs(&self) -> &[Usv] {
        &self.usvs[..self.num_vessels]
    }
    /// The obstacles of the scenario.
    pub fn obstacles(&self) -> &[ObstacleState] {
        self.obstacles.states()
    }
    /// The obstacles with the helms of the reactive ones.
    pub fn obstacle_set(&self) -> &ObstacleSet {
        &self.obstacles
    }
    /// The helm (ship handling and COLREGs logic) of obstacle `i` if it is a reactive
    /// target (behaviour `colregs`).
    pub fn target_helm(&self, i: usize) -> Option<&TargetHelm> {
        self.obstacles.helm(i)
    }
    /// Barycenter position p_b \[m\] (6.24); the vessel itself for one vessel.
    pub fn barycenter(&self) -> Vec2 {
        let mut p = Vec2::zeros();
        for usv in self.usvs() {
            p += usv.state.position();
        }
        p / self.num_vessels as f64
    }
    /// Barycenter velocity [m/s] (6.25).
    pub fn barycenter_velocity(&self) -> Vec2 {
        let mut v = Vec2::zeros();
        for vel in &self.velocities[..self.num_vessels] {
            v += vel;
        }
        v / self.num_vessels as f64
    }
    /// Course of the barycenter velocity \[rad\].
    pub fn barycenter_course(&self) -> f64 {
        angle_of(&self.barycenter_velocity())
    }
    /// System radius R_sys \[m\] (design spec §6): [`geometry::system_radius`] of the two vessels,
    /// the vessel radius for one.
    pub fn system_radius(&self, cfg: &EnvConfig) -> f64 {
        if self.num_vessels == 2 {
            geometry::system_radius(
                &self.usvs[0].state.position(),
                &self.usvs[1].state.position(),
                cfg.vessel_radius,
            )
        } else {
            cfg.vessel_radius
        }
    }
    /// NED velocity over ground of each vessel [m/s] (of the current state).
    pub fn velocities(&self) -> &[Vec2] {
        &self.velocities[..self.num_vessels]
    }
    /// The command chain for the current state
    /// ([`crate::guidance::nsb::formation_commands`]): the autopilot
    /// references of each vessel for the desired barycenter velocity `v_bd` [m/s] with the
    /// formation held in the frame of angle `gamma_f` \[rad\]. The episode runs it for a
    /// guidance-level action; the reference policy for its vessel- and actuator-level
    /// actions. Allocates nothing.
    pub fn formation_commands(
        &self,
        cfg: &EnvConfig,
        gamma_f: f64,
        v_bd: &Vec2,
    ) -> [SurgeHeading; MAX_VESSELS] {
        let motion = |i: usize| VesselMotion {
            position: self.usvs[i].state.position(),
            velocity: self.velocities[i],
            sway: self.usvs[i].state.v,
        };
        let vessels = [motion(0), motion(1)];
        formation_commands(&cfg.nsb, &vessels[..self.num_vessels], gamma_f, v_bd)
    }
    /// Path parameter θ.
    pub fn theta(&self) -> f64 {
        self.theta
    }
    /// The episode's nominal reference path (the waypoint route's).
    pub fn path(&self) -> &ReferencePath {
        &self.path
    }
    /// The waypoint route.
    pub fn route(&self) -> &WaypointRoute {
        &self.route
    }
    /// Path point, errors and nominal LOS course of the current state.
    pub fn guidance_view(&self) -> &GuidanceView {
        &self.view
    }
    /// Angle of the frame the formation is held in \[rad\]: the path angle γ_p, turned by
    /// the agent's course offset at the guidance level.
    pub fn formation_angle(&self) -> f64 {
        self.formation_gamma
    }
    /// Desired along-path speed U_d [m/s].
    pub fn desired_speed(&self) -> f64 {
        self.u_d
    }
    /// Elapsed time \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Scenario duration \[s\].
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Terminated (collision, goal, or a numerical failure).
    pub fn terminated(&self) -> bool {
        self.terminated
    }
    /// Truncated (time).
    pub fn truncated(&self) -> bool {
        self.truncated
    }
    /// Terminated or truncated.
    pub fn is_done(&self) -> bool {
        self.terminated || self.truncated
    }
    /// Heap bytes owned by the episode alone (the route's waypoints when owned; a shared
    /// list is counted by the scenario that holds it).
    pub fn heap_bytes(&self) -> usize {
        self.route.heap_bytes()
    }
}

/// Physics steps of an episode of `duration` [s] at `dt` [s]: ⌈duration/dt⌉, with a
/// relative tolerance of 1e-9 so that a duration that is a whole multiple of `dt` up to
/// rounding (3000 s at 0.1 s) gives exactly that many steps.
fn max_physics_steps(duration: f64, dt: f64) -> u64 {
    ((duration / dt) * (1.0 - 1e-9)).ceil().max(1.0) as u64
}
