//! The reward (design spec §7.3), weights and defaults in [`RewardWeights`]: what the monitor
//! measured, weighed. Per agent step, the mean over its physics steps of
//! `+ progress·(v_b·e(γ_p))/U_d − cross_track·min(|y_pb|/cross_track_scale, 1)
//!  − formation·min(‖σ̃_f‖/formation_scale, 1) − proximity·Σ max(0, 1 − d/proximity_range)²
//!  − sweep_limit·[sweep limit violated] − tension·min(max(0, T_max/WLL − 1), 1)
//!  − colregs·[port turn in a give-way/head-on]`,
//! plus `− collision` on a collision and `+ goal` on reaching the last waypoint; 0 for the
//! agent step of a numerical failure. The sum Σ runs over every obstacle and vessel of the
//! hull-surface to obstacle-surface distance d \[m\].

use super::monitor::{Collision, EpisodeMetrics, Measured};
use crate::config::RewardWeights;

/// The reward terms of one physics step, in the order of the module formula; `u_d` is the
/// desired speed U_d [m/s].
#[inline]
pub(super) fn physics_step(w: &RewardWeights, u_d: f64, m: &Measured) -> f64 {
    let mut proximity = 0.0;
    for row in &m.surface[..m.num_obstacles] {
        for &d in &row[..m.num_vessels] {
            proximity += proximity_term(w, d);
        }
    }
    terms(w, u_d, m, m.cross_track, proximity, 1.0)
}

/// One hull's proximity term max(0, 1 − d/proximity_range)² for the surface distance `d`
/// [m] (0 beyond the range, 1 on contact).
#[inline]
pub(super) fn proximity_term(w: &RewardWeights, d: f64) -> f64 {
    (1.0 - d.max(0.0) / w.proximity_range).max(0.0).powi(2)
}

/// The terms of the module formula, written once for the single agent and each of the
/// two agents ([`super::agents`]): `cross` is the cross-track error [m] the agent answers
/// for (the barycenter's, or its own lane's), `proximity` the sum of the proximity terms
/// of its hulls, and `share` its share of the pair's formation, sweep and tension terms
/// (1 for the single agent, ½ for each of two). Progress and port turns are the
/// barycenter's, whole for every agent.
#[inline]
pub(super) fn terms(
    w: &RewardWeights,
    u_d: f64,
    m: &Measured,
    cross: f64,
    proximity: f64,
    share: f64,
) -> f64 {
    let mut reward = w.progress * m.along_velocity / u_d;
    reward -= w.cross_track * (cross.abs() / w.cross_track_scale).min(1.0);
    if let Some(form) = m.formation {
        reward -= share * w.formation * (form / w.formation_scale).min(1.0);
    }
    reward -= w.proximity * proximity;
    if m.sweep_violation {
        reward -= share * w.sweep_limit;
    }
    reward -= share * w.tension * m.tension_excess.min(1.0);
    if m.port_turn {
        reward -= w.colregs;
    }
    reward
}

/// The reward of an agent step whose physics steps averaged `mean`, once the episode
/// state after it is known: the collision penalty or the goal bonus on the step that ends
/// the episode, and 0 for a numerical failure.
#[inline]
pub(super) fn agent_step(
    w: &RewardWeights,
    mean: f64,
    metrics: &EpisodeMetrics,
    terminated: bool,
) -> f64 {
    if metrics.numerical {
        0.0
    } else if terminated {
        if metrics.collision != Collision::None {
            mean - w.collision
        } else {
            mean + w.goal
        }
    } else {
        mean
    }
}

/// When a reward term counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RewardWhen {
    /// Every physics step, averaged over the agent step.
    PhysicsStep,
    /// Once, on the agent step that ends the episode.
    Terminal,
    /// Not a term: a scale of one (saturates or bounds it).
    Scale,
}

impl RewardWhen {
    /// Snake-case name.
    pub const fn name(self) -> &'static str {
        match self {
            RewardWhen::PhysicsStep => "physics_step",
            RewardWhen::Terminal => "terminal",
            RewardWhen::Scale => "scale",
        }
    }
}

/// One field of [`RewardWeights`]: a weighted term of the module formula or a scale.
#[derive(Debug, Clone, Copy)]
pub struct RewardParam {
    /// The field's name in [`RewardWeights`] (and the `reward=dict(...)` key).
    pub name: &'static str,
    /// When it counts.
    pub when: RewardWhen,
    /// +1 for a bonus, −1 for a penalty, 0 for a scale.
    pub sign: f64,
    /// The term, weight left out (a scale: the term it belongs to).
    pub formula: &'static str,
    /// Unit of the value (`1` for a weight: every term is a pure number).
    pub unit: &'static str,
    /// What it measures.
    pub meaning: &'static str,
    /// Its value in a set of weights.
    pub value: fn(&RewardWeights) -> f64,
}

/// Declares [`REWARD_PARAMS`], one row per [`RewardWeights`] field, in field order.
macro_rules! reward_params {
    ($($name:ident: $when:ident, $sign:literal, $unit:literal, $formula:literal, $meaning:literal;)+) => {
        /// Every [`RewardWeights`] field with its term of the module formula, in field order
        /// (a test checks them against the struct's fields): what the binding's
        /// `reward_params()` and the documentation's reward tables show.
        pub const REWARD_PARAMS: [RewardParam; [$(stringify!($name)),+].len()] = [$(RewardParam {
            name: stringify!($name),
            when: RewardWhen::$when,
            sign: $sign,
            formula: $formula,
            unit: $unit,
            meaning: $meaning,
            value: |w| w.$name,
        }),+];
    };
}

reward_params! {
    progress: PhysicsStep, 1.0, "1", "(v_b·e(γ_p))/U_d",
        "barycenter progress along the path, 1 at the desired speed U_d";
    cross_track: PhysicsStep, -1.0, "1", "min(|y_pb|/cross_track_scale, 1)",
        "cross-track error of the barycenter (6.23), saturating";
    cross_track_scale: Scale, 0.0, "m", "cross_track",
        "cross-track error at which the cross-track penalty saturates";
    formation: PhysicsStep, -1.0, "1", "min(‖σ̃_f‖/formation_scale, 1)",
        "formation error (6.20), saturating; two vessels only";
    formation_scale: Scale, 0.0, "m", "formation",
        "formation error at which the formation penalty saturates";
    proximity: PhysicsStep, -1.0, "1", "Σ max(0, 1 − d/proximity_range)²",
        "closeness of every hull surface (and the sweep) to every obstacle surface, d the surface distance";
    proximity_range: Scale, 0.0, "m", "proximity",
        "surface distance inside which the proximity penalty acts";
    collision: Terminal, -1.0, "1", "[collision]",
        "on the step a collision ends the episode";
    sweep_limit: PhysicsStep, -1.0, "1", "[sweep limit violated]",
        "barycenter turning radius below sweep_limits.min_turn_radius, or inter-vessel distance outside its band";
    tension: PhysicsStep, -1.0, "1", "min(max(0, T_max/cable.working_load − 1), 1)",
        "the towed cable's largest tension over its working load limit, saturating at twice the limit";
    colregs: PhysicsStep, -1.0, "1", "[port turn in a give-way or head-on situation]",
        "the independent COLREGs classifier sees give-way or head-on and the course turns to port of the path course by more than colregs.port_turn_tolerance";
    goal: Terminal, 1.0, "1", "[last waypoint reached]",
        "on reaching the last waypoint without collision";
}
