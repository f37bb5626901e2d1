//! Sharp turns (≥ 165°) must not finish a route early.

use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::episode_rng;
use colav_env::scenario::{Scenario, ScenarioSpec};

#[test]
fn a_there_and_back_route_is_not_a_success_before_it_is_driven() {
    // Before: the 180° turn's switch distance was the whole leg, so the route finished on
    // the first step (success after 0.1 s, with the goal reward).
    for num_vessels in [1, 2] {
        let cfg = EnvConfig {
            num_vessels,
            ..EnvConfig::default()
        };
        let spec = ScenarioSpec {
            duration: 2000.0,
            num_vessels,
            path: colav_env::scenario::PathSpec {
                waypoints: vec![[0.0, 0.0], [1000.0, 0.0], [0.0, 0.0]],
                speed: 5.0,
            },
            ..ScenarioSpec::default()
        };
        let mut ep = Episode::new(
            &cfg,
            &Scenario::new(&spec, &cfg).unwrap(),
            episode_rng(3, 0, 0),
        );
        let first = ep.step(&cfg, &[0.0, 0.0]);
        assert!(!first.terminated, "{num_vessels} vessels: ended on step 1");
        assert!(first.reward < cfg.reward.goal);
        let mut max_north: f64 = 0.0;
        while !ep.is_done() {
            ep.step(&cfg, &[0.0, 0.0]);
            max_north = max_north.max(ep.barycenter().x);
        }
        let m = ep.metrics();
        assert!(m.success(), "{num_vessels} vessels: {m:?}");
        // 2 km at 5 m/s is 400 s; the turn-around is reached, not skipped.
        let t = m.time_to_goal.unwrap();
        assert!(t > 300.0, "{num_vessels} vessels: success after {t} s");
        assert!(max_north > 600.0, "turned at {max_north} m");
    }
}
