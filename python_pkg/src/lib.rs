//! The thin pyo3 layer of colavgym: conversion, validation, GIL release and error mapping.
//! Behaviour lives in the Rust crates; this crate only exposes them to Python as the
//! private module `colavgym._native` (the Gymnasium and PettingZoo classes are in
//! Python). This file registers the module; each concern has its own file:
//!
//! - `batch`: the native batch base `_NativeBatch` that the two vector envs share (the
//!   lock, reset, the checked GIL-free step, the shared methods and properties).
//! - `vec`: `NativeVecEnv` over `VecEnv`; `multi`: `NativeMultiAgentVecEnv` over
//!   `MultiAgentVecEnv` (its old name `NativeMultiVecEnv` still resolves, deprecated).
//!   Every argument is checked (type, shape, dtype) before anything runs, inputs are
//!   copied into Rust-owned buffers while the GIL is held, and the GIL is released
//!   around the batched step.
//! - `setup`: the constructor keywords (config, sampler, scenarios, counts, autoreset
//!   mode) and the config and scenario functions; `tables`: the schema tables.
//! - `runner::NativeRun` runs one scenario file step by step and records every physics
//!   step (the CLI's `run` and `reproduce`); `runner::reproduction` runs the thesis set.
//! - `avoid`, `plant`, `state`: avoidability, the plant rollout, an episode's state dict.
//! - `cable`: the towed cable along given end tracks (the MoorDyn cross-check).
//! - `convert`: numpy and dict conversion; `errors`: one Python error hierarchy; panics
//!   become `ColavError`.

use colav_env::config::ActionLevel;
use colav_env::episode::{CollisionKind, MAX_OBSTACLES};
use colav_env::evaluation::Situation;
use colav_env::scenario::sampler::EncounterKind;
use colav_vec_env::stats::STAT_NAMES;
use colav_vec_env::AutoresetMode;
use pyo3::prelude::*;

mod avoid;
mod batch;
mod cable;
mod convert;
mod errors;
mod interrupt;
mod multi;
mod plant;
mod runner;
mod setup;
mod state;
mod tables;
mod vec;

use errors::guard;
use setup::{build_config, MAX_NUM_ENVS, MAX_NUM_THREADS};

/// The classes of `colavgym._native` renamed, by their old names: (old, new). The old name
/// still works, with a `DeprecationWarning` ([`module_getattr`]).
const RENAMED: [(&str, &str); 1] = [("NativeMultiVecEnv", "NativeMultiAgentVecEnv")];

/// The module's `__getattr__` (PEP 562), called only for a name the module does not have:
/// a renamed class ([`RENAMED`]) under its old name, with a `DeprecationWarning`;
/// otherwise the usual `AttributeError`.
#[pyfunction]
#[pyo3(name = "__getattr__", pass_module)]
fn module_getattr<'py>(m: &Bound<'py, PyModule>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = m.py();
    match RENAMED.iter().find(|(old, _)| *old == name) {
        Some((old, new)) => {
            let message = format!("colavgym._native.{old} is deprecated: use {new}");
            let message = std::ffi::CString::new(message).expect("no NUL in a class name");
            let category = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
            PyErr::warn(py, &category, &message, 1)?;
            m.getattr(*new)
        }
        None => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "module 'colavgym._native' has no attribute '{name}'"
        ))),
    }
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
    m.add_class::<batch::NativeBatch>()?;
    m.add_class::<vec::NativeVecEnv>()?;
    m.add_class::<runner::NativeRun>()?;
    m.add_class::<multi::NativeMultiAgentVecEnv>()?;
    // Set, not added: a hook of the module, not one of its names (`__all__`).
    m.setattr("__getattr__", wrap_pyfunction!(module_getattr, m)?)?;
    m.add_function(wrap_pyfunction!(tables::agent_observation_fields, m)?)?;
    m.add(
        "AGENTS",
        pyo3::types::PyTuple::new(py, colav_env::episode::agents::AGENTS)?,
    )?;
    m.add_function(wrap_pyfunction!(setup::default_config, m)?)?;
    m.add_function(wrap_pyfunction!(setup::default_sampler, m)?)?;
    m.add_function(wrap_pyfunction!(tables::stat_columns, m)?)?;
    m.add_function(wrap_pyfunction!(tables::observation_fields, m)?)?;
    m.add_function(wrap_pyfunction!(tables::action_fields, m)?)?;
    m.add_function(wrap_pyfunction!(tables::reward_params, m)?)?;
    m.add_function(wrap_pyfunction!(avoid::default_avoidability_grid, m)?)?;
    m.add_function(wrap_pyfunction!(setup::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(runner::reproduction, m)?)?;
    m.add_function(wrap_pyfunction!(setup::builtin_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(setup::builtin_scenario_text, m)?)?;
    m.add_function(wrap_pyfunction!(_panic, m)?)?;
    m.add_function(wrap_pyfunction!(setup::scaled_evaluator_config, m)?)?;
    m.add_function(wrap_pyfunction!(setup::_sample_kind, m)?)?;
    m.add_function(wrap_pyfunction!(plant::plant_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(plant::config_substeps, m)?)?;
    m.add_function(wrap_pyfunction!(cable::cable_rollout, m)?)?;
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
