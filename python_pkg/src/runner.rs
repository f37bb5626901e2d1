//! One scenario file run to its end, recorded physics step by physics step, for the CLI's
//! `run` and `reproduce` and their figures; and the thesis reproduction set of
//! `colav_baselines::reproduction`.
//!
//! Both go through the one run loop of `colav_baselines::record::Recorder`: [`NativeRun`]
//! owns one over the config (defaults, the scenario's `[config]`, then the caller's
//! overrides), an episode seeded with `episode_rng(seed, 0, 0)` (the first episode of env
//! 0, exactly what `NativeVecEnv(1, scenarios=[file]).reset(seed=seed)` runs) and the
//! reference policy tuned by the scenario's `[policy]` table; [`reproduction`] returns,
//! with each table row, the trajectory and the metrics of that row's own run. Whatever
//! policy acts, the reference policy's mode machine advances only in `reference_action()`,
//! so a caller that wants the `mode` column calls it once per agent step (the CLI always
//! does).

use std::path::PathBuf;

use colav_baselines::record::Recorder;
pub use colav_baselines::record::LEADING_COLUMNS;
use colav_baselines::reproduction::{self as repro, ReproRow};
use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{observation_dim, Collision};
use colav_env::scenario::ScenarioSpec;
use numpy::PyUntypedArrayMethods;
use numpy::{PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::build_config;
use crate::convert::{array2, table, table_to_dict, type_name};
use crate::errors::{guard, Error};

/// One scenario run step by step, recording every physics step.
#[pyclass(module = "colavgym._native")]
pub struct NativeRun {
    file: String,
    rec: Recorder,
    action: Vec<f32>,
}

/// A run's name: the scenario's `name`, else its file name's stem.
fn run_name(spec: &ScenarioSpec, file: &str) -> String {
    if spec.name.is_empty() {
        std::path::Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    } else {
        spec.name.clone()
    }
}

/// The episode metrics of `rec` so far (see [`NativeRun::metrics`]).
fn metrics_dict<'py>(py: Python<'py>, rec: &Recorder) -> PyResult<Bound<'py, PyDict>> {
    let (ep, cfg) = (rec.episode(), rec.cfg());
    let m = ep.metrics();
    let two = ep.num_vessels() == 2;
    let d = PyDict::new(py);
    d.set_item("scenario", &rec.spec().name)?;
    d.set_item("seed", rec.seed())?;
    d.set_item("action_level", cfg.action_level.name())?;
    d.set_item("num_vessels", ep.num_vessels())?;
    d.set_item("success", m.success())?;
    d.set_item("terminated", ep.terminated())?;
    d.set_item("truncated", ep.truncated())?;
    d.set_item("collision", m.collision.code())?;
    d.set_item("collision_name", m.collision.name())?;
    let (vessel, obstacle) = match m.collision {
        Collision::Hull { vessel, obstacle } => (Some(vessel), Some(obstacle)),
        Collision::Sweep { obstacle } => (None, Some(obstacle)),
        _ => (None, None),
    };
    d.set_item("collision_vessel", vessel)?;
    d.set_item("collision_obstacle", obstacle)?;
    d.set_item("situation", m.first_situation.code())?;
    d.set_item("situation_name", m.first_situation.name())?;
    let situations: Vec<&str> = ep.situations().iter().map(|s| s.name()).collect();
    d.set_item("situations", PyList::new(py, situations)?)?;
    d.set_item("return", m.episode_return)?;
    d.set_item("agent_steps", m.agent_steps)?;
    d.set_item("time", m.time)?;
    d.set_item("time_to_goal", m.time_to_goal)?;
    d.set_item("progress", m.progress)?;
    d.set_item("min_barycenter_obstacle", m.min_barycenter_obstacle)?;
    d.set_item("min_vessel_obstacle", m.min_vessel_obstacle)?;
    d.set_item("min_sweep_obstacle", opt(two, m.min_sweep_obstacle))?;
    d.set_item("cross_track_rms", m.cross_track_rms())?;
    d.set_item("cross_track_max", m.cross_track_max)?;
    d.set_item("formation_rms", opt(two, m.formation_rms()))?;
    d.set_item("formation_max", opt(two, m.formation_max))?;
    d.set_item("inter_vessel_min", opt(two, m.inter_vessel_min))?;
    d.set_item("inter_vessel_max", opt(two, m.inter_vessel_max))?;
    d.set_item("min_turn_radius", m.min_turn_radius)?;
    d.set_item("max_yaw_rate", m.max_yaw_rate)?;
    d.set_item("sweep_violation_time", m.sweep_violation_time)?;
    d.set_item("colregs_violation_time", m.colregs_violation_time)?;
    d.set_item("speed_mean", m.speed_mean())?;
    d.set_item("speed_std", m.speed_std())?;
    d.set_item("time_in_ca_mode", rec.policy().time_in_ca_mode())?;
    d.set_item("max_mode", rec.max_mode().code())?;
    Ok(d)
}

/// Waypoints of the barycenter path of `spec`, `(k, 2)` float64 `[north, east]` [m].
fn waypoints<'py>(py: Python<'py>, spec: &ScenarioSpec) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let w: Vec<f64> = spec.path.waypoints.iter().flatten().copied().collect();
    array2(py, &w, spec.path.waypoints.len(), 2)
}

/// Obstacle radii R_o [m] of `rec`'s episode, in scenario order.
fn obstacle_radii(rec: &Recorder) -> Vec<f64> {
    rec.episode().obstacles().iter().map(|o| o.radius).collect()
}

/// The rows `rec` kept, float64 `(rows, len(columns))`.
fn rows_array<'py>(py: Python<'py>, rec: &Recorder) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let width = rec.row_width();
    array2(py, rec.rows(), rec.rows().len() / width, width)
}

/// Copies a float32 action of shape `(dim,)` into `out`, checking type, shape, dtype and
/// finiteness first.
fn copy_action(obj: &Bound<'_, PyAny>, dim: usize, out: &mut [f32]) -> crate::errors::Result<()> {
    let arr = obj.cast::<PyUntypedArray>().map_err(|_| {
        Error::invalid(format!(
            "action must be a numpy.ndarray of dtype float32 and shape ({dim},), got a {}",
            type_name(obj)
        ))
    })?;
    if arr.shape() != [dim] {
        let got: Vec<String> = arr.shape().iter().map(|s| s.to_string()).collect();
        let got = match got.len() {
            1 => format!("({},)", got[0]),
            _ => format!("({})", got.join(", ")),
        };
        return Err(Error::invalid(format!(
            "action has shape {got}, expected ({dim},) (the action components)"
        )));
    }
    if !arr.dtype().is_equiv_to(&numpy::dtype::<f32>(obj.py())) {
        return Err(Error::invalid(format!(
            "action has dtype {}, expected float32",
            arr.dtype()
        )));
    }
    let typed = obj
        .cast::<PyArray1<f32>>()
        .map_err(|_| Error::invalid("action must be a float32 numpy array"))?;
    for (i, (o, v)) in out
        .iter_mut()
        .zip(typed.readonly().as_array().iter())
        .enumerate()
    {
        if !v.is_finite() {
            return Err(Error::invalid(format!(
                "action component {i} is {v} (expected a finite number in [-1, 1])"
            )));
        }
        *o = *v;
    }
    Ok(())
}

/// A float that is `None` in Python when it does not apply.
fn opt(apply: bool, v: f64) -> Option<f64> {
    apply.then_some(v)
}

#[pymethods]
impl NativeRun {
    /// Scenario `scenario` (a file path or a built-in name such as `thesis/05_head_on`)
    /// under the defaults, its `[config]`, then `config`
    /// (EnvConfig overrides, a dict or TOML text) and `action_level`; the episode's RNG is
    /// `episode_rng(seed, 0, 0)`, the reference policy is tuned by the file's `[policy]`.
    #[new]
    #[pyo3(signature = (scenario, *, action_level=None, seed=0, config=None))]
    fn new(
        scenario: PathBuf,
        action_level: Option<&str>,
        seed: u64,
        config: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (file, read) = ScenarioFile::load(&scenario).map_err(Error::from)?;
        let (spec, params) = (read.spec, read.policy);
        let mut overrides = match config {
            Some(c) if !c.is_none() => table(c, "config")?,
            _ => toml::Table::new(),
        };
        if let Some(level) = action_level {
            ActionLevel::parse(level).map_err(|e| Error::config(e.to_string()))?;
            overrides.insert("action_level".into(), level.into());
        }
        let cfg = build_config(
            spec.num_vessels,
            &overrides,
            &[(file.clone(), spec.clone())],
        )?;
        let rec = guard("NativeRun()", || Recorder::new(cfg, &spec, params, seed))?
            .map_err(|e| Error::config(format!("{file}: {e}")))?
            .keep_rows(true);
        Ok(Self {
            action: vec![0.0; rec.action_dim()],
            file,
            rec,
        })
    }

    /// The observation of the current state, float32 `(observation_dim,)`.
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let cfg = self.rec.cfg();
        let mut obs = vec![0f32; observation_dim(cfg)];
        self.rec.episode().observe(cfg, &mut obs);
        PyArray1::from_vec(py, obs)
    }

    /// The reference policy's action for the current state, float32 `(action_dim,)`.
    /// It advances the policy's mode machine, which is what the `mode` column records:
    /// call it once per agent step, whichever policy acts.
    fn reference_action<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let mut out = vec![0f32; self.action.len()];
        let rec = &mut self.rec;
        guard("reference_action", || rec.reference_action(&mut out))?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// One agent step with `action` (float32 `(action_dim,)`, finite; clipped to
    /// [-1, 1]). Returns `(reward, terminated, truncated, rows)`: `rows` is float64
    /// `(physics steps, len(columns()))`, one row per physics step of this agent step.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(f64, bool, bool, Bound<'py, PyArray2<f64>>)> {
        copy_action(action, self.action.len(), &mut self.action)?;
        let ep = self.rec.episode();
        if ep.is_done() {
            return Err(Error::invalid(format!(
                "the episode of {} has ended at t = {:.1} s ({}); make a new NativeRun to run it again",
                self.file,
                ep.time(),
                if ep.terminated() { "terminated" } else { "truncated" }
            ))
            .into());
        }
        let (rec, act) = (&mut self.rec, &self.action);
        rec.clear_rows();
        let out = guard("step", || rec.step(act))?;
        Ok((
            out.reward,
            out.terminated,
            out.truncated,
            rows_array(py, &self.rec)?,
        ))
    }

    /// The episode metrics so far (final once it is done): every `EpisodeMetrics` field,
    /// `success`, and the reference policy's `time_in_ca_mode` and `max_mode`.
    /// Two-vessel quantities are `None` for one vessel; distances without obstacles are
    /// `inf`. The convention of the statistics row (`info["metrics"]`): an enumeration
    /// under a statistic's name is its code (`collision`, `situation`); its name is
    /// beside it under `<key>_name` (`collision_name`, `situation_name`).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.rec)
    }

    /// Names of the columns of the rows `step` returns: `t, x1, y1, psi1, u1, v1, r1, x2,
    /// y2, psi2, u2, v2, r2, xb, yb, mode`, then `ox{j}, oy{j}` per obstacle (j from 1),
    /// then `along_track, cross_track, formation_along, formation_cross`. NED metres,
    /// radians, m/s and rad/s; vessel 2 and the formation error are NaN for one vessel.
    fn columns(&self) -> Vec<String> {
        self.rec.columns()
    }

    /// The config in use, as a nested dict (every field).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_dict(py, &self.rec.cfg().to_table())
    }

    /// Scenario name (its file name's stem when it has none).
    #[getter]
    fn name(&self) -> String {
        run_name(self.rec.spec(), &self.file)
    }
    /// Scenario description.
    #[getter]
    fn description(&self) -> &str {
        &self.rec.spec().description
    }
    /// The scenario file.
    #[getter]
    fn file(&self) -> &str {
        &self.file
    }
    /// The seed of the episode's RNG.
    #[getter]
    fn seed(&self) -> u64 {
        self.rec.seed()
    }
    /// Waypoints of the barycenter path, `(k, 2)` float64 `[north, east]` [m].
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        waypoints(py, self.rec.spec())
    }
    /// Obstacle radii R_o [m], in scenario order.
    #[getter]
    fn obstacle_radii(&self) -> Vec<f64> {
        obstacle_radii(&self.rec)
    }
    /// Collision-avoidance range d_ca [m] of the reference policy.
    #[getter]
    fn d_ca(&self) -> f64 {
        self.rec.policy().params().d_ca
    }
    /// Hull radius of each vessel [m].
    #[getter]
    fn vessel_radius(&self) -> f64 {
        self.rec.cfg().vessel_radius
    }
    /// Number of vessels (1 or 2).
    #[getter]
    fn num_vessels(&self) -> usize {
        self.rec.episode().num_vessels()
    }
    /// Number of obstacles.
    #[getter]
    fn num_obstacles(&self) -> usize {
        self.rec.episode().obstacles().len()
    }
    /// Observation entries.
    #[getter]
    fn observation_dim(&self) -> usize {
        observation_dim(self.rec.cfg())
    }
    /// Action components.
    #[getter]
    fn action_dim(&self) -> usize {
        self.action.len()
    }
    /// "guidance", "vessel" or "actuator".
    #[getter]
    fn action_level(&self) -> &'static str {
        self.rec.cfg().action_level.name()
    }
    /// Physics step [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.rec.cfg().dt
    }
    /// Physics steps per agent step.
    #[getter]
    fn substeps(&self) -> usize {
        self.rec.cfg().substeps()
    }
    /// Elapsed time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.rec.episode().time()
    }
    /// Scenario duration [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.rec.episode().duration()
    }
    /// The reference policy's mode, 0/1/2, as of the last `reference_action()`.
    #[getter]
    fn mode(&self) -> u8 {
        self.rec.policy().mode().code()
    }
    /// The mode's name.
    #[getter]
    fn mode_name(&self) -> &'static str {
        self.rec.policy().mode().name()
    }
    /// The episode has ended (terminated or truncated).
    #[getter]
    fn done(&self) -> bool {
        self.rec.episode().is_done()
    }

    fn __repr__(&self) -> String {
        format!(
            "NativeRun({:?}, action_level={:?}, seed={}, t={:.1})",
            self.file,
            self.action_level(),
            self.rec.seed(),
            self.rec.episode().time()
        )
    }
}

/// One reproduction result as a dict: the columns of the table, the per-agent-step
/// samples as arrays, and of the same run (ours) its `trajectory` (the fields of
/// `colavgym.cli.plots.Trajectory`: every physics step's row) and its `metrics` (those of
/// [`NativeRun::metrics`]); `collision` is its code, `collision_name` its name (the
/// convention of [`NativeRun::metrics`]).
fn result_dict<'py>(
    py: Python<'py>,
    file: &std::path::Path,
    row: &ReproRow,
    rec: &Recorder,
) -> PyResult<Bound<'py, PyDict>> {
    let r = &row.ours;
    let file = file.display().to_string();
    let d = PyDict::new(py);
    d.set_item("file", &file)?;
    d.set_item("name", &r.name)?;
    d.set_item("thesis", repro::thesis_reported(&r.name))?;
    d.set_item("min_distance", r.min_distance)?;
    d.set_item("thesis_rules_min_distance", row.thesis.min_distance)?;
    d.set_item("ideal_bound", row.thesis.ideal_bound)?;
    d.set_item("inter_vessel_min", r.inter_vessel_min)?;
    d.set_item("sweep_violation_time", r.sweep_violation_time)?;
    d.set_item("class", r.class())?;
    d.set_item("turn", r.turn())?;
    d.set_item("max_mode", r.max_mode.code())?;
    d.set_item("min_turn_radius", r.min_turn_radius)?;
    d.set_item("cross_track_max", r.cross_track_max)?;
    d.set_item("cross_track_final", r.cross_track_final)?;
    d.set_item("formation_max", r.formation_max)?;
    d.set_item("collision", r.collision.code())?;
    d.set_item("collision_name", r.collision.name())?;
    d.set_item("max_entries", r.max_entries)?;
    d.set_item("time", r.time)?;
    d.set_item("note", repro::difference_note(&r.name))?;
    let col = |f: fn(&repro::Sample) -> f64| -> Vec<f64> { r.samples.iter().map(f).collect() };
    let samples = PyDict::new(py);
    samples.set_item("t", PyArray1::from_vec(py, col(|s| s.t)))?;
    samples.set_item("xb", PyArray1::from_vec(py, col(|s| s.barycenter[0])))?;
    samples.set_item("yb", PyArray1::from_vec(py, col(|s| s.barycenter[1])))?;
    samples.set_item(
        "obstacle_distance",
        PyArray1::from_vec(py, col(|s| s.obstacle_distance)),
    )?;
    samples.set_item(
        "cross_track",
        PyArray1::from_vec(py, col(|s| s.cross_track)),
    )?;
    samples.set_item("mode", PyArray1::from_vec(py, col(|s| f64::from(s.mode))))?;
    d.set_item("samples", samples)?;
    let traj = PyDict::new(py);
    traj.set_item("columns", rec.columns())?;
    traj.set_item("rows", rows_array(py, rec)?)?;
    traj.set_item("name", run_name(rec.spec(), &file))?;
    traj.set_item("num_vessels", rec.episode().num_vessels())?;
    traj.set_item("waypoints", waypoints(py, rec.spec())?)?;
    traj.set_item("obstacle_radii", obstacle_radii(rec))?;
    traj.set_item("d_ca", rec.policy().params().d_ca)?;
    d.set_item("trajectory", traj)?;
    d.set_item("metrics", metrics_dict(py, rec)?)?;
    Ok(d)
}

/// Runs the thesis reproduction set (`colav_baselines::reproduction::record_row` on every
/// `*.toml` of `scenario_dir`, default the built-in set `thesis/`, under the default
/// config, each scenario's run with our reference policy recorded) and returns
/// `(document, results)`: the Markdown of docs/reproduction.md and one dict per scenario
/// (file, name, table columns, difference note, per-agent-step samples, and the
/// trajectory and metrics of the run the table row reports).
#[pyfunction]
#[pyo3(signature = (scenario_dir=None))]
pub fn reproduction<'py>(
    py: Python<'py>,
    scenario_dir: Option<PathBuf>,
) -> PyResult<(String, Vec<Bound<'py, PyDict>>)> {
    let specs = py
        .detach(|| {
            guard("reproduction", || match &scenario_dir {
                Some(dir) => ScenarioFile::load_dir(dir),
                None => repro::thesis_scenarios(),
            })
        })?
        .map_err(Error::from)?;
    let base = EnvConfig::default();
    // Each run asks before each agent step whether to go on, and stops once a signal is
    // pending (Ctrl-C): a scenario of 10⁶ rows runs for many seconds.
    let runs = crate::interrupt::watched(py, "reproduction", |stop| {
        let go_on = || !stop.load(std::sync::atomic::Ordering::Relaxed);
        let mut runs = Vec::with_capacity(specs.len());
        for (path, spec) in &specs {
            let Some((row, rec)) =
                repro::record_row_while(&base, spec, true, &go_on).map_err(|e| {
                    colav_env::ConfigError::Invalid {
                        field: path.display().to_string(),
                        message: e.to_string(),
                        expected: "a runnable reproduction scenario".into(),
                    }
                })?
            else {
                return Ok(None);
            };
            runs.push((path.clone(), row, rec));
        }
        Ok::<_, colav_env::ConfigError>(Some(runs))
    })?
    .map_err(Error::from)?
    .ok_or_else(|| Error::internal("the reproduction stopped without a signal"))?;
    let rows: Vec<ReproRow> = runs.iter().map(|(_, row, _)| row.clone()).collect();
    let doc = repro::document(&rows);
    let dicts = runs
        .iter()
        .map(|(p, row, rec)| result_dict(py, p, row, rec))
        .collect::<PyResult<Vec<_>>>()?;
    Ok((doc, dicts))
}
