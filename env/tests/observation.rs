//! The observation's field table is its one source: the layout's names and bounds, the
//! entries `observe` writes, and `docs/observation.md` all agree with it.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::observation::{Header, Obstacle, Vessel};
use colav_env::episode::observation_markdown;
use colav_env::episode::{observation_dim, observation_layout, Episode, ObsGroup, MAX_OBSTACLES};
use colav_env::episode_rng;
use colav_env::geometry::rotate_into;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::Scenario;
use rand::{Rng, SeedableRng};

#[test]
fn docs_observation_md_is_not_stale() {
    let doc = observation_markdown();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/observation.md");
    if std::env::var_os("COLAV_BLESS").is_some() {
        std::fs::write(&path, &doc).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == doc,
        "docs/observation.md is stale: regenerate it with \
         `COLAV_BLESS=1 cargo test -p colav-env --test integration observation::`"
    );
}

#[test]
fn every_field_name_sits_at_its_slot() {
    for k in [0, 3, MAX_OBSTACLES] {
        let cfg = EnvConfig {
            observed_obstacles: k,
            ..EnvConfig::default()
        };
        let layout = observation_layout(&cfg);
        assert_eq!(layout.len(), observation_dim(&cfg));
        let mut seen = 0;
        for group in ObsGroup::ALL {
            for block in 0..group.blocks(&cfg) {
                for (slot, f) in group.fields().iter().enumerate() {
                    let name = match group.placeholder() {
                        Some(p) => f.name.replace(p, &block.to_string()),
                        None => f.name.to_owned(),
                    };
                    let e = &layout[group.entry(block, slot)];
                    assert_eq!(e.name, name);
                    assert_eq!((e.low, e.high), (f.low as f32, f.high as f32), "{name}");
                    assert!(f.low <= 0.0 && 0.0 <= f.high && f.scale > 0.0, "{name}");
                    seen += 1;
                }
            }
        }
        assert_eq!(seen, layout.len());
        // The slot enums are the tables' order.
        for (i, s) in Header::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
            assert_eq!(layout[i].name, s.field().name);
        }
        assert_eq!(Vessel::ALL.len(), ObsGroup::Vessel.fields().len());
        assert_eq!(Obstacle::ALL.len(), ObsGroup::Obstacle.fields().len());
    }
}

/// Entry `name` of observation `obs` under `cfg`.
fn entry(cfg: &EnvConfig, obs: &[f32], name: &str) -> f32 {
    let layout = observation_layout(cfg);
    let i = layout.iter().position(|e| e.name == name).unwrap();
    obs[i]
}

#[test]
fn observe_writes_each_named_value_in_range_at_its_slot() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let sampler = SamplerParams {
        kinds: vec![EncounterKind::Traffic],
        ..SamplerParams::default()
    };
    for num_vessels in [1, 2] {
        let cfg = EnvConfig {
            num_vessels,
            action_level: ActionLevel::Guidance,
            observed_obstacles: 3,
            ..EnvConfig::default()
        };
        let layout = observation_layout(&cfg);
        let mut obs = vec![f32::NAN; observation_dim(&cfg)];
        let s = SamplerParams {
            num_vessels,
            ..sampler.clone()
        };
        let mut checked = 0;
        for episode in 0..6 {
            let (_, spec) = s.sample(&mut rng);
            let mut ep = Episode::new(
                &cfg,
                &Scenario::new(&spec, &cfg).unwrap(),
                episode_rng(4, 0, episode),
            );
            while !ep.is_done() && ep.time() < 300.0 {
                let a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
                ep.step(&cfg, &a);
                obs.fill(f32::NAN);
                assert_eq!(ep.observe(&cfg, &mut obs), obs.len());
                for (v, e) in obs.iter().zip(&layout) {
                    assert!(
                        v.is_finite() && *v >= e.low && *v <= e.high,
                        "{}: {v}",
                        e.name
                    );
                }
                let view = ep.guidance_view();
                let near = |x: f32, y: f64, what: &str| {
                    assert!((x as f64 - y).abs() < 1e-5, "{what}: {x} vs {y}")
                };
                let clip = |x: f64, lo: f64, hi: f64| x.clamp(lo, hi);
                near(
                    entry(&cfg, &obs, "along_track"),
                    clip(view.errors.x / 500.0, -1.0, 1.0),
                    "along_track",
                );
                near(
                    entry(&cfg, &obs, "cross_track"),
                    clip(view.errors.y / 500.0, -1.0, 1.0),
                    "cross_track",
                );
                let speed = ep.barycenter_velocity().norm() / ep.desired_speed();
                near(entry(&cfg, &obs, "speed"), clip(speed, 0.0, 3.0), "speed");
                let u = ep.usvs();
                let last = num_vessels - 1;
                near(
                    entry(&cfg, &obs, &format!("vessel{last}_yaw_rate")),
                    clip(u[last].state.r / 0.3, -3.0, 3.0),
                    "yaw rate",
                );
                near(
                    entry(&cfg, &obs, &format!("vessel{last}_sway")),
                    clip(u[last].state.v, -3.0, 3.0),
                    "sway",
                );
                if num_vessels == 2 {
                    let d = (u[0].state.position() - u[1].state.position()).norm();
                    near(
                        entry(&cfg, &obs, "inter_vessel_distance"),
                        clip(d / 40.0, 0.0, 5.0),
                        "inter-vessel distance",
                    );
                } else {
                    assert_eq!(entry(&cfg, &obs, "vessel1_surge"), 0.0);
                    assert_eq!(entry(&cfg, &obs, "inter_vessel_distance"), 0.0);
                }
                let mut order = [0; MAX_OBSTACLES];
                let n = ep.nearest_obstacles(ep.system_radius(&cfg), &mut order);
                for k in 0..cfg.observed_obstacles {
                    let present = entry(&cfg, &obs, &format!("obstacle{k}_present"));
                    let radius = entry(&cfg, &obs, &format!("obstacle{k}_radius"));
                    let cross = entry(&cfg, &obs, &format!("obstacle{k}_cross"));
                    if let Some(&j) = order[..n].get(k) {
                        let o = &ep.obstacles()[j];
                        let rp = rotate_into(view.point.gamma, &(o.position() - ep.barycenter()));
                        assert_eq!(present, 1.0);
                        near(radius, clip(o.radius / 50.0, 0.0, 10.0), "radius");
                        near(cross, clip(rp.y / 1000.0, -10.0, 10.0), "obstacle cross");
                        checked += 1;
                    } else {
                        assert_eq!((present, radius, cross), (0.0, 0.0, 0.0));
                    }
                }
            }
        }
        assert!(checked > 100, "{checked} obstacle slots checked");
    }
}
