//! The formation as two agents (issue 15): the per-vessel observation's tables are its
//! one source, `step_agents` advances the episode exactly as `step`, and the per-vessel
//! reward terms split the single agent's as documented in `colav_env::episode::agents`.

use colav_env::config::{ActionLevel, EnvConfig, RewardWeights};
use colav_env::episode::agents::{
    agent_observation_dim, agent_observation_layout, check_agent_config, AgentGroup, Own, Partner,
    AGENTS,
};
use colav_env::episode::{observation_dim, Collision, Episode};
use colav_env::episode_rng;
use colav_env::guidance::nsb::formation_error_p;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::Scenario;
use colav_env::scenario::{ObstacleSpec, ScenarioSpec};
use colav_env::traffic::obstacle::Behaviour;
use rand::{Rng, SeedableRng};

fn cfg(level: ActionLevel) -> EnvConfig {
    EnvConfig {
        action_level: level,
        ..EnvConfig::default()
    }
}

/// Sampled encounters (every kind, obstacles near the path) with a random seed each.
fn sampled(seed: u64) -> (ScenarioSpec, colav_env::EpisodeRng) {
    let mut rng = episode_rng(seed, 0, 0);
    let (_, spec) = SamplerParams::default().sample(&mut rng);
    (spec, rng)
}

/// Random joint actions, in and beyond [−1, 1].
fn random_action(rng: &mut rand_chacha::ChaCha8Rng) -> [f32; 4] {
    std::array::from_fn(|_| rng.random_range(-1.3f32..1.3))
}

#[test]
fn step_agents_advances_exactly_as_step() {
    for level in [ActionLevel::Vessel, ActionLevel::Actuator] {
        let cfg = cfg(level);
        for seed in 0..6 {
            let (spec, rng) = sampled(seed);
            let mut a = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng.clone());
            let mut b = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng);
            let mut actions = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let (mut oa, mut ob) = (vec![0f32; observation_dim(&cfg)], vec![0f32; 0]);
            ob.resize(oa.len(), 0.0);
            let mut per = [0.0; 2];
            for _ in 0..400 {
                let act = random_action(&mut actions);
                let sa = a.step(&cfg, &act);
                let sb = b.step_agents(&cfg, &act, &mut per);
                assert_eq!(sa.reward.to_bits(), sb.reward.to_bits(), "seed {seed}");
                assert_eq!((sa.terminated, sa.truncated), (sb.terminated, sb.truncated));
                a.observe(&cfg, &mut oa);
                b.observe(&cfg, &mut ob);
                assert_eq!(oa, ob);
                assert_eq!(a.metrics(), b.metrics());
                if a.is_done() {
                    break;
                }
            }
            // A finished episode: zero outcome, zero rewards.
            if b.is_done() {
                let s = b.step_agents(&cfg, &[1.0; 4], &mut per);
                assert_eq!((s.reward, per), (0.0, [0.0, 0.0]));
            }
        }
    }
}

#[test]
fn the_layout_is_the_tables_and_every_entry_is_within_bounds() {
    for k in [0, 3, 8] {
        let cfg = EnvConfig {
            observed_obstacles: k,
            action_level: ActionLevel::Vessel,
            ..EnvConfig::default()
        };
        let layout = agent_observation_layout(&cfg);
        assert_eq!(layout.len(), agent_observation_dim(&cfg));
        for group in AgentGroup::ALL {
            for block in 0..group.blocks(&cfg) {
                for (slot, f) in group.fields().iter().enumerate() {
                    let name = match group.placeholder() {
                        Some(p) => f.name.replace(p, &block.to_string()),
                        None => f.name.to_owned(),
                    };
                    let e = &layout[group.entry(block, slot)];
                    assert_eq!(e.name, name);
                    assert_eq!((e.low, e.high), (f.low as f32, f.high as f32));
                }
            }
        }
        let (spec, rng) = sampled(7);
        let mut ep = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng);
        let mut obs = vec![0f32; 2 * layout.len()];
        let mut one = vec![0f32; layout.len()];
        let mut actions = rand_chacha::ChaCha8Rng::seed_from_u64(k as u64);
        while !ep.is_done() {
            ep.observe_agents(&cfg, &mut obs);
            for (agent, row) in obs.chunks(layout.len()).enumerate() {
                ep.observe_agent(&cfg, agent, &mut one);
                assert_eq!(row, &one[..]);
                for (x, e) in row.iter().zip(&layout) {
                    assert!(
                        x.is_finite() && e.low <= *x && *x <= e.high,
                        "{}: {x}",
                        e.name
                    );
                }
            }
            ep.step(&cfg, &random_action(&mut actions));
        }
    }
}

#[test]
fn at_the_start_each_vessel_sees_its_partner_abeam_and_its_lane_on_track() {
    let cfg = cfg(ActionLevel::Vessel);
    let spec = ScenarioSpec::default();
    let ep = Episode::new(
        &cfg,
        &Scenario::new(&spec, &cfg).unwrap(),
        episode_rng(0, 0, 0),
    );
    let d = agent_observation_dim(&cfg);
    let mut obs = vec![0f32; 2 * d];
    ep.observe_agents(&cfg, &mut obs);
    let (odin, frigg) = obs.split_at(d);
    let at = |row: &[f32], slot: Partner| row[AgentGroup::Partner.entry(0, slot.index())];
    let own = |row: &[f32], slot: Own| row[AgentGroup::Own.entry(0, slot.index())];
    // Odin holds the starboard slot (σ_f,d^p = [0, 20] m), Frigg the port one: 40 m apart,
    // abeam, on the same heading.
    let spacing = 2.0 * cfg.nsb.sigma_fd_p.y;
    let scale = Partner::Starboard.field().scale;
    assert!(at(odin, Partner::Forward).abs() < 1e-6);
    assert!((at(odin, Partner::Starboard) - (-spacing / scale) as f32).abs() < 1e-6);
    assert!((at(frigg, Partner::Starboard) - (spacing / scale) as f32).abs() < 1e-6);
    assert!((at(odin, Partner::Distance) - (spacing / scale) as f32).abs() < 1e-6);
    assert!((at(odin, Partner::CosHeading) - 1.0).abs() < 1e-7);
    for row in [odin, frigg] {
        assert!(own(row, Own::CrossTrack).abs() < 1e-7);
        assert!(at(row, Partner::SlotAlong).abs() < 1e-7);
        assert!(at(row, Partner::SlotCross).abs() < 1e-7);
        assert!((own(row, Own::CosHeading) - 1.0).abs() < 1e-7);
        assert!((own(row, Own::Surge) - 1.0).abs() < 1e-6);
    }
}

#[test]
fn lanes_average_to_the_barycenter_and_slot_errors_are_the_formation_error() {
    let cfg = cfg(ActionLevel::Vessel);
    let (spec, rng) = sampled(3);
    let mut ep = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng);
    let mut actions = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        ep.step(&cfg, &random_action(&mut actions));
        if ep.is_done() {
            break;
        }
        let (e0, e1) = (ep.agent_path_errors(&cfg, 0), ep.agent_path_errors(&cfg, 1));
        let mean = (e0 + e1) / 2.0;
        assert!((mean - ep.guidance_view().errors).norm() < 1e-9, "{mean:?}");
        let u = ep.usvs();
        let f = formation_error_p(
            &cfg.nsb,
            &u[0].state.position(),
            &u[1].state.position(),
            ep.formation_angle(),
        );
        assert_eq!(ep.agent_slot_error(&cfg, 0), -f);
        assert_eq!(ep.agent_slot_error(&cfg, 1), f);
    }
}

/// The rewards of one episode under `w`: per agent step, (team, [odin, frigg]).
fn rewards_under(w: RewardWeights, seed: u64, steps: usize) -> Vec<(f64, [f64; 2])> {
    let cfg = EnvConfig {
        reward: w,
        ..cfg(ActionLevel::Vessel)
    };
    let (spec, rng) = sampled(seed);
    let mut ep = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng);
    let mut actions = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    let mut per = [0.0; 2];
    for _ in 0..steps {
        let s = ep.step_agents(&cfg, &random_action(&mut actions), &mut per);
        out.push((s.reward, per));
        if ep.is_done() {
            break;
        }
    }
    out
}

fn only(f: impl FnOnce(&mut RewardWeights)) -> RewardWeights {
    let mut w = RewardWeights {
        progress: 0.0,
        cross_track: 0.0,
        formation: 0.0,
        proximity: 0.0,
        collision: 0.0,
        sweep_limit: 0.0,
        tension: 0.0,
        colregs: 0.0,
        goal: 0.0,
        ..RewardWeights::default()
    };
    f(&mut w);
    w
}

#[test]
fn shared_terms_go_to_both_pair_terms_in_halves_own_terms_sum_to_the_team() {
    for seed in 0..4 {
        // Progress and port turns of the barycenter: each agent gets the team's term.
        for (team, [o, f]) in rewards_under(
            only(|w| {
                w.progress = 1.0;
                w.colregs = 0.7;
            }),
            seed,
            300,
        ) {
            assert_eq!((o, f), (team, team));
        }
        // Formation and sweep: halves, equal for both.
        for (team, [o, f]) in rewards_under(
            only(|w| {
                w.formation = 0.3;
                w.sweep_limit = 0.5;
                w.tension = 1.0;
            }),
            seed,
            300,
        ) {
            assert_eq!(o, f);
            assert!(
                (o + f - team).abs() <= 1e-12 * (1.0 + team.abs()),
                "{o} {f} {team}"
            );
        }
        // Proximity of each hull: the agents' sum is the team's.
        for (team, [o, f]) in rewards_under(only(|w| w.proximity = 1.0), seed, 300) {
            assert!(
                (o + f - team).abs() <= 1e-12 * (1.0 + team.abs()),
                "{o} {f} {team}"
            );
        }
    }
}

#[test]
fn cross_track_is_the_own_lanes() {
    // One physics step per agent step, so an agent step's reward is that step's term.
    let w = only(|w| w.cross_track = 0.5);
    let cfg = EnvConfig {
        reward: w,
        decision_interval: EnvConfig::default().dt,
        ..cfg(ActionLevel::Vessel)
    };
    let (spec, rng) = sampled(5);
    let mut ep = Episode::new(&cfg, &Scenario::new(&spec, &cfg).unwrap(), rng);
    let mut actions = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut per = [0.0; 2];
    for _ in 0..2000 {
        ep.step_agents(&cfg, &random_action(&mut actions), &mut per);
        if ep.is_done() {
            break;
        }
        for (i, r) in per.iter().enumerate() {
            let y = ep.agent_path_errors(&cfg, i).y;
            let expected = -w.cross_track * (y.abs() / w.cross_track_scale).min(1.0);
            assert_eq!(*r, expected, "{}", AGENTS[i]);
        }
    }
}

#[test]
fn a_hull_collision_is_charged_to_that_vessel_only() {
    let w = only(|w| w.collision = 100.0);
    let cfg = EnvConfig {
        reward: w,
        ..cfg(ActionLevel::Vessel)
    };
    // Odin holds the starboard slot, 20 m east of the path: a rock right ahead of it.
    let mut spec = ScenarioSpec {
        duration: 300.0,
        ..ScenarioSpec::default()
    };
    spec.obstacles.push(ObstacleSpec {
        position: [30.0, 20.0],
        radius: 5.0,
        behaviour: Behaviour::Static,
        ..Default::default()
    });
    let (ep, last) = run_idle(&cfg, &spec);
    assert_eq!(
        ep.metrics().collision,
        Collision::Hull {
            vessel: 0,
            obstacle: 0
        }
    );
    assert_eq!(last, (-100.0, [-100.0, 0.0]));
}

/// Runs `spec` under `cfg` (seed 0) with zero actions to its end; returns the episode and
/// the last step's team reward and per-agent rewards.
fn run_idle(cfg: &EnvConfig, spec: &ScenarioSpec) -> (Episode, (f64, [f64; 2])) {
    let mut ep = Episode::new(
        cfg,
        &Scenario::new(spec, cfg).unwrap(),
        episode_rng(0, 0, 0),
    );
    let mut per = [0.0; 2];
    let mut last = (0.0, [0.0; 2]);
    while !ep.is_done() {
        let s = ep.step_agents(cfg, &[0.0; 4], &mut per);
        last = (s.reward, per);
    }
    (ep, last)
}

#[test]
fn the_goal_rewards_both() {
    let w = only(|w| w.goal = 10.0);
    let cfg = EnvConfig {
        reward: w,
        ..cfg(ActionLevel::Vessel)
    };
    let mut spec = ScenarioSpec::default();
    spec.path.waypoints = vec![[0.0, 0.0], [300.0, 0.0]];
    let (ep, last) = run_idle(&cfg, &spec);
    assert!(ep.metrics().success());
    assert_eq!(last, (10.0, [10.0, 10.0]));
}

#[test]
fn the_guidance_level_and_one_vessel_have_no_per_vessel_form() {
    let e = check_agent_config(&cfg(ActionLevel::Guidance)).unwrap_err();
    assert!(e.to_string().contains("action_level"), "{e}");
    let one = EnvConfig {
        num_vessels: 1,
        ..cfg(ActionLevel::Vessel)
    };
    let e = check_agent_config(&one).unwrap_err();
    assert!(e.to_string().starts_with("num_vessels"), "{e}");
    check_agent_config(&cfg(ActionLevel::Actuator)).unwrap();
}
