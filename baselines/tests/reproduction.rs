//! The thesis reproduction set (design spec §8) and the policy's COLREGs behaviour, run end to end
//! through the Episode with the reference policy at the guidance level.

use colav_baselines::caa::Side;
use colav_baselines::colregs::{Action, Rule};
use colav_baselines::mode::{CaaParams, Mode};
use colav_baselines::reproduction::{run, thesis_scenarios, ReproResult};
use colav_env::config::EnvConfig;
use colav_env::episode::Collision;
use colav_env::math;

fn results() -> Vec<(ReproResult, bool, f64)> {
    let base = EnvConfig::default();
    thesis_scenarios()
        .unwrap()
        .into_iter()
        .map(|(_, spec)| {
            let cfg = spec.config(&base).unwrap();
            let params = spec.policy;
            let circles = params.circles && cfg.path.r_c > 0.0;
            (run(&base, &spec).unwrap(), circles, cfg.path.r_c)
        })
        .collect()
}

fn by_name<'a>(all: &'a [(ReproResult, bool, f64)], name: &str) -> &'a ReproResult {
    &all.iter()
        .find(|(r, _, _)| r.name == name)
        .unwrap_or_else(|| panic!("no scenario {name}"))
        .0
}

#[test]
fn every_reproduction_scenario_is_safe_returns_to_the_path_and_respects_the_circles() {
    let all = results();
    assert_eq!(all.len(), 10, "the ten scenarios of design spec §8");
    for (r, circles, r_c) in &all {
        assert_eq!(r.collision, Collision::None, "{}: collision", r.name);
        assert!(
            r.cross_track_final < 5.0,
            "{}: final cross-track {} m",
            r.name,
            r.cross_track_final
        );
        if *circles {
            assert!(
                r.min_turn_radius >= 0.9 * r_c,
                "{}: min turning radius {} m < 0.9·{r_c}",
                r.name,
                r.min_turn_radius
            );
        }
        // No chattering: the mode machine enters at most once per obstacle per encounter.
        assert!(r.max_entries <= 1, "{}: {} entries", r.name, r.max_entries);
        assert!(r.min_distance.is_finite() && r.time > 0.0);
    }
}

#[test]
fn each_thesis_colregs_class_turns_the_prescribed_way() {
    let all = results();
    let give_way = by_name(&all, "give_way");
    assert_eq!(
        (give_way.rule, give_way.action),
        (Rule::StarboardObligation, Action::Turn(Side::Starboard))
    );
    let head_on = by_name(&all, "head_on");
    assert_eq!(
        (head_on.rule, head_on.action),
        (Rule::StarboardObligation, Action::Turn(Side::Starboard))
    );
    // Overtaking with ε_overtake = 0: port (5.25).
    let overtaking = by_name(&all, "overtaking");
    assert_eq!(
        (overtaking.rule, overtaking.action),
        (Rule::Overtaking, Action::Turn(Side::Port))
    );
    // Stand-on: course and speed kept until the critical mode takes over.
    let stand_on = by_name(&all, "stand_on_critical");
    assert_eq!(
        (stand_on.rule, stand_on.action),
        (Rule::StandOn, Action::KeepCourse)
    );
    assert_eq!(stand_on.max_mode, Mode::Critical);
    let first_critical = stand_on.samples.iter().position(|s| s.mode == 2).unwrap();
    let first_ca = stand_on.samples.iter().position(|s| s.mode == 1).unwrap();
    let held: Vec<f64> = stand_on.samples[first_ca..first_critical]
        .windows(2)
        .map(|w| {
            let d = [
                w[1].barycenter[0] - w[0].barycenter[0],
                w[1].barycenter[1] - w[0].barycenter[1],
            ];
            math::atan2(d[1], d[0])
        })
        .collect();
    let spread = held.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - held.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        spread < 2f64.to_radians(),
        "stand-on course varied by {} deg",
        spread.to_degrees()
    );
    // Static obstacles dead ahead: the tie rule of 8.2.1 picks starboard.
    for name in ["ideal_static", "ros_static"] {
        let r = by_name(&all, name);
        assert_eq!(
            (r.rule, r.action),
            (Rule::StaticOnly, Action::Turn(Side::Starboard)),
            "{name}"
        );
    }
}

#[test]
fn the_chapter_9_overtaking_experiment_passes_at_a_safe_distance() {
    // It failed in the thesis because of the sign error of (5.7) (erratum E6). Safe: the closest
    // barycenter–obstacle distance exceeds the activation distance's cone margin
    // d_ca·sin(α₀) = 240·sin(π/8) ≈ 92 m.
    let all = results();
    let r = by_name(&all, "experiment_overtaking");
    assert_eq!(r.collision, Collision::None);
    assert!(
        r.min_distance > 240.0 * math::sin(std::f64::consts::PI / 8.0),
        "{} m",
        r.min_distance
    );
}

/// Runs the thesis' stand-on scenario with `stand_on_critical_time` = `t_crit` [s]; returns
/// (distance [m] and time to CPA [s] of the obstacle at the decision that escalated to the
/// critical mode, the system radius [m], the closest barycenter distance [m]).
fn stand_on_escalation(t_crit: f64) -> (f64, f64, f64, f64) {
    use colav_baselines::policy::CaaNsbPolicy;
    use colav_env::episode::{action_dim, Episode};
    use colav_env::geometry::cpa;
    let spec = thesis_scenarios()
        .unwrap()
        .into_iter()
        .map(|(_, f)| f)
        .find(|f| f.spec.name == "stand_on_critical")
        .unwrap();
    let cfg = spec.config(&EnvConfig::default()).unwrap();
    let mut params = spec.policy;
    params.stand_on_critical_time = t_crit;
    let mut ep = Episode::new(
        &cfg,
        &spec.scenario(&cfg).unwrap(),
        colav_env::episode_rng(0, 0, 0),
    );
    let mut policy = CaaNsbPolicy::with_params(params, &cfg, &ep);
    let mut a = vec![0f32; action_dim(cfg.action_level, cfg.num_vessels)];
    let mut at_escalation = None;
    while !ep.is_done() {
        let (p_b, v_b) = (ep.barycenter(), ep.barycenter_velocity());
        let o = &ep.obstacles()[0];
        let (rel_p, rel_v) = (o.position() - p_b, o.velocity() - v_b);
        let before = policy.mode();
        policy.act(&cfg, &ep, &mut a);
        if before != Mode::Critical && policy.mode() == Mode::Critical && at_escalation.is_none() {
            assert_eq!(
                before,
                Mode::CollisionAvoidance,
                "escalated from standing on"
            );
            at_escalation = Some((
                rel_p.norm(),
                cpa(&rel_p, &rel_v).tcpa,
                ep.system_radius(&cfg),
            ));
        }
        ep.step(&cfg, &a);
    }
    assert_eq!(ep.metrics().collision, Collision::None);
    let (d, tcpa, r_sys) = at_escalation.expect("the critical mode is reached");
    (d, tcpa, r_sys, ep.metrics().min_barycenter_obstacle)
}

#[test]
fn standing_on_escalates_at_the_thesis_distance_or_earlier_by_time_to_cpa() {
    let d_critical = CaaParams::default().d_critical;
    // The thesis' rule: the first decision within d_critical + R_sys (the obstacle closes
    // at about 8 m/s, so by at most ~8 m per 1 s decision).
    let (d0, _, r_sys, closest0) = stand_on_escalation(0.0);
    assert!(
        d0 <= d_critical + r_sys && d0 > d_critical + r_sys - 10.0,
        "{d0} m"
    );
    // Ours: the first decision with t_CPA ≤ 45 s (t_CPA falls by ~1 s per decision).
    let (d45, tcpa45, _, closest45) = stand_on_escalation(45.0);
    assert!(tcpa45 <= 45.0 && tcpa45 > 43.5, "{tcpa45} s");
    assert!(d45 > d0, "earlier means farther: {d45} vs {d0} m");
    assert!(closest45 > closest0, "{closest45} vs {closest0} m");
}

/// The ten scenarios run both ways (ours and the thesis' rules).
fn rows() -> Vec<colav_baselines::reproduction::ReproRow> {
    let base = EnvConfig::default();
    thesis_scenarios()
        .unwrap()
        .iter()
        .map(|(_, s)| colav_baselines::reproduction::run_row(&base, s).unwrap())
        .collect()
}

#[test]
fn docs_reproduction_md_is_not_stale() {
    let doc = colav_baselines::reproduction::document(&rows());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/reproduction.md");
    let on_disk = std::fs::read_to_string(&path).unwrap();
    assert!(
        on_disk == doc,
        "docs/reproduction.md is stale: regenerate it with `make reproduce`"
    );
}

#[test]
fn the_notes_claim_what_the_runs_show_and_the_formation_stays_intact() {
    use colav_baselines::reproduction::thesis_row;
    let cfg = EnvConfig::default();
    for row in rows() {
        let t = thesis_row(&row.ours.name).expect("a row of the set");
        assert_eq!(
            t.reported.met_by(row.thesis.min_distance),
            t.thesis_rules_meet,
            "{}: the note's claim on the thesis' rules ({} m)",
            t.name,
            row.thesis.min_distance
        );
        assert_eq!(
            t.reported.met_by(row.ours.min_distance),
            t.ours_meet,
            "{}: the note's claim on ours ({} m)",
            t.name,
            row.ours.min_distance
        );
        for r in [&row.ours, &row.thesis] {
            assert_eq!(r.collision, Collision::None, "{}", r.name);
            // Formation intact: the hulls never come closer than two hull diameters.
            assert!(
                r.inter_vessel_min > 4.0 * cfg.vessel_radius,
                "{}: vessels {} m apart",
                r.name,
                r.inter_vessel_min
            );
        }
        // Every row with a turn has an ideal bound, a real distance.
        if let Some(b) = row.thesis.ideal_bound {
            assert!(b.is_finite() && b > 0.0, "{}: ideal bound {b}", t.name);
        }
    }
}

#[test]
fn the_printed_compensation_reproduces_the_thesis_overtaking_turn() {
    use colav_baselines::caa::{compensate_with, Compensation, VisionCone, THESIS_ALPHA0};
    use colav_env::geometry::{unit, Vec2};
    // The chapter-8 overtaking case at entry: heading 45°, obstacle 300 m ahead on the path
    // at 3 m/s on the same course, inflated radius 30 m, U_b = 5 m/s. The port edge of the
    // cone is ψ = 45° − asin(30/300) − 22.5°; (5.4) compensates it by
    // +asin(3·sin(45° − ψ)/5) (towards the obstacle's course), (5.7) as printed by the same
    // angle away from the cone.
    let p_o = unit(std::f64::consts::FRAC_PI_4) * 300.0;
    let vision = VisionCone::new(&Vec2::zeros(), &p_o, 30.0, THESIS_ALPHA0);
    let v_o = unit(std::f64::consts::FRAC_PI_4) * 3.0;
    let psi = vision.edges.port();
    let gamma = math::asin(3.0 * math::sin(std::f64::consts::FRAC_PI_4 - psi) / 5.0);
    let identity = compensate_with(&vision, &v_o, 5.0, Compensation::Identity);
    let printed = compensate_with(&vision, &v_o, 5.0, Compensation::AsPrinted);
    assert!((identity.port.course - (psi + gamma)).abs() < 1e-12);
    assert!((printed.port.course - (psi - gamma)).abs() < 1e-12);
    let turn = |c: f64| (std::f64::consts::FRAC_PI_4 - c).to_degrees();
    assert!(
        (turn(identity.port.course) - 11.5).abs() < 1.0,
        "{}",
        turn(identity.port.course)
    );
    assert!(
        (turn(printed.port.course) - 44.0).abs() < 1.5,
        "{}",
        turn(printed.port.course)
    );
}

#[test]
fn an_unknown_compensation_is_an_error_naming_the_field() {
    let t: toml::Table = "compensation = \"as_printed\"".parse().unwrap();
    let e = CaaParams::from_table(&t).unwrap_err().to_string();
    assert!(
        e.contains("compensation") && e.contains("as_printed_5_7"),
        "{e}"
    );
}

#[test]
fn the_recorded_run_is_the_table_run_and_its_rows_hold_its_figures() {
    use colav_baselines::record::{columns, LEADING_COLUMNS};
    use colav_baselines::reproduction::{record_row, run_row};
    let base = EnvConfig::default();
    for (_, file) in thesis_scenarios().unwrap() {
        let (row, rec) = record_row(&base, &file, true).unwrap();
        // Keeping the rows changes nothing of the run.
        assert_eq!(row, run_row(&base, &file).unwrap(), "{}", row.ours.name);
        let m = file.spec.obstacles.len();
        let width = columns(m, 0).len();
        assert_eq!(rec.row_width(), width);
        assert_eq!(width, LEADING_COLUMNS.len() + 2 * m + 4);
        assert_eq!(rec.rows().len() % width, 0);
        let rows: Vec<&[f64]> = rec.rows().chunks(width).collect();
        // One row per physics step, the last at the end of the episode.
        assert!(rows.len() > row.ours.samples.len());
        assert_eq!(rows.last().unwrap()[0], row.ours.time);
        assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]));
        // The table's closest distance is the closest over the rows (the same states,
        // the distance computed apart: equal to rounding).
        let (xb, yb) = (LEADING_COLUMNS.len() - 3, LEADING_COLUMNS.len() - 2);
        let closest = rows
            .iter()
            .flat_map(|r| {
                (0..m).map(move |j| {
                    let o = LEADING_COLUMNS.len() + 2 * j;
                    math::hypot(r[o] - r[xb], r[o + 1] - r[yb])
                })
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            (closest - row.ours.min_distance).abs() <= 1e-9,
            "{}: {closest} vs {} m",
            row.ours.name,
            row.ours.min_distance
        );
        // The mode column is the policy's mode of each decision, its maximum the table's.
        let modes = rows.iter().map(|r| r[LEADING_COLUMNS.len() - 1] as u8);
        assert_eq!(modes.max(), Some(row.ours.max_mode.code()));
    }
}
