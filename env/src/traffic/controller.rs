//! The watch officer of one reactive target: looks, classifies, gives way, stands on,
//! acts in extremis, resumes (the steps of the [`crate::traffic`] module doc). Pure
//! apart from its own fixed-size state; allocation-free.

use super::classify::{either_side, keeps_clear};
use super::{classify, Compliance, TrafficParams, VesselView};
use crate::evaluation::Situation;
use crate::geometry::{cpa, cross, unit, wrap_angle, Vec2};
use crate::traffic::target_ship::{TargetCommand, TargetShipParams, TargetShipState};

/// Number of alterations tried, evenly from `alteration` to `max_alteration` (both
/// included), before a speed reduction is added.
const ALTERATION_STEPS: usize = 6;

crate::named_enum! {
    ("mode", "target mode", serde);
    /// What a target is doing.
    #[derive(Default)]
    pub enum Mode {
        /// On its original course and speed, no risk of collision (or returning to them).
        #[default]
        Transit,
        /// Standing on for a give-way vessel (Rule 17(a)(i)): original course and speed.
        StandOn,
        /// Giving way (Rules 8, 13–16): altered to starboard (or either side), maybe slowed.
        GiveWay,
        /// Stand-on vessel acting in extremis (Rule 17(b)).
        InExtremis,
    }
}

/// The CPA of the target, moving with some velocity, and another vessel.
#[derive(Debug, Clone, Copy)]
struct Prediction {
    /// Range between the circles now [m].
    range: f64,
    /// Time to CPA [s] (0 when opening).
    tcpa: f64,
    /// Passing range: between the circles at the CPA [m].
    passing: f64,
    /// The range is decreasing.
    closing: bool,
    /// Other minus target position [m] and velocity [m/s].
    rel: Vec2,
    rel_vel: Vec2,
}

/// The CPA of a target at `p` [m] with velocity `v` [m/s] and radius `radius` [m] and
/// the vessel `other`, from [`crate::geometry::cpa`] (the thesis' (5.29) with the clamp
/// of erratum E1), ranges counted between the circles.
#[inline]
fn predict(p: &Vec2, v: &Vec2, radius: f64, other: &VesselView) -> Prediction {
    let rel = other.position - p;
    let rel_vel = other.velocity - v;
    let c = cpa(&rel, &rel_vel);
    let r = radius + other.radius;
    Prediction {
        range: rel.norm() - r,
        tcpa: c.tcpa,
        passing: c.dcpa - r,
        closing: rel.dot(&rel_vel) < 0.0,
        rel,
        rel_vel,
    }
}

/// Delay [s] after which a turn of `dpsi` [rad] acts as if it had been made at once: the
/// rate lag T plus half the turn at the hard-over rate K·δ_max (to first order in the
/// offset, an arc of constant rate is the old course for half its time and the new one
/// after). The officer knows his ship's handling, as the manoeuvring information IMO asks
/// to be posted in the wheelhouse gives it.
fn turn_delay(handling: &TargetShipParams, dpsi: f64) -> f64 {
    handling.t + dpsi.abs() / (2.0 * handling.max_turn_rate())
}

/// A planned course and speed against another vessel: the ship keeps its present
/// velocity for the [`turn_delay`], then sails the plan; the other keeps its velocity.
#[derive(Debug, Clone, Copy)]
struct Planned {
    /// Closest range between the circles over both legs [m].
    passing: f64,
    /// Range now [m].
    range: f64,
    /// The CPA of the second leg, from its start.
    after: Prediction,
}

impl Planned {
    /// Passes at least `safety` [m] apart, or the range only grows from now.
    fn clear(&self, safety: f64) -> bool {
        self.passing >= safety || self.passing >= self.range - 1e-9
    }
}

/// The [`Planned`] passing of `ship` (handling `handling`) on course `course` [rad] at
/// speed `speed` [m/s] with `other`.
fn plan(
    ship: &TargetShipState,
    handling: &TargetShipParams,
    other: &VesselView,
    course: f64,
    speed: f64,
) -> Planned {
    let (p, v) = (ship.position(), ship.velocity());
    let delay = turn_delay(handling, wrap_angle(course - ship.psi));
    let now = predict(&p, &v, ship.radius, other);
    let first_leg =
        (now.rel + now.rel_vel * now.tcpa.min(delay)).norm() - ship.radius - other.radius;
    let later = VesselView {
        position: other.position + other.velocity * delay,
        ..*other
    };
    let after = predict(
        &(p + v * delay),
        &(unit(course) * speed),
        ship.radius,
        &later,
    );
    Planned {
        passing: first_leg.min(after.passing),
        range: now.range,
        after,
    }
}

/// Whether the target, on the predicted relative track, crosses the other's course line
/// ahead of it (within `within` [m] of its bow): the crossing Rule 15 asks a give-way
/// vessel to avoid. Relative to the other, the target moves from −rel along −rel_vel; it
/// crosses the line through the other along `other_velocity` when the cross product
/// changes sign, and is ahead there when the dot product is positive.
fn crosses_ahead(g: &Prediction, other_velocity: &Vec2, within: f64) -> bool {
    let d = other_velocity;
    let (q0, w) = (-g.rel, -g.rel_vel);
    let cw = cross(d, &w);
    if d.norm_squared() < 1e-12 || cw.abs() < 1e-12 {
        return false;
    }
    let t = -cross(d, &q0) / cw;
    let ahead = (q0 + w * t).dot(d) / d.norm();
    t > 0.0 && ahead > 0.0 && ahead < within
}

/// The COLREGs state of one reactive target: fixed size, `Copy`. It keeps the target's
/// original (route) course and speed, the mode, the vessel it attends to (its index in
/// the slice of other vessels) and the manoeuvre made for it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ColregsController {
    compliance: Compliance,
    /// Original course [rad] and speed [m/s], resumed after every manoeuvre.
    course: f64,
    speed: f64,
    mode: Mode,
    /// The encounter with `other`, and its index in the caller's slice.
    encounter: Option<Situation>,
    other: Option<u16>,
    /// +1 for an alteration to starboard, −1 to port.
    side: f64,
    /// Size of the alteration from the original course [rad], ≥ 0; never reduced while
    /// giving way to the same vessel.
    alteration: f64,
    /// Commanded fraction of the original speed [-].
    speed_factor: f64,
    /// The command held between decisions.
    command: TargetCommand,
    /// Time to the next decision [s].
    until_decision: f64,
}

impl ColregsController {
    /// A controller on route course `course` \[rad\] at speed `speed` [m/s], in transit;
    /// its first decision is at its first update.
    pub fn new(course: f64, speed: f64, compliance: Compliance) -> Self {
        let course = wrap_angle(course);
        let speed = speed.max(0.0);
        Self {
            compliance,
            course,
            speed,
            mode: Mode::Transit,
            encounter: None,
            other: None,
            side: 1.0,
            alteration: 0.0,
            speed_factor: 1.0,
            command: TargetCommand { course, speed },
            until_decision: 0.0,
        }
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The encounter with the vessel attended to, if any.
    pub fn encounter(&self) -> Option<Situation> {
        self.encounter
    }

    /// Index (in the slice of other vessels) of the vessel attended to, if any.
    pub fn other(&self) -> Option<usize> {
        self.other.map(usize::from)
    }

    /// The command currently held.
    pub fn command(&self) -> TargetCommand {
        self.command
    }

    /// How this target keeps the rules.
    pub fn compliance(&self) -> Compliance {
        self.compliance
    }

    /// Original course \[rad\].
    pub fn original_course(&self) -> f64 {
        self.course
    }

    /// Original speed [m/s].
    pub fn original_speed(&self) -> f64 {
        self.speed
    }

    /// Current alteration from the original course \[rad\], starboard positive.
    pub fn alteration(&self) -> f64 {
        self.side * self.alteration
    }

    /// Whether the next [`update`](Self::update) decides (and so reads the other
    /// vessels); between decisions it only holds its command.
    #[inline]
    pub fn decision_due(&self) -> bool {
        self.until_decision <= 1e-9
    }

    /// Advances the decision clock by `dt` \[s\], decides when a decision is due (every
    /// `decision_interval`, the first at once) from the target `ship` of handling
    /// `handling` and the other vessels `others`, and returns the command to follow.
    /// Allocation-free.
    pub fn update(
        &mut self,
        ship: &TargetShipState,
        handling: &TargetShipParams,
        others: &[VesselView],
        params: &TrafficParams,
        dt: f64,
    ) -> TargetCommand {
        if self.decision_due() {
            self.until_decision += params.decision_interval;
            self.decide(ship, handling, others, params);
        }
        self.until_decision -= dt;
        self.command
    }

    /// One decision (module doc of [`crate::traffic`], steps 1–6).
    pub fn decide(
        &mut self,
        ship: &TargetShipState,
        handling: &TargetShipParams,
        others: &[VesselView],
        params: &TrafficParams,
    ) {
        // A ship that needs time to turn looks ahead by that time: the horizon of a
        // compliant target is its reaction range and time plus the first alteration's
        // turn delay (the range by the closing speed over it); a late one looks no
        // farther than its late range, however it handles.
        let delay = turn_delay(handling, params.alteration);
        let (late, critical) = match self.compliance {
            Compliance::Rogue => return self.resume(),
            Compliance::Late { range } => (range, params.critical_range.min(range)),
            Compliance::Compliant => (f64::INFINITY, params.critical_range),
        };
        // An encounter acted on is kept until its vessel is passed; then the target is
        // in transit again, still on the course and speed it altered to (the return to
        // its route comes below, once that is clear of everyone).
        if let (Mode::GiveWay | Mode::InExtremis, Some(j)) = (self.mode, self.other) {
            if let Some(other) = others.get(usize::from(j)) {
                if !self.passed(ship, handling, other, params) {
                    if let (Mode::GiveWay, Some(enc)) = (self.mode, self.encounter) {
                        self.plan_give_way(ship, handling, other, enc, params);
                    }
                    return self.set_command();
                }
            }
            self.mode = Mode::Transit;
            self.encounter = None;
            self.other = None;
        }
        // Look: the most urgent vessel with risk of collision.
        let (p, v, h) = (ship.position(), ship.velocity(), ship.heading_unit());
        let in_horizon = |g: &Prediction| {
            let closing_speed = -g.rel.dot(&g.rel_vel) / g.rel.norm().max(1e-9);
            let reach = (params.reaction_range + closing_speed * delay).min(late);
            g.closing && g.range <= reach && g.tcpa <= params.reaction_time + delay
        };
        let mut best: Option<(u8, f64, u16, Situation, Prediction)> = None;
        for (i, other) in others.iter().enumerate().take(usize::from(u16::MAX)) {
            let g = predict(&p, &v, ship.radius, other);
            if !(in_horizon(&g) && g.passing < params.safety_range) {
                continue;
            }
            let enc = classify(&h, ship.u, &g.rel, &other.velocity, params);
            // 0: in extremis, 1: give way, 2: stand on.
            let priority = if keeps_clear(enc) {
                1
            } else if g.range <= critical && g.passing < critical {
                0
            } else {
                2
            };
            if best.is_none_or(|b| (priority, g.tcpa) < (b.0, b.1)) {
                best = Some((priority, g.tcpa, i as u16, enc, g));
            }
        }
        let Some((priority, _, i, enc, g)) = best else {
            // No risk on the present course: back to the route course and speed, unless
            // that turn would itself make a close-quarters situation with a vessel in the
            // horizon — then the present course and speed are held until it clears.
            let route_clear = others.iter().all(|other| {
                !in_horizon(&predict(&p, &v, ship.radius, other))
                    || plan(ship, handling, other, self.course, self.speed)
                        .clear(params.safety_range)
            });
            if route_clear {
                self.resume();
            }
            return self.set_command();
        };
        self.other = Some(i);
        self.encounter = Some(enc);
        let other = &others[usize::from(i)];
        match priority {
            0 => {
                self.mode = Mode::InExtremis;
                self.alteration = params.max_alteration;
                self.speed_factor = 1.0;
                // Rule 17(c): never to port for a vessel on the port side; otherwise
                // the side that opens the passing range, starboard when equal.
                self.side = if cross(&h, &g.rel) < 0.0 {
                    1.0
                } else {
                    let starboard = plan(
                        ship,
                        handling,
                        other,
                        self.course + params.max_alteration,
                        self.speed,
                    )
                    .passing;
                    let port = plan(
                        ship,
                        handling,
                        other,
                        self.course - params.max_alteration,
                        self.speed,
                    )
                    .passing;
                    if starboard >= port {
                        1.0
                    } else {
                        -1.0
                    }
                };
            }
            1 => {
                // An alteration still held from an earlier encounter is not taken back
                // for this one (that would be a turn the other way): the new one starts
                // from it when it is to the same side.
                let held = self.side * self.alteration;
                self.mode = Mode::GiveWay;
                self.speed_factor = 1.0;
                self.side = 1.0;
                if either_side(enc) {
                    let starboard =
                        self.acceptable(ship, handling, other, enc, 1.0, params.alteration, params);
                    let port = self.acceptable(
                        ship,
                        handling,
                        other,
                        enc,
                        -1.0,
                        params.alteration,
                        params,
                    );
                    if !starboard.0 && (port.0 || port.1 > starboard.1) {
                        self.side = -1.0;
                    }
                }
                self.alteration = (self.side * held).max(0.0);
                self.plan_give_way(ship, handling, other, enc, params);
            }
            _ => {
                // Rule 17(a)(i): keep course and speed — the ones it is on, even if it
                // has not yet returned to its route after an earlier manoeuvre.
                self.mode = Mode::StandOn;
            }
        }
        self.set_command();
    }

    /// Chooses the give-way manoeuvre: the smallest of the evenly spaced alterations from
    /// `alteration` to `max_alteration`, not below the one already made, whose planned
    /// passing is clear; none: the largest and a speed reduction.
    fn plan_give_way(
        &mut self,
        ship: &TargetShipState,
        handling: &TargetShipParams,
        other: &VesselView,
        enc: Situation,
        params: &TrafficParams,
    ) {
        let (lo, hi) = (params.alteration, params.max_alteration);
        for k in 0..ALTERATION_STEPS {
            let theta = lo + (hi - lo) * k as f64 / (ALTERATION_STEPS - 1) as f64;
            if theta + 1e-12 < self.alteration {
                continue;
            }
            if self
                .acceptable(ship, handling, other, enc, self.side, theta, params)
                .0
            {
                self.alteration = theta;
                return;
            }
        }
        self.alteration = hi;
        self.speed_factor = self.speed_factor.min(params.reduced_speed_factor);
    }

    /// Whether the original course altered by `side·theta` [rad] at the commanded speed,
    /// taken after the turn ([`plan`]), passes `other` clear — at least `safety_range`, or
    /// opening from now — and, crossing, not ahead of it; and the passing range [m].
    #[allow(clippy::too_many_arguments)] // the plan, its ship and its vessel
    fn acceptable(
        &self,
        ship: &TargetShipState,
        handling: &TargetShipParams,
        other: &VesselView,
        enc: Situation,
        side: f64,
        theta: f64,
        params: &TrafficParams,
    ) -> (bool, f64) {
        let g = plan(
            ship,
            handling,
            other,
            self.course + side * theta,
            self.speed * self.speed_factor,
        );
        let ahead = enc == Situation::CrossingGiveWay
            && crosses_ahead(&g.after, &other.velocity, params.reaction_range);
        (g.clear(params.safety_range) && !ahead, g.passing)
    }

    /// The vessel acted for is passed: the range opens, and the original course and speed,
    /// taken after the turn back, are predicted to pass it clear (at least `safety_range`,
    /// or opening from now).
    fn passed(
        &self,
        ship: &TargetShipState,
        handling: &TargetShipParams,
        other: &VesselView,
        params: &TrafficParams,
    ) -> bool {
        !predict(&ship.position(), &ship.velocity(), ship.radius, other).closing
            && plan(ship, handling, other, self.course, self.speed).clear(params.safety_range)
    }

    /// Back to transit: original course and speed.
    fn resume(&mut self) {
        self.mode = Mode::Transit;
        self.encounter = None;
        self.other = None;
        self.side = 1.0;
        self.alteration = 0.0;
        self.speed_factor = 1.0;
        self.set_command();
    }

    fn set_command(&mut self) {
        self.command = TargetCommand {
            course: wrap_angle(self.course + self.side * self.alteration),
            speed: self.speed * self.speed_factor,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn vessel(north: f64, east: f64, course: f64, speed: f64) -> VesselView {
        VesselView {
            position: Vec2::new(north, east),
            velocity: unit(course) * speed,
            radius: 5.0,
        }
    }

    #[test]
    fn crossing_ahead_is_detected_on_the_relative_track() {
        // The other heads west at 4 m/s from 300 m north, 300 m east; a target heading
        // north reaches its course line (300 m north) after 300/u s, when the other is
        // 300 − 4·300/u m east: west of it — ahead — at 8 m/s, east — astern — at 3 or
        // 1 m/s.
        let other = vessel(300.0, 300.0, -FRAC_PI_2, 4.0);
        let g = predict(&Vec2::zeros(), &(unit(0.0) * 3.0), 5.0, &other);
        assert!(!crosses_ahead(&g, &other.velocity, 1e4));
        let g = predict(&Vec2::zeros(), &(unit(0.0) * 8.0), 5.0, &other);
        assert!(crosses_ahead(&g, &other.velocity, 1e4));
        let g = predict(&Vec2::zeros(), &(unit(0.0) * 1.0), 5.0, &other);
        assert!(!crosses_ahead(&g, &other.velocity, 1e4));
    }

    #[test]
    fn a_rogue_never_leaves_its_course_and_a_clear_sea_is_transit() {
        let params = TrafficParams::default();
        let ship = TargetShipState::new(Vec2::zeros(), 0.0, 4.0, 5.0);
        // Dead ahead, reciprocal, 300 m: risk.
        let others = [vessel(300.0, 0.0, std::f64::consts::PI, 4.0)];
        let mut rogue = ColregsController::new(0.0, 4.0, Compliance::Rogue);
        rogue.decide(&ship, &TargetShipParams::small_craft(), &others, &params);
        assert_eq!(rogue.mode(), Mode::Transit);
        assert_eq!(
            rogue.command(),
            TargetCommand {
                course: 0.0,
                speed: 4.0
            }
        );
        let mut good = ColregsController::new(0.0, 4.0, Compliance::Compliant);
        good.decide(&ship, &TargetShipParams::small_craft(), &others, &params);
        assert_eq!(good.mode(), Mode::GiveWay);
        assert_eq!(good.encounter(), Some(Situation::HeadOn));
        assert!(good.alteration() >= params.alteration);
        good.decide(&ship, &TargetShipParams::small_craft(), &[], &params);
        assert_eq!(good.mode(), Mode::Transit, "the vessel is gone: resume");
        assert_eq!(good.command().course, 0.0);
    }

    /// A target that gave way to a head-on vessel, now passed behind it: the state after
    /// the first decision, the ship on the altered course, and the passed vessel.
    fn after_giving_way() -> (ColregsController, TargetShipState, VesselView) {
        let params = TrafficParams::default();
        let handling = TargetShipParams::small_craft();
        let ship = TargetShipState::new(Vec2::zeros(), 0.0, 4.0, 5.0);
        let mut c = ColregsController::new(0.0, 4.0, Compliance::Compliant);
        c.decide(&ship, &handling, &[vessel(300.0, 0.0, PI, 4.0)], &params);
        assert_eq!(c.mode(), Mode::GiveWay);
        let altered = c.command().course;
        assert!(altered >= params.alteration - 1e-12, "{altered}");
        // Later: on the altered course, the head-on vessel 300 m astern and opening.
        let ship = TargetShipState::new(Vec2::zeros(), altered, 4.0, 5.0);
        let behind = unit(altered + PI) * 300.0;
        let passed = VesselView {
            position: behind,
            velocity: unit(PI) * 4.0,
            radius: 5.0,
        };
        (c, ship, passed)
    }

    #[test]
    fn a_stand_on_target_keeps_the_course_it_is_on_not_its_route() {
        // Rule 17(a)(i): having passed the vessel it gave way to, the target meets a
        // crossing vessel on its port bow, on a collision course in 60 s: it stands on —
        // on the course it is on. Returning to its route then would be a turn to port
        // of the alteration, in front of a vessel that expects it to hold on.
        let params = TrafficParams::default();
        let handling = TargetShipParams::small_craft();
        let (mut c, ship, passed) = after_giving_way();
        let altered = c.command().course;
        let v_b = unit(altered + FRAC_PI_2) * 4.0;
        let p_b = ship.velocity() * 60.0 - v_b * 60.0;
        let crossing = VesselView {
            position: p_b,
            velocity: v_b,
            radius: 5.0,
        };
        c.decide(&ship, &handling, &[passed, crossing], &params);
        assert_eq!(c.mode(), Mode::StandOn);
        assert_eq!(c.other(), Some(1));
        assert_eq!(c.encounter(), Some(Situation::CrossingStandOn));
        assert_eq!(c.command().course, altered, "course kept");
        assert_eq!(c.command().speed, 4.0, "speed kept");
        // Once the crossing vessel is gone too, the route is resumed.
        c.decide(&ship, &handling, &[passed], &params);
        assert_eq!((c.mode(), c.command().course), (Mode::Transit, 0.0));
    }

    #[test]
    fn the_route_is_resumed_only_when_the_way_back_is_clear() {
        // Passed the head-on vessel, the target on its altered course passes a slow
        // vessel fine on its port bow well clear; its route course (north) would run
        // onto it. It holds the altered course until that vessel is passed.
        let params = TrafficParams::default();
        let handling = TargetShipParams::small_craft();
        let (mut c, ship, passed) = after_giving_way();
        let altered = c.command().course;
        let slow = vessel(300.0, 0.0, FRAC_PI_2, 0.3);
        let now = predict(&ship.position(), &ship.velocity(), ship.radius, &slow);
        assert!(now.closing && now.passing >= params.safety_range, "{now:?}");
        let route = plan(&ship, &handling, &slow, 0.0, 4.0);
        assert!(!route.clear(params.safety_range), "{route:?}");
        c.decide(&ship, &handling, &[passed, slow], &params);
        assert_eq!(c.mode(), Mode::Transit);
        assert_eq!(c.command().course, altered, "the way back is not clear");
        // With the slow vessel astern and opening, it resumes.
        let astern = vessel(-300.0, 0.0, PI, 0.3);
        c.decide(&ship, &handling, &[passed, astern], &params);
        assert_eq!(c.command().course, 0.0);
    }

    #[test]
    fn giving_way_anew_never_takes_back_a_held_alteration() {
        // Standing on with the alteration of the last encounter still held (previous
        // test), the target must give way to a vessel crossing from starboard: its new
        // alteration is not smaller than the one held — no turn to port.
        let params = TrafficParams::default();
        let handling = TargetShipParams::small_craft();
        let (mut c, ship, passed) = after_giving_way();
        let held = c.alteration();
        let slow = vessel(300.0, 0.0, FRAC_PI_2, 0.3);
        c.decide(&ship, &handling, &[passed, slow], &params);
        assert_eq!(c.alteration(), held);
        let v_d = unit(c.command().course - FRAC_PI_2) * 4.0;
        let p_d = ship.velocity() * 80.0 - v_d * 80.0;
        let from_starboard = VesselView {
            position: p_d,
            velocity: v_d,
            radius: 5.0,
        };
        c.decide(&ship, &handling, &[passed, slow, from_starboard], &params);
        assert_eq!(c.mode(), Mode::GiveWay);
        assert_eq!(c.other(), Some(2));
        assert!(c.alteration() >= held, "{} < {held}", c.alteration());
    }

    #[test]
    fn decisions_come_every_decision_interval() {
        let params = TrafficParams::default();
        let ship = TargetShipState::new(Vec2::zeros(), 0.0, 4.0, 5.0);
        let others = [vessel(300.0, 0.0, std::f64::consts::PI, 4.0)];
        let mut c = ColregsController::new(0.0, 4.0, Compliance::Compliant);
        // First update decides at once.
        c.update(
            &ship,
            &TargetShipParams::small_craft(),
            &others,
            &params,
            0.1,
        );
        assert_eq!(c.mode(), Mode::GiveWay);
        // Between decisions the command is held even if the vessel vanishes ...
        for _ in 0..9 {
            c.update(&ship, &TargetShipParams::small_craft(), &[], &params, 0.1);
            assert_eq!(c.mode(), Mode::GiveWay);
        }
        // ... and the next decision, 1 s after the first, resumes.
        c.update(&ship, &TargetShipParams::small_craft(), &[], &params, 0.1);
        assert_eq!(c.mode(), Mode::Transit);
    }
}
