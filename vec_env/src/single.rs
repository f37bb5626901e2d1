//! The single-agent batch [`VecEnv`]: the [`Batch`] with one agent per env, which observes
//! and acts for the whole formation ([`Episode::observe`], [`Episode::step`]).

use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, observation_dim, Episode, StepOutcome};

use crate::batch::{sealed, Batch, View};
use crate::error::{Result, VecEnvError};

/// The single-agent view: one agent, the formation's observation and joint action.
#[derive(Debug, Clone, Copy)]
pub struct SingleAgent;

impl sealed::Sealed for SingleAgent {}

impl View for SingleAgent {
    const AGENTS: usize = 1;
    const RETURNS: bool = false;
    const STATES: bool = false;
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

/// N episodes stepped in parallel into contiguous buffers, one agent per env: the
/// [`Batch`] methods with G = 1 and D = [`VecEnv::observation_dim`]; saved states in
/// [`crate::state`].
pub type VecEnv = Batch<SingleAgent>;

impl VecEnv {
    /// Observation entries per env, D.
    pub fn observation_dim(&self) -> usize {
        SingleAgent::obs_dim(self.config())
    }
}
