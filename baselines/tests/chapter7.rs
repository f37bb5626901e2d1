//! Property test of the chapter-7 guarantee for one USV on a straight LOS path: with the
//! collision-avoidance distance at least d_switch (7.35) and α₀ at least (7.41), and the
//! obstacle slower than u_o,max, the vessel–obstacle distance stays ≥ d_safe (7.14).
//!
//! The bounds are evaluated for this project's plant and autopilot, with the heading
//! saturation r_fp lowered to satisfy (7.12) (r_fp ≤ σ·F_kd), as the lemma requires.

use colav_baselines::bounds::BoundInputs;
use colav_baselines::mode::CaaParams;
use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::episode_rng;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::ScenarioSpec;

#[test]
fn single_usv_keeps_d_safe_when_d_ca_is_at_least_d_switch() {
    let mut cfg = EnvConfig {
        num_vessels: 1,
        ..EnvConfig::default()
    };
    let inputs = BoundInputs {
        r_o: 5.0 + cfg.vessel_radius,
        k_f: cfg.usv.autopilot.k_f,
        ..BoundInputs::thesis_ch8()
    };
    cfg.usv.autopilot.r_fp = inputs.r_fp;
    let b = inputs.evaluate();
    assert!(b.r_fp_admissible, "(7.12) must hold for the lemma: {b:?}");
    let d_ca = b.d_switch.max(b.d_switch_critical);
    let alpha0 = b.alpha0_min.min(std::f64::consts::FRAC_PI_2);
    let params = CaaParams {
        d_ca,
        // The lemma is about the avoidance turn, not COLREGs stand-on: every encounter is
        // handled as critical (shortest way out) with the same α₀.
        d_critical: d_ca,
        alpha0,
        critical_alpha0: alpha0,
        ..CaaParams::default()
    };
    let sampler = SamplerParams {
        kinds: vec![
            EncounterKind::Static,
            EncounterKind::HeadOn,
            EncounterKind::CrossingGiveWay,
            EncounterKind::CrossingStandOn,
            EncounterKind::Overtaking,
        ],
        num_vessels: 1,
        speed_fraction_range: [0.1, inputs.u_o_max / 5.0],
        radius_range: [5.0, 5.0],
        random_maneuver_probability: 0.0,
        min_start_distance: d_ca + 100.0,
        tcpa_range: [300.0, 500.0],
        path_length: 8000.0,
        duration: Some(900.0),
        ..SamplerParams::default()
    };
    sampler.validate().unwrap();
    let mut spec = ScenarioSpec::default();
    let mut worst = f64::INFINITY;
    let mut worst_case = String::new();
    for k in 0..500u64 {
        let mut rng = episode_rng(77, 0, k);
        let kind = sampler.sample_into(&mut rng, &mut spec);
        let mut ep = Episode::new(&cfg, &spec, rng).unwrap();
        let mut policy = CaaNsbPolicy::with_params(params, &cfg, &ep);
        let mut a = [0f32; 2];
        while !ep.is_done() {
            policy.act(&cfg, &ep, &mut a);
            ep.step(&cfg, &a);
            let p = ep.barycenter();
            for o in ep.obstacles() {
                let d = (o.position() - p).norm() - o.radius;
                if d < worst {
                    worst = d;
                    worst_case = format!(
                        "encounter {k} ({kind}) at t = {:.0} s: {:?}",
                        ep.time(),
                        spec.obstacles
                    );
                }
            }
        }
    }
    eprintln!("closest vessel–obstacle surface distance {worst:.1} m, d_safe {:.1} m, d_ca {d_ca:.0} m, α₀ {:.1}°", b.d_safe, alpha0.to_degrees());
    assert!(
        worst >= b.d_safe,
        "distance {worst:.1} m < d_safe {:.1} m in {worst_case}",
        b.d_safe
    );
}
