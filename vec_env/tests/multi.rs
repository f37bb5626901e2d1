//! Contract of the batched multi-agent env (issue 15), the vector env's contract for N
//! formations × 2 agents: bit-identical for any thread count and batch split; formation i
//! equals a single episode driven by `Episode::step_agents` with the same seed (the align
//! property, across autoresets); the episodes and statistics equal the single-agent
//! vector env's under the same joint actions; a bad batch names the formation, the agent
//! and the component and steps nothing. Floats are compared by their bits.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::agents::agent_observation_dim;
use colav_env::episode::Episode;
use colav_env::episode_rng;
use colav_env::scenario::Scenario;
use colav_vec_env::{
    AutoresetMode, BatchEnv, MultiAgentVecEnv, ScenarioSource, VecEnv, VecEnvError,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::common::{random_actions, short_sampler};

fn cfg(level: ActionLevel) -> EnvConfig {
    EnvConfig {
        action_level: level,
        ..EnvConfig::default()
    }
}

fn make(n: usize, threads: usize, mode: AutoresetMode, level: ActionLevel) -> MultiAgentVecEnv {
    MultiAgentVecEnv::new(
        cfg(level),
        ScenarioSource::Sampler(short_sampler()),
        n,
        threads,
        mode,
    )
    .unwrap()
}

/// Every output buffer of formation rows `rows`, as bits.
fn snapshot(v: &MultiAgentVecEnv, rows: std::ops::Range<usize>) -> Vec<Vec<u64>> {
    let d = 2 * v.agent_observation_dim();
    let f32s = |x: &[f32], w: usize| {
        x[rows.start * w..rows.end * w]
            .iter()
            .map(|v| v.to_bits() as u64)
            .collect()
    };
    let bools = |x: &[bool], w: usize| {
        x[rows.start * w..rows.end * w]
            .iter()
            .map(|&b| b as u64)
            .collect()
    };
    let f64s = |x: &[f64], w: usize| {
        x[rows.start * w..rows.end * w]
            .iter()
            .map(|v| v.to_bits())
            .collect()
    };
    vec![
        f32s(v.observations(), d),
        f32s(v.rewards(), 2),
        bools(v.terminated(), 2),
        bools(v.truncated(), 2),
        bools(v.has_final(), 1),
        f32s(v.final_observations(), d),
        f64s(v.stats(), colav_vec_env::STATS_LEN),
        f64s(v.final_returns(), 2),
    ]
}

#[test]
fn bit_identical_for_any_thread_count_and_batch_split() {
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let n = 40;
        let mut one = make(n, 1, mode, ActionLevel::Vessel);
        let mut two = make(n, 2, mode, ActionLevel::Vessel);
        let mut left = make(24, 2, mode, ActionLevel::Vessel);
        let mut right = make(16, 1, mode, ActionLevel::Vessel);
        one.reset(Some(11), None, None).unwrap();
        two.reset(Some(11), None, None).unwrap();
        left.reset(Some(11), None, None).unwrap();
        right.reset(Some(11 + 24), None, None).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut actions = vec![0f32; n * 4];
        let mut ended = 0;
        for _ in 0..200 {
            random_actions(&mut rng, &mut actions);
            one.step(&actions).unwrap();
            two.step(&actions).unwrap();
            left.step(&actions[..24 * 4]).unwrap();
            right.step(&actions[24 * 4..]).unwrap();
            assert_eq!(snapshot(&one, 0..n), snapshot(&two, 0..n), "{mode:?}");
            assert_eq!(snapshot(&one, 0..24), snapshot(&left, 0..24), "{mode:?}");
            assert_eq!(snapshot(&one, 24..n), snapshot(&right, 0..16), "{mode:?}");
            ended += one.has_final().iter().filter(|&&f| f).count();
        }
        assert!(
            ended > n,
            "only {ended} episodes ended: no autoreset exercised"
        );
    }
}

#[test]
fn each_formation_is_a_single_episode_driven_by_step_agents() {
    let (n, seed) = (12usize, 100u64);
    let cfg = cfg(ActionLevel::Vessel);
    let sampler = short_sampler();
    let mut batch = make(n, 2, AutoresetMode::NextStep, ActionLevel::Vessel);
    batch.reset(Some(seed), None, None).unwrap();
    // The single episodes: formation i's k-th episode from episode_rng(seed + i, 0, k).
    let start = |i: usize, k: u64| {
        let mut rng = episode_rng(seed + i as u64, 0, k);
        let mut scenario = Scenario::default();
        sampler.sample_into(&cfg, &mut rng, &mut scenario).unwrap();
        Episode::new(&cfg, &scenario, rng)
    };
    let mut singles: Vec<(Episode, u64, bool)> = (0..n).map(|i| (start(i, 0), 0, false)).collect();
    let d = agent_observation_dim(&cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut actions = vec![0f32; n * 4];
    let mut obs = vec![0f32; 2 * d];
    let mut resets = 0;
    for _ in 0..250 {
        random_actions(&mut rng, &mut actions);
        batch.step(&actions).unwrap();
        for (i, (ep, k, pending)) in singles.iter_mut().enumerate() {
            let (mut reward, mut flags) = ([0.0f32; 2], [false; 2]);
            if *pending {
                *k += 1;
                *ep = start(i, *k);
                *pending = false;
                resets += 1;
            } else {
                let mut per = [0.0; 2];
                let out = ep.step_agents(&cfg, &actions[i * 4..(i + 1) * 4], &mut per);
                reward = per.map(|r| r as f32);
                flags = [out.terminated, out.truncated];
                *pending = ep.is_done();
            }
            ep.observe_agents(&cfg, &mut obs);
            assert_eq!(
                &batch.observations()[i * 2 * d..(i + 1) * 2 * d],
                &obs[..],
                "formation {i}"
            );
            assert_eq!(
                batch.rewards()[2 * i..2 * i + 2]
                    .iter()
                    .map(|r| r.to_bits())
                    .collect::<Vec<_>>(),
                reward.iter().map(|r| r.to_bits()).collect::<Vec<_>>(),
                "formation {i}"
            );
            assert_eq!(batch.terminated()[2 * i..2 * i + 2], [flags[0]; 2]);
            assert_eq!(batch.truncated()[2 * i..2 * i + 2], [flags[1]; 2]);
        }
    }
    assert!(resets > 0, "no formation was reset");
}

#[test]
fn the_episodes_are_the_single_agent_envs_under_the_same_joint_actions() {
    let n = 20;
    for level in [ActionLevel::Vessel, ActionLevel::Actuator] {
        let mut multi = make(n, 2, AutoresetMode::SameStep, level);
        let mut single = VecEnv::new(
            cfg(level),
            ScenarioSource::Sampler(short_sampler()),
            n,
            1,
            AutoresetMode::SameStep,
        )
        .unwrap();
        multi.reset(Some(3), None, None).unwrap();
        single.reset(Some(3), None, None).unwrap();
        let mut reference = vec![0f32; n * 4];
        let mut other = vec![0f32; n * 4];
        for t in 0..150 {
            // The reference policy's actions, the same in both (checked), half the steps.
            multi.reference_actions(&mut reference).unwrap();
            single.reference_actions(&mut other).unwrap();
            assert_eq!(reference, other);
            if t % 2 == 1 {
                reference.iter_mut().for_each(|a| *a = -*a);
            }
            multi.step(&reference).unwrap();
            single.step(&reference).unwrap();
            assert_eq!(multi.has_final(), single.has_final());
            for i in (0..n).filter(|&i| single.has_final()[i]) {
                let s = colav_vec_env::STATS_LEN;
                assert_eq!(
                    multi.stats()[i * s..(i + 1) * s]
                        .iter()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>(),
                    single.stats()[i * s..(i + 1) * s]
                        .iter()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>(),
                    "{level:?} formation {i}"
                );
            }
            let states = multi.states().to_vec();
            assert_eq!(states, single.observations(), "{level:?} step {t}");
        }
    }
}

#[test]
fn a_bad_batch_names_the_formation_agent_and_component_and_steps_nothing() {
    let mut v = make(5, 1, AutoresetMode::NextStep, ActionLevel::Vessel);
    v.reset(Some(0), None, None).unwrap();
    let before = snapshot(&v, 0..5);
    let mut actions = vec![0f32; 20];
    actions[3 * 4 + 3] = f32::NAN;
    let e = v.step(&actions).unwrap_err();
    assert!(matches!(
        e,
        VecEnvError::AgentActionNotFinite {
            env: 3,
            agent: "frigg",
            component: 1,
            ..
        }
    ));
    assert!(
        e.to_string()
            .contains("formation 3 agent \"frigg\" component 1"),
        "{e}"
    );
    let e = v.step(&actions[..19]).unwrap_err();
    assert!(
        matches!(
            e,
            VecEnvError::ActionLength {
                got: 19,
                expected: 20,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(snapshot(&v, 0..5), before);
    assert!(v.episode(0).metrics().agent_steps == 0);
}

#[test]
fn the_guidance_level_is_refused() {
    let e = MultiAgentVecEnv::new(
        cfg(ActionLevel::Guidance),
        ScenarioSource::Sampler(short_sampler()),
        2,
        1,
        AutoresetMode::NextStep,
    )
    .err()
    .unwrap();
    assert!(e.to_string().starts_with("action_level"), "{e}");
}

#[test]
fn either_batch_behind_batch_env_is_the_batch_itself() {
    // The trait object drives the same batch: its results are the batch's own, and it
    // gives the concrete batch back (and not the other one).
    let mut multi = make(3, 1, AutoresetMode::NextStep, ActionLevel::Vessel);
    let mut single = VecEnv::new(
        cfg(ActionLevel::Vessel),
        ScenarioSource::Sampler(short_sampler()),
        3,
        1,
        AutoresetMode::NextStep,
    )
    .unwrap();
    for (b, agents) in [
        (&mut multi as &mut dyn BatchEnv, 2),
        (&mut single as &mut dyn BatchEnv, 1),
    ] {
        b.reset(Some(4), None, None).unwrap();
        let mut actions = vec![0f32; b.num_envs() * b.action_dim()];
        for _ in 0..30 {
            b.reference_actions(&mut actions).unwrap();
            b.step(&actions).unwrap();
        }
        assert_eq!(b.rewards().len(), 3 * agents);
        assert_eq!(b.seed(2), 6);
        assert_eq!(
            b.as_any_mut().is::<MultiAgentVecEnv>(),
            agents == 2,
            "{agents} agents"
        );
        assert_eq!(b.as_any_mut().is::<VecEnv>(), agents == 1);
    }
    // The same joint actions, the same episodes (the multi-agent contract), through either.
    assert_eq!(multi.episode(1).time(), single.episode(1).time());
    assert_eq!(multi.stats(), single.stats());
}
