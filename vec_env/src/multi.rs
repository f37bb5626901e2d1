//! The formation as two agents, batched: [`MultiAgentVecEnv`] steps N formations × 2
//! agents (Odin, Frigg; [`colav_env::episode::agents`]) in one call, on the same slots,
//! rayon pool, reset and autoreset logic as [`VecEnv`], for MAPPO-style training.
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
//! The [`VecEnv`] contract, unchanged: formation i seeded `s` runs the episodes of env i of
//! a `VecEnv` seeded `s` (seed `s + i`, `episode_rng(s + i, 0, k)`), bit-identical for any
//! thread count and chunking, and equal to a single [`Episode`] driven by
//! [`Episode::step_agents`] with the same seed; the episode advances exactly as the
//! single-agent env's with the same joint action (same state, statistics row and team
//! return). No allocation per step; a bad action batch is an error naming the formation,
//! the agent and the component, and nothing is stepped. Autoreset as [`VecEnv`]'s.

use colav_env::config::EnvConfig;
use colav_env::episode::agents::{
    agent_observation_dim, check_agent_config, AGENTS, AGENT_ACTION_DIM,
};
use colav_env::episode::{Episode, MAX_VESSELS};
use rayon::prelude::*;

use crate::{
    chunk_size, restart, stats, AutoresetMode, Result, ScenarioSource, Shared, Slot, VecEnv,
    VecEnvError, SERIAL_BELOW, STATS_LEN,
};

/// Agents per formation.
pub const NUM_AGENTS: usize = MAX_VESSELS;

/// N formations of two agents stepped in parallel into contiguous buffers.
pub struct MultiAgentVecEnv {
    /// The slots, pool and resets (its own observation buffer holds the states).
    inner: VecEnv,
    agent_dim: usize,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    final_obs: Vec<f32>,
    has_final: Vec<bool>,
    stats: Vec<f64>,
    /// Each agent's return so far in the current episode.
    returns: Vec<f64>,
    /// Each agent's return of the episode that ended in the last step, where `has_final`.
    final_returns: Vec<f64>,
}

impl MultiAgentVecEnv {
    /// `num_envs` formations of `cfg` (two vessels, vessel or actuator level:
    /// [`check_agent_config`]) with scenarios from `source`, on a pool of `num_threads`
    /// threads. Episodes start seeded with 0; call `reset`.
    pub fn new(
        cfg: EnvConfig,
        source: ScenarioSource,
        num_envs: usize,
        num_threads: usize,
        autoreset: AutoresetMode,
    ) -> Result<Self> {
        check_agent_config(&cfg)?;
        let agent_dim = agent_observation_dim(&cfg);
        let inner = VecEnv::new(cfg, source, num_envs, num_threads, autoreset)?;
        let mut env = Self {
            inner,
            agent_dim,
            obs: vec![0.0; num_envs * NUM_AGENTS * agent_dim],
            rewards: vec![0.0; num_envs * NUM_AGENTS],
            terminated: vec![false; num_envs * NUM_AGENTS],
            truncated: vec![false; num_envs * NUM_AGENTS],
            final_obs: vec![0.0; num_envs * NUM_AGENTS * agent_dim],
            has_final: vec![false; num_envs],
            stats: vec![0.0; num_envs * STATS_LEN],
            returns: vec![0.0; num_envs * NUM_AGENTS],
            final_returns: vec![0.0; num_envs * NUM_AGENTS],
        };
        env.observe_rows(None);
        Ok(env)
    }

    /// Resets the formations selected by `mask` (all when `None`), with the seeds of
    /// [`VecEnv::reset`]. Writes their observations.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
    ) -> Result<()> {
        self.inner.reset(seed, seeds, mask)?;
        self.observe_rows(mask);
        Ok(())
    }

    /// Observes the formations selected by `mask` afresh: observations written, rewards,
    /// flags and returns cleared.
    fn observe_rows(&mut self, mask: Option<&[bool]>) {
        let (cfg, d) = (&self.inner.shared.cfg, self.agent_dim);
        for (i, slot) in self.inner.slots.iter().enumerate() {
            if mask.is_some_and(|m| !m[i]) {
                continue;
            }
            slot.episode
                .observe_agents(cfg, &mut self.obs[i * 2 * d..(i + 1) * 2 * d]);
            for a in 0..NUM_AGENTS {
                let k = i * NUM_AGENTS + a;
                self.rewards[k] = 0.0;
                self.terminated[k] = false;
                self.truncated[k] = false;
                self.returns[k] = 0.0;
            }
            self.has_final[i] = false;
        }
    }

    /// Checks an action batch (`num_envs × 2 × 2`, row-major) without stepping.
    pub fn validate_actions(&self, actions: &[f32]) -> Result<()> {
        let per = NUM_AGENTS * AGENT_ACTION_DIM;
        let expected = self.num_envs() * per;
        if actions.len() != expected {
            return Err(VecEnvError::ActionLength {
                got: actions.len(),
                expected,
                num_envs: self.num_envs(),
                dim: per,
            });
        }
        if let Some(k) = actions.iter().position(|a| !a.is_finite()) {
            return Err(VecEnvError::AgentActionNotFinite {
                env: k / per,
                agent: AGENTS[(k % per) / AGENT_ACTION_DIM],
                component: k % AGENT_ACTION_DIM,
                value: actions[k],
            });
        }
        Ok(())
    }

    /// One agent step of every formation with `actions` (`num_envs × 2 × 2`, each in
    /// [−1, 1]; values outside are clipped). Validates the whole batch first: on error
    /// nothing is stepped. Results are in the buffers.
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        self.validate_actions(actions)?;
        let shared = &self.inner.shared;
        let n = self.inner.slots.len();
        let d = NUM_AGENTS * self.agent_dim;
        let (a, g) = (NUM_AGENTS * AGENT_ACTION_DIM, NUM_AGENTS);
        let threads = self.inner.pool.current_num_threads();
        let chunk = chunk_size(n, threads);
        let run = |(slots, act, obs, rew, term, trunc, fobs, fin, st, ret, fret): Chunk<'_>| {
            for (k, slot) in slots.iter_mut().enumerate() {
                step_formation(
                    shared,
                    slot,
                    &act[k * a..(k + 1) * a],
                    Rows {
                        obs: &mut obs[k * d..(k + 1) * d],
                        rewards: &mut rew[k * g..(k + 1) * g],
                        terminated: &mut term[k * g..(k + 1) * g],
                        truncated: &mut trunc[k * g..(k + 1) * g],
                        final_obs: &mut fobs[k * d..(k + 1) * d],
                        has_final: &mut fin[k],
                        stats: &mut st[k * STATS_LEN..(k + 1) * STATS_LEN],
                        returns: &mut ret[k * g..(k + 1) * g],
                        final_returns: &mut fret[k * g..(k + 1) * g],
                    },
                );
            }
        };
        if n < SERIAL_BELOW || threads == 1 {
            run((
                &mut self.inner.slots,
                actions,
                &mut self.obs,
                &mut self.rewards,
                &mut self.terminated,
                &mut self.truncated,
                &mut self.final_obs,
                &mut self.has_final,
                &mut self.stats,
                &mut self.returns,
                &mut self.final_returns,
            ));
        } else {
            let work = (
                self.inner.slots.par_chunks_mut(chunk),
                actions.par_chunks(chunk * a),
                self.obs.par_chunks_mut(chunk * d),
                self.rewards.par_chunks_mut(chunk * g),
                self.terminated.par_chunks_mut(chunk * g),
                self.truncated.par_chunks_mut(chunk * g),
                self.final_obs.par_chunks_mut(chunk * d),
                self.has_final.par_chunks_mut(chunk),
                self.stats.par_chunks_mut(chunk * STATS_LEN),
                self.returns.par_chunks_mut(chunk * g),
                self.final_returns.par_chunks_mut(chunk * g),
            );
            self.inner
                .pool
                .install(|| work.into_par_iter().with_max_len(1).for_each(run));
        }
        Ok(())
    }

    /// The reference policy's per-agent actions for every formation's current state,
    /// `num_envs × 2 × 2` into `out` (the vessel- or actuator-level action of the
    /// single-agent env, agent by agent). Formations waiting for a next-step reset get
    /// zeros.
    pub fn reference_actions(&mut self, out: &mut [f32]) -> Result<()> {
        self.inner.reference_actions(out)
    }

    /// The single-agent observation of every formation's current state, `num_envs ×
    /// observation_dim` (the global state of a centralised critic; computed on call).
    pub fn states(&mut self) -> &[f32] {
        let cfg = &self.inner.shared.cfg;
        let d = self.inner.shared.obs_dim;
        for (slot, o) in self.inner.slots.iter().zip(self.inner.obs.chunks_mut(d)) {
            slot.episode.observe(cfg, o);
        }
        &self.inner.obs
    }

    /// Number of formations.
    pub fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    /// Observation entries per agent.
    pub fn agent_observation_dim(&self) -> usize {
        self.agent_dim
    }
    /// Entries of a formation's state ([`MultiAgentVecEnv::states`]).
    pub fn state_dim(&self) -> usize {
        self.inner.observation_dim()
    }
    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        self.inner.config()
    }
    /// The autoreset mode.
    pub fn autoreset_mode(&self) -> AutoresetMode {
        self.inner.autoreset_mode()
    }
    /// Threads of the pool.
    pub fn num_threads(&self) -> usize {
        self.inner.num_threads()
    }
    /// Observations, `num_envs × 2 × agent_observation_dim`.
    pub fn observations(&self) -> &[f32] {
        &self.obs
    }
    /// Rewards of the last step, `num_envs × 2`.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }
    /// Terminated flags of the last step, `num_envs × 2`.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }
    /// Truncated flags of the last step, `num_envs × 2`.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }
    /// Final observations of formations that ended in the last step (same-step mode),
    /// `num_envs × 2 × agent_observation_dim`.
    pub fn final_observations(&self) -> &[f32] {
        &self.final_obs
    }
    /// True where a formation's episode ended in the last step.
    pub fn has_final(&self) -> &[bool] {
        &self.has_final
    }
    /// Episode statistics, `num_envs × STATS_LEN`, valid where `has_final`.
    pub fn stats(&self) -> &[f64] {
        &self.stats
    }
    /// Each agent's episode return, `num_envs × 2`, valid where `has_final`.
    pub fn final_returns(&self) -> &[f64] {
        &self.final_returns
    }
    /// The episode of formation `i`.
    pub fn episode(&self, i: usize) -> &Episode {
        self.inner.episode(i)
    }
    /// The single-agent view of the batch (episodes, policies, seeds; read-only).
    pub fn vec_env(&self) -> &VecEnv {
        &self.inner
    }
}

type Chunk<'a> = (
    &'a mut [Slot],
    &'a [f32],
    &'a mut [f32],
    &'a mut [f32],
    &'a mut [bool],
    &'a mut [bool],
    &'a mut [f32],
    &'a mut [bool],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
);

/// One formation's rows of the output buffers.
struct Rows<'a> {
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    final_obs: &'a mut [f32],
    has_final: &'a mut bool,
    stats: &'a mut [f64],
    returns: &'a mut [f64],
    final_returns: &'a mut [f64],
}

/// One formation's step with autoreset (the logic of the single-agent `step_one`).
fn step_formation(shared: &Shared, slot: &mut Slot, action: &[f32], r: Rows<'_>) {
    *r.has_final = false;
    let cfg = &shared.cfg;
    if slot.needs_reset && shared.autoreset == AutoresetMode::NextStep {
        slot.episode_index += 1;
        restart(shared, slot);
        slot.episode.observe_agents(cfg, r.obs);
        r.rewards.fill(0.0);
        r.terminated.fill(false);
        r.truncated.fill(false);
        r.returns.fill(0.0);
        return;
    }
    let mut per = [0.0; NUM_AGENTS];
    let out = slot.episode.step_agents(cfg, action, &mut per);
    r.terminated.fill(out.terminated);
    r.truncated.fill(out.truncated);
    slot.episode.observe_agents(cfg, r.obs);
    if slot.needs_reset {
        // Disabled autoreset: the episode stays ended.
        r.rewards.fill(0.0);
        return;
    }
    for ((rew, ret), p) in r.rewards.iter_mut().zip(r.returns.iter_mut()).zip(per) {
        *rew = p as f32;
        *ret += p;
    }
    if out.terminated || out.truncated {
        stats::write(r.stats, cfg, &slot.episode, &slot.policy, slot.kind);
        r.final_returns.copy_from_slice(r.returns);
        r.returns.fill(0.0);
        *r.has_final = true;
        slot.needs_reset = true;
        if shared.autoreset == AutoresetMode::SameStep {
            r.final_obs.copy_from_slice(r.obs);
            slot.episode_index += 1;
            restart(shared, slot);
            slot.episode.observe_agents(cfg, r.obs);
        }
    }
}
