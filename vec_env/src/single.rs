//! The single-agent batch [`VecEnv`]: the batch core with one agent per env, which
//! observes and acts for the whole formation ([`Episode::observe`], [`Episode::step`]).

use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, observation_dim, Episode, StepOutcome};
use colav_env::scenario::sampler::EncounterKind;

use crate::batch::{self, batch_accessors, Buffers, View};
use crate::envs::{Envs, Slot};
use crate::{AutoresetMode, Result, ScenarioSource, VecEnvError};

/// The single-agent view: one agent, the formation's observation and joint action.
pub(crate) struct Single;

impl View for Single {
    const AGENTS: usize = 1;
    const RETURNS: bool = false;
    type Rewards = [f64; 1];

    fn obs_dim(cfg: &EnvConfig) -> usize {
        observation_dim(cfg)
    }

    fn act_dim(cfg: &EnvConfig) -> usize {
        action_dim(cfg.action_level, cfg.num_vessels)
    }

    fn observe(episode: &Episode, cfg: &EnvConfig, out: &mut [f32]) {
        episode.observe(cfg, out);
    }

    fn step(
        episode: &mut Episode,
        cfg: &EnvConfig,
        action: &[f32],
        rewards: &mut [f64; 1],
    ) -> StepOutcome {
        let out = episode.step(cfg, action);
        rewards[0] = out.reward;
        out
    }

    fn action_not_finite(env: usize, component: usize, value: f32) -> VecEnvError {
        VecEnvError::ActionNotFinite {
            env,
            component,
            value,
        }
    }
}

/// N episodes stepped in parallel into contiguous buffers.
pub struct VecEnv {
    pub(crate) envs: Envs,
    pub(crate) buf: Buffers,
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
        let envs = Envs::new(cfg, source, num_envs, num_threads, autoreset)?;
        let buf = Buffers::new::<Single>(&envs.shared.cfg, num_envs);
        Ok(Self { envs, buf })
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
        self.envs.reset(seed, seeds, mask)?;
        self.buf.observe_rows::<Single>(&self.envs, mask);
        Ok(())
    }

    /// Checks an action batch (`num_envs × action_dim`, row-major) without stepping.
    pub fn validate_actions(&self, actions: &[f32]) -> Result<()> {
        batch::validate_actions::<Single>(&self.envs.shared.cfg, self.num_envs(), actions)
    }

    /// One agent step of every env with `actions` (`num_envs × action_dim`, row-major, each
    /// in [−1, 1]; values outside are clipped). Validates the whole batch first: on error
    /// nothing is stepped. Results are in the buffers ([`VecEnv::observations`] etc.).
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        batch::step::<Single>(&mut self.envs, &mut self.buf, actions)
    }

    batch_accessors!(
        envs: envs,
        buf: buf,
        env: "env",
        rows: "num_envs",
        obs: "num_envs × observation_dim",
    );

    /// Observation entries per env.
    pub fn observation_dim(&self) -> usize {
        self.envs.shared.obs_dim
    }
    /// Action components per env.
    pub fn action_dim(&self) -> usize {
        self.envs.shared.act_dim
    }
    /// The reference policy of env `i`.
    pub fn policy(&self, i: usize) -> &CaaNsbPolicy {
        &self.envs.slots[i].policy
    }
    /// Seed of env `i`'s current episode sequence.
    pub fn seed(&self, i: usize) -> u64 {
        self.envs.slots[i].seed
    }
    /// The encounter kind the sampler drew for env `i`'s current episode (`None` for a
    /// fixed scenario); its statistics row has it as `sampled_kind`.
    pub fn sampled_kind(&self, i: usize) -> Option<EncounterKind> {
        self.envs.slots[i].kind
    }
    /// Bytes of state per env: episode, policy and scenario buffer, with the heap parts
    /// each owns alone (a fixed scenario's shared waypoints are
    /// [`VecEnv::shared_bytes`]).
    pub fn bytes_per_env(&self) -> usize {
        let s = &self.envs.slots[0];
        std::mem::size_of::<Slot>()
            + s.episode.heap_bytes()
            + s.scenario.heap_bytes()
            + s.policy.heap_bytes()
    }

    /// Bytes held once for the whole batch: the fixed scenarios, with their heap parts
    /// and shared waypoint lists (0 for the sampler).
    pub fn shared_bytes(&self) -> usize {
        self.envs.shared.scenarios.shared_bytes()
    }
}

