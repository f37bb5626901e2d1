//! The thesis' COLREGs classifier and turning-direction rules, thesis 5.3–5.4.2, plus
//! this project's rule for several obstacles with conflicting demands ([`resolve`]).
//!
//! The classifier uses the course difference Δχ = wrap(χ_b − χ_o) only (5.17), not the
//! relative bearing. That is how the thesis published it, and it is kept so the baseline
//! reproduces the thesis (erratum E16). The evaluation has its own classifier by bearing and aspect;
//! both speak one vocabulary, [`Situation`] (of `colav_env::evaluation`, re-exported here),
//! of which this classifier gives every variant but [`Situation::None`].
//! χ_b and χ_o are the courses (velocity directions, (5.18)) of the barycenter and
//! the obstacle. A consequence of erratum E16: a vessel on our port side heading west while we
//! head north gets "give-way" as well.
//!
//! | class | Δχ = χ_b − χ_o | action |
//! |---|---|---|
//! | [`Situation::HeadOn`] | \|Δχ\| ≥ 29π/30 (5.18) | starboard, j = 2 (5.19) |
//! | [`Situation::CrossingGiveWay`] | 3π/8 ≤ Δχ < 29π/30 (5.20) | starboard, j = 2 (5.21) |
//! | [`Situation::CrossingStandOn`] | −29π/30 < Δχ ≤ −3π/8 (5.22) | keep course and speed (5.23) |
//! | [`Situation::Overtaking`] | \|Δχ\| < 3π/8 (5.24), U_b ≥ u_o | port unless (5.25) says starboard |
//! | [`Situation::BeingOvertaken`] | \|Δχ\| < 3π/8, U_b < u_o | none, normal operation (5.4.1.4) |
//! | [`Situation::Static`] | u_o below a threshold | shortest way out (5.16) |
//!
//! The printed intervals share their end points. Ties go in the printed order: head-on
//! before give-way/stand-on (so |Δχ| = 29π/30 is head-on) and crossing before overtaking
//! (so |Δχ| = 3π/8 is crossing). The thesis splits overtaking from being overtaken by
//! "the highest speed"; at equal speeds we call it overtaking, so the barycenter acts
//! rather than relying on the other vessel.

use std::f64::consts::PI;

use colav_env::error::{check_range, Result};
pub use colav_env::evaluation::Situation;
use colav_env::geometry::{angle_of, wrap_angle, Vec2};

use crate::caa::{Cone, Side};

/// |Δχ| at and above which an encounter is head-on \[rad\]: 29π/30, i.e. reciprocal courses
/// within ±6° (5.18).
pub const HEAD_ON_LIMIT: f64 = 29.0 * PI / 30.0;

/// |Δχ| at and above which (below [`HEAD_ON_LIMIT`]) an encounter is crossing \[rad\]:
/// 3π/8, i.e. 22.5° abaft the beam (5.20), (5.22), (5.24).
pub const CROSSING_LIMIT: f64 = 3.0 * PI / 8.0;

/// Tuning of the COLREGs rules. The thesis publishes no value for any of these. They are
/// this project's, with defaults from the thesis' chapter 9 where it has one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ColregsParams {
    /// Obstacle speeds below this [m/s] count as static (5.3: "zero velocity"), so that
    /// measurement noise does not make a buoy a vessel; default 0.1, typically 0–0.5.
    pub static_speed: f64,
    /// ε_overtake \[rad\] of (5.25): overtaking turns to starboard when the starboard edge is
    /// less than this clockwise of the current course. Default 0, the chapter-9 value,
    /// which always gives the port turn while the course is in the cone.
    pub epsilon_overtake: f64,
    /// Tie tolerance \[rad\] of the shortest way out (5.16)/(5.27): when the starboard turn is
    /// at most this much longer than the port turn, turn to starboard (8.2.1: "when this
    /// turning difference … is small, the USVs always choose the starboard turn", so the
    /// two vessels never split). Default π/36 (5°), typically 0–10°.
    pub tie_tolerance: f64,
}

impl Default for ColregsParams {
    fn default() -> Self {
        Self {
            static_speed: 0.1,
            epsilon_overtake: 0.0,
            tie_tolerance: PI / 36.0,
        }
    }
}

impl ColregsParams {
    /// Checks every field is finite and in range: `static_speed` in [0, 5] m/s,
    /// `epsilon_overtake` in [−π, π], `tie_tolerance` in [0, π].
    pub fn validate(&self) -> Result<()> {
        check_range("colregs.static_speed", self.static_speed, 0.0, 5.0)?;
        check_range("colregs.epsilon_overtake", self.epsilon_overtake, -PI, PI)?;
        check_range("colregs.tie_tolerance", self.tie_tolerance, 0.0, PI)
    }
}

/// Course difference Δχ = wrap(χ_b − χ_o) \[rad\] in (−π, π], eq. (5.17)–(5.18), from the
/// barycenter velocity `v_b` [m/s] and the obstacle velocity `v_o` [m/s] (courses by atan2,
/// erratum E2; a zero velocity has course 0).
pub fn course_difference(v_b: &Vec2, v_o: &Vec2) -> f64 {
    wrap_angle(angle_of(v_b) - angle_of(v_o))
}

/// The thesis' classifier by course difference, eqs. (5.17)–(5.24) (erratum E16: as published).
/// `v_b` barycenter velocity [m/s], `v_o` obstacle velocity [m/s]. Never
/// [`Situation::None`]: every obstacle the policy sees is an encounter.
pub fn classify(v_b: &Vec2, v_o: &Vec2, params: &ColregsParams) -> Situation {
    classify_course_difference(course_difference(v_b, v_o), v_b.norm(), v_o.norm(), params)
}

/// [`classify`] from the course difference Δχ \[rad\] (wrapped here), the barycenter speed
/// `u_b` [m/s] and the obstacle speed `u_o` [m/s].
pub fn classify_course_difference(
    dchi: f64,
    u_b: f64,
    u_o: f64,
    params: &ColregsParams,
) -> Situation {
    let dchi = wrap_angle(dchi);
    if u_o < params.static_speed || u_o == 0.0 {
        Situation::Static
    } else if dchi.abs() >= HEAD_ON_LIMIT {
        Situation::HeadOn
    } else if dchi >= CROSSING_LIMIT {
        Situation::CrossingGiveWay
    } else if dchi <= -CROSSING_LIMIT {
        Situation::CrossingStandOn
    } else if u_b >= u_o {
        Situation::Overtaking
    } else {
        Situation::BeingOvertaken
    }
}

/// What the barycenter does about an obstacle (or a group of them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Action {
    /// Follow the edge χ_dca⁽ʲ⁾ of this side.
    Turn(Side),
    /// Stand on: keep the course and speed held at mode entry (5.23).
    KeepCourse,
    /// No collision-avoidance action: continue normal operation (being overtaken).
    NoAction,
}

/// Shortest way out of the cone, eq. (5.16) for static obstacles and (5.27) for the critical
/// mode: j = argmin |wrap(χ_dca⁽ʲ⁾ − χ_b)| (5.15), with the starboard tie rule of 8.2.1:
/// starboard whenever its turn is at most `tie_tolerance` \[rad\] longer than the port
/// turn. `edges` are the (compensated, possibly merged) cone edges; `course` χ_b \[rad\] the
/// current course of the barycenter.
///
/// When χ_b is inside the cone the wrapped differences equal the turns inside the cone even
/// for merged cones wider than π, since the two add up to the width ≤ 2π.
pub fn shortest_way_out(edges: &Cone, course: f64, tie_tolerance: f64) -> Side {
    let to_port = wrap_angle(edges.port() - course).abs();
    let to_starboard = wrap_angle(edges.starboard() - course).abs();
    if to_starboard <= to_port + tie_tolerance {
        Side::Starboard
    } else {
        Side::Port
    }
}

/// Overtaking side, eq. (5.25): starboard (j = 2) if wrap(χ_dca⁽²⁾ − χ_b) < ε_overtake,
/// else port (j = 1). `edges` the cone edges, `course` χ_b \[rad\], `epsilon_overtake` \[rad\].
pub fn overtaking_side(edges: &Cone, course: f64, epsilon_overtake: f64) -> Side {
    if wrap_angle(edges.starboard() - course) < epsilon_overtake {
        Side::Starboard
    } else {
        Side::Port
    }
}

/// Turning direction for one obstacle, thesis 5.3–5.4.2 (Figure 5.8): static → the
/// shortest way out (5.16); head-on and give-way → starboard (5.19), (5.21); stand-on →
/// keep course (5.23); overtaking → (5.25); being overtaken → no action; and in the
/// critical mode (5.26), whatever the class, the shortest way out (5.27). The critical mode
/// uses its own, larger α₀ (thesis 7π/24,
/// [`THESIS_CRITICAL_ALPHA0`](crate::caa::THESIS_CRITICAL_ALPHA0)): build `edges` with it.
/// `edges` the compensated cone; `course` χ_b \[rad\] the current barycenter course.
pub fn turn_direction(
    encounter: Situation,
    critical: bool,
    edges: &Cone,
    course: f64,
    params: &ColregsParams,
) -> Action {
    if critical {
        return Action::Turn(shortest_way_out(edges, course, params.tie_tolerance));
    }
    match encounter {
        Situation::Static => Action::Turn(shortest_way_out(edges, course, params.tie_tolerance)),
        Situation::HeadOn | Situation::CrossingGiveWay => Action::Turn(Side::Starboard),
        Situation::CrossingStandOn => Action::KeepCourse,
        Situation::Overtaking => {
            Action::Turn(overtaking_side(edges, course, params.epsilon_overtake))
        }
        Situation::BeingOvertaken => Action::NoAction,
        // Not an encounter (the classifier never gives it): nothing to avoid.
        Situation::None => Action::NoAction,
    }
}

/// One obstacle of a merged cone, as the conflict rule [`resolve`] sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assessment {
    /// Its COLREGs class ([`classify`]).
    pub encounter: Situation,
    /// Whether it triggers the critical mode (5.26): on collision course and
    /// d_bo ≤ d_critical.
    pub critical: bool,
    /// Time to CPA \[s\] ([`colav_env::geometry::cpa`], erratum E1: 0 when diverging).
    pub tcpa: f64,
    /// Current centre distance d_bo \[m\].
    pub distance: f64,
}

/// Which edges of the cone cannot be used (e.g. [`MergedCone::avoidable`](crate::caa::MergedCone::avoidable)
/// is false there, or the caller knows of land or a sweep limit on that side).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Blocked {
    /// The port edge χ⁽¹⁾ is not usable.
    pub port: bool,
    /// The starboard edge χ⁽²⁾ is not usable.
    pub starboard: bool,
}

impl Blocked {
    /// Whether the edge of `side` is blocked.
    pub fn side(&self, side: Side) -> bool {
        match side {
            Side::Port => self.port,
            Side::Starboard => self.starboard,
        }
    }
}

/// Which step of [`resolve`] decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Rule {
    /// No obstacle given.
    NoObstacle,
    /// 1: a member is critical, so the shortest way out (5.27).
    Critical,
    /// 2: a head-on or give-way vessel, so a starboard turn (5.19), (5.21).
    StarboardObligation,
    /// 3: overtaking with a stand-on vessel in the same cone, so starboard (Rule 17(c)).
    OvertakingWithStandOn,
    /// 4: overtaking only, so (5.25) on the merged edges.
    Overtaking,
    /// 5: stand-on (possibly with vessels overtaking us), so keep course (5.23).
    StandOn,
    /// 6: only vessels overtaking us, so no action.
    BeingOvertaken,
    /// 7: only static obstacles, so the shortest way out (5.16).
    StaticOnly,
}

/// The outcome of [`resolve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// What to do.
    pub action: Action,
    /// Which rule decided.
    pub rule: Rule,
    /// Index (into the slice given to [`resolve`]) of the most urgent obstacle of the
    /// deciding class: smallest TCPA, then smallest distance, then lowest index.
    pub decided_by: Option<usize>,
    /// True when the demanded side was blocked and the other side is taken instead.
    pub swapped: bool,
    /// True when both sides are blocked; the demanded side is kept as the best effort.
    pub both_blocked: bool,
}

/// Several obstacles in one merged cone with possibly conflicting COLREGs demands (thesis
/// 5.6 leaves this open and assumes all vessels are in the same situation). This project's
/// rule, first match wins:
///
/// 1. **Critical** (5.26): if any member is critical, take the shortest way out of the
///    merged cone (5.27). When collision is imminent, avoiding it comes before the steering
///    rules (Rule 2(b), Rule 17(b)).
/// 2. **Starboard obligation**: if any vessel is head-on or to be given way to, turn to
///    starboard. These are obligations (Rules 14–16). The other demands do not contradict
///    a starboard turn: an overtaking vessel may pass on either side (Rule 13), and a
///    stand-on vessel that must act may turn anywhere but to port for a vessel on its own
///    port side (Rule 17(c)), which a starboard turn respects. This also settles the
///    thesis' own example (one give-way plus one stand-on).
/// 3. **Overtaking with a stand-on vessel**: starboard. Rule 13 allows either side, and
///    turning to port would turn towards the crossing vessel on our port side (Rule 17(c)).
/// 4. **Overtaking only**: (5.25) on the merged edges.
/// 5. **Stand-on**, possibly with vessels overtaking us: keep course and speed (5.23).
/// 6. **Being overtaken only**: no action.
/// 7. **Static only**: the shortest way out (5.16).
///
/// Static members never decide while a vessel is present. They are already inside the
/// merged cone, so both merged edges clear them, and COLREGs obligations are owed to
/// vessels, not to buoys or land. TCPA does not change the action, since the ordering above
/// holds at any range. It only names the deciding obstacle, the most urgent of its class.
///
/// If the demanded side is [`Blocked`], the other side is taken and `swapped` is set. For
/// an obligation this is a deliberate departure from the rule, like Rule 2(b). If both
/// sides are blocked the demanded one is kept and `both_blocked` is set. `KeepCourse`
/// and `NoAction` are not affected by blocking.
///
/// `obstacles`: the members of the merged cone that holds the course; `edges`: its edges
/// (built with the critical α₀ when rule 1 applies); `course` χ_b \[rad\]. A single obstacle
/// gives the same action as [`turn_direction`].
pub fn resolve(
    obstacles: &[Assessment],
    edges: &Cone,
    course: f64,
    blocked: Blocked,
    params: &ColregsParams,
) -> Decision {
    use Situation::{BeingOvertaken, CrossingGiveWay, CrossingStandOn, HeadOn, Overtaking, Static};
    let has = |e: Situation| obstacles.iter().any(|a| a.encounter == e);
    let starboard_duty = |a: &Assessment| matches!(a.encounter, HeadOn | CrossingGiveWay);
    let shortest = || Action::Turn(shortest_way_out(edges, course, params.tie_tolerance));

    let (action, rule) = if obstacles.is_empty() {
        (Action::NoAction, Rule::NoObstacle)
    } else if obstacles.iter().any(|a| a.critical) {
        (shortest(), Rule::Critical)
    } else if obstacles.iter().any(starboard_duty) {
        (Action::Turn(Side::Starboard), Rule::StarboardObligation)
    } else if has(Overtaking) && has(CrossingStandOn) {
        (Action::Turn(Side::Starboard), Rule::OvertakingWithStandOn)
    } else if has(Overtaking) {
        let side = overtaking_side(edges, course, params.epsilon_overtake);
        (Action::Turn(side), Rule::Overtaking)
    } else if has(CrossingStandOn) {
        (Action::KeepCourse, Rule::StandOn)
    } else if has(BeingOvertaken) {
        (Action::NoAction, Rule::BeingOvertaken)
    } else {
        (shortest(), Rule::StaticOnly)
    };

    let of_class = |e: Situation| most_urgent(obstacles, |a| a.encounter == e);
    let decided_by = match rule {
        Rule::NoObstacle => None,
        Rule::Critical => most_urgent(obstacles, |a| a.critical),
        Rule::StarboardObligation => most_urgent(obstacles, starboard_duty),
        // The stand-on vessel is what makes overtaking turn to starboard.
        Rule::OvertakingWithStandOn | Rule::StandOn => of_class(CrossingStandOn),
        Rule::Overtaking => of_class(Overtaking),
        Rule::BeingOvertaken => of_class(BeingOvertaken),
        Rule::StaticOnly => of_class(Static),
    };
    let (mut action, mut swapped, mut both_blocked) = (action, false, false);
    if let Action::Turn(side) = action {
        if blocked.side(side) {
            if blocked.side(side.other()) {
                both_blocked = true;
            } else {
                action = Action::Turn(side.other());
                swapped = true;
            }
        }
    }
    Decision {
        action,
        rule,
        decided_by,
        swapped,
        both_blocked,
    }
}

/// Index of the obstacle matching `pred` with the smallest TCPA, then distance, then index.
fn most_urgent(obstacles: &[Assessment], pred: impl Fn(&Assessment) -> bool) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, a) in obstacles.iter().enumerate() {
        if !pred(a) {
            continue;
        }
        let better = match best {
            None => true,
            Some(b) => {
                let o = &obstacles[b];
                a.tcpa < o.tcpa || (a.tcpa == o.tcpa && a.distance < o.distance)
            }
        };
        if better {
            best = Some(i);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    use crate::caa::{compensate, VisionCone, THESIS_ALPHA0, THESIS_CRITICAL_ALPHA0};

    const NORTH: Vec2 = Vec2::new(5.0, 0.0);

    fn p() -> ColregsParams {
        ColregsParams::default()
    }

    #[test]
    fn one_encounter_per_class() {
        // Barycenter heading north at 5 m/s; the obstacle at 3 m/s (or at rest).
        let cases = [
            (Vec2::zeros(), Situation::Static),
            (Vec2::new(0.05, 0.0), Situation::Static), // below static_speed
            (Vec2::new(-3.0, 0.0), Situation::HeadOn), // southbound, Δχ = π
            (Vec2::new(0.0, -3.0), Situation::CrossingGiveWay), // westbound, Δχ = π/2
            (Vec2::new(0.0, 3.0), Situation::CrossingStandOn), // eastbound, Δχ = −π/2
            (Vec2::new(3.0, 0.0), Situation::Overtaking), // northbound, slower
            (Vec2::new(7.0, 0.0), Situation::BeingOvertaken), // northbound, faster
        ];
        for (v_o, class) in cases {
            assert_eq!(classify(&NORTH, &v_o, &p()), class, "v_o = {v_o:?}");
        }
        // The chapter-9 experiments: crossing (3 m/s west) and head-on (3 m/s south) from a
        // barycenter going north; overtaking a 3 m/s northbound boat.
        assert_eq!(
            classify(&NORTH, &Vec2::new(0.0, -3.0), &p()),
            Situation::CrossingGiveWay
        );
    }

    #[test]
    fn class_boundaries_follow_the_printed_order() {
        let at = |dchi: f64, u_o: f64| {
            // χ_b = 0.3, χ_o = χ_b − Δχ.
            let v_b = colav_env::geometry::unit(0.3) * 5.0;
            let v_o = colav_env::geometry::unit(0.3 - dchi) * u_o;
            classify(&v_b, &v_o, &p())
        };
        let tiny = 1e-9;
        assert_eq!(at(HEAD_ON_LIMIT + tiny, 3.0), Situation::HeadOn);
        assert_eq!(at(-HEAD_ON_LIMIT - tiny, 3.0), Situation::HeadOn);
        assert_eq!(at(HEAD_ON_LIMIT - 1e-6, 3.0), Situation::CrossingGiveWay);
        assert_eq!(at(-HEAD_ON_LIMIT + 1e-6, 3.0), Situation::CrossingStandOn);
        assert_eq!(at(CROSSING_LIMIT + tiny, 3.0), Situation::CrossingGiveWay);
        assert_eq!(at(-CROSSING_LIMIT - tiny, 3.0), Situation::CrossingStandOn);
        assert_eq!(at(CROSSING_LIMIT - 1e-6, 3.0), Situation::Overtaking);
        assert_eq!(at(-CROSSING_LIMIT + 1e-6, 6.0), Situation::BeingOvertaken);
        // Exactly on the shared end points: the printed order decides.
        let on = |dchi| classify_course_difference(dchi, 5.0, 3.0, &p());
        assert_eq!(on(HEAD_ON_LIMIT), Situation::HeadOn);
        assert_eq!(on(-HEAD_ON_LIMIT), Situation::HeadOn);
        assert_eq!(on(PI), Situation::HeadOn);
        assert_eq!(on(CROSSING_LIMIT), Situation::CrossingGiveWay);
        assert_eq!(on(-CROSSING_LIMIT), Situation::CrossingStandOn);
        assert_eq!(on(TAU + 0.1), Situation::Overtaking, "wrapped first");
        // Equal speeds: overtaking (the barycenter acts).
        assert_eq!(at(0.2, 5.0), Situation::Overtaking);
    }

    /// Cone of an obstacle 300 m north of the barycenter, as the policy would build it.
    fn cone_north(v_o: Vec2, alpha0: f64, east_offset: f64) -> Cone {
        let vc = VisionCone::new(&Vec2::zeros(), &Vec2::new(300.0, east_offset), 30.0, alpha0);
        compensate(&vc, &v_o, 5.0).edges
    }

    #[test]
    fn turn_sides_are_the_thesis_ones() {
        let course = 0.0;
        let t = |class, v_o: Vec2| {
            turn_direction(
                class,
                false,
                &cone_north(v_o, THESIS_ALPHA0, 0.0),
                course,
                &p(),
            )
        };
        let star = Action::Turn(Side::Starboard);
        assert_eq!(t(Situation::HeadOn, Vec2::new(-3.0, 0.0)), star);
        assert_eq!(t(Situation::CrossingGiveWay, Vec2::new(0.0, -3.0)), star);
        assert_eq!(
            t(Situation::CrossingStandOn, Vec2::new(0.0, 3.0)),
            Action::KeepCourse
        );
        assert_eq!(
            t(Situation::BeingOvertaken, Vec2::new(7.0, 0.0)),
            Action::NoAction
        );
        // Overtaking with ε_overtake = 0 (chapter 9): port while the course is in the cone.
        let overtake = cone_north(Vec2::new(3.0, 0.0), THESIS_ALPHA0, 0.0);
        assert!(overtake.contains(course));
        let a = turn_direction(Situation::Overtaking, false, &overtake, course, &p());
        assert_eq!(a, Action::Turn(Side::Port));
        // With ε_overtake larger than the starboard way out, starboard (5.25).
        let to_star = wrap_angle(overtake.starboard() - course);
        let eps = ColregsParams {
            epsilon_overtake: to_star + 0.01,
            ..p()
        };
        let a = turn_direction(Situation::Overtaking, false, &overtake, course, &eps);
        assert_eq!(a, Action::Turn(Side::Starboard));
        let eps = ColregsParams {
            epsilon_overtake: to_star - 0.01,
            ..p()
        };
        let a = turn_direction(Situation::Overtaking, false, &overtake, course, &eps);
        assert_eq!(a, Action::Turn(Side::Port));
    }

    #[test]
    fn static_obstacles_take_the_shortest_way_out_with_a_starboard_tie() {
        let params = p();
        // Straight ahead: both ways equal, starboard (8.1, 8.2.1).
        let c = cone_north(Vec2::zeros(), THESIS_ALPHA0, 0.0);
        let a = turn_direction(Situation::Static, false, &c, 0.0, &params);
        assert_eq!(a, Action::Turn(Side::Starboard));
        // Obstacle slightly to starboard: the port way is shorter, but by less than the
        // tie tolerance, so still starboard …
        let c = cone_north(Vec2::zeros(), THESIS_ALPHA0, 5.0);
        let diff = wrap_angle(c.starboard()).abs() - wrap_angle(c.port()).abs();
        assert!(diff > 0.0 && diff < params.tie_tolerance, "{diff}");
        assert_eq!(
            shortest_way_out(&c, 0.0, params.tie_tolerance),
            Side::Starboard
        );
        // … and port with no tolerance.
        assert_eq!(shortest_way_out(&c, 0.0, 0.0), Side::Port);
        // Well to starboard: port, whatever the (default) tolerance.
        let c = cone_north(Vec2::zeros(), THESIS_ALPHA0, 60.0);
        assert_eq!(shortest_way_out(&c, 0.0, params.tie_tolerance), Side::Port);
        // Mirror image: starboard.
        let c = cone_north(Vec2::zeros(), THESIS_ALPHA0, -60.0);
        assert_eq!(
            shortest_way_out(&c, 0.0, params.tie_tolerance),
            Side::Starboard
        );
    }

    #[test]
    fn critical_mode_takes_the_shortest_way_out_whatever_the_class() {
        // Stand-on vessel from port (eastbound) slightly to starboard of the course: the
        // critical cone (7π/24) is left the short way, to port, although head-on/give-way
        // would say starboard.
        let c = cone_north(Vec2::new(0.0, 3.0), THESIS_CRITICAL_ALPHA0, 0.0);
        let by_shortest = shortest_way_out(&c, 0.0, p().tie_tolerance);
        for class in [
            Situation::CrossingStandOn,
            Situation::HeadOn,
            Situation::Overtaking,
            Situation::BeingOvertaken,
        ] {
            let a = turn_direction(class, true, &c, 0.0, &p());
            assert_eq!(a, Action::Turn(by_shortest));
        }
        // The eastbound obstacle shifts the cone to starboard, so the way out is to port.
        assert_eq!(by_shortest, Side::Port);
    }

    fn obs(encounter: Situation, tcpa: f64) -> Assessment {
        Assessment {
            encounter,
            critical: false,
            tcpa,
            distance: 5.0 * tcpa,
        }
    }

    #[test]
    fn conflicting_demands_follow_the_documented_rule() {
        let edges = cone_north(Vec2::zeros(), THESIS_ALPHA0, 20.0); // port way is shorter
        let course = 0.0;
        let r = |o: &[Assessment], blocked| resolve(o, &edges, course, blocked, &p());
        let free = Blocked::default();
        use Situation::{
            BeingOvertaken, CrossingGiveWay, CrossingStandOn, HeadOn, Overtaking, Static,
        };

        // The thesis' example: give-way + stand-on → starboard, decided by the give-way
        // vessel even though the stand-on one is more urgent.
        let d = r(
            &[obs(CrossingStandOn, 20.0), obs(CrossingGiveWay, 60.0)],
            free,
        );
        assert_eq!(d.action, Action::Turn(Side::Starboard));
        assert_eq!((d.rule, d.decided_by), (Rule::StarboardObligation, Some(1)));
        // Two starboard duties: the smaller TCPA names the decider.
        let d = r(&[obs(HeadOn, 50.0), obs(CrossingGiveWay, 30.0)], free);
        assert_eq!(d.decided_by, Some(1));
        // Overtaking + stand-on → starboard by Rule 17(c).
        let d = r(&[obs(Overtaking, 40.0), obs(CrossingStandOn, 80.0)], free);
        assert_eq!(d.action, Action::Turn(Side::Starboard));
        assert_eq!(
            (d.rule, d.decided_by),
            (Rule::OvertakingWithStandOn, Some(1))
        );
        // Overtaking + being overtaken → port (5.25 with ε = 0).
        let d = r(&[obs(BeingOvertaken, 10.0), obs(Overtaking, 40.0)], free);
        assert_eq!(d.action, Action::Turn(Side::Port));
        assert_eq!((d.rule, d.decided_by), (Rule::Overtaking, Some(1)));
        // Stand-on + being overtaken → keep course.
        let d = r(
            &[obs(BeingOvertaken, 10.0), obs(CrossingStandOn, 40.0)],
            free,
        );
        assert_eq!((d.action, d.rule), (Action::KeepCourse, Rule::StandOn));
        // Being overtaken only → nothing.
        let d = r(&[obs(BeingOvertaken, 10.0)], free);
        assert_eq!((d.action, d.rule), (Action::NoAction, Rule::BeingOvertaken));
        // A buoy next to a head-on vessel does not decide: starboard although the port way
        // out of the merged cone is shorter.
        let d = r(&[obs(Static, 5.0), obs(HeadOn, 60.0)], free);
        assert_eq!(d.action, Action::Turn(Side::Starboard));
        assert_eq!(d.decided_by, Some(1));
        // Static only → shortest way out, here port.
        let d = r(&[obs(Static, 30.0), obs(Static, 20.0)], free);
        assert_eq!(d.action, Action::Turn(Side::Port));
        assert_eq!((d.rule, d.decided_by), (Rule::StaticOnly, Some(1)));
        // A critical member overrides every obligation: the shortest way out.
        let mut crit = obs(CrossingStandOn, 25.0);
        crit.critical = true;
        let d = r(&[obs(HeadOn, 10.0), crit], free);
        assert_eq!(d.action, Action::Turn(Side::Port));
        assert_eq!((d.rule, d.decided_by), (Rule::Critical, Some(1)));
        // Nothing given → no action.
        let d = r(&[], free);
        assert_eq!(
            (d.action, d.rule, d.decided_by),
            (Action::NoAction, Rule::NoObstacle, None)
        );
    }

    #[test]
    fn a_blocked_demanded_side_is_swapped_and_reported() {
        let edges = cone_north(Vec2::zeros(), THESIS_ALPHA0, 0.0);
        let o = [obs(Situation::CrossingGiveWay, 30.0)];
        let star_blocked = Blocked {
            port: false,
            starboard: true,
        };
        let d = resolve(&o, &edges, 0.0, star_blocked, &p());
        assert_eq!(d.action, Action::Turn(Side::Port));
        assert!(d.swapped && !d.both_blocked);
        let both = Blocked {
            port: true,
            starboard: true,
        };
        let d = resolve(&o, &edges, 0.0, both, &p());
        assert_eq!(d.action, Action::Turn(Side::Starboard));
        assert!(!d.swapped && d.both_blocked);
        // Keeping course is not affected by blocked edges.
        let o = [obs(Situation::CrossingStandOn, 30.0)];
        let d = resolve(&o, &edges, 0.0, both, &p());
        assert_eq!(d.action, Action::KeepCourse);
        assert!(!d.swapped && !d.both_blocked);
    }

    #[test]
    fn a_single_obstacle_resolves_like_turn_direction() {
        use Situation::{
            BeingOvertaken, CrossingGiveWay, CrossingStandOn, HeadOn, Overtaking, Static,
        };
        for class in [
            Static,
            HeadOn,
            CrossingGiveWay,
            CrossingStandOn,
            Overtaking,
            BeingOvertaken,
        ] {
            for critical in [false, true] {
                for offset in [-40.0, 0.0, 3.0, 40.0] {
                    let edges = cone_north(Vec2::new(1.0, 2.0), THESIS_ALPHA0, offset);
                    let mut a = obs(class, 30.0);
                    a.critical = critical;
                    let d = resolve(&[a], &edges, 0.0, Blocked::default(), &p());
                    let t = turn_direction(class, critical, &edges, 0.0, &p());
                    assert_eq!(d.action, t, "{class:?} critical {critical} offset {offset}");
                    assert_eq!(d.decided_by, Some(0));
                }
            }
        }
    }

    #[test]
    fn params_validate() {
        assert!(p().validate().is_ok());
        let bad = ColregsParams {
            tie_tolerance: -0.1,
            ..p()
        };
        assert!(bad.validate().is_err());
        let bad = ColregsParams {
            static_speed: f64::NAN,
            ..p()
        };
        assert!(bad.validate().is_err());
    }
}
