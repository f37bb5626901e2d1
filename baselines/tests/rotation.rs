//! The baseline does not depend on which way north is: one head-on encounter, rotated to
//! each of eight headings, gives the same avoidance (the plant, guidance and policy are
//! rotation invariant; only the 0/2π seam of angles differs). A regression test for the
//! placeholder cone of out-of-range obstacles, an empty arc at 0 rad that used to count as
//! the cone holding the encounter once the obstacle had left d_ca (and to merge into real
//! cones across north), and so held the mode machine in collision avoidance for the rest
//! of the episode whenever the path ran on the wrong side of north.

use colav_baselines::mode::Mode;
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, Collision, Episode};
use colav_env::episode_rng;
use colav_env::math;

/// The chapter-9 head-on experiment with its path at `heading_deg` from north.
fn head_on_at(heading_deg: f64) -> ScenarioFile {
    let (s, c) = math::sin_cos(heading_deg.to_radians());
    let toml = format!(
        r#"
name = "head_on_{heading_deg}"
duration = 700.0
num_vessels = 2
[path]
waypoints = [[0.0, 0.0], [{n_end}, {e_end}]]
speed = 5.0
[[obstacles]]
position = [{n_o}, {e_o}]
course_deg = {back}
speed = 3.0
radius = 5.0
behaviour = "constant_velocity"
[policy]
d_ca = 240.0
# Hold the mode long after the obstacle has left d_ca, so that the exit is decided with
# its cone out of range.
hysteresis_margin = 150.0
# Off any whole second: closing at exactly 8 m/s from 600 m, the time to CPA is a whole
# number of seconds at every decision instant, so with the default 60 s rounding would
# decide the entry step.
ca_time = 55.5
"#,
        n_end = 3000.0 * c,
        e_end = 3000.0 * s,
        n_o = 600.0 * c,
        e_o = 600.0 * s,
        back = heading_deg + 180.0,
    );
    ScenarioFile::from_toml_str(&toml, "rotation test").unwrap()
}

struct Outcome {
    collision: Collision,
    min_distance: f64,
    time_in_ca: f64,
    final_mode: Mode,
    finished: bool,
}

fn run(spec: &ScenarioFile) -> Outcome {
    let cfg = spec.config(&EnvConfig::default()).unwrap();
    let mut ep = Episode::new(&cfg, &spec.scenario(&cfg).unwrap(), episode_rng(0, 0, 0));
    let mut policy = CaaNsbPolicy::with_params(spec.policy, &cfg, &ep);
    let mut a = vec![0f32; action_dim(cfg.action_level, cfg.num_vessels)];
    while !ep.is_done() {
        policy.act(&cfg, &ep, &mut a);
        ep.step(&cfg, &a);
    }
    Outcome {
        collision: ep.metrics().collision,
        min_distance: ep.metrics().min_barycenter_obstacle,
        time_in_ca: policy.time_in_ca_mode(),
        final_mode: policy.mode(),
        finished: ep.route().finished(),
    }
}

#[test]
fn a_rotated_encounter_is_avoided_the_same_way_and_the_mode_is_left() {
    let reference = run(&head_on_at(0.0));
    assert_eq!(reference.collision, Collision::None);
    assert!(reference.time_in_ca > 150.0 && reference.time_in_ca < 400.0);
    for heading in [45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0] {
        let o = run(&head_on_at(heading));
        assert_eq!(o.collision, Collision::None, "{heading}°");
        assert_eq!(
            o.final_mode,
            Mode::PathFollowing,
            "{heading}°: never left the mode"
        );
        assert!(o.finished, "{heading}°: did not reach the last waypoint");
        assert!(
            (o.time_in_ca - reference.time_in_ca).abs() <= 2.0,
            "{heading}°: {} s in collision avoidance vs {} s heading north",
            o.time_in_ca,
            reference.time_in_ca
        );
        assert!(
            (o.min_distance - reference.min_distance).abs() < 1.0,
            "{heading}°: {} m vs {} m",
            o.min_distance,
            reference.min_distance
        );
    }
}
