//! Hand-built encounters of reactive targets (`colav_env::traffic`): each target is a
//! Nomoto ship steered by its own COLREGs logic; the own ship, where there is one, is the
//! referee tests' constructed vessel (straight lines and constant-rate arcs, a 25 m
//! system circle) on a course set by the test. The assertions are rule-level facts —
//! the side of an alteration, the passing range against the target's safety range, the
//! side a vessel is passed on, astern or ahead, the range at which a target first acts,
//! the course after the CPA — and the referee's own reading of the situation and of the
//! target's conduct (`colav_env::evaluation`, read-only), never numbers from a run.

use colav_env::evaluation::ColregsEvalParams;
use colav_env::evaluation::{classify, EncounterEvaluator, EvaluatorParams, Situation};
use colav_env::geometry::{cross, wrap_angle, Vec2};
use colav_env::traffic::target_ship::{TargetShipParams, TargetShipState};
use colav_env::traffic::{Compliance, Mode, ReactiveTarget, TrafficParams, VesselView};

use crate::common::ship::*;

/// System radius of the 40 m formation [m]: the own ship as one vessel to the targets.
const R_SYS: f64 = 25.0;
/// Hull radius of every target [m].
const R_T: f64 = 5.0;

/// (own ship, its system-circle range to the nearest target [m]) → (course, speed).
type Pilot = Box<dyn FnMut(&Ship, f64) -> (f64, f64)>;

/// Keeps course and speed.
fn keep() -> Pilot {
    Box::new(|s: &Ship, _| (s.course, s.speed))
}

/// Keeps course and speed until the range first falls to `range`, then alters by
/// `dchi_deg` (starboard > 0).
fn turn_at(range: f64, dchi_deg: f64) -> Pilot {
    let mut armed: Option<f64> = None;
    Box::new(move |s: &Ship, r| {
        if armed.is_none() && r <= range {
            armed = Some(s.course + deg(dchi_deg));
        }
        (armed.unwrap_or(s.course), s.speed)
    })
}

/// One sample of a run.
#[derive(Clone, Copy)]
struct Sample {
    own: Option<(Vec2, Vec2)>,
    ships: [TargetShipState; 2],
    modes: [Mode; 2],
}

/// A run: a sample every physics step (the state after it).
struct Run {
    samples: Vec<Sample>,
    n: usize,
}

impl Run {
    /// Clearance between the circles of target `i` and the own ship at each sample [m].
    fn own_range(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.samples.iter().map(move |s| {
            let (p, _) = s.own.expect("an own ship");
            (s.ships[i].position() - p).norm() - R_SYS - R_T
        })
    }

    /// Clearance between targets 0 and 1 at each sample [m].
    fn pair_range(&self) -> impl Iterator<Item = f64> + '_ {
        self.samples
            .iter()
            .map(|s| (s.ships[1].position() - s.ships[0].position()).norm() - 2.0 * R_T)
    }

    /// Heading change of target `i` from its first sample, starboard > 0 [rad].
    fn dpsi(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        let psi0 = self.samples[0].ships[i].psi;
        self.samples
            .iter()
            .map(move |s| wrap_angle(s.ships[i].psi - psi0))
    }

    fn last(&self) -> &Sample {
        self.samples.last().unwrap()
    }
}

fn min(it: impl Iterator<Item = f64>) -> f64 {
    it.fold(f64::INFINITY, f64::min)
}

/// Index of the sample of the closest range.
fn argmin(it: impl Iterator<Item = f64>) -> usize {
    it.enumerate()
        .fold(
            (0, f64::INFINITY),
            |b, (k, r)| if r < b.1 { (k, r) } else { b },
        )
        .0
}

/// Runs `targets` (one or two, with their ship parameters) and, if given, the own ship
/// for `t_end` s at the default traffic parameters (or `params`). Each target sees the own
/// ship (first) and the other target.
fn run(
    params: &TrafficParams,
    mut targets: Vec<(ReactiveTarget, TargetShipParams)>,
    mut own: Option<(Ship, Pilot)>,
    t_end: f64,
) -> Run {
    let n = targets.len();
    assert!((1..=2).contains(&n));
    for (_, sp) in &targets {
        sp.validate(DT).unwrap();
    }
    params.validate().unwrap();
    let mut samples = Vec::new();
    for _ in 0..(t_end / DT).round() as usize {
        let own_view = own.as_ref().map(|(s, _)| VesselView {
            position: s.p,
            velocity: s.v(),
            radius: R_SYS,
        });
        let views: Vec<VesselView> = targets.iter().map(|(t, _)| t.view()).collect();
        for i in 0..n {
            // The own ship first, then the other target: a fixed order, as the episode
            // will pass them.
            let mut others = [views[0]; 2];
            let mut k = 0;
            if let Some(v) = own_view {
                others[k] = v;
                k += 1;
            }
            if n == 2 {
                others[k] = views[1 - i];
                k += 1;
            }
            let (t, sp) = &mut targets[i];
            t.step(sp, params, &others[..k], DT);
        }
        if let Some((s, pilot)) = own.as_mut() {
            let r = targets
                .iter()
                .map(|(t, _)| (t.ship.position() - s.p).norm() - R_SYS)
                .fold(f64::INFINITY, f64::min);
            let (c, u) = pilot(s, r);
            s.step(c, u);
        }
        let ship_of = |i: usize| targets[i.min(n - 1)].0.ship;
        let mode_of = |i: usize| targets[i.min(n - 1)].0.controller.mode();
        samples.push(Sample {
            own: own.as_ref().map(|(s, _)| (s.p, s.v())),
            ships: [ship_of(0), ship_of(1)],
            modes: [mode_of(0), mode_of(1)],
        });
    }
    Run { samples, n }
}

fn target(north: f64, east: f64, course_deg: f64, speed: f64, c: Compliance) -> ReactiveTarget {
    ReactiveTarget::new(Vec2::new(north, east), deg(course_deg), speed, R_T, c)
}

/// The crossing of the tests: the own ship north-bound at 5 m/s from the origin, a target
/// east-bound at 4 m/s from 1500 m north, 1200 m west; both reach (1500, 0) at 300 s.
/// The own ship is on the target's starboard side: the target gives way.
fn give_way_crossing(c: Compliance, sp: TargetShipParams) -> Run {
    run(
        &TrafficParams::default(),
        vec![(target(1500.0, -1200.0, 90.0, 4.0, c), sp)],
        Some((Ship::new(0.0, 0.0, 0.0, 5.0), keep())),
        500.0,
    )
}

/// The referee's situation for `a` meeting `b` (positions, velocities).
fn referee(a: (Vec2, Vec2), b: (Vec2, Vec2)) -> Situation {
    classify(&a.0, &a.1, &b.0, &b.1, &ColregsEvalParams::default())
}

fn pv(s: &TargetShipState) -> (Vec2, Vec2) {
    (s.position(), s.velocity())
}

#[test]
fn a_give_way_target_alters_to_starboard_in_time_and_passes_astern() {
    let params = TrafficParams::default();
    for (name, sp) in [
        ("small craft", TargetShipParams::small_craft()),
        ("coaster", TargetShipParams::coaster()),
    ] {
        let run = give_way_crossing(Compliance::Compliant, sp);
        let first = &run.samples[0];
        let own0 = first.own.unwrap();
        assert_eq!(
            referee(pv(&first.ships[0]), own0),
            Situation::CrossingGiveWay
        );
        assert_eq!(
            referee(own0, pv(&first.ships[0])),
            Situation::CrossingStandOn
        );
        let ranges: Vec<f64> = run.own_range(0).collect();
        let k_cpa = argmin(ranges.iter().copied());
        // It acts once the own ship is within its reaction range — lengthened by the
        // range closed (√41 m/s on these tracks) over the delay of its turn: T plus half
        // the first alteration at the hard-over rate — not before, and then at once
        // (within a decision).
        let delay = sp.t + params.alteration / (2.0 * sp.max_turn_rate());
        let reach = params.reaction_range + 41f64.sqrt() * delay;
        let onset = run
            .samples
            .iter()
            .position(|s| s.modes[0] == Mode::GiveWay)
            .expect("gives way");
        assert!(
            ranges[onset] <= reach && ranges[onset] > reach - 10.0,
            "{name}: onset at {} for {reach}",
            ranges[onset]
        );
        assert!(run.dpsi(0).take(onset).all(|d| d == 0.0));
        // A readily apparent alteration to starboard; never to port before the CPA.
        let dpsi: Vec<f64> = run.dpsi(0).collect();
        let max_stbd = dpsi[..k_cpa].iter().copied().fold(0.0, f64::max);
        assert!(
            max_stbd >= params.alteration - deg(1.0),
            "{name}: {max_stbd}"
        );
        assert!(dpsi[..k_cpa].iter().all(|&d| d > -deg(0.5)), "{name}: port");
        // Passes at least its safety range ...
        assert!(
            ranges[k_cpa] >= params.safety_range,
            "{name}: passing {}",
            ranges[k_cpa]
        );
        // ... astern: it crosses the own ship's track (east = 0) south of the own ship.
        let k_cross = run
            .samples
            .iter()
            .position(|s| s.ships[0].y >= 0.0)
            .expect("crosses the own ship's track");
        let s = &run.samples[k_cross];
        assert!(s.ships[0].x < s.own.unwrap().0.x, "{name}: crossed ahead");
        // And is back on its original course and speed after the CPA.
        let end = run.last();
        assert_eq!(end.modes[0], Mode::Transit, "{name}");
        assert!(
            wrap_angle(end.ships[0].psi - deg(90.0)).abs() < deg(1.0),
            "{name}: course {}",
            end.ships[0].psi.to_degrees()
        );
        assert!((end.ships[0].u - 4.0).abs() < 0.05, "{name}");
    }
}

#[test]
fn the_referee_grades_the_give_way_target_compliant() {
    let run = give_way_crossing(Compliance::Compliant, TargetShipParams::small_craft());
    // The target as "own ship" of the referee: a 5 m circle; the own ship its other. The
    // referee freezes the situation when it starts, so it starts before the target acts
    // (at 900 m rather than the default 475 m, scaled for the own ship's 300 m d_ca).
    let params = EvaluatorParams::default();
    let colregs = ColregsEvalParams {
        range: 900.0,
        ..ColregsEvalParams::default()
    };
    params.validate_within(&colregs).unwrap();
    let mut ev = EncounterEvaluator::default();
    for (k, s) in run.samples.iter().enumerate() {
        let t = k as f64 * DT;
        let (p, v) = pv(&s.ships[0]);
        let (p_o, v_o) = s.own.unwrap();
        if !ev.is_started() && (p_o - p).norm() - R_T <= colregs.range {
            ev = EncounterEvaluator::start(&params, &colregs, R_T, t, &p, &v, &p_o, &v_o)
                .with_collision_range(R_SYS);
        } else {
            ev.update(&params, t, &p, &v, &p_o, &v_o);
        }
    }
    let verdict = ev.verdict(&params);
    assert_eq!(verdict.situation, Situation::CrossingGiveWay);
    assert!(verdict.cpa_passed && verdict.risk && verdict.manoeuvre_required);
    assert!(verdict.manoeuvre_apparent && !verdict.late && !verdict.crossed_ahead);
    assert!(!verdict.violation, "{verdict:?}");
}

#[test]
fn a_rogue_target_does_not_react() {
    let run = give_way_crossing(Compliance::Rogue, TargetShipParams::small_craft());
    for s in &run.samples {
        assert_eq!(s.modes[0], Mode::Transit);
        assert_eq!(s.ships[0].psi, deg(90.0));
        assert_eq!(s.ships[0].u, 4.0);
    }
    // It had every reason to: the constant-velocity tracks meet.
    assert!(min(run.own_range(0)) < 0.0);
}

#[test]
fn a_late_target_acts_only_inside_its_late_range() {
    let late = 200.0;
    let run = give_way_crossing(
        Compliance::Late { range: late },
        TargetShipParams::small_craft(),
    );
    let ranges: Vec<f64> = run.own_range(0).collect();
    let onset = run
        .samples
        .iter()
        .position(|s| s.modes[0] != Mode::Transit)
        .expect("acts");
    assert_eq!(run.samples[onset].modes[0], Mode::GiveWay);
    // Not before its late range, and within a decision after.
    assert!(
        ranges[onset] <= late && ranges[onset] > late - 10.0,
        "onset at {}",
        ranges[onset]
    );
    let dpsi: Vec<f64> = run.dpsi(0).collect();
    assert!(dpsi[..onset].iter().all(|&d| d == 0.0));
    assert!(dpsi.iter().copied().fold(0.0, f64::max) >= TrafficParams::default().alteration);
    assert!(dpsi.iter().all(|&d| d > -deg(0.5)), "to starboard");
}

#[test]
fn a_stand_on_target_keeps_course_and_speed() {
    // The target west-bound from 1500 m north, 1200 m east: the own ship (north-bound,
    // 5 m/s) sees it on its starboard side and gives way with a 60° starboard alteration
    // at 450 m, passing astern of it.
    let run = run(
        &TrafficParams::default(),
        vec![(
            target(1500.0, 1200.0, -90.0, 4.0, Compliance::Compliant),
            TargetShipParams::small_craft(),
        )],
        Some((Ship::new(0.0, 0.0, 0.0, 5.0), turn_at(450.0, 60.0))),
        500.0,
    );
    let first = &run.samples[0];
    assert_eq!(
        referee(pv(&first.ships[0]), first.own.unwrap()),
        Situation::CrossingStandOn
    );
    assert!(run.samples.iter().any(|s| s.modes[0] == Mode::StandOn));
    for s in &run.samples {
        assert!(matches!(s.modes[0], Mode::StandOn | Mode::Transit));
        assert_eq!(s.ships[0].psi, deg(-90.0));
        assert_eq!(s.ships[0].u, 4.0);
    }
    assert!(min(run.own_range(0)) > TrafficParams::default().critical_range);
}

#[test]
fn a_reactive_head_on_pair_passes_port_to_port() {
    let params = TrafficParams::default();
    // Exactly reciprocal, and with 30 m offsets to either side (the one to starboard is
    // the case where a port turn looks tempting).
    for offset in [0.0, 30.0, -30.0] {
        let run = run(
            &params,
            vec![
                (
                    target(0.0, 0.0, 0.0, 4.0, Compliance::Compliant),
                    TargetShipParams::small_craft(),
                ),
                (
                    target(2000.0, offset, 180.0, 4.0, Compliance::Compliant),
                    TargetShipParams::small_craft(),
                ),
            ],
            None,
            500.0,
        );
        let first = &run.samples[0];
        let (a, b) = (pv(&first.ships[0]), pv(&first.ships[1]));
        assert_eq!(
            (referee(a, b), referee(b, a)),
            (Situation::HeadOn, Situation::HeadOn)
        );
        let k_cpa = argmin(run.pair_range());
        let at_cpa = &run.samples[k_cpa];
        for i in 0..2 {
            let me = &at_cpa.ships[i];
            let other = &at_cpa.ships[1 - i];
            // Each passes the other on its port side.
            assert!(
                cross(&me.heading_unit(), &(other.position() - me.position())) < 0.0,
                "offset {offset}: target {i} passed starboard to starboard"
            );
            let dpsi: Vec<f64> = run.dpsi(i).collect();
            assert!(dpsi[..k_cpa].iter().all(|&d| d > -deg(0.5)), "port turn");
            assert!(
                dpsi[..k_cpa].iter().copied().fold(0.0, f64::max) >= params.alteration - deg(1.0)
            );
            let end = &run.last().ships[i];
            assert!(wrap_angle(end.psi - run.samples[0].ships[i].psi).abs() < deg(1.0));
        }
        assert!(
            min(run.pair_range()) >= params.safety_range,
            "offset {offset}"
        );
        assert_eq!(run.n, 2);
    }
}

#[test]
fn a_head_on_target_and_a_turning_own_ship_pass_port_to_port() {
    // The own ship north-bound at 5 m/s turns 30° to starboard at 300 m (the thesis
    // d_ca); the target south-bound at 4 m/s, 20 m to the east of the own track.
    let params = TrafficParams::default();
    let run = run(
        &params,
        vec![(
            target(2000.0, 20.0, 180.0, 4.0, Compliance::Compliant),
            TargetShipParams::small_craft(),
        )],
        Some((Ship::new(0.0, 0.0, 0.0, 5.0), turn_at(300.0, 30.0))),
        500.0,
    );
    let first = &run.samples[0];
    assert_eq!(
        referee(first.own.unwrap(), pv(&first.ships[0])),
        Situation::HeadOn
    );
    let k_cpa = argmin(run.own_range(0));
    let s = &run.samples[k_cpa];
    let (p, v) = s.own.unwrap();
    let me = &s.ships[0];
    assert!(
        cross(&me.heading_unit(), &(p - me.position())) < 0.0,
        "target side"
    );
    assert!(cross(&v, &(me.position() - p)) < 0.0, "own-ship side");
    assert!(min(run.own_range(0)) >= params.safety_range);
    assert!(run.dpsi(0).take(k_cpa).all(|d| d > -deg(0.5)));
}

/// Two targets crossing: A north-bound from the origin, B west-bound from 1200 m north,
/// 1200 m east, both at 4 m/s, meeting at (1200, 0) after 300 s. B is on A's starboard
/// side: A gives way, B stands on.
fn crossing_pair(a: Compliance, b: Compliance) -> Run {
    run(
        &TrafficParams::default(),
        vec![
            (
                target(0.0, 0.0, 0.0, 4.0, a),
                TargetShipParams::small_craft(),
            ),
            (
                target(1200.0, 1200.0, -90.0, 4.0, b),
                TargetShipParams::small_craft(),
            ),
        ],
        None,
        500.0,
    )
}

#[test]
fn two_reactive_targets_crossing_resolve_by_the_rules() {
    let params = TrafficParams::default();
    let run = crossing_pair(Compliance::Compliant, Compliance::Compliant);
    let first = &run.samples[0];
    let (a, b) = (pv(&first.ships[0]), pv(&first.ships[1]));
    assert_eq!(
        (referee(a, b), referee(b, a)),
        (Situation::CrossingGiveWay, Situation::CrossingStandOn)
    );
    assert!(run.samples.iter().any(|s| s.modes[0] == Mode::GiveWay));
    // B stands on: course and speed kept as long as the range is above its critical
    // range (here: throughout, as A's manoeuvre keeps it clear).
    for (s, r) in run.samples.iter().zip(run.pair_range()) {
        assert_ne!(s.modes[1], Mode::GiveWay);
        if r >= params.critical_range {
            assert_eq!(s.ships[1].psi, deg(-90.0));
            assert_eq!(s.ships[1].u, 4.0);
        }
    }
    // A passes astern of B (it crosses B's track, 1200 m north, east of B) and clear.
    let k = run
        .samples
        .iter()
        .position(|s| s.ships[0].x >= 1200.0)
        .expect("A crosses B's track");
    let s = &run.samples[k];
    assert!(s.ships[0].y > s.ships[1].y, "A crossed ahead of B");
    assert!(min(run.pair_range()) >= params.safety_range);
    let end = run.last();
    assert!(wrap_angle(end.ships[0].psi).abs() < deg(1.0), "A resumed");
}

#[test]
fn a_stand_on_target_acts_under_rule_17b_only_inside_its_critical_range() {
    // A (the give-way vessel) is rogue: B stands on until the critical range, then turns
    // to starboard — never to port for A on its port side — and they do not collide.
    let params = TrafficParams::default();
    let run = crossing_pair(Compliance::Rogue, Compliance::Compliant);
    let ranges: Vec<f64> = run.pair_range().collect();
    let onset = run
        .samples
        .iter()
        .position(|s| s.modes[1] == Mode::InExtremis)
        .expect("B acts in extremis");
    assert!(
        ranges[onset] <= params.critical_range && ranges[onset] > params.critical_range - 10.0,
        "onset at {}",
        ranges[onset]
    );
    let dpsi: Vec<f64> = run.dpsi(1).collect();
    assert!(dpsi[..onset].iter().all(|&d| d == 0.0));
    assert!(dpsi.iter().all(|&d| d > -deg(0.5)), "Rule 17(c)");
    assert!(dpsi.iter().copied().fold(0.0, f64::max) > deg(30.0));
    assert!(min(run.pair_range()) > 0.0, "collision");
    for s in &run.samples {
        assert_eq!(s.ships[0].psi, 0.0, "A is rogue");
    }
}

#[test]
fn an_overtaking_target_passes_a_slower_own_ship_clear() {
    // The own ship north-bound at 2 m/s; the target 600 m astern, 10 m to the east, at
    // 5 m/s on the same course.
    let params = TrafficParams::default();
    let run = run(
        &params,
        vec![(
            target(-600.0, 10.0, 0.0, 5.0, Compliance::Compliant),
            TargetShipParams::small_craft(),
        )],
        Some((Ship::new(0.0, 0.0, 0.0, 2.0), keep())),
        700.0,
    );
    let first = &run.samples[0];
    let own0 = first.own.unwrap();
    assert_eq!(referee(pv(&first.ships[0]), own0), Situation::Overtaking);
    assert_eq!(
        referee(own0, pv(&first.ships[0])),
        Situation::BeingOvertaken
    );
    assert!(run.samples.iter().any(|s| s.modes[0] == Mode::GiveWay));
    assert!(min(run.own_range(0)) >= params.safety_range);
    let end = run.last();
    assert!(end.ships[0].x > end.own.unwrap().0.x + 100.0, "passed");
    assert!(wrap_angle(end.ships[0].psi).abs() < deg(1.0), "resumed");
    assert_eq!(end.modes[0], Mode::Transit);
}

#[test]
fn runs_are_deterministic() {
    let a = crossing_pair(Compliance::Compliant, Compliance::Compliant);
    let b = crossing_pair(Compliance::Compliant, Compliance::Compliant);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for i in 0..2 {
            assert_eq!(x.ships[i].x.to_bits(), y.ships[i].x.to_bits());
            assert_eq!(x.ships[i].psi.to_bits(), y.ships[i].psi.to_bits());
        }
    }
}
