//! The thin pyo3 layer of colavgym: conversion, validation, GIL release and error mapping.
//! Behaviour lives in the Rust crates; this module only exposes them to Python as the
//! private module `colavgym._native` (the Gymnasium classes are in Python).
//!
//! - [`NativeVecEnv`] wraps [`VecEnv`]: numpy in, numpy out. Every argument is checked
//!   (type, shape, dtype) before anything runs, inputs are copied into Rust-owned buffers
//!   while the GIL is held, and the GIL is released around the batched step.
//! - `runner::NativeRun` runs one scenario file step by step and records every physics
//!   step (the CLI's `run` and `reproduce`); `runner::reproduction` runs the thesis set.
//! - Errors map onto one Python hierarchy in `errors`; panics become `ColavError`.

use std::path::PathBuf;

use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{observation_layout, CollisionKind, ObsGroup, MAX_OBSTACLES};
use colav_env::evaluation::Situation;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::{embedded, ScenarioSpec};
use colav_vec_env::stats::STAT_NAMES;
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv, STATS_LEN};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::{Mutex, MutexGuard, PoisonError, TryLockError};

mod avoid;
mod convert;
mod errors;
mod multi;
mod plant;
mod runner;
mod state;

use convert::{array2, bool_1d, copy_f32_2d, gather_rows, table};
use errors::{guard, Error};

/// `num_envs` episodes of colavgym stepped in parallel, with the reference policy.
///
/// One env may be shared between Python threads: its calls are serialised by a lock
/// (a second thread waits, with the GIL released, until the first thread's call
/// returns) instead of failing with pyo3's "Already borrowed". What never changes after
/// construction (dimensions, bounds, names) is read without the lock.
#[pyclass(module = "colavgym._native", frozen)]
pub struct NativeVecEnv {
    core: Mutex<Core>,
    obs_low: Vec<f32>,
    obs_high: Vec<f32>,
    obs_names: Vec<String>,
}

/// The mutable part of a [`NativeVecEnv`], behind its lock.
struct Core {
    env: VecEnv,
    /// Actions copied from numpy before the GIL is released.
    actions: Vec<f32>,
    /// Set when a panic interrupted a step; cleared by a full reset.
    poisoned: bool,
}

impl NativeVecEnv {
    /// The locked core. Tried with the GIL held; when another thread holds the lock, the
    /// GIL is released while waiting for it (that thread may need the GIL to finish), then
    /// the lock is tried again. A panic while locked is already reported by `guard` and
    /// marks the core `poisoned`, so a poisoned mutex is taken over as it is.
    fn core(&self, py: Python<'_>) -> MutexGuard<'_, Core> {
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

/// The config of an env with `num_vessels` vessels: defaults, then the `[config]` of the
/// scenario files (which must agree), then `overrides`.
fn build_config(
    num_vessels: usize,
    overrides: &toml::Table,
    scenarios: &[(String, ScenarioSpec)],
) -> errors::Result<EnvConfig> {
    let mut base = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    let mut first: Option<(&str, EnvConfig)> = None;
    for (file, spec) in scenarios {
        if spec.num_vessels != num_vessels {
            return Err(Error::config(format!(
                "{file}: num_vessels = {}, expected {num_vessels} (the env's number of vessels)",
                spec.num_vessels
            )));
        }
        let cfg = spec
            .config(&base)
            .map_err(|e| Error::config(format!("{file}: {e}")))?;
        match &first {
            None => first = Some((file, cfg)),
            Some((f0, c0)) if *c0 != cfg => {
                return Err(Error::config(format!(
                    "scenario files {f0} and {file} set different [config] overrides \
                     (expected scenarios of one env to share one config)"
                )))
            }
            Some(_) => {}
        }
    }
    if let Some((_, c)) = first {
        base = c;
    }
    let cfg = base
        .with_overrides(overrides)
        .map_err(|e| locate_unknown(e.to_string(), overrides))?;
    if cfg.num_vessels != num_vessels {
        return Err(Error::config(format!(
            "num_vessels = {} cannot be overridden (expected {num_vessels}, fixed by the env)",
            cfg.num_vessels
        )));
    }
    Ok(cfg)
}

/// Names the full dotted path of an unknown field that serde reports by its last name
/// only (``unknown field `k_fff` `` → ``usv.autopilot.k_fff``), looked up in `given`.
fn locate_unknown(message: String, given: &toml::Table) -> Error {
    let name = message
        .split_once("unknown field `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(name, _)| name.to_owned());
    match name.and_then(|n| find_key(given, &n, "")) {
        Some(path) if path.contains('.') => Error::config(format!("{path}: {message}")),
        _ => Error::config(message),
    }
}

/// The dotted path of the first key `name` in `t` (depth first).
fn find_key(t: &toml::Table, name: &str, prefix: &str) -> Option<String> {
    for (k, v) in t {
        let path = format!("{prefix}{k}");
        if k == name {
            return Some(path);
        }
        if let toml::Value::Table(sub) = v {
            if let Some(p) = find_key(sub, name, &format!("{path}.")) {
                return Some(p);
            }
        }
    }
    None
}

/// Sampler parameters from a table over the defaults.
fn sampler_params(t: toml::Table, num_vessels: usize) -> errors::Result<SamplerParams> {
    let mut p: SamplerParams = toml::Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| {
            Error::config(format!(
                "sampler: {} (expected SamplerParams fields, see colav_env::scenario::sampler)",
                e.message()
            ))
        })?;
    p.num_vessels = num_vessels;
    p.validate()
        .map_err(|e| Error::config(format!("sampler.{e}")))?;
    Ok(p)
}

/// The autoreset mode named `mode`: its name (`next_step`, …) or, as gymnasium's
/// `AutoresetMode` values spell them, its variant name (`NextStep`, …).
fn autoreset(mode: &str) -> errors::Result<AutoresetMode> {
    AutoresetMode::parse(mode)
        .or_else(|e| {
            AutoresetMode::ALL
                .into_iter()
                .find(|m| format!("{m:?}") == mode)
                .ok_or(e)
        })
        .map_err(|e| Error::invalid(e.to_string()))
}

/// Largest `num_envs` of one `NativeVecEnv`: 2^20 envs, about 4 KiB of buffers and
/// episode state each (some 4 GiB in all). Checked before anything is allocated, so a
/// huge batch is an `InvalidInputError` instead of an aborted interpreter.
pub const MAX_NUM_ENVS: i64 = 1 << 20;

/// Largest `num_threads` of one `NativeVecEnv` (each is an OS thread of its pool).
pub const MAX_NUM_THREADS: i64 = 256;

/// A count argument in `1..=max`.
fn count(what: &str, v: i64, max: i64) -> errors::Result<usize> {
    if !(1..=max).contains(&v) {
        return Err(Error::invalid(format!(
            "{what} = {v} is out of range (expected 1 to {max})"
        )));
    }
    Ok(v as usize)
}

/// The checked constructor arguments of a native env (`NativeVecEnv`,
/// `NativeMultiVecEnv`): counts, config, scenario source and autoreset mode.
struct Setup {
    cfg: EnvConfig,
    source: ScenarioSource,
    num_envs: usize,
    num_threads: usize,
    mode: AutoresetMode,
}

impl Setup {
    /// Checks the constructor arguments: `config` EnvConfig overrides (dict or TOML
    /// text); `scenarios` (files) or `sampler` (SamplerParams overrides), not both.
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: i64,
        num_vessels: i64,
        config: Option<&Bound<'_, PyAny>>,
        sampler: Option<&Bound<'_, PyAny>>,
        scenarios: Option<Vec<PathBuf>>,
        num_threads: i64,
        autoreset_mode: &str,
    ) -> PyResult<Self> {
        let num_envs = count("num_envs", num_envs, MAX_NUM_ENVS)?;
        let num_threads = count("num_threads", num_threads, MAX_NUM_THREADS)?;
        // A negative count is refused like 0.
        let num_vessels = usize::try_from(num_vessels).unwrap_or(0);
        colav_env::config::check_num_vessels(num_vessels).map_err(Error::from)?;
        let mode = autoreset(autoreset_mode)?;
        let overrides = match config {
            Some(c) if !c.is_none() => table(c, "config")?,
            _ => toml::Table::new(),
        };
        let sampler = match sampler {
            Some(s) if !s.is_none() => Some(table(s, "sampler")?),
            _ => None,
        };
        let files = scenarios.unwrap_or_default();
        if sampler.is_some() && !files.is_empty() {
            return Err(Error::config(
                "give either scenarios (files) or sampler parameters, not both",
            )
            .into());
        }
        let read = files
            .iter()
            .map(|f| ScenarioFile::load(f))
            .collect::<Result<Vec<_>, _>>()
            .map_err(Error::from)?;
        let specs: Vec<(String, ScenarioSpec)> = read
            .iter()
            .map(|(f, s)| (f.clone(), s.spec.clone()))
            .collect();
        let cfg = build_config(num_vessels, &overrides, &specs)?;
        let source = if read.is_empty() {
            ScenarioSource::Sampler(sampler_params(sampler.unwrap_or_default(), num_vessels)?)
        } else {
            ScenarioSource::Fixed(read.into_iter().map(|(_, s)| s).collect())
        };
        Ok(Self {
            cfg,
            source,
            num_envs,
            num_threads,
            mode,
        })
    }
}

#[pymethods]
impl NativeVecEnv {
    /// `num_envs` envs of `num_vessels` vessels. `config`: EnvConfig overrides (dict or
    /// TOML text). Scenarios: `scenarios` (scenario file paths, chosen per episode) or
    /// `sampler` (SamplerParams overrides, dict or TOML text), not both; the sampler with
    /// its defaults when neither is given.
    #[new]
    #[pyo3(signature = (num_envs, *, num_vessels=2, config=None, sampler=None, scenarios=None, num_threads=1, autoreset_mode="next_step"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        num_envs: i64,
        num_vessels: i64,
        config: Option<&Bound<'_, PyAny>>,
        sampler: Option<&Bound<'_, PyAny>>,
        scenarios: Option<Vec<PathBuf>>,
        num_threads: i64,
        autoreset_mode: &str,
    ) -> PyResult<Self> {
        let Setup {
            cfg,
            source,
            num_envs,
            num_threads,
            mode,
        } = Setup::new(
            num_envs,
            num_vessels,
            config,
            sampler,
            scenarios,
            num_threads,
            autoreset_mode,
        )?;
        let layout = observation_layout(&cfg);
        let env = py
            .detach(|| {
                guard("NativeVecEnv()", || {
                    VecEnv::new(cfg, source, num_envs, num_threads, mode)
                })
            })?
            .map_err(Error::from)?;
        Ok(Self {
            obs_low: layout.iter().map(|e| e.low).collect(),
            obs_high: layout.iter().map(|e| e.high).collect(),
            obs_names: layout.into_iter().map(|e| e.name).collect(),
            core: Mutex::new(Core {
                actions: vec![0.0; env.num_envs() * env.action_dim()],
                poisoned: false,
                env,
            }),
        })
    }

    /// Resets the envs selected by `mask` (all when `None`): env `i` gets `seeds[i]`, or
    /// `seed + i`, or continues its own episode sequence. Returns the observations
    /// `(num_envs, observation_dim)` float32 (a copy; unselected rows are unchanged).
    #[pyo3(signature = (seed=None, seeds=None, mask=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
        seeds: Option<Vec<u64>>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let n = core.env.num_envs();
        if seed.is_some() && seeds.is_some() {
            return Err(Error::invalid("give seed or seeds, not both").into());
        }
        let mask = match mask {
            Some(m) if !m.is_none() => Some(bool_1d(m, "reset_mask", n)?),
            _ => None,
        };
        let env = &mut core.env;
        let full = mask.is_none();
        let out = py.detach(|| {
            guard("reset", || {
                env.reset(seed, seeds.as_deref(), mask.as_deref())
            })
        });
        let out = out.inspect_err(|_| core.poisoned = true)?;
        out.map_err(Error::from)?;
        if full {
            core.poisoned = false;
        }
        array2(py, core.env.observations(), n, core.env.observation_dim())
    }

    /// One step of every env with `actions` (numpy float32, `(num_envs, action_dim)`,
    /// each in [-1, 1]; finite). Checked before anything is stepped. Returns `(obs,
    /// rewards f32, terminated, truncated, has_final, final_obs, stats)`, all copies:
    /// `has_final[i]` marks an episode that ended in this step. `stats` (float64,
    /// `STAT_NAMES` columns) and `final_obs` (meaningful in same-step mode) have one row
    /// per such env, in ascending env order (`numpy.flatnonzero(has_final)`): only the
    /// ended rows are copied, not `num_envs` rows every step. Both are `None` when no
    /// episode ended.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Option<Bound<'py, PyArray2<f32>>>,
        Option<Bound<'py, PyArray2<f64>>>,
    )> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let (n, a, d) = (
            core.env.num_envs(),
            core.env.action_dim(),
            core.env.observation_dim(),
        );
        copy_f32_2d(actions, "actions", n, a, &mut core.actions)?;
        if core.poisoned {
            return Err(Error::internal(
                "an earlier internal error left the batch inconsistent: call reset() (without a mask) first",
            )
            .into());
        }
        let (env, acts) = (&mut core.env, &core.actions);
        let out = py.detach(|| guard("step", || env.step(acts)));
        let out = out.inspect_err(|_| core.poisoned = true)?;
        out.map_err(Error::from)?;
        let e = &core.env;
        // Copy the rows of the envs whose episode ended, and nothing when none did.
        let ended: Vec<usize> = (0..n).filter(|&i| e.has_final()[i]).collect();
        let (final_obs, stats) = if ended.is_empty() {
            (None, None)
        } else {
            (
                Some(gather_rows(py, e.final_observations(), d, &ended)?),
                Some(gather_rows(py, e.stats(), STATS_LEN, &ended)?),
            )
        };
        Ok((
            array2(py, e.observations(), n, d)?,
            PyArray1::from_slice(py, e.rewards()),
            PyArray1::from_slice(py, e.terminated()),
            PyArray1::from_slice(py, e.truncated()),
            PyArray1::from_slice(py, e.has_final()),
            final_obs,
            stats,
        ))
    }

    /// The reference (CAA/NSB) policy's action for every env's current state,
    /// `(num_envs, action_dim)` float32. Envs waiting for a next-step reset get zeros.
    fn reference_actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let (n, a) = (core.env.num_envs(), core.env.action_dim());
        let mut out = vec![0f32; n * a];
        let env = &mut core.env;
        let res = py.detach(|| guard("reference_actions", || env.reference_actions(&mut out)))?;
        res.map_err(Error::from)?;
        array2(py, &out, n, a)
    }

    /// Benchmark hook: runs `steps` batched steps of `actions` entirely in Rust (no numpy
    /// conversion, GIL released) and returns the wall time in seconds. `colavgym bench`
    /// compares it with `step` to report the binding's overhead.
    fn _time_rust_steps(
        &self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        steps: u32,
    ) -> PyResult<f64> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let (n, a) = (core.env.num_envs(), core.env.action_dim());
        copy_f32_2d(actions, "actions", n, a, &mut core.actions)?;
        let (env, acts) = (&mut core.env, &core.actions);
        let res = py.detach(|| {
            guard("_time_rust_steps", || {
                let t0 = std::time::Instant::now();
                for _ in 0..steps {
                    env.step(acts)?;
                }
                Ok::<f64, colav_vec_env::VecEnvError>(t0.elapsed().as_secs_f64())
            })
        });
        let res = res.inspect_err(|_| core.poisoned = true)?;
        Ok(res.map_err(Error::from)?)
    }

    /// What a renderer needs of env `index` (NED metres and radians): `vessels` (n, 6)
    /// `[x, y, psi, u, v, r]`; `obstacles` (m, 5) `[x, y, heading, speed, radius]`;
    /// `waypoints` (k, 2); `next_waypoint`; `path_point` `[x, y, gamma]` at θ;
    /// `barycenter`, `barycenter_velocity`; `system_radius`, `vessel_radius`; the policy's
    /// `mode` (0/1/2) and `mode_name`; `vision_cones` (m, 5) `[bearing, half_width,
    /// distance, in_range, active]` of the extended vision cones (5.11) the policy built
    /// at its last decision (from the barycenter then, with the α₀ it used; zero rows
    /// before its first decision, `in_range` 0 and zero width for an obstacle without a
    /// cone); `avoiding` and `policy_path_point`; `time`, `duration`, `terminated`,
    /// `truncated`.
    fn episode_state<'py>(&self, py: Python<'py>, index: i64) -> PyResult<Bound<'py, PyDict>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let n = core.env.num_envs();
        if index < 0 || index as usize >= n {
            return Err(Error::invalid(format!(
                "env index {index} is out of range (expected 0..{n})"
            ))
            .into());
        }
        state::episode_state(py, &core.env, index as usize)
    }

    /// Avoidability of the encounters of `seeds` (each the first episode of an env
    /// seeded so, as `reset(seeds=...)` starts it): the reference run and every manoeuvre
    /// of `grid` (a dict or TOML text over `default_avoidability_grid()`; None for the
    /// defaults) through the real episode, on the env's threads with the GIL released.
    /// Returns one dict per seed, in order (keys `AVOIDABILITY_KEYS`: seed, avoidable, best_clearance [m], best, tried,
    /// avoided, reference_collided, reference_clearance [m], dca_entry_time [s]). Costs
    /// about 1 CPU s per encounter with the default grid. Does not touch the envs.
    #[pyo3(signature = (seeds, grid=None))]
    fn avoidability<'py>(
        &self,
        py: Python<'py>,
        seeds: &Bound<'py, PyAny>,
        grid: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, pyo3::types::PyList>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        avoid::avoidability(py, &core.env, seeds, grid)
    }

    /// The state of every env (episodes, reference policies, reset bookkeeping, the last
    /// step's outputs) as bytes, versioned and tied to this env's set-up (config,
    /// scenarios, autoreset mode, number of envs); restore with `set_state`.
    fn get_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        PyBytes::new(py, &core.env.state())
    }

    /// Restores a state from `get_state` of an env of the same set-up; afterwards this
    /// env continues exactly as the saved one would have. Bytes of another set-up,
    /// another format version or no state at all raise `InvalidInputError` and leave the
    /// env unchanged.
    fn set_state(&self, py: Python<'_>, state: &[u8]) -> PyResult<()> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.set_state(state).map_err(Error::from)?;
        core.poisoned = false;
        Ok(())
    }

    /// The config in use, as TOML text (every field).
    fn config_toml(&self, py: Python<'_>) -> String {
        let mut locked = self.core(py);
        let core = &mut *locked;
        toml::to_string(&core.env.config().to_table()).unwrap_or_default()
    }

    /// The config in use, as a nested dict (every field).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        convert::table_to_dict(py, &core.env.config().to_table())
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self, py: Python<'_>) -> usize {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.num_envs()
    }
    /// Observation entries per env.
    #[getter]
    fn observation_dim(&self, py: Python<'_>) -> usize {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.observation_dim()
    }
    /// Action components per env.
    #[getter]
    fn action_dim(&self, py: Python<'_>) -> usize {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.action_dim()
    }
    /// Number of vessels (1 or 2).
    #[getter]
    fn num_vessels(&self, py: Python<'_>) -> usize {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.config().num_vessels
    }
    /// The action level: "guidance", "vessel" or "actuator".
    #[getter]
    fn action_level(&self, py: Python<'_>) -> &'static str {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.config().action_level.name()
    }
    /// Threads of the env's pool.
    #[getter]
    fn num_threads(&self, py: Python<'_>) -> usize {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.num_threads()
    }
    /// "next_step", "same_step" or "disabled".
    #[getter]
    fn autoreset_mode(&self, py: Python<'_>) -> &'static str {
        let mut locked = self.core(py);
        let core = &mut *locked;
        core.env.autoreset_mode().name()
    }
    /// Lower bounds of the observation entries, float32 `(observation_dim,)`.
    #[getter]
    fn observation_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs_low)
    }
    /// Upper bounds of the observation entries, float32 `(observation_dim,)`.
    #[getter]
    fn observation_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs_high)
    }
    /// Names of the observation entries.
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.obs_names.clone()
    }
    /// Names of the columns of `stats` (`stat_columns()` has their units and meanings).
    #[getter]
    fn stat_names(&self) -> Vec<&'static str> {
        STAT_NAMES.to_vec()
    }
    /// Seed of each env's current episode sequence.
    #[getter]
    fn seeds(&self, py: Python<'_>) -> Vec<u64> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        (0..core.env.num_envs()).map(|i| core.env.seed(i)).collect()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let mut locked = self.core(py);
        let core = &mut *locked;
        format!(
            "NativeVecEnv(num_envs={}, num_vessels={}, action_level={:?}, num_threads={}, autoreset_mode={:?})",
            core.env.num_envs(),
            core.env.config().num_vessels,
            core.env.config().action_level.name(),
            core.env.num_threads(),
            core.env.autoreset_mode().name()
        )
    }
}

/// The default config of an env with `num_vessels` vessels, as a nested dict.
#[pyfunction]
#[pyo3(signature = (num_vessels=2))]
fn default_config(py: Python<'_>, num_vessels: usize) -> PyResult<Bound<'_, PyDict>> {
    let cfg = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    convert::table_to_dict(py, &cfg.to_table())
}

/// The observation's field table (`colav_env::episode::observation`), one dict per field:
/// `group` (header, vessel, obstacle), `name` (with `{i}`/`{k}` for the block index),
/// `unit`, `scale`, `low`, `high`, `meaning`, `offset` (index of the field in block 0)
/// and `stride` (entries per block; 0 for the header).
#[pyfunction]
fn observation_fields(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let mut out = Vec::new();
    for group in ObsGroup::ALL {
        let stride = match group {
            ObsGroup::Header => 0,
            _ => group.fields().len(),
        };
        for (slot, f) in group.fields().iter().enumerate() {
            let d = PyDict::new(py);
            d.set_item("group", group.name())?;
            d.set_item("name", f.name)?;
            d.set_item("unit", f.unit)?;
            d.set_item("scale", f.scale)?;
            d.set_item("low", f.low)?;
            d.set_item("high", f.high)?;
            d.set_item("meaning", f.meaning)?;
            d.set_item("offset", group.entry(0, slot))?;
            d.set_item("stride", stride)?;
            out.push(d);
        }
    }
    Ok(out)
}

/// The action's component table of `level` (`colav_env::episode::action`), one dict per
/// component: `name` (with `{i}` for the vessel index), `meaning`, `unit`, `range` (the
/// physical value at −1, 0 and +1 in terms of the config keys), `values` (those three
/// values under the default config of `num_vessels` vessels and desired speed `u_d`
/// [m/s]), `offset` (index in block 0) and `stride` (components per vessel block; 0 for
/// `guidance`, which has one block).
#[pyfunction]
#[pyo3(signature = (level, num_vessels=2, u_d=5.0))]
fn action_fields<'py>(
    py: Python<'py>,
    level: &str,
    num_vessels: usize,
    u_d: f64,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    use colav_env::episode::action::{action_blocks, action_fields};
    let level = ActionLevel::parse(level).map_err(|e| errors::Error::config(e.to_string()))?;
    let cfg = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    let fields = action_fields(level);
    let stride = if action_blocks(level, 2) > 1 {
        fields.len()
    } else {
        0
    };
    let mut out = Vec::new();
    for (slot, f) in fields.iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("name", f.name)?;
        d.set_item("meaning", f.meaning)?;
        d.set_item("unit", f.unit)?;
        d.set_item("range", f.range.to_vec())?;
        d.set_item(
            "values",
            [-1.0, 0.0, 1.0].map(|a| (f.decode)(&cfg, u_d, a)).to_vec(),
        )?;
        d.set_item("offset", slot)?;
        d.set_item("stride", stride)?;
        out.push(d);
    }
    Ok(out)
}

/// The reward table (`colav_env::episode::reward::REWARD_PARAMS`), one dict per
/// `RewardWeights` field in field order: `name`, `when` (`physics_step`, `terminal`, or
/// `scale` for a saturation scale), `sign` (+1 bonus, −1 penalty, 0 scale), `formula`
/// (the term without its weight; for a scale, the name of its term), `unit`, `meaning`
/// and `default` (its value in the default config of `num_vessels` vessels).
#[pyfunction]
#[pyo3(signature = (num_vessels=2))]
fn reward_params(py: Python<'_>, num_vessels: usize) -> PyResult<Vec<Bound<'_, PyDict>>> {
    use colav_env::episode::reward::REWARD_PARAMS;
    let cfg = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    let mut out = Vec::new();
    for p in &REWARD_PARAMS {
        let d = PyDict::new(py);
        d.set_item("name", p.name)?;
        d.set_item("when", p.when.name())?;
        d.set_item("sign", p.sign)?;
        d.set_item("formula", p.formula)?;
        d.set_item("unit", p.unit)?;
        d.set_item("meaning", p.meaning)?;
        d.set_item("default", (p.value)(&cfg.reward))?;
        out.push(d);
    }
    Ok(out)
}

/// The default sampler parameters, as a dict (`duration` absent means automatic).
#[pyfunction]
fn default_sampler(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let t = toml::Table::try_from(SamplerParams::default())
        .map_err(|e| Error::internal(format!("sampler defaults: {e}")))?;
    convert::table_to_dict(py, &t)
}

/// The columns of the statistics rows, in order, each a dict `name`, `unit`, `meaning`
/// (`colav_vec_env::stats::COLUMNS`, the one declaration of the schema).
#[pyfunction]
fn stat_columns(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    colav_vec_env::stats::COLUMNS
        .iter()
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("name", c.name)?;
            d.set_item("unit", c.unit)?;
            d.set_item("meaning", c.meaning)?;
            Ok(d)
        })
        .collect()
}

/// Reads and validates a scenario (a file path or a built-in name such as
/// `thesis/05_head_on`), its `[config]` and its `[policy]` tables; returns it as a dict
/// (TOML's structure).
#[pyfunction]
fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let (file, read) = ScenarioFile::load(&path).map_err(Error::from)?;
    let spec = &read.spec;
    let base = EnvConfig {
        num_vessels: spec.num_vessels,
        ..EnvConfig::default()
    };
    spec.config(&base)
        .map_err(|e| Error::config(format!("{file}: {e}")))?;
    let mut t: toml::Table = spec
        .to_toml_string()
        .parse()
        .map_err(|e| Error::internal(format!("{file}: {e}")))?;
    let policy = toml::Table::try_from(read.policy)
        .map_err(|e| Error::internal(format!("{file}: policy: {e}")))?;
    t.insert("policy".into(), policy.into());
    convert::table_to_dict(py, &t)
}

/// The built-in scenarios ([`embedded::EMBEDDED`]) as `(name, description)` pairs, in
/// order (`colavgym scenarios`).
#[pyfunction]
fn builtin_scenarios() -> PyResult<Vec<(&'static str, String)>> {
    embedded::EMBEDDED
        .iter()
        .map(|e| {
            let file = ScenarioFile::from_toml_str(e.text, e.name).map_err(Error::from)?;
            Ok((e.name, file.spec.description))
        })
        .collect()
}

/// The TOML text of the built-in scenario `name`; an unknown name is a ConfigError
/// listing the built-in ones.
#[pyfunction]
fn builtin_scenario_text(name: &str) -> PyResult<&'static str> {
    match embedded::get(name) {
        Some(e) => Ok(e.text),
        None => Err(Error::config(format!(
            "scenario {name:?} is not built in (expected one of {})",
            embedded::names().collect::<Vec<_>>().join(", ")
        ))
        .into()),
    }
}

/// `config` (EnvConfig overrides or a whole config, dict or TOML text, over the
/// defaults) with the COLREGs evaluator's judgement thresholds scaled by `factor` (> 0,
/// [`EvaluatorParams::scaled`]: the one place that knows which fields they are); returns
/// the whole config as a nested dict (the sensitivity tables of `colavgym bench` and
/// `demo`).
#[pyfunction]
#[pyo3(signature = (config, factor))]
fn scaled_evaluator_config<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    factor: f64,
) -> PyResult<Bound<'py, PyDict>> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(Error::invalid(format!(
            "factor = {factor} is out of range (expected a finite number > 0)"
        ))
        .into());
    }
    let overrides = match config {
        Some(c) if !c.is_none() => table(c, "config")?,
        _ => toml::Table::new(),
    };
    let mut cfg = EnvConfig::default()
        .with_overrides(&overrides)
        .map_err(|e| locate_unknown(e.to_string(), &overrides))?;
    cfg.evaluator = cfg.evaluator.scaled(factor);
    cfg.validate()
        .map_err(|e| Error::config(format!("evaluator scaled by {factor}: {e}")))?;
    convert::table_to_dict(py, &cfg.to_table())
}

/// The encounter kind the sampler draws for episode `episode` of an env seeded `seed`
/// (a sampler-only draw, no episode run; tests the `sampled_kind` statistic).
#[pyfunction]
#[pyo3(signature = (seed, episode=0, sampler=None, num_vessels=2))]
fn _sample_kind(
    seed: u64,
    episode: u64,
    sampler: Option<&Bound<'_, PyAny>>,
    num_vessels: usize,
) -> PyResult<&'static str> {
    let t = match sampler {
        Some(s) if !s.is_none() => table(s, "sampler")?,
        _ => toml::Table::new(),
    };
    let p = sampler_params(t, num_vessels)?;
    let (kind, _) = p.sample(&mut colav_env::episode_rng(seed, 0, episode));
    Ok(kind.name())
}

/// Raises a Rust panic through the binding's guard (tests the panic mapping).
#[pyfunction]
fn _panic(message: &str) -> PyResult<()> {
    guard("_panic", || panic!("{message}"))?;
    Ok(())
}

/// The private native module `colavgym._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<NativeVecEnv>()?;
    m.add_class::<runner::NativeRun>()?;
    m.add_class::<multi::NativeMultiVecEnv>()?;
    m.add_function(wrap_pyfunction!(multi::agent_observation_fields, m)?)?;
    m.add(
        "AGENTS",
        pyo3::types::PyTuple::new(py, colav_env::episode::agents::AGENTS)?,
    )?;
    m.add_function(wrap_pyfunction!(default_config, m)?)?;
    m.add_function(wrap_pyfunction!(default_sampler, m)?)?;
    m.add_function(wrap_pyfunction!(stat_columns, m)?)?;
    m.add_function(wrap_pyfunction!(observation_fields, m)?)?;
    m.add_function(wrap_pyfunction!(action_fields, m)?)?;
    m.add_function(wrap_pyfunction!(reward_params, m)?)?;
    m.add_function(wrap_pyfunction!(avoid::default_avoidability_grid, m)?)?;
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(runner::reproduction, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_scenario_text, m)?)?;
    m.add_function(wrap_pyfunction!(_panic, m)?)?;
    m.add_function(wrap_pyfunction!(scaled_evaluator_config, m)?)?;
    m.add_function(wrap_pyfunction!(_sample_kind, m)?)?;
    m.add_function(wrap_pyfunction!(plant::plant_rollout, m)?)?;
    m.add("STAT_NAMES", pyo3::types::PyTuple::new(py, STAT_NAMES)?)?;
    m.add(
        "ACTION_LEVELS",
        pyo3::types::PyTuple::new(py, ActionLevel::ALL.map(ActionLevel::name))?,
    )?;
    m.add(
        "AUTORESET_MODES",
        pyo3::types::PyTuple::new(py, AutoresetMode::ALL.map(AutoresetMode::name))?,
    )?;
    m.add(
        "ENCOUNTER_KINDS",
        pyo3::types::PyTuple::new(py, EncounterKind::ALL.map(|k| k.name()))?,
    )?;
    m.add("MAX_OBSTACLES", MAX_OBSTACLES)?;
    m.add("MAX_NUM_ENVS", MAX_NUM_ENVS)?;
    m.add("MAX_NUM_THREADS", MAX_NUM_THREADS)?;
    m.add(
        "AVOIDABILITY_KEYS",
        pyo3::types::PyTuple::new(py, avoid::KEYS)?,
    )?;
    m.add(
        "SITUATIONS",
        pyo3::types::PyTuple::new(py, Situation::ALL.map(|s| s.name()))?,
    )?;
    m.add(
        "COLLISION_KINDS",
        pyo3::types::PyTuple::new(py, CollisionKind::ALL.map(|c| c.name()))?,
    )?;
    m.add(
        "TRAJECTORY_COLUMNS",
        pyo3::types::PyTuple::new(py, runner::LEADING_COLUMNS)?,
    )?;
    Ok(())
}
