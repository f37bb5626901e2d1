//! The plant of one USV driven from Python with given inputs, for the align test and the
//! throughput comparison against the numpy implementation (`colavgym._numpy_plant`).
//!
//! [`plant_rollout`] steps N independent [`Usv`]s — hull (3.10), water jets (3.11)–(3.18)
//! and, in `autopilot` mode, the autopilot of chapter 4 — with commands given per step,
//! exactly as [`Usv::step`] does inside an episode. Single-threaded with the GIL
//! released, so its time is comparable with a (single-threaded) numpy loop.
//!
//! State rows have [`STATE_LEN`] columns, in this order: `x, y, psi, u, v, r` (pose [m,
//! rad] and body velocity [m/s, rad/s]), `rpm, nozzle` (jets [RPM, rad]), then the
//! autopilot: `psi_d, psi_d_dot, u_d, u_d_dot, r_d, r_d_dot` (reference models) and
//! `int_u, int_r` (integrators). Eight-column input rows leave the autopilot settled on
//! the vessel state ([`AutopilotState::settled`]).

use colav_env::config::EnvConfig;
use colav_env::plant::autopilot::AutopilotState;
use colav_env::plant::refmodel::RefState;
use colav_env::plant::vessel::VesselState;
use colav_env::plant::waterjet::{JetDemand, WaterjetState};
use colav_env::plant::{Usv, UsvCommand, UsvParams};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{table, type_name};
use crate::errors::{guard, Error};

/// Columns of a full state row.
pub const STATE_LEN: usize = 16;

fn to_usv(row: &[f64]) -> Usv {
    let state = VesselState {
        x: row[0],
        y: row[1],
        psi: row[2],
        u: row[3],
        v: row[4],
        r: row[5],
    };
    let jets = WaterjetState {
        rpm: row[6],
        nozzle: row[7],
    };
    let autopilot = if row.len() == STATE_LEN {
        AutopilotState {
            heading: RefState {
                x: row[8],
                x_dot: row[9],
            },
            surge: RefState {
                x: row[10],
                x_dot: row[11],
            },
            yaw_rate: RefState {
                x: row[12],
                x_dot: row[13],
            },
            int_u: row[14],
            int_r: row[15],
        }
    } else {
        AutopilotState::settled(&state)
    };
    Usv {
        state,
        jets,
        autopilot,
    }
}

fn write_row(u: &Usv, out: &mut [f64]) {
    let (s, j, a) = (&u.state, &u.jets, &u.autopilot);
    out.copy_from_slice(&[
        s.x,
        s.y,
        s.psi,
        s.u,
        s.v,
        s.r,
        j.rpm,
        j.nozzle,
        a.heading.x,
        a.heading.x_dot,
        a.surge.x,
        a.surge.x_dot,
        a.yaw_rate.x,
        a.yaw_rate.x_dot,
        a.int_u,
        a.int_r,
    ]);
}

/// A float64 numpy array as (shape, row-major data), or an error naming `what`.
pub(crate) fn f64_array(
    obj: &Bound<'_, PyAny>,
    what: &str,
    expected: &str,
) -> crate::errors::Result<(Vec<usize>, Vec<f64>)> {
    let arr = obj.cast::<PyArrayDyn<f64>>().map_err(|_| {
        let dtype = obj
            .getattr("dtype")
            .map(|d| format!(" of dtype {d}"))
            .unwrap_or_default();
        Error::invalid(format!(
            "{what} must be a float64 numpy array {expected}, got a {}{dtype}",
            type_name(obj)
        ))
    })?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let data = ro.as_array().iter().copied().collect();
    Ok((shape, data))
}

/// Vessel steps (USVs × time steps) of one piece of a plant rollout: about 0.1 s at the
/// tens of ns a plant and autopilot step costs.
const PLANT_WORK: usize = 1 << 21;

/// Steps `N` USVs from `states` (`(N, 8)` or `(N, 16)` float64, module docs) with
/// `commands` (float64: `(T, N, 2)` one per step, or `(N, 2)` held for `steps` steps).
/// `mode = "jets"`: `[rpm, nozzle]` jet demands [RPM, rad] (the autopilot is bypassed and
/// its state carried unchanged); `mode = "autopilot"`: `[surge, heading]` references [m/s,
/// rad]. `config`: EnvConfig overrides, validated by [`EnvConfig::validate`] as an env's
/// are; its `dt` [s] is the step and its `usv` the plant (the rest is unused). Returns the states
/// after every step, `(T + 1, N, 16)` with the initial row first, or only the final
/// `(N, 16)` when `record` is false.
#[pyfunction]
#[pyo3(signature = (states, commands, *, mode="jets", steps=None, record=true, config=None))]
pub fn plant_rollout<'py>(
    py: Python<'py>,
    states: &Bound<'py, PyAny>,
    commands: &Bound<'py, PyAny>,
    mode: &str,
    steps: Option<i64>,
    record: bool,
    config: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let autopilot = match mode {
        "jets" => false,
        "autopilot" => true,
        other => {
            return Err(Error::invalid(format!(
                "mode = {other:?} is not a mode (expected \"jets\" or \"autopilot\")"
            ))
            .into())
        }
    };
    let (s_shape, s_data) = f64_array(states, "states", "of shape (N, 8) or (N, 16)")?;
    let (n, cols) = match s_shape[..] {
        [n, c] if n > 0 && (c == 8 || c == STATE_LEN) => (n, c),
        _ => {
            return Err(Error::invalid(format!(
                "states has shape {s_shape:?}, expected (N, 8) or (N, {STATE_LEN}) with N >= 1"
            ))
            .into())
        }
    };
    let (c_shape, c_data) = f64_array(commands, "commands", "of shape (T, N, 2) or (N, 2)")?;
    let held = match c_shape[..] {
        [t, m, 2] if m == n => {
            if steps.is_some_and(|s| s != t as i64) {
                return Err(Error::invalid(format!(
                    "steps = {} disagrees with commands of {t} steps (give one or the other)",
                    steps.unwrap_or_default()
                ))
                .into());
            }
            None
        }
        [m, 2] if m == n => match steps {
            Some(s) if s >= 0 => Some(s as usize),
            _ => {
                return Err(Error::invalid(
                    "commands of shape (N, 2) are held for `steps` steps: give steps >= 0",
                )
                .into())
            }
        },
        _ => {
            return Err(Error::invalid(format!(
                "commands has shape {c_shape:?}, expected ({{T}}, {n}, 2) or ({n}, 2) (one row per state row)"
            ))
            .into())
        }
    };
    let t = held.unwrap_or(c_shape[0]);
    let overrides = match config {
        Some(c) if !c.is_none() => table(c, "config")?,
        _ => toml::Table::new(),
    };
    let cfg = crate::build_config(1, &overrides, &[])?;
    let (p, dt): (UsvParams, f64) = (cfg.usv, cfg.dt);
    let mut usvs: Vec<Usv> = s_data.chunks_exact(cols).map(to_usv).collect();
    let rows = if record { t + 1 } else { 1 };
    let mut out = vec![0.0; rows * n * STATE_LEN];
    if record {
        for (u, o) in usvs.iter().zip(out.chunks_exact_mut(STATE_LEN)) {
            write_row(u, o);
        }
    }
    // Time steps in pieces, the first of about PLANT_WORK vessel steps, a pending signal
    // checked between them (Ctrl-C).
    let mut pace = crate::interrupt::Pace::adaptive(PLANT_WORK / n, 1);
    crate::interrupt::in_pieces(py, t, &mut pace, |steps| {
        guard("plant_rollout", || {
            for k in steps {
                let cmds = match held {
                    Some(_) => &c_data[..],
                    None => &c_data[k * n * 2..(k + 1) * n * 2],
                };
                for (u, c) in usvs.iter_mut().zip(cmds.chunks_exact(2)) {
                    let cmd = if autopilot {
                        UsvCommand::Autopilot {
                            surge: c[0],
                            heading: c[1],
                        }
                    } else {
                        UsvCommand::Jets(JetDemand {
                            rpm: c[0],
                            nozzle: c[1],
                        })
                    };
                    u.step(&p, &cmd, dt);
                }
                if record {
                    let block = &mut out[(k + 1) * n * STATE_LEN..(k + 2) * n * STATE_LEN];
                    for (u, o) in usvs.iter().zip(block.chunks_exact_mut(STATE_LEN)) {
                        write_row(u, o);
                    }
                }
            }
        })
    })?;
    if !record {
        for (u, o) in usvs.iter().zip(out.chunks_exact_mut(STATE_LEN)) {
            write_row(u, o);
        }
    }
    let flat = PyArray1::from_vec(py, out);
    let arr = if record {
        flat.reshape([rows, n, STATE_LEN])?.into_any()
    } else {
        flat.reshape([n, STATE_LEN])?.into_any()
    };
    Ok(arr)
}

/// Physics steps per agent step of the config `config` (a full config dict, as an env's
/// `config`, or overrides of the defaults): [`EnvConfig::substeps`] of it, validated.
#[pyfunction]
pub fn config_substeps(config: &Bound<'_, PyAny>) -> PyResult<usize> {
    let overrides = table(config, "config")?;
    let cfg = EnvConfig::default()
        .with_overrides(&overrides)
        .map_err(|e| Error::config(e.to_string()))?;
    Ok(cfg.substeps())
}
