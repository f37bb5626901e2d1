//! The constructor arguments of the native envs and the config and scenario functions of
//! the module: keywords (`config`, `sampler`, `scenarios`, counts, autoreset mode)
//! checked into an [`EnvConfig`] and a [`ScenarioSource`] ([`Setup`]), and the functions
//! that read configs and scenarios without an env (`default_config`, `load_scenario`,
//! `scaled_evaluator_config`, …).

use std::path::PathBuf;

use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::EnvConfig;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::{embedded, ScenarioSpec};
use colav_vec_env::{AutoresetMode, ScenarioSource};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{self, int_arg, table};
use crate::errors::{self, Error};

/// The config of an env with `num_vessels` vessels: defaults, then the `[config]` of the
/// scenario files (which must agree), then `overrides`.
pub fn build_config(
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

/// Largest `num_envs` of one `NativeVecEnv` or `NativeMultiAgentVecEnv`: 2^20 envs, about 4 KiB
/// of buffers and episode state each (some 4 GiB in all; a formation holds its per-agent
/// buffers besides). Checked before anything is allocated, so a huge batch is an
/// `InvalidInputError` instead of an aborted interpreter.
pub const MAX_NUM_ENVS: i64 = 1 << 20;

/// Largest `num_threads` of one native batch (each is an OS thread of its pool).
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
/// `NativeMultiAgentVecEnv`): counts, config, scenario source and autoreset mode.
pub struct Setup {
    /// The config (defaults, scenario files' `[config]`, then the overrides).
    pub cfg: EnvConfig,
    /// Where the episodes' scenarios come from.
    pub source: ScenarioSource,
    /// Number of envs.
    pub num_envs: usize,
    /// Threads of the env's pool.
    pub num_threads: usize,
    /// What happens after an episode ends.
    pub mode: AutoresetMode,
}

impl Setup {
    /// Checks the constructor arguments: the counts (ints, not bools; `num_threads`
    /// None is 1); `config` EnvConfig overrides (dict or TOML text); `scenarios` (files) or `sampler` (SamplerParams overrides), not both.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        num_envs: &Bound<'_, PyAny>,
        num_vessels: i64,
        config: Option<&Bound<'_, PyAny>>,
        sampler: Option<&Bound<'_, PyAny>>,
        scenarios: Option<Vec<PathBuf>>,
        num_threads: Option<&Bound<'_, PyAny>>,
        autoreset_mode: &str,
    ) -> PyResult<Self> {
        let num_envs = count("num_envs", int_arg(num_envs, "num_envs")?, MAX_NUM_ENVS)?;
        // No thread count (None): one thread.
        let threads = match num_threads {
            Some(t) if !t.is_none() => int_arg(t, "num_threads")?,
            _ => 1,
        };
        let num_threads = count("num_threads", threads, MAX_NUM_THREADS)?;
        // A negative count is refused like 0.
        let num_vessels = usize::try_from(num_vessels).unwrap_or(0);
        colav_env::limits::check_num_vessels(num_vessels).map_err(Error::from)?;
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

/// The default config of an env with `num_vessels` vessels, as a nested dict.
#[pyfunction]
#[pyo3(signature = (num_vessels=2))]
pub fn default_config(py: Python<'_>, num_vessels: usize) -> PyResult<Bound<'_, PyDict>> {
    let cfg = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    convert::table_to_dict(py, &cfg.to_table())
}

/// The default sampler parameters, as a dict (`duration` absent means automatic).
#[pyfunction]
pub fn default_sampler(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let t = toml::Table::try_from(SamplerParams::default())
        .map_err(|e| Error::internal(format!("sampler defaults: {e}")))?;
    convert::table_to_dict(py, &t)
}

/// Reads and validates a scenario (a file path or a built-in name such as
/// `thesis/05_head_on`), its `[config]` and its `[policy]` tables; returns it as a dict
/// (TOML's structure).
#[pyfunction]
pub fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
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
pub fn builtin_scenarios() -> PyResult<Vec<(&'static str, String)>> {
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
pub fn builtin_scenario_text(name: &str) -> PyResult<&'static str> {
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
pub fn scaled_evaluator_config<'py>(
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
pub fn _sample_kind(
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
