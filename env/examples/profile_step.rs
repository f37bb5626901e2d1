//! A fixed workload for profilers (perf, callgrind): agent steps of a two-vessel formation
//! with 4 moving obstacles. `cargo build --profile profiling -p colav-env --example
//! profile_step` then `perf record -g target/profiling/examples/profile_step [STEPS]
//! [cable|segment|none]` (the sweep model; default the config's, the cable).

use colav_env::config::EnvConfig;
use colav_env::episode::{observation_dim, Episode};
use colav_env::scenario::{Scenario, ScenarioSpec};

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let mut cfg = EnvConfig::default();
    if let Some(m) = std::env::args().nth(2) {
        cfg.sweep = m.parse().expect("cable, segment or none");
    }
    let spec = ScenarioSpec::benchmark_traffic();
    let scenario = Scenario::new(&spec, &cfg).unwrap();
    let mut ep = Episode::new(&cfg, &scenario, colav_env::episode_rng(0, 0, 0));
    let mut obs = vec![0f32; observation_dim(&cfg)];
    let t0 = std::time::Instant::now();
    for k in 0..steps {
        if ep.is_done() || k % 2000 == 0 {
            ep.reset(&cfg, &scenario, colav_env::episode_rng(0, 0, k as u64));
        }
        let a = [((k / 30) % 3) as f32 * 0.3 - 0.3, 0.0];
        ep.step(&cfg, &a);
        ep.observe(&cfg, &mut obs);
    }
    let dt = t0.elapsed().as_secs_f64();
    eprintln!("{:.3} µs per agent step", dt / steps as f64 * 1e6);
}
