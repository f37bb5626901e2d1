//! The batch of N envs × G agents, [`Batch`], generic over a [`View`] of an episode (G = 1:
//! [`VecEnv`](crate::VecEnv); G = 2, the formation as two agents:
//! [`MultiAgentVecEnv`](crate::MultiAgentVecEnv)): its output buffers ([`Buffers`]), the
//! chunked parallel step with Gymnasium's autoreset, the reset rows and the reference
//! actions. Monomorphised per view: no dynamic dispatch and no allocation per step.
//! [`BatchEnv`] is either batch as a trait object, for code that drives both alike.

use std::any::Any;
use std::marker::PhantomData;
use std::ops::Range;

use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::{observation_dim, Episode, StepOutcome};
use colav_env::scenario::sampler::EncounterKind;
use serde::{Deserialize, Serialize};

use crate::envs::{
    check_range, cut, for_each_chunk, reserve, restart, AutoresetMode, Envs, Shared, Slot, Split,
};
use crate::error::{Result, VecEnvError};
use crate::source::ScenarioSource;
use crate::stats::{self, STATS_LEN};

/// Keeps [`View`] implemented by this crate's views only.
pub(crate) mod sealed {
    /// A type of this crate that may be a [`View`](super::View).
    pub trait Sealed {}
}

/// How a batch sees an episode: its G agents, what each observes and how one step of
/// the env rewards each. Implemented by [`SingleAgent`](crate::SingleAgent) and
/// [`MultiAgent`](crate::MultiAgent) (sealed: the batch relies on what they write).
pub trait View: sealed::Sealed + 'static {
    /// Agents per env, G.
    const AGENTS: usize;
    /// Whether the batch keeps each agent's episode return.
    const RETURNS: bool;
    /// Whether the batch has a buffer for each env's global state (the single-agent
    /// observation of the formation).
    const STATES: bool;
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
    /// Global state entries: the single-agent observation's, or 0 for a view without
    /// states.
    states: usize,
}

impl Layout {
    fn of<V: View>(cfg: &EnvConfig) -> Self {
        Self {
            obs: V::AGENTS * V::obs_dim(cfg),
            agents: V::AGENTS,
            act: V::act_dim(cfg),
            returns: if V::RETURNS { V::AGENTS } else { 0 },
            states: if V::STATES { observation_dim(cfg) } else { 0 },
        }
    }
}

/// The output buffers of N envs × G agents, row-major by env. A saved state
/// ([`crate::state`]) holds them, less the global states (written on demand).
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
    returns: Vec<f64>,
    /// Each agent's return of the episode that ended in the last step, `N × G` (empty
    /// for a view without returns), valid where `has_final`.
    pub(crate) final_returns: Vec<f64>,
    /// Each env's global state, `N × observation_dim`, written on demand (empty for a
    /// view without states).
    #[serde(skip)]
    pub(crate) states: Vec<f32>,
}

impl Buffers {
    /// Zeroed buffers for `n` envs of view `V`; each allocated with `try_reserve`
    /// ([`VecEnvError::Memory`] when it does not fit).
    fn new<V: View>(cfg: &EnvConfig, n: usize) -> Result<Self> {
        let l = Layout::of::<V>(cfg);
        Ok(Self {
            obs: zeroed(n, l.obs, "observations")?,
            rewards: zeroed(n, l.agents, "rewards")?,
            terminated: zeroed(n, l.agents, "terminated flags")?,
            truncated: zeroed(n, l.agents, "truncated flags")?,
            final_obs: zeroed(n, l.obs, "final observations")?,
            has_final: zeroed(n, 1, "has_final flags")?,
            stats: zeroed(n, STATS_LEN, "statistics")?,
            returns: zeroed(n, l.returns, "returns")?,
            final_returns: zeroed(n, l.returns, "final returns")?,
            states: zeroed(n, l.states, "global states")?,
        })
    }

    /// Checks restored buffers (a saved state's, [`crate::state`]) against `current`,
    /// this batch's: the size of each saved buffer, finite observations, rewards and
    /// returns (what the step writes is finite: the episode ends on a numerical failure
    /// before a non-finite number reaches them), and the G flags of an env equal (it
    /// ends as one). The error names the buffer and the entry.
    pub(crate) fn check_against(&self, current: &Self) -> std::result::Result<(), String> {
        let sizes = [
            ("observations", self.obs.len(), current.obs.len()),
            ("rewards", self.rewards.len(), current.rewards.len()),
            (
                "terminated",
                self.terminated.len(),
                current.terminated.len(),
            ),
            ("truncated", self.truncated.len(), current.truncated.len()),
            (
                "final observations",
                self.final_obs.len(),
                current.final_obs.len(),
            ),
            ("has_final", self.has_final.len(), current.has_final.len()),
            ("stats", self.stats.len(), current.stats.len()),
            ("returns", self.returns.len(), current.returns.len()),
            (
                "final returns",
                self.final_returns.len(),
                current.final_returns.len(),
            ),
        ];
        for (what, got, expected) in sizes {
            if got != expected {
                return Err(format!("{what} has {got} entries, expected {expected}"));
            }
        }
        let f32s = [
            ("observations", &self.obs),
            ("rewards", &self.rewards),
            ("final observations", &self.final_obs),
        ];
        for (what, v) in f32s {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("{what}[{k}] is {}, expected a finite number", v[k]));
            }
        }
        for (what, v) in [
            ("returns", &self.returns),
            ("final returns", &self.final_returns),
        ] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("{what}[{k}] is {}, expected a finite number", v[k]));
            }
        }
        let g = self.terminated.len() / self.has_final.len().max(1);
        for (what, flags) in [
            ("terminated", &self.terminated),
            ("truncated", &self.truncated),
        ] {
            if let Some(i) = flags
                .chunks(g.max(1))
                .position(|r| r.iter().any(|&f| f != r[0]))
            {
                return Err(format!(
                    "the {what} flags of env {i} differ between its agents (an env ends as one)"
                ));
            }
        }
        Ok(())
    }

    /// Observes the envs of `range` selected by `mask` (all when `None`) afresh:
    /// observations written; rewards, flags and returns cleared.
    fn observe_rows<V: View>(&mut self, envs: &Envs, mask: Option<&[bool]>, range: Range<usize>) {
        let cfg = &envs.shared.cfg;
        let mut rows = self.rows(Layout::of::<V>(cfg));
        rows.take_front(range.start);
        for (i, slot) in envs
            .slots
            .iter()
            .enumerate()
            .take(range.end)
            .skip(range.start)
        {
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

/// `n × per_env` default values (zeros, false), allocated with `try_reserve`
/// ([`reserve`]).
fn zeroed<T: Default + Clone>(n: usize, per_env: usize, what: &'static str) -> Result<Vec<T>> {
    let len = n.checked_mul(per_env).ok_or(VecEnvError::Memory {
        what,
        bytes: usize::MAX,
        num_envs: n,
        per_env: per_env * std::mem::size_of::<T>(),
    })?;
    let mut v = Vec::new();
    reserve(&mut v, len, n, what)?;
    v.resize(len, T::default());
    Ok(v)
}

/// Checks an action batch of view `V` for `n` envs (`n × act_dim`, row-major) without
/// stepping: its length, then that every component is finite.
fn validate_actions<V: View>(cfg: &EnvConfig, n: usize, actions: &[f32]) -> Result<()> {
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

/// One agent step of the envs `range` of `envs` with their rows of `actions` (the whole
/// batch's, `num_envs × act_dim`), results into their rows of `buf`, in parallel chunks.
/// Validates the whole action batch and the range first: on error nothing is stepped.
fn step<V: View>(
    envs: &mut Envs,
    buf: &mut Buffers,
    actions: &[f32],
    range: Range<usize>,
) -> Result<()> {
    validate_actions::<V>(&envs.shared.cfg, envs.slots.len(), actions)?;
    check_range(&range, envs.slots.len())?;
    let mut all = Chunk {
        slots: &mut envs.slots,
        actions,
        rows: buf.rows(Layout::of::<V>(&envs.shared.cfg)),
    };
    all.take_front(range.start);
    let chunk = all.take_front(range.len());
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

/// Consecutive envs' slots beside their rows of the reference actions.
struct Actions<'a> {
    slots: &'a mut [Slot],
    out: &'a mut [f32],
    /// Action components per env.
    dim: usize,
}

impl Split for Actions<'_> {
    fn len(&self) -> usize {
        self.slots.len()
    }

    fn take_front(&mut self, k: usize) -> Self {
        Actions {
            slots: cut(&mut self.slots, k),
            out: cut(&mut self.out, k * self.dim),
            dim: self.dim,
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

/// N envs of G agents each, seen through the view `V`, stepped in parallel into
/// contiguous buffers: [`VecEnv`](crate::VecEnv) (`Batch<SingleAgent>`, G = 1) and
/// [`MultiAgentVecEnv`](crate::MultiAgentVecEnv) (`Batch<MultiAgent>`, N formations ×
/// G = 2 agents). The methods here are the same for both; the shapes they name use
/// N = `num_envs`, G = [`View::AGENTS`] and D = the view's observation entries per agent
/// (`observation_dim` of a `VecEnv`, `agent_observation_dim` of a `MultiAgentVecEnv`).
/// Every buffer is row-major by env. For G = 1 the agent axis is just 1: the rewards are
/// `N` values, the observations `N × D`.
pub struct Batch<V: View> {
    /// The slots, the pool and the set-up.
    pub(crate) envs: Envs,
    /// The output buffers.
    pub(crate) buf: Buffers,
    view: PhantomData<fn() -> V>,
}

impl<V: View> Batch<V> {
    /// `num_envs` envs of `cfg` with scenarios from `source`, stepped on a dedicated pool
    /// of `num_threads` threads (≥ 1). `cfg` must suit the view (a `MultiAgentVecEnv`:
    /// two vessels at the vessel or actuator level,
    /// [`check_agent_config`](colav_env::episode::agents::check_agent_config)). Env `i`
    /// starts the first episode of seed `i` (as after `reset(Some(0), …)`), observed.
    /// The same as [`Batch::builder`] with every env added at once.
    pub fn new(
        cfg: EnvConfig,
        source: ScenarioSource,
        num_envs: usize,
        num_threads: usize,
        autoreset: AutoresetMode,
    ) -> Result<Self> {
        let mut b = Self::builder(cfg, source, num_envs, num_threads, autoreset)?;
        b.add(num_envs);
        Ok(b.finish())
    }

    /// The batch of [`Batch::new`], built in pieces: the arguments are checked and every
    /// buffer sized by `num_envs` reserved now (an error here, before the long part);
    /// [`BatchBuilder::add`] then builds the envs a few at a time (the binding answers
    /// Ctrl-C between pieces of a batch of 10⁶ envs, which takes minutes) and
    /// [`BatchBuilder::finish`] returns the batch, the same however it was cut.
    pub fn builder(
        cfg: EnvConfig,
        source: ScenarioSource,
        num_envs: usize,
        num_threads: usize,
        autoreset: AutoresetMode,
    ) -> Result<BatchBuilder<V>> {
        V::check_config(&cfg)?;
        let envs = Envs::begin(cfg, source, num_envs, num_threads, autoreset, V::AGENTS)?;
        let mut buf = Buffers::new::<V>(&envs.shared.cfg, num_envs)?;
        envs.probe_heap(num_envs)?;
        buf.observe_rows::<V>(&envs, None, 0..1);
        Ok(BatchBuilder {
            batch: Self {
                envs,
                buf,
                view: PhantomData,
            },
            num_envs,
        })
    }

    /// Resets the envs selected by `mask` (all when `None`): env `i` gets the seed
    /// `seeds[i]` when a per-env list is given, else `seed + i` when `seed` is given, else
    /// it continues its own episode sequence. Writes the observations of the reset envs
    /// and clears their rewards and flags. Checks every argument first: on error nothing
    /// is reset.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
    ) -> Result<()> {
        self.reset_range(seed, seeds, mask, 0..self.num_envs())
    }

    /// [`Batch::reset`] of the envs of `range` only (env indices; `seeds` and `mask`
    /// are still the whole batch's, indexed by env), the others untouched: resetting
    /// consecutive ranges that cover the batch is the same as one `reset`, bit for bit
    /// (the binding resets a large batch so, to answer Ctrl-C between ranges). A range
    /// beyond `num_envs` is an error, and nothing is reset.
    pub fn reset_range(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
        range: Range<usize>,
    ) -> Result<()> {
        self.envs.reset(seed, seeds, mask, range.clone())?;
        self.buf.observe_rows::<V>(&self.envs, mask, range);
        Ok(())
    }

    /// Checks an action batch (`N × action_dim`, row-major) without stepping: its length,
    /// then that every component is finite (the error names the env and the component,
    /// and of a `MultiAgentVecEnv` the agent).
    pub fn validate_actions(&self, actions: &[f32]) -> Result<()> {
        validate_actions::<V>(self.config(), self.num_envs(), actions)
    }

    /// One agent step of every env with `actions` (`N × action_dim`, row-major, each in
    /// [−1, 1]; values outside are clipped), with autoreset (crate doc). Validates the
    /// whole batch first ([`Batch::validate_actions`]): on error nothing is stepped.
    /// Results are in the buffers ([`Batch::observations`] etc.).
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        self.step_range(actions, 0..self.num_envs())
    }

    /// [`Batch::step`] of the envs of `range` only (env indices), with their rows of
    /// `actions` (still the whole batch, `N × action_dim`, all validated), results into
    /// their rows of the buffers; the other envs and rows are untouched. Env steps are
    /// independent, so stepping consecutive ranges that cover the batch is the same as
    /// one `step`, bit for bit, for any ranges and thread count (the binding steps a
    /// long batch so, to answer Ctrl-C between ranges). A range beyond `num_envs` is an
    /// error, and nothing is stepped.
    pub fn step_range(&mut self, actions: &[f32], range: Range<usize>) -> Result<()> {
        step::<V>(&mut self.envs, &mut self.buf, actions, range)
    }

    /// The reference policy's action for every env's current state, `N × action_dim`
    /// into `out`, computed in parallel (of a `MultiAgentVecEnv`: `N × 2 × 2`, each
    /// agent's part of the single-agent vessel- or actuator-level action). Envs waiting
    /// for a next-step reset get zeros (their action is ignored).
    pub fn reference_actions(&mut self, out: &mut [f32]) -> Result<()> {
        self.reference_actions_range(out, 0..self.num_envs())
    }

    /// [`Batch::reference_actions`] of the envs of `range` only, into `out` (their rows
    /// only, `range.len() × action_dim`): the pieces of a long call (the binding's, to
    /// answer Ctrl-C between them) are the one-call actions.
    pub fn reference_actions_range(&mut self, out: &mut [f32], range: Range<usize>) -> Result<()> {
        let a = self.action_dim();
        check_range(&range, self.num_envs())?;
        if out.len() != range.len() * a {
            return Err(VecEnvError::ActionLength {
                got: out.len(),
                expected: range.len() * a,
                num_envs: range.len(),
                dim: a,
            });
        }
        let cfg = &self.envs.shared.cfg;
        let rows = Actions {
            slots: &mut self.envs.slots[range],
            out,
            dim: a,
        };
        for_each_chunk(&self.envs.pool, rows, |rows| {
            for (slot, o) in rows.slots.iter_mut().zip(rows.out.chunks_mut(a)) {
                if slot.needs_reset || slot.episode.is_done() {
                    o.fill(0.0);
                } else {
                    slot.policy.act(cfg, &slot.episode, o);
                }
            }
        });
        Ok(())
    }

    /// Action components per env (all its agents).
    pub fn action_dim(&self) -> usize {
        V::act_dim(self.config())
    }
    /// Number of envs, N.
    pub fn num_envs(&self) -> usize {
        self.envs.slots.len()
    }
    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.envs.shared.cfg
    }
    /// The autoreset mode.
    pub fn autoreset_mode(&self) -> AutoresetMode {
        self.envs.shared.autoreset
    }
    /// Threads of the pool.
    pub fn num_threads(&self) -> usize {
        self.envs.pool.current_num_threads()
    }
    /// The episode of env `i` (read-only: rendering, trajectories, tests).
    pub fn episode(&self, i: usize) -> &Episode {
        &self.envs.slots[i].episode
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
    /// Observations, `N × G × D`.
    pub fn observations(&self) -> &[f32] {
        &self.buf.obs
    }
    /// Rewards of the last step, `N × G`.
    pub fn rewards(&self) -> &[f32] {
        &self.buf.rewards
    }
    /// Terminated flags of the last step, `N × G` (the G flags of an env are equal: it
    /// ends as one).
    pub fn terminated(&self) -> &[bool] {
        &self.buf.terminated
    }
    /// Truncated flags of the last step, `N × G`.
    pub fn truncated(&self) -> &[bool] {
        &self.buf.truncated
    }
    /// Final observations of episodes that ended in the last step, `N × G × D` (same-step
    /// mode; in next-step mode the ending step's observation is itself the final one).
    pub fn final_observations(&self) -> &[f32] {
        &self.buf.final_obs
    }
    /// True where an env's episode ended in the last step and its statistics are in
    /// [`Batch::stats`], `N`.
    pub fn has_final(&self) -> &[bool] {
        &self.buf.has_final
    }
    /// Episode statistics, `N × STATS_LEN` (columns [`stats::COLUMNS`]; the formation's
    /// row in either batch), valid where `has_final`.
    pub fn stats(&self) -> &[f64] {
        &self.buf.stats
    }

    /// Bytes of state per env: episode, policy and scenario buffer, with the heap parts
    /// each owns alone (a fixed scenario's shared waypoints are [`Batch::shared_bytes`]).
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

/// A [`Batch`] being built ([`Batch::builder`]): its set-up checked, its buffers
/// reserved, its first envs built.
pub struct BatchBuilder<V: View> {
    /// The batch so far: `envs.slots` holds the envs built, the buffers are full size.
    batch: Batch<V>,
    /// The envs it will have.
    num_envs: usize,
}

impl<V: View> BatchBuilder<V> {
    /// The envs the batch will have.
    pub fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Action components per env ([`Batch::action_dim`]).
    pub fn action_dim(&self) -> usize {
        self.batch.action_dim()
    }

    /// The envs built so far.
    pub fn built(&self) -> usize {
        self.batch.envs.slots.len()
    }

    /// Builds (and observes) the next `k` envs, or the rest when fewer are left.
    pub fn add(&mut self, k: usize) {
        let from = self.built();
        let to = from + k.min(self.num_envs - from);
        let b = &mut self.batch;
        b.envs.add_slots(to - from);
        b.buf.observe_rows::<V>(&b.envs, None, from..to);
    }

    /// The batch, with the envs not yet built added.
    pub fn finish(mut self) -> Batch<V> {
        self.add(self.num_envs);
        self.batch
    }
}

/// Either batch, [`VecEnv`](crate::VecEnv) or [`MultiAgentVecEnv`](crate::MultiAgentVecEnv),
/// as a trait object: for code that drives both alike through a `&mut dyn BatchEnv` (the
/// Python binding's common base class, the throughput benchmark, the allocation test).
/// Each method is the [`Batch`] method of the same name, documented there;
/// [`BatchEnv::as_any_mut`] recovers the concrete batch.
pub trait BatchEnv: Send {
    /// [`Batch::reset`].
    fn reset(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
    ) -> Result<()>;
    /// [`Batch::reset_range`].
    fn reset_range(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
        range: Range<usize>,
    ) -> Result<()>;
    /// [`Batch::validate_actions`].
    fn validate_actions(&self, actions: &[f32]) -> Result<()>;
    /// [`Batch::step`].
    fn step(&mut self, actions: &[f32]) -> Result<()>;
    /// [`Batch::step_range`].
    fn step_range(&mut self, actions: &[f32], range: Range<usize>) -> Result<()>;
    /// [`Batch::reference_actions`].
    fn reference_actions(&mut self, out: &mut [f32]) -> Result<()>;
    /// [`Batch::reference_actions_range`].
    fn reference_actions_range(&mut self, out: &mut [f32], range: Range<usize>) -> Result<()>;
    /// [`Batch::action_dim`].
    fn action_dim(&self) -> usize;
    /// [`Batch::num_envs`].
    fn num_envs(&self) -> usize;
    /// [`Batch::config`].
    fn config(&self) -> &EnvConfig;
    /// [`Batch::autoreset_mode`].
    fn autoreset_mode(&self) -> AutoresetMode;
    /// [`Batch::num_threads`].
    fn num_threads(&self) -> usize;
    /// [`Batch::episode`].
    fn episode(&self, i: usize) -> &Episode;
    /// [`Batch::policy`].
    fn policy(&self, i: usize) -> &CaaNsbPolicy;
    /// [`Batch::seed`].
    fn seed(&self, i: usize) -> u64;
    /// [`Batch::observations`].
    fn observations(&self) -> &[f32];
    /// [`Batch::rewards`].
    fn rewards(&self) -> &[f32];
    /// [`Batch::terminated`].
    fn terminated(&self) -> &[bool];
    /// [`Batch::truncated`].
    fn truncated(&self) -> &[bool];
    /// [`Batch::final_observations`].
    fn final_observations(&self) -> &[f32];
    /// [`Batch::has_final`].
    fn has_final(&self) -> &[bool];
    /// [`Batch::stats`].
    fn stats(&self) -> &[f64];
    /// The concrete batch, to downcast: `b.as_any_mut().downcast_mut::<VecEnv>()`.
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<V: View> BatchEnv for Batch<V> {
    fn reset(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
    ) -> Result<()> {
        Batch::reset(self, seed, seeds, mask)
    }
    fn reset_range(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
        range: Range<usize>,
    ) -> Result<()> {
        Batch::reset_range(self, seed, seeds, mask, range)
    }
    fn validate_actions(&self, actions: &[f32]) -> Result<()> {
        Batch::validate_actions(self, actions)
    }
    fn step(&mut self, actions: &[f32]) -> Result<()> {
        Batch::step(self, actions)
    }
    fn step_range(&mut self, actions: &[f32], range: Range<usize>) -> Result<()> {
        Batch::step_range(self, actions, range)
    }
    fn reference_actions(&mut self, out: &mut [f32]) -> Result<()> {
        Batch::reference_actions(self, out)
    }
    fn reference_actions_range(&mut self, out: &mut [f32], range: Range<usize>) -> Result<()> {
        Batch::reference_actions_range(self, out, range)
    }
    fn action_dim(&self) -> usize {
        Batch::action_dim(self)
    }
    fn num_envs(&self) -> usize {
        Batch::num_envs(self)
    }
    fn config(&self) -> &EnvConfig {
        Batch::config(self)
    }
    fn autoreset_mode(&self) -> AutoresetMode {
        Batch::autoreset_mode(self)
    }
    fn num_threads(&self) -> usize {
        Batch::num_threads(self)
    }
    fn episode(&self, i: usize) -> &Episode {
        Batch::episode(self, i)
    }
    fn policy(&self, i: usize) -> &CaaNsbPolicy {
        Batch::policy(self, i)
    }
    fn seed(&self, i: usize) -> u64 {
        Batch::seed(self, i)
    }
    fn observations(&self) -> &[f32] {
        Batch::observations(self)
    }
    fn rewards(&self) -> &[f32] {
        Batch::rewards(self)
    }
    fn terminated(&self) -> &[bool] {
        Batch::terminated(self)
    }
    fn truncated(&self) -> &[bool] {
        Batch::truncated(self)
    }
    fn final_observations(&self) -> &[f32] {
        Batch::final_observations(self)
    }
    fn has_final(&self) -> &[bool] {
        Batch::has_final(self)
    }
    fn stats(&self) -> &[f64] {
        Batch::stats(self)
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
