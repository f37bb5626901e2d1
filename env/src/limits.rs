//! The fixed sizes every layer may import: how many vessels, obstacles, evaluated
//! encounters and cable nodes an episode holds. They live below everything else (this
//! module imports nothing of the crate but the error type), so the config, the scenario
//! and the episode read one number each without importing one another.

use crate::error::{ConfigError, Result};

/// Most vessels in an episode (the formation).
pub const MAX_VESSELS: usize = 2;
/// Most obstacles in an episode; fixed so the episode state has a fixed size.
pub const MAX_OBSTACLES: usize = 8;
/// Encounters scored by the COLREGs evaluator per episode: the first this many obstacles
/// to come within the evaluation range (the evaluator is 344 B; all eight would break the
/// 4 KiB state budget per episode).
pub const MAX_EVALUATED: usize = 4;

/// The one check of a vessel count (config, scenario, sampler, binding): the formation
/// is one vessel or two (the NSB of chapter 6 is written for a pair), so `num_vessels`
/// must be 1 or 2.
pub fn check_num_vessels(num_vessels: usize) -> Result<()> {
    if !(1..=MAX_VESSELS).contains(&num_vessels) {
        return Err(ConfigError::OutOfRange {
            field: "num_vessels".into(),
            value: num_vessels as f64,
            expected: "1 or 2".into(),
        });
    }
    Ok(())
}

/// Most nodes of the towed sweep cable (both tow points included); the cable's state is
/// a fixed array of this many nodes, of which the config's `cable.nodes` are in use.
pub const MAX_CABLE_NODES: usize = 64;
