//! [`NativeMultiAgentVecEnv`]: the binding of [`MultiAgentVecEnv`] (N formations × 2 agents),
//! a subclass of the native batch base ([`NativeBatch`], which has `reset`,
//! `reference_actions`, `episode_state`, `config` and the shared properties). Here: its
//! constructor, its step (one reward and one pair of flags per agent) and the global
//! state. The PettingZoo env and the documented batched class are in Python
//! (`colavgym.multiagent`).

use std::path::PathBuf;

use colav_env::episode::agents::{agent_observation_layout, AGENT_ACTION_DIM};
use colav_env::episode::observation_layout;
use colav_vec_env::multi::NUM_AGENTS;
use colav_vec_env::{MultiAgentVecEnv, STATS_LEN};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;

use crate::batch::{multi, Kind, NativeBatch};
use crate::convert::{array2, gather_rows};
use crate::errors::{guard, Error};
use crate::setup::Setup;

/// `num_envs` formations of two agents (Odin, Frigg) stepped in parallel, with the
/// reference policy. Actions `(num_envs, 4)` float32 (agent i's two components at
/// `[2i, 2i + 2)`); observations `(num_envs, 2, agent_observation_dim)`.
#[pyclass(module = "colavgym._native", extends = NativeBatch, frozen)]
pub struct NativeMultiAgentVecEnv {
    state_low: Vec<f32>,
    state_high: Vec<f32>,
    state_names: Vec<String>,
}

/// A row-major copy of `data` as an `(a, b, c)` numpy array.
fn array3<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    data: &[T],
    shape: [usize; 3],
) -> PyResult<Bound<'py, PyArray3<T>>> {
    PyArray1::from_slice(py, data).reshape(shape)
}

/// The rows `rows` of a `(n, 2, d)` buffer as an `(rows.len(), 2, d)` array.
fn gather3<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    data: &[T],
    d: usize,
    rows: &[usize],
) -> PyResult<Bound<'py, PyArray3<T>>> {
    gather_rows(py, data, NUM_AGENTS * d, rows)?.reshape([rows.len(), NUM_AGENTS, d])
}

/// The outputs of [`NativeMultiAgentVecEnv::step`].
type StepResult<'py> = (
    Bound<'py, PyArray3<f32>>,
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray2<bool>>,
    Bound<'py, PyArray2<bool>>,
    Bound<'py, PyArray1<bool>>,
    Option<Bound<'py, PyArray3<f32>>>,
    Option<Bound<'py, PyArray2<f64>>>,
    Option<Bound<'py, PyArray2<f64>>>,
);

#[pymethods]
impl NativeMultiAgentVecEnv {
    /// `num_envs` formations; the arguments of `NativeVecEnv` (always two vessels; the
    /// config's `action_level` must be "vessel" or "actuator").
    #[new]
    #[pyo3(signature = (num_envs, *, config=None, sampler=None, scenarios=None, num_threads=None, autoreset_mode="next_step"))]
    fn new(
        py: Python<'_>,
        num_envs: &Bound<'_, PyAny>,
        config: Option<&Bound<'_, PyAny>>,
        sampler: Option<&Bound<'_, PyAny>>,
        scenarios: Option<Vec<PathBuf>>,
        num_threads: Option<&Bound<'_, PyAny>>,
        autoreset_mode: &str,
    ) -> PyResult<PyClassInitializer<Self>> {
        let s = Setup::new(
            num_envs,
            2,
            config,
            sampler,
            scenarios,
            num_threads,
            autoreset_mode,
        )?;
        colav_env::episode::agents::check_agent_config(&s.cfg).map_err(Error::from)?;
        let layout = agent_observation_layout(&s.cfg);
        let state = observation_layout(&s.cfg);
        let kind = Kind {
            class: "NativeMultiAgentVecEnv",
            unit: "formation",
            observation: vec![NUM_AGENTS, layout.len()],
            action: vec![NUM_AGENTS, AGENT_ACTION_DIM],
        };
        let base = NativeBatch::open(py, kind, layout, || {
            MultiAgentVecEnv::builder(s.cfg, s.source, s.num_envs, s.num_threads, s.mode)
        })?;
        let sub = Self {
            state_low: state.iter().map(|e| e.low).collect(),
            state_high: state.iter().map(|e| e.high).collect(),
            state_names: state.into_iter().map(|e| e.name).collect(),
        };
        Ok(PyClassInitializer::from(base).add_subclass(sub))
    }

    /// One step of every formation with `actions` (float32 `(num_envs, 4)`, finite).
    /// Returns `(obs (N, 2, D), rewards (N, 2) f32, terminated (N, 2), truncated (N, 2),
    /// has_final (N,), final_obs, stats, final_returns)`; the last three have one row per
    /// formation whose episode ended in this step (ascending), or are `None`.
    fn step<'py>(slf: PyRef<'py, Self>, actions: &Bound<'py, PyAny>) -> PyResult<StepResult<'py>> {
        let py = slf.py();
        let mut core = slf.as_super().core(py)?;
        let ended = core.step(py, actions)?;
        let e = multi(core.env_mut())?;
        let (n, d) = (e.num_envs(), e.agent_observation_dim());
        let (final_obs, stats, returns) = if ended.is_empty() {
            (None, None, None)
        } else {
            (
                Some(gather3(py, e.final_observations(), d, &ended)?),
                Some(gather_rows(py, e.stats(), STATS_LEN, &ended)?),
                Some(gather_rows(py, e.final_returns(), NUM_AGENTS, &ended)?),
            )
        };
        Ok((
            array3(py, e.observations(), [n, NUM_AGENTS, d])?,
            array2(py, e.rewards(), n, NUM_AGENTS)?,
            array2(py, e.terminated(), n, NUM_AGENTS)?,
            array2(py, e.truncated(), n, NUM_AGENTS)?,
            PyArray1::from_slice(py, e.has_final()),
            final_obs,
            stats,
            returns,
        ))
    }

    /// The single-agent observation of each formation (the global state),
    /// `(num_envs, state_dim)` float32.
    fn states<'py>(slf: PyRef<'py, Self>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let py = slf.py();
        let mut core = slf.as_super().core(py)?;
        let env = multi(core.env_mut())?;
        let (n, d) = (env.num_envs(), env.state_dim());
        let s = guard("states", || env.states())?;
        array2(py, s, n, d)
    }

    /// Observation entries per agent.
    #[getter]
    fn agent_observation_dim(slf: PyRef<'_, Self>) -> usize {
        slf.as_super().obs_low.len()
    }
    /// Entries of a formation's state (the single-agent observation).
    #[getter]
    fn state_dim(&self) -> usize {
        self.state_low.len()
    }
    /// Action components per agent (2).
    #[getter]
    fn agent_action_dim(&self) -> usize {
        AGENT_ACTION_DIM
    }
    /// Lower bounds of the state entries, float32 `(state_dim,)`.
    #[getter]
    fn state_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.state_low)
    }
    /// Upper bounds of the state entries, float32 `(state_dim,)`.
    #[getter]
    fn state_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.state_high)
    }
    /// Names of the state entries (the single-agent observation's).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.state_names.clone()
    }
}
