//! A fixed scenario of 10 000 waypoints is held once per batch, not once per env: every
//! env's episode and reference policy share the scenario's waypoint list, so the heap
//! bytes per env stay those of a short route, however long the route and however many
//! envs (issue 12: each env used to copy the waypoints into its scenario buffer, its
//! route and its policy's route).

use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::EnvConfig;
use colav_env::scenario::ScenarioSpec;
use colav_vec_env::{AutoresetMode, ScenarioSource, VecEnv};

const WAYPOINTS: usize = 10_000;

/// A zig-zag north of `n` waypoints 200 m apart (turns of ±45°), no obstacles.
fn long_route(n: usize) -> ScenarioSpec {
    let mut spec = ScenarioSpec {
        name: "long_route".into(),
        duration: 100.0,
        ..ScenarioSpec::default()
    };
    spec.path.waypoints = (0..n)
        .map(|i| [200.0 * i as f64, if i % 2 == 0 { 0.0 } else { 200.0 }])
        .collect();
    spec
}

fn batch(spec: ScenarioSpec, n: usize) -> VecEnv {
    let mut v = VecEnv::new(
        EnvConfig::default(),
        ScenarioSource::Fixed(vec![ScenarioFile::from(spec)]),
        n,
        1,
        AutoresetMode::NextStep,
    )
    .unwrap();
    v.reset(Some(3), None, None).unwrap();
    v
}

#[test]
fn envs_of_one_long_scenario_share_its_waypoints() {
    let point = std::mem::size_of::<[f64; 2]>();
    let long = batch(long_route(WAYPOINTS), 8);
    let short = batch(long_route(2), 8);
    // One copy of the points for the whole batch...
    assert!(
        long.shared_bytes() >= WAYPOINTS * point,
        "shared {} B",
        long.shared_bytes()
    );
    // ...and per env no more than with a two-waypoint route: not even one copy of them.
    let (l, s) = (long.bytes_per_env(), short.bytes_per_env());
    assert_eq!(
        l, s,
        "per env: {l} B with {WAYPOINTS} waypoints, {s} B with 2"
    );
    assert!(l < WAYPOINTS * point, "{l} B per env");
    // The episodes run on the long route (it is not cut to two waypoints).
    assert_eq!(long.episode(7).route().waypoints().len(), WAYPOINTS);
    assert_eq!(long.policy(7).trajectory().heap_bytes(), 0);
}

#[test]
fn the_steps_of_envs_sharing_a_route_stay_the_same_as_alone() {
    // Sharing changes where the points live, not what the episodes do: env i of a batch
    // equals a batch of one seeded the same.
    let mut many = batch(long_route(50), 4);
    let mut one = VecEnv::new(
        EnvConfig::default(),
        ScenarioSource::Fixed(vec![ScenarioFile::from(long_route(50))]),
        1,
        1,
        AutoresetMode::NextStep,
    )
    .unwrap();
    one.reset(Some(3 + 2), None, None).unwrap();
    let mut a = vec![0f32; 4 * many.action_dim()];
    let mut b = vec![0f32; one.action_dim()];
    for _ in 0..100 {
        many.reference_actions(&mut a).unwrap();
        one.reference_actions(&mut b).unwrap();
        many.step(&a).unwrap();
        one.step(&b).unwrap();
        let d = many.observation_dim();
        let row: Vec<u32> = many.observations()[2 * d..3 * d]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        let alone: Vec<u32> = one.observations().iter().map(|x| x.to_bits()).collect();
        assert_eq!(row, alone);
    }
}

#[test]
fn a_saved_state_writes_a_shared_route_once_and_restores_it_shared() {
    // Saved, every env's episode and policy refer to the one list of the fixed scenario,
    // which the state holds once; restored, they share the restoring env's own list again
    // (as after a reset), not a copy each.
    let n = 8;
    let mut a = batch(long_route(WAYPOINTS), n);
    let mut actions = vec![0f32; n * a.action_dim()];
    for _ in 0..20 {
        a.reference_actions(&mut actions).unwrap();
        a.step(&actions).unwrap();
    }
    let saved = a.state();
    // postcard writes each f64 in 8 bytes: one copy of the route is this many.
    let route_bytes = WAYPOINTS * std::mem::size_of::<[f64; 2]>();
    assert!(
        saved.len() > route_bytes && saved.len() < 2 * route_bytes,
        "{} B for {n} envs on a route of {route_bytes} B",
        saved.len()
    );
    let mut b = batch(long_route(WAYPOINTS), n);
    let list = |v: &VecEnv, i: usize| v.episode(i).route().waypoints().as_ptr();
    let own = list(&b, 0);
    b.set_state(&saved).unwrap();
    for i in 0..n {
        assert_eq!(
            list(&b, i),
            own,
            "env {i}'s route is not the env's own list"
        );
        assert_eq!(b.episode(i).route().waypoints().len(), WAYPOINTS);
    }
    assert_eq!(b.bytes_per_env(), a.bytes_per_env());
    assert_eq!(b.state(), saved);
    // ... and b continues as a does.
    let mut other = actions.clone();
    for _ in 0..20 {
        a.reference_actions(&mut actions).unwrap();
        b.reference_actions(&mut other).unwrap();
        assert_eq!(actions, other);
        a.step(&actions).unwrap();
        b.step(&other).unwrap();
    }
    assert_eq!(a.state(), b.state());
}
