//! A fixed batch workload for instruction counts (callgrind), which a shared host cannot
//! disturb: `cargo build --profile profiling -p colav-vec-env --example profile_batch`, then
//! `valgrind --tool=callgrind target/profiling/examples/profile_batch [ENVS] [STEPS]
//! [cable|segment|none] [reference]`. The default config and sampler (every kind, 1–4
//! obstacles), next-step autoreset, zero actions (or the reference policy's with
//! `reference`); prints a checksum of the rewards so that two builds can be compared for
//! identical results too.

use colav_env::config::EnvConfig;
use colav_env::scenario::sampler::SamplerParams;
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv};

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let envs: usize = arg(1).and_then(|s| s.parse().ok()).unwrap_or(256);
    let steps: usize = arg(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let mut cfg = EnvConfig::default();
    if let Some(m) = arg(3) {
        cfg.sweep = m.parse().expect("cable, segment or none");
    }
    let reference = arg(4).as_deref() == Some("reference");
    let source = ScenarioSource::Sampler(SamplerParams::default());
    let mut v = VecEnv::new(cfg, source, envs, 1, AutoresetMode::NextStep).expect("valid setup");
    v.reset(Some(0), None, None).expect("no seed list");
    let mut actions = vec![0f32; v.num_envs() * v.action_dim()];
    let mut checksum = 0.0f64;
    let mut ends = 0usize;
    for _ in 0..steps {
        if reference {
            v.reference_actions(&mut actions)
                .expect("buffer of the right length");
        }
        v.step(&actions)
            .expect("finite actions of the right length");
        checksum += v.rewards().iter().map(|&r| f64::from(r)).sum::<f64>();
        ends += v
            .terminated()
            .iter()
            .chain(v.truncated())
            .filter(|&&d| d)
            .count();
    }
    println!("{envs} envs × {steps} steps: reward checksum {checksum:.17e}, {ends} episode ends");
}
