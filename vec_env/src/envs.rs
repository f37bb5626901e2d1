//! The N episodes of a batch: their shared set-up (config, scenarios, [`AutoresetMode`],
//! the set-up's fingerprint), one slot per env (episode, reference policy, reset
//! bookkeeping), seeding and restarts, and the thread pool that runs work over the slots
//! in chunks.

use std::ops::Range;

use colav_baselines::mode::CaaParams;
use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::scenario::sampler::EncounterKind;
use colav_env::scenario::Scenario;

use crate::error::{Result, VecEnvError};
use crate::source::{ScenarioSource, Scenarios};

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

/// Below this many envs a step runs on the calling thread: the rayon fork/join costs
/// more than it saves for a handful of episodes.
pub const SERIAL_BELOW: usize = 16;

/// One environment slot: episode, reference policy and the bookkeeping of its resets.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct Slot {
    pub(crate) episode: Episode,
    pub(crate) policy: CaaNsbPolicy,
    /// The buffer the sampler writes each episode's scenario into (unused for fixed
    /// scenarios, which the episode reads from the batch's [`Scenarios`]).
    pub(crate) scenario: Scenario,
    /// The kind the sampler drew for the current episode (`None` for a fixed scenario).
    pub(crate) kind: Option<EncounterKind>,
    pub(crate) seed: u64,
    pub(crate) episode_index: u64,
    pub(crate) needs_reset: bool,
}

/// What a batched step shares read-only with every chunk.
pub(crate) struct Shared {
    pub(crate) cfg: EnvConfig,
    pub(crate) scenarios: Scenarios,
    pub(crate) autoreset: AutoresetMode,
    /// [`fingerprint`] of this set-up, computed once.
    pub(crate) fingerprint: u64,
}

/// The episodes of a batch and the pool that steps them.
pub(crate) struct Envs {
    /// Set-up, borrowed read-only by every chunk beside `&mut slots`.
    pub(crate) shared: Shared,
    pub(crate) slots: Vec<Slot>,
    pub(crate) pool: rayon::ThreadPool,
}

impl Envs {
    /// The set-up of `num_envs` episodes of `cfg` with scenarios from `source` on a pool
    /// of `num_threads` threads (≥ 1), for a view of `agents` agents per env (part of the
    /// fingerprint), with room for every slot reserved and the first slot built
    /// ([`Envs::add_slots`] builds the others): everything is checked, and every
    /// allocation sized by `num_envs` reserved, before the long part (building the
    /// slots) starts.
    pub(crate) fn begin(
        cfg: EnvConfig,
        source: ScenarioSource,
        num_envs: usize,
        num_threads: usize,
        autoreset: AutoresetMode,
        agents: usize,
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
        let scenarios = Scenarios::new(&cfg, source)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(num_threads)
            .build()
            .map_err(|_| VecEnvError::ThreadPool(num_threads))?;
        let mut slots = Vec::new();
        reserve(&mut slots, num_envs, num_envs, "episode slots")?;
        let fingerprint = fingerprint(&cfg, &scenarios, autoreset, num_envs, agents);
        let mut envs = Self {
            shared: Shared {
                cfg,
                scenarios,
                autoreset,
                fingerprint,
            },
            slots,
            pool,
        };
        envs.add_slots(1);
        Ok(envs)
    }

    /// Probes for the heap of the `num_envs - 1` envs not yet built (with `try_reserve`,
    /// then freed): each env's own heap — its route's waypoints, its scenario buffer, its
    /// policy's trajectory, sized like the first env's — is many small allocations, and
    /// one failing would abort. Probed for all at once (twice the first env's bytes, for
    /// the allocator's overhead and larger draws) after every other buffer sized by
    /// `num_envs` is reserved, so that a batch whose per-env allocations cannot fit is
    /// [`VecEnvError::Memory`] before any is made.
    pub(crate) fn probe_heap(&self, num_envs: usize) -> Result<()> {
        let first = &self.slots[0];
        let heap =
            first.episode.heap_bytes() + first.scenario.heap_bytes() + first.policy.heap_bytes();
        let mut probe: Vec<u8> = Vec::new();
        reserve(
            &mut probe,
            heap.saturating_mul(2)
                .saturating_mul(num_envs.saturating_sub(1)),
            num_envs,
            "routes, scenario buffers and policy trajectories",
        )
    }

    /// Builds the next `k` slots (within the `num_envs` reserved by [`Envs::begin`]):
    /// env `i` starts the first episode of seed `i`.
    pub(crate) fn add_slots(&mut self, k: usize) {
        let (cfg, scenarios) = (&self.shared.cfg, &self.shared.scenarios);
        let from = self.slots.len();
        for i in from..from + k {
            let mut scenario = Scenario::default();
            let (rng, drawn) = scenarios.draw(cfg, i as u64, 0, &mut scenario);
            let params = scenarios
                .policy_params(drawn)
                .unwrap_or_else(CaaParams::default);
            let episode = Episode::new(cfg, scenarios.start(drawn, &scenario), rng);
            let policy = CaaNsbPolicy::with_params(params, cfg, &episode);
            self.slots.push(Slot {
                episode,
                policy,
                scenario,
                kind: drawn.kind(),
                seed: i as u64,
                episode_index: 0,
                needs_reset: false,
            });
        }
    }

    /// Restarts the envs of `envs` (a range of env indices) selected by `mask` (all when
    /// `None`). Env `i` gets the seed `seeds[i]` when a per-env list is given, else
    /// `seed + i` when `seed` is given, else it continues its own episode sequence (the
    /// arguments are the whole batch's, indexed by env). Checks every argument first: on
    /// error nothing is reset.
    pub(crate) fn reset(
        &mut self,
        seed: Option<u64>,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
        envs: Range<usize>,
    ) -> Result<()> {
        let n = self.slots.len();
        check_range(&envs, n)?;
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
        check_len("seeds", seeds, n)?;
        check_len("reset_mask", mask, n)?;
        let rows = Restarts {
            slots: &mut self.slots[envs.clone()],
            first: envs.start,
        };
        let shared = &self.shared;
        for_each_chunk(&self.pool, rows, |rows| {
            for (j, slot) in rows.slots.iter_mut().enumerate() {
                let i = rows.first + j;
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
            }
        });
        Ok(())
    }
}

/// Consecutive envs' slots from env `first` on: the work of one reset task.
struct Restarts<'a> {
    slots: &'a mut [Slot],
    first: usize,
}

impl Split for Restarts<'_> {
    fn len(&self) -> usize {
        self.slots.len()
    }

    fn take_front(&mut self, k: usize) -> Self {
        let first = self.first;
        self.first += k;
        Restarts {
            slots: cut(&mut self.slots, k),
            first,
        }
    }
}

/// A fingerprint of what a saved state depends on (`crate::state`): FNV-1a over the
/// config and the scenario source in postcard, the autoreset mode, the number of envs and
/// the agents per env (the view; not the thread count: results do not depend on it).
/// Stable across machines and builds, unlike `std`'s hasher, whose output is unspecified.
fn fingerprint(
    cfg: &EnvConfig,
    scenarios: &Scenarios,
    autoreset: AutoresetMode,
    n: usize,
    agents: usize,
) -> u64 {
    let cfg = postcard::to_stdvec(cfg).expect("the config serialises without failing");
    [
        &cfg[..],
        &scenarios.source_bytes(),
        &[autoreset.code()],
        &(n as u64).to_le_bytes(),
        &(agents as u64).to_le_bytes(),
    ]
    .iter()
    .flat_map(|part| part.iter())
    .fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Runs `f` over `rows` (one row per env) split into chunks of [`chunk_size`] envs, on
/// `pool`; on the calling thread below [`SERIAL_BELOW`] envs or with one thread.
pub(crate) fn for_each_chunk<R: Split>(pool: &rayon::ThreadPool, rows: R, f: impl Fn(R) + Sync) {
    let n = rows.len();
    let threads = pool.current_num_threads();
    if n < SERIAL_BELOW || threads == 1 {
        f(rows);
    } else {
        let chunk = chunk_size(n, threads);
        pool.install(|| split_run(rows, chunk, &f));
    }
}

/// Reserves room for `len` more entries in `v` (`num_envs` envs' worth) with
/// `try_reserve_exact`: an allocation sized by the caller's number of envs fails as
/// [`VecEnvError::Memory`] naming `what` and the bytes, not as an abort.
pub(crate) fn reserve<T>(
    v: &mut Vec<T>,
    len: usize,
    num_envs: usize,
    what: &'static str,
) -> Result<()> {
    v.try_reserve_exact(len).map_err(|_| VecEnvError::Memory {
        what,
        bytes: len.saturating_mul(std::mem::size_of::<T>()),
        num_envs,
        per_env: len / num_envs.max(1) * std::mem::size_of::<T>(),
    })
}

/// The error of a range of env indices that is not within `0..n`.
pub(crate) fn check_range(envs: &Range<usize>, n: usize) -> Result<()> {
    if envs.start > envs.end {
        return Err(VecEnvError::Argument {
            what: "start of the env range",
            value: envs.start,
            expected: "at most the range's end",
        });
    }
    if envs.end > n {
        return Err(VecEnvError::Argument {
            what: "end of the env range",
            value: envs.end,
            expected: "at most num_envs",
        });
    }
    Ok(())
}

/// The error of a per-env list of the wrong length.
fn check_len<T>(what: &'static str, list: Option<&[T]>, n: usize) -> Result<()> {
    match list {
        Some(l) if l.len() != n => Err(VecEnvError::BatchLength {
            what,
            got: l.len(),
            expected: n,
        }),
        _ => Ok(()),
    }
}

/// Starts the slot's next episode (its seed and episode index already set).
pub(crate) fn restart(shared: &Shared, slot: &mut Slot) {
    let (rng, drawn) = shared.scenarios.draw(
        &shared.cfg,
        slot.seed,
        slot.episode_index,
        &mut slot.scenario,
    );
    if let Some(params) = shared.scenarios.policy_params(drawn) {
        slot.policy.set_params(params);
    }
    slot.kind = drawn.kind();
    let scenario = shared.scenarios.start(drawn, &slot.scenario);
    slot.episode.reset(&shared.cfg, scenario, rng);
    slot.policy.reset(&shared.cfg, &slot.episode);
    slot.needs_reset = false;
}

/// Per-env rows of a batch (slots beside their rows of buffers) that split in two at an
/// env index, for [`for_each_chunk`].
pub(crate) trait Split: Sized + Send {
    /// Envs in these rows.
    fn len(&self) -> usize;
    /// Splits off the first `k` envs' rows, leaving the rest in `self`.
    fn take_front(&mut self, k: usize) -> Self;
}

/// Envs per rayon task: 16 tasks per thread, so a thread that finishes its share early
/// steals whole tasks (episodes cost different amounts: resets, active encounters), never
/// below 8 envs per task.
fn chunk_size(n: usize, threads: usize) -> usize {
    (n / (16 * threads.max(1))).max(8).min(n.max(1))
}

/// Halves `rows` at a whole number of chunks until one chunk is left, each half its own
/// rayon job (the splitting of `par_chunks_mut(chunk).with_max_len(1)`), and runs `f` on
/// every chunk.
fn split_run<R: Split>(mut rows: R, chunk: usize, f: &(impl Fn(R) + Sync)) {
    let chunks = rows.len().div_ceil(chunk);
    if chunks <= 1 {
        f(rows);
    } else {
        let left = rows.take_front(chunks / 2 * chunk);
        rayon::join(|| split_run(left, chunk, f), || split_run(rows, chunk, f));
    }
}

/// The first `at` entries of `s`, leaving the rest in `s`.
pub(crate) fn cut<'a, T>(s: &mut &'a mut [T], at: usize) -> &'a mut [T] {
    let (head, tail) = std::mem::take(s).split_at_mut(at);
    *s = tail;
    head
}
