//! colav-vec-env: N colavgym episodes stepped in parallel (rayon) into contiguous,
//! preallocated batch buffers, with the CAA/NSB reference policy for every episode.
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
use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, observation_dim, Episode};
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::ScenarioSpec;
use colav_env::{episode_rng, EpisodeRng};
use rayon::prelude::*;
use thiserror::Error;

pub mod state;
pub mod stats;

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
    /// [`ScenarioSpec::config`]).
    Fixed(Vec<ScenarioSpec>),
}

/// Below this many envs a step runs on the calling thread: the rayon fork/join costs
/// more than it saves for a handful of episodes.
pub const SERIAL_BELOW: usize = 16;

/// One environment slot: episode, reference policy and the bookkeeping of its resets.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Slot {
    episode: Episode,
    policy: CaaNsbPolicy,
    scenario: ScenarioSpec,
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
        match &source {
            ScenarioSource::Sampler(p) => p.validate()?,
            ScenarioSource::Fixed(list) => {
                if list.is_empty() {
                    return Err(VecEnvError::Argument {
                        what: "scenarios",
                        value: 0,
                        expected: "at least one scenario",
                    });
                }
                for s in list {
                    s.validate()?;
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
                    policy_params.push(CaaParams::from_table(&s.policy)?);
                }
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(num_threads)
            .build()
            .map_err(|_| VecEnvError::ThreadPool(num_threads))?;
        let obs_dim = observation_dim(&cfg);
        let act_dim = action_dim(cfg.action_level, cfg.num_vessels);
        let mut slots = Vec::with_capacity(num_envs);
        for i in 0..num_envs {
            let mut scenario = ScenarioSpec::default();
            let (rng, drawn) = draw_scenario(&cfg, &source, i as u64, 0, &mut scenario);
            let params = drawn
                .fixed()
                .map_or_else(CaaParams::default, |k| policy_params[k]);
            let (episode, policy) = match &source {
                ScenarioSource::Sampler(_) => {
                    let episode = Episode::new(&cfg, &scenario, rng)?;
                    let policy = CaaNsbPolicy::with_params(params, &cfg, &episode);
                    (episode, policy)
                }
                ScenarioSource::Fixed(list) => {
                    // Sized for the largest scenario first, so that no later reset has to
                    // grow a buffer (no allocation per step, from the first step on).
                    reserve_for(list, &mut scenario);
                    let widest = list
                        .iter()
                        .max_by_key(|s| s.path.waypoints.len())
                        .unwrap_or(&scenario);
                    let mut episode = Episode::new(&cfg, widest, rng.clone())?;
                    let mut policy = CaaNsbPolicy::with_params(params, &cfg, &episode);
                    episode.reset(&cfg, &scenario, rng)?;
                    policy.reset(&cfg, &episode);
                    (episode, policy)
                }
            };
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
    /// Bytes of state per env: episode, policy and scenario buffer, with their heap parts.
    pub fn bytes_per_env(&self) -> usize {
        let s = &self.slots[0];
        std::mem::size_of::<Slot>()
            + s.episode.heap_bytes()
            + s.scenario.path.waypoints.capacity() * std::mem::size_of::<[f64; 2]>()
            + s.scenario.obstacles.capacity()
                * std::mem::size_of::<colav_env::scenario::ObstacleSpec>()
            + s.policy.heap_bytes()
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
        let mut spec = ScenarioSpec::default();
        let (rng, drawn) = draw_scenario(&shared.cfg, &shared.source, seed, 0, &mut spec);
        let params = drawn
            .fixed()
            .map_or_else(CaaParams::default, |k| shared.policy_params[k]);
        (spec, rng, params)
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

/// Draws the scenario of episode `episode` of the env seeded `seed` into `out` and
/// returns the RNG the episode continues with, and what was drawn: the sampled kind, or
/// which fixed scenario it is.
fn draw_scenario(
    cfg: &EnvConfig,
    source: &ScenarioSource,
    seed: u64,
    episode: u64,
    out: &mut ScenarioSpec,
) -> (EpisodeRng, Drawn) {
    let mut rng = episode_rng(seed, 0, episode);
    match source {
        ScenarioSource::Sampler(p) => {
            let kind = p.sample_into(&mut rng, out);
            out.num_vessels = cfg.num_vessels;
            (rng, Drawn::Sampled(kind))
        }
        ScenarioSource::Fixed(list) => {
            use rand::Rng;
            let k = if list.len() == 1 {
                0
            } else {
                rng.random_range(0..list.len())
            };
            copy_scenario(&list[k], out);
            (rng, Drawn::Fixed(k))
        }
    }
}

/// Copies what an episode reads of `src` into `out`, reusing `out`'s allocations. (The
/// derived `clone_from` of `ScenarioSpec` is a fresh `clone`, which allocates every
/// reset.) The `[config]` and `[policy]` tables are not copied: the batch applies neither
/// per episode ([`ScenarioSource::Fixed`]).
fn copy_scenario(src: &ScenarioSpec, out: &mut ScenarioSpec) {
    // Destructured, so a new field of `ScenarioSpec` is a compile error here.
    let ScenarioSpec {
        name,
        description,
        duration,
        num_vessels,
        path,
        obstacles,
        start,
        config: _,
        policy: _,
    } = src;
    out.name.clone_from(name);
    out.description.clone_from(description);
    out.duration = *duration;
    out.num_vessels = *num_vessels;
    out.path.waypoints.clone_from(&path.waypoints);
    out.path.speed = path.speed;
    out.obstacles.clone_from(obstacles);
    out.start = *start;
    out.config.clear();
    out.policy.clear();
}

/// Reserves in `out` room for the largest of `list` (name, description, waypoints,
/// obstacles), so [`copy_scenario`] never grows it.
fn reserve_for(list: &[ScenarioSpec], out: &mut ScenarioSpec) {
    let most = |f: fn(&ScenarioSpec) -> usize| list.iter().map(f).max().unwrap_or(0);
    out.name
        .reserve(most(|s| s.name.len()).saturating_sub(out.name.len()));
    out.description
        .reserve(most(|s| s.description.len()).saturating_sub(out.description.len()));
    let w = &mut out.path.waypoints;
    w.reserve(most(|s| s.path.waypoints.len()).saturating_sub(w.len()));
    let o = &mut out.obstacles;
    o.reserve(most(|s| s.obstacles.len()).saturating_sub(o.len()));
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
    // The scenario was validated when the source was built (or is sampled valid), so this
    // cannot fail; should it, the episode keeps its previous scenario rather than panic.
    let _ = slot.episode.reset(&shared.cfg, &slot.scenario, rng);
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
