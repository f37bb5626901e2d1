//! No allocation per step: after warm-up, `VecEnv::step` (with autoresets) and
//! `VecEnv::reference_actions` allocate nothing for the episodes, the policies and the
//! batch buffers — on the serial path and on the rayon pool; nor do those of the
//! multi-agent batch, `MultiAgentVecEnv`.
//!
//! A counting global allocator (this test binary only) counts every allocation made while
//! a measurement is on, by thread: the calling thread, the pool's worker threads
//! (`rayon::current_thread_index()` is `Some`; all episode and policy work runs there),
//! and any other thread (the test harness). The file has a single test, so no other test
//! allocates during a measurement.
//!
//! # The one allocation that is not ours
//! Handing a batch to the pool (`ThreadPool::install` from a thread outside it) pushes one
//! job onto rayon's global injector, a `crossbeam_deque::Injector`: a linked list of blocks
//! of 63 slots, each allocated (zeroed, ~1.5 KiB) on the pushing thread when the previous
//! one fills. So the calling thread makes one `alloc_zeroed` per 63 pool calls
//! (`Injector::push` → `Block::new`, crossbeam-deque 0.8, rayon-core 1.13). No public
//! rayon API injects a job without it; the serial path (one thread, or fewer than
//! `SERIAL_BELOW` envs) has none. The test allows exactly that on the caller and nothing
//! else anywhere.

// A global allocator is an `unsafe impl`; it only forwards to `System`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode_rng;
use colav_env::scenario::sampler::SamplerParams;
use colav_vec_env::{
    AutoresetMode, BatchEnv, MultiAgentVecEnv, ScenarioSource, VecEnv, SERIAL_BELOW,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;

/// Slots per block of crossbeam's `Injector` (`BLOCK_CAP`): one block allocation per this
/// many jobs injected into a rayon pool.
const INJECTOR_BLOCK_CAP: usize = 63;

static COUNTING: AtomicBool = AtomicBool::new(false);
/// Caller: `alloc_zeroed` calls (the injector's blocks), and every other allocation.
static CALLER_ZEROED: AtomicUsize = AtomicUsize::new(0);
static CALLER_OTHER: AtomicUsize = AtomicUsize::new(0);
static WORKERS: AtomicUsize = AtomicUsize::new(0);
static OTHERS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the thread that runs the measurement.
    static IS_CALLER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

struct Counting;

impl Counting {
    fn count(zeroed: bool) {
        if !COUNTING.load(Ordering::Relaxed) {
            return;
        }
        // Both lookups read const-initialised thread-locals: they cannot allocate.
        let counter = if IS_CALLER.with(|c| c.get()) {
            if zeroed {
                &CALLER_ZEROED
            } else {
                &CALLER_OTHER
            }
        } else if rayon::current_thread_index().is_some() {
            &WORKERS
        } else {
            &OTHERS
        };
        counter.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        Self::count(false);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        Self::count(true);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        Self::count(false);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made while `f` runs on this thread (and whatever threads it uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Counts {
    caller_zeroed: usize,
    caller_other: usize,
    workers: usize,
    others: usize,
}

fn allocations(f: impl FnOnce()) -> Counts {
    for c in [&CALLER_ZEROED, &CALLER_OTHER, &WORKERS, &OTHERS] {
        c.store(0, Ordering::SeqCst);
    }
    IS_CALLER.with(|c| c.set(true));
    COUNTING.store(true, Ordering::SeqCst);
    f();
    COUNTING.store(false, Ordering::SeqCst);
    IS_CALLER.with(|c| c.set(false));
    Counts {
        caller_zeroed: CALLER_ZEROED.load(Ordering::SeqCst),
        caller_other: CALLER_OTHER.load(Ordering::SeqCst),
        workers: WORKERS.load(Ordering::SeqCst),
        others: OTHERS.load(Ordering::SeqCst),
    }
}

/// Episodes of at most 90 agent steps (every kind, traffic with up to 4 obstacles), so
/// each env resets several times during warm-up and measurement.
fn short_sampler() -> SamplerParams {
    SamplerParams {
        // Reactive traffic too (and late and rogue targets among it).
        reactive_probability: 0.5,
        late_probability: 0.2,
        rogue_probability: 0.1,
        ..common::short_sampler()
    }
}

/// Fixed scenarios of different names and obstacle counts (sampled once), and a thesis
/// scenario with a `[policy]` table: a reset shares the batch's validated copy (no
/// allocation).
fn fixed_scenarios() -> Vec<ScenarioFile> {
    let p = short_sampler();
    let mut list: Vec<ScenarioFile> = (0..12)
        .map(|i| p.sample(&mut episode_rng(7, i, 0)).1.into())
        .collect();
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../env/src/scenario/thesis/07_give_way_delta_150.toml"
    );
    let mut tuned = ScenarioFile::from_file(file).unwrap();
    tuned.spec.duration = 60.0;
    assert_ne!(tuned.policy, Default::default());
    list.insert(3, tuned);
    list
}

const WARM_UP: usize = 300;
const MEASURED: usize = 500;

/// Steps `n` envs with the reference actions on even steps and random actions on odd
/// ones; returns the allocations of the measured steps, the episodes that ended in them
/// and the number of batched calls (`step` + `reference_actions`).
fn run(
    n: usize,
    threads: usize,
    mode: AutoresetMode,
    source: ScenarioSource,
) -> (Counts, usize, usize) {
    let mut v = VecEnv::new(EnvConfig::default(), source, n, threads, mode).unwrap();
    v.reset(Some(42), None, None).unwrap();
    let dim = v.action_dim();
    measure(v, n, dim)
}

/// [`run`] of the multi-agent batch (vessel level, 2 agents × 2 components).
fn run_multi(
    n: usize,
    threads: usize,
    mode: AutoresetMode,
    source: ScenarioSource,
) -> (Counts, usize, usize) {
    let cfg = EnvConfig {
        action_level: ActionLevel::Vessel,
        ..EnvConfig::default()
    };
    let mut v = MultiAgentVecEnv::new(cfg, source, n, threads, mode).unwrap();
    v.reset(Some(42), None, None).unwrap();
    let dim = v.action_dim();
    measure(v, n, dim)
}

/// The measurement of [`run`] on the batch `v` of `n` envs and `dim` action values per env.
fn measure(mut v: impl BatchEnv, n: usize, dim: usize) -> (Counts, usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Every buffer the loop uses exists before the measurement.
    let mut actions = vec![0.0f32; n * dim];
    let mut body = |step: usize, v: &mut dyn BatchEnv| {
        if step % 2 == 0 {
            v.reference_actions(&mut actions).unwrap();
        } else {
            for a in actions.iter_mut() {
                *a = rng.random_range(-1.0f32..1.0);
            }
        }
        v.step(&actions).unwrap();
        v.has_final().iter().filter(|&&f| f).count()
    };
    let warm: usize = (0..WARM_UP).map(|s| body(s, &mut v)).sum();
    // Warm-up covered every env's reset at least once.
    assert!(warm >= 2 * n, "{warm} episodes ended in warm-up");
    let mut ended = 0;
    let counts = allocations(|| {
        for step in WARM_UP..WARM_UP + MEASURED {
            ended += body(step, &mut v);
        }
    });
    (counts, ended, MEASURED + MEASURED / 2)
}

#[test]
fn step_and_reference_actions_do_not_allocate_after_warm_up() {
    let mut report = Vec::new();
    let sources = [
        ("sampler", ScenarioSource::Sampler(short_sampler())),
        ("fixed", ScenarioSource::Fixed(fixed_scenarios())),
    ];
    let cases = [
        (64, 1, AutoresetMode::NextStep, 0),
        (64, 1, AutoresetMode::SameStep, 0),
        (64, 2, AutoresetMode::NextStep, 0),
        (64, 2, AutoresetMode::SameStep, 0),
        (SERIAL_BELOW - 1, 2, AutoresetMode::NextStep, 0),
        (64, 1, AutoresetMode::SameStep, 1),
        (64, 2, AutoresetMode::NextStep, 1),
    ];
    // The last two: the multi-agent batch.
    let multi = [
        (64, 2, AutoresetMode::NextStep, 0),
        (64, 1, AutoresetMode::SameStep, 1),
    ];
    let runs = cases
        .iter()
        .map(|c| (c, false))
        .chain(multi.iter().map(|c| (c, true)));
    for (&(n, threads, mode, source), is_multi) in runs {
        let (name, source) = &sources[source];
        let (c, ended, calls) = if is_multi {
            run_multi(n, threads, mode, source.clone())
        } else {
            run(n, threads, mode, source.clone())
        };
        let name = if is_multi {
            format!("multi-agent {name}")
        } else {
            name.to_string()
        };
        let pooled = threads > 1 && n >= SERIAL_BELOW;
        let line = format!(
            "N = {n}, {threads} thread(s), {mode:?}, {name}: {ended} autoresets in {MEASURED} \
             steps, {calls} batched calls; allocations: {c:?}"
        );
        assert!(ended >= n, "{line}: too few episodes ended");
        // Episode, policy and buffer work: nothing, on any thread.
        assert_eq!((c.caller_other, c.workers), (0, 0), "{line}");
        let injector = if pooled {
            calls.div_ceil(INJECTOR_BLOCK_CAP)
        } else {
            0
        };
        assert!(
            c.caller_zeroed <= injector,
            "{line}: more zeroed allocations on the caller than rayon's injector makes \
             ({injector} for {calls} pool calls)"
        );
        report.push(line);
    }
    eprintln!("{}", report.join("\n"));
}
