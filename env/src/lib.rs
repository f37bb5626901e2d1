//! colav-env: one colavgym episode.
//!
//! Everything one episode of two (or one) FFI water-jet USVs, Odin and Frigg, needs,
//! its modules in the order data flows through one step:
//! - `math`, `error`, `geometry`, `limits`, `vocabulary`: the deterministic transcendental
//!   functions, the error type, the shared 2-D geometry (angle wrapping, CPA, frames), the
//!   fixed sizes, and the names and codes of the enums that cross an interface;
//! - `plant`: the 3-DOF Fossen hull with the Appendix A coefficients, the water jets, the
//!   reference models and the autopilot of chapter 4, one USV as a whole and its physics
//!   step (chapters 3–4);
//! - `guidance`: the reference paths, LOS and the NSB formation guidance of chapter 6;
//! - `evaluation`: the independent COLREGs referee that scores an episode;
//! - `traffic`: the moving circular obstacles (3.20) and the reactive target ships;
//! - `config` and `scenario`: the episode configuration and its validation, scenario files
//!   and the seeded encounter sampler;
//! - `episode`: the [`episode::Episode`] itself (actions, observation, reward,
//!   termination, metrics).
//!
//! No module uses a sibling that uses it back (`tools/module_cycles.py`; the layering is
//! drawn in `docs/design/architecture.md`).
//!
//! Conventions, used everywhere in the workspace:
//! - NED frame: `x` north \[m\], `y` east \[m\], angles from north, clockwise positive \[rad\].
//! - Every angle difference is wrapped to (−π, π] with [`geometry::wrap_angle`] before use
//!   (erratum E7).
//! - Equation numbers `(3.10)` etc. refer to the thesis this project implements (an NTNU
//!   master's thesis on COLREGs-compliant collision avoidance for FFI's Odin and Frigg).
//!   "design spec §7.1" etc. cite the sections of `docs/design/spec.md`, the design equation
//!   by equation; "erratum E3" etc. the project's corrections of the thesis, each in
//!   `docs/design/errata.md` and explained again where it is applied.

pub mod config;
pub mod episode;
pub mod error;
pub mod evaluation;
pub mod geometry;
pub mod guidance;
pub mod limits;
pub mod math;
pub mod plant;
pub mod scenario;
pub mod traffic;
pub mod vocabulary;

pub use error::{ConfigError, Result};

/// The random generator every episode owns: portable and seedable, so a seed gives the
/// same stream on every machine and for any thread count.
pub type EpisodeRng = rand_chacha::ChaCha8Rng;

/// The RNG of episode number `episode` of environment `env_index` in a run seeded with
/// `seed` (design spec §7.6). The three numbers are mixed by SplitMix64 into a 256-bit ChaCha key,
/// so neighbouring seeds, envs and episodes give unrelated streams.
pub fn episode_rng(seed: u64, env_index: u64, episode: u64) -> EpisodeRng {
    use rand::SeedableRng;
    let mut state = seed ^ 0x6a09_e667_f3bc_c908;
    let mut next = |x: u64| {
        state = state.wrapping_add(x).wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let words = [next(env_index), next(episode), next(0), next(1)];
    let mut key = [0u8; 32];
    for (chunk, w) in key.chunks_exact_mut(8).zip(words) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
    EpisodeRng::from_seed(key)
}
