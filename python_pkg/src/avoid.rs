//! The avoidability check (`colav_baselines::avoidability`) for Python:
//! `NativeVecEnv.avoidability(seeds, grid=None)` (the method lives in `vec.rs`'s
//! `#[pymethods]` block and calls [`avoidability`]) and `default_avoidability_grid()`.
//!
//! Each result is a dict, units in the key's doc:
//!
//! | key | type | meaning |
//! |---|---|---|
//! | `seed` | int | env seed of the encounter (its first episode) |
//! | `avoidable` | bool | the reference run or some grid manoeuvre avoids |
//! | `best_clearance` | float [m] | clearance of `best`; without one, the largest of any tried manoeuvre (−inf if none was tried); +inf without obstacles |
//! | `best` | dict or None | `start` (`"encounter_start"`/`"dca_entry"`), `course_offset_deg` [deg], `speed_factor` [· U_d], `hold_s` [s] |
//! | `tried` | int | grid manoeuvres run |
//! | `avoided` | int | grid manoeuvres that avoid |
//! | `reference_collided` | bool | the reference policy alone collides (obstacle or inter-vessel) |
//! | `reference_clearance` | float [m] | clearance of the reference run |
//! | `dca_entry_time` | float [s] or None | first time an obstacle is within d_ca of the system circle in the reference run |

use colav_baselines::avoidability::{Avoidability, AvoidabilityGrid};
use colav_vec_env::VecEnv;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{table, table_to_dict, type_name};
use crate::errors::Error;

/// The dict keys of one result, in order.
pub const KEYS: [&str; 9] = [
    "seed",
    "avoidable",
    "best_clearance",
    "best",
    "tried",
    "avoided",
    "reference_collided",
    "reference_clearance",
    "dca_entry_time",
];

/// Seeds from any iterable of Python integers (list, tuple, range, numpy array).
fn seeds(obj: &Bound<'_, PyAny>) -> crate::errors::Result<Vec<u64>> {
    let expected = "a sequence of integers in [0, 2**64 - 1]";
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(Error::invalid(format!(
            "seeds: got a str, expected {expected}"
        )));
    }
    let iter = obj.try_iter().map_err(|_| {
        Error::invalid(format!(
            "seeds: got a {}, expected {expected}",
            type_name(obj)
        ))
    })?;
    let mut out = Vec::new();
    for (i, item) in iter.enumerate() {
        let item = item.map_err(|e| Error::invalid(format!("seeds: {e}")))?;
        let s = item.extract::<u64>().map_err(|_| {
            Error::invalid(format!(
                "seeds[{i}] = {} is not a seed (expected an integer in [0, 2**64 - 1])",
                item.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        out.push(s);
    }
    Ok(out)
}

/// The grid from `None` (the defaults), a dict or TOML text (over the defaults).
fn grid(obj: Option<&Bound<'_, PyAny>>) -> crate::errors::Result<AvoidabilityGrid> {
    match obj {
        Some(g) if !g.is_none() => Ok(AvoidabilityGrid::from_table(&table(g, "avoidability")?)?),
        _ => Ok(AvoidabilityGrid::default()),
    }
}

fn result<'py>(py: Python<'py>, seed: u64, a: &Avoidability) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let best = match &a.best {
        Some(m) => {
            let b = PyDict::new(py);
            b.set_item("start", m.start.name())?;
            b.set_item("course_offset_deg", m.course_offset_deg)?;
            b.set_item("speed_factor", m.speed_factor)?;
            b.set_item("hold_s", m.hold_s)?;
            Some(b)
        }
        None => None,
    };
    d.set_item(KEYS[0], seed)?;
    d.set_item(KEYS[1], a.avoidable)?;
    d.set_item(KEYS[2], a.best_clearance_m)?;
    d.set_item(KEYS[3], best)?;
    d.set_item(KEYS[4], a.tried)?;
    d.set_item(KEYS[5], a.avoided)?;
    d.set_item(KEYS[6], a.reference_collided)?;
    d.set_item(KEYS[7], a.reference_clearance_m)?;
    d.set_item(KEYS[8], a.dca_entry_time_s)?;
    Ok(d)
}

/// `NativeVecEnv.avoidability`: arguments checked with the GIL held, the checks run on
/// the env's pool with the GIL released, one dict per seed in order.
pub fn avoidability<'py>(
    py: Python<'py>,
    env: &VecEnv,
    seeds_obj: &Bound<'py, PyAny>,
    grid_obj: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let seeds = seeds(seeds_obj)?;
    let grid = grid(grid_obj)?;
    // The checks ask before each manoeuvre (about 1/200 of an encounter's 1 CPU s)
    // whether to go on, and stop once a signal is pending (Ctrl-C).
    let out = crate::interrupt::watched(py, "avoidability", |stop| {
        let go_on = || !stop.load(std::sync::atomic::Ordering::Relaxed);
        env.avoidability_while(&seeds, &grid, &go_on)
    })?
    .map_err(Error::from)?
    .ok_or_else(|| Error::internal("the avoidability checks stopped without a signal"))?;
    let rows = seeds
        .iter()
        .zip(&out)
        .map(|(&s, a)| result(py, s, a))
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, rows)
}

/// The default avoidability grid, as a dict (`colav_baselines::avoidability` documents
/// each field and its unit).
#[pyfunction]
pub fn default_avoidability_grid(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    table_to_dict(py, &AvoidabilityGrid::default().to_table())
}
