//! The thin pyo3 layer of colavgym: conversion, validation, GIL release and error mapping.
//! Behaviour lives in the Rust crates; this module only exposes them to Python.

use pyo3::prelude::*;

/// The private native module `colavgym._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
