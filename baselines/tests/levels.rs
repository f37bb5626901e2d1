//! The reference policy at every action level, and with one vessel.

use colav_baselines::caa::Side;
use colav_baselines::colregs::Action;
use colav_baselines::mode::Mode;
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::reproduction::thesis_scenarios;
use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{action_dim, Collision, Episode};
use colav_env::episode_rng;

fn scenario(name: &str) -> ScenarioFile {
    thesis_scenarios()
        .unwrap()
        .into_iter()
        .map(|(_, f)| f)
        .find(|f| f.spec.name == name)
        .unwrap()
}

/// Runs `spec` with the policy acting at `level`; returns the final metrics' collision, the
/// closest distance and the first avoidance action.
fn run_at(
    spec: &ScenarioFile,
    level: ActionLevel,
    decision_interval: f64,
) -> (Collision, f64, Action) {
    let mut cfg = spec.config(&EnvConfig::default()).unwrap();
    cfg.action_level = level;
    cfg.decision_interval = decision_interval;
    let mut ep = Episode::new(&cfg, &spec.scenario(&cfg).unwrap(), episode_rng(0, 0, 0));
    let mut policy = CaaNsbPolicy::with_params(spec.policy, &cfg, &ep);
    let mut a = vec![0f32; action_dim(level, cfg.num_vessels)];
    let mut first = Action::NoAction;
    while !ep.is_done() {
        policy.act(&cfg, &ep, &mut a);
        assert!(a.iter().all(|x| x.is_finite() && x.abs() <= 1.0), "{a:?}");
        if first == Action::NoAction && policy.mode() != Mode::PathFollowing {
            first = policy.mode_state().action;
        }
        ep.step(&cfg, &a);
    }
    (
        ep.metrics().collision,
        ep.metrics().min_barycenter_obstacle,
        first,
    )
}

#[test]
fn guidance_action_is_exactly_nominal_while_following_the_path() {
    let spec = scenario("head_on");
    let cfg = spec.config(&EnvConfig::default()).unwrap();
    let ep = Episode::new(&cfg, &spec.scenario(&cfg).unwrap(), episode_rng(0, 0, 0));
    let mut policy = CaaNsbPolicy::new(&cfg, &ep);
    let mut a = [9f32; 2];
    policy.act(&cfg, &ep, &mut a);
    assert_eq!(a, [0.0, 0.0]);
    assert_eq!(policy.mode(), Mode::PathFollowing);
}

#[test]
fn the_policy_avoids_at_every_action_level() {
    let spec = scenario("head_on");
    for (level, interval) in [
        (ActionLevel::Guidance, 1.0),
        (ActionLevel::Vessel, 1.0),
        (ActionLevel::Actuator, 0.1),
    ] {
        let (collision, d, first) = run_at(&spec, level, interval);
        assert_eq!(collision, Collision::None, "{level:?}");
        assert_eq!(first, Action::Turn(Side::Starboard), "{level:?}");
        assert!(d > 50.0, "{level:?}: {d} m");
    }
}

#[test]
fn a_single_usv_uses_the_same_policy() {
    for name in ["head_on", "give_way", "ros_static", "overtaking"] {
        let mut spec = scenario(name);
        spec.spec.num_vessels = 1;
        let (collision, d, first) = run_at(&spec, ActionLevel::Guidance, 1.0);
        assert_eq!(collision, Collision::None, "{name}");
        assert!(matches!(first, Action::Turn(_)), "{name}: {first:?}");
        assert!(d > 50.0, "{name}: {d} m");
    }
}

#[test]
fn the_independent_evaluator_finds_the_baseline_compliant_in_give_way_and_head_on() {
    for name in ["give_way", "head_on"] {
        let spec = scenario(name);
        let cfg = spec.config(&EnvConfig::default()).unwrap();
        let mut ep = Episode::new(&cfg, &spec.scenario(&cfg).unwrap(), episode_rng(0, 0, 0));
        let mut policy = CaaNsbPolicy::with_params(spec.policy, &cfg, &ep);
        let mut a = [0f32; 2];
        while !ep.is_done() {
            policy.act(&cfg, &ep, &mut a);
            ep.step(&cfg, &a);
        }
        let verdict = ep
            .verdicts(&cfg)
            .next()
            .flatten()
            .expect("the encounter was evaluated");
        assert!(!verdict.violation, "{name}: {verdict:?}");
        assert!(
            verdict.manoeuvre_apparent,
            "{name}: a readily apparent starboard turn"
        );
        let (score, n, bad) = ep.colregs_summary(&cfg);
        assert_eq!((n, bad), (1, 0), "{name}");
        assert!(score > 0.5, "{name}: score {score}");
    }
}
