//! `VecEnv::encounter` is the first episode of an env seeded `seed`, and
//! `VecEnv::avoidability` is `colav_baselines::avoidability::check` of it, in the order of
//! the seeds and bit-identical for any pool size.

use colav_baselines::avoidability::{check, AvoidabilityGrid};
use colav_baselines::mode::CaaParams;
use colav_baselines::reproduction::thesis_scenarios;
use colav_baselines::rollout::sample_encounter;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::Scenario;
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv, VecEnvError};

fn env(source: ScenarioSource, threads: usize) -> VecEnv {
    VecEnv::new(
        EnvConfig::default(),
        source,
        3,
        threads,
        AutoresetMode::NextStep,
    )
    .unwrap()
}

fn grid() -> AvoidabilityGrid {
    AvoidabilityGrid {
        course_offsets_deg: vec![-45.0, 45.0],
        speed_factors: vec![1.0],
        hold_times_s: vec![90.0],
        ..AvoidabilityGrid::default()
    }
}

#[test]
fn the_encounter_of_a_seed_is_its_first_episode() {
    let sampler = SamplerParams::default();
    let mut e = env(ScenarioSource::Sampler(sampler.clone()), 1);
    for seed in [0u64, 17, 1115] {
        let (spec, rng, params) = e.encounter(seed);
        let enc = sample_encounter(e.config(), &sampler, seed);
        assert_eq!(spec, enc.spec);
        assert_eq!(rng, enc.rng);
        assert_eq!(params, CaaParams::default());
        // The same episode as env 0 reset with the seed.
        e.reset(None, Some(&[seed, 1, 2]), None).unwrap();
        let ep = Episode::new(e.config(), &Scenario::new(&spec, e.config()).unwrap(), rng);
        // (The unused obstacle slots of a reused episode keep stale values: compare what
        // is in use.)
        let view = |ep: &Episode| {
            format!(
                "{:?}",
                (ep.usvs(), ep.obstacles(), ep.metrics(), ep.guidance_view())
            )
        };
        assert!(view(e.episode(0)) == view(&ep), "seed {seed}");
    }
    // A fixed scenario brings its [policy] table.
    let list: Vec<_> = thesis_scenarios()
        .unwrap()
        .into_iter()
        .map(|(_, s)| s)
        .collect();
    let e = env(ScenarioSource::Fixed(list.clone()), 1);
    for seed in 0..6 {
        let (spec, _, params) = e.encounter(seed);
        let k = list.iter().position(|s| s.spec.name == spec.name).unwrap();
        assert_eq!(params, list[k].policy);
    }
}

#[test]
fn avoidability_is_check_in_seed_order_for_any_pool() {
    let seeds = [5u64, 1115, 3, 40];
    let sampler = ScenarioSource::Sampler(SamplerParams::default());
    let one = env(sampler.clone(), 1)
        .avoidability(&seeds, &grid())
        .unwrap();
    let two = env(sampler, 2).avoidability(&seeds, &grid()).unwrap();
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
    let e = env(ScenarioSource::Sampler(SamplerParams::default()), 1);
    for (a, &s) in one.iter().zip(&seeds) {
        let (spec, rng, params) = e.encounter(s);
        let b = check(e.config(), &spec, rng, params, &grid()).unwrap();
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert!(a.tried <= 4 && a.tried >= 2);
    }
    assert!(e.avoidability(&[], &grid()).unwrap().is_empty());
}

#[test]
fn a_bad_grid_is_a_config_error_naming_the_field() {
    let e = env(ScenarioSource::Sampler(SamplerParams::default()), 2);
    let bad = AvoidabilityGrid {
        hold_times_s: vec![],
        ..grid()
    };
    let err = e.avoidability(&[1, 2], &bad).unwrap_err();
    assert!(matches!(err, VecEnvError::Config(_)));
    assert!(
        err.to_string().contains("avoidability.hold_times_s"),
        "{err}"
    );
}

#[test]
fn a_stopped_avoidability_check_returns_none_and_a_running_one_the_check() {
    // `go_on` is asked before every manoeuvre: a "no" after k answers stops the checks
    // (the binding's answer to Ctrl-C); "yes" throughout is `avoidability`.
    let e = env(ScenarioSource::Sampler(SamplerParams::default()), 2);
    let seeds = [3u64, 4];
    let asked = std::sync::atomic::AtomicUsize::new(0);
    let stop_after_3 = || asked.fetch_add(1, std::sync::atomic::Ordering::Relaxed) < 3;
    assert!(e
        .avoidability_while(&seeds, &grid(), &stop_after_3)
        .unwrap()
        .is_none());
    assert!(asked.into_inner() >= 4, "go_on was not asked");
    let all = e.avoidability_while(&seeds, &grid(), &|| true).unwrap();
    assert_eq!(all.unwrap(), e.avoidability(&seeds, &grid()).unwrap());
}
