//! The policy exposes the cones it decided on: after each decision its last perception
//! holds, per obstacle, the vision cone (5.11) with the α₀ it used — δ-tuned (5.31) when
//! the scenario sets `delta` (thesis scenario 07), which a renderer recomputing the cone
//! with the default α₀ got wrong.

use colav_baselines::caa::VisionCone;
use colav_baselines::mode::Mode;
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::reproduction::thesis_scenarios;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::episode_rng;

#[test]
fn last_perception_holds_the_delta_tuned_cone_the_policy_used() {
    let spec = thesis_scenarios()
        .unwrap()
        .into_iter()
        .map(|(_, f)| f)
        .find(|f| f.spec.name == "give_way_delta_150")
        .unwrap();
    let params = spec.policy;
    assert!(params.delta.is_some());
    let cfg = spec.config(&EnvConfig::default()).unwrap();
    let mut ep = Episode::new(&cfg, &spec.scenario(&cfg).unwrap(), episode_rng(0, 0, 0));
    let mut policy = CaaNsbPolicy::with_params(params, &cfg, &ep);
    assert_eq!(
        policy.last_perception().count,
        0,
        "nothing perceived before a decision"
    );
    let mut action = [0f32; 2];
    let mut avoiding = 0;
    while !ep.is_done() {
        policy.act(&cfg, &ep, &mut action);
        let seen = policy.last_perception();
        assert_eq!(seen.count, ep.obstacles().len());
        let o = &ep.obstacles()[0];
        let p_b = ep.barycenter();
        let d = (o.position() - p_b).norm();
        assert_eq!(seen.cones[0].distance, d, "the distance at the decision");
        if let Some((bearing, half_width)) = seen.cone(0, policy.mode()) {
            let default =
                VisionCone::new(&p_b, &o.position(), o.radius + ep.system_radius(&cfg), 0.0);
            assert_eq!(bearing, default.bearing);
            let alpha0 = half_width - default.half_angle;
            assert!((0.0..=std::f64::consts::FRAC_PI_2).contains(&alpha0));
            if policy.mode() == Mode::CollisionAvoidance {
                assert!(
                    (alpha0 - params.alpha0).abs() > 0.02,
                    "α₀ {alpha0} is the default, not δ's"
                );
                avoiding += 1;
            }
        }
        ep.step(&cfg, &action);
    }
    assert!(
        avoiding > 10,
        "{avoiding} decisions in collision-avoidance mode"
    );
}
