//! Numerical divergence of the hull step: refused by validation, and caught at run time.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{Collision, Episode};
use colav_env::episode_rng;
use colav_env::scenario::{Scenario, ScenarioSpec};

/// Hull parameters inside every per-field range for which forward Euler diverges at the
/// default dt: a 10 kg hull with the Appendix A damping.
fn featherweight() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.usv.vessel.m = 10.0;
    cfg
}

#[test]
fn an_unstable_hull_step_is_refused_naming_dt_and_the_parameters() {
    // Before: validated, then positions of 1e55 m and NaN rewards.
    let cfg = featherweight();
    cfg.usv.vessel.validate().unwrap();
    let e = cfg.validate().unwrap_err().to_string();
    assert!(
        e.contains("dt")
            && e.contains("vessel.m")
            && e.contains("vessel.x_uu")
            && e.contains("surge"),
        "{e}"
    );
    let mut cfg = EnvConfig::default();
    cfg.usv.vessel.iz = 100.0;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(
        e.contains("vessel.iz") && e.contains("vessel.n_rr") && e.contains("yaw"),
        "{e}"
    );
    let mut cfg = EnvConfig::default();
    cfg.usv.vessel.y_vv = -40_000.0;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("vessel.y_vv") && e.contains("sway"), "{e}");
    // The same hull at a short enough step is accepted.
    let mut cfg = featherweight();
    cfg.usv.vessel.x_uu = -1.0;
    cfg.usv.vessel.x_u = -0.5;
    cfg.usv.vessel.y_v = -2.0;
    cfg.usv.vessel.y_vv = -4.0;
    cfg.usv.vessel.iz = 20928.0;
    cfg.validate().unwrap();
}

#[test]
fn a_diverging_episode_ends_as_numerical_with_finite_outputs() {
    // The unvalidated featherweight config stands for any divergence validation misses.
    for level in [ActionLevel::Guidance, ActionLevel::Actuator] {
        let cfg = EnvConfig {
            action_level: level,
            ..featherweight()
        };
        let spec = ScenarioSpec::default();
        let mut ep = Episode::new(
            &cfg,
            &Scenario::new(&spec, &cfg).unwrap(),
            episode_rng(1, 0, 0),
        );
        let mut obs = vec![0f32; colav_env::episode::observation_dim(&cfg)];
        let mut steps = 0;
        while !ep.is_done() && steps < 1000 {
            let out = ep.step(&cfg, &[0.5, 0.5, 0.5, 0.5]);
            assert!(out.reward.is_finite(), "{level:?}: reward {}", out.reward);
            ep.observe(&cfg, &mut obs);
            assert!(obs.iter().all(|x| x.is_finite()));
            steps += 1;
        }
        let m = ep.metrics();
        assert!(ep.terminated() && !ep.truncated(), "{level:?}: {m:?}");
        assert!(m.numerical, "{level:?}: {m:?}");
        assert!(!m.success() && m.time_to_goal.is_none());
        assert_eq!(m.collision, Collision::None);
        assert!(m.episode_return.is_finite());
        for u in ep.usvs() {
            assert!(u.state.x.abs() < 1e9 || !u.state.x.is_finite());
        }
    }
}
