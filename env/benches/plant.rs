#![allow(missing_docs)]
//! Cost of one physics step of one vessel with its autopilot and water jets (issue target:
//! ≤ 150 ns per vessel-step). Run with `cargo bench -p colav-env`.

use colav_env::model::vessel::VesselState;
use colav_env::plant::{Usv, UsvCommand, UsvParams};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn vessel_step(c: &mut Criterion) {
    let p = UsvParams::default();
    let start = VesselState {
        u: 5.0,
        ..Default::default()
    };
    let mut usv = Usv::trimmed(&p, start);
    let mut k = 0u64;
    c.bench_function("vessel_step_autopilot", |b| {
        b.iter(|| {
            // A slowly alternating heading command keeps the autopilot and nozzle busy.
            k = k.wrapping_add(1);
            let heading = if (k / 600) % 2 == 0 { 0.8 } else { -0.8 };
            let cmd = UsvCommand::Autopilot {
                surge: 5.0,
                heading,
            };
            usv.step(black_box(&p), black_box(&cmd), 0.1);
            black_box(&usv);
        })
    });
}

criterion_group!(benches, vessel_step, agent_step);
criterion_main!(benches);

/// One agent step (10 physics steps) of a two-vessel formation with 4 moving obstacles,
/// observation included (issue target: ≤ 8 µs).
fn agent_step(c: &mut Criterion) {
    use colav_env::config::EnvConfig;
    use colav_env::episode::{observation_dim, Episode};
    use colav_env::scenario::ScenarioSpec;
    let cfg = EnvConfig::default();
    let spec = ScenarioSpec::benchmark_traffic();
    let mut ep = Episode::new(&cfg, &spec, colav_env::episode_rng(0, 0, 0)).unwrap();
    let mut obs = vec![0f32; observation_dim(&cfg)];
    let mut k = 0u32;
    c.bench_function("agent_step_formation_4_obstacles", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            if ep.is_done() || k % 2000 == 0 {
                // Keep every timed step a live one (a finished episode returns at once).
                ep.reset(&cfg, &spec, colav_env::episode_rng(0, 0, k as u64))
                    .unwrap();
            }
            let a = [((k / 30) % 3) as f32 * 0.3 - 0.3, 0.0];
            ep.step(&cfg, black_box(&a));
            ep.observe(&cfg, &mut obs);
            black_box(&obs);
        })
    });
}
