//! Scenarios: the serde types of a hand-written scenario file (`spec`), their validated
//! form under a config that episodes start from (`validated`: [`Scenario`]), the seeded
//! encounter sampler (`sampler`), design spec §7.5, the rule both keep, a clear start
//! (`clear_start`), and the scenario files built into the library (`embedded`).

pub mod clear_start;
pub mod embedded;
pub mod sampler;
pub mod spec;
pub mod validated;

pub use spec::{ObstacleSpec, PathSpec, ScenarioSpec, StartSpec};
pub use validated::Scenario;
