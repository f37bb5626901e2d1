#![allow(missing_docs)]
//! Cost of one physics step of one vessel with its autopilot and water jets (issue target:
//! ≤ 150 ns per vessel-step), of one agent step with 4 obstacles (≤ 8 µs), and of one
//! agent step among 4 reactive target ships against the same 4 at constant velocity
//! (issue 14 target: at most 25 % slower). Run with `cargo bench -p colav-env --bench plant`.

use colav_env::plant::vessel::VesselState;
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

criterion_group!(benches, vessel_step, agent_step, reactive_traffic);
criterion_main!(benches);

/// One agent step (10 physics steps) of a two-vessel formation with 4 moving obstacles,
/// observation included (issue target: ≤ 8 µs).
fn agent_step(c: &mut Criterion) {
    use colav_env::config::EnvConfig;
    use colav_env::episode::{observation_dim, Episode};
    use colav_env::scenario::{Scenario, ScenarioSpec};
    let cfg = EnvConfig::default();
    let spec = ScenarioSpec::benchmark_traffic();
    let scenario = Scenario::new(&spec, &cfg).unwrap();
    let mut ep = Episode::new(&cfg, &scenario, colav_env::episode_rng(0, 0, 0));
    let mut obs = vec![0f32; observation_dim(&cfg)];
    let mut k = 0u32;
    c.bench_function("agent_step_formation_4_obstacles", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            if ep.is_done() || k % 2000 == 0 {
                // Keep every timed step a live one (a finished episode returns at once).
                ep.reset(&cfg, &scenario, colav_env::episode_rng(0, 0, k as u64));
            }
            let a = [((k / 30) % 3) as f32 * 0.3 - 0.3, 0.0];
            ep.step(&cfg, black_box(&a));
            ep.observe(&cfg, &mut obs);
            black_box(&obs);
        })
    });
}

/// Four obstacles around a formation going north at 5 m/s, all of `behaviour`: a head-on
/// vessel, one crossing from port and one from starboard, one being overtaken. Each
/// passes the formation clear at constant velocity (no collision ends an episode early)
/// but inside a reactive target's safety range, so the watch officers look, classify and
/// plan (give way, stand on) rather than only scan an empty sea.
fn four_encounters(
    behaviour: colav_env::traffic::obstacle::Behaviour,
) -> colav_env::scenario::ScenarioSpec {
    use colav_env::scenario::{ObstacleSpec, ScenarioSpec};
    let mut spec = ScenarioSpec {
        name: "four_encounters".into(),
        duration: 1e6,
        ..ScenarioSpec::default()
    };
    spec.path.waypoints = vec![[0.0, 0.0], [1e5, 0.0]];
    for (position, course_deg, speed) in [
        ([1200.0, 120.0], 180.0, 4.0),
        ([900.0, -600.0], 90.0, 4.0),
        ([900.0, 700.0], 270.0, 3.5),
        ([250.0, 60.0], 0.0, 2.5),
    ] {
        spec.obstacles.push(ObstacleSpec {
            position,
            course_deg,
            speed,
            radius: 5.0,
            behaviour,
            ..ObstacleSpec::default()
        });
    }
    spec
}

/// One agent step (10 physics steps, observation included) among [`four_encounters`]:
/// reactive targets (`colregs`) against constant-velocity ones, the episode restarted
/// every 200 agent steps in both so that the timed steps cover the approach, the
/// manoeuvres and the passing.
fn reactive_traffic(c: &mut Criterion) {
    use colav_env::config::EnvConfig;
    use colav_env::episode::{observation_dim, Episode};
    use colav_env::scenario::Scenario;
    use colav_env::traffic::obstacle::Behaviour;
    let cfg = EnvConfig::default();
    let mut group = c.benchmark_group("agent_step_formation_4_targets");
    for (name, behaviour) in [
        ("constant_velocity", Behaviour::ConstantVelocity),
        ("colregs", Behaviour::Colregs),
    ] {
        let spec = four_encounters(behaviour);
        let scenario = Scenario::new(&spec, &cfg).unwrap();
        let mut ep = Episode::new(&cfg, &scenario, colav_env::episode_rng(0, 0, 0));
        let mut obs = vec![0f32; observation_dim(&cfg)];
        let mut k = 0u32;
        group.bench_function(name, |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                if ep.is_done() || k % 200 == 0 {
                    ep.reset(&cfg, &scenario, colav_env::episode_rng(0, 0, 0));
                }
                ep.step(&cfg, black_box(&[0.0, 0.0]));
                ep.observe(&cfg, &mut obs);
                black_box(&obs);
            })
        });
    }
    group.finish();
}
