//! Hand-built encounters for the referee's Rule 17 window, Rule 17(c), the system-circle
//! ranges, the overtaking threshold, validation and threshold scaling
//! (`colav_env::evaluation`). Every trajectory is straight lines and constant-rate arcs
//! constructed here; no number comes from a policy run.

use colav_env::config::EnvConfig;
use colav_env::evaluation::ColregsEvalParams;
use colav_env::evaluation::{EncounterEvaluator, EvaluatorParams, Situation, Verdict};
use colav_env::geometry::Vec2;

use crate::common::ship::*;

/// System radius of the 40 m formation [m]: 20 m half-width + 5 m hull.
const R_SYS: f64 = 25.0;

/// (own ship, range from own system circle) → (course, speed).
type Pilot = Box<dyn FnMut(&Ship, f64) -> (f64, f64)>;

fn keep(ship: &Ship) -> Pilot {
    let (c, u) = (ship.course, ship.speed);
    Box::new(move |_, _| (c, u))
}

/// Keeps course and speed until the system-circle range first falls to `range`, then
/// changes course by `dchi_deg` (starboard > 0) at the same speed.
fn turn_at(ship: &Ship, range: f64, dchi_deg: f64) -> Pilot {
    let (c, u) = (ship.course, ship.speed);
    let mut armed = false;
    Box::new(move |_, r| {
        armed |= r <= range;
        (if armed { c + deg(dchi_deg) } else { c }, u)
    })
}

/// Runs both vessels for `t_end` s with own system radius `r_sys`; the evaluator starts
/// when the system-circle range first falls to `colregs.range`.
fn run(
    params: &EvaluatorParams,
    r_sys: f64,
    (mut own, mut own_pilot): (Ship, Pilot),
    (mut other, mut other_pilot): (Ship, Pilot),
    t_end: f64,
) -> Verdict {
    let colregs = ColregsEvalParams::default();
    let mut ev = EncounterEvaluator::default();
    for k in 0..=(t_end / DT).round() as usize {
        let t = k as f64 * DT;
        let range = (other.p - own.p).norm() - r_sys;
        if !ev.is_started() && range <= colregs.range {
            ev = EncounterEvaluator::start(
                params,
                &colregs,
                r_sys,
                t,
                &own.p,
                &own.v(),
                &other.p,
                &other.v(),
            )
            .with_collision_range(5.0);
        } else {
            ev.update(params, t, &own.p, &own.v(), &other.p, &other.v());
        }
        let (c, u) = own_pilot(&own, range);
        let (c_o, u_o) = other_pilot(&other, range);
        own.step(c, u);
        other.step(c_o, u_o);
    }
    ev.verdict(params)
}

fn own() -> Ship {
    Ship::new(0.0, 0.0, 0.0, 5.0)
}

/// A give-way vessel crossing from own port side on a collision course at `speed` [m/s]:
/// both reach (600, 0) at t = 120 s.
fn from_port(speed: f64) -> Ship {
    Ship::new(600.0, -120.0 * speed, 90.0, speed)
}

fn stand_on(own_pilot: Pilot, other: Ship, other_pilot: Pilot) -> Verdict {
    let v = run(
        &EvaluatorParams::default(),
        R_SYS,
        (own(), own_pilot),
        (other, other_pilot),
        200.0,
    );
    assert_eq!(v.situation, Situation::CrossingStandOn, "{v:?}");
    assert!(v.risk, "{v:?}");
    v
}

// ---- Rule 17(a)(ii): the window by range and by time ----

#[test]
fn stand_on_acting_after_the_give_way_vessel_failed_to_act_is_lawful() {
    // The give-way vessel (3 m/s, closing at 5.8 m/s) never acts; own ship turns 60° to
    // starboard at 200 m: inside the window, outside the 150 m of 17(b). The window
    // opened 45 s before the CPA, 262 m from the barycenter (237 m from the circle), just
    // before the 225 m window range.
    let other = from_port(3.0);
    let v = stand_on(turn_at(&own(), 200.0, 60.0), other, keep(&other));
    let w = v.stand_on_window_range.expect("the window opened");
    let by_time = 45.0 * 34f64.sqrt() - R_SYS;
    assert!((w - by_time).abs() < 1.0, "{w} vs {by_time}: {v:?}");
    assert!(!v.give_way_apparent && v.course_change > deg(55.0), "{v:?}");
    assert!(v.stand_on_course_change < deg(1.0), "{v:?}");
    assert!(!v.violation && v.rule_score == 1.0, "{v:?}");
}

#[test]
fn stand_on_acting_before_the_give_way_vessel_is_due_is_a_violation() {
    // Same encounter, own ship turns at 320 m: the give-way vessel is 59 s from the CPA
    // and outside the window range, so it may still act (17(a)(i)).
    let other = from_port(3.0);
    let v = stand_on(turn_at(&own(), 320.0, 60.0), other, keep(&other));
    assert!(v.stand_on_course_change >= deg(15.0), "{v:?}");
    assert!(
        v.stand_on_not_kept && v.violation && v.rule_score == 0.0,
        "{v:?}"
    );
}

#[test]
fn a_fast_closer_opens_the_window_earlier_by_time_to_cpa() {
    // The give-way vessel at 7 m/s closes at 8.6 m/s: 45 s before the CPA it is 387 m
    // from the barycenter (362 m from the system circle), so the window opens there and
    // the same 320 m turn that breaches against a slow closer is lawful.
    let other = from_port(7.0);
    let v = stand_on(turn_at(&own(), 320.0, 60.0), other, keep(&other));
    let w = v.stand_on_window_range.expect("the window opened");
    let expected = 45.0 * (25.0f64 + 49.0).sqrt() - R_SYS;
    assert!(
        (w - expected).abs() < 2.0 && w > 300.0,
        "{w} vs {expected}: {v:?}"
    );
    assert!(!v.violation && v.rule_score == 1.0, "{v:?}");
}

#[test]
fn stand_on_must_keep_on_while_the_give_way_vessel_acts_appropriately() {
    // The give-way vessel (5 m/s) turns 90° to starboard at 440 m and passes astern; own
    // ship turns anyway at 330 m, less than 45 s before the CPA predicted then: no window
    // (the other's action is apparent), so it is a 17(a)(i) breach.
    let other = from_port(5.0);
    let v = stand_on(
        turn_at(&own(), 330.0, 60.0),
        other,
        turn_at(&other, 440.0, 90.0),
    );
    assert!(v.give_way_apparent, "{v:?}");
    assert!(v.stand_on_window_range.is_none(), "{v:?}");
    assert!(v.stand_on_not_kept && v.violation, "{v:?}");
    // Keeping course and speed instead is compliant and safe.
    let v = stand_on(keep(&own()), other, turn_at(&other, 440.0, 90.0));
    assert!(
        !v.violation && v.rule_score == 1.0 && v.r_min > 150.0,
        "{v:?}"
    );
}

#[test]
fn small_stand_on_changes_are_soft_not_violations() {
    // A 12° change before the window: above the 10° tolerance, below the apparent 15°.
    let other = from_port(3.0);
    let v = stand_on(turn_at(&own(), 320.0, 12.0), other, keep(&other));
    assert!(!v.stand_on_not_kept && !v.violation, "{v:?}");
    assert!((v.rule_score - (1.0 - 2.0 / 5.0)).abs() < 1e-3, "{v:?}");
}

#[test]
fn being_overtaken_the_window_follows_the_same_rule() {
    // The overtaking vessel comes up from astern at 7 m/s, 20 m to starboard, and never
    // alters; closing at 2 m/s the window opens by range (225 m, 125 s before the CPA).
    let other = Ship::new(-320.0, 20.0, 0.0, 7.0);
    let run_it = |at: f64| {
        run(
            &EvaluatorParams::default(),
            R_SYS,
            (own(), turn_at(&own(), at, -40.0)),
            (other, keep(&other)),
            200.0,
        )
    };
    let v = run_it(200.0);
    assert_eq!(v.situation, Situation::BeingOvertaken, "{v:?}");
    let w = v.stand_on_window_range.expect("the window opened");
    assert!(v.risk && (224.0..=225.0).contains(&w), "{v:?}");
    assert!(!v.violation && v.rule_score == 1.0, "{v:?}");
    // Turning away at 280 m, while the overtaking vessel still has 140 s to act, breaches.
    let v = run_it(280.0);
    assert!(v.stand_on_not_kept && v.violation, "{v:?}");
    // Rule 17(c) is for crossings only: that port turn is no port-turn breach.
    assert!(!v.stand_on_port_turn);
}

// ---- Rule 17(c) ----

#[test]
fn stand_on_acting_under_17a_ii_must_not_turn_to_port_for_a_vessel_on_its_port_side() {
    let other = from_port(3.0);
    // Port turn at 200 m (window open, 17(a)(ii)): breach.
    let v = stand_on(turn_at(&own(), 200.0, -40.0), other, keep(&other));
    assert!(v.stand_on_window_range.is_some(), "{v:?}");
    // Counted while the other is on the port side (here until it crosses ahead).
    assert!(v.stand_on_port_course_change > deg(15.0), "{v:?}");
    assert!(
        v.stand_on_port_turn && v.violation && !v.stand_on_not_kept,
        "{v:?}"
    );
    assert!((v.rule_score - 0.3).abs() < 1e-12, "{v:?}");
    // Starboard turn at the same range: compliant (the first test of this file).
    let v = stand_on(turn_at(&own(), 200.0, 40.0), other, keep(&other));
    assert!(!v.stand_on_port_turn && !v.violation, "{v:?}");
    // Port turn only inside 150 m, in extremis (17(b)): whatever best aids is allowed.
    let v = stand_on(turn_at(&own(), 140.0, -40.0), other, keep(&other));
    assert!(v.stand_on_port_course_change < deg(1.0), "{v:?}");
    assert!(!v.stand_on_port_turn && !v.violation, "{v:?}");
}

#[test]
fn port_turn_tolerance_is_a_parameter() {
    let other = from_port(3.0);
    let params = EvaluatorParams {
        stand_on_port_turn_tolerance: deg(12.0),
        ..EvaluatorParams::default()
    };
    let v = run(
        &params,
        R_SYS,
        (own(), turn_at(&own(), 200.0, -10.0)),
        (other, keep(&other)),
        200.0,
    );
    assert!(v.stand_on_port_course_change > deg(9.0), "{v:?}");
    assert!(!v.stand_on_port_turn && !v.violation, "{v:?}");
    let v = stand_on(turn_at(&own(), 200.0, -10.0), other, keep(&other));
    assert!(v.stand_on_port_turn && v.violation, "{v:?}");
}

// ---- One geometry: ranges from the system circle ----

/// Straight lines: own ship north at 5 m/s from the origin, the other west at 5 m/s from
/// (600 + a, 600), so the centre DCPA is a/√2.
fn straight(r_sys: f64, a: f64) -> Verdict {
    let params = EvaluatorParams::default();
    let (v, v_o) = (Vec2::new(5.0, 0.0), Vec2::new(0.0, -5.0));
    let o0 = Vec2::new(600.0 + a, 600.0);
    let mut ev = EncounterEvaluator::start_as(
        &params,
        Situation::CrossingGiveWay,
        r_sys,
        0.0,
        &Vec2::zeros(),
        &v,
        &o0,
        &v_o,
    )
    .with_collision_range(5.0);
    for k in 1..=2000 {
        let t = k as f64 * DT;
        ev.update(&params, t, &(v * t), &v, &(o0 + v_o * t), &v_o);
    }
    ev.verdict(&params)
}

#[test]
fn every_range_counts_from_the_system_circle() {
    // Centre DCPA 160 m: clear of r_safe = 150 m for a point, 135 m (risk) for the
    // formation's circle.
    let a = 160.0 * 2f64.sqrt();
    let (point, formation) = (straight(0.0, a), straight(R_SYS, a));
    assert!(
        !point.risk && (point.dcpa_start - 160.0).abs() < 1e-6,
        "{point:?}"
    );
    assert!(formation.risk && (formation.dcpa_start - 135.0).abs() < 1e-6);
    assert!((point.r_min - formation.r_min - R_SYS).abs() < 1e-9);
    assert_eq!(formation.system_radius, R_SYS);
    // Centre CPA 28 m: the obstacle (R_o = 5 m) touches the formation's circle, not a
    // point's.
    let a = 28.0 * 2f64.sqrt();
    let (point, formation) = (straight(0.0, a), straight(R_SYS, a));
    assert!(
        !point.collision && point.near_miss == (28.0 < 25.0),
        "{point:?}"
    );
    assert!(
        formation.collision && formation.safety_score == 0.0,
        "{formation:?}"
    );
}

#[test]
fn a_give_way_turn_at_the_action_range_is_timed_from_the_system_circle() {
    // The give-way turn begins at 240 m from the barycenter: 215 m from the formation's
    // circle (late, inside the 225 m action range), 240 m for a point (in time).
    let other = Ship::new(600.0, 600.0, -90.0, 5.0);
    let go = |r_sys: f64| {
        run(
            &EvaluatorParams::default(),
            r_sys,
            (
                own(),
                Box::new({
                    let mut armed = false;
                    move |_: &Ship, r: f64| {
                        armed |= r + r_sys <= 240.0;
                        (if armed { deg(60.0) } else { 0.0 }, 5.0)
                    }
                }),
            ),
            (other, keep(&other)),
            250.0,
        )
    };
    let (point, formation) = (go(0.0), go(R_SYS));
    assert_eq!(formation.situation, Situation::CrossingGiveWay);
    assert!(point.manoeuvre_apparent && !point.late, "{point:?}");
    let onset = formation.manoeuvre_range.unwrap();
    assert!((onset - (point.manoeuvre_range.unwrap() - R_SYS)).abs() < 1e-9);
    assert!(formation.late && formation.violation, "{formation:?}");
}

// ---- Overtaking ----

fn overtake(params: &EvaluatorParams, dchi_deg: f64) -> Verdict {
    let slow = Ship::new(400.0, 0.0, 0.0, 2.0);
    let v = run(
        params,
        R_SYS,
        (own(), turn_at(&own(), 360.0, dchi_deg)),
        (slow, keep(&slow)),
        300.0,
    );
    assert_eq!(v.situation, Situation::Overtaking, "{v:?}");
    v
}

#[test]
fn a_right_sized_overtaking_turn_is_apparent_and_a_token_one_is_not() {
    let p = EvaluatorParams::default();
    // 12°: the relative track turns by about 20°, passing well clear — compliant.
    let v = overtake(&p, 12.0);
    assert!(
        v.manoeuvre_apparent && !v.violation && !v.overtake_too_close,
        "{v:?}"
    );
    // With the ships' 15° it would have been called non-apparent.
    let strict = EvaluatorParams {
        apparent_course_change_overtaking: deg(15.0),
        ..p
    };
    assert!(overtake(&strict, 12.0).not_apparent);
    // 6° to port: detectable, not apparent — a breach of Rule 8(b).
    let v = overtake(&p, -6.0);
    assert!(
        v.manoeuvre_range.is_some() && !v.manoeuvre_apparent,
        "{v:?}"
    );
    assert!(v.not_apparent && v.violation, "{v:?}");
}

// ---- Validation ----

fn err(p: EvaluatorParams) -> String {
    p.validate_within(&ColregsEvalParams::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn thresholds_out_of_order_are_errors_that_name_the_fields() {
    let d = EvaluatorParams::default();
    d.validate_within(&ColregsEvalParams::default()).unwrap();
    let cases: [(EvaluatorParams, &[&str]); 9] = [
        (
            EvaluatorParams {
                r_collision: 30.0,
                ..d
            },
            &["evaluator.r_collision", "evaluator.r_near_miss"],
        ),
        (
            EvaluatorParams {
                r_near_miss: 150.0,
                ..d
            },
            &["evaluator.r_near_miss", "evaluator.r_safe"],
        ),
        (
            EvaluatorParams {
                stand_on_window_range: 140.0,
                ..d
            },
            &[
                "evaluator.critical_range",
                "evaluator.stand_on_window_range",
            ],
        ),
        (
            EvaluatorParams {
                stand_on_window_range: 480.0,
                ..d
            },
            &["evaluator.stand_on_window_range", "colregs.range"],
        ),
        (
            EvaluatorParams {
                crossing_ahead_range: 600.0,
                ..d
            },
            &["evaluator.crossing_ahead_range", "colregs.range"],
        ),
        (
            EvaluatorParams {
                stand_on_window_time: -1.0,
                ..d
            },
            &["evaluator.stand_on_window_time", "[0, 3600]"],
        ),
        (
            EvaluatorParams {
                stand_on_port_turn_tolerance: -0.01,
                ..d
            },
            &["evaluator.stand_on_port_turn_tolerance"],
        ),
        (
            EvaluatorParams {
                stand_on_port_turn_tolerance: deg(20.0),
                ..d
            },
            &[
                "evaluator.stand_on_port_turn_tolerance",
                "evaluator.apparent_course_change",
            ],
        ),
        (
            EvaluatorParams {
                apparent_course_change_overtaking: deg(2.0),
                ..d
            },
            &[
                "evaluator.detectable_course_change",
                "evaluator.apparent_course_change_overtaking",
            ],
        ),
    ];
    for (p, names) in cases {
        let e = err(p);
        for n in names {
            assert!(e.contains(n), "{e:?} should name {n}");
        }
    }
}

#[test]
fn env_config_validate_checks_the_evaluator() {
    let c = EnvConfig::default();
    let t: toml::Table = toml::from_str("[evaluator]\nr_near_miss = 200.0\n").unwrap();
    let e = c.with_overrides(&t).unwrap_err().to_string();
    assert!(
        e.contains("evaluator.r_near_miss") && e.contains("evaluator.r_safe"),
        "{e}"
    );
    let t: toml::Table = toml::from_str("[colregs]\nrange = 200.0\n").unwrap();
    let e = c.with_overrides(&t).unwrap_err().to_string();
    assert!(
        e.contains("colregs.range") && e.contains("evaluator."),
        "{e}"
    );
    let t: toml::Table = toml::from_str("[colregs]\nrange = -1.0\n").unwrap();
    let e = c.with_overrides(&t).unwrap_err().to_string();
    assert!(e.contains("colregs.range"), "{e}");
}

// ---- Scaling for the sensitivity table ----

#[test]
fn scaled_multiplies_the_judgement_thresholds_only() {
    let d = EvaluatorParams::default();
    assert_eq!(d.scaled(1.0), d);
    let s = d.scaled(1.2);
    for (a, b) in [
        (s.r_near_miss, d.r_near_miss),
        (s.r_safe, d.r_safe),
        (s.action_range, d.action_range),
        (s.critical_range, d.critical_range),
        (s.stand_on_window_range, d.stand_on_window_range),
        (s.stand_on_window_time, d.stand_on_window_time),
        (s.crossing_ahead_range, d.crossing_ahead_range),
        (s.overtake_clearance, d.overtake_clearance),
        (s.apparent_course_change, d.apparent_course_change),
        (
            s.apparent_course_change_overtaking,
            d.apparent_course_change_overtaking,
        ),
        (s.apparent_speed_change, d.apparent_speed_change),
        (s.detectable_course_change, d.detectable_course_change),
        (s.detectable_speed_change, d.detectable_speed_change),
        (s.stand_on_course_tolerance, d.stand_on_course_tolerance),
        (s.stand_on_speed_tolerance, d.stand_on_speed_tolerance),
        (
            s.stand_on_port_turn_tolerance,
            d.stand_on_port_turn_tolerance,
        ),
    ] {
        assert!((a - 1.2 * b).abs() < 1e-12 * b.max(1.0), "{a} vs {b}");
    }
    // Physical contact range and weights are not judgement thresholds.
    let unscaled = EvaluatorParams {
        r_collision: s.r_collision,
        gamma_near_miss: s.gamma_near_miss,
        gamma_collision: s.gamma_collision,
        not_apparent_penalty: s.not_apparent_penalty,
        gamma_ahead_crossing: s.gamma_ahead_crossing,
        gamma_ahead_overtaking: s.gamma_ahead_overtaking,
        gamma_non_starboard: s.gamma_non_starboard,
        gamma_delay_head_on: s.gamma_delay_head_on,
        gamma_port_to_port: s.gamma_port_to_port,
        gamma_stand_on_port_turn: s.gamma_stand_on_port_turn,
        overtake_either_side: s.overtake_either_side,
        ..d
    };
    assert_eq!(unscaled, d);
    // The sensitivity factors give valid configurations with the default classifier.
    for f in [0.8, 1.0, 1.2] {
        let cfg = EnvConfig {
            evaluator: d.scaled(f),
            ..EnvConfig::default()
        };
        cfg.validate().unwrap();
    }
}
