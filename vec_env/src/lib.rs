//! colav-vec-env: N colavgym episodes stepped in parallel (rayon) into contiguous,
//! preallocated batch buffers, with the CAA/NSB reference policy for every episode.
//! [`MultiAgentVecEnv`] ([`multi`]) is the same batch as N formations × 2 agents.
//!
//! # Contract
//! - **Determinism.** Env `i` of a batch seeded with `s` (or with `seeds[i]`) uses the
//!   seed `s + i` (Gymnasium's convention), and its `k`-th episode draws everything from
//!   [`colav_env::episode_rng`]`(s + i, 0, k)`; a seed `s` for which `s + num_envs − 1`
//!   overflows `u64` is an error (it would repeat another batch's envs). Episodes never
//!   share state, so results are bit-identical for any `num_threads` and any chunking,
//!   and env `i` equals a single [`Episode`] driven with the same seed (the *align*
//!   property).
//! - **No allocation per step.** `step` and `reference_actions` write into buffers made by
//!   `new`; resets reuse each env's scenario buffer.
//! - **All or nothing.** A bad action batch (wrong length, NaN, ±∞) is an error naming the
//!   env index and the component, and nothing is stepped.
//!
//! # Autoreset (Gymnasium 1.x)
//! - [`AutoresetMode::NextStep`] (default): the step after an episode ends resets it,
//!   ignores its action, and returns the reset observation with reward 0 and both flags
//!   false.
//! - [`AutoresetMode::SameStep`]: the ending step returns the reset observation; the final
//!   observation goes to [`VecEnv::final_observations`] and the final statistics to
//!   [`VecEnv::stats`], flagged by [`VecEnv::has_final`].
//! - [`AutoresetMode::Disabled`]: ended episodes stay ended (reward 0, flags repeated)
//!   until `reset` with a mask selects them.

use colav_baselines::avoidability::{self, Avoidability, AvoidabilityGrid};
use colav_baselines::mode::CaaParams;
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, observation_dim, Episode};
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::{episode_rng, EpisodeRng};
use rayon::prelude::*;
use std::sync::Arc;
use thiserror::Error;

pub mod multi;
pub mod state;
pub mod stats;

pub use multi::MultiAgentVecEnv;
pub use state::STATE_FORMAT;
pub use stats::STATS_LEN;

/// Errors of the vectorised env. Each names what was wrong, where and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VecEnvError {
    /// The configuration or a scenario is invalid.
    #[error(transparent)]
    Config(#[from] colav_env::ConfigError),
    /// The action batch has the wrong length.
    #[error(
        "action batch has {got} values, expected {expected} ({num_envs} envs × {dim} components)"
    )]
    ActionLength {
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
        /// Number of envs.
        num_envs: usize,
        /// Action components per env.
        dim: usize,
    },
    /// An action component is NaN or infinite.
    #[error(
        "action of env {env} component {component} is {value}, expected a finite number in [-1, 1]"
    )]
    ActionNotFinite {
        /// Env index.
        env: usize,
        /// Component index.
        component: usize,
        /// The value.
        value: f32,
    },
    /// An action component of one agent of a formation is NaN or infinite
    /// ([`MultiAgentVecEnv`]).
    #[error(
        "action of formation {env} agent {agent:?} component {component} is {value}, expected a finite number in [-1, 1]"
    )]
    AgentActionNotFinite {
        /// Formation index.
        env: usize,
        /// Agent name.
        agent: &'static str,
        /// Component index within the agent's action.
        component: usize,
        /// The value.
        value: f32,
    },
    /// A per-env seed list or reset mask has the wrong length.
    #[error("{what} has {got} entries, expected {expected} (one per env)")]
    BatchLength {
        /// Which argument.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Entries expected.
        expected: usize,
    },
    /// A constructor argument is out of range.
    #[error("{what} = {value} is out of range (expected {expected})")]
    Argument {
        /// Which argument.
        what: &'static str,
        /// The value.
        value: usize,
        /// What is accepted.
        expected: &'static str,
    },
    /// The thread pool could not be built.
    #[error("could not build a rayon pool of {0} threads")]
    ThreadPool(usize),
    /// A saved state that cannot be restored into this env ([`state`]).
    #[error("cannot restore the env state: {reason}")]
    State {
        /// Why.
        reason: String,
    },
}

/// Result alias of colav-vec-env.
pub type Result<T> = std::result::Result<T, VecEnvError>;

colav_env::named_enum! {
    ("autoreset_mode", "autoreset mode");
    /// Gymnasium's autoreset modes, named `next_step`, `same_step`, `disabled`
    /// (`colav_env::vocabulary`).
    #[derive(Default)]
    pub enum AutoresetMode {
        /// Reset on the step after the end (Gymnasium's default).
        #[default]
        NextStep,
        /// Reset within the ending step; final observation and info kept aside.
        SameStep,
        /// No automatic reset.
        Disabled,
    }
}

/// Where each episode's scenario comes from.
// Built once per batch and never moved in the step loop: its size does not matter, and
// boxing the sampler would only complicate the callers.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ScenarioSource {
    /// A fresh encounter from the seeded sampler every episode.
    Sampler(SamplerParams),
    /// One of these scenarios, chosen uniformly by the episode's RNG. Each scenario's
    /// `[policy]` table tunes the reference policy of its episodes; its `[config]`
    /// overrides are *not* applied (a batch has one config: build it with
    /// [`ScenarioSpec::config`]). The batch validates each once under its config into a
    /// [`Scenario`], held once for all envs (a long route's waypoints are shared, not
    /// copied per env).
    Fixed(Vec<ScenarioFile>),
}

/// Below this many envs a step runs on the calling thread: the rayon fork/join costs
/// more than it saves for a handful of episodes.
pub const SERIAL_BELOW: usize = 16;

/// One environment slot: episode, reference policy and the bookkeeping of its resets.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Slot {
    episode: Episode,
    policy: CaaNsbPolicy,
    /// The buffer the sampler writes each episode's scenario into (unused for fixed
    /// scenarios, which the episode reads from [`Shared::fixed`]).
    scenario: Scenario,
    /// The kind the sampler drew for the current episode (`None` for a fixed scenario).
    kind: Option<EncounterKind>,
    seed: u64,
    episode_index: u64,
    needs_reset: bool,
}

/// What [`draw_scenario`] drew besides the scenario itself.
#[derive(Debug, Clone, Copy)]
enum Drawn {
    /// A sampled encounter of this kind.
    Sampled(EncounterKind),
    /// The fixed scenario of this index.
    Fixed(usize),
}

impl Drawn {
    fn kind(self) -> Option<EncounterKind> {
        match self {
            Drawn::Sampled(k) => Some(k),
            Drawn::Fixed(_) => None,
        }
    }

    fn fixed(self) -> Option<usize> {
        match self {
            Drawn::Sampled(_) => None,
            Drawn::Fixed(k) => Some(k),
        }
    }
}

/// What a batched step shares read-only with every chunk.
struct Shared {
    cfg: EnvConfig,
    source: ScenarioSource,
    /// Each fixed scenario validated under `cfg`, once for the batch (empty for the
    /// sampler).
    fixed: Arc<[Scenario]>,
    /// Reference-policy tuning of each fixed scenario (empty for the sampler).
    policy_params: Vec<CaaParams>,
    autoreset: AutoresetMode,
    obs_dim: usize,
    act_dim: usize,
}

impl Shared {
    /// The scenario source in postcard, for [`VecEnv::fingerprint`].
    fn source_bytes(&self) -> Vec<u8> {
        match &self.source {
            ScenarioSource::Sampler(p) => state::encode(&(0u8, p)),
            ScenarioSource::Fixed(list) => state::encode(&(1u8, list)),
        }
    }
}

/// N episodes stepped in parallel into contiguous buffers.
pub struct VecEnv {
    /// Set-up, borrowed read-only by every chunk beside `&mut slots`.
    shared: Shared,
    slots: Vec<Slot>,
    pool: rayon::ThreadPool,
    obs: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    final_obs: Vec<f32>,
    has_final: Vec<bool>,
    stats: Vec<f64>,
}

impl VecEnv {
    /// `num_envs` episodes of `cfg` with scenarios from `source`, stepped on a dedicated
    /// pool of `num_threads` threads (≥ 1). Episodes start seeded with 0; call `reset`.
    pub fn new(
        cfg: EnvConfig,
        source: ScenarioSource,
        num_envs: usize,
        num_threads: usize,
        autoreset: AutoresetMode,
    ) -> Result<Self> {
        cfg.validate()?;
        if num_envs == 0 {
            return Err(VecEnvError::Argument {
                what: "num_envs",
                value: 0,
                expected: "at least 1",
            });
        }
        if num_threads == 0 {
            return Err(VecEnvError::Argument {
                what: "num_threads",
                value: 0,
                expected: "at least 1",
            });
        }
        let mut policy_params = Vec::new();
        let mut fixed = Vec::new();
        match &source {
            ScenarioSource::Sampler(p) => p.validate_for(&cfg)?,
            ScenarioSource::Fixed(list) => {
                if list.is_empty() {
                    return Err(VecEnvError::Argument {
                        what: "scenarios",
                        value: 0,
                        expected: "at least one scenario",
                    });
                }
                for f in list {
                    let s = &f.spec;
                    if s.num_vessels != cfg.num_vessels {
                        return Err(colav_env::ConfigError::Inconsistent {
                            fields: format!("scenario {:?}: num_vessels", s.name),
                            reason: format!(
                                "{} vessels, but the config has {}",
                                s.num_vessels, cfg.num_vessels
                            ),
                        }
                        .into());
                    }
                    fixed.push(Scenario::new(s, &cfg)?);
                    f.policy.validate()?;
                    policy_params.push(f.policy);
                }
            }
        }
        let fixed: Arc<[Scenario]> = fixed.into();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(num_threads)
            .build()
            .map_err(|_| VecEnvError::ThreadPool(num_threads))?;
        let obs_dim = observation_dim(&cfg);
        let act_dim = action_dim(cfg.action_level, cfg.num_vessels);
        let mut slots = Vec::with_capacity(num_envs);
        for i in 0..num_envs {
            let mut scenario = Scenario::default();
            let (rng, drawn) = draw_scenario(&cfg, &source, i as u64, 0, &mut scenario);
            let params = drawn
                .fixed()
                .map_or_else(CaaParams::default, |k| policy_params[k]);
            let start = drawn.fixed().map_or(&scenario, |k| &fixed[k]);
            let episode = Episode::new(&cfg, start, rng);
            let policy = CaaNsbPolicy::with_params(params, &cfg, &episode);
            slots.push(Slot {
                episode,
                policy,
                scenario,
                kind: drawn.kind(),
                seed: i as u64,
                episode_index: 0,
                needs_reset: false,
            });
        }
        Ok(Self {
            obs: vec![0.0; num_envs * obs_dim],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            final_obs: vec![0.0; num_envs * obs_dim],
            has_final: vec![false; num_envs],
            stats: vec![0.0; num_envs * STATS_LEN],
            shared: Shared {
                cfg,
                source,
                fixed,
                policy_params,
                autoreset,
                obs_dim,
                act_dim,
            },
            slots,
            pool,
        })
    }

    /// Resets the envs selected by `mask` (all when `None`). Env `i` gets the seed
    /// `seeds[i]` when a per-env list is given, else `seed + i` when `seed` is given, else
    /// it continues its own episode sequence. Writes the observations.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
    ) -> Result<()> {
        let n = self.slots.len();
        if let Some(s) = seed {
            // Env i gets s + i; wrapping past 2^64 would give the envs of this batch the
            // seeds (and episodes) of a batch seeded near 0.
            let last = n.saturating_sub(1) as u64;
            if s.checked_add(last).is_none() {
                return Err(VecEnvError::Config(colav_env::ConfigError::Invalid {
                    field: "seed".into(),
                    message: format!(
                        "seed {s} + env index {last} overflows 2^64 (env i is seeded s + i)"
                    ),
                    expected: format!("a seed of at most {} for {n} envs", u64::MAX - last),
                }));
            }
        }
        if let Some(s) = seeds {
            if s.len() != n {
                return Err(VecEnvError::BatchLength {
                    what: "seeds",
                    got: s.len(),
                    expected: n,
                });
            }
        }
        if let Some(m) = mask {
            if m.len() != n {
                return Err(VecEnvError::BatchLength {
                    what: "reset_mask",
                    got: m.len(),
                    expected: n,
                });
            }
        }
        let shared = &self.shared;
        let d = self.shared.obs_dim;
        for (i, (slot, obs)) in self
            .slots
            .iter_mut()
            .zip(self.obs.chunks_mut(d))
            .enumerate()
        {
            if mask.is_some_and(|m| !m[i]) {
                continue;
            }
            if let Some(s) = seeds {
                slot.seed = s[i];
                slot.episode_index = 0;
            } else if let Some(s) = seed {
                slot.seed = s + i as u64;
                slot.episode_index = 0;
            } else {
                slot.episode_index += 1;
            }
            restart(shared, slot);
            slot.episode.observe(&shared.cfg, obs);
            self.rewards[i] = 0.0;
            self.terminated[i] = false;
            self.truncated[i] = false;
            self.has_final[i] = false;
        }
        Ok(())
    }

    /// Checks an action batch (`num_envs × action_dim`, row-major) without stepping.
    pub fn validate_actions(&self, actions: &[f32]) -> Result<()> {
        let expected = self.slots.len() * self.shared.act_dim;
        if actions.len() != expected {
            return Err(VecEnvError::ActionLength {
                got: actions.len(),
                expected,
                num_envs: self.slots.len(),
                dim: self.shared.act_dim,
            });
        }
        if let Some(k) = actions.iter().position(|a| !a.is_finite()) {
            return Err(VecEnvError::ActionNotFinite {
                env: k / self.shared.act_dim,
                component: k % self.shared.act_dim,
                value: actions[k],
            });
        }
        Ok(())
    }

    /// One agent step of every env with `actions` (`num_envs × action_dim`, row-major, each
    /// in [−1, 1]; values outside are clipped). Validates the whole batch first: on error
    /// nothing is stepped. Results are in the buffers ([`VecEnv::observations`] etc.).
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        self.validate_actions(actions)?;
        let shared = &self.shared;
        let n = self.slots.len();
        let (d, a) = (self.shared.obs_dim, self.shared.act_dim);
        let chunk = chunk_size(n, self.pool.current_num_threads());
        let run = |(slots, act, obs, rew, term, trunc, fobs, fin, st): Chunk<'_>| {
            for (k, slot) in slots.iter_mut().enumerate() {
                step_one(
                    shared,
                    slot,
                    &act[k * a..(k + 1) * a],
                    &mut obs[k * d..(k + 1) * d],
                    &mut rew[k],
                    &mut term[k],
                    &mut trunc[k],
                    &mut fobs[k * d..(k + 1) * d],
                    &mut fin[k],
                    &mut st[k * STATS_LEN..(k + 1) * STATS_LEN],
                );
            }
        };
        if n < SERIAL_BELOW || self.pool.current_num_threads() == 1 {
            run((
                &mut self.slots,
                actions,
                &mut self.obs,
                &mut self.rewards,
                &mut self.terminated,
                &mut self.truncated,
                &mut self.final_obs,
                &mut self.has_final,
                &mut self.stats,
            ));
        } else {
            let work = (
                self.slots.par_chunks_mut(chunk),
                actions.par_chunks(chunk * a),
                self.obs.par_chunks_mut(chunk * d),
                self.rewards.par_chunks_mut(chunk),
                self.terminated.par_chunks_mut(chunk),
                self.truncated.par_chunks_mut(chunk),
                self.final_obs.par_chunks_mut(chunk * d),
                self.has_final.par_chunks_mut(chunk),
                self.stats.par_chunks_mut(chunk * STATS_LEN),
            );
            self.pool
                .install(|| work.into_par_iter().with_max_len(1).for_each(run));
        }
        Ok(())
    }

    /// The reference policy's action for every env's current state, `num_envs ×
    /// action_dim` into `out`, computed in parallel. Envs waiting for a next-step reset get
    /// zeros (their action is ignored).
    pub fn reference_actions(&mut self, out: &mut [f32]) -> Result<()> {
        let expected = self.slots.len() * self.shared.act_dim;
        if out.len() != expected {
            return Err(VecEnvError::ActionLength {
                got: out.len(),
                expected,
                num_envs: self.slots.len(),
                dim: self.shared.act_dim,
            });
        }
        let cfg = &self.shared.cfg;
        let a = self.shared.act_dim;
        let n = self.slots.len();
        let chunk = chunk_size(n, self.pool.current_num_threads());
        let run = |(slots, out): (&mut [Slot], &mut [f32])| {
            for (slot, o) in slots.iter_mut().zip(out.chunks_mut(a)) {
                if slot.needs_reset || slot.episode.is_done() {
                    o.fill(0.0);
                } else {
                    slot.policy.act(cfg, &slot.episode, o);
                }
            }
        };
        if n < SERIAL_BELOW || self.pool.current_num_threads() == 1 {
            run((&mut self.slots, out));
        } else {
            let work = (
                self.slots.par_chunks_mut(chunk),
                out.par_chunks_mut(chunk * a),
            );
            self.pool
                .install(|| work.into_par_iter().with_max_len(1).for_each(run));
        }
        Ok(())
    }

    /// Number of envs.
    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }
    /// Observation entries per env.
    pub fn observation_dim(&self) -> usize {
        self.shared.obs_dim
    }
    /// Action components per env.
    pub fn action_dim(&self) -> usize {
        self.shared.act_dim
    }
    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.shared.cfg
    }
    /// The autoreset mode.
    pub fn autoreset_mode(&self) -> AutoresetMode {
        self.shared.autoreset
    }
    /// Threads of the pool.
    pub fn num_threads(&self) -> usize {
        self.pool.current_num_threads()
    }
    /// Observations, `num_envs × observation_dim`.
    pub fn observations(&self) -> &[f32] {
        &self.obs
    }
    /// Rewards of the last step.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }
    /// Terminated flags of the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }
    /// Truncated flags of the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }
    /// Final observations of episodes that ended in the last step (same-step mode; in
    /// next-step mode the ending step's observation is itself the final one).
    pub fn final_observations(&self) -> &[f32] {
        &self.final_obs
    }
    /// True where an episode ended in the last step and its statistics are in `stats`.
    pub fn has_final(&self) -> &[bool] {
        &self.has_final
    }
    /// Episode statistics, `num_envs × STATS_LEN` (columns [`stats::COLUMNS`]), valid where
    /// `has_final`.
    pub fn stats(&self) -> &[f64] {
        &self.stats
    }
    /// The episode of env `i` (read-only: rendering, trajectories, tests).
    pub fn episode(&self, i: usize) -> &Episode {
        &self.slots[i].episode
    }
    /// The reference policy of env `i`.
    pub fn policy(&self, i: usize) -> &CaaNsbPolicy {
        &self.slots[i].policy
    }
    /// Seed of env `i`'s current episode sequence.
    pub fn seed(&self, i: usize) -> u64 {
        self.slots[i].seed
    }
    /// The encounter kind the sampler drew for env `i`'s current episode (`None` for a
    /// fixed scenario); its statistics row has it as `sampled_kind`.
    pub fn sampled_kind(&self, i: usize) -> Option<EncounterKind> {
        self.slots[i].kind
    }
    /// Bytes of state per env: episode, policy and scenario buffer, with the heap parts
    /// each owns alone (a fixed scenario's shared waypoints are
    /// [`VecEnv::shared_bytes`]).
    pub fn bytes_per_env(&self) -> usize {
        let s = &self.slots[0];
        std::mem::size_of::<Slot>()
            + s.episode.heap_bytes()
            + s.scenario.heap_bytes()
            + s.policy.heap_bytes()
    }

    /// Bytes held once for the whole batch: the fixed scenarios, with their heap parts
    /// and shared waypoint lists (0 for the sampler).
    pub fn shared_bytes(&self) -> usize {
        self.shared
            .fixed
            .iter()
            .map(|s| std::mem::size_of::<Scenario>() + s.heap_bytes() + s.shared_bytes())
            .sum()
    }
}

/// Avoidability of encounters (`colav_baselines::avoidability`), for `colavgym bench`.
impl VecEnv {
    /// The encounter of the first episode of an env seeded `seed` — what `reset(seed)`
    /// starts env 0 with: its scenario, the generator the episode continues with, and
    /// the reference policy's tuning (a fixed scenario's `[policy]` table, else the
    /// defaults). Does not touch the envs.
    pub fn encounter(&self, seed: u64) -> (ScenarioSpec, EpisodeRng, CaaParams) {
        let shared = &self.shared;
        let mut rng = episode_rng(seed, 0, 0);
        match &shared.source {
            ScenarioSource::Sampler(p) => {
                // The draws of `sample_into`, as a spec.
                let (_, mut spec) = p.sample(&mut rng);
                spec.num_vessels = shared.cfg.num_vessels;
                (spec, rng, CaaParams::default())
            }
            ScenarioSource::Fixed(list) => {
                let k = pick_fixed(list.len(), &mut rng);
                (list[k].spec.clone(), rng, shared.policy_params[k])
            }
        }
    }

    /// [`avoidability::check`] of the encounter of each of `seeds` ([`VecEnv::encounter`])
    /// under this env's config, on the env's pool; results in the order of `seeds`, the
    /// same for any thread count. The grid is validated first (an error names
    /// `avoidability.<field>`; nothing runs). Does not touch the envs. Costs about 1 CPU s
    /// per encounter with the default grid (see the module doc).
    pub fn avoidability(
        &self,
        seeds: &[u64],
        grid: &AvoidabilityGrid,
    ) -> Result<Vec<Avoidability>> {
        grid.validate()?;
        let cfg = &self.shared.cfg;
        let one = |&seed: &u64| {
            let (spec, rng, params) = self.encounter(seed);
            avoidability::check(cfg, &spec, rng, params, grid).map_err(VecEnvError::from)
        };
        if seeds.len() < 2 || self.pool.current_num_threads() == 1 {
            return seeds.iter().map(one).collect();
        }
        self.pool
            .install(|| seeds.par_iter().with_max_len(1).map(one).collect())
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
);

/// Envs per rayon task: 16 tasks per thread, so a thread that finishes its share early
/// steals whole tasks (episodes cost different amounts: resets, active encounters), never
/// below 8 envs per task. Each task is its own rayon job (`with_max_len(1)` on the
/// chunk iterators).
fn chunk_size(n: usize, threads: usize) -> usize {
    (n / (16 * threads.max(1))).max(8).min(n.max(1))
}

/// Draws the scenario of episode `episode` of the env seeded `seed` and returns the RNG
/// the episode continues with, and what was drawn: a sampled kind (the scenario written
/// into `out`), or which fixed scenario it is (`out` untouched).
fn draw_scenario(
    cfg: &EnvConfig,
    source: &ScenarioSource,
    seed: u64,
    episode: u64,
    out: &mut Scenario,
) -> (EpisodeRng, Drawn) {
    let mut rng = episode_rng(seed, 0, episode);
    match source {
        ScenarioSource::Sampler(p) => {
            // `VecEnv::new` checked the parameters against the config
            // (`SamplerParams::validate_for`), which makes every sample start clear.
            let kind = p.sample_into(cfg, &mut rng, out);
            debug_assert!(kind.is_ok(), "{kind:?}");
            let kind = kind.unwrap_or(EncounterKind::Single(
                colav_env::evaluation::Situation::Static,
            ));
            (rng, Drawn::Sampled(kind))
        }
        ScenarioSource::Fixed(list) => {
            let k = pick_fixed(list.len(), &mut rng);
            (rng, Drawn::Fixed(k))
        }
    }
}

/// Which of `n` fixed scenarios an episode runs: uniform by its RNG (no draw for one).
fn pick_fixed(n: usize, rng: &mut EpisodeRng) -> usize {
    use rand::Rng;
    if n == 1 {
        0
    } else {
        rng.random_range(0..n)
    }
}

/// Starts the slot's next episode (its seed and episode index already set).
fn restart(shared: &Shared, slot: &mut Slot) {
    let (rng, drawn) = draw_scenario(
        &shared.cfg,
        &shared.source,
        slot.seed,
        slot.episode_index,
        &mut slot.scenario,
    );
    if let Some(k) = drawn.fixed() {
        slot.policy.set_params(shared.policy_params[k]);
    }
    slot.kind = drawn.kind();
    let scenario = drawn.fixed().map_or(&slot.scenario, |k| &shared.fixed[k]);
    slot.episode.reset(&shared.cfg, scenario, rng);
    slot.policy.reset(&shared.cfg, &slot.episode);
    slot.needs_reset = false;
}

/// One env's step with autoreset, writing its rows of the output buffers.
#[allow(clippy::too_many_arguments)]
fn step_one(
    shared: &Shared,
    slot: &mut Slot,
    action: &[f32],
    obs: &mut [f32],
    reward: &mut f32,
    terminated: &mut bool,
    truncated: &mut bool,
    final_obs: &mut [f32],
    has_final: &mut bool,
    stats: &mut [f64],
) {
    debug_assert_eq!(action.len(), shared.act_dim);
    debug_assert_eq!(obs.len(), shared.obs_dim);
    *has_final = false;
    if slot.needs_reset && shared.autoreset == AutoresetMode::NextStep {
        slot.episode_index += 1;
        restart(shared, slot);
        slot.episode.observe(&shared.cfg, obs);
        *reward = 0.0;
        *terminated = false;
        *truncated = false;
        return;
    }
    let out = slot.episode.step(&shared.cfg, action);
    if slot.needs_reset {
        // Disabled autoreset: the episode stays ended.
        *reward = 0.0;
        *terminated = out.terminated;
        *truncated = out.truncated;
        slot.episode.observe(&shared.cfg, obs);
        return;
    }
    *reward = out.reward as f32;
    *terminated = out.terminated;
    *truncated = out.truncated;
    slot.episode.observe(&shared.cfg, obs);
    if out.terminated || out.truncated {
        stats::write(stats, &shared.cfg, &slot.episode, &slot.policy, slot.kind);
        *has_final = true;
        slot.needs_reset = true;
        if shared.autoreset == AutoresetMode::SameStep {
            final_obs.copy_from_slice(obs);
            slot.episode_index += 1;
            restart(shared, slot);
            slot.episode.observe(&shared.cfg, obs);
        }
    }
}
