//! colav-vec-env: N colavgym episodes stepped in parallel (rayon) into contiguous,
//! preallocated batch buffers, with the CAA/NSB reference policy for every episode.
//! [`MultiAgentVecEnv`] ([`multi`]) is the same batch as N formations × 2 agents: both are
//! the one generic [`Batch`] over an agents dimension (1 or 2), differing only in how it
//! views an episode ([`View`]: [`SingleAgent`], [`MultiAgent`]); [`BatchEnv`] drives
//! either as a trait object.
//!
//! # Contract
//! - **Determinism.** Env `i` of a batch seeded with `s` (or with `seeds[i]`) uses the
//!   seed `s + i` (Gymnasium's convention), and its `k`-th episode draws everything from
//!   [`colav_env::episode_rng`]`(s + i, 0, k)`; a seed `s` for which `s + num_envs − 1`
//!   overflows `u64` is an error (it would repeat another batch's envs). Episodes never
//!   share state, so results are bit-identical for any `num_threads` and any chunking,
//!   and env `i` equals a single [`Episode`](colav_env::episode::Episode) driven with the
//!   same seed (the *align* property).
//! - **No allocation per step.** `step` and `reference_actions` write into buffers made by
//!   `new`; resets reuse each env's scenario buffer.
//! - **All or nothing.** A bad action batch (wrong length, NaN, ±∞) is an error naming the
//!   env index and the component, and nothing is stepped.
//!
//! # Autoreset (Gymnasium 1.x)
//! - [`AutoresetMode::NextStep`] (default): the step after an episode ends resets it,
//!   ignores its action, and returns the reset observation with reward 0 and both flags
//!   false.
//! - [`AutoresetMode::SameStep`]: the ending step returns the reset observation; the final
//!   observation goes to [`VecEnv::final_observations`] and the final statistics to
//!   [`VecEnv::stats`], flagged by [`VecEnv::has_final`].
//! - [`AutoresetMode::Disabled`]: ended episodes stay ended (reward 0, flags repeated)
//!   until `reset` with a mask selects them.
//!
//! # Modules
//! In layers, each using only those listed before it (`tools/module_cycles.py` checks
//! that no two modules use each other): `error` (the error type), [`stats`] (the
//! statistics row); `source` (where scenarios come from); `envs` (the episodes, their
//! seeding, the autoreset mode and the pool); `batch` ([`Batch`], its buffers and the
//! parallel step with autoreset, for either view; [`BatchEnv`]); `single` ([`VecEnv`]),
//! [`multi`] ([`MultiAgentVecEnv`]) and `reference` (the encounters and their
//! avoidability over a batch); [`state`] (saved states of a [`VecEnv`]).

mod batch;
mod envs;
mod error;
pub mod multi;
mod reference;
mod single;
mod source;
pub mod state;
pub mod stats;

pub use batch::{Batch, BatchBuilder, BatchEnv, View};
pub use envs::{AutoresetMode, SERIAL_BELOW};
pub use error::{ErrorKind, Result, VecEnvError};
pub use multi::{MultiAgent, MultiAgentVecEnv};
pub use single::{SingleAgent, VecEnv};
pub use source::ScenarioSource;
pub use state::STATE_FORMAT;
pub use stats::STATS_LEN;
