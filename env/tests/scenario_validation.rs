//! Small validation gaps: truncation by step count, obstacle behaviour, waypoint arity,
//! `[config] num_vessels`, obstacles overlapping a vessel and vessels overlapping each other
//! at t = 0.

use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::episode_rng;
use colav_env::scenario::{ObstacleSpec, Scenario, ScenarioSpec};
use colav_env::traffic::obstacle::Behaviour;

use crate::common::example::EXAMPLE;

#[test]
fn truncation_counts_agent_steps_not_accumulated_time() {
    // Before: 30 000 additions of 0.1 fall short of 3000, and a 3001st step ran.
    let cfg = EnvConfig::default();
    let mut spec = ScenarioSpec {
        duration: 3000.0,
        ..ScenarioSpec::default()
    };
    spec.path.waypoints = vec![[0.0, 0.0], [1e6, 0.0]];
    let mut ep = Episode::new(
        &cfg,
        &Scenario::new(&spec, &cfg).unwrap(),
        episode_rng(1, 0, 0),
    );
    let mut n = 0;
    while !ep.is_done() {
        ep.step(&cfg, &[0.0, 0.0]);
        n += 1;
    }
    assert!(ep.truncated());
    assert_eq!(n, 3000);
    assert_eq!(ep.metrics().agent_steps, 3000);
    assert!((ep.time() - 3000.0).abs() < 1e-6);
}

#[test]
fn a_moving_obstacle_without_behaviour_moves() {
    // Before: speed 3 without `behaviour` became a static obstacle.
    let text = EXAMPLE.replace("speed = 0.0", "speed = 3.0");
    let s = ScenarioSpec::from_toml_str(&text, "moving.toml").unwrap();
    assert_eq!(s.obstacles[0].behaviour, Behaviour::ConstantVelocity);
    let s = ScenarioSpec::from_toml_str(EXAMPLE, "still.toml").unwrap();
    assert_eq!(s.obstacles[0].behaviour, Behaviour::Static);
    // Said static but given a speed: a contradiction, named.
    let text = EXAMPLE.replace("speed = 0.0", "speed = 3.0\nbehaviour = \"static\"");
    let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml: obstacles[0].speed") && e.contains("static"),
        "{e}"
    );
}

#[test]
fn a_waypoint_or_position_with_three_numbers_is_an_error() {
    // Before: [1500, 1500, 7] was accepted as [1500, 1500].
    let text = EXAMPLE.replace("[1500.0, 1500.0]]", "[1500.0, 1500.0], [9.0, 9.0, 7.0]]");
    let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("waypoints[2]") && e.contains("3 numbers"),
        "{e}"
    );
    let text = EXAMPLE.replace("[424.3, 424.3]", "[424.3]");
    let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("position") && e.contains("1 numbers"), "{e}");
}

#[test]
fn a_contradicting_config_num_vessels_is_an_error() {
    // Before: silently replaced by the top-level num_vessels.
    let text = format!("{EXAMPLE}[config]\nnum_vessels = 1\n");
    let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("config.num_vessels") && e.contains("num_vessels = 2"),
        "{e}"
    );
    let text = format!("{EXAMPLE}[config]\nnum_vessels = 2\n");
    ScenarioSpec::from_toml_str(&text, "same.toml").unwrap();
}

#[test]
fn an_obstacle_on_a_vessel_at_the_start_is_an_error_naming_it() {
    // Before: an episode that had ended (a collision) before its first step.
    let cfg = EnvConfig::default();
    let mut spec = ScenarioSpec::default();
    let far = ObstacleSpec {
        position: [2000.0, 500.0],
        course_deg: 0.0,
        speed: 0.0,
        radius: 5.0,
        behaviour: Behaviour::Static,
        ..Default::default()
    };
    spec.obstacles = vec![far, far];
    // Vessel 0 starts at the formation slot [0, 20] rotated onto the first leg (north).
    spec.obstacles[1].position = [0.0, 22.0];
    let e = Scenario::new(&spec, &cfg)
        .map(|s| Episode::new(&cfg, &s, episode_rng(1, 0, 0)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("obstacles[1]") && e.contains("vessel 0"), "{e}");
    // On the sweep between the vessels.
    spec.obstacles[1].position = [0.0, 3.0];
    let e = Scenario::new(&spec, &cfg)
        .map(|s| Episode::new(&cfg, &s, episode_rng(1, 0, 0)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("obstacles[1]") && e.contains("sweep"), "{e}");
    // Such a scenario never becomes a `Scenario`, so no episode can start from it.
    let mut bad = spec.clone();
    bad.obstacles[1].position = [2000.0, -500.0];
    assert!(Scenario::new(&bad, &cfg).is_ok());
    bad.obstacles[0].position = [0.0, -20.0];
    assert!(Scenario::new(&bad, &cfg).is_err());
}

#[test]
fn two_vessels_overlapping_at_the_start_is_an_error_naming_them() {
    // Before: a 0-step episode (an inter-vessel collision found on the first step)
    // instead of the refusal an overlapping obstacle gets.
    let cfg = EnvConfig::default();
    let mut spec = ScenarioSpec::default();
    // The formation slot [0, 20] moved to [0, 4]: the hull centres are 8 m apart, less
    // than 2 · vessel_radius = 10 m.
    spec.start.formation_error = [0.0, -16.0];
    let e = Scenario::new(&spec, &cfg).unwrap_err().to_string();
    assert!(
        e.contains("vessels 0 and 1 overlap")
            && e.contains("8 m apart")
            && e.contains("2 · vessel_radius = 10 m")
            && e.contains("start.formation_error"),
        "{e}"
    );
    // Touching (10 m apart) is not overlapping, as in the collision check of a step.
    spec.start.formation_error = [0.0, -15.0];
    assert!(Scenario::new(&spec, &cfg).is_ok());
    // One vessel has nothing to overlap.
    let one = EnvConfig {
        num_vessels: 1,
        ..EnvConfig::default()
    };
    spec.num_vessels = 1;
    spec.start.formation_error = [0.0, -20.0];
    assert!(Scenario::new(&spec, &one).is_ok());
}
