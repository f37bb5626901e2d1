//! The formation as two agents, batched: [`MultiAgentVecEnv`] steps N formations × 2
//! agents (Odin, Frigg; [`colav_env::episode::agents`]) in one call — the [`Batch`] of the
//! [`MultiAgent`] view: the same slots, rayon pool, reset and autoreset logic as
//! [`VecEnv`](crate::VecEnv), for MAPPO-style training.
//!
//! # Shapes (row-major buffers)
//! - actions in: `N × 2 × 2` (formation, agent, component): agent i's vessel- or
//!   actuator-level `[surge, heading]` / `[throttle, nozzle]`, which is the joint
//!   vessel-level action of the single-agent env row by row;
//! - [`observations`](MultiAgentVecEnv::observations): `N × 2 × D`, D =
//!   [`agent_observation_dim`];
//! - [`rewards`](MultiAgentVecEnv::rewards), [`terminated`](MultiAgentVecEnv::terminated),
//!   [`truncated`](MultiAgentVecEnv::truncated): `N × 2` (the two flags of a formation are
//!   equal: it ends as one);
//! - [`has_final`](MultiAgentVecEnv::has_final) `N`, [`stats`](MultiAgentVecEnv::stats)
//!   `N × STATS_LEN` (the formation's statistics row, as the single-agent env writes it),
//!   [`final_returns`](MultiAgentVecEnv::final_returns) `N × 2` (each agent's episode
//!   return), [`final_observations`](MultiAgentVecEnv::final_observations) `N × 2 × D`;
//! - [`reference_actions`](MultiAgentVecEnv::reference_actions): `N × 2 × 2`, the
//!   reference policy's per-agent actions; [`states`](MultiAgentVecEnv::states): `N ×
//!   observation_dim`, the single-agent observation of each formation (a centralised
//!   critic's global state).
//!
//! # Contract
//! The [`VecEnv`](crate::VecEnv) contract, unchanged: formation i seeded `s` runs the episodes of env i of
//! a `VecEnv` seeded `s` (seed `s + i`, `episode_rng(s + i, 0, k)`), bit-identical for any
//! thread count and chunking, and equal to a single [`Episode`] driven by
//! [`Episode::step_agents`] with the same seed; the episode advances exactly as the
//! single-agent env's with the same joint action (same state, statistics row and team
//! return). No allocation per step; a bad action batch is an error naming the formation,
//! the agent and the component, and nothing is stepped. Autoreset as [`VecEnv`](crate::VecEnv)'s.

use colav_env::config::EnvConfig;
use colav_env::episode::agents::{
    agent_observation_dim, check_agent_config, AGENTS, AGENT_ACTION_DIM,
};
use colav_env::episode::{observation_dim, Episode, StepOutcome, MAX_VESSELS};

use crate::batch::{sealed, Batch, View};
use crate::error::{Result, VecEnvError};

/// Agents per formation.
pub const NUM_AGENTS: usize = MAX_VESSELS;

/// The per-agent view: each vessel of the formation an agent
/// ([`Episode::observe_agents`], [`Episode::step_agents`]), keeping each agent's return
/// and a buffer for the formations' global states.
#[derive(Debug, Clone, Copy)]
pub struct MultiAgent;

impl sealed::Sealed for MultiAgent {}

impl View for MultiAgent {
    const AGENTS: usize = NUM_AGENTS;
    const RETURNS: bool = true;
    const STATES: bool = true;
    type Rewards = [f64; NUM_AGENTS];

    fn obs_dim(cfg: &EnvConfig) -> usize {
        agent_observation_dim(cfg)
    }

    fn act_dim(_: &EnvConfig) -> usize {
        NUM_AGENTS * AGENT_ACTION_DIM
    }

    fn observe(episode: &Episode, cfg: &EnvConfig, out: &mut [f32]) {
        episode.observe_agents(cfg, out);
    }

    fn step(
        episode: &mut Episode,
        cfg: &EnvConfig,
        action: &[f32],
        rewards: &mut [f64; NUM_AGENTS],
    ) -> StepOutcome {
        episode.step_agents(cfg, action, rewards)
    }

    fn check_config(cfg: &EnvConfig) -> Result<()> {
        Ok(check_agent_config(cfg)?)
    }

    fn action_not_finite(env: usize, component: usize, value: f32) -> VecEnvError {
        VecEnvError::AgentActionNotFinite {
            env,
            agent: AGENTS[component / AGENT_ACTION_DIM],
            component: component % AGENT_ACTION_DIM,
            value,
        }
    }
}

/// N formations of two agents stepped in parallel into contiguous buffers: the [`Batch`]
/// methods with G = 2 and D = [`MultiAgentVecEnv::agent_observation_dim`] (shapes in the
/// module doc).
pub type MultiAgentVecEnv = Batch<MultiAgent>;

impl MultiAgentVecEnv {
    /// The single-agent observation of every formation's current state, `num_envs ×
    /// state_dim` (the global state of a centralised critic; computed on call).
    pub fn states(&mut self) -> &[f32] {
        let (envs, states) = (&self.envs, &mut self.buf.states);
        let d = observation_dim(&envs.shared.cfg);
        for (slot, o) in envs.slots.iter().zip(states.chunks_mut(d)) {
            slot.episode.observe(&envs.shared.cfg, o);
        }
        states
    }

    /// Observation entries per agent, D.
    pub fn agent_observation_dim(&self) -> usize {
        MultiAgent::obs_dim(self.config())
    }
    /// Entries of a formation's state ([`MultiAgentVecEnv::states`]): the single-agent
    /// observation's.
    pub fn state_dim(&self) -> usize {
        observation_dim(self.config())
    }
    /// Each agent's episode return, `num_envs × 2`, valid where `has_final`.
    pub fn final_returns(&self) -> &[f64] {
        &self.buf.final_returns
    }
}
