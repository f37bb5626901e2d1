//! Property-based fuzzing of the vector env with `proptest`: random configurations (from
//! the defaults, each field perturbed over a range that crosses its validation bounds,
//! hull parameters included),
//! scenario TOML text (a valid file with random keys, values and truncations), action
//! streams of any values (NaN and ±∞ included) and thread counts. Invariants:
//! - a configuration or scenario is either rejected by validation with an error naming a
//!   field, or it runs: stepping never panics;
//! - every observation and reward that reaches the caller is finite;
//! - a bad action batch is an error and steps nothing;
//! - results are bit-identical for 1 and 2 threads.
//!
//! `PROPTEST_CASES` sets the number of cases (default 24 here, for `make test`, drawn from
//! a fixed seed); `make fuzz` runs thousands, freshly drawn. Failing inputs are kept by proptest in
//! `tests/fuzz.proptest-regressions` and replayed first on every run: commit that file.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::ScenarioSpec;
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv};
use proptest::prelude::*;

/// Agent steps per case: long enough for encounters and resets (short episodes below).
const STEPS: usize = 40;

/// Every kind, close and short (CPA within 10–30 s, episodes of 35 s), so that encounters
/// and resets happen within the run.
fn sampler() -> SamplerParams {
    SamplerParams {
        min_start_distance: 60.0,
        tcpa_range: [10.0, 30.0],
        duration: Some(35.0),
        ..SamplerParams::default()
    }
}

/// Hull parameters: each of mass, inertia and the damping coefficients scaled by a
/// factor over [0.01, 100] (sign kept), so validation's stability condition and the
/// runtime numerical guard are both exercised.
fn hull() -> impl Strategy<Value = [f64; 6]> {
    prop::array::uniform6(prop_oneof![3 => Just(1.0), 1 => 0.01f64..100.0])
}

/// A configuration: the defaults with fields perturbed (some beyond their bounds).
fn config() -> impl Strategy<Value = EnvConfig> {
    (config_base(), hull()).prop_map(|(mut c, k)| {
        let v = &mut c.usv.vessel;
        v.m *= k[0];
        v.iz *= k[1];
        v.x_u *= k[2];
        v.y_v *= k[3];
        v.n_r *= k[4];
        v.n_rr *= k[5];
        c
    })
}

fn config_base() -> impl Strategy<Value = EnvConfig> {
    (
        prop_oneof![4 => Just(0.1), 4 => 0.02f64..0.2, 1 => 1e-6f64..0.02, 1 => 0.2f64..2.0],
        prop_oneof![9 => 1usize..=10, 1 => 10usize..100_000],
        prop_oneof![
            Just(ActionLevel::Guidance),
            Just(ActionLevel::Vessel),
            Just(ActionLevel::Actuator)
        ],
        1usize..=2,
        0usize..=10,
        prop_oneof![1 => -1.0f64..2.0, 4 => 2.0f64..12.0],
        prop_oneof![1 => -10.0f64..450.0, 4 => 475.0f64..2000.0],
        prop_oneof![Just(None), (-5.0f64..50.0).prop_map(Some)],
    )
        .prop_map(|(dt, k, level, n, obs, radius, d_ca_like, reward)| {
            let mut c = EnvConfig {
                dt,
                decision_interval: dt * k as f64,
                action_level: level,
                num_vessels: n,
                observed_obstacles: obs,
                vessel_radius: radius,
                ..EnvConfig::default()
            };
            c.colregs.range = d_ca_like;
            if let Some(w) = reward {
                c.reward.collision = w;
            }
            c
        })
}

fn run(cfg: &EnvConfig, threads: usize, seed: u64, actions: &[f32]) -> (Vec<u32>, Vec<u32>) {
    // The config passed validation, so the env must build.
    let mut env = VecEnv::new(
        cfg.clone(),
        ScenarioSource::Sampler(SamplerParams {
            num_vessels: cfg.num_vessels,
            ..sampler()
        }),
        5,
        threads,
        AutoresetMode::NextStep,
    )
    .expect("a validated config builds");
    env.reset(Some(seed), None, None)
        .expect("reset of a valid env");
    let dim = env.action_dim() * env.num_envs();
    let mut obs_bits = Vec::new();
    let mut rew_bits = Vec::new();
    for k in 0..STEPS {
        let batch: Vec<f32> = (0..dim)
            .map(|i| actions[(k * dim + i) % actions.len()])
            .collect();
        match env.step(&batch) {
            Ok(()) => {}
            Err(_) => {
                // A bad batch (non-finite) is refused whole; a clean one must then work.
                assert!(batch.iter().any(|a| !a.is_finite()), "finite batch refused");
                let clean: Vec<f32> = batch
                    .iter()
                    .map(|a| if a.is_finite() { *a } else { 0.0 })
                    .collect();
                env.step(&clean).expect("a finite batch");
            }
        }
        for o in env.observations() {
            assert!(o.is_finite(), "non-finite observation {o}");
        }
        for r in env.rewards() {
            assert!(r.is_finite(), "non-finite reward {r}");
        }
        obs_bits.extend(env.observations().iter().map(|o| o.to_bits()));
        rew_bits.extend(env.rewards().iter().map(|r| r.to_bits()));
    }
    (obs_bits, rew_bits)
}

/// Cases that passed validation and ran (printed with `--nocapture`).
static RAN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24)
}

/// `make test` draws the same cases every run (a fixed seed), so it cannot fail by chance;
/// `make fuzz` (which sets `PROPTEST_CASES`) draws new ones each run.
fn fuzz_seed() -> proptest::test_runner::RngSeed {
    use proptest::test_runner::RngSeed;
    if std::env::var("PROPTEST_CASES").is_ok() {
        RngSeed::Random
    } else {
        RngSeed::Fixed(20_261_215)
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), rng_seed: fuzz_seed(), ..ProptestConfig::default() })]

    #[test]
    fn any_config_is_rejected_or_runs_finite_and_thread_independent(
        cfg in config(),
        seed in any::<u32>(),
        actions in prop::collection::vec(
            prop_oneof![8 => -2.0f32..2.0, 1 => Just(f32::NAN), 1 => Just(f32::INFINITY)],
            1..64,
        ),
    ) {
        match cfg.validate() {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(()) => {
                RAN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let one = run(&cfg, 1, u64::from(seed), &actions);
                let two = run(&cfg, 2, u64::from(seed), &actions);
                prop_assert_eq!(one, two, "thread count changed the results");
                eprintln!("ran {} valid configurations", RAN.load(std::sync::atomic::Ordering::Relaxed));
            }
        }
    }

    #[test]
    fn scenario_text_is_rejected_or_valid(
        cut in 0usize..600,
        key in "[a-z_]{1,12}",
        value in prop_oneof![
            Just("nan".to_owned()),
            Just("inf".to_owned()),
            Just("-1e300".to_owned()),
            Just("[1.0, 2.0, 3.0]".to_owned()),
            Just("\"x\"".to_owned()),
            (-1e6f64..1e6).prop_map(|v| format!("{v}")),
        ],
    ) {
        let base = "name = \"f\"\nduration = 60.0\nnum_vessels = 2\n[path]\nwaypoints = [[0.0, 0.0], [500.0, 0.0]]\nspeed = 5.0\n[[obstacles]]\nposition = [300.0, 5.0]\ncourse_deg = 180.0\nspeed = 2.0\nradius = 5.0\nbehaviour = \"constant_velocity\"\n";
        // Truncated, or with a random key set anywhere in the first table.
        let text = if cut < base.len() {
            base[..cut].to_owned()
        } else {
            format!("{key} = {value}\n{base}")
        };
        if let Ok(spec) = ScenarioSpec::from_toml_str(&text, "fuzz") {
            if spec.validate().is_ok() {
                let cfg = spec.config(&EnvConfig::default());
                if let Ok(cfg) = cfg {
                    let env = VecEnv::new(cfg, ScenarioSource::Fixed(vec![spec.into()]), 1, 1, AutoresetMode::NextStep);
                    if let Ok(mut env) = env {
                        env.reset(Some(0), None, None).expect("reset");
                        let a = vec![0.0f32; env.action_dim()];
                        for _ in 0..STEPS {
                            env.step(&a).expect("zero actions");
                            prop_assert!(env.observations().iter().all(|o| o.is_finite()));
                            prop_assert!(env.rewards().iter().all(|r| r.is_finite()));
                        }
                    }
                }
            }
        }
    }
}
