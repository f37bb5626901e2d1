//! Saved states of a [`Batch`] (a [`VecEnv`](crate::VecEnv) or a
//! [`MultiAgentVecEnv`](crate::MultiAgentVecEnv)): every episode, its reference policy and
//! its reset bookkeeping, and the batch buffers, as bytes ([`Batch::state`]) that
//! [`Batch::set_state`] restores into a batch of the same set-up — after which the two
//! continue bit-identically (the episodes hold no state outside what is saved).
//!
//! # Format
//! Three parts, in this order:
//! 1. the header, in `postcard` (a compact, stable serde encoding):
//!    - the magic bytes `colavgym-state` and [`STATE_FORMAT`], the version of this layout,
//!      bumped whenever a saved type changes, so that bytes of another format are refused
//!      (the error names both versions) rather than misread;
//!    - the package version that wrote them (reported in errors);
//!    - a fingerprint of the set-up — the config, the scenario source, the autoreset
//!      mode, the number of envs and the view (agents per env) — so that a state is only
//!      restored into a batch it came from (the thread count is not part of it: results
//!      do not depend on it). It is computed once, when the batch is made
//!      ([`Batch::fingerprint`]);
//!    - the payload's exact length in bytes;
//! 2. the payload, in `postcard`: the waypoint list of each fixed scenario, once; then
//!    every env's slot, in which a route sharing one of those lists (the episode's and the
//!    reference policy's) is written as the list's index ([`Waypoints::with_listed`]);
//!    then the buffers (each agent's running episode return included). Restored, those
//!    routes share the restoring batch's own lists again, as after a reset: a state of N
//!    envs on a route of many waypoints holds one copy of it, not 2N;
//! 3. the checksum: XXH3-64 of every byte before it (header and payload), 8 bytes
//!    little-endian. A state must have exactly the length its header gives: a truncated
//!    state and one with trailing bytes are refused, and so is any change the checksum
//!    sees (every flip of up to 64 bits in a row, and any other but with probability
//!    2⁻⁶⁴).
//!
//! Format history: 1, every route written in full in each slot (and restored unshared);
//! 2, the shared routes once; 3, the payload length and the checksum, the view in the
//! fingerprint, the agents' returns saved (multi-agent batches save states too).
//!
//! # Restoring
//! [`Batch::set_state`] checks, in order, before anything is written into the batch: the
//! magic and the format, the exact length, the checksum, the fingerprint, the decoding
//! of the payload (every byte of it read), the buffer sizes and the shared routes, and
//! last a semantic validation of what a checksum cannot prove (bytes written by another
//! program with a valid checksum): every index in range (obstacle counts, evaluator
//! slots, waypoint and route indices, cable nodes), every count within the config's
//! limits (vessels, obstacles, cable nodes), the finite values the step relies on and the
//! counters consistent ([`Episode::validate`](colav_env::episode::Episode::validate), the
//! policy's and the buffers' checks here). Then the state is swapped in: an error
//! leaves the batch unchanged, and names what is wrong.

use colav_env::geometry::Vec2;
use colav_env::guidance::path::Waypoints;
use serde::{Deserialize, Serialize};

use crate::batch::{Batch, Buffers, View};
use crate::envs::Slot;
use crate::error::{Result, VecEnvError};

/// Version of the saved-state layout; bumped whenever a saved type changes (module doc:
/// the format history).
pub const STATE_FORMAT: u32 = 3;

/// First bytes of every saved state.
const MAGIC: [u8; 14] = *b"colavgym-state";

/// Bytes of the checksum at the end of a state.
const CHECKSUM_BYTES: usize = 8;

/// The first fields of the header of every format: read first, so that a state of
/// another format is named as such whatever follows.
#[derive(Debug, Deserialize)]
struct Prefix {
    magic: [u8; 14],
    format: u32,
    /// Version of the package that wrote the state.
    package: String,
}

/// What precedes the payload.
#[derive(Debug, Serialize, Deserialize)]
struct Header {
    magic: [u8; 14],
    format: u32,
    /// Version of the package that wrote the state.
    package: String,
    /// [`Batch::fingerprint`] of the batch that wrote it.
    fingerprint: u64,
    /// Bytes of the payload that follows the header.
    payload: u64,
}

/// The payload, borrowed from the batch when saving.
#[derive(Serialize)]
struct Saved<'a> {
    /// The fixed scenarios' waypoint lists, which the slots refer to by index.
    routes: Vec<&'a [Vec2]>,
    slots: &'a [Slot],
    buffers: &'a Buffers,
}

/// The payload, decoded.
#[derive(Deserialize)]
struct Loaded {
    routes: Vec<Vec<Vec2>>,
    slots: Vec<Slot>,
    buffers: Buffers,
}

fn invalid(reason: impl Into<String>) -> VecEnvError {
    VecEnvError::State {
        reason: reason.into(),
    }
}

/// The checksum of the bytes before it.
fn checksum(bytes: &[u8]) -> u64 {
    xxhash_rust::xxh3::xxh3_64(bytes)
}

/// `header ++ payload ++ checksum` (module doc).
fn seal(fingerprint: u64, payload: &[u8]) -> Vec<u8> {
    let header = Header {
        magic: MAGIC,
        format: STATE_FORMAT,
        package: env!("CARGO_PKG_VERSION").to_owned(),
        fingerprint,
        payload: payload.len() as u64,
    };
    let mut out = postcard::to_stdvec(&header).expect("the header serialises without failing");
    out.extend_from_slice(payload);
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// The header and the payload of `bytes`, after the checks of the framing: magic,
/// format, exact length, checksum, fingerprint.
fn open(bytes: &[u8], fingerprint: u64) -> Result<&[u8]> {
    let not_a_state = || invalid("these bytes are not a saved colavgym env state");
    let (prefix, _) = postcard::take_from_bytes::<Prefix>(bytes).map_err(|_| not_a_state())?;
    if prefix.magic != MAGIC {
        return Err(not_a_state());
    }
    if prefix.format != STATE_FORMAT {
        return Err(invalid(format!(
            "the state has format {} (written by colavgym {}), this colavgym {} reads \
             format {STATE_FORMAT}",
            prefix.format,
            prefix.package,
            env!("CARGO_PKG_VERSION")
        )));
    }
    let (header, rest) = postcard::take_from_bytes::<Header>(bytes)
        .map_err(|_| invalid("the saved state is damaged (its header is cut short)"))?;
    let head = bytes.len() - rest.len();
    let expected = usize::try_from(header.payload)
        .ok()
        .and_then(|p| p.checked_add(head + CHECKSUM_BYTES));
    if expected != Some(bytes.len()) {
        return Err(invalid(format!(
            "the saved state is damaged: it has {} bytes, its header says {} ({head} of \
             header, {} of payload, {CHECKSUM_BYTES} of checksum): truncated, or with \
             trailing bytes",
            bytes.len(),
            expected.map_or_else(|| "more than fit in memory".to_owned(), |e| e.to_string()),
            header.payload,
        )));
    }
    let (body, sum) = bytes.split_at(bytes.len() - CHECKSUM_BYTES);
    let stored = u64::from_le_bytes(sum.try_into().expect("8 bytes"));
    let computed = checksum(body);
    if stored != computed {
        return Err(invalid(format!(
            "the saved state is damaged: its checksum is {stored:016x}, its bytes give \
             {computed:016x} (changed after it was written)"
        )));
    }
    if header.fingerprint != fingerprint {
        return Err(invalid(
            "the state was saved from an env of another set-up (config, scenarios, \
             autoreset mode, number of envs or agents per env differ)",
        ));
    }
    Ok(&body[head..])
}

impl<V: View> Batch<V> {
    /// A fingerprint of what a saved state depends on: the config, the scenario source,
    /// the autoreset mode, the number of envs and the view (module doc). Computed once,
    /// by `new`.
    pub fn fingerprint(&self) -> u64 {
        self.envs.shared.fingerprint
    }

    /// The state of every env and the batch buffers, as bytes (module doc). Restore with
    /// [`set_state`](Self::set_state) on a batch of the same set-up.
    pub fn state(&self) -> Vec<u8> {
        let lists = self.envs.shared.scenarios.shared_routes();
        let saved = Saved {
            routes: lists.iter().map(|l| &l[..]).collect(),
            slots: &self.envs.slots,
            buffers: &self.buf,
        };
        let payload = Waypoints::with_listed(&lists, || postcard::to_stdvec(&saved))
            .expect("the state types serialise without failing");
        seal(self.fingerprint(), &payload)
    }

    /// Restores a state written by [`state`](Self::state). Errors (the batch unchanged),
    /// each naming what is wrong: bytes that are not a colavgym state, a state of another
    /// format version (an older colavgym's), one saved from a batch of another set-up
    /// (config, scenarios, autoreset mode, number of envs, view), a truncated or damaged
    /// one (length, checksum, decoding) and one whose content is not a state the batch
    /// can be in (module doc: the semantic validation).
    pub fn set_state(&mut self, bytes: &[u8]) -> Result<()> {
        let payload = open(bytes, self.fingerprint())?;
        let mut loaded = self.decode(payload)?;
        self.check(&loaded)?;
        // The global states are written on demand, not saved: keep this batch's buffer.
        loaded.buffers.states = std::mem::take(&mut self.buf.states);
        self.envs.slots = loaded.slots;
        self.buf = loaded.buffers;
        Ok(())
    }

    /// The payload decoded, every byte of it read.
    fn decode(&self, payload: &[u8]) -> Result<Loaded> {
        // The slots' routes are read as this batch's own lists (which the fingerprint
        // says are the saved ones; checked in `check`): shared, as its episodes share them.
        let lists = self.envs.shared.scenarios.shared_routes();
        let (loaded, rest) =
            Waypoints::with_listed(&lists, || postcard::take_from_bytes::<Loaded>(payload))
                .map_err(|e| invalid(format!("the saved state is damaged ({e})")))?;
        if !rest.is_empty() {
            return Err(invalid(format!(
                "the saved state is damaged: {} bytes of its payload are left over after \
                 the state",
                rest.len()
            )));
        }
        Ok(loaded)
    }

    /// The semantic validation of a decoded state (module doc), against this batch's
    /// set-up.
    fn check(&self, loaded: &Loaded) -> Result<()> {
        let damaged = |what: String| invalid(format!("the saved state is damaged: {what}"));
        let n = self.envs.slots.len();
        if loaded.slots.len() != n {
            return Err(damaged(format!(
                "it has {} envs, expected {n}",
                loaded.slots.len()
            )));
        }
        let lists = self.envs.shared.scenarios.shared_routes();
        if !loaded
            .routes
            .iter()
            .map(|r| &r[..])
            .eq(lists.iter().map(|l| &l[..]))
        {
            return Err(damaged(
                "its fixed scenarios' routes differ from this env's".into(),
            ));
        }
        loaded
            .buffers
            .check_against(&self.buf)
            .map_err(|e| damaged(format!("buffers: {e}")))?;
        let shared = &self.envs.shared;
        let sampled = shared.scenarios.is_sampler();
        for (i, slot) in loaded.slots.iter().enumerate() {
            let at = |e: String| damaged(format!("env {i}: {e}"));
            slot.episode.validate(&shared.cfg).map_err(at)?;
            slot.policy
                .validate()
                .map_err(|e| at(format!("reference policy: {e}")))?;
            if slot.kind.is_some() != sampled {
                return Err(at(format!(
                    "its sampled kind is {:?}, expected {} for this env's scenario source",
                    slot.kind,
                    if sampled { "a kind" } else { "none" }
                )));
            }
        }
        Ok(())
    }
}

/// The fuzzing of saved states with `proptest`: bytes of valid states (single- and
/// multi-agent batches, sampled and fixed scenarios with reactive traffic, one vessel and
/// two towing the cable, early and late in their runs) changed at random.
/// - Flipped, truncated or extended bytes: refused, and the batch unchanged.
/// - Flipped bytes of the payload with the checksum made valid again (a state written by
///   another program): refused with the batch unchanged, or restored — and then stepping
///   and the reference policy never panic and the observations stay finite.
///
/// `PROPTEST_CASES` sets the number of cases (default 16 here, for `make test`, from a
/// fixed seed); each case tries `RAW_PER_CASE` or `RESEALED_PER_CASE` corruptions.
/// `make fuzz` runs thousands of freshly drawn cases and prints the refusals (with
/// `--nocapture`): 2000 cases refuse 128 000 raw and about 2 000 resealed corruptions.
#[cfg(test)]
mod tests {
    use std::cell::Cell;
    use std::sync::OnceLock;

    use colav_env::config::{EnvConfig, SweepModel};
    use colav_env::scenario::sampler::SamplerParams;
    use colav_env::scenario::ScenarioSpec;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::{AutoresetMode, BatchEnv, MultiAgentVecEnv, ScenarioSource, VecEnv};

    /// Corruptions per case of the raw bytes (each cheap: refused by the framing).
    const RAW_PER_CASE: usize = 64;
    /// Corruptions per case of resealed states (each restored one is stepped).
    const RESEALED_PER_CASE: usize = 16;

    thread_local! {
        /// Corrupted states refused, and resealed ones restored, by this test's thread
        /// (proptest runs the cases on the test's thread).
        static REFUSED: Cell<usize> = const { Cell::new(0) };
        static RESTORED: Cell<usize> = const { Cell::new(0) };
    }

    fn count(c: &'static std::thread::LocalKey<Cell<usize>>) {
        c.with(|c| c.set(c.get() + 1));
    }

    /// Short, close encounters of every kind, so that evaluators, reactive obstacles and
    /// autoresets are in the saved states.
    fn sampler(num_vessels: usize) -> SamplerParams {
        SamplerParams {
            num_vessels,
            min_start_distance: 60.0,
            tcpa_range: [10.0, 30.0],
            duration: Some(40.0),
            ..SamplerParams::default()
        }
    }

    /// A batch factory (each base state is restored into fresh batches of its set-up).
    type Make = fn() -> Box<dyn BatchEnv>;

    fn single_cable() -> Box<dyn BatchEnv> {
        let cfg = EnvConfig {
            sweep: SweepModel::Cable,
            ..EnvConfig::default()
        };
        let src = ScenarioSource::Sampler(sampler(2));
        Box::new(VecEnv::new(cfg, src, 2, 1, AutoresetMode::NextStep).unwrap())
    }

    fn one_vessel() -> Box<dyn BatchEnv> {
        let cfg = EnvConfig {
            num_vessels: 1,
            ..EnvConfig::default()
        };
        let src = ScenarioSource::Sampler(sampler(1));
        Box::new(VecEnv::new(cfg, src, 2, 1, AutoresetMode::SameStep).unwrap())
    }

    fn traffic() -> Box<dyn BatchEnv> {
        let src = ScenarioSource::Fixed(vec![ScenarioSpec::benchmark_traffic().into()]);
        let cfg = EnvConfig::default();
        Box::new(VecEnv::new(cfg, src, 1, 1, AutoresetMode::Disabled).unwrap())
    }

    fn multi() -> Box<dyn BatchEnv> {
        let cfg = EnvConfig {
            action_level: colav_env::config::ActionLevel::Vessel,
            ..EnvConfig::default()
        };
        let src = ScenarioSource::Sampler(sampler(2));
        Box::new(MultiAgentVecEnv::new(cfg, src, 2, 1, AutoresetMode::NextStep).unwrap())
    }

    const MAKERS: [Make; 4] = [single_cable, one_vessel, traffic, multi];

    /// The state of either batch.
    fn state_of(b: &mut dyn BatchEnv) -> Vec<u8> {
        let any = b.as_any_mut();
        if let Some(v) = any.downcast_ref::<VecEnv>() {
            return v.state();
        }
        any.downcast_ref::<MultiAgentVecEnv>().unwrap().state()
    }

    fn set_state_of(b: &mut dyn BatchEnv, bytes: &[u8]) -> Result<()> {
        let any = b.as_any_mut();
        if let Some(v) = any.downcast_mut::<VecEnv>() {
            return v.set_state(bytes);
        }
        any.downcast_mut::<MultiAgentVecEnv>()
            .unwrap()
            .set_state(bytes)
    }

    /// `steps` reference-policy steps.
    fn run(b: &mut dyn BatchEnv, steps: usize) {
        let mut a = vec![0.0f32; b.num_envs() * b.action_dim()];
        for _ in 0..steps {
            b.reference_actions(&mut a).unwrap();
            b.step(&a).unwrap();
        }
    }

    /// Each factory's states: after 3 and after 45 steps (encounters under way, ended
    /// episodes restarted).
    fn bases() -> &'static [(Make, Vec<u8>)] {
        static BASES: OnceLock<Vec<(Make, Vec<u8>)>> = OnceLock::new();
        BASES.get_or_init(|| {
            let mut out = Vec::new();
            for make in MAKERS {
                let mut b = make();
                b.reset(Some(11), None, None).unwrap();
                run(&mut *b, 3);
                out.push((make, state_of(&mut *b)));
                run(&mut *b, 42);
                out.push((make, state_of(&mut *b)));
            }
            out
        })
    }

    /// The bytes after the header: the payload and the checksum.
    fn payload_start(bytes: &[u8]) -> usize {
        let (_, rest) = postcard::take_from_bytes::<Header>(bytes).unwrap();
        bytes.len() - rest.len()
    }

    /// `bytes` (header and payload) with a valid checksum again.
    fn reseal(bytes: &mut [u8]) {
        let n = bytes.len() - CHECKSUM_BYTES;
        let sum = checksum(&bytes[..n]);
        bytes[n..].copy_from_slice(&sum.to_le_bytes());
    }

    fn cases() -> u32 {
        std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(16)
    }

    /// `make test` draws the same cases every run; `make fuzz` (which sets
    /// `PROPTEST_CASES`) new ones.
    fn fuzz_seed() -> proptest::test_runner::RngSeed {
        use proptest::test_runner::RngSeed;
        if std::env::var("PROPTEST_CASES").is_ok() {
            RngSeed::Random
        } else {
            RngSeed::Fixed(20_261_226)
        }
    }

    /// Runs `case` over `cases()` draws of (base state, seed) with proptest and prints
    /// what it counted (shown by `--nocapture`, as `make fuzz` runs it).
    fn fuzz(
        name: &str,
        per_case: usize,
        case: impl Fn(usize, u64) -> std::result::Result<(), TestCaseError>,
    ) {
        let config = ProptestConfig {
            cases: cases(),
            rng_seed: fuzz_seed(),
            failure_persistence: None,
            ..ProptestConfig::default()
        };
        let mut runner = proptest::test_runner::TestRunner::new(config);
        let result = runner.run(&(0..bases().len(), any::<u64>()), |(base, seed)| {
            case(base, seed)
        });
        if let Err(e) = result {
            panic!("{name}: {e}");
        }
        println!(
            "{name}: {} cases x {per_case} corruptions: {} refused without a panic, {} \
             restored and stepped",
            cases(),
            REFUSED.with(Cell::get),
            RESTORED.with(Cell::get),
        );
    }

    #[test]
    fn flipped_truncated_or_extended_states_are_refused_and_change_nothing() {
        fuzz("state fuzz (raw)", RAW_PER_CASE, |base, seed| {
            let (make, saved) = &bases()[base];
            let mut b = make();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for k in 0..RAW_PER_CASE {
                let mut bytes = saved.clone();
                match k % 4 {
                    0 | 1 => {
                        // 1–8 bytes changed anywhere.
                        for _ in 0..rng.random_range(1..=8) {
                            let i = rng.random_range(0..bytes.len());
                            bytes[i] ^= rng.random_range(1..=255u8);
                        }
                    }
                    2 => bytes.truncate(rng.random_range(0..bytes.len())),
                    _ => {
                        let extra = rng.random_range(1..=16);
                        bytes.extend((0..extra).map(|_| rng.random::<u8>()));
                    }
                }
                let before = state_of(&mut *b);
                let e = set_state_of(&mut *b, &bytes);
                prop_assert!(
                    matches!(e, Err(VecEnvError::State { .. })),
                    "base {base} corruption {k}: {e:?}"
                );
                prop_assert!(
                    state_of(&mut *b) == before,
                    "base {base} corruption {k}: changed the env"
                );
                count(&REFUSED);
            }
            Ok(())
        });
    }

    #[test]
    fn resealed_states_are_refused_or_restored_and_then_step_without_panic() {
        fuzz("state fuzz (resealed)", RESEALED_PER_CASE, |base, seed| {
            let (make, saved) = &bases()[base];
            let mut b = make();
            let start = payload_start(saved);
            let end = saved.len() - CHECKSUM_BYTES;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for k in 0..RESEALED_PER_CASE {
                let mut bytes = saved.clone();
                for _ in 0..rng.random_range(1..=4) {
                    let i = rng.random_range(start..end);
                    bytes[i] = match rng.random_range(0..3) {
                        0 => 0xff,
                        1 => 0,
                        _ => bytes[i] ^ rng.random_range(1..=255u8),
                    };
                }
                reseal(&mut bytes);
                let before = state_of(&mut *b);
                match set_state_of(&mut *b, &bytes) {
                    Err(e) => {
                        prop_assert!(matches!(e, VecEnvError::State { .. }), "{e:?}");
                        prop_assert!(
                            state_of(&mut *b) == before,
                            "base {base} case {k}: a refused state changed the env"
                        );
                        count(&REFUSED);
                    }
                    Ok(()) => {
                        count(&RESTORED);
                        run(&mut *b, 12);
                        let obs = b.observations();
                        prop_assert!(
                            obs.iter().all(|o| o.is_finite()),
                            "base {base} case {k}: a non-finite observation"
                        );
                        // Back to the valid state for the next corruption.
                        set_state_of(&mut *b, saved).unwrap();
                    }
                }
            }
            Ok(())
        });
    }

    /// Every byte of the payload of a traffic state (reactive obstacles, evaluators, the
    /// cable) set in turn to 0xff (the issue's corruption), 0, 3 and its lowest bit
    /// flipped, resealed: no panic, and the semantic validation names each kind of index
    /// and count it guards.
    #[test]
    fn each_payload_byte_changed_is_refused_by_what_it_breaks() {
        let mut reasons = std::collections::BTreeSet::new();
        let (make, saved) = &bases()[5];
        let mut b = make();
        for i in payload_start(saved)..saved.len() - CHECKSUM_BYTES {
            for value in [0xff, 0, 3, saved[i] ^ 1] {
                let mut bytes = saved.clone();
                bytes[i] = value;
                reseal(&mut bytes);
                if let Err(e) = set_state_of(&mut *b, &bytes) {
                    reasons.insert(e.to_string());
                } else {
                    set_state_of(&mut *b, saved).unwrap();
                }
            }
        }
        let all = reasons.iter().cloned().collect::<Vec<_>>().join("\n");
        for what in [
            "obstacles: 255 obstacles, expected at most 8",
            "reactive obstacles counted",
            "evaluator_of[",
            "num_vessels = 3 is out of range",
            "num_vessels = 0 is out of range",
            "time and steps disagree",
            "route: next waypoint",
            "physics steps taken",
            "towing is false, expected true",
            "reference policy: trajectory",
            "damaged (",
        ] {
            assert!(
                all.contains(what),
                "no refusal names {what:?}; the refusals:\n{all}"
            );
        }
    }

    #[test]
    fn the_issue_s_byte_is_refused_by_the_checksum_and_names_it() {
        let (make, saved) = &bases()[1];
        let mut b = make();
        let mut bytes = saved.clone();
        let i = bytes.len() / 2;
        bytes[i] = bytes[i].wrapping_add(1);
        let before = state_of(&mut *b);
        let e = set_state_of(&mut *b, &bytes).unwrap_err().to_string();
        assert!(e.contains("checksum"), "{e}");
        assert!(state_of(&mut *b) == before);
    }
}
