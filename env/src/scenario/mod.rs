//! Scenarios: the serde types of a hand-written scenario file (`spec`) and the seeded
//! encounter sampler (`sampler`), SPEC 7.5, and the scenario files built into the library
//! (`embedded`).

pub mod embedded;
pub mod sampler;
pub mod spec;

pub use spec::{ObstacleSpec, PathSpec, ScenarioSpec, StartSpec};
