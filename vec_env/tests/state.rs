//! Saved states: a restored env continues bit-identically to the one it was saved from,
//! across autoresets and in every autoreset mode, with the reference policy; bytes that
//! are not a state of this env are refused and leave the env unchanged.

use colav_env::config::EnvConfig;
use colav_env::scenario::ScenarioSpec;
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv, VecEnvError, STATE_FORMAT};

use crate::common::short_sampler;

fn make(source: ScenarioSource, n: usize, threads: usize, mode: AutoresetMode) -> VecEnv {
    VecEnv::new(EnvConfig::default(), source, n, threads, mode).unwrap()
}

fn sampled(n: usize, threads: usize, mode: AutoresetMode) -> VecEnv {
    make(ScenarioSource::Sampler(short_sampler()), n, threads, mode)
}

/// Every output of a step, as bits: observations, rewards, terminated, truncated, final
/// observations, statistics.
type Outputs = (Vec<u32>, Vec<u32>, Vec<bool>, Vec<bool>, Vec<u32>, Vec<u64>);

/// Every output of a step (see [`Outputs`]).
fn outputs(v: &VecEnv) -> Outputs {
    let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    (
        bits(v.observations()),
        bits(v.rewards()),
        v.terminated().to_vec(),
        v.truncated().to_vec(),
        bits(v.final_observations()),
        v.stats().iter().map(|v| v.to_bits()).collect(),
    )
}

/// `steps` agent steps with the reference policy's actions.
fn run(v: &mut VecEnv, steps: usize) -> Vec<Outputs> {
    let mut actions = vec![0.0f32; v.num_envs() * v.action_dim()];
    (0..steps)
        .map(|_| {
            v.reference_actions(&mut actions).unwrap();
            v.step(&actions).unwrap();
            outputs(v)
        })
        .collect()
}

#[test]
fn a_restored_env_continues_bit_identically_in_every_autoreset_mode() {
    for mode in AutoresetMode::ALL {
        let mut a = sampled(6, 2, mode);
        a.reset(Some(7), None, None).unwrap();
        run(&mut a, 120);
        let saved = a.state();
        // Another env of the same set-up (another thread count: not part of the set-up),
        // at another point of its own run, takes the state over.
        let mut b = sampled(6, 1, mode);
        b.reset(Some(99), None, None).unwrap();
        run(&mut b, 3);
        b.set_state(&saved).unwrap();
        assert_eq!(
            outputs(&a),
            outputs(&b),
            "{mode:?}: outputs right after restoring"
        );
        assert_eq!(
            run(&mut a, 150),
            run(&mut b, 150),
            "{mode:?}: continued runs"
        );
        assert_eq!(
            a.state(),
            b.state(),
            "{mode:?}: the states agree after the run"
        );
    }
}

#[test]
fn a_state_restores_fixed_scenarios_with_their_policy() {
    let spec = ScenarioSpec::benchmark_traffic();
    let source = || ScenarioSource::Fixed(vec![spec.clone().into()]);
    let mut a = make(source(), 3, 1, AutoresetMode::NextStep);
    a.reset(Some(1), None, None).unwrap();
    run(&mut a, 40);
    let saved = a.state();
    let mut b = make(source(), 3, 2, AutoresetMode::NextStep);
    b.set_state(&saved).unwrap();
    assert_eq!(run(&mut a, 60), run(&mut b, 60));
}

/// The error of `set_state(bytes)`, and that it left `v` as it was.
fn refused(v: &mut VecEnv, bytes: &[u8]) -> String {
    let before = v.state();
    let e = v.set_state(bytes).unwrap_err();
    assert!(matches!(e, VecEnvError::State { .. }), "{e:?}");
    assert_eq!(v.state(), before, "a refused state changed the env");
    e.to_string()
}

#[test]
fn foreign_damaged_and_mismatched_states_are_refused_and_change_nothing() {
    let mut a = sampled(4, 1, AutoresetMode::NextStep);
    a.reset(Some(3), None, None).unwrap();
    run(&mut a, 10);
    let saved = a.state();
    let mut v = sampled(4, 1, AutoresetMode::NextStep);
    v.reset(Some(5), None, None).unwrap();

    let e = refused(&mut v, b"");
    assert!(e.contains("not a saved colavgym env state"), "{e}");
    let e = refused(&mut v, b"pickle me, please: definitely not a state");
    assert!(e.contains("not a saved colavgym env state"), "{e}");
    // Every truncation of a valid state is refused (none panics or half-restores).
    for cut in [1, 14, 16, 20, saved.len() / 2, saved.len() - 1] {
        let e = refused(&mut v, &saved[..cut]);
        assert!(
            e.contains("damaged") || e.contains("not a saved"),
            "cut {cut}: {e}"
        );
    }
    // Another format version: the older ones (1: routes written per env; 2: no checksum),
    // and one to come.
    assert_eq!(saved[14], STATE_FORMAT as u8); // the format: after the 14 magic bytes, a varint
    for format in [1u8, 2, 4] {
        let mut other = saved.clone();
        other[14] = format;
        let e = refused(&mut v, &other);
        let names = format!("the state has format {format} (written by colavgym ");
        assert!(e.contains(&names), "{e}");
        assert!(e.contains(&format!("reads format {STATE_FORMAT}")), "{e}");
    }

    // Other set-ups: number of envs, autoreset mode, config, scenario source.
    let mut five = sampled(5, 1, AutoresetMode::NextStep);
    assert!(refused(&mut five, &saved).contains("another set-up"));
    let mut same_step = sampled(4, 1, AutoresetMode::SameStep);
    assert!(refused(&mut same_step, &saved).contains("another set-up"));
    let cfg = EnvConfig {
        dt: 0.05,
        ..EnvConfig::default()
    };
    let source = ScenarioSource::Sampler(short_sampler());
    let mut other_cfg = VecEnv::new(cfg, source, 4, 1, AutoresetMode::NextStep).unwrap();
    assert!(refused(&mut other_cfg, &saved).contains("another set-up"));
    let mut other_source = sampled(4, 1, AutoresetMode::NextStep);
    let mut fixed = make(
        ScenarioSource::Fixed(vec![ScenarioSpec::benchmark_traffic().into()]),
        4,
        1,
        AutoresetMode::NextStep,
    );
    assert!(refused(&mut fixed, &saved).contains("another set-up"));
    // ... and the matching one takes it.
    other_source.set_state(&saved).unwrap();
    assert_eq!(other_source.state(), saved);
}
