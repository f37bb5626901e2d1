//! The integration tests of colav-env, one module per file of this folder, linked into one
//! test binary (`cargo test -p colav-env --test integration [module::]`): one link instead
//! of one per file.

/// What several test modules share: the referee's hand-built test vessel (`ship`, which
/// takes `math`, `unit`, `wrap_angle` and `Vec2` from here) and an example scenario file.
mod common {
    use colav_env::geometry::{unit, wrap_angle, Vec2};
    use colav_env::math;

    pub mod example;
    pub mod ship;
}

mod agents;
mod divergence;
mod episode;
mod observation;
mod reactive;
mod referee;
mod scenario_reads;
mod scenario_validation;
mod schema_tables;
mod sharp_turns;
mod step_bounds;
mod traffic;
