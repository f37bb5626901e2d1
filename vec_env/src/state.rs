//! Saved states of a [`VecEnv`]: every episode, its reference policy and its reset
//! bookkeeping, and the batch buffers, as bytes ([`VecEnv::state`]) that
//! [`VecEnv::set_state`] restores into an env of the same set-up — after which the two
//! continue bit-identically (the episodes hold no state outside what is saved).
//!
//! # Format
//! `postcard` (a compact, stable serde encoding) of a header and the payload:
//! - the magic bytes `colavgym-state` and [`STATE_FORMAT`], the version of this layout,
//!   bumped whenever a saved type changes, so that bytes of another format are refused
//!   (the error names both versions) rather than misread;
//! - the package version that wrote them (reported in errors);
//! - a fingerprint of the set-up — the config, the scenario source, the autoreset mode,
//!   the number of envs — so that a state is only restored into an env it came from
//!   (the thread count is not part of it: results do not depend on it). It is computed
//!   once, when the env is made ([`VecEnv::fingerprint`]).
//!
//! The payload: the waypoint list of each fixed scenario, once; then every env's slot,
//! in which a route sharing one of those lists (the episode's and the reference policy's)
//! is written as the list's index ([`Waypoints::with_listed`]); then the buffers. Restored,
//! those routes share the restoring env's own lists again, as after a reset: a state of
//! N envs on a route of many waypoints holds one copy of it, not 2N, and so does the env
//! it is restored into.
//!
//! Format history: 1, every route written in full in each slot (and restored unshared);
//! 2, the shared routes once.
//!
//! Restoring decodes and checks everything first and swaps the state in last: an error
//! leaves the env unchanged. Bytes of any length and content are safe to pass: postcard
//! bounds every length by the input it reads.

use colav_env::geometry::Vec2;
use colav_env::guidance::path::Waypoints;
use serde::{Deserialize, Serialize};

use crate::batch::Buffers;
use crate::envs::Slot;
use crate::error::{Result, VecEnvError};
use crate::single::VecEnv;

/// Version of the saved-state layout; bumped whenever a saved type changes (module doc:
/// the format history).
pub const STATE_FORMAT: u32 = 2;

/// First bytes of every saved state.
const MAGIC: [u8; 14] = *b"colavgym-state";

/// What precedes the payload.
#[derive(Debug, Serialize, Deserialize)]
struct Header {
    magic: [u8; 14],
    format: u32,
    /// Version of the package that wrote the state.
    package: String,
    /// [`VecEnv::fingerprint`] of the env that wrote it.
    fingerprint: u64,
}

/// The saved state, borrowed from the env when saving.
#[derive(Serialize)]
struct Saved<'a> {
    header: Header,
    /// The fixed scenarios' waypoint lists, which the slots refer to by index.
    routes: Vec<&'a [Vec2]>,
    slots: &'a [Slot],
    buffers: &'a Buffers,
}

/// The saved state, decoded.
#[derive(Deserialize)]
struct Loaded {
    /// Checked before the whole state is decoded.
    _header: Header,
    routes: Vec<Vec<Vec2>>,
    slots: Vec<Slot>,
    buffers: Buffers,
}

fn invalid(reason: impl Into<String>) -> VecEnvError {
    VecEnvError::State {
        reason: reason.into(),
    }
}

impl VecEnv {
    /// A fingerprint of what a saved state depends on: the config, the scenario source,
    /// the autoreset mode and the number of envs (module doc). Computed once, by `new`.
    pub fn fingerprint(&self) -> u64 {
        self.envs.shared.fingerprint
    }

    /// The state of every env and the batch buffers, as bytes (module doc). Restore with
    /// [`set_state`](Self::set_state) on an env of the same set-up.
    pub fn state(&self) -> Vec<u8> {
        let lists = self.envs.shared.scenarios.shared_routes();
        let saved = Saved {
            header: Header {
                magic: MAGIC,
                format: STATE_FORMAT,
                package: env!("CARGO_PKG_VERSION").to_owned(),
                fingerprint: self.fingerprint(),
            },
            routes: lists.iter().map(|l| &l[..]).collect(),
            slots: &self.envs.slots,
            buffers: &self.buf,
        };
        Waypoints::with_listed(&lists, || postcard::to_stdvec(&saved))
            .expect("the state types serialise without failing")
    }

    /// Restores a state written by [`state`](Self::state). Errors (the env unchanged):
    /// bytes that are not a colavgym state, a state of another format version (an older
    /// colavgym's), or one saved from an env of another set-up (config, scenarios,
    /// autoreset mode or number of envs).
    pub fn set_state(&mut self, bytes: &[u8]) -> Result<()> {
        let header: Header = postcard::take_from_bytes::<Header>(bytes)
            .map(|(h, _)| h)
            .map_err(|_| invalid("these bytes are not a saved colavgym env state"))?;
        if header.magic != MAGIC {
            return Err(invalid("these bytes are not a saved colavgym env state"));
        }
        if header.format != STATE_FORMAT {
            return Err(invalid(format!(
                "the state has format {} (written by colavgym {}), this colavgym {} reads \
                 format {STATE_FORMAT}",
                header.format,
                header.package,
                env!("CARGO_PKG_VERSION")
            )));
        }
        if header.fingerprint != self.fingerprint() {
            return Err(invalid(
                "the state was saved from an env of another set-up (config, scenarios, \
                 autoreset mode or number of envs differ)",
            ));
        }
        // The slots' routes are read as this env's own lists (which the fingerprint says
        // are the saved ones; checked below): shared, as the env's episodes share them.
        let lists = self.envs.shared.scenarios.shared_routes();
        let loaded: Loaded = Waypoints::with_listed(&lists, || postcard::from_bytes(bytes))
            .map_err(|e| invalid(format!("the saved state is damaged ({e})")))?;
        if loaded.slots.len() != self.envs.slots.len() || !loaded.buffers.same_shape(&self.buf) {
            return Err(invalid("the saved state is damaged (buffer sizes)"));
        }
        if !loaded
            .routes
            .iter()
            .map(|r| &r[..])
            .eq(lists.iter().map(|l| &l[..]))
        {
            return Err(invalid("the saved state is damaged (routes)"));
        }
        self.envs.slots = loaded.slots;
        self.buf = loaded.buffers;
        Ok(())
    }
}
