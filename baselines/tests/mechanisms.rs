//! Regression tests of the three mechanisms that made the reference policy collide where a
//! collision was avoidable, each stated as an invariant of the policy rather than as a
//! figure of a run:
//!
//! 1. **Re-entry while rejoining**: a new avoidance line starts where the policy is
//!    steering — its own rejoin leg at its own θ — so the path it follows is continuous
//!    across the entry (it used to jump back to the nominal path, 100–300 m away).
//! 2. **No free course**: a cone that covers every course aims at the course of the
//!    largest predicted passing distance, which turns with the geometry (it used to be
//!    absolute north whatever the encounter).
//! 3. **Frozen once avoiding**: after every decision, the avoidance line being followed
//!    is not inside the cone of the obstacles it avoids by more than the re-plan margin
//!    (it used to be planned once and kept while a manoeuvring obstacle's cone swept over
//!    it).

use colav_baselines::mode::{perceive, CaaParams, Mode};
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::rollout::sample_encounter;
use colav_baselines::trajectory::Phase;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::evaluation::Situation;
use colav_env::geometry::wrap_angle;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::Scenario;

/// Runs `seed` of `sampler` with the reference policy, calling `check` after every
/// decision with the episode and the policy.
fn run(
    sampler: &SamplerParams,
    seed: u64,
    mut check: impl FnMut(&EnvConfig, &Episode, &CaaNsbPolicy),
) {
    let cfg = EnvConfig::default();
    let enc = sample_encounter(&cfg, sampler, seed);
    let mut ep = Episode::new(&cfg, &Scenario::new(&enc.spec, &cfg).unwrap(), enc.rng);
    let mut policy = CaaNsbPolicy::new(&cfg, &ep);
    let mut action = [0f32; 2];
    while !ep.is_done() {
        policy.act(&cfg, &ep, &mut action);
        check(&cfg, &ep, &policy);
        ep.step(&cfg, &action);
    }
}

/// Traffic with manoeuvring obstacles: where second entries and re-plans happen.
fn traffic() -> SamplerParams {
    SamplerParams {
        kinds: vec![EncounterKind::Traffic],
        random_maneuver_probability: 0.8,
        ..SamplerParams::default()
    }
}

#[test]
fn a_new_avoidance_line_starts_on_the_path_being_followed() {
    let mut reentries = 0;
    for seed in 0..150 {
        let mut before: Option<(Phase, [f64; 2])> = None;
        run(&traffic(), seed, |_, ep, policy| {
            let (path, theta) = policy.trajectory().path();
            let here = path.point(theta).p;
            let phase = policy.trajectory().phase();
            if let Some((Phase::Rejoining, p)) = before {
                if phase == Phase::Avoiding {
                    reentries += 1;
                    // The decision advanced θ by one decision interval at most ~U·dt: the
                    // new line starts within a few metres of the previous path point.
                    let jump = ((here.x - p[0]).powi(2) + (here.y - p[1]).powi(2)).sqrt();
                    assert!(
                        jump < 15.0,
                        "seed {seed} t={}: the avoidance line starts {jump:.1} m from the rejoin leg",
                        ep.time()
                    );
                }
            }
            before = Some((phase, [here.x, here.y]));
        });
    }
    assert!(
        reentries >= 3,
        "only {reentries} re-entries while rejoining: the test tests nothing"
    );
}

#[test]
fn the_avoidance_line_is_never_left_inside_the_cone_it_avoids() {
    let params = CaaParams::default();
    let mut replans = 0;
    for seed in 0..150 {
        let mut previous_line: Option<f64> = None;
        let mut memory = [None; colav_env::limits::MAX_OBSTACLES];
        run(&traffic(), seed, |cfg, ep, policy| {
            let st = policy.mode_state();
            let avoiding =
                policy.trajectory().phase() == Phase::Avoiding && st.mode != Mode::PathFollowing;
            if !avoiding {
                previous_line = None;
                return;
            }
            let line = policy.trajectory().line_course();
            if let Some(p) = previous_line {
                if wrap_angle(line - p).abs() > 1e-9 {
                    replans += 1;
                }
            }
            previous_line = Some(line);
            let per = perceive(&params, cfg, ep, &mut memory);
            let cones = if st.mode == Mode::Critical {
                &per.merged_critical
            } else {
                &per.merged
            };
            let m = params.replan_margin;
            // A full cone has no outside; its edge is the best passing course (test below).
            for c in cones.as_slice().iter().filter(|c| !c.is_full()) {
                let deep = c.contains(line) && c.contains(line - m) && c.contains(line + m);
                assert!(
                    !(deep && c.members & st.trigger != 0),
                    "seed {seed} t={}: line {:.1}° inside the cone it avoids ({:.1}°, width {:.1}°)",
                    ep.time(),
                    line.to_degrees(),
                    c.edges.port().to_degrees(),
                    c.edges.width().to_degrees()
                );
            }
        });
    }
    assert!(
        replans > 10,
        "only {replans} line changes: the test tests nothing"
    );
}

#[test]
fn being_overtaken_with_no_free_course_does_not_steer_one_absolute_course() {
    // Faster vessels from astern at the critical safety angle: the cone covers every
    // course. The chosen course, relative to the path, must not depend on the path angle.
    let mut relative = Vec::new();
    for angle in [0.0, 60.0, 135.0, -100.0] {
        let sampler = SamplerParams {
            kinds: vec![Situation::BeingOvertaken.into()],
            random_path_angle: false,
            path_angle_deg: angle,
            ..SamplerParams::default()
        };
        let mut turned = None;
        run(&sampler, 7, |_, _, policy| {
            let st = policy.mode_state();
            if turned.is_none() && st.mode == Mode::Critical {
                turned = Some(wrap_angle(st.avoidance_course - f64::to_radians(angle)));
            }
        });
        relative.push(turned.expect("the encounter reaches the critical mode"));
    }
    for r in &relative {
        assert!(
            wrap_angle(r - relative[0]).abs() < 1e-6,
            "relative courses differ with the path angle: {relative:?}"
        );
    }
}
