//! Reactive traffic in the episode: scenario-file obstacles of behaviour `colregs`
//! stepped by their own COLREGs logic, and the errors of bad reactive input.

use colav_env::config::EnvConfig;
use colav_env::episode::{Collision, Episode};
use colav_env::episode_rng;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::traffic::obstacle::Behaviour;
use colav_env::traffic::{ComplianceKind, Mode};

/// A formation going north at 5 m/s on a straight path, and one obstacle coming from the
/// west on course east at 4 m/s, placed to meet the barycenter at the same point after
/// 150 s: the own ship sees it on its port side (stand-on), the target sees the own ship
/// on its starboard side (give-way, Rule 15). `extra` is appended to the obstacle table.
fn crossing(behaviour: &str, extra: &str) -> String {
    format!(
        r#"
name = "crossing"
duration = 400.0
num_vessels = 2
[path]
waypoints = [[0.0, 0.0], [3000.0, 0.0]]
speed = 5.0
[[obstacles]]
position = [750.0, -600.0]
course_deg = 90.0
speed = 4.0
radius = 5.0
behaviour = "{behaviour}"
{extra}
"#
    )
}

/// Runs `text` with a zero action (the own ship keeps its path: a stand-on vessel) and
/// returns the episode and the obstacle's track (north, east, heading) per physics step.
fn run(text: &str) -> (Episode, Vec<(f64, f64, f64)>) {
    let spec = ScenarioSpec::from_toml_str(text, "test.toml").unwrap();
    let cfg = spec.config(&EnvConfig::default()).unwrap();
    let mut ep = Episode::new(
        &cfg,
        &Scenario::new(&spec, &cfg).unwrap(),
        episode_rng(1, 0, 0),
    );
    let mut track = Vec::new();
    while !ep.is_done() {
        ep.step_observed(&cfg, &[0.0, 0.0], |e| {
            let o = &e.obstacles()[0];
            track.push((o.x, o.y, o.psi));
        });
    }
    (ep, track)
}

#[test]
fn a_colregs_obstacle_from_a_scenario_file_gives_way_to_starboard_and_passes_clear() {
    let (ep, track) = run(&crossing("colregs", ""));
    let helm = ep.target_helm(0).expect("a reactive obstacle");
    assert!(helm.manoeuvred, "the give-way target never acted");
    assert_eq!(ep.metrics().collision, Collision::None);
    // Never to port (course east = +90°, starboard is larger), at least the first
    // alteration (40°) to starboard at some point.
    let max_heading = track.iter().map(|p| p.2).fold(f64::MIN, f64::max);
    let min_heading = track.iter().map(|p| p.2).fold(f64::MAX, f64::min);
    assert!(max_heading >= 90f64.to_radians() + 40f64.to_radians() - 1e-3);
    assert!(min_heading >= 90f64.to_radians() - 1e-6, "{min_heading}");
    // It passed astern of the formation, clear by a margin (the own ship kept its path).
    assert!(
        ep.metrics().min_barycenter_obstacle > 100.0,
        "{}",
        ep.metrics().min_barycenter_obstacle
    );
    // The same encounter with a rogue target (never acts) and with a non-reactive
    // constant-velocity obstacle: identical tracks, bit for bit, and much closer.
    let (rogue, rogue_track) = run(&crossing("colregs", "compliance = \"rogue\""));
    let (cv, cv_track) = run(&crossing("constant_velocity", ""));
    assert_eq!(rogue_track, cv_track);
    assert!(!rogue.target_helm(0).unwrap().manoeuvred);
    assert_eq!(
        rogue.target_helm(0).unwrap().controller.compliance().kind(),
        ComplianceKind::Rogue
    );
    assert!(cv.target_helm(0).is_none());
    assert!(rogue.metrics().min_barycenter_obstacle < 50.0);
}

#[test]
fn a_late_target_acts_later_and_a_coaster_earlier() {
    let first_turn = |text: &str| {
        let (_, track) = run(text);
        track
            .iter()
            .position(|p| p.2 > 90f64.to_radians() + 1e-3)
            .expect("it turned")
    };
    let compliant = first_turn(&crossing("colregs", ""));
    let late = first_turn(&crossing(
        "colregs",
        "compliance = \"late\"\nlate_range = 200.0",
    ));
    let coaster = first_turn(&crossing("colregs", "ship = \"coaster\""));
    assert!(late > compliant + 100, "{late} vs {compliant}");
    assert!(coaster < compliant, "{coaster} vs {compliant}");
}

#[test]
fn reactive_episodes_are_repeatable_and_the_sampler_marks_its_targets() {
    let p = SamplerParams {
        kinds: vec!["traffic".parse().unwrap()],
        reactive_probability: 1.0,
        late_probability: 0.3,
        rogue_probability: 0.3,
        ..SamplerParams::default()
    };
    p.validate().unwrap();
    let cfg = EnvConfig::default();
    let mut kinds = [0usize; 3];
    for k in 0..20 {
        let (_, spec) = p.sample(&mut episode_rng(5, k, 0));
        for o in &spec.obstacles {
            if o.behaviour == Behaviour::Colregs {
                kinds[o.compliance.unwrap().code() as usize] += 1;
            }
        }
        let go = || {
            let mut ep = Episode::new(
                &cfg,
                &Scenario::new(&spec, &cfg).unwrap(),
                episode_rng(5, k, 0),
            );
            for _ in 0..200 {
                ep.step(&cfg, &[0.3, -0.2]);
            }
            (ep.obstacles().to_vec(), *ep.metrics())
        };
        assert_eq!(go(), go());
    }
    assert!(kinds.iter().all(|&n| n > 0), "{kinds:?}");
    // The non-reactive sampler draws the same scenarios as before reactive traffic: a
    // reactive_probability of 0 draws no number for it.
    let plain = SamplerParams::default();
    let (_, a) = plain.sample(&mut episode_rng(9, 3, 0));
    assert!(a
        .obstacles
        .iter()
        .all(|o| o.behaviour != Behaviour::Colregs && o.compliance.is_none()));
}

#[test]
fn the_targets_modes_are_exposed() {
    let text = crossing("colregs", "");
    let spec = ScenarioSpec::from_toml_str(&text, "t.toml").unwrap();
    let cfg = spec.config(&EnvConfig::default()).unwrap();
    let mut ep = Episode::new(
        &cfg,
        &Scenario::new(&spec, &cfg).unwrap(),
        episode_rng(1, 0, 0),
    );
    let mut saw = false;
    for _ in 0..200 {
        ep.step(&cfg, &[0.0, 0.0]);
        saw |= ep.target_helm(0).unwrap().controller.mode() == Mode::GiveWay;
    }
    assert!(saw);
}

fn error_of(text: &str) -> String {
    match ScenarioSpec::from_toml_str(text, "bad.toml") {
        Err(e) => e.to_string(),
        Ok(spec) => {
            let cfg = match spec.config(&EnvConfig::default()) {
                Ok(c) => c,
                Err(e) => return e.to_string(),
            };
            Scenario::new(&spec, &cfg)
                .map(|s| Episode::new(&cfg, &s, episode_rng(1, 0, 0)))
                .expect_err("an error")
                .to_string()
        }
    }
}

#[test]
fn bad_reactive_input_names_the_field_and_the_obstacle() {
    let e = error_of(&crossing("colregz", ""));
    assert!(
        e.contains("bad.toml") && e.contains("colregz") && e.contains("colregs"),
        "{e}"
    );
    let e = error_of(&crossing("colregs", "compliance = \"sometimes\""));
    assert!(e.contains("sometimes") && e.contains("late"), "{e}");
    let e = error_of(&crossing("colregs", "ship = \"tanker\""));
    assert!(e.contains("tanker") && e.contains("coaster"), "{e}");
    let e = error_of(&crossing("constant_velocity", "compliance = \"late\""));
    assert!(
        e.contains("obstacles[0].compliance") && e.contains("colregs"),
        "{e}"
    );
    let e = error_of(&crossing("colregs", "late_range = 100.0"));
    assert!(e.contains("obstacles[0].late_range"), "{e}");
    let e = error_of(&crossing(
        "colregs",
        "compliance = \"late\"\nlate_range = -1.0",
    ));
    assert!(e.contains("obstacles[0].late_range"), "{e}");
    let e = error_of(&crossing("colregs", "nomoto_t = 0.0"));
    assert!(e.contains("obstacles[0].nomoto_t"), "{e}");
    let e = error_of(&crossing("colregs", "nomoto_k = -0.1"));
    assert!(e.contains("obstacles[0].nomoto_k"), "{e}");
    // Positive but too short for the physics step.
    let e = error_of(&crossing("colregs", "nomoto_t = 0.05"));
    assert!(
        e.contains("obstacles[0].small_craft.t") && e.contains("dt"),
        "{e}"
    );
    let e = error_of(&format!(
        "{}\n[config]\ndt = 0.5\ndecision_interval = 1.0\n",
        crossing("colregs", "ship = \"small_craft\"\nnomoto_t = 0.4")
    ));
    assert!(e.contains("t") && e.contains("dt"), "{e}");
    // The presets of the config are checked at its dt.
    let mut cfg = EnvConfig::default();
    cfg.traffic.coaster.t = 0.05;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("traffic.coaster.t") && e.contains("dt"), "{e}");
    // Sampler probabilities.
    for (p, field) in [
        (
            SamplerParams {
                reactive_probability: 1.5,
                ..SamplerParams::default()
            },
            "reactive_probability",
        ),
        (
            SamplerParams {
                late_probability: -0.1,
                ..SamplerParams::default()
            },
            "late_probability",
        ),
        (
            SamplerParams {
                late_probability: 0.6,
                rogue_probability: 0.6,
                ..SamplerParams::default()
            },
            "rogue_probability",
        ),
    ] {
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
