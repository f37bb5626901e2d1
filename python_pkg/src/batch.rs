//! The native batch base: what `NativeVecEnv` ([`VecEnv`]) and `NativeMultiAgentVecEnv`
//! ([`MultiAgentVecEnv`]) share, written once. [`NativeBatch`] is their Python base
//! class `colavgym._native._NativeBatch` (no constructor of its own): the lock around
//! the env ([`NativeBatch::core`]), the opening of the env with the GIL released, the
//! reset argument checks (seed/seeds/mask), the checked, GIL-free step, and the methods
//! and read-only properties both classes have (`reset`, `reference_actions`,
//! `episode_state`, `config`, `num_envs`, …, `seeds`, `__repr__`).
//!
//! A pyo3 class cannot be generic, so the base holds either batch as a
//! [`BatchEnv`] trait object, which the shared methods drive; the subclasses reach their
//! own batch type through [`single`] / [`multi`].

use std::sync::{Mutex, MutexGuard, PoisonError, TryLockError};

use colav_env::episode::observation::ObsEntry;
use colav_vec_env::{BatchBuilder, BatchEnv, MultiAgentVecEnv, VecEnv, VecEnvError, View};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::convert::{bool_1d, copy_f32_2d, int_arg, seed_arg};
use crate::errors::{self, guard, Error};
use crate::interrupt::{self, Pace, Stopped};

/// The [`VecEnv`] of a `NativeVecEnv`'s batch.
pub fn single(env: &mut dyn BatchEnv) -> errors::Result<&mut VecEnv> {
    env.as_any_mut().downcast_mut().ok_or_else(|| {
        Error::internal("a NativeVecEnv holds a MultiAgentVecEnv (expected a VecEnv)")
    })
}

/// The [`MultiAgentVecEnv`] of a `NativeMultiAgentVecEnv`'s batch.
pub fn multi(env: &mut dyn BatchEnv) -> errors::Result<&mut MultiAgentVecEnv> {
    env.as_any_mut().downcast_mut().ok_or_else(|| {
        Error::internal("a NativeMultiAgentVecEnv holds a VecEnv (expected a MultiAgentVecEnv)")
    })
}

/// What a native class is, fixed when it is made: its name and the shapes of one env's
/// observation and action.
pub struct Kind {
    /// The Python class name (in `__repr__`).
    pub class: &'static str,
    /// What one env is called in messages: "env" or "formation".
    pub unit: &'static str,
    /// The shape of one env's observation: `[observation_dim]` or
    /// `[2, agent_observation_dim]`.
    pub observation: Vec<usize>,
    /// The shape of one env's action: `[action_dim]` or `[2, 2]` (agent, component).
    pub action: Vec<usize>,
}

/// The mutable part of a native batch, behind its lock.
pub struct Core {
    /// The env: a [`VecEnv`] or a [`MultiAgentVecEnv`]; `None` once closed (`close()`
    /// dropped it and its buffers).
    env: Option<Box<dyn BatchEnv>>,
    /// Actions copied from numpy before the GIL is released.
    pub actions: Vec<f32>,
    /// Why the batch is inconsistent, when it is: a panic, or a signal, stopped a step or
    /// reset midway (some envs done, the others not). Every step raises it as a
    /// `ColavError` until a full reset or `set_state` clears it.
    pub poisoned: Option<&'static str>,
    /// The pace of the pieces of a step ([`interrupt::step_pace`], adapted as it goes).
    step_pace: Pace,
    /// The pace of the pieces of a reset.
    reset_pace: Pace,
}

/// The refusal of a batch that a panic left inconsistent.
pub const POISONED_BY_PANIC: &str =
    "an earlier internal error left the batch inconsistent: call reset() (without a mask) first";
/// The refusal of a batch whose step a signal (Ctrl-C) stopped midway.
pub const POISONED_BY_STEP_SIGNAL: &str =
    "the batch was interrupted during step (some envs stepped, the others not): call \
     reset() (without a mask) or set_state() first";
/// The refusal of a batch whose reset a signal (Ctrl-C) stopped midway.
pub const POISONED_BY_RESET_SIGNAL: &str =
    "the batch was interrupted during reset (some envs reset, the others not): call \
     reset() (without a mask) or set_state() first";

/// The poison a stop midway leaves: after `done > 0` units some envs have changed and
/// the others not (`signal`: the poison of a signal; a panic has its own). A failure
/// before anything changed (a bad argument) leaves the batch as it was.
fn poison_of(stop: &Stopped, signal: &'static str) -> Option<&'static str> {
    match stop {
        Stopped::Interrupted { done, .. } if *done > 0 => Some(signal),
        Stopped::Failed { done, error } if *done > 0 || error.is_internal() => {
            Some(POISONED_BY_PANIC)
        }
        _ => None,
    }
}

impl Core {
    /// The env. [`NativeBatch::core`] hands out the core of an open batch only, and
    /// `close` takes the env under the same lock, so it is there.
    pub fn env(&self) -> &dyn BatchEnv {
        self.env
            .as_deref()
            .expect("NativeBatch::core hands out open batches only")
    }

    /// The env and the action buffer, side by side.
    pub fn env_and_actions(&mut self) -> (&mut dyn BatchEnv, &mut Vec<f32>) {
        let env = self
            .env
            .as_deref_mut()
            .expect("NativeBatch::core hands out open batches only");
        (env, &mut self.actions)
    }

    /// The env, to change it (see [`Core::env`]).
    pub fn env_mut(&mut self) -> &mut dyn BatchEnv {
        self.env
            .as_deref_mut()
            .expect("NativeBatch::core hands out open batches only")
    }

    /// One step of every env with `actions` (float32 `(num_envs, action_dim)`, checked
    /// and copied before anything is stepped: [`Core::load_actions`], then
    /// [`Core::step_loaded`]). Returns the envs whose episode ended in this step,
    /// ascending.
    pub fn step(&mut self, py: Python<'_>, actions: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
        self.load_actions(actions)?;
        self.step_loaded(py, &mut 0.0)?;
        let has_final = self.env().has_final();
        Ok((0..has_final.len()).filter(|&i| has_final[i]).collect())
    }

    /// Copies `actions` (float32 `(num_envs, action_dim)`) into the action buffer and
    /// checks them (finite) and the batch (not poisoned), before anything is stepped.
    pub fn load_actions(&mut self, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let (n, a) = (self.env().num_envs(), self.env().action_dim());
        copy_f32_2d(actions, "actions", n, a, &mut self.actions)?;
        if let Some(why) = self.poisoned {
            return Err(Error::internal(why).into());
        }
        Ok(self
            .env()
            .validate_actions(&self.actions)
            .map_err(Error::from)?)
    }

    /// One step of every env with the loaded actions ([`Core::load_actions`]), in env
    /// ranges ([`interrupt::step_pace`]): the GIL released around each, a pending
    /// signal checked between them. A signal midway raises its handler's exception
    /// (`KeyboardInterrupt`) and leaves the batch poisoned ([`POISONED_BY_STEP_SIGNAL`]);
    /// a panic poisons it too. Adds the seconds spent stepping (GIL released) to `spent`.
    pub fn step_loaded(&mut self, py: Python<'_>, spent: &mut f64) -> PyResult<()> {
        let n = self.env().num_envs();
        let mut pace = self.step_pace;
        let (env, acts) = self.env_and_actions();
        let acts = &*acts;
        let out = interrupt::in_pieces(py, n, &mut pace, |r| {
            let t0 = std::time::Instant::now();
            let res = guard("step", || env.step_range(acts, r));
            *spent += t0.elapsed().as_secs_f64();
            res?.map_err(Error::from)
        });
        self.step_pace = pace;
        if let Err(stop) = out {
            self.poisoned = poison_of(&stop, POISONED_BY_STEP_SIGNAL).or(self.poisoned);
            return Err(stop.into());
        }
        Ok(())
    }
}

/// A row-major copy of `data` as a numpy array of shape `[rows, row_shape…]`.
fn array_rows<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    data: &[T],
    rows: usize,
    row_shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let shape: Vec<usize> = std::iter::once(rows)
        .chain(row_shape.iter().copied())
        .collect();
    Ok(PyArray1::from_slice(py, data).reshape(shape)?.into_any())
}

/// The base class of the native envs (`colavgym._native._NativeBatch`): the env behind a
/// lock, the observation bounds and names, and the class's [`Kind`].
///
/// One env may be shared between Python threads: its calls are serialised by the lock
/// (a second thread waits, with the GIL released, until the first thread's call
/// returns) instead of failing with pyo3's "Already borrowed". What never changes after
/// construction (bounds, names, shapes) is read without the lock.
#[pyclass(module = "colavgym._native", name = "_NativeBatch", subclass, frozen)]
pub struct NativeBatch {
    core: Mutex<Core>,
    /// Lower bounds of (an agent's) observation entries.
    pub obs_low: Vec<f32>,
    /// Upper bounds of (an agent's) observation entries.
    pub obs_high: Vec<f32>,
    /// Names of (an agent's) observation entries.
    pub obs_names: Vec<String>,
    /// The class and its shapes.
    pub kind: Kind,
}

impl NativeBatch {
    /// Opens the env of class `kind` that `begin` sets up (named `<class>()` in a
    /// panic's message), the GIL released; its envs are built in pieces, a pending
    /// signal checked between them ([`interrupt::in_pieces`]: a batch of 10⁶ envs takes
    /// minutes). `layout` is the observation (of an agent) that `observation_low` and the
    /// rest describe.
    pub fn open<V: View>(
        py: Python<'_>,
        kind: Kind,
        layout: Vec<ObsEntry>,
        begin: impl FnOnce() -> Result<BatchBuilder<V>, VecEnvError> + Send,
    ) -> PyResult<Self> {
        let what = format!("{}()", kind.class);
        let mut b = py.detach(|| guard(&what, begin))?.map_err(Error::from)?;
        // One action row per env, sized by the caller's number of envs: reserved before
        // the envs are built, so that a batch too large for memory is a MemoryError, not
        // an abort.
        let (n, len) = (b.num_envs(), b.num_envs() * b.action_dim());
        let mut actions = Vec::new();
        actions.try_reserve_exact(len).map_err(|_| {
            Error::memory(format!(
                "cannot allocate {} bytes for the actions of {n} envs (out of memory: \
                 expected fewer envs)",
                len * std::mem::size_of::<f32>(),
            ))
        })?;
        actions.resize(len, 0.0);
        let mut pace = Pace::adaptive(interrupt::RESET_PIECE, 1);
        interrupt::in_pieces(py, n - b.built(), &mut pace, |r| {
            guard(&what, || b.add(r.len()))
        })?;
        let env = b.finish();
        let (substeps, threads) = (env.config().substeps(), env.num_threads());
        Ok(Self {
            obs_low: layout.iter().map(|e| e.low).collect(),
            obs_high: layout.iter().map(|e| e.high).collect(),
            obs_names: layout.into_iter().map(|e| e.name).collect(),
            kind,
            core: Mutex::new(Core {
                actions,
                poisoned: None,
                step_pace: interrupt::step_pace(substeps, threads),
                reset_pace: Pace::adaptive(interrupt::RESET_PIECE, 1),
                env: Some(Box::new(env)),
            }),
        })
    }

    /// The locked core. Tried with the GIL held; when another thread holds the lock, the
    /// GIL is released while waiting for it (that thread may need the GIL to finish), then
    /// the lock is tried again. A panic while locked is already reported by `guard` and
    /// marks the core `poisoned`, so a poisoned mutex is taken over as it is.
    ///
    /// A `ColavError` once the batch is closed (`close()` released the env).
    pub fn core(&self, py: Python<'_>) -> errors::Result<MutexGuard<'_, Core>> {
        let core = self.lock(py);
        if core.env.is_none() {
            return Err(Error::internal(format!(
                "{}: the env is closed (close() released its native envs and buffers; make \
                 a new one)",
                self.kind.class
            )));
        }
        Ok(core)
    }

    /// The locked core, open or closed ([`NativeBatch::core`]).
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, Core> {
        loop {
            match self.core.try_lock() {
                Ok(g) => return g,
                Err(TryLockError::Poisoned(e)) => return e.into_inner(),
                Err(TryLockError::WouldBlock) => {
                    py.detach(|| drop(self.core.lock().unwrap_or_else(PoisonError::into_inner)))
                }
            }
        }
    }
}

#[pymethods]
impl NativeBatch {
    /// Resets the envs (formations) selected by `mask` (all when `None`): env `i` gets
    /// `seeds[i]`, or `seed + i`, or continues its own episode sequence. Returns the
    /// observations float32, `(num_envs, observation_dim)` of a `NativeVecEnv` or
    /// `(num_envs, 2, agent_observation_dim)` of a `NativeMultiAgentVecEnv` (a copy;
    /// unselected rows are unchanged).
    #[pyo3(signature = (seed=None, seeds=None, mask=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
        seeds: Option<Vec<Bound<'py, PyAny>>>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut locked = self.core(py)?;
        let core = &mut *locked;
        let n = core.env().num_envs();
        let seed = match seed {
            Some(s) if !s.is_none() => Some(seed_arg(s, "seed")?),
            _ => None,
        };
        let seeds = match seeds {
            Some(list) => Some(
                list.iter()
                    .enumerate()
                    .map(|(i, s)| seed_arg(s, &format!("seeds[{i}]")))
                    .collect::<errors::Result<Vec<u64>>>()?,
            ),
            None => None,
        };
        if seed.is_some() && seeds.is_some() {
            return Err(Error::invalid("give seed or seeds, not both").into());
        }
        let mask = match mask {
            Some(m) if !m.is_none() => Some(bool_1d(m, "reset_mask", n)?),
            _ => None,
        };
        let mut pace = core.reset_pace;
        let env = core.env_mut();
        let full = mask.is_none();
        let out = interrupt::in_pieces(py, n, &mut pace, |r| {
            guard("reset", || {
                env.reset_range(seed, seeds.as_deref(), mask.as_deref(), r)
            })?
            .map_err(Error::from)
        });
        core.reset_pace = pace;
        if let Err(stop) = out {
            core.poisoned = poison_of(&stop, POISONED_BY_RESET_SIGNAL).or(core.poisoned);
            return Err(stop.into());
        }
        if full {
            core.poisoned = None;
        }
        array_rows(py, core.env().observations(), n, &self.kind.observation)
    }

    /// The reference (CAA/NSB) policy's action for every env's current state, float32
    /// `(num_envs, action_dim)` of a `NativeVecEnv` or `(num_envs, 2, 2)` (per agent) of
    /// a `NativeMultiAgentVecEnv`. Envs waiting for a next-step reset get zeros.
    fn reference_actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut locked = self.core(py)?;
        let core = &mut *locked;
        let n = core.env().num_envs();
        let mut out = vec![0f32; n * core.env().action_dim()];
        let a = core.env().action_dim();
        let mut pace = Pace::adaptive(interrupt::REFERENCE_PIECE, 1);
        let env = core.env_mut();
        let mut rest = &mut out[..];
        interrupt::in_pieces(py, n, &mut pace, |r| {
            let rows = std::mem::take(&mut rest).split_at_mut(r.len() * a);
            rest = rows.1;
            guard("reference_actions", || {
                env.reference_actions_range(rows.0, r)
            })?
            .map_err(Error::from)
        })?;
        array_rows(py, &out, n, &self.kind.action)
    }

    /// What a renderer needs of env (formation) `index` (NED metres and radians):
    /// `vessels` (n, 6) `[x, y, psi, u, v, r]`; `obstacles` (m, 5) `[x, y, heading,
    /// speed, radius]`; `waypoints` (k, 2); `next_waypoint`; `path_point` `[x, y, gamma]`
    /// at θ; `barycenter`, `barycenter_velocity`; `system_radius`, `vessel_radius`; the
    /// policy's `mode` (0/1/2) and `mode_name`; `vision_cones` (m, 5) `[bearing,
    /// half_width, distance, in_range, active]` of the extended vision cones (5.11) the
    /// policy built at its last decision (from the barycenter then, with the α₀ it used;
    /// zero rows before its first decision, `in_range` 0 and zero width for an obstacle
    /// without a cone); `avoiding` and `policy_path_point`; `d_ca` (the policy's
    /// collision-avoidance range \[m\], from the system circle); `time`, `duration`,
    /// `terminated`, `truncated`.
    fn episode_state<'py>(
        &self,
        py: Python<'py>,
        index: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let index = int_arg(index, "index")?;
        let core = self.core(py)?;
        let n = core.env().num_envs();
        if index < 0 || index as usize >= n {
            return Err(Error::invalid(format!(
                "{} index {index} is out of range (expected 0..{n})",
                self.kind.unit
            ))
            .into());
        }
        crate::state::episode_state(py, core.env(), index as usize)
    }

    /// Tests only: steps and resets in pieces of `envs` envs (None: paced by the work,
    /// `interrupt::step_pace`); the results are the same for any size.
    #[pyo3(signature = (envs))]
    fn _set_piece_envs(&self, py: Python<'_>, envs: Option<usize>) -> PyResult<()> {
        if envs == Some(0) {
            return Err(Error::invalid("_set_piece_envs: envs = 0, expected at least 1").into());
        }
        let mut core = self.core(py)?;
        let (substeps, threads) = (core.env().config().substeps(), core.env().num_threads());
        (core.step_pace, core.reset_pace) = match envs {
            Some(k) => (Pace::fixed(k), Pace::fixed(k)),
            None => (
                interrupt::step_pace(substeps, threads),
                Pace::adaptive(interrupt::RESET_PIECE, 1),
            ),
        };
        Ok(())
    }

    /// The config in use, as a nested dict (every field).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::convert::table_to_dict(py, &self.core(py)?.env().config().to_table())
    }

    /// Number of envs (formations).
    #[getter]
    fn num_envs(&self, py: Python<'_>) -> PyResult<usize> {
        Ok(self.core(py)?.env().num_envs())
    }
    /// The action level: "guidance", "vessel" or "actuator" (a `NativeMultiAgentVecEnv`:
    /// "vessel" or "actuator").
    #[getter]
    fn action_level(&self, py: Python<'_>) -> PyResult<&'static str> {
        Ok(self.core(py)?.env().config().action_level.name())
    }
    /// Threads of the env's pool.
    #[getter]
    fn num_threads(&self, py: Python<'_>) -> PyResult<usize> {
        Ok(self.core(py)?.env().num_threads())
    }
    /// "next_step", "same_step" or "disabled".
    #[getter]
    fn autoreset_mode(&self, py: Python<'_>) -> PyResult<&'static str> {
        Ok(self.core(py)?.env().autoreset_mode().name())
    }
    /// Lower bounds of the observation entries (an agent's), float32 `(D,)`.
    #[getter]
    fn observation_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs_low)
    }
    /// Upper bounds of the observation entries (an agent's), float32 `(D,)`.
    #[getter]
    fn observation_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs_high)
    }
    /// Names of the observation entries (an agent's).
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.obs_names.clone()
    }
    /// Seed of each env's (formation's) current episode sequence.
    #[getter]
    fn seeds(&self, py: Python<'_>) -> PyResult<Vec<u64>> {
        let core = self.core(py)?;
        Ok((0..core.env().num_envs())
            .map(|i| core.env().seed(i))
            .collect())
    }

    /// The state of every env (formation) — episodes, reference policies, reset
    /// bookkeeping, the last step's outputs — as bytes: versioned, checksummed and tied
    /// to this batch's set-up (config, scenarios, autoreset mode, number of envs, single-
    /// or multi-agent); restore with `set_state`.
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut core = self.core(py)?;
        let env = core.env_mut();
        let bytes = if env.as_any_mut().is::<VecEnv>() {
            single(env)?.state()
        } else {
            multi(env)?.state()
        };
        Ok(PyBytes::new(py, &bytes))
    }

    /// Restores a state from `get_state` of a batch of the same set-up; afterwards this
    /// batch continues exactly as the saved one would have. Bytes of another set-up,
    /// another format version, no state at all, or a state truncated, extended, damaged
    /// (checksum) or describing no state the batch can be in raise `InvalidInputError`
    /// naming what is wrong, and leave the batch unchanged.
    fn set_state(&self, py: Python<'_>, state: &[u8]) -> PyResult<()> {
        let mut core = self.core(py)?;
        let env = core.env_mut();
        let restore = || -> errors::Result<()> {
            if env.as_any_mut().is::<VecEnv>() {
                Ok(single(env)?.set_state(state)?)
            } else {
                Ok(multi(env)?.set_state(state)?)
            }
        };
        py.detach(|| guard("set_state", restore))??;
        core.poisoned = None;
        Ok(())
    }

    /// Releases the native envs and buffers (the GIL released while they are dropped):
    /// every later call raises `ColavError` saying the env is closed. Closing twice is
    /// fine.
    fn close(&self, py: Python<'_>) {
        let mut core = self.lock(py);
        let env = core.env.take();
        core.actions = Vec::new();
        drop(core);
        py.detach(|| drop(env));
    }

    /// Whether `close()` released the env.
    #[getter]
    fn closed(&self, py: Python<'_>) -> bool {
        self.lock(py).env.is_none()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let class = self.kind.class;
        let Ok(mut core) = self.core(py) else {
            return format!("{class}(closed)");
        };
        // The single-agent env's vessel count (a formation always has two).
        let is_single = core.env_mut().as_any_mut().is::<VecEnv>();
        let (e, cfg) = (core.env(), core.env().config());
        let vessels = if is_single {
            format!(", num_vessels={}", cfg.num_vessels)
        } else {
            String::new()
        };
        format!(
            "{class}(num_envs={}{vessels}, action_level={:?}, num_threads={}, autoreset_mode={:?})",
            e.num_envs(),
            cfg.action_level.name(),
            e.num_threads(),
            e.autoreset_mode().name()
        )
    }
}
