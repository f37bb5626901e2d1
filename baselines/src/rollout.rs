//! One encounter run to its end with the reference policy, outside any vector env: the
//! unit of the collision tables (by sampled kind) and of the avoidability check.
//!
//! Encounter `j` of a run seeded `S` is the first episode of env `S + j`:
//! `episode_rng(S + j, 0, 0)` draws the scenario from the sampler and the episode goes on
//! with the same generator — exactly what the vector env's `reset(seed = S)` runs in its
//! env `j`, so a row here is the row of `colavgym bench`/`demo` with the same seed.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{Collision, Episode, EpisodeMetrics};
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::{episode_rng, EpisodeRng, Result};

use crate::mode::CaaParams;
use crate::policy::CaaNsbPolicy;

/// A sampled encounter: its seed, the kind the sampler drew, the scenario and the RNG the
/// episode continues with.
#[derive(Debug, Clone)]
pub struct SampledEncounter {
    /// Env seed (`S + j`).
    pub seed: u64,
    /// Kind drawn by the sampler (not the evaluator's classification).
    pub kind: EncounterKind,
    /// The scenario.
    pub spec: ScenarioSpec,
    /// The generator after sampling, which the episode owns from then on.
    pub rng: EpisodeRng,
}

/// Draws the encounter of env seed `seed` (episode 0), as the vector env does.
pub fn sample_encounter(cfg: &EnvConfig, sampler: &SamplerParams, seed: u64) -> SampledEncounter {
    let mut rng = episode_rng(seed, 0, 0);
    // The draws of `sample_into`, as a spec (the vector env's env `seed` starts from it).
    let (kind, mut spec) = sampler.sample(&mut rng);
    spec.num_vessels = cfg.num_vessels;
    SampledEncounter {
        seed,
        kind,
        spec,
        rng,
    }
}

/// What one run ended with.
#[derive(Debug, Clone, Copy)]
pub struct RunSummary {
    /// The episode's metrics at its end.
    pub metrics: EpisodeMetrics,
    /// The reference policy met an obstacle for which Assumption 5.1 fails.
    pub beyond_caa: bool,
    /// Time in collision-avoidance or critical mode \[s\].
    pub time_in_ca: f64,
    /// Encounters the independent COLREGs referee scored, and how many of them it found
    /// in violation ([`Episode::colregs_summary`]).
    pub colregs: (usize, usize),
}

impl RunSummary {
    /// True when the episode ended in a collision with an obstacle (hull or sweep).
    pub fn obstacle_collision(&self) -> bool {
        matches!(
            self.metrics.collision,
            Collision::Hull { .. } | Collision::Sweep { .. }
        )
    }
}

/// A guidance-level action source for [`run_episode`]: given the episode and the
/// reference policy's own action (already computed, so the policy's state advances
/// whatever acts), it may replace the action.
pub trait Override {
    /// Writes the action to apply into `action` (holding the reference action on entry).
    fn apply(&mut self, cfg: &EnvConfig, ep: &Episode, action: &mut [f32]);
}

/// No override: the reference policy acts.
pub struct Reference;

impl Override for Reference {
    fn apply(&mut self, _cfg: &EnvConfig, _ep: &Episode, _action: &mut [f32]) {}
}

/// Runs `spec` from `rng` to its end at the `guidance` level with the reference policy
/// tuned by `params`, its actions passed through `over`. Errors only on an invalid
/// scenario.
pub fn run_episode(
    cfg: &EnvConfig,
    spec: &ScenarioSpec,
    rng: EpisodeRng,
    params: CaaParams,
    over: &mut impl Override,
) -> Result<RunSummary> {
    let cfg = EnvConfig {
        action_level: ActionLevel::Guidance,
        ..cfg.clone()
    };
    let mut ep = Episode::new(&cfg, &Scenario::new(spec, &cfg)?, rng);
    let mut policy = CaaNsbPolicy::with_params(params, &cfg, &ep);
    Ok(run_to_end(&cfg, &mut ep, &mut policy, over))
}

/// Continues `ep` (a run of a guidance-level `cfg`, possibly part-way) to its end with
/// `policy` acting and its actions passed through `over`: the loop of [`run_episode`],
/// for callers that start from a snapshot (the avoidability check clones an episode and
/// its policy at the moment a manoeuvre starts).
pub fn run_to_end(
    cfg: &EnvConfig,
    ep: &mut Episode,
    policy: &mut CaaNsbPolicy,
    over: &mut impl Override,
) -> RunSummary {
    debug_assert_eq!(cfg.action_level, ActionLevel::Guidance);
    let mut action = [0f32; 2];
    while !ep.is_done() {
        policy.act(cfg, ep, &mut action);
        over.apply(cfg, ep, &mut action);
        ep.step(cfg, &action);
    }
    RunSummary {
        metrics: *ep.metrics(),
        beyond_caa: policy.saw_unavoidable(),
        time_in_ca: policy.time_in_ca_mode(),
        colregs: {
            let (_, n, bad) = ep.colregs_summary(cfg);
            (n, bad)
        },
    }
}

/// Runs `f` over `items` on `threads` scoped threads (interleaved split), results in
/// input order; deterministic whatever the thread count, since every item is
/// independent.
pub fn par_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let threads = threads.clamp(1, items.len().max(1));
    let mut parts: Vec<Vec<(usize, R)>> = Vec::new();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                let f = &f;
                s.spawn(move || {
                    (k..items.len())
                        .step_by(threads)
                        .map(|i| (i, f(&items[i])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        parts = handles
            .into_iter()
            .map(|h| h.join().expect("worker panicked"))
            .collect();
    });
    let mut all: Vec<(usize, R)> = parts.into_iter().flatten().collect();
    all.sort_by_key(|(i, _)| *i);
    all.into_iter().map(|(_, r)| r).collect()
}
