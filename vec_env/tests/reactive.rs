//! Reactive traffic in the vector env: the same seed gives the same traffic, bit for bit,
//! on one thread and on two.

use colav_env::config::EnvConfig;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::traffic::obstacle::Behaviour;
use colav_vec_env::{stats, AutoresetMode, ScenarioSource, VecEnv};

/// Traffic encounters (2–4 obstacles), every moving obstacle reactive, some late or rogue.
fn reactive_traffic() -> SamplerParams {
    SamplerParams {
        kinds: vec![
            "traffic".parse().unwrap(),
            "crossing_stand_on".parse().unwrap(),
        ],
        reactive_probability: 1.0,
        late_probability: 0.25,
        rogue_probability: 0.25,
        ..SamplerParams::default()
    }
}

/// Observations, rewards and every ended episode's statistics row of 32 envs stepped
/// 800 agent steps with the reference actions on `threads` threads.
fn run(threads: usize) -> (Vec<f32>, Vec<f32>, Vec<f64>, usize) {
    let n = 32;
    let mut v = VecEnv::new(
        EnvConfig::default(),
        ScenarioSource::Sampler(reactive_traffic()),
        n,
        threads,
        AutoresetMode::NextStep,
    )
    .unwrap();
    v.reset(Some(11), None, None).unwrap();
    let reactive = (0..n)
        .flat_map(|i| v.episode(i).obstacles().to_vec())
        .filter(|o| o.behaviour == Behaviour::Colregs)
        .count();
    let mut actions = vec![0.0f32; n * v.action_dim()];
    let (mut obs, mut rewards, mut rows) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..800 {
        v.reference_actions(&mut actions).unwrap();
        v.step(&actions).unwrap();
        obs.extend_from_slice(v.observations());
        rewards.extend_from_slice(v.rewards());
        for (i, &ended) in v.has_final().iter().enumerate() {
            if ended {
                rows.extend_from_slice(
                    &v.stats()[i * stats::STATS_LEN..(i + 1) * stats::STATS_LEN],
                );
            }
        }
    }
    (obs, rewards, rows, reactive)
}

#[test]
fn reactive_traffic_is_bit_identical_for_any_thread_count() {
    let one = run(1);
    let two = run(2);
    assert!(one.3 >= 32, "{} reactive obstacles", one.3);
    assert!(!one.2.is_empty(), "no episode ended");
    let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one.0), bits(&two.0));
    assert_eq!(bits(&one.1), bits(&two.1));
    let bits64 = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits64(&one.2), bits64(&two.2));
    // The reactive columns count the targets.
    let col = stats::index("reactive_obstacles").unwrap();
    assert!(one.2.chunks(stats::STATS_LEN).any(|r| r[col] >= 1.0));
}
