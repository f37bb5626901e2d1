//! Contract tests of colav-vec-env (design spec §7.6, issue 5).
//!
//! **Results are bit-identical for 1, 2 and N threads and for any batch split.** Env `i`
//! of a batch seeded with `s` (or given `seeds[i]`) runs its `k`-th episode from
//! `episode_rng(s + i, 0, k)`: the sampler draws the scenario from that RNG and the episode
//! continues with the same RNG (`Episode::reset`). Episodes share nothing, so:
//! - the same seed and actions give the same observations, rewards, flags and statistics,
//!   bit for bit, whatever the pool size and however the batch is cut into chunks;
//! - a batch equals any split of it into smaller batches with the same per-env seeds;
//! - env `i` equals a single [`Episode`] driven by hand with the same seed (the *align*
//!   property), across autoresets, in every autoreset mode;
//! - `reference_actions` equals [`CaaNsbPolicy::act`] on those single episodes.
//!
//! The other half of the contract: a bad action batch (wrong length, NaN, ±∞) is an error
//! naming the env and the component, and nothing is stepped; statistics rows equal the
//! statistics table (`stats::COLUMNS`) read off the hand-driven episode. Floats are always compared by their bits, never within a
//! tolerance.

use colav_baselines::mode::CaaParams;
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::{episode_rng, EpisodeRng};
use colav_vec_env::stats::{self, STAT_NAMES};
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv, VecEnvError, STATS_LEN};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::{random_actions, short_sampler};

const MODES: [AutoresetMode; 3] = [
    AutoresetMode::NextStep,
    AutoresetMode::SameStep,
    AutoresetMode::Disabled,
];

fn cfg() -> EnvConfig {
    EnvConfig::default()
}

fn make(n: usize, threads: usize, mode: AutoresetMode) -> VecEnv {
    VecEnv::new(
        cfg(),
        ScenarioSource::Sampler(short_sampler()),
        n,
        threads,
        mode,
    )
    .unwrap()
}

fn bits32(x: &[f32]) -> Vec<u32> {
    x.iter().map(|v| v.to_bits()).collect()
}

fn bits64(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Panics naming the first index where `a` and `b` differ.
fn assert_same<T: PartialEq + std::fmt::Debug>(what: &str, a: &[T], b: &[T]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    if let Some(i) = a.iter().zip(b).position(|(x, y)| x != y) {
        panic!(
            "{what}: first difference at index {i}: {:?} vs {:?}",
            a[i], b[i]
        );
    }
}

/// Every output buffer of a batch, as bits.
#[derive(Debug, PartialEq)]
struct Buffers {
    obs: Vec<u32>,
    rewards: Vec<u32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    final_obs: Vec<u32>,
    has_final: Vec<bool>,
    stats: Vec<u64>,
}

fn buffers(v: &VecEnv) -> Buffers {
    Buffers {
        obs: bits32(v.observations()),
        rewards: bits32(v.rewards()),
        terminated: v.terminated().to_vec(),
        truncated: v.truncated().to_vec(),
        final_obs: bits32(v.final_observations()),
        has_final: v.has_final().to_vec(),
        stats: bits64(v.stats()),
    }
}

fn assert_same_buffers(ctx: &str, a: &Buffers, b: &Buffers) {
    assert_same(&format!("{ctx}: observations"), &a.obs, &b.obs);
    assert_same(&format!("{ctx}: rewards"), &a.rewards, &b.rewards);
    assert_same(&format!("{ctx}: terminated"), &a.terminated, &b.terminated);
    assert_same(&format!("{ctx}: truncated"), &a.truncated, &b.truncated);
    assert_same(
        &format!("{ctx}: final observations"),
        &a.final_obs,
        &b.final_obs,
    );
    assert_same(&format!("{ctx}: has_final"), &a.has_final, &b.has_final);
    assert_same(&format!("{ctx}: stats"), &a.stats, &b.stats);
}

/// What env `i` of a batch shows after a step, as bits; final observation and
/// statistics only where `has_final` (elsewhere they are stale by design).
#[derive(Debug, Clone, PartialEq)]
struct Row {
    obs: Vec<u32>,
    reward: u32,
    terminated: bool,
    truncated: bool,
    has_final: bool,
    final_obs: Option<Vec<u32>>,
    stats: Option<Vec<u64>>,
}

fn row(v: &VecEnv, i: usize) -> Row {
    let d = v.observation_dim();
    let has_final = v.has_final()[i];
    let same_step = v.autoreset_mode() == AutoresetMode::SameStep;
    Row {
        obs: bits32(&v.observations()[i * d..(i + 1) * d]),
        reward: v.rewards()[i].to_bits(),
        terminated: v.terminated()[i],
        truncated: v.truncated()[i],
        has_final,
        final_obs: (has_final && same_step)
            .then(|| bits32(&v.final_observations()[i * d..(i + 1) * d])),
        stats: has_final.then(|| bits64(&v.stats()[i * STATS_LEN..(i + 1) * STATS_LEN])),
    }
}

fn col(name: &str) -> usize {
    stats::index(name).unwrap_or_else(|| panic!("no statistic {name:?}"))
}

/// The statistics of an ended episode from the statistics table applied to the
/// hand-driven episode, its reference policy and the kind the sampler drew for it
/// (`None`: a fixed scenario): the vector env must write exactly this row for its env.
fn expected_stats(
    cfg: &EnvConfig,
    ep: &Episode,
    policy: &CaaNsbPolicy,
    kind: Option<EncounterKind>,
) -> Vec<f64> {
    stats::row(cfg, ep, policy, kind).to_vec()
}

/// One env driven by hand, following the documented rule: seed `seed`, episode `k` from
/// `episode_rng(seed, 0, k)`, the sampler drawing the scenario from it and
/// `Episode::reset` continuing with the same RNG.
struct Single {
    cfg: EnvConfig,
    source: ScenarioSource,
    seed: u64,
    k: u64,
    spec: ScenarioSpec,
    ep: Episode,
    policy: CaaNsbPolicy,
    /// The kind the sampler drew for the current episode (`None`: a fixed scenario).
    kind: Option<EncounterKind>,
    /// The episode ended and waits for its (next-step or masked) reset.
    ended: bool,
    /// The previous expected row (kept for envs a masked reset does not select).
    last: Option<Row>,
}

/// The scenario of episode `k` of the env seeded `seed`, the RNG it continues with, the
/// reference policy's tuning and the sampled kind: the sampler's draw (default tuning),
/// or a fixed scenario picked uniformly by the RNG (tuned by its `[policy]` table, no
/// kind).
fn draw(
    cfg: &EnvConfig,
    source: &ScenarioSource,
    seed: u64,
    k: u64,
    spec: &mut ScenarioSpec,
) -> (EpisodeRng, CaaParams, Option<EncounterKind>) {
    let mut rng = episode_rng(seed, 0, k);
    match source {
        ScenarioSource::Sampler(sampler) => {
            // The spec form of the sampler's draws, validated below on its own: the batch
            // must equal it (`sample_into` writing a `Scenario` in place).
            let (kind, sampled) = sampler.sample(&mut rng);
            *spec = sampled;
            spec.num_vessels = cfg.num_vessels;
            (rng, CaaParams::default(), Some(kind))
        }
        ScenarioSource::Fixed(list) => {
            let j = if list.len() == 1 {
                0
            } else {
                rng.random_range(0..list.len())
            };
            *spec = list[j].spec.clone();
            (rng, list[j].policy, None)
        }
    }
}

impl Single {
    fn new(seed: u64) -> Self {
        Self::with_source(seed, ScenarioSource::Sampler(short_sampler()))
    }

    fn with_source(seed: u64, source: ScenarioSource) -> Self {
        let cfg = cfg();
        let mut spec = ScenarioSpec::default();
        let (rng, params, kind) = draw(&cfg, &source, seed, 0, &mut spec);
        let ep = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng);
        let policy = CaaNsbPolicy::with_params(params, &cfg, &ep);
        Self {
            cfg,
            source,
            seed,
            k: 0,
            spec,
            ep,
            policy,
            kind,
            ended: false,
            last: None,
        }
    }

    fn restart(&mut self) {
        self.k += 1;
        let (rng, params, kind) = draw(&self.cfg, &self.source, self.seed, self.k, &mut self.spec);
        self.kind = kind;
        let scenario = Scenario::new(&self.spec, &self.cfg).unwrap();
        self.ep.reset(&self.cfg, &scenario, rng);
        // A fresh policy, not a reset one: the batch's reset must be equivalent.
        self.policy = CaaNsbPolicy::with_params(params, &self.cfg, &self.ep);
        self.ended = false;
    }

    fn obs(&self) -> Vec<u32> {
        let mut o = vec![0.0f32; colav_env::episode::observation_dim(&self.cfg)];
        self.ep.observe(&self.cfg, &mut o);
        bits32(&o)
    }

    fn stats(&self) -> Vec<u64> {
        bits64(&expected_stats(
            &self.cfg,
            &self.ep,
            &self.policy,
            self.kind,
        ))
    }

    /// The row of a reset env: its first observation, reward 0, flags false.
    fn reset_row(&self) -> Row {
        Row {
            obs: self.obs(),
            reward: 0f32.to_bits(),
            terminated: false,
            truncated: false,
            has_final: false,
            final_obs: None,
            stats: None,
        }
    }

    /// One step in `mode`, returning the row the batch must show.
    fn step(&mut self, mode: AutoresetMode, action: &[f32]) -> Row {
        let r = self.step_inner(mode, action);
        self.last = Some(r.clone());
        r
    }

    fn step_inner(&mut self, mode: AutoresetMode, action: &[f32]) -> Row {
        if self.ended {
            match mode {
                // The step after the end resets and ignores the action.
                AutoresetMode::NextStep => {
                    self.restart();
                    return self.reset_row();
                }
                // The ended episode stays ended: reward 0, its flags repeated.
                AutoresetMode::Disabled => {
                    let out = self.ep.step(&self.cfg, action);
                    assert_eq!(out.reward, 0.0);
                    return Row {
                        obs: self.obs(),
                        reward: 0f32.to_bits(),
                        terminated: out.terminated,
                        truncated: out.truncated,
                        has_final: false,
                        final_obs: None,
                        stats: None,
                    };
                }
                AutoresetMode::SameStep => unreachable!("same-step resets within the step"),
            }
        }
        let out = self.ep.step(&self.cfg, action);
        let done = out.terminated || out.truncated;
        let mut r = Row {
            obs: self.obs(),
            reward: (out.reward as f32).to_bits(),
            terminated: out.terminated,
            truncated: out.truncated,
            has_final: done,
            final_obs: None,
            stats: done.then(|| self.stats()),
        };
        if done {
            self.ended = true;
            if mode == AutoresetMode::SameStep {
                r.final_obs = Some(std::mem::take(&mut r.obs));
                self.restart();
                r.obs = self.obs();
            }
        }
        r
    }

    /// The reference action for the current state (zeros while waiting for a reset).
    fn reference(&mut self, out: &mut [f32]) {
        if self.ended {
            out.fill(0.0);
        } else {
            self.policy.act(&self.cfg, &self.ep, out);
        }
    }
}

fn assert_row(ctx: &str, got: &Row, want: &Row) {
    assert_eq!(
        got.reward,
        want.reward,
        "{ctx}: reward {} vs {}",
        f32::from_bits(got.reward),
        f32::from_bits(want.reward)
    );
    assert_eq!(
        (got.terminated, got.truncated),
        (want.terminated, want.truncated),
        "{ctx}: flags"
    );
    assert_eq!(got.has_final, want.has_final, "{ctx}: has_final");
    assert_same(&format!("{ctx}: observation"), &got.obs, &want.obs);
    assert_eq!(got.final_obs, want.final_obs, "{ctx}: final observation");
    if let (Some(g), Some(w)) = (&got.stats, &want.stats) {
        assert_stats(ctx, g, w);
    }
    assert_eq!(
        got.stats.is_some(),
        want.stats.is_some(),
        "{ctx}: stats presence"
    );
}

/// Panics naming the first statistic (by [`STAT_NAMES`]) that differs.
fn assert_stats(ctx: &str, got: &[u64], want: &[u64]) {
    assert_eq!(got.len(), STATS_LEN);
    if let Some(c) = got.iter().zip(want).position(|(a, b)| a != b) {
        panic!(
            "{ctx}: statistic {:?} is {} but the episode's metrics give {}",
            STAT_NAMES[c],
            f64::from_bits(got[c]),
            f64::from_bits(want[c])
        );
    }
}

// ---------------------------------------------------------------------------------------

#[test]
fn bit_identical_for_1_2_and_3_threads() {
    // Same-step mode only for the small batch: it shares the code path that matters here.
    for (n, mode) in [
        (37, AutoresetMode::NextStep),
        (37, AutoresetMode::SameStep),
        (256, AutoresetMode::NextStep),
    ] {
        let mut envs: Vec<VecEnv> = [1, 2, 3].iter().map(|&t| make(n, t, mode)).collect();
        assert_eq!(envs[2].num_threads(), 3);
        for v in &mut envs {
            v.reset(Some(2024), None, None).unwrap();
        }
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut actions = vec![0.0f32; n * envs[0].action_dim()];
        let mut ended = 0;
        for step in 0..300 {
            random_actions(&mut rng, &mut actions);
            for v in &mut envs {
                v.step(&actions).unwrap();
            }
            let base = buffers(&envs[0]);
            for (v, t) in envs.iter().zip([1, 2, 3]).skip(1) {
                assert_same_buffers(
                    &format!("N = {n}, {mode:?}, step {step}, {t} threads vs 1"),
                    &buffers(v),
                    &base,
                );
            }
            ended += base.has_final.iter().filter(|&&f| f).count();
        }
        // Several autoresets per env, so episode counters and RNG streams were exercised.
        assert!(
            ended >= 2 * n,
            "N = {n}: only {ended} episodes ended in 300 steps"
        );
    }
}

#[test]
fn a_batch_equals_any_split_of_it_with_the_same_seeds() {
    let n = 40;
    let cut = 17;
    let mut seed_rng = ChaCha8Rng::seed_from_u64(99);
    let seeds: Vec<u64> = (0..n).map(|_| seed_rng.random::<u64>()).collect();
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        // Per-env seed lists, and the seed + i convention (halves seeded s and s + cut).
        for by_list in [true, false] {
            let mut big = make(n, 2, mode);
            let mut lo = make(cut, 1, mode);
            let mut hi = make(n - cut, 3, mode);
            if by_list {
                big.reset(None, Some(&seeds), None).unwrap();
                lo.reset(None, Some(&seeds[..cut]), None).unwrap();
                hi.reset(None, Some(&seeds[cut..]), None).unwrap();
            } else {
                // Near 2^64, but with s + n − 1 in range (a wrapping seed is an error).
                let s = u64::MAX - (n as u64 - 1);
                big.reset(Some(s), None, None).unwrap();
                lo.reset(Some(s), None, None).unwrap();
                hi.reset(Some(s + cut as u64), None, None).unwrap();
                assert_eq!(big.seed(cut + 6), hi.seed(6));
                assert_eq!(big.seed(n - 1), u64::MAX);
            }
            let a = big.action_dim();
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let mut actions = vec![0.0f32; n * a];
            let mut ended = 0;
            for step in 0..300 {
                random_actions(&mut rng, &mut actions);
                big.step(&actions).unwrap();
                lo.step(&actions[..cut * a]).unwrap();
                hi.step(&actions[cut * a..]).unwrap();
                for i in 0..n {
                    let (half, j) = if i < cut { (&lo, i) } else { (&hi, i - cut) };
                    let ctx =
                        format!("{mode:?}, list {by_list}, step {step}, env {i} (half env {j})");
                    let (g, w) = (row(&big, i), row(half, j));
                    assert_row(&ctx, &g, &w);
                    ended += g.has_final as usize;
                }
            }
            assert!(ended >= n, "only {ended} episodes ended");
        }
    }
}

#[test]
fn stepping_and_resetting_in_env_ranges_equals_the_whole_batch_at_once() {
    // The binding steps (and resets) a long batch in consecutive env ranges, answering
    // Ctrl-C between them: any such cut, on any pool, is the one-call step bit for bit.
    let n = 45;
    for mode in MODES {
        let mut whole = make(n, 2, mode);
        let mut cuts: Vec<(VecEnv, Vec<usize>)> = [
            (1, vec![0, 1, 17, 17, 30, n]),
            (3, vec![0, 16, 32, n]),
            (2, vec![0, 44, n]),
        ]
        .into_iter()
        .map(|(t, c)| (make(n, t, mode), c))
        .collect();
        let mask: Vec<bool> = (0..n).map(|i| i % 3 != 1).collect();
        whole.reset(Some(808), None, None).unwrap();
        for (v, c) in &mut cuts {
            for w in c.windows(2) {
                v.reset_range(Some(808), None, None, w[0]..w[1]).unwrap();
            }
        }
        let a = whole.action_dim();
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut actions = vec![0.0f32; n * a];
        let mut ended = 0;
        for step in 0..250 {
            random_actions(&mut rng, &mut actions);
            whole.step(&actions).unwrap();
            // Disabled mode: the ended envs of the mask are reset every 40 steps.
            let masked = mode == AutoresetMode::Disabled && step % 40 == 39;
            if masked {
                whole.reset(None, None, Some(&mask)).unwrap();
            }
            let base = buffers(&whole);
            for (v, c) in &mut cuts {
                for w in c.windows(2) {
                    v.step_range(&actions, w[0]..w[1]).unwrap();
                }
                if masked {
                    for w in c.windows(2) {
                        v.reset_range(None, None, Some(&mask), w[0]..w[1]).unwrap();
                    }
                }
                assert_same_buffers(
                    &format!("{mode:?}, step {step}, ranges {c:?}"),
                    &buffers(v),
                    &base,
                );
            }
            ended += base.has_final.iter().filter(|&&f| f).count();
        }
        assert!(ended >= n, "{mode:?}: only {ended} episodes ended");
    }
}

#[test]
fn a_batch_built_in_pieces_is_the_batch_built_at_once() {
    // The binding builds a large batch a few envs at a time (answering Ctrl-C between
    // pieces): its saved state — every episode, policy and buffer — is the one-call
    // batch's, byte for byte.
    let n = 23;
    let src = || ScenarioSource::Sampler(short_sampler());
    let whole = VecEnv::new(cfg(), src(), n, 1, AutoresetMode::SameStep).unwrap();
    for pieces in [vec![1, 1, 5], vec![22], vec![]] {
        let mut b = VecEnv::builder(cfg(), src(), n, 2, AutoresetMode::SameStep).unwrap();
        assert_eq!((b.num_envs(), b.built()), (n, 1));
        for k in &pieces {
            b.add(*k);
        }
        assert_eq!(b.built(), (1 + pieces.iter().sum::<usize>()).min(n));
        let v = b.finish();
        assert_eq!(v.num_envs(), n);
        assert!(v.state() == whole.state(), "pieces {pieces:?}");
    }
}

#[test]
fn an_env_range_beyond_the_batch_is_an_error_and_touches_nothing() {
    let n = 5;
    let mut v = make(n, 1, AutoresetMode::NextStep);
    let before = buffers(&v);
    let actions = vec![0.5f32; n * v.action_dim()];
    for range in [0..6, 6..7] {
        let e = v.step_range(&actions, range.clone()).unwrap_err();
        assert!(
            e.to_string().contains("end of the env range"),
            "{range:?}: {e}"
        );
        let e = v.reset_range(Some(1), None, None, range).unwrap_err();
        assert!(e.to_string().contains("end of the env range"), "{e}");
    }
    #[allow(clippy::reversed_empty_ranges)]
    let e = v.step_range(&actions, 3..2).unwrap_err();
    assert!(e.to_string().contains("start of the env range"), "{e}");
    assert_eq!(buffers(&v), before);
    assert_eq!(v.seed(0), 0);
}

/// Drives a batch and single episodes side by side in `mode`; in disabled mode ended envs
/// are reset by mask every 40 steps. Returns (episodes ended, steps an ended env stayed
/// ended).
fn align(mode: AutoresetMode, n: usize, threads: usize, steps: usize) -> (usize, usize) {
    let seed = 5150;
    let mut v = make(n, threads, mode);
    v.reset(Some(seed), None, None).unwrap();
    let mut singles: Vec<Single> = (0..n as u64).map(|i| Single::new(seed + i)).collect();
    for (i, s) in singles.iter().enumerate() {
        assert_eq!(v.seed(i), s.seed);
        assert_row(
            &format!("{mode:?}, reset, env {i}"),
            &row(&v, i),
            &s.reset_row(),
        );
    }
    let a = v.action_dim();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut actions = vec![0.0f32; n * a];
    let (mut ended, mut stayed) = (0, 0);
    for step in 0..steps {
        random_actions(&mut rng, &mut actions);
        v.step(&actions).unwrap();
        for (i, s) in singles.iter_mut().enumerate() {
            let was_ended = s.ended;
            let want = s.step(mode, &actions[i * a..(i + 1) * a]);
            assert_row(
                &format!("{mode:?}, step {step}, env {i} (episode {})", s.k),
                &row(&v, i),
                &want,
            );
            ended += want.has_final as usize;
            stayed += (was_ended && mode == AutoresetMode::Disabled) as usize;
            assert_eq!(v.episode(i).time().to_bits(), s.ep.time().to_bits());
        }
        if mode == AutoresetMode::Disabled && step % 40 == 39 {
            let mask: Vec<bool> = singles.iter().map(|s| s.ended).collect();
            v.reset(None, None, Some(&mask)).unwrap();
            for (i, s) in singles.iter_mut().enumerate() {
                let want = if mask[i] {
                    s.restart();
                    s.reset_row()
                } else {
                    s.last.clone().unwrap()
                };
                // Rows the mask did not select keep what the last step wrote.
                let mut got = row(&v, i);
                if !mask[i] {
                    got.final_obs = want.final_obs.clone();
                    got.stats = want.stats.clone();
                }
                assert_row(
                    &format!("masked reset after step {step}, env {i}"),
                    &got,
                    &want,
                );
            }
        }
    }
    (ended, stayed)
}

#[test]
fn align_next_step_mode_with_single_episodes() {
    let (ended, _) = align(AutoresetMode::NextStep, 20, 2, 300);
    assert!(ended >= 40, "{ended}");
}

#[test]
fn align_same_step_mode_with_single_episodes() {
    let (ended, _) = align(AutoresetMode::SameStep, 20, 2, 300);
    assert!(ended >= 40, "{ended}");
}

#[test]
fn align_disabled_mode_with_single_episodes_and_masked_resets() {
    let (ended, stayed) = align(AutoresetMode::Disabled, 20, 2, 300);
    assert!(
        ended >= 20 && stayed >= 20,
        "ended {ended}, stayed ended {stayed}"
    );
}

#[test]
fn align_on_the_serial_path() {
    // Below SERIAL_BELOW envs a step runs on the calling thread.
    for mode in MODES {
        let (ended, _) = align(mode, 5, 2, 200);
        assert!(ended >= 5, "{mode:?}: {ended}");
    }
}

#[test]
fn reference_actions_equal_the_policy_on_single_episodes() {
    let n = 24;
    let seed = 77;
    let mut envs = [
        make(n, 1, AutoresetMode::NextStep),
        make(n, 2, AutoresetMode::NextStep),
    ];
    for v in &mut envs {
        v.reset(Some(seed), None, None).unwrap();
    }
    let mut singles: Vec<Single> = (0..n as u64).map(|i| Single::new(seed + i)).collect();
    let a = envs[0].action_dim();
    let mut got = [vec![0.0f32; n * a], vec![0.0f32; n * a]];
    let mut want = vec![0.0f32; n * a];
    let mut ended = 0;
    let mut nonzero = 0;
    for step in 0..300 {
        for (v, out) in envs.iter_mut().zip(&mut got) {
            v.reference_actions(out).unwrap();
        }
        for (s, out) in singles.iter_mut().zip(want.chunks_mut(a)) {
            s.reference(out);
        }
        assert_same(
            &format!("step {step}: reference actions, 1 thread vs single episodes"),
            &bits32(&got[0]),
            &bits32(&want),
        );
        assert_same(
            &format!("step {step}: reference actions, 2 threads vs 1"),
            &bits32(&got[1]),
            &bits32(&got[0]),
        );
        nonzero += want.iter().filter(|x| **x != 0.0).count();
        for v in &mut envs {
            v.step(&want).unwrap();
        }
        for (i, s) in singles.iter_mut().enumerate() {
            let w = s.step(AutoresetMode::NextStep, &want[i * a..(i + 1) * a]);
            for v in &envs {
                // Includes the time_in_ca_mode statistic of the policy.
                assert_row(&format!("step {step}, env {i}"), &row(v, i), &w);
            }
            ended += w.has_final as usize;
        }
    }
    assert!(ended >= n, "{ended}");
    // The policy avoided something: its actions were not all the nominal [0, 0].
    assert!(nonzero > 100, "{nonzero}");
}

#[test]
fn reference_actions_drive_a_batch_without_nan_and_mostly_without_collisions() {
    // The default mix: every kind, traffic of 2 to 4 obstacles (`being_overtaken` breaks
    // Assumption 3.5, so the CAA guarantee does not cover every encounter).
    let n = 128;
    let sampler = SamplerParams::default();
    let mut v = VecEnv::new(
        cfg(),
        ScenarioSource::Sampler(sampler),
        n,
        2,
        AutoresetMode::NextStep,
    )
    .unwrap();
    v.reset(Some(1), None, None).unwrap();
    let mut actions = vec![0.0f32; n * v.action_dim()];
    let col_collision = col("collision");
    let (mut episodes, mut collisions, mut goals) = (n, 0, 0);
    for step in 0..600 {
        v.reference_actions(&mut actions).unwrap();
        assert!(
            actions.iter().all(|x| x.is_finite() && x.abs() <= 1.0),
            "step {step}"
        );
        v.step(&actions).unwrap();
        assert!(
            v.observations().iter().all(|x| x.is_finite()),
            "step {step}: NaN in an observation"
        );
        assert!(
            v.rewards().iter().all(|x| x.is_finite()),
            "step {step}: NaN in a reward"
        );
        for i in 0..n {
            if v.has_final()[i] {
                let row = &v.stats()[i * STATS_LEN..(i + 1) * STATS_LEN];
                assert!(
                    row.iter().all(|x| !x.is_nan()),
                    "step {step}, env {i}: NaN in the statistics"
                );
                collisions += (row[col_collision] != 0.0) as usize;
                goals += (row[col("success")] == 1.0) as usize;
                episodes += 1;
            }
        }
    }
    let rate = collisions as f64 / episodes as f64;
    eprintln!(
        "reference policy, {n} envs × 600 steps: {episodes} episodes, {collisions} collisions \
         ({:.1} %), {goals} reached the goal",
        100.0 * rate
    );
    assert!(rate < 0.1, "collision rate {rate}");
}

#[test]
fn a_bad_action_batch_is_an_error_naming_env_and_component_and_steps_nothing() {
    let n = 20;
    // Two identical batches: `v` receives the bad batches, `twin` only the good ones.
    let mut v = make(n, 2, AutoresetMode::NextStep);
    let mut twin = make(n, 2, AutoresetMode::NextStep);
    v.reset(Some(8), None, None).unwrap();
    twin.reset(Some(8), None, None).unwrap();
    let a = v.action_dim();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut good = vec![0.0f32; n * a];
    let check_untouched = |v: &VecEnv, twin: &VecEnv, ctx: &str| {
        assert_same_buffers(ctx, &buffers(v), &buffers(twin));
        for i in 0..n {
            assert_eq!(
                v.episode(i).time().to_bits(),
                twin.episode(i).time().to_bits(),
                "{ctx}: env {i} time"
            );
            assert_eq!(
                v.episode(i).metrics(),
                twin.episode(i).metrics(),
                "{ctx}: env {i} metrics"
            );
        }
    };
    for round in 0..60 {
        random_actions(&mut rng, &mut good);
        v.step(&good).unwrap();
        twin.step(&good).unwrap();
        let (k, c) = ((round * 7) % n, round % a);
        let bad_value = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][round % 3];
        let mut bad = good.clone();
        bad[k * a + c] = bad_value;
        // A later bad value too: the error names the first.
        if k + 1 < n {
            bad[(k + 1) * a] = f32::NAN;
        }
        let err = v.step(&bad).unwrap_err();
        assert!(
            matches!(err, VecEnvError::ActionNotFinite { env, component, .. } if env == k && component == c),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains(&format!("env {k} ")) && msg.contains(&format!("component {c} ")),
            "{msg}"
        );
        check_untouched(
            &v,
            &twin,
            &format!("round {round} after {bad_value} at env {k}"),
        );
        for len in [0, n * a - 1, n * a + 1, n] {
            let err = v.step(&vec![0.0; len]).unwrap_err();
            assert!(
                matches!(err, VecEnvError::ActionLength { got, expected, .. } if got == len && expected == n * a),
                "{err:?}"
            );
            let msg = err.to_string();
            assert!(
                msg.contains(&format!("{len} values")) && msg.contains(&format!("{}", n * a)),
                "{msg}"
            );
        }
        check_untouched(&v, &twin, &format!("round {round} after wrong lengths"));
    }
    // After the errors both batches still run in lockstep.
    for _ in 0..50 {
        random_actions(&mut rng, &mut good);
        v.step(&good).unwrap();
        twin.step(&good).unwrap();
        check_untouched(&v, &twin, "after the errors");
    }
    let mut out = vec![0.0f32; n * a + 2];
    assert!(matches!(
        v.reference_actions(&mut out),
        Err(VecEnvError::ActionLength { .. })
    ));
}

#[test]
fn reset_with_a_seed_list_or_mask_of_the_wrong_length_is_an_error_and_resets_nothing() {
    let n = 20;
    let mut v = make(n, 2, AutoresetMode::Disabled);
    let mut twin = make(n, 2, AutoresetMode::Disabled);
    v.reset(Some(4), None, None).unwrap();
    twin.reset(Some(4), None, None).unwrap();
    let actions = vec![0.3f32; n * v.action_dim()];
    for _ in 0..5 {
        v.step(&actions).unwrap();
        twin.step(&actions).unwrap();
    }
    for len in [0, n - 1, n + 1] {
        let seeds = vec![1u64; len];
        let err = v.reset(None, Some(&seeds), None).unwrap_err();
        assert_eq!(
            err,
            VecEnvError::BatchLength {
                what: "seeds",
                got: len,
                expected: n
            }
        );
        assert!(
            err.to_string()
                .contains(&format!("{len} entries, expected {n}")),
            "{err}"
        );
        let mask = vec![true; len];
        let err = v.reset(Some(1), None, Some(&mask)).unwrap_err();
        assert!(
            matches!(err, VecEnvError::BatchLength { what: "reset_mask", got, expected } if got == len && expected == n)
        );
        // A good seed list with a bad mask is still an error.
        let good_seeds = vec![1u64; n];
        assert!(v.reset(None, Some(&good_seeds), Some(&mask)).is_err());
    }
    assert_same_buffers("after the failed resets", &buffers(&v), &buffers(&twin));
    for i in 0..n {
        assert_eq!(
            v.episode(i).time().to_bits(),
            twin.episode(i).time().to_bits()
        );
        assert_eq!(v.seed(i), twin.seed(i));
    }
}

#[test]
fn statistics_rows_match_the_episode_metrics() {
    // In next-step mode the ended episode is still in place after its ending step.
    let n = 32;
    let mut v = make(n, 2, AutoresetMode::NextStep);
    v.reset(Some(31337), None, None).unwrap();
    let a = v.action_dim();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut actions = vec![0.0f32; n * a];
    let mut reference = vec![0.0f32; n * a];
    // Ending kinds seen: collision, goal, time.
    let mut seen = [0usize; 3];
    // Episode index of each env (next-step mode: one more after each ending), and the
    // sampled kinds seen.
    let mut episode = vec![0u64; n];
    let mut kinds = std::collections::BTreeSet::new();
    let sampler = short_sampler();
    for step in 0..400 {
        // Half the envs follow the reference policy (so time_in_ca_mode is exercised).
        random_actions(&mut rng, &mut actions);
        v.reference_actions(&mut reference).unwrap();
        actions[..n / 2 * a].copy_from_slice(&reference[..n / 2 * a]);
        v.step(&actions).unwrap();
        for (i, k) in episode.iter_mut().enumerate() {
            let ep = v.episode(i);
            let ended = v.has_final()[i];
            assert_eq!(
                ended,
                v.terminated()[i] || v.truncated()[i],
                "step {step}, env {i}"
            );
            if !ended {
                continue;
            }
            assert!(ep.is_done());
            // The kind of a sampler-only draw of this env's episode, not the slot's.
            let (kind, _) = sampler.sample(&mut episode_rng(v.seed(i), 0, *k));
            *k += 1;
            kinds.insert(kind.name());
            assert_eq!(v.sampled_kind(i), Some(kind), "step {step}, env {i}");
            let got = bits64(&v.stats()[i * STATS_LEN..(i + 1) * STATS_LEN]);
            let want = bits64(&expected_stats(v.config(), ep, v.policy(i), Some(kind)));
            assert_stats(&format!("step {step}, env {i}"), &got, &want);
            let m = ep.metrics();
            if m.collision.code() != 0 {
                seen[0] += 1;
            } else if m.success() {
                seen[1] += 1;
                assert!(v.terminated()[i]);
            } else {
                seen[2] += 1;
                assert!(v.truncated()[i]);
            }
        }
    }
    assert!(
        seen.iter().all(|&k| k > 0),
        "collision / goal / time endings: {seen:?}"
    );
    assert_eq!(
        kinds.len(),
        EncounterKind::ALL.len(),
        "kinds seen: {kinds:?}"
    );
}

/// The thesis scenarios (chapters 8 and 9) cut to 60 s so a few hundred steps see
/// resets; several have a `[policy]` table (δ, suggestion, d_ca, …).
fn thesis_scenarios() -> Vec<ScenarioFile> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../env/src/scenario/thesis");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let list: Vec<ScenarioFile> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let mut f = ScenarioFile::from_file(p).unwrap();
            f.spec.duration = 60.0;
            f
        })
        .collect();
    assert!(list.len() >= 10, "{} thesis scenarios", list.len());
    assert!(
        list.iter().any(|s| s.policy != CaaParams::default()),
        "no [policy] table to test"
    );
    list
}

#[test]
fn fixed_scenarios_align_and_tune_the_reference_policy_by_their_policy_table() {
    let list = thesis_scenarios();
    let n = 24;
    let seed = 900;
    let mut v = VecEnv::new(
        cfg(),
        ScenarioSource::Fixed(list.clone()),
        n,
        2,
        AutoresetMode::SameStep,
    )
    .unwrap();
    v.reset(Some(seed), None, None).unwrap();
    let mut singles: Vec<Single> = (0..n as u64)
        .map(|i| Single::with_source(seed + i, ScenarioSource::Fixed(list.clone())))
        .collect();
    let a = v.action_dim();
    let mut got = vec![0.0f32; n * a];
    let mut want = vec![0.0f32; n * a];
    let mut tuned = 0;
    for step in 0..200 {
        v.reference_actions(&mut got).unwrap();
        for (i, (s, out)) in singles.iter_mut().zip(want.chunks_mut(a)).enumerate() {
            assert_eq!(
                v.policy(i).params(),
                s.policy.params(),
                "step {step}, env {i}: tuning"
            );
            tuned += (*s.policy.params() != CaaParams::default()) as usize;
            s.reference(out);
        }
        assert_same(
            &format!("step {step}: reference actions"),
            &bits32(&got),
            &bits32(&want),
        );
        v.step(&want).unwrap();
        for (i, s) in singles.iter_mut().enumerate() {
            let w = s.step(AutoresetMode::SameStep, &want[i * a..(i + 1) * a]);
            assert_row(&format!("step {step}, env {i}"), &row(&v, i), &w);
        }
    }
    // Three resets per env, and some episodes ran with a scenario's own tuning.
    assert!(singles.iter().all(|s| s.k >= 3));
    assert!(tuned > 0);
}
