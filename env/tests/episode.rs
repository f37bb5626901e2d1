//! Episode contracts (issue 3): convergence of the NSB formation from a perturbed start,
//! collision kinds, determinism, observation bounds at every action level.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{observation_dim, observation_layout, Collision, Episode};
use colav_env::episode_rng;
use colav_env::scenario::{ObstacleSpec, Scenario, ScenarioSpec};
use colav_env::traffic::obstacle::Behaviour;
use rand::{Rng, SeedableRng};

fn straight(num_vessels: usize, duration: f64) -> ScenarioSpec {
    ScenarioSpec {
        duration,
        num_vessels,
        ..ScenarioSpec::default()
    }
}

fn config(num_vessels: usize, level: ActionLevel) -> EnvConfig {
    EnvConfig {
        num_vessels,
        action_level: level,
        ..EnvConfig::default()
    }
}

/// Runs with a zero guidance action (pure LOS + NSB) and returns the episode.
fn run_nominal(
    cfg: &EnvConfig,
    spec: &ScenarioSpec,
    seconds: usize,
    mut each: impl FnMut(&Episode),
) -> Episode {
    let mut ep = Episode::new(
        cfg,
        &Scenario::new(spec, cfg).unwrap(),
        episode_rng(1, 0, 0),
    );
    for _ in 0..seconds {
        ep.step(cfg, &[0.0, 0.0]);
        each(&ep);
        if ep.is_done() {
            break;
        }
    }
    ep
}

#[test]
fn perturbed_formation_converges_on_a_straight_path() {
    let cfg = config(2, ActionLevel::Guidance);
    let mut spec = straight(2, 900.0);
    spec.path.waypoints = vec![[0.0, 0.0], [6000.0, 0.0]];
    spec.start.cross_track = 50.0;
    spec.start.formation_error = [15.0, 0.0];
    let ep = run_nominal(&cfg, &spec, 900, |_| {});
    let view = ep.guidance_view();
    let u = ep.usvs();
    let form = colav_env::guidance::nsb::formation_error_p(
        &cfg.nsb,
        &u[0].state.position(),
        &u[1].state.position(),
        view.point.gamma,
    );
    assert!(view.errors.y.abs() < 1.0, "cross-track {}", view.errors.y);
    assert!(view.errors.x.abs() < 1.0, "along-track {}", view.errors.x);
    assert!(form.norm() < 1.0, "formation error {form:?}");
    assert_eq!(ep.metrics().collision, Collision::None);
}

#[test]
fn formation_stays_bounded_through_right_angle_turns() {
    let cfg = config(2, ActionLevel::Guidance);
    let mut spec = straight(2, 1500.0);
    spec.path.waypoints = vec![
        [0.0, 0.0],
        [1000.0, 0.0],
        [1000.0, 1000.0],
        [2000.0, 1000.0],
        [2000.0, 3000.0],
    ];
    let mut worst_cross: f64 = 0.0;
    let ep = run_nominal(&cfg, &spec, 1500, |ep| {
        worst_cross = worst_cross.max(ep.guidance_view().errors.y.abs());
    });
    let m = ep.metrics();
    assert!(m.success(), "{m:?}");
    // Bounds. Cross-track: below the formation width (40 m), so the sweep still covers
    // the path: the heading reference is rate-limited to 0.038 rad/s (the sweep's limit)
    // while a 125 m circle at 5 m/s asks 0.040 rad/s, so the barycenter runs wide of
    // each corner by some metres on top of the tracking lag. Formation: the thesis sets σ̇_f,d = 0 (6.19), so while γ_p turns by π/2
    // the desired slot rotates away at ‖σ_f,d‖ = 20 m radius with only the 0.01 1/s
    // along-track gain to follow it: the error stays below the arc 20·π/2 ≈ 31.4 m.
    assert!(worst_cross < 40.0, "cross-track {worst_cross}");
    assert!(
        m.formation_max < 20.0 * std::f64::consts::FRAC_PI_2,
        "formation {}",
        m.formation_max
    );
    assert!(m.inter_vessel_min > 20.0, "{}", m.inter_vessel_min);
}

#[test]
fn single_vessel_follows_the_path_with_the_formation_task_off() {
    let cfg = config(1, ActionLevel::Guidance);
    let mut spec = straight(1, 900.0);
    spec.path.waypoints = vec![[0.0, 0.0], [1000.0, 1000.0], [2500.0, 0.0]];
    spec.start.cross_track = 50.0;
    let ep = run_nominal(&cfg, &spec, 900, |_| {});
    assert!(ep.metrics().success(), "{:?}", ep.metrics());
    assert_eq!(ep.metrics().formation_max, 0.0);
}

fn with_obstacle(
    num_vessels: usize,
    position: [f64; 2],
    course_deg: f64,
    speed: f64,
    radius: f64,
) -> ScenarioSpec {
    let mut spec = straight(num_vessels, 300.0);
    spec.obstacles.push(ObstacleSpec {
        position,
        course_deg,
        speed,
        radius,
        behaviour: if speed == 0.0 {
            Behaviour::Static
        } else {
            Behaviour::ConstantVelocity
        },
        ..Default::default()
    });
    spec
}

#[test]
fn a_vessel_on_an_obstacle_is_a_hull_collision() {
    let cfg = config(2, ActionLevel::Guidance);
    // Vessel 1 (Odin) sits 20 m to starboard: put the obstacle right ahead of it.
    let spec = with_obstacle(2, [30.0, 20.0], 0.0, 0.0, 5.0);
    let ep = run_nominal(&cfg, &spec, 60, |_| {});
    assert!(ep.terminated());
    assert_eq!(
        ep.metrics().collision,
        Collision::Hull {
            vessel: 0,
            obstacle: 0
        }
    );
}

#[test]
fn an_obstacle_between_the_vessels_hits_the_sweep() {
    let cfg = config(2, ActionLevel::Guidance);
    // Dead ahead of the barycenter: it passes between Odin and Frigg, onto the sweep.
    let spec = with_obstacle(2, [60.0, 0.0], 0.0, 0.0, 3.0);
    let ep = run_nominal(&cfg, &spec, 60, |_| {});
    assert!(ep.terminated());
    assert_eq!(ep.metrics().collision, Collision::Sweep { obstacle: 0 });
}

#[test]
fn vessels_steered_together_are_an_inter_vessel_collision_and_the_step_stays_finite() {
    // Overlapping at the start is refused by the clear-start rule
    // (`scenario_validation.rs`) and the coincident NSB singularity is the unit test
    // `coincident_vessels_separate_along_the_desired_formation_offset`; here the two hulls
    // are steered into each other at the vessel level, NSB bypassed.
    let cfg = config(2, ActionLevel::Vessel);
    let spec = straight(2, 300.0);
    let mut ep = Episode::new(
        &cfg,
        &Scenario::new(&spec, &cfg).unwrap(),
        episode_rng(1, 0, 0),
    );
    // The vessel further to starboard of the path turns to port (a negative heading
    // offset from the path angle γ_p), the other to starboard.
    let gamma = ep.guidance_view().point.gamma;
    let starboard = |i: usize| {
        let s = &ep.usvs()[i].state;
        -colav_env::math::sin(gamma) * s.x + colav_env::math::cos(gamma) * s.y
    };
    // A quarter of the action range: ±45° of the ±180° (`action.max_course_offset`).
    let turn = if starboard(0) > starboard(1) {
        -0.25
    } else {
        0.25
    };
    let action = [0.0, turn, 0.0, -turn];
    let mut steps = 0;
    while !ep.is_done() && steps < 120 {
        let out = ep.step(&cfg, &action);
        assert!(out.reward.is_finite());
        steps += 1;
    }
    assert!(ep.terminated(), "no collision after {steps} agent steps");
    assert_eq!(ep.metrics().collision, Collision::InterVessel);
    assert!(ep.metrics().inter_vessel_min < 2.0 * cfg.vessel_radius);
    let mut obs = vec![0f32; observation_dim(&cfg)];
    ep.observe(&cfg, &mut obs);
    assert!(obs.iter().all(|v| v.is_finite()));
}

fn random_traffic(seed: u64) -> ScenarioSpec {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut spec = straight(2, 400.0);
    for _ in 0..5 {
        spec.obstacles.push(ObstacleSpec {
            position: [
                rng.random_range(200.0..1500.0),
                rng.random_range(-400.0..400.0),
            ],
            course_deg: rng.random_range(-180.0..180.0),
            speed: rng.random_range(0.0..4.0),
            radius: rng.random_range(3.0..15.0),
            behaviour: Behaviour::RandomManeuver,
            ..Default::default()
        });
    }
    spec
}

/// Full trajectory fingerprint: every vessel and obstacle state, bit for bit.
fn fingerprint(cfg: &EnvConfig, spec: &ScenarioSpec, seed: u64) -> Vec<u64> {
    let mut ep = Episode::new(
        cfg,
        &Scenario::new(spec, cfg).unwrap(),
        episode_rng(seed, 3, 7),
    );
    let mut out = Vec::new();
    for k in 0..200 {
        let a = [((k as f32) * 0.1).sin(), 0.3];
        let o = ep.step(cfg, &a);
        out.push(o.reward.to_bits());
        for u in ep.usvs() {
            out.extend([u.state.x, u.state.y, u.state.psi].map(f64::to_bits));
        }
        for ob in ep.obstacles() {
            out.extend([ob.x, ob.y, ob.psi].map(f64::to_bits));
        }
    }
    out
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_differs() {
    let cfg = config(2, ActionLevel::Guidance);
    let spec = random_traffic(5);
    let a = fingerprint(&cfg, &spec, 42);
    assert_eq!(a, fingerprint(&cfg, &spec, 42));
    assert_ne!(a, fingerprint(&cfg, &spec, 43));
}

#[test]
fn observations_stay_finite_and_in_range_at_every_level() {
    for level in [
        ActionLevel::Guidance,
        ActionLevel::Vessel,
        ActionLevel::Actuator,
    ] {
        for num_vessels in [1, 2] {
            let cfg = config(num_vessels, level);
            let layout = observation_layout(&cfg);
            assert_eq!(layout.len(), observation_dim(&cfg));
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
            let mut obs = vec![0f32; observation_dim(&cfg)];
            let mut steps = 0;
            let mut episode = 0;
            while steps < 10_000 / 6 + 1 {
                let mut spec = random_traffic(episode);
                spec.num_vessels = num_vessels;
                let mut ep = Episode::new(
                    &cfg,
                    &Scenario::new(&spec, &cfg).unwrap(),
                    episode_rng(0, 0, episode),
                );
                episode += 1;
                while !ep.is_done() && steps < 10_000 / 6 + 1 {
                    let a: Vec<f32> = (0..4).map(|_| rng.random_range(-1.0..1.0)).collect();
                    let out = ep.step(&cfg, &a);
                    assert!(out.reward.is_finite());
                    steps += 1;
                    assert_eq!(ep.observe(&cfg, &mut obs), obs.len());
                    for (v, e) in obs.iter().zip(&layout) {
                        assert!(
                            v.is_finite() && *v >= e.low && *v <= e.high,
                            "{level:?} {}: {v}",
                            e.name
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn episode_state_fits_the_per_env_budget() {
    // Issue 5: episode + policy ≤ 4 KiB per env, the episode at most 3.5 KiB of it (its
    // only heap part, the route, is a few waypoints). Issue 14 adds the helm of every
    // possible reactive obstacle (ship handling and COLREGs logic, 152 B each, 1216 B for
    // the eight): the episode may take 4.75 KiB.
    // Issue 23 adds the towed cable: positions and velocities of up to 64 nodes (2 KiB,
    // of which the default 9 nodes touch 288 B each step), its end forces and tensions,
    // and the two hulls' tow loads.
    let cable = std::mem::size_of::<colav_env::plant::cable::CableState>() + 2 * 3 * 8 + 8;
    let size = std::mem::size_of::<Episode>();
    assert!(
        size <= 4864 + cable,
        "Episode is {size} B (cable {cable} B)"
    );
}
