//! Samples of every kind: valid collision courses of the right geometry, the mix and the
//! weights, a fixed path angle, determinism bit for bit, and no reallocation of a warm
//! buffer.

use super::*;
use crate::episode_rng;
use crate::evaluation::Situation;
use crate::geometry::{angle_of, cpa, Vec2};
use crate::math;
use crate::scenario::spec::ObstacleSpec;
use crate::traffic::obstacle::Behaviour;

const TOL: f64 = 1e-6;

fn params_for(kind: EncounterKind) -> SamplerParams {
    SamplerParams {
        kinds: vec![kind],
        ..SamplerParams::default()
    }
}

fn path_angle(spec: &ScenarioSpec) -> f64 {
    let w = spec.path.waypoints[1];
    math::atan2(w[1], w[0])
}

fn pos(o: &ObstacleSpec) -> Vec2 {
    Vec2::new(o.position[0], o.position[1])
}

fn vel(o: &ObstacleSpec) -> Vec2 {
    unit(o.course_deg.to_radians()) * o.speed
}

/// Checks shared by every obstacle: collision course with the barycenter, start
/// clearance, radius, behaviour.
fn check_common(p: &SamplerParams, spec: &ScenarioSpec, o: &ObstacleSpec) {
    let gamma = path_angle(spec);
    let v_b = unit(gamma) * p.speed;
    let c = cpa(&pos(o), &(vel(o) - v_b));
    assert!(
        c.tcpa >= p.tcpa_range[0] - TOL && c.tcpa <= p.tcpa_range[1] + TOL,
        "tcpa {} out of {:?}: {o:?}",
        c.tcpa,
        p.tcpa_range
    );
    assert!(
        c.dcpa >= p.miss_distance_range[0] - TOL && c.dcpa <= p.miss_distance_range[1] + TOL,
        "dcpa {}: {o:?}",
        c.dcpa
    );
    assert!(o.radius >= p.radius_range[0] && o.radius <= p.radius_range[1]);
    let d = pos(o).norm();
    assert!(d >= p.min_start_distance - TOL, "starts {d} m away: {o:?}");
    // No overlap with either vessel of the 40 m wide formation (hull radius 5 m).
    let lateral = unit(gamma + PI / 2.0) * 20.0;
    for v in [lateral, -lateral] {
        assert!((pos(o) - v).norm() > o.radius + 5.0);
    }
    if o.behaviour == Behaviour::Static {
        assert_eq!(o.speed, 0.0);
    } else {
        let f = o.speed / p.speed;
        let r = if f > 1.0 {
            p.being_overtaken_speed_fraction_range
        } else {
            p.speed_fraction_range
        };
        assert!(f >= r[0] - TOL && f <= r[1] + TOL, "speed fraction {f}");
    }
}

/// Relative bearing of the obstacle from the barycenter at the start [rad], + starboard.
fn bearing(spec: &ScenarioSpec, o: &ObstacleSpec) -> f64 {
    wrap_angle(angle_of(&pos(o)) - path_angle(spec))
}

/// Relative course χ_o − γ [rad].
fn rel_course(spec: &ScenarioSpec, o: &ObstacleSpec) -> f64 {
    wrap_angle(o.course_deg.to_radians() - path_angle(spec))
}

#[test]
fn every_kind_is_a_valid_collision_course_of_the_right_geometry() {
    let deg = |d: f64| d.to_radians();
    for kind in EncounterKind::ALL {
        let p = params_for(kind);
        p.validate().unwrap();
        let mut behaviours = [0usize; 3];
        let mut counts = [0usize; MAX_SAMPLED_OBSTACLES + 1];
        for i in 0..200 {
            let mut rng = episode_rng(11, i, 0);
            let (got, spec) = p.sample(&mut rng);
            assert_eq!(got, kind);
            Scenario::new(&spec, &EnvConfig::default()).unwrap();
            assert_eq!(spec.name, kind.name());
            spec.validate().unwrap();
            assert_eq!(spec.path.waypoints.len(), 2);
            assert_eq!(spec.path.waypoints[0], [0.0, 0.0]);
            let end = spec.path.waypoints[1];
            assert!((Vec2::new(end[0], end[1]).norm() - p.path_length).abs() < TOL);
            assert_eq!(spec.path.speed, p.speed);
            assert_eq!(spec.duration, 3000.0 / 5.0 * 1.3);
            assert_eq!(spec.num_vessels, 2);
            assert_eq!(spec.start, StartSpec::default());
            assert!(spec.config.is_empty() && spec.description.is_empty());
            counts[spec.obstacles.len()] += 1;
            if kind == EncounterKind::Traffic {
                assert!((2..=p.max_obstacles).contains(&spec.obstacles.len()));
                for (a, oa) in spec.obstacles.iter().enumerate() {
                    for ob in &spec.obstacles[a + 1..] {
                        let gap = (pos(oa) - pos(ob)).norm() - oa.radius - ob.radius;
                        assert!(gap >= MIN_OBSTACLE_GAP, "obstacles overlap: {gap}");
                    }
                }
            } else {
                assert_eq!(spec.obstacles.len(), 1);
            }
            for o in &spec.obstacles {
                check_common(&p, &spec, o);
                behaviours[o.behaviour as usize] += 1;
                let (b, dc) = (bearing(&spec, o), rel_course(&spec, o));
                let f = o.speed / p.speed;
                match kind {
                    EncounterKind::Single(Situation::Static) => {
                        assert_eq!(o.behaviour, Behaviour::Static);
                        // On the path ahead: along-track within U_d·tcpa_range and
                        // the path, cross-track within the miss distance.
                        let e = unit(path_angle(&spec));
                        let along = pos(o).dot(&e);
                        let cross = (pos(o) - e * along).norm();
                        assert!(along >= p.speed * p.tcpa_range[0] - TOL);
                        assert!(along <= p.speed * p.tcpa_range[1] + TOL);
                        assert!(along <= p.path_length);
                        assert!(cross <= p.miss_distance_range[1] + TOL);
                    }
                    EncounterKind::Single(Situation::HeadOn) => {
                        assert!(wrap_angle(dc - PI).abs() <= deg(5.0) + TOL, "{dc}");
                        assert!(b.abs() < deg(10.0), "head-on bearing {b}");
                        assert!(f < 1.0);
                    }
                    EncounterKind::Single(Situation::CrossingGiveWay) => {
                        assert!(b > 0.0 && b < PI, "give-way not on starboard: {b}");
                        assert!(dc >= -deg(120.0) - TOL && dc <= -deg(67.5) + TOL);
                        assert!(f < 1.0);
                    }
                    EncounterKind::Single(Situation::CrossingStandOn) => {
                        assert!(b < 0.0 && b > -PI, "stand-on not on port: {b}");
                        assert!(dc >= deg(67.5) - TOL && dc <= deg(120.0) + TOL);
                        assert!(f < 1.0);
                    }
                    EncounterKind::Single(Situation::Overtaking) => {
                        assert!(b.abs() < PI / 2.0, "overtaken vessel not ahead: {b}");
                        assert!(dc.abs() <= deg(10.0) + TOL && f < 1.0);
                        // Own ship comes up more than 22.5° abaft its beam (Rule 13).
                        let aspect = wrap_angle(angle_of(&(-pos(o))) - o.course_deg.to_radians());
                        assert!(aspect.abs() > deg(112.5), "aspect {aspect}");
                    }
                    EncounterKind::Single(Situation::BeingOvertaken) => {
                        assert!(b.abs() > deg(112.5), "overtaker not astern: {b}");
                        assert!(dc.abs() <= deg(10.0) + TOL && f > 1.0);
                        assert_eq!(o.behaviour, Behaviour::ConstantVelocity);
                    }
                    EncounterKind::Traffic | EncounterKind::Single(Situation::None) => {}
                }
            }
        }
        let moving = !matches!(
            kind,
            EncounterKind::Single(Situation::Static)
                | EncounterKind::Single(Situation::BeingOvertaken)
        );
        if moving {
            assert!(
                behaviours[Behaviour::ConstantVelocity as usize] > 0
                    && behaviours[Behaviour::RandomManeuver as usize] > 0,
                "{kind}: {behaviours:?}"
            );
        }
        if kind == EncounterKind::Traffic {
            assert!((2..=4).all(|n| counts[n] > 0), "traffic sizes {counts:?}");
        }
    }
}

#[test]
fn the_mix_draws_every_kind_and_weights_select() {
    let p = SamplerParams::default();
    let mut seen = [0usize; 7];
    for i in 0..700 {
        let (k, _) = p.sample(&mut episode_rng(3, i, 0));
        seen[EncounterKind::ALL.iter().position(|&a| a == k).unwrap()] += 1;
    }
    assert!(seen.iter().all(|&n| n > 50), "{seen:?}");
    let p = SamplerParams {
        kinds: vec![
            EncounterKind::Single(Situation::HeadOn),
            EncounterKind::Single(Situation::Static),
        ],
        weights: vec![0.0, 1.0],
        ..SamplerParams::default()
    };
    p.validate().unwrap();
    for i in 0..100 {
        assert_eq!(
            p.sample(&mut episode_rng(3, i, 0)).0,
            EncounterKind::Single(Situation::Static)
        );
    }
    // Traffic with only head-on in the list mixes head-on obstacles only.
    let p = SamplerParams {
        kinds: vec![
            EncounterKind::Traffic,
            EncounterKind::Single(Situation::HeadOn),
        ],
        weights: vec![1.0, 0.0],
        ..SamplerParams::default()
    };
    p.validate().unwrap();
    for i in 0..50 {
        let (k, s) = p.sample(&mut episode_rng(3, i, 0));
        assert_eq!(k, EncounterKind::Traffic);
        for o in &s.obstacles {
            assert!(wrap_angle(rel_course(&s, o) - PI).abs() <= 5f64.to_radians() + TOL);
        }
    }
}

#[test]
fn a_fixed_path_angle_is_kept() {
    let p = SamplerParams {
        random_path_angle: false,
        path_angle_deg: 90.0,
        num_vessels: 1,
        duration: Some(500.0),
        ..SamplerParams::default()
    };
    p.validate().unwrap();
    for i in 0..20 {
        let (_, s) = p.sample(&mut episode_rng(5, i, 0));
        assert!((path_angle(&s) - PI / 2.0).abs() < 1e-12);
        assert_eq!((s.num_vessels, s.duration), (1, 500.0));
        for o in &s.obstacles {
            check_common(&p, &s, o);
        }
    }
}

#[test]
fn same_seed_same_scenario_different_seed_different() {
    let p = SamplerParams::default();
    for i in 0..50 {
        let (ka, a) = p.sample(&mut episode_rng(42, i, 7));
        let (kb, b) = p.sample(&mut episode_rng(42, i, 7));
        assert_eq!((ka, &a), (kb, &b));
        // Bit for bit, not only ==.
        for (x, y) in a.obstacles.iter().zip(&b.obstacles) {
            assert_eq!(x.position[0].to_bits(), y.position[0].to_bits());
            assert_eq!(x.course_deg.to_bits(), y.course_deg.to_bits());
        }
        let (_, c) = p.sample(&mut episode_rng(43, i, 7));
        let (_, d) = p.sample(&mut episode_rng(42, i, 8));
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
    // A reused buffer gives the same result as a fresh one, and the same scenario as
    // validating the sampled spec.
    let cfg = EnvConfig::default();
    p.validate_for(&cfg).unwrap();
    let mut buf = Scenario::default();
    for i in 0..50 {
        p.sample_into(&cfg, &mut episode_rng(9, i, 0), &mut buf)
            .unwrap();
    }
    let k = p
        .sample_into(&cfg, &mut episode_rng(42, 0, 7), &mut buf)
        .unwrap();
    let (k2, spec) = p.sample(&mut episode_rng(42, 0, 7));
    assert_eq!(k, k2);
    assert_eq!(buf, Scenario::new(&spec, &cfg).unwrap());
}

#[test]
fn a_sampler_that_could_start_an_obstacle_on_a_vessel_is_refused_for_its_config() {
    // The default sampler clears the default formation (20 m half width + 5 m hull)...
    let p = SamplerParams::default();
    p.validate_for(&EnvConfig::default()).unwrap();
    // ...but not one three times as wide, though it is valid on its own.
    let mut cfg = EnvConfig::default();
    cfg.nsb.sigma_fd_p = crate::geometry::Vec2::new(0.0, 290.0);
    cfg.validate().unwrap();
    p.validate().unwrap();
    let e = p.validate_for(&cfg).unwrap_err().to_string();
    assert!(
        e.contains("min_start_distance") && e.contains("nsb.sigma_fd_p"),
        "{e}"
    );
}

#[test]
fn sample_into_does_not_reallocate_a_warm_buffer() {
    // The most obstacles there can be, so a lazily grown Vec would have to reallocate.
    let p = SamplerParams {
        max_obstacles: MAX_SAMPLED_OBSTACLES,
        ..SamplerParams::default()
    };
    p.validate().unwrap();
    let cfg = EnvConfig::default();
    p.validate_for(&cfg).unwrap();
    let mut spec = Scenario::default();
    let mut rng = episode_rng(1, 0, 0);
    // The first call writes the shortest name and a single obstacle.
    let first = SamplerParams {
        kinds: vec![EncounterKind::Single(Situation::Static)],
        ..p.clone()
    };
    first.sample_into(&cfg, &mut rng, &mut spec).unwrap();
    let buffers = |s: &Scenario| {
        (
            s.heap_bytes(),
            s.waypoints().as_slice().as_ptr(),
            s.name().as_ptr(),
        )
    };
    let caps = buffers(&spec);
    let mut traffic_max = 0;
    for _ in 0..2000 {
        let k = p.sample_into(&cfg, &mut rng, &mut spec).unwrap();
        if k == EncounterKind::Traffic {
            traffic_max = traffic_max.max(spec.obstacles().len());
        }
        assert_eq!(buffers(&spec), caps);
    }
    assert_eq!(traffic_max, p.max_obstacles);
    assert!(EncounterKind::ALL
        .iter()
        .all(|k| k.name().len() <= MAX_NAME_LEN));
}
