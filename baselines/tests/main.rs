//! The integration tests of colav-baselines, one module per file of this folder, linked into
//! one test binary (`cargo test -p colav-baselines --test integration [module::]`): one link
//! instead of one per file.

mod chapter7;
mod levels;
mod mechanisms;
mod perception;
mod reproduction;
mod rotation;
