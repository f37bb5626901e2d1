//! The towed cable driven from Python along given end tracks, for the cross-check against
//! MoorDyn (tests/python/test_cable_moordyn.py) and for looking at the line on its own.
//!
//! [`cable_rollout`] lays a [`CableState`] between the first rows of the two end tracks
//! ([`CableState::laid`]) and steps it once per further row with the ends prescribed,
//! exactly as the episode does after the hulls' step. Single-threaded, GIL released.

use colav_env::geometry::Vec2;
use colav_env::plant::cable::{CableEnd, CableParams, CableState};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::table;
use crate::errors::{guard, Error, Result};

/// Most rows of an end track (steps + 1).
pub const MAX_STEPS: usize = 1_000_000;
/// Most node rows (rows × nodes) one rollout records, so that each returned array stays
/// under ~160 MB.
pub const MAX_NODE_ROWS: usize = 10_000_000;
/// Largest time step [s].
pub const MAX_DT: f64 = 10.0;

/// An end track: a float64 array of shape `(T, 4)` (x, y, vx, vy per row), all finite.
fn track(obj: &Bound<'_, PyAny>, what: &str) -> Result<(usize, Vec<f64>)> {
    let (shape, data) =
        crate::plant::f64_array(obj, what, "of shape (T, 4) (x, y, vx, vy per step)")?;
    let rows = match shape[..] {
        [t, 4] if (1..=MAX_STEPS).contains(&t) => t,
        _ => {
            return Err(Error::invalid(format!(
                "{what} has shape {shape:?}, expected (T, 4) with 1 <= T <= {MAX_STEPS} \
                 (x, y, vx, vy per step)"
            )))
        }
    };
    if let Some(i) = data.iter().position(|x| !x.is_finite()) {
        const COLUMNS: [&str; 4] = ["x", "y", "vx", "vy"];
        return Err(Error::invalid(format!(
            "{what}[{}, {}] ({}) = {} (expected finite numbers)",
            i / 4,
            i % 4,
            COLUMNS[i % 4],
            data[i]
        )));
    }
    Ok((rows, data))
}

/// The cable's parameters: `CableParams` fields over the defaults, validated.
fn cable_params(obj: Option<&Bound<'_, PyAny>>) -> Result<CableParams> {
    let t = match obj {
        Some(o) if !o.is_none() => table(o, "params")?,
        _ => toml::Table::new(),
    };
    let p: CableParams = toml::Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| {
            Error::config(format!(
                "params: {} (expected CableParams fields, see colav_env::plant::cable)",
                e.message()
            ))
        })?;
    p.validate()?;
    Ok(p)
}

fn end(row: &[f64]) -> CableEnd {
    CableEnd {
        position: Vec2::new(row[0], row[1]),
        velocity: Vec2::new(row[2], row[3]),
    }
}

/// Steps the towed cable with its ends on the tracks `ends_a` (node 0, Odin's tow point)
/// and `ends_b` (node N−1, Frigg's): float64 arrays of shape `(T, 4)`, row k the end's
/// position [m] and velocity [m/s] at time k·`dt`. The cable is laid at row 0 on an arc
/// of its unstretched length bulging towards `astern` (a 2-vector; default: against the
/// ends' mean initial velocity, which must then be non-zero), every node moving at that
/// mean velocity, then stepped to rows 1..T with `dt` [s]. `params`: `CableParams`
/// fields over the defaults (a dict or TOML text). Returns a dict of arrays with row k
/// at time k·`dt`: `positions` and `velocities` `(T, N, 2)`, `tensions` `(T, 2)` (end
/// segments), `end_forces` `(T, 2, 2)` (on the tow points), `max_tension` `(T,)` and
/// `sound` `(T,)` (bool, [`CableState::is_sound`]).
#[pyfunction]
#[pyo3(signature = (ends_a, ends_b, dt=0.1, params=None, *, astern=None))]
pub fn cable_rollout<'py>(
    py: Python<'py>,
    ends_a: &Bound<'py, PyAny>,
    ends_b: &Bound<'py, PyAny>,
    dt: f64,
    params: Option<&Bound<'py, PyAny>>,
    astern: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(dt.is_finite() && dt > 0.0 && dt <= MAX_DT) {
        return Err(Error::invalid(format!(
            "dt = {dt} (expected a number of seconds in (0, {MAX_DT}])"
        ))
        .into());
    }
    let p = cable_params(params)?;
    let (t, a) = track(ends_a, "ends_a")?;
    let (tb, b) = track(ends_b, "ends_b")?;
    if tb != t {
        return Err(Error::invalid(format!(
            "ends_b has {tb} rows, ends_a {t} (expected one row per step in both)"
        ))
        .into());
    }
    let n = p.nodes;
    if t * n > MAX_NODE_ROWS {
        return Err(Error::invalid(format!(
            "{t} rows × {n} nodes = {} node rows, expected at most {MAX_NODE_ROWS} \
             (fewer rows or nodes)",
            t * n
        ))
        .into());
    }
    let (a0, b0) = (end(&a[..4]), end(&b[..4]));
    let velocity = (a0.velocity + b0.velocity) * 0.5;
    let astern = match astern {
        Some(v) => {
            let norm = match v[..] {
                [x, y] => Vec2::new(x, y).norm(),
                _ => f64::NAN,
            };
            if !(norm.is_finite() && norm > 0.0) {
                return Err(Error::invalid(format!(
                    "astern = {v:?} (expected a finite, non-zero 2-vector)"
                ))
                .into());
            }
            Vec2::new(v[0], v[1]) / norm
        }
        None => {
            let norm = velocity.norm();
            if norm == 0.0 {
                return Err(Error::invalid(
                    "the ends start at rest: give astern (the side the laid cable bulges to)",
                )
                .into());
            }
            -velocity / norm
        }
    };
    let mut positions = vec![0.0; t * n * 2];
    let mut velocities = vec![0.0; t * n * 2];
    let mut tensions = vec![0.0; t * 2];
    let mut forces = vec![0.0; t * 4];
    let mut max_tension = vec![0.0; t];
    let mut sound = vec![false; t];
    py.detach(|| {
        guard("cable_rollout", || {
            let mut st = CableState::laid(&p, &a0.position, &b0.position, &astern, &velocity);
            for k in 0..t {
                if k > 0 {
                    let (ea, eb) = (end(&a[4 * k..4 * k + 4]), end(&b[4 * k..4 * k + 4]));
                    st.step(&p, &ea, &eb, dt);
                }
                let rows = 2 * n * k..2 * n * (k + 1);
                for (i, (x, v)) in positions[rows.clone()]
                    .chunks_exact_mut(2)
                    .zip(velocities[rows].chunks_exact_mut(2))
                    .enumerate()
                {
                    x.copy_from_slice(st.position[i].as_slice());
                    v.copy_from_slice(st.velocity[i].as_slice());
                }
                tensions[2 * k..2 * k + 2].copy_from_slice(&st.end_tension);
                for (j, f) in st.end_force.iter().enumerate() {
                    forces[4 * k + 2 * j..4 * k + 2 * j + 2].copy_from_slice(f.as_slice());
                }
                max_tension[k] = st.max_tension;
                sound[k] = st.is_sound(&p);
            }
        })
    })?;
    let out = PyDict::new(py);
    out.set_item(
        "positions",
        PyArray1::from_vec(py, positions).reshape([t, n, 2])?,
    )?;
    out.set_item(
        "velocities",
        PyArray1::from_vec(py, velocities).reshape([t, n, 2])?,
    )?;
    out.set_item(
        "tensions",
        PyArray1::from_vec(py, tensions).reshape([t, 2])?,
    )?;
    out.set_item(
        "end_forces",
        PyArray1::from_vec(py, forces).reshape([t, 2, 2])?,
    )?;
    out.set_item("max_tension", PyArray1::from_vec(py, max_tension))?;
    out.set_item("sound", PyArray1::from_vec(py, sound))?;
    Ok(out)
}
