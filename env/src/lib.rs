//! colav-env: one colavgym episode.
//!
//! Everything one episode of two (or one) FFI water-jet USVs, Odin and Frigg, needs:
//! - `model`: the 3-DOF Fossen hull with the Appendix A coefficients of the thesis, the
//!   water jets and the moving circular obstacles (chapter 3);
//! - `control`: the autopilot chain of chapter 4 (reference models, heading, surge and
//!   yaw-rate controllers, thrust and nozzle allocation); `plant`: one USV as a whole —
//!   hull, jets and autopilot — and its physics step;
//! - `guidance`: the reference paths, LOS and the NSB formation guidance of chapter 6;
//! - `scenario`: scenario files and the seeded encounter sampler; `config` the episode
//!   configuration and its validation;
//! - `episode`: the [`episode::Episode`] itself (actions, observation, reward,
//!   termination), and `evaluation` the independent COLREGs referee that scores it;
//! - `geometry` and `math`: the shared 2-D geometry and the deterministic transcendental
//!   functions.
//!
//! Conventions, used everywhere in the workspace:
//! - NED frame: `x` north \[m\], `y` east \[m\], angles from north, clockwise positive \[rad\].
//! - Every angle difference is wrapped to (−π, π] with [`geometry::wrap_angle`] before use
//!   (erratum E7).
//! - Equation numbers `(3.10)` etc. refer to the thesis this project implements (an NTNU
//!   master's thesis on COLREGs-compliant collision avoidance for FFI's Odin and Frigg);
//!   `E3` etc. name the project's corrections of it, each explained where it is applied.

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
/// `seed` (SPEC 7.6). The three numbers are mixed by SplitMix64 into a 256-bit ChaCha key,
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
