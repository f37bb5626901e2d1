//! The single-agent batch [`VecEnv`]: the batch core with one agent per env, which
//! observes and acts for the whole formation ([`Episode::observe`], [`Episode::step`]).

use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, observation_dim, Episode, StepOutcome};
use colav_env::scenario::sampler::EncounterKind;

use crate::batch::{batch_api, Buffers, View};
use crate::envs::{Envs, Slot};
use crate::{Result, VecEnvError};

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

    fn step(ep: &mut Episode, cfg: &EnvConfig, act: &[f32], rewards: &mut [f64; 1]) -> StepOutcome {
        let out = ep.step(cfg, act);
        rewards[0] = out.reward;
        out
    }

    fn check_config(_: &EnvConfig) -> Result<()> {
        Ok(())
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
    batch_api!(
        view: Single,
        envs: envs,
        buf: buf,
        env: "env",
        config: "",
        rows: "num_envs",
        obs: "num_envs × observation_dim",
        act: "num_envs × action_dim",
    );

    /// The batch over `envs`, its buffers zeroed.
    pub(crate) fn from_envs(envs: Envs) -> Self {
        let buf = Buffers::new::<Single>(&envs.shared.cfg, envs.slots.len());
        Self { envs, buf }
    }

    /// Observation entries per env.
    pub fn observation_dim(&self) -> usize {
        Single::obs_dim(self.config())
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
