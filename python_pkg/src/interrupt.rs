//! Long native calls in pieces, so that Ctrl-C (SIGINT) and the CLI's SIGTERM are
//! answered within about a second: a native call sees a signal only when it holds the GIL,
//! so [`in_pieces`] releases the GIL around each piece of the work and, between pieces,
//! re-attaches and calls `py.check_signals()` — which runs the Python signal handler
//! (`KeyboardInterrupt`, or the CLI's `Interrupted`) and stops the call with its
//! exception. A piece is sized to take about [`PIECE_SECONDS`] ([`Pace`]): the first from
//! the work (a batched step: envs × physics steps per agent step, [`step_pace`]), the
//! next ones from the time the last took; some callers have a fixed unit instead (an
//! encounter per thread of an avoidability check, a scenario of the reproduction set).
//!
//! The pieces of a batched step or reset are ranges of env indices: env steps are
//! independent, so the pieces together are the one-call step bit for bit, whatever the
//! piece size and the thread count (`colav_vec_env::Batch::step_range`).

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use colav_vec_env::SERIAL_BELOW;
use pyo3::prelude::*;

use crate::errors;

/// What a piece of work should take \[s\]: the signal→answer latency is about one
/// piece (plus the handler and the exit), well within the 1 s the CLI promises.
pub const PIECE_SECONDS: f64 = 0.1;

/// Physics steps of the envs of a piece of a batched step, per thread of the pool, an
/// agent step's own work (policy, observation, reward) counted as [`AGENT_STEP_WORK`]
/// physics steps: about [`PIECE_SECONDS`] at the ≈ 10 µs of CPU a physics step of an
/// active sampled encounter costs on a loaded machine (measured: 5.8 µs wall per
/// physics step on two busy threads at the default 10 physics steps an agent step).
pub const STEP_WORK_PER_THREAD: usize = 1 << 13;

/// An agent step's own work, in physics steps (measured: an agent step of one physics
/// step costs about 1.6 times an agent step's share of physics steps at the default
/// ten).
pub const AGENT_STEP_WORK: usize = 2;

/// Envs of a piece of a batched reset or of building a batch: a restart (drawing a
/// scenario, resetting the episode and the policy) costs about 150 µs on a loaded
/// machine.
pub const RESET_PIECE: usize = 512;

/// Envs of a piece of the reference actions of a batch: a decision of the reference
/// policy costs about 2 µs (measured: 0.48 s for 2¹⁸ envs on two busy threads).
pub const REFERENCE_PIECE: usize = 1 << 15;

/// The pace of a batched step of `substeps` physics steps per agent step on `threads`
/// threads: pieces of [`STEP_WORK_PER_THREAD`] × `threads` work, smaller when they turn
/// out slower, but never so few envs that the pool would idle (at least
/// [`SERIAL_BELOW`] and 8 per thread, the smallest parallel chunk).
pub fn step_pace(substeps: usize, threads: usize) -> Pace {
    let threads = threads.max(1);
    let min = SERIAL_BELOW.max(8 * threads);
    Pace::adaptive(
        STEP_WORK_PER_THREAD * threads / (substeps + AGENT_STEP_WORK),
        min,
    )
}

/// How many units a piece of [`in_pieces`] has: a fixed number, or at most `max`,
/// adapted after each piece so that the next takes about [`PIECE_SECONDS`] by the rate
/// the last one ran at (never above `max`: a piece of cheap units — episodes that have
/// ended — says little of the next; never below a minimum). Kept between calls of one
/// batch, so a batch's steps settle on its own pace.
#[derive(Debug, Clone, Copy)]
pub struct Pace {
    size: usize,
    min: usize,
    max: usize,
}

impl Pace {
    /// Pieces of `size` units (at least 1).
    pub fn fixed(size: usize) -> Self {
        let size = size.max(1);
        Self {
            size,
            min: size,
            max: size,
        }
    }

    /// Pieces of at most `max` units (the first of `max`), none below `min` (≥ 1).
    pub fn adaptive(max: usize, min: usize) -> Self {
        let min = min.max(1);
        let max = max.max(min);
        Self {
            size: max,
            min,
            max,
        }
    }

    /// Units of the next piece.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Adapts to a piece of `units` units that took `seconds`.
    fn after(&mut self, units: usize, seconds: f64) {
        if units < self.size {
            return; // a last, shorter piece
        }
        let target = if seconds > 0.0 {
            units as f64 * PIECE_SECONDS / seconds
        } else {
            f64::INFINITY
        };
        self.size = (target.min(self.max as f64) as usize).max(self.min);
    }
}

/// Why [`in_pieces`] stopped before the end.
pub enum Stopped {
    /// A piece failed (an error of the work or a panic caught by its guard), after
    /// `done` envs (units) had been completed.
    Failed {
        /// The error.
        error: errors::Error,
        /// Units completed before the failing piece.
        done: usize,
    },
    /// A signal's handler raised (`KeyboardInterrupt`, the CLI's `Interrupted`) between
    /// pieces, after `done` units.
    Interrupted {
        /// The handler's exception, to propagate as it is.
        error: PyErr,
        /// Units completed.
        done: usize,
    },
}

impl Stopped {
    /// Units completed before the stop (0: nothing was changed).
    pub fn done(&self) -> usize {
        match self {
            Stopped::Failed { done, .. } | Stopped::Interrupted { done, .. } => *done,
        }
    }
}

impl From<Stopped> for PyErr {
    fn from(s: Stopped) -> Self {
        match s {
            Stopped::Failed { error, .. } => error.into(),
            Stopped::Interrupted { error, .. } => error,
        }
    }
}

/// Runs `piece` on consecutive ranges of `0..n`, of [`Pace::size`] units each (the
/// last shorter; `pace` adapted after each), in order, the GIL released around each;
/// between two pieces checks for a pending signal, whose handler's exception stops the
/// work ([`Stopped::Interrupted`]). A failing piece stops it too ([`Stopped::Failed`]).
/// `piece` runs on the calling thread (it may use a pool inside).
pub fn in_pieces(
    py: Python<'_>,
    n: usize,
    pace: &mut Pace,
    mut piece: impl FnMut(Range<usize>) -> errors::Result<()> + Send,
) -> Result<(), Stopped> {
    let mut start = 0;
    while start < n {
        if start > 0 {
            py.check_signals()
                .map_err(|error| Stopped::Interrupted { error, done: start })?;
        }
        let end = start.saturating_add(pace.size()).min(n);
        let t0 = Instant::now();
        py.detach(|| piece(start..end))
            .map_err(|error| Stopped::Failed { error, done: start })?;
        pace.after(end - start, t0.elapsed().as_secs_f64());
        start = end;
    }
    Ok(())
}

/// How often [`watched`] looks for a pending signal \[s\].
const WATCH_SECONDS: f64 = 0.02;

/// Runs `work` with the GIL released on a thread of its own, while the calling thread
/// looks for a pending signal every [`WATCH_SECONDS`]: for work that cannot be cut into
/// pieces from outside (an avoidability check is one long search per encounter) but
/// asks its `go_on` often whether to continue. A signal's handler exception sets `stop`
/// (so `go_on` says no), waits for `work` to return and is returned as the error;
/// otherwise `work`'s result. A panic of `work` is a `ColavError` saying `what` was
/// running.
pub fn watched<R: Send>(
    py: Python<'_>,
    what: &str,
    work: impl FnOnce(&AtomicBool) -> R + Send,
) -> PyResult<R> {
    let stop = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let out = py.detach(|| {
        let caller = std::thread::current();
        let (stop_ref, caller_ref) = (&stop, &caller);
        std::thread::scope(|s| {
            let worker = s.spawn(move || {
                let out = errors::guard(what, || work(stop_ref));
                caller_ref.unpark();
                out
            });
            while !worker.is_finished() {
                std::thread::park_timeout(Duration::from_secs_f64(WATCH_SECONDS));
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        signal = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            worker
                .join()
                .expect("the guard catches the worker's panics")
        })
    });
    match signal {
        Some(e) => Err(e),
        None => Ok(out?),
    }
}
