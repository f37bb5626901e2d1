//! The schema tables of the module, each read from its one declaration in the Rust crates:
//! the observation's fields (single- and multi-agent), the action's components, the
//! reward weights and the statistics columns, one dict per row.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::agents::AgentGroup;
use colav_env::episode::observation::ObsField;
use colav_env::episode::ObsGroup;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::Error;

/// The observation's field table (`colav_env::episode::observation`), one dict per field:
/// `group` (header, vessel, obstacle), `name` (with `{i}`/`{k}` for the block index),
/// `unit`, `scale`, `low`, `high`, `meaning`, `offset` (index of the field in block 0)
/// and `stride` (entries per block; 0 for the header).
#[pyfunction]
pub fn observation_fields(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let groups = ObsGroup::ALL.map(|g| (g.name(), g.fields(), g.placeholder()));
    field_table(py, groups, |g, slot| ObsGroup::ALL[g].entry(0, slot))
}

/// The rows of an observation field table, one dict per field of each group `(name,
/// fields, placeholder)` in order: `entry(group index, slot)` is the field's index in
/// block 0; the stride is the group's number of fields, or 0 for a group without blocks
/// (no placeholder).
fn field_table<'py>(
    py: Python<'py>,
    groups: impl IntoIterator<Item = (&'static str, &'static [ObsField], Option<&'static str>)>,
    entry: impl Fn(usize, usize) -> usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let mut out = Vec::new();
    for (g, (group, fields, placeholder)) in groups.into_iter().enumerate() {
        let stride = placeholder.map_or(0, |_| fields.len());
        for (slot, f) in fields.iter().enumerate() {
            let d = PyDict::new(py);
            d.set_item("group", group)?;
            d.set_item("name", f.name)?;
            d.set_item("unit", f.unit)?;
            d.set_item("scale", f.scale)?;
            d.set_item("low", f.low)?;
            d.set_item("high", f.high)?;
            d.set_item("meaning", f.meaning)?;
            d.set_item("offset", entry(g, slot))?;
            d.set_item("stride", stride)?;
            out.push(d);
        }
    }
    Ok(out)
}

/// The action's component table of `level` (`colav_env::episode::action`), one dict per
/// component: `name` (with `{i}` for the vessel index), `meaning`, `unit`, `range` (the
/// physical value at −1, 0 and +1 in terms of the config keys), `values` (those three
/// values under the default config of `num_vessels` vessels and desired speed `u_d`
/// [m/s]), `offset` (index in block 0) and `stride` (components per vessel block; 0 for
/// `guidance`, which has one block).
#[pyfunction]
#[pyo3(signature = (level, num_vessels=2, u_d=5.0))]
pub fn action_fields<'py>(
    py: Python<'py>,
    level: &str,
    num_vessels: usize,
    u_d: f64,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    use colav_env::episode::action::{action_blocks, action_fields};
    let level = ActionLevel::parse(level).map_err(|e| Error::config(e.to_string()))?;
    let cfg = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    let fields = action_fields(level);
    let stride = if action_blocks(level, 2) > 1 {
        fields.len()
    } else {
        0
    };
    let mut out = Vec::new();
    for (slot, f) in fields.iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("name", f.name)?;
        d.set_item("meaning", f.meaning)?;
        d.set_item("unit", f.unit)?;
        d.set_item("range", f.range.to_vec())?;
        d.set_item(
            "values",
            [-1.0, 0.0, 1.0].map(|a| (f.decode)(&cfg, u_d, a)).to_vec(),
        )?;
        d.set_item("offset", slot)?;
        d.set_item("stride", stride)?;
        out.push(d);
    }
    Ok(out)
}

/// The reward table (`colav_env::episode::reward::REWARD_PARAMS`), one dict per
/// `RewardWeights` field in field order: `name`, `when` (`physics_step`, `terminal`, or
/// `scale` for a saturation scale), `sign` (+1 bonus, −1 penalty, 0 scale), `formula`
/// (the term without its weight; for a scale, the name of its term), `unit`, `meaning`
/// and `default` (its value in the default config of `num_vessels` vessels).
#[pyfunction]
#[pyo3(signature = (num_vessels=2))]
pub fn reward_params(py: Python<'_>, num_vessels: usize) -> PyResult<Vec<Bound<'_, PyDict>>> {
    use colav_env::episode::reward::REWARD_PARAMS;
    let cfg = EnvConfig {
        num_vessels,
        ..EnvConfig::default()
    };
    let mut out = Vec::new();
    for p in &REWARD_PARAMS {
        let d = PyDict::new(py);
        d.set_item("name", p.name)?;
        d.set_item("when", p.when.name())?;
        d.set_item("sign", p.sign)?;
        d.set_item("formula", p.formula)?;
        d.set_item("unit", p.unit)?;
        d.set_item("meaning", p.meaning)?;
        d.set_item("default", (p.value)(&cfg.reward))?;
        out.push(d);
    }
    Ok(out)
}

/// The columns of the statistics rows, in order, each a dict `name`, `unit`, `meaning`
/// (`colav_vec_env::stats::COLUMNS`, the one declaration of the schema).
#[pyfunction]
pub fn stat_columns(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    colav_vec_env::stats::COLUMNS
        .iter()
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("name", c.name)?;
            d.set_item("unit", c.unit)?;
            d.set_item("meaning", c.meaning)?;
            Ok(d)
        })
        .collect()
}

/// The per-vessel observation's field table (`colav_env::episode::agents`), one dict per
/// field: `group` (own, partner, obstacle), `name` (`{k}` for the block index), `unit`,
/// `scale`, `low`, `high`, `meaning`, `offset` and `stride` (0 for a group without blocks).
#[pyfunction]
pub fn agent_observation_fields(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let groups = AgentGroup::ALL.map(|g| (g.name(), g.fields(), g.placeholder()));
    field_table(py, groups, |g, slot| AgentGroup::ALL[g].entry(0, slot))
}
