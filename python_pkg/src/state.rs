//! The state of one episode as a dict, for renderers and plots: everything in NED metres
//! and radians, read from the episode and its reference policy (never mutated). The
//! vision cones are the policy's last perception, as it decided on them.

use colav_baselines::mode::Mode;
use colav_baselines::trajectory::Phase;
use colav_vec_env::BatchEnv;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::array2;

/// The dict of env `i` (see `episode_state` of the batch base, `batch.rs`); `i` is in range.
pub fn episode_state<'py>(
    py: Python<'py>,
    env: &dyn BatchEnv,
    i: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = env.config();
    let ep = env.episode(i);
    let policy = env.policy(i);
    let d = PyDict::new(py);
    let vessels: Vec<f64> = ep
        .usvs()
        .iter()
        .flat_map(|u| {
            let s = &u.state;
            [s.x, s.y, s.psi, s.u, s.v, s.r]
        })
        .collect();
    d.set_item("vessels", array2(py, &vessels, ep.num_vessels(), 6)?)?;
    // The towed cable: node positions (k, 2), each segment's tension [N] (k − 1), and
    // the working load; no rows without a cable.
    let nodes: Vec<f64> = ep
        .cable_nodes(cfg)
        .iter()
        .flat_map(|x| [x.x, x.y])
        .collect();
    let k = nodes.len() / 2;
    let tensions: Vec<f64> = match ep.cable() {
        Some(c) => (0..k.saturating_sub(1))
            .map(|s| c.segment_tension(&cfg.cable, s))
            .collect(),
        None => Vec::new(),
    };
    d.set_item("cable", array2(py, &nodes, k, 2)?)?;
    d.set_item("cable_tensions", PyArray1::from_slice(py, &tensions))?;
    d.set_item("cable_working_load", cfg.cable.working_load)?;
    // The reference policy's collision-avoidance range d_ca [m] (from the system circle):
    // the renderer draws the ring ‖p − p_b‖ = d_ca + R_sys it reacts within.
    d.set_item("d_ca", policy.params().d_ca)?;
    let obstacles: Vec<f64> = ep
        .obstacles()
        .iter()
        .flat_map(|o| [o.x, o.y, o.psi, o.u, o.radius])
        .collect();
    let m = ep.obstacles().len();
    d.set_item("obstacles", array2(py, &obstacles, m, 5)?)?;
    let wps: Vec<f64> = ep
        .route()
        .waypoints()
        .iter()
        .flat_map(|w| [w.x, w.y])
        .collect();
    d.set_item("waypoints", array2(py, &wps, wps.len() / 2, 2)?)?;
    d.set_item("next_waypoint", ep.route().next_index())?;
    let pp = ep.guidance_view().point;
    d.set_item(
        "path_point",
        PyArray1::from_slice(py, &[pp.p.x, pp.p.y, pp.gamma]),
    )?;
    let p_b = ep.barycenter();
    let v_b = ep.barycenter_velocity();
    d.set_item("barycenter", PyArray1::from_slice(py, &[p_b.x, p_b.y]))?;
    d.set_item(
        "barycenter_velocity",
        PyArray1::from_slice(py, &[v_b.x, v_b.y]),
    )?;
    let r_sys = ep.system_radius(cfg);
    d.set_item("system_radius", r_sys)?;
    d.set_item("vessel_radius", cfg.vessel_radius)?;
    let mode = policy.mode();
    d.set_item("mode", mode.code())?;
    d.set_item("mode_name", mode.name())?;
    // The cones the policy decided on at its last decision, with the α₀ it used (δ-tuned
    // where the scenario sets `delta`): drawn, not recomputed.
    let seen = policy.last_perception();
    let trigger = policy.mode_state().trigger;
    let cones: Vec<f64> = (0..m)
        .flat_map(|j| {
            let cone = seen.cone(j, mode);
            let (bearing, half_width) = cone.unwrap_or((0.0, 0.0));
            let distance = if j < seen.count {
                seen.cones[j].distance
            } else {
                0.0
            };
            let active =
                cone.is_some() && mode != Mode::PathFollowing && j < 8 && (trigger >> j) & 1 == 1;
            [
                bearing,
                half_width,
                distance,
                f64::from(u8::from(cone.is_some())),
                f64::from(u8::from(active)),
            ]
        })
        .collect();
    d.set_item("vision_cones", array2(py, &cones, m, 5)?)?;
    let (path, theta) = policy.trajectory().path();
    let tp = path.point(theta);
    d.set_item("avoiding", policy.trajectory().phase() != Phase::Idle)?;
    d.set_item(
        "policy_path_point",
        PyArray1::from_slice(py, &[tp.p.x, tp.p.y, tp.gamma]),
    )?;
    d.set_item("time", ep.time())?;
    d.set_item("duration", ep.duration())?;
    d.set_item("terminated", ep.terminated())?;
    d.set_item("truncated", ep.truncated())?;
    Ok(d)
}
