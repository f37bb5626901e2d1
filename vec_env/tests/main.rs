//! The integration tests of colav-vec-env, one module per file of this folder, linked into
//! one test binary (`cargo test -p colav-vec-env --test integration [module::]`): one link
//! instead of one per file. `alloc.rs` is a binary of its own: its counting global
//! allocator must see only its own tests.

mod common;

mod avoidability;
mod contract;
mod docs;
mod fuzz;
mod long_route;
mod multi;
mod reactive;
mod seeds;
mod state;
