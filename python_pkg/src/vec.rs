//! [`NativeVecEnv`]: the binding of [`VecEnv`] (numpy in, numpy out), a subclass of the
//! native batch base ([`NativeBatch`], which has `reset`, `reference_actions`,
//! `episode_state`, `config` and the shared properties). Here: its constructor, its step
//! (one reward and one pair of flags per env), avoidability and the benchmark hook.

use std::path::PathBuf;

use colav_env::episode::{action_dim, observation_layout};
use colav_vec_env::stats::STAT_NAMES;
use colav_vec_env::{VecEnv, STATS_LEN};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::batch::{single, Kind, NativeBatch};
use crate::convert::{array2, gather_rows};
use crate::setup::Setup;

/// `num_envs` episodes of colavgym stepped in parallel, with the reference policy.
#[pyclass(module = "colavgym._native", extends = NativeBatch, frozen)]
pub struct NativeVecEnv;

/// The outputs of [`NativeVecEnv::step`].
type StepResult<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Option<Bound<'py, PyArray2<f32>>>,
    Option<Bound<'py, PyArray2<f64>>>,
);

#[pymethods]
impl NativeVecEnv {
    /// `num_envs` envs of `num_vessels` vessels. `config`: EnvConfig overrides (dict or
    /// TOML text). Scenarios: `scenarios` (scenario file paths, chosen per episode) or
    /// `sampler` (SamplerParams overrides, dict or TOML text), not both; the sampler with
    /// its defaults when neither is given.
    #[new]
    #[pyo3(signature = (num_envs, *, num_vessels=2, config=None, sampler=None, scenarios=None, num_threads=None, autoreset_mode="next_step"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        num_envs: &Bound<'_, PyAny>,
        num_vessels: i64,
        config: Option<&Bound<'_, PyAny>>,
        sampler: Option<&Bound<'_, PyAny>>,
        scenarios: Option<Vec<PathBuf>>,
        num_threads: Option<&Bound<'_, PyAny>>,
        autoreset_mode: &str,
    ) -> PyResult<PyClassInitializer<Self>> {
        let s = Setup::new(
            num_envs,
            num_vessels,
            config,
            sampler,
            scenarios,
            num_threads,
            autoreset_mode,
        )?;
        let layout = observation_layout(&s.cfg);
        let kind = Kind {
            class: "NativeVecEnv",
            unit: "env",
            observation: vec![layout.len()],
            action: vec![action_dim(s.cfg.action_level, s.cfg.num_vessels)],
        };
        let base = NativeBatch::open(py, kind, layout, || {
            VecEnv::builder(s.cfg, s.source, s.num_envs, s.num_threads, s.mode)
        })?;
        Ok(PyClassInitializer::from(base).add_subclass(Self))
    }

    /// One step of every env with `actions` (numpy float32, `(num_envs, action_dim)`,
    /// each in [-1, 1]; finite). Checked before anything is stepped. Returns `(obs,
    /// rewards f32, terminated, truncated, has_final, final_obs, stats)`, all copies:
    /// `has_final[i]` marks an episode that ended in this step. `stats` (float64,
    /// `STAT_NAMES` columns) and `final_obs` (meaningful in same-step mode) have one row
    /// per such env, in ascending env order (`numpy.flatnonzero(has_final)`): only the
    /// ended rows are copied, not `num_envs` rows every step. Both are `None` when no
    /// episode ended.
    fn step<'py>(slf: PyRef<'py, Self>, actions: &Bound<'py, PyAny>) -> PyResult<StepResult<'py>> {
        let py = slf.py();
        let mut core = slf.as_super().core(py)?;
        let ended = core.step(py, actions)?;
        let e = single(core.env_mut())?;
        let (n, d) = (e.num_envs(), e.observation_dim());
        // Copy the rows of the envs whose episode ended, and nothing when none did.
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

    /// Benchmark hook: runs `steps` batched steps of `actions` entirely in Rust (no numpy
    /// conversion, GIL released) and returns the seconds they took. `colavgym bench`
    /// compares it with `step` to report the binding's overhead. Each step is the one of
    /// `step` (in env ranges, a pending signal checked between ranges and between steps),
    /// timed without the checks.
    fn _time_rust_steps(
        slf: PyRef<'_, Self>,
        actions: &Bound<'_, PyAny>,
        steps: u32,
    ) -> PyResult<f64> {
        let py = slf.py();
        let mut core = slf.as_super().core(py)?;
        single(core.env_mut())?;
        core.load_actions(actions)?;
        let mut spent = 0.0;
        for k in 0..steps {
            if k > 0 {
                py.check_signals()?;
            }
            core.step_loaded(py, &mut spent)?;
        }
        Ok(spent)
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
        slf: PyRef<'py, Self>,
        seeds: &Bound<'py, PyAny>,
        grid: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, pyo3::types::PyList>> {
        let py = slf.py();
        let mut core = slf.as_super().core(py)?;
        crate::avoid::avoidability(py, single(core.env_mut())?, seeds, grid)
    }

    /// The config in use, as TOML text (every field).
    fn config_toml(slf: PyRef<'_, Self>) -> PyResult<String> {
        let core = slf.as_super().core(slf.py())?;
        Ok(toml::to_string(&core.env().config().to_table()).unwrap_or_default())
    }

    /// Observation entries per env.
    #[getter]
    fn observation_dim(slf: PyRef<'_, Self>) -> usize {
        slf.as_super().obs_low.len()
    }
    /// Action components per env.
    #[getter]
    fn action_dim(slf: PyRef<'_, Self>) -> PyResult<usize> {
        let mut core = slf.as_super().core(slf.py())?;
        Ok(single(core.env_mut())?.action_dim())
    }
    /// Number of vessels (1 or 2).
    #[getter]
    fn num_vessels(slf: PyRef<'_, Self>) -> PyResult<usize> {
        Ok(slf.as_super().core(slf.py())?.env().config().num_vessels)
    }
    /// Names of the columns of `stats` (`stat_columns()` has their units and meanings).
    #[getter]
    fn stat_names(&self) -> Vec<&'static str> {
        STAT_NAMES.to_vec()
    }
}
