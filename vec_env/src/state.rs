//! Saved states of a [`VecEnv`]: every episode, its reference policy and its reset
//! bookkeeping, and the batch buffers, as bytes ([`VecEnv::state`]) that
//! [`VecEnv::set_state`] restores into an env of the same set-up — after which the two
//! continue bit-identically (the episodes hold no state outside what is saved).
//!
//! # Format
//! `postcard` (a compact, stable serde encoding) of a header and the payload:
//! - the magic bytes `colavgym-state` and [`STATE_FORMAT`], the version of this layout,
//!   bumped whenever a saved type changes, so that bytes of another format are refused
//!   rather than misread;
//! - the package version that wrote them (reported in errors);
//! - a fingerprint of the set-up — the config, the scenario source, the autoreset mode,
//!   the number of envs — so that a state is only restored into an env it came from
//!   (the thread count is not part of it: results do not depend on it).
//!
//! Restoring decodes and checks everything first and swaps the state in last: an error
//! leaves the env unchanged. Bytes of any length and content are safe to pass: postcard
//! bounds every length by the input it reads.

use serde::{Deserialize, Serialize};

use crate::batch::Buffers;
use crate::envs::Slot;
use crate::{Result, VecEnv, VecEnvError};

/// Version of the saved-state layout; bumped whenever a saved type changes.
pub const STATE_FORMAT: u32 = 1;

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
    slots: &'a [Slot],
    buffers: &'a Buffers,
}

/// The saved state, decoded.
#[derive(Deserialize)]
struct Loaded {
    /// Checked before the whole state is decoded.
    _header: Header,
    slots: Vec<Slot>,
    buffers: Buffers,
}

/// FNV-1a (64 bit) of `bytes`, continuing from `hash`: a stable fingerprint, the same on
/// every machine and build (unlike `std`'s hasher, whose output is unspecified).
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// FNV-1a's offset basis.
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

fn invalid(reason: impl Into<String>) -> VecEnvError {
    VecEnvError::State {
        reason: reason.into(),
    }
}

impl VecEnv {
    /// A fingerprint of what a saved state depends on: the config, the scenario source,
    /// the autoreset mode and the number of envs (module doc).
    pub fn fingerprint(&self) -> u64 {
        let mut h = FNV_OFFSET;
        let shared = &self.envs.shared;
        h = fnv1a(h, &encode(&shared.cfg));
        h = fnv1a(h, &shared.scenarios.source_bytes());
        h = fnv1a(h, &[shared.autoreset.code()]);
        fnv1a(h, &(self.envs.slots.len() as u64).to_le_bytes())
    }

    /// The state of every env and the batch buffers, as bytes (module doc). Restore with
    /// [`set_state`](Self::set_state) on an env of the same set-up.
    pub fn state(&self) -> Vec<u8> {
        let saved = Saved {
            header: Header {
                magic: MAGIC,
                format: STATE_FORMAT,
                package: env!("CARGO_PKG_VERSION").to_owned(),
                fingerprint: self.fingerprint(),
            },
            slots: &self.envs.slots,
            buffers: &self.buf,
        };
        postcard::to_stdvec(&saved).expect("the state types serialise without failing")
    }

    /// Restores a state written by [`state`](Self::state). Errors (the env unchanged):
    /// bytes that are not a colavgym state, a state of another format version, or one
    /// saved from an env of another set-up (config, scenarios, autoreset mode or number
    /// of envs).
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
        let loaded: Loaded = postcard::from_bytes(bytes)
            .map_err(|e| invalid(format!("the saved state is damaged ({e})")))?;
        if loaded.slots.len() != self.envs.slots.len() || !loaded.buffers.same_shape(&self.buf) {
            return Err(invalid("the saved state is damaged (buffer sizes)"));
        }
        self.envs.slots = loaded.slots;
        self.buf = loaded.buffers;
        Ok(())
    }
}

/// `v` in postcard.
pub(crate) fn encode<T: Serialize + ?Sized>(v: &T) -> Vec<u8> {
    postcard::to_stdvec(v).expect("the set-up types serialise without failing")
}
