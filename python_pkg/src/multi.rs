//! [`NativeMultiVecEnv`]: the binding of [`MultiAgentVecEnv`] (N formations × 2 agents),
//! with the checks, GIL release and error mapping of `NativeVecEnv`. The PettingZoo env
//! and the documented batched class are in Python (`colavgym.multiagent`).

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, PoisonError, TryLockError};

use colav_env::episode::agents::{agent_observation_layout, AgentGroup, AGENT_ACTION_DIM};
use colav_env::episode::observation_layout;
use colav_vec_env::multi::NUM_AGENTS;
use colav_vec_env::{MultiAgentVecEnv, STATS_LEN};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array2, bool_1d, copy_f32_2d, gather_rows};
use crate::errors::{guard, Error};
use crate::Setup;

/// `num_envs` formations of two agents (Odin, Frigg) stepped in parallel, with the
/// reference policy. Actions `(num_envs, 4)` float32 (agent i's two components at
/// `[2i, 2i + 2)`); observations `(num_envs, 2, agent_observation_dim)`.
#[pyclass(module = "colavgym._native", frozen)]
pub struct NativeMultiVecEnv {
    core: Mutex<Core>,
    obs_low: Vec<f32>,
    obs_high: Vec<f32>,
    obs_names: Vec<String>,
    state_low: Vec<f32>,
    state_high: Vec<f32>,
    state_names: Vec<String>,
}

struct Core {
    env: MultiAgentVecEnv,
    actions: Vec<f32>,
    poisoned: bool,
}

impl NativeMultiVecEnv {
    /// The locked core (as `NativeVecEnv::core`).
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
impl NativeMultiVecEnv {
    /// `num_envs` formations; the arguments of `NativeVecEnv` (always two vessels; the
    /// config's `action_level` must be "vessel" or "actuator").
    #[new]
    #[pyo3(signature = (num_envs, *, config=None, sampler=None, scenarios=None, num_threads=1, autoreset_mode="next_step"))]
    fn new(
        py: Python<'_>,
        num_envs: i64,
        config: Option<&Bound<'_, PyAny>>,
        sampler: Option<&Bound<'_, PyAny>>,
        scenarios: Option<Vec<PathBuf>>,
        num_threads: i64,
        autoreset_mode: &str,
    ) -> PyResult<Self> {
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
        let env = py
            .detach(|| {
                guard("NativeMultiVecEnv()", || {
                    MultiAgentVecEnv::new(s.cfg, s.source, s.num_envs, s.num_threads, s.mode)
                })
            })?
            .map_err(Error::from)?;
        Ok(Self {
            obs_low: layout.iter().map(|e| e.low).collect(),
            obs_high: layout.iter().map(|e| e.high).collect(),
            obs_names: layout.into_iter().map(|e| e.name).collect(),
            state_low: state.iter().map(|e| e.low).collect(),
            state_high: state.iter().map(|e| e.high).collect(),
            state_names: state.into_iter().map(|e| e.name).collect(),
            core: Mutex::new(Core {
                actions: vec![0.0; env.num_envs() * NUM_AGENTS * AGENT_ACTION_DIM],
                poisoned: false,
                env,
            }),
        })
    }

    /// Resets the formations selected by `mask` (all when `None`), seeded as
    /// `NativeVecEnv.reset`. Returns the observations `(num_envs, 2, D)` float32.
    #[pyo3(signature = (seed=None, seeds=None, mask=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
        seeds: Option<Vec<u64>>,
        mask: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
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
        let d = core.env.agent_observation_dim();
        array3(py, core.env.observations(), [n, NUM_AGENTS, d])
    }

    /// One step of every formation with `actions` (float32 `(num_envs, 4)`, finite).
    /// Returns `(obs (N, 2, D), rewards (N, 2) f32, terminated (N, 2), truncated (N, 2),
    /// has_final (N,), final_obs, stats, final_returns)`; the last three have one row per
    /// formation whose episode ended in this step (ascending), or are `None`.
    fn step<'py>(&self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepResult<'py>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let n = core.env.num_envs();
        let d = core.env.agent_observation_dim();
        copy_f32_2d(
            actions,
            "actions",
            n,
            NUM_AGENTS * AGENT_ACTION_DIM,
            &mut core.actions,
        )?;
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
        let ended: Vec<usize> = (0..n).filter(|&i| e.has_final()[i]).collect();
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

    /// The reference policy's per-agent actions, `(num_envs, 2, 2)` float32; formations
    /// waiting for a next-step reset get zeros.
    fn reference_actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let n = core.env.num_envs();
        let mut out = vec![0f32; n * NUM_AGENTS * AGENT_ACTION_DIM];
        let env = &mut core.env;
        let res = py.detach(|| guard("reference_actions", || env.reference_actions(&mut out)))?;
        res.map_err(Error::from)?;
        array3(py, &out, [n, NUM_AGENTS, AGENT_ACTION_DIM])
    }

    /// The single-agent observation of each formation (the global state),
    /// `(num_envs, state_dim)` float32.
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let (n, d) = (core.env.num_envs(), core.env.state_dim());
        let env = &mut core.env;
        let s = guard("states", || env.states().to_vec())?;
        array2(py, &s, n, d)
    }

    /// What a renderer needs of formation `index` (`NativeVecEnv.episode_state`).
    fn episode_state<'py>(&self, py: Python<'py>, index: i64) -> PyResult<Bound<'py, PyDict>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        let n = core.env.num_envs();
        if index < 0 || index as usize >= n {
            return Err(Error::invalid(format!(
                "formation index {index} is out of range (expected 0..{n})"
            ))
            .into());
        }
        crate::state::episode_state(py, core.env.vec_env(), index as usize)
    }

    /// The config in use, as a nested dict (every field).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut locked = self.core(py);
        let core = &mut *locked;
        crate::convert::table_to_dict(py, &core.env.config().to_table())
    }

    /// Number of formations.
    #[getter]
    fn num_envs(&self, py: Python<'_>) -> usize {
        self.core(py).env.num_envs()
    }
    /// Observation entries per agent.
    #[getter]
    fn agent_observation_dim(&self) -> usize {
        self.obs_low.len()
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
    /// The action level: "vessel" or "actuator".
    #[getter]
    fn action_level(&self, py: Python<'_>) -> &'static str {
        self.core(py).env.config().action_level.name()
    }
    /// Threads of the env's pool.
    #[getter]
    fn num_threads(&self, py: Python<'_>) -> usize {
        self.core(py).env.num_threads()
    }
    /// "next_step", "same_step" or "disabled".
    #[getter]
    fn autoreset_mode(&self, py: Python<'_>) -> &'static str {
        self.core(py).env.autoreset_mode().name()
    }
    /// Lower bounds of an agent's observation entries, float32 `(D,)`.
    #[getter]
    fn observation_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs_low)
    }
    /// Upper bounds of an agent's observation entries, float32 `(D,)`.
    #[getter]
    fn observation_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.obs_high)
    }
    /// Names of an agent's observation entries.
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.obs_names.clone()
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
    /// Seed of each formation's current episode sequence.
    #[getter]
    fn seeds(&self, py: Python<'_>) -> Vec<u64> {
        let core = self.core(py);
        (0..core.env.num_envs())
            .map(|i| core.env.vec_env().seed(i))
            .collect()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let core = self.core(py);
        format!(
            "NativeMultiVecEnv(num_envs={}, action_level={:?}, num_threads={}, autoreset_mode={:?})",
            core.env.num_envs(),
            core.env.config().action_level.name(),
            core.env.num_threads(),
            core.env.autoreset_mode().name()
        )
    }
}

/// The per-vessel observation's field table (`colav_env::episode::agents`), one dict per
/// field: `group` (own, partner, obstacle), `name` (`{k}` for the block index), `unit`,
/// `scale`, `low`, `high`, `meaning`, `offset` and `stride` (0 for a group without blocks).
#[pyfunction]
pub fn agent_observation_fields(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let mut out = Vec::new();
    for group in AgentGroup::ALL {
        let stride = match group.placeholder() {
            None => 0,
            Some(_) => group.fields().len(),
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
