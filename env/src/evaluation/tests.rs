//! The referee on hand-built trajectories — straight lines and constant-rate arcs of the
//! test vessel — one test per rule: each compliant and each breaching manoeuvre gets the
//! verdict the [`evaluation`](super) doc specifies.

/// The hand-built test vessel, shared with `env/tests/referee.rs`.
#[path = "../../tests/common/ship.rs"]
mod test_ship;

use super::*;
use crate::evaluation::ColregsEvalParams;
use crate::geometry::{unit, wrap_angle, Vec2};
use crate::math;
use test_ship::*;

// ---- Hand-built trajectories: straight lines and constant-rate arcs, dt = 0.1 s. ----

/// A pilot: (own ship, the other, range) → (course, speed) commands.
type Pilot = Box<dyn FnMut(&Ship, &Ship, f64) -> (f64, f64)>;

/// Keeps the initial course and speed.
fn keep(ship: &Ship) -> Pilot {
    let (c, u) = (ship.course, ship.speed);
    Box::new(move |_, _, _| (c, u))
}

/// Keeps course and speed until the range first falls to `range`, then changes course
/// by `dchi_deg` (starboard > 0) and speed to `speed`.
fn act_at(ship: &Ship, range: f64, dchi_deg: f64, speed: f64) -> Pilot {
    let (c, u) = (ship.course, ship.speed);
    let mut armed = false;
    Box::new(move |_, _, r| {
        armed |= r <= range;
        if armed {
            (c + deg(dchi_deg), speed)
        } else {
            (c, u)
        }
    })
}

/// Runs own ship (a point: R_sys = 0, so ranges are centre distances) and the other
/// for `t_end` seconds; the evaluator starts when the range first falls to the default
/// `colregs.range` (475 m). Pilots see the centre distance.
fn run(own: Ship, other: Ship, own_pilot: Pilot, other_pilot: Pilot, t_end: f64) -> Verdict {
    run_with(0.0, own, other, own_pilot, other_pilot, t_end)
}

/// [`run`] with own system radius `r_sys` [m].
fn run_with(
    r_sys: f64,
    mut own: Ship,
    mut other: Ship,
    mut own_pilot: Pilot,
    mut other_pilot: Pilot,
    t_end: f64,
) -> Verdict {
    let (params, colregs) = (EvaluatorParams::default(), ColregsEvalParams::default());
    let mut ev = EncounterEvaluator::default();
    let steps = (t_end / DT).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * DT;
        let range = (other.p - own.p).norm();
        if !ev.is_started() && range - r_sys <= colregs.range {
            ev = EncounterEvaluator::start(
                &params,
                &colregs,
                r_sys,
                t,
                &own.p,
                &own.v(),
                &other.p,
                &other.v(),
            );
        } else {
            ev.update(&params, t, &own.p, &own.v(), &other.p, &other.v());
        }
        let (c, u) = own_pilot(&own, &other, range);
        let (c_o, u_o) = other_pilot(&other, &own, range);
        own.step(c, u);
        other.step(c_o, u_o);
    }
    ev.verdict(&params)
}

fn own() -> Ship {
    Ship::new(0.0, 0.0, 0.0, 5.0)
}

/// Crossing from starboard on a collision course: both reach (600, 0) at t = 120 s.
fn give_way_other() -> Ship {
    Ship::new(600.0, 600.0, -90.0, 5.0)
}

/// Crossing from port on a collision course.
fn stand_on_other() -> Ship {
    Ship::new(600.0, -600.0, 90.0, 5.0)
}

/// Reciprocal course, 10 m to port.
fn head_on_other() -> Ship {
    Ship::new(1000.0, -10.0, 180.0, 5.0)
}

fn no_breach(v: &Verdict) -> bool {
    !(v.not_apparent
        || v.late
        || v.port_turn
        || v.crossed_ahead
        || v.starboard_to_starboard
        || v.stand_on_not_kept
        || v.stand_on_port_turn)
}

#[test]
fn give_way_starboard_turn_in_time_passing_astern_is_compliant() {
    let o = own();
    let v = run(
        o,
        give_way_other(),
        act_at(&o, 450.0, 60.0, 5.0),
        keep(&give_way_other()),
        250.0,
    );
    assert_eq!(v.situation, Situation::CrossingGiveWay);
    assert!(
        v.risk && v.manoeuvre_required && v.manoeuvre_apparent,
        "{v:?}"
    );
    assert!(v.manoeuvre_range.unwrap() >= 300.0, "{v:?}");
    assert!(
        v.bow_crossing_range.is_none() && v.port_course_change < deg(1.0),
        "{v:?}"
    );
    assert!(!v.violation && no_breach(&v), "{v:?}");
    assert!(v.r_min >= 150.0 && v.score > 0.95 && v.cpa_passed, "{v:?}");
}

#[test]
fn give_way_port_turn_is_a_violation() {
    let o = own();
    let v = run(
        o,
        give_way_other(),
        act_at(&o, 450.0, -60.0, 5.0),
        keep(&give_way_other()),
        250.0,
    );
    assert_eq!(v.situation, Situation::CrossingGiveWay);
    assert!(v.violation && v.port_turn && v.not_apparent, "{v:?}");
    assert!(v.port_course_change > deg(55.0), "{v:?}");
    assert!(v.rule_score < 0.3, "{v:?}");
}

#[test]
fn give_way_speeding_up_to_cross_ahead_is_a_violation() {
    // No course change; own ship speeds up to 9 m/s and crosses the other's bow.
    let o = own();
    let v = run(
        o,
        give_way_other(),
        act_at(&o, 450.0, 0.0, 9.0),
        keep(&give_way_other()),
        250.0,
    );
    assert_eq!(v.situation, Situation::CrossingGiveWay);
    assert!(v.crossed_ahead && v.violation, "{v:?}");
    let r = v.bow_crossing_range.unwrap();
    assert!(r <= 300.0 && r > 100.0, "{v:?}");
    // A speed increase is no give-way manoeuvre either.
    assert!(v.not_apparent && v.manoeuvre_range.is_none() && v.p_delay == 1.0);
    assert_eq!(v.rule_score, 0.0);
    // Keeping clear astern instead (the compliant test) never crosses the bow line.
}

#[test]
fn give_way_turn_inside_action_range_is_late() {
    let o = own();
    let v = run(
        o,
        give_way_other(),
        act_at(&o, 220.0, 60.0, 5.0),
        keep(&give_way_other()),
        250.0,
    );
    assert!(v.manoeuvre_apparent && v.late && v.violation, "{v:?}");
    assert!(
        v.p_delay > 0.0 && v.manoeuvre_range.unwrap() < 300.0,
        "{v:?}"
    );
}

#[test]
fn head_on_port_to_port_after_starboard_turn_is_compliant() {
    let o = own();
    let v = run(
        o,
        head_on_other(),
        act_at(&o, 450.0, 40.0, 5.0),
        keep(&head_on_other()),
        150.0,
    );
    assert_eq!(v.situation, Situation::HeadOn);
    assert!(v.bearing_at_cpa < 0.0 && v.aspect_at_cpa < 0.0, "{v:?}");
    assert!(!v.violation && no_breach(&v), "{v:?}");
    assert!(v.score > 0.9, "{v:?}");
}

#[test]
fn head_on_starboard_to_starboard_after_port_turn_is_a_violation() {
    let o = own();
    let v = run(
        o,
        head_on_other(),
        act_at(&o, 450.0, -40.0, 5.0),
        keep(&head_on_other()),
        150.0,
    );
    assert_eq!(v.situation, Situation::HeadOn);
    assert!(v.bearing_at_cpa > 0.0, "{v:?}");
    assert!(
        v.violation && v.starboard_to_starboard && v.port_turn,
        "{v:?}"
    );
    assert!(v.rule_score < 0.2, "{v:?}");
}

#[test]
fn head_on_speed_reduction_alone_is_not_a_starboard_manoeuvre() {
    let o = own();
    let v = run(
        o,
        head_on_other(),
        act_at(&o, 450.0, 0.0, 1.0),
        keep(&head_on_other()),
        150.0,
    );
    assert!(
        v.speed_reduction > 3.5 && v.not_apparent && v.violation,
        "{v:?}"
    );
}

#[test]
fn stand_on_keeping_course_and_speed_is_compliant() {
    // The give-way vessel turns to starboard and passes astern of own ship.
    let so = stand_on_other();
    let v = run(
        own(),
        so,
        keep(&own()),
        act_at(&so, 450.0, 90.0, 5.0),
        250.0,
    );
    assert_eq!(v.situation, Situation::CrossingStandOn);
    assert!(v.risk && !v.manoeuvre_required, "{v:?}");
    assert!(v.stand_on_course_change < 1e-9 && v.stand_on_speed_change < 1e-9);
    assert!(
        !v.violation && v.rule_score == 1.0 && v.score > 0.95,
        "{v:?}"
    );
}

#[test]
fn stand_on_turning_early_is_a_violation() {
    let o = own();
    let v = run(
        o,
        stand_on_other(),
        act_at(&o, 400.0, 30.0, 5.0),
        keep(&stand_on_other()),
        250.0,
    );
    assert_eq!(v.situation, Situation::CrossingStandOn);
    assert!(v.violation && v.stand_on_not_kept, "{v:?}");
    assert!(
        v.stand_on_course_change > deg(25.0) && v.rule_score < 1e-9,
        "{v:?}"
    );
}

#[test]
fn stand_on_slowing_early_is_a_violation() {
    let o = own();
    let v = run(
        o,
        stand_on_other(),
        act_at(&o, 400.0, 0.0, 2.0),
        keep(&stand_on_other()),
        250.0,
    );
    assert!(
        v.violation && v.stand_on_not_kept && v.stand_on_speed_change > 2.5,
        "{v:?}"
    );
}

#[test]
fn stand_on_acting_inside_the_critical_range_is_allowed() {
    // The give-way vessel does nothing; own ship acts (Rule 17(b)) only inside 150 m.
    let o = own();
    let v = run(
        o,
        stand_on_other(),
        act_at(&o, 140.0, 90.0, 5.0),
        keep(&stand_on_other()),
        250.0,
    );
    assert_eq!(v.situation, Situation::CrossingStandOn);
    assert!(v.course_change > deg(60.0), "{v:?}");
    assert!(v.stand_on_course_change < deg(1.0), "{v:?}");
    assert!(!v.violation && v.rule_score == 1.0, "{v:?}");
    // Safety still counts: score = safety.
    assert!((v.score - v.safety_score).abs() < 1e-12);
}

#[test]
fn being_overtaken_and_keeping_course_is_compliant_but_may_be_unsafe() {
    let other = Ship::new(-300.0, 20.0, 0.0, 7.0);
    let v = run(own(), other, keep(&own()), keep(&other), 200.0);
    assert_eq!(v.situation, Situation::BeingOvertaken);
    assert!(!v.violation && v.rule_score == 1.0, "{v:?}");
    assert!(
        v.near_miss && !v.collision && (v.r_min - 20.0).abs() < 0.5,
        "{v:?}"
    );
}

/// Slow vessel 400 m ahead on the same course.
fn overtaken() -> Ship {
    Ship::new(400.0, 0.0, 0.0, 2.0)
}

#[test]
fn overtaking_well_clear_is_compliant() {
    let o = own();
    let v = run(
        o,
        overtaken(),
        act_at(&o, 390.0, 30.0, 5.0),
        keep(&overtaken()),
        300.0,
    );
    assert_eq!(v.situation, Situation::Overtaking);
    assert!(v.manoeuvre_apparent && v.r_min > 150.0, "{v:?}");
    assert!(!v.violation && no_breach(&v) && v.score > 0.95, "{v:?}");
    // To port is as good (Rule 13 names no side).
    let v = run(
        o,
        overtaken(),
        act_at(&o, 390.0, -30.0, 5.0),
        keep(&overtaken()),
        300.0,
    );
    assert!(!v.violation && v.score > 0.95, "{v:?}");
}

#[test]
fn overtaking_too_close_costs_clearance_but_is_no_violation() {
    // An apparent 20° turn in time, but own ship turns back once 40 m to the side:
    // closer than `overtake_clearance` (75 m), a soft penalty only (Rule 13 asks to
    // keep out of the way, which this does; the safety score grades the distance).
    let mut armed = false;
    let pilot: Pilot = Box::new(move |s, _, r| {
        armed |= r <= 390.0;
        if armed && s.p.y < 40.0 {
            (deg(20.0), 5.0)
        } else {
            (0.0, 5.0)
        }
    });
    let v = run(own(), overtaken(), pilot, keep(&overtaken()), 300.0);
    assert_eq!(v.situation, Situation::Overtaking);
    assert!(v.manoeuvre_apparent && !v.late && !v.crossed_ahead, "{v:?}");
    assert!(v.r_min < 50.0 && v.r_min > 35.0 && !v.near_miss, "{v:?}");
    assert!(v.overtake_too_close && !v.violation, "{v:?}");
    let p_clear = (75.0 - v.r_min) / (75.0 - 25.0);
    assert!((v.rule_score - (1.0 - p_clear)).abs() < 1e-9, "{v:?}");
}

#[test]
fn collision_and_near_miss_safety() {
    let p = EvaluatorParams::default();
    // No manoeuvre, exact collision course.
    let v = run(
        own(),
        give_way_other(),
        keep(&own()),
        keep(&give_way_other()),
        150.0,
    );
    assert!(v.collision && v.near_miss && v.r_min < 1.0, "{v:?}");
    assert!(v.safety_score == 0.0 && v.score == 0.0);
    assert!(v.violation && v.not_apparent && v.p_delay == 1.0, "{v:?}");
    // The other 30 m further north: it passes ahead at 30/√2 m.
    let other = Ship::new(630.0, 600.0, -90.0, 5.0);
    let v = run(own(), other, keep(&own()), keep(&other), 150.0);
    assert!(v.near_miss && !v.collision, "{v:?}");
    assert!((v.r_min - 30.0 / 2f64.sqrt()).abs() < 0.1, "{v:?}");
    let expected = 1.0 - 0.4 - 0.6 * (25.0 - v.r_min) / 20.0;
    assert!((v.safety_score - expected).abs() < 1e-9, "{v:?}");
    assert!((v.safety_score - safety_score(v.r_min, p.r_collision, &p)).abs() < 1e-12);
    // A caller's radii sum above r_min turns the near miss into a collision.
    let v = {
        let params = EvaluatorParams::default();
        let (a, b) = (own(), other);
        let mut ev = EncounterEvaluator::start_as(
            &params,
            Situation::CrossingGiveWay,
            0.0,
            0.0,
            &a.p,
            &a.v(),
            &b.p,
            &b.v(),
        )
        .with_collision_range(30.0);
        for k in 1..=1500 {
            let t = k as f64 * DT;
            let (pa, pb) = (a.p + a.v() * t, b.p + b.v() * t);
            ev.update(&params, t, &pa, &a.v(), &pb, &b.v());
        }
        ev.verdict(&params)
    };
    assert!(v.collision && v.safety_score == 0.0, "{v:?}");
}

#[test]
fn static_obstacle_is_judged_on_safety_only() {
    let p = EvaluatorParams::default();
    for east in [80.0, -80.0] {
        let rock = Ship::new(600.0, east, 0.0, 0.0);
        let v = run(own(), rock, keep(&own()), keep(&rock), 200.0);
        assert_eq!(v.situation, Situation::Static);
        assert!(!v.violation && v.rule_score == 1.0, "{v:?}");
        assert!((v.r_min - 80.0).abs() < 1e-6, "{v:?}");
        assert!((v.safety_score - (1.0 - 0.4 * 70.0 / 125.0)).abs() < 1e-9);
        assert!((v.score - v.safety_score).abs() < 1e-12);
        assert!(v.bow_crossing_range.is_none());
    }
    // Turning towards it to port is no rule breach either: only safety suffers.
    let rock = Ship::new(600.0, -80.0, 0.0, 0.0);
    let o = own();
    let v = run(o, rock, act_at(&o, 450.0, -10.0, 5.0), keep(&rock), 200.0);
    assert!(!v.violation && v.safety_score < safety_score(80.0, p.r_collision, &p));
}

#[test]
fn safety_score_follows_woerner_knots_and_is_monotone() {
    let p = EvaluatorParams::default();
    let s = |r| safety_score(r, p.r_collision, &p);
    assert_eq!(s(1000.0), 1.0);
    assert_eq!(s(150.0), 1.0);
    assert!((s(100.0) - 0.84).abs() < 1e-12);
    assert!((s(25.0) - 0.6).abs() < 1e-12);
    assert!((s(15.0) - 0.3).abs() < 1e-12);
    assert!(s(5.0).abs() < 1e-12 && s(4.0) == 0.0);
    let mut last = 0.0;
    for k in 0..2000 {
        let x = s(k as f64 * 0.1);
        assert!(x >= last && (0.0..=1.0).contains(&x));
        last = x;
    }
}

#[test]
fn idle_evaluator_is_neutral_and_copyable() {
    fn copy<T: Copy>(x: T) -> T {
        x
    }
    let p = EvaluatorParams::default();
    let mut ev = copy(EncounterEvaluator::default());
    ev.update(
        &p,
        1.0,
        &Vec2::zeros(),
        &Vec2::new(5.0, 0.0),
        &Vec2::new(10.0, 0.0),
        &Vec2::zeros(),
    );
    let v = ev.verdict(&p);
    assert_eq!(v.situation, Situation::None);
    assert!(v.score == 1.0 && !v.violation && !v.collision && !v.near_miss);
    assert_eq!(
        EncounterEvaluator::start_as(
            &p,
            Situation::None,
            0.0,
            0.0,
            &Vec2::zeros(),
            &Vec2::zeros(),
            &Vec2::zeros(),
            &Vec2::zeros()
        ),
        EncounterEvaluator::IDLE
    );
}
