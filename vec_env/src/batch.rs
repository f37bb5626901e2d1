//! The batch core of both vectorised envs: the output buffers of N envs × G agents
//! ([`Buffers`]), the chunked parallel step with Gymnasium's autoreset, and the reset
//! rows — generic over a [`View`] of an episode (G = 1: [`crate::VecEnv`]; G = 2, the
//! formation as two agents: [`crate::MultiAgentVecEnv`]). Monomorphised per view: no
//! dynamic dispatch and no allocation per step.

use colav_env::config::EnvConfig;
use colav_env::episode::{Episode, StepOutcome};
use serde::{Deserialize, Serialize};

use crate::envs::{cut, for_each_chunk, restart, Envs, Shared, Slot, Split};
use crate::{stats, Result, VecEnvError, STATS_LEN};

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

/// How a batch sees an episode: its G agents, what each observes and how one step of
/// the env rewards each.
pub(crate) trait View {
    /// Agents per env, G.
    const AGENTS: usize;
    /// Whether the batch keeps each agent's episode return.
    const RETURNS: bool;
    /// Each agent's reward of one agent step, G values.
    type Rewards: Default + AsRef<[f64]>;
    /// Observation entries per agent, D.
    fn obs_dim(cfg: &EnvConfig) -> usize;
    /// Action components per env (all its agents).
    fn act_dim(cfg: &EnvConfig) -> usize;
    /// Writes the G agents' observations (`G × D`) into `out`.
    fn observe(episode: &Episode, cfg: &EnvConfig, out: &mut [f32]);
    /// One agent step of the env with `action` (`act_dim` components), each agent's
    /// reward into `rewards`.
    fn step(
        episode: &mut Episode,
        cfg: &EnvConfig,
        action: &[f32],
        rewards: &mut Self::Rewards,
    ) -> StepOutcome;
    /// Checks that `cfg` suits the view (before the config itself is validated).
    fn check_config(cfg: &EnvConfig) -> Result<()>;
    /// The error of a NaN or infinite action `component` (within the env's action) of
    /// env `env`.
    fn action_not_finite(env: usize, component: usize, value: f32) -> VecEnvError;
}

/// Entries per env of each buffer of a view's batch.
#[derive(Debug, Clone, Copy)]
struct Layout {
    /// Observation entries, `G × D`.
    obs: usize,
    /// Agents, G (rewards, flags).
    agents: usize,
    /// Action components.
    act: usize,
    /// Returns kept: G, or 0 for a view that keeps none.
    returns: usize,
}

impl Layout {
    fn of<V: View>(cfg: &EnvConfig) -> Self {
        Self {
            obs: V::AGENTS * V::obs_dim(cfg),
            agents: V::AGENTS,
            act: V::act_dim(cfg),
            returns: if V::RETURNS { V::AGENTS } else { 0 },
        }
    }
}

/// The output buffers of N envs × G agents, row-major by env. A saved state
/// ([`crate::state`]) holds them, less the returns (only the single-agent env, which
/// keeps none, saves states).
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct Buffers {
    /// Observations, `N × G × D`.
    pub(crate) obs: Vec<f32>,
    /// Rewards of the last step, `N × G`.
    pub(crate) rewards: Vec<f32>,
    /// Terminated flags of the last step, `N × G`.
    pub(crate) terminated: Vec<bool>,
    /// Truncated flags of the last step, `N × G`.
    pub(crate) truncated: Vec<bool>,
    /// Final observations of episodes that ended in the last step (same-step mode),
    /// `N × G × D`.
    pub(crate) final_obs: Vec<f32>,
    /// True where an episode ended in the last step, `N`.
    pub(crate) has_final: Vec<bool>,
    /// Statistics of the episodes that ended, `N × STATS_LEN`, valid where `has_final`.
    pub(crate) stats: Vec<f64>,
    /// Each agent's return so far in the current episode, `N × G` (empty for a view
    /// without returns).
    #[serde(skip)]
    returns: Vec<f64>,
    /// Each agent's return of the episode that ended in the last step, `N × G` (empty
    /// for a view without returns), valid where `has_final`.
    #[serde(skip)]
    pub(crate) final_returns: Vec<f64>,
}

impl Buffers {
    /// Zeroed buffers for `n` envs of view `V`.
    pub(crate) fn new<V: View>(cfg: &EnvConfig, n: usize) -> Self {
        let l = Layout::of::<V>(cfg);
        Self {
            obs: vec![0.0; n * l.obs],
            rewards: vec![0.0; n * l.agents],
            terminated: vec![false; n * l.agents],
            truncated: vec![false; n * l.agents],
            final_obs: vec![0.0; n * l.obs],
            has_final: vec![false; n],
            stats: vec![0.0; n * STATS_LEN],
            returns: vec![0.0; n * l.returns],
            final_returns: vec![0.0; n * l.returns],
        }
    }

    /// Whether `other` has the sizes of these buffers.
    pub(crate) fn same_shape(&self, other: &Self) -> bool {
        self.obs.len() == other.obs.len()
            && self.rewards.len() == other.rewards.len()
            && self.terminated.len() == other.terminated.len()
            && self.truncated.len() == other.truncated.len()
            && self.final_obs.len() == other.final_obs.len()
            && self.has_final.len() == other.has_final.len()
            && self.stats.len() == other.stats.len()
            && self.returns.len() == other.returns.len()
            && self.final_returns.len() == other.final_returns.len()
    }

    /// Observes the envs selected by `mask` (all when `None`) afresh: observations
    /// written; rewards, flags and returns cleared.
    pub(crate) fn observe_rows<V: View>(&mut self, envs: &Envs, mask: Option<&[bool]>) {
        let cfg = &envs.shared.cfg;
        let mut rows = self.rows(Layout::of::<V>(cfg));
        for (i, slot) in envs.slots.iter().enumerate() {
            let row = rows.take_front(1);
            if mask.is_some_and(|m| !m[i]) {
                continue;
            }
            V::observe(&slot.episode, cfg, row.obs);
            row.rewards.fill(0.0);
            row.terminated.fill(false);
            row.truncated.fill(false);
            row.returns.fill(0.0);
            row.has_final[0] = false;
        }
    }

    /// The rows of every env.
    fn rows(&mut self, layout: Layout) -> Rows<'_> {
        Rows {
            layout,
            obs: &mut self.obs,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            final_obs: &mut self.final_obs,
            has_final: &mut self.has_final,
            stats: &mut self.stats,
            returns: &mut self.returns,
            final_returns: &mut self.final_returns,
        }
    }
}

/// Checks an action batch of view `V` for `n` envs (`n × act_dim`, row-major) without
/// stepping: its length, then that every component is finite.
pub(crate) fn validate_actions<V: View>(cfg: &EnvConfig, n: usize, actions: &[f32]) -> Result<()> {
    let dim = V::act_dim(cfg);
    let expected = n * dim;
    if actions.len() != expected {
        return Err(VecEnvError::ActionLength {
            got: actions.len(),
            expected,
            num_envs: n,
            dim,
        });
    }
    match actions.iter().position(|a| !a.is_finite()) {
        Some(k) => Err(V::action_not_finite(k / dim, k % dim, actions[k])),
        None => Ok(()),
    }
}

/// One agent step of every env of `envs` with `actions` (`num_envs × act_dim`), results
/// into `buf`, in parallel chunks. Validates the whole batch first: on error nothing is
/// stepped.
pub(crate) fn step<V: View>(envs: &mut Envs, buf: &mut Buffers, actions: &[f32]) -> Result<()> {
    validate_actions::<V>(&envs.shared.cfg, envs.slots.len(), actions)?;
    let chunk = Chunk {
        slots: &mut envs.slots,
        actions,
        rows: buf.rows(Layout::of::<V>(&envs.shared.cfg)),
    };
    let shared = &envs.shared;
    for_each_chunk(&envs.pool, chunk, |mut c| {
        for _ in 0..c.len() {
            step_env::<V>(shared, c.take_front(1));
        }
    });
    Ok(())
}

/// One env's step with autoreset (crate doc), writing its rows of the buffers.
fn step_env<V: View>(shared: &Shared, c: Chunk<'_>) {
    let (slot, r, cfg) = (&mut c.slots[0], c.rows, &shared.cfg);
    debug_assert_eq!(c.actions.len(), r.layout.act);
    r.has_final[0] = false;
    if slot.needs_reset && shared.autoreset == AutoresetMode::NextStep {
        slot.episode_index += 1;
        restart(shared, slot);
        V::observe(&slot.episode, cfg, r.obs);
        r.rewards.fill(0.0);
        r.terminated.fill(false);
        r.truncated.fill(false);
        r.returns.fill(0.0);
        return;
    }
    let mut per = V::Rewards::default();
    let out = V::step(&mut slot.episode, cfg, c.actions, &mut per);
    r.terminated.fill(out.terminated);
    r.truncated.fill(out.truncated);
    V::observe(&slot.episode, cfg, r.obs);
    if slot.needs_reset {
        // Disabled autoreset: the episode stays ended.
        r.rewards.fill(0.0);
        return;
    }
    for (rew, &p) in r.rewards.iter_mut().zip(per.as_ref()) {
        *rew = p as f32;
    }
    for (ret, &p) in r.returns.iter_mut().zip(per.as_ref()) {
        *ret += p;
    }
    if out.terminated || out.truncated {
        stats::write(r.stats, cfg, &slot.episode, &slot.policy, slot.kind);
        r.final_returns.copy_from_slice(r.returns);
        r.returns.fill(0.0);
        r.has_final[0] = true;
        slot.needs_reset = true;
        if shared.autoreset == AutoresetMode::SameStep {
            r.final_obs.copy_from_slice(r.obs);
            slot.episode_index += 1;
            restart(shared, slot);
            V::observe(&slot.episode, cfg, r.obs);
        }
    }
}

/// Consecutive envs' slots, actions and rows of the buffers: the work of one step task.
struct Chunk<'a> {
    slots: &'a mut [Slot],
    actions: &'a [f32],
    rows: Rows<'a>,
}

impl Split for Chunk<'_> {
    fn len(&self) -> usize {
        self.slots.len()
    }

    fn take_front(&mut self, k: usize) -> Self {
        let (actions, rest) = self.actions.split_at(k * self.rows.layout.act);
        self.actions = rest;
        Chunk {
            slots: cut(&mut self.slots, k),
            actions,
            rows: self.rows.take_front(k),
        }
    }
}

/// Consecutive envs' rows of every buffer.
struct Rows<'a> {
    layout: Layout,
    obs: &'a mut [f32],
    rewards: &'a mut [f32],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    final_obs: &'a mut [f32],
    has_final: &'a mut [bool],
    stats: &'a mut [f64],
    returns: &'a mut [f64],
    final_returns: &'a mut [f64],
}

impl Split for Rows<'_> {
    fn len(&self) -> usize {
        self.has_final.len()
    }

    fn take_front(&mut self, k: usize) -> Self {
        let l = self.layout;
        Rows {
            layout: l,
            obs: cut(&mut self.obs, k * l.obs),
            rewards: cut(&mut self.rewards, k * l.agents),
            terminated: cut(&mut self.terminated, k * l.agents),
            truncated: cut(&mut self.truncated, k * l.agents),
            final_obs: cut(&mut self.final_obs, k * l.obs),
            has_final: cut(&mut self.has_final, k),
            stats: cut(&mut self.stats, k * STATS_LEN),
            returns: cut(&mut self.returns, k * l.returns),
            final_returns: cut(&mut self.final_returns, k * l.returns),
        }
    }
}

/// The public methods both batch types share, defined once: the constructor, reset,
/// step, action check and the accessors of the set-up and buffers. `view` is the type's
/// [`View`]; `envs` the path of its [`Envs`] from `self` (whose `reset` restarts them),
/// `buf` its [`Buffers`] field; `env` what one row is called; `config` what the config
/// must be; `rows`, `obs` and `act` the shapes of a per-agent buffer, of the observations
/// and of an action batch. The type
/// provides `from_envs(Envs) -> Self`, which makes its buffers.
macro_rules! batch_api {
    (
        view: $view:ty,
        envs: $($envs:ident).+,
        buf: $buf:ident,
        env: $env:literal,
        config: $config:literal,
        rows: $rows:literal,
        obs: $obs:literal,
        act: $act:literal $(,)?
    ) => {
        #[doc = concat!(
            "`num_envs` ", $env, "s of `cfg`", $config, " with scenarios from `source`, \
             stepped on a dedicated pool of `num_threads` threads (≥ 1). Episodes start \
             seeded with 0; call `reset`."
        )]
        pub fn new(
            cfg: ::colav_env::config::EnvConfig,
            source: $crate::ScenarioSource,
            num_envs: usize,
            num_threads: usize,
            autoreset: $crate::AutoresetMode,
        ) -> $crate::Result<Self> {
            <$view as $crate::batch::View>::check_config(&cfg)?;
            let envs = $crate::envs::Envs::new(cfg, source, num_envs, num_threads, autoreset)?;
            Ok(Self::from_envs(envs))
        }

        #[doc = concat!(
            "Resets the ", $env, "s selected by `mask` (all when `None`): ", $env,
            " `i` gets the seed `seeds[i]` when a per-env list is given, else `seed + i` \
             when `seed` is given, else it continues its own episode sequence. Writes the \
             observations. Checks every argument first: on error nothing is reset."
        )]
        pub fn reset(
            &mut self,
            seed: Option<u64>,
            seeds: Option<&[u64]>,
            mask: Option<&[bool]>,
        ) -> $crate::Result<()> {
            self.$($envs).+.reset(seed, seeds, mask)?;
            self.$buf.observe_rows::<$view>(&self.$($envs).+, mask);
            Ok(())
        }

        #[doc = concat!("Checks an action batch (`", $act, "`, row-major) without stepping.")]
        pub fn validate_actions(&self, actions: &[f32]) -> $crate::Result<()> {
            let envs = &self.$($envs).+;
            $crate::batch::validate_actions::<$view>(&envs.shared.cfg, envs.slots.len(), actions)
        }

        #[doc = concat!(
            "One agent step of every ", $env, " with `actions` (`", $act, "`, row-major, \
             each in [−1, 1]; values outside are clipped). Validates the whole batch first: \
             on error nothing is stepped. Results are in the buffers (`observations` etc.)."
        )]
        pub fn step(&mut self, actions: &[f32]) -> $crate::Result<()> {
            $crate::batch::step::<$view>(&mut self.$($envs).+, &mut self.$buf, actions)
        }

        /// Action components per env (all its agents).
        pub fn action_dim(&self) -> usize {
            <$view as $crate::batch::View>::act_dim(self.config())
        }
        #[doc = concat!("Number of ", $env, "s.")]
        pub fn num_envs(&self) -> usize {
            self.$($envs).+.slots.len()
        }
        /// The configuration.
        pub fn config(&self) -> &::colav_env::config::EnvConfig {
            &self.$($envs).+.shared.cfg
        }
        /// The autoreset mode.
        pub fn autoreset_mode(&self) -> $crate::AutoresetMode {
            self.$($envs).+.shared.autoreset
        }
        /// Threads of the pool.
        pub fn num_threads(&self) -> usize {
            self.$($envs).+.pool.current_num_threads()
        }
        #[doc = concat!(
            "The episode of ", $env, " `i` (read-only: rendering, trajectories, tests)."
        )]
        pub fn episode(&self, i: usize) -> &::colav_env::episode::Episode {
            &self.$($envs).+.slots[i].episode
        }
        #[doc = concat!("Observations, `", $obs, "`.")]
        pub fn observations(&self) -> &[f32] {
            &self.$buf.obs
        }
        #[doc = concat!("Rewards of the last step, `", $rows, "`.")]
        pub fn rewards(&self) -> &[f32] {
            &self.$buf.rewards
        }
        #[doc = concat!("Terminated flags of the last step, `", $rows, "`.")]
        pub fn terminated(&self) -> &[bool] {
            &self.$buf.terminated
        }
        #[doc = concat!("Truncated flags of the last step, `", $rows, "`.")]
        pub fn truncated(&self) -> &[bool] {
            &self.$buf.truncated
        }
        #[doc = concat!(
            "Final observations of episodes that ended in the last step, `", $obs,
            "` (same-step mode; in next-step mode the ending step's observation is itself \
             the final one)."
        )]
        pub fn final_observations(&self) -> &[f32] {
            &self.$buf.final_obs
        }
        #[doc = concat!(
            "True where the episode of a ", $env,
            " ended in the last step and its statistics are in `stats`, `num_envs`."
        )]
        pub fn has_final(&self) -> &[bool] {
            &self.$buf.has_final
        }
        /// Episode statistics, `num_envs × STATS_LEN` (columns [`stats::COLUMNS`]), valid
        /// where `has_final`.
        ///
        /// [`stats::COLUMNS`]: crate::stats::COLUMNS
        pub fn stats(&self) -> &[f64] {
            &self.$buf.stats
        }
    };
}
pub(crate) use batch_api;
