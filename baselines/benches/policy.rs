#![allow(missing_docs)]
//! Cost of one policy decision with 4 obstacles in view (issue target: ≤ 2 µs).
//! Run with `cargo bench -p colav-baselines`.

use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::scenario::{ObstacleSpec, Scenario, ScenarioSpec};
use colav_env::traffic::obstacle::Behaviour;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn decision(c: &mut Criterion) {
    let cfg = EnvConfig::default();
    let mut spec = ScenarioSpec {
        duration: 1e5,
        ..ScenarioSpec::default()
    };
    // Four obstacles within d_ca: one ahead on the path, three around it.
    for (k, (n, e, course)) in [
        (250.0, 0.0, 180.0),
        (200.0, 150.0, -90.0),
        (280.0, -120.0, 90.0),
        (150.0, 250.0, 0.0),
    ]
    .into_iter()
    .enumerate()
    {
        spec.obstacles.push(ObstacleSpec {
            position: [n, e],
            course_deg: course,
            speed: if k == 3 { 0.0 } else { 3.0 },
            radius: 5.0,
            behaviour: if k == 3 {
                Behaviour::Static
            } else {
                Behaviour::ConstantVelocity
            },
            ..Default::default()
        });
    }
    let ep = Episode::new(
        &cfg,
        &Scenario::new(&spec, &cfg).unwrap(),
        colav_env::episode_rng(0, 0, 0),
    );
    let mut policy = CaaNsbPolicy::new(&cfg, &ep);
    let mut out = [0f32; 2];
    c.bench_function("policy_decision_4_obstacles", |b| {
        b.iter(|| {
            policy.act(&cfg, black_box(&ep), &mut out);
            black_box(&out);
        })
    });
}

criterion_group!(benches, decision);
criterion_main!(benches);
