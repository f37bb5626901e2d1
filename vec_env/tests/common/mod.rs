//! Helpers shared by the test files of colav-vec-env (each uses a part of them).
#![allow(dead_code)]

use colav_env::scenario::sampler::SamplerParams;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Short encounters: every kind (traffic too), CPA after 20–60 s, a 400 m path and 90 s
/// episodes, so 200–300 agent steps see several autoresets per env and episodes end by
/// collision, by reaching the goal and by running out of time.
pub fn short_sampler() -> SamplerParams {
    let p = SamplerParams {
        tcpa_range: [20.0, 60.0],
        min_start_distance: 100.0,
        path_length: 400.0,
        duration: Some(90.0),
        ..SamplerParams::default()
    };
    p.validate().unwrap();
    p
}

/// Uniform in [−1.2, 1.2]: some components outside [−1, 1], which the episode clips.
pub fn random_actions(rng: &mut ChaCha8Rng, out: &mut [f32]) {
    for a in out {
        *a = rng.random_range(-1.2f32..1.2);
    }
}
