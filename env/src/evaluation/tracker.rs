//! The running judgement of one encounter, [`EncounterEvaluator`]: started when the
//! other comes within `colregs.range` (the situation frozen then), updated every physics
//! step — manoeuvre excursions, the stand-on window of Rule 17, the bow crossing, the
//! history at the closest range — without allocating. The [`verdict`](super::verdict)
//! module turns what it kept into scores and flags.

use super::{classify, EvaluatorParams, Situation};
use crate::evaluation::ColregsEvalParams;
use crate::geometry::{angle_between, cpa, cross, Cpa, Vec2};
use crate::math;

/// Which course changes count as the manoeuvre of a situation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub(super) enum Side {
    /// Starboard course change only (head-on).
    StarboardCourse,
    /// Starboard course change or speed reduction (crossing give-way).
    Starboard,
    /// Course change to either side or speed reduction (overtaking).
    Either,
}

impl Side {
    fn of(situation: Situation, params: &EvaluatorParams) -> Self {
        match situation {
            Situation::HeadOn => Side::StarboardCourse,
            Situation::Overtaking if params.overtake_either_side => Side::Either,
            _ => Side::Starboard,
        }
    }
}

/// One manoeuvre excursion: where it began and how large it grew (m, 1 = apparent).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct Excursion {
    pub(super) onset_range: f64,
    pub(super) onset_t: f64,
    pub(super) peak: f64,
}

impl Excursion {
    /// No excursion (peak 0).
    const NONE: Self = Self {
        onset_range: 0.0,
        onset_t: 0.0,
        peak: 0.0,
    };
}

/// What own ship did up to one sample; copied at every new minimum range so that the
/// copy holds the history up to the CPA.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct History {
    /// First apparent excursion, or the largest so far.
    pub(super) judged: Excursion,
    /// `judged` is apparent (and frozen).
    pub(super) apparent: bool,
    /// Largest m so far.
    pub(super) max_measure: f64,
    /// Largest course change towards the side that counts [rad].
    pub(super) course_change: f64,
    /// Largest speed reduction [m/s].
    pub(super) speed_reduction: f64,
    /// Largest port course change before the first apparent excursion [rad].
    pub(super) port_before: f64,
    /// Largest |Δχ| [rad] and |ΔU| [m/s] while the stand-on window was closed.
    pub(super) stand_on_course: f64,
    pub(super) stand_on_speed: f64,
    /// Largest port Δχ [rad] under Rule 17(a)(ii) with the other on the port side.
    pub(super) stand_on_port: f64,
    /// Time [s] of this sample.
    pub(super) t: f64,
    /// Its geometry (β and α are derived from it for the verdict).
    pub(super) geometry: Geometry,
}

impl History {
    const EMPTY: Self = Self {
        judged: Excursion::NONE,
        apparent: false,
        max_measure: 0.0,
        course_change: 0.0,
        speed_reduction: 0.0,
        port_before: 0.0,
        stand_on_course: 0.0,
        stand_on_speed: 0.0,
        stand_on_port: 0.0,
        t: 0.0,
        geometry: Geometry::ZERO,
    };
}

/// The geometry of one sample, kept as vectors so the per-step update needs no `atan2`;
/// the bearing β and aspect α are derived from it when a verdict is asked for.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct Geometry {
    /// Other minus own position [m].
    rel: Vec2,
    /// Own velocity direction (last one while at rest) [m/s, any length].
    dir: Vec2,
    /// The other's velocity direction (last one while at rest) [m/s, any length].
    other_dir: Vec2,
}

impl Geometry {
    const ZERO: Self = Self {
        rel: Vec2::new(0.0, 0.0),
        dir: Vec2::new(0.0, 0.0),
        other_dir: Vec2::new(0.0, 0.0),
    };

    /// Relative bearing β [rad] of the other from own course, clockwise positive.
    pub(super) fn bearing(&self) -> f64 {
        angle_between(&self.dir, &self.rel)
    }

    /// Aspect α [rad]: bearing of own ship from the other's course.
    pub(super) fn aspect(&self) -> f64 {
        angle_between(&self.other_dir, &-self.rel)
    }

    /// The other is on own port side (β < 0), from the sign of a cross product.
    fn other_to_port(&self) -> bool {
        cross(&self.dir, &self.rel) < 0.0
    }

    /// Own ship is ahead of the other's beam (|α| < π/2) and on which side (α > 0), from
    /// the signs of the dot and cross products: no `atan2`.
    fn ahead_and_starboard_of_other(&self) -> (bool, bool) {
        let to_own = -self.rel;
        (
            self.other_dir.dot(&to_own) > 0.0,
            cross(&self.other_dir, &to_own) > 0.0,
        )
    }
}

/// The running judgement of one encounter ([`evaluation`](super) doc): `Copy`, fixed size, no heap, so
/// an episode keeps one per obstacle slot. [`Default`] is idle (never started).
///
/// ```
/// use colav_env::evaluation::ColregsEvalParams;
/// use colav_env::evaluation::{EncounterEvaluator, EvaluatorParams, Situation};
/// use colav_env::geometry::Vec2;
/// let (params, colregs) = (EvaluatorParams::default(), ColregsEvalParams::default());
/// let (v, v_o) = (Vec2::new(5.0, 0.0), Vec2::new(-5.0, 0.0));
/// // Own ship is a 25 m system circle around the origin.
/// let r_sys = 25.0;
/// let mut ev = EncounterEvaluator::start(
///     &params, &colregs, r_sys, 0.0, &Vec2::zeros(), &v, &Vec2::new(500.0, -10.0), &v_o,
/// );
/// assert_eq!(ev.situation(), Situation::HeadOn);
/// ev.update(&params, 0.1, &Vec2::new(0.5, 0.0), &v, &Vec2::new(499.5, -10.0), &v_o);
/// assert!(ev.verdict(&params).r_min < 500.0 - r_sys);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EncounterEvaluator {
    pub(super) situation: Situation,
    pub(super) side: Side,
    /// The other was seen to make a readily apparent manoeuvre (stand-on situations).
    pub(super) other_apparent: bool,
    pub(super) r_collision: f64,
    /// System radius R_sys [m]: ranges are ‖p_o − p‖ − R_sys.
    pub(super) r_sys: f64,
    /// Own velocity at the start (its direction is the reference course χ₀) [m/s].
    v0: Vec2,
    speed0: f64,
    /// The other's velocity at the start [m/s] (stand-on situations judge its manoeuvre).
    other_v0: Vec2,
    pub(super) dcpa0: f64,
    /// Range [m] and time [s] at which the stand-on window opened; infinite while closed.
    pub(super) window_range: f64,
    pub(super) window_t: f64,
    /// Open excursion, if `in_excursion`.
    current: Excursion,
    in_excursion: bool,
    now: History,
    pub(super) at_cpa: History,
    pub(super) r_min: f64,
    pub(super) last_range: f64,
    pub(super) diverging: bool,
    /// Whether the previous sample was ahead of the other's beam, and on its starboard.
    prev_ahead: Option<(bool, bool)>,
    pub(super) bow_crossing_range: Option<f64>,
}

impl Default for EncounterEvaluator {
    fn default() -> Self {
        Self::IDLE
    }
}

impl EncounterEvaluator {
    /// Not started: `update` does nothing, the verdict is neutral.
    pub const IDLE: Self = Self {
        situation: Situation::None,
        side: Side::Starboard,
        other_apparent: false,
        r_collision: 0.0,
        r_sys: 0.0,
        v0: Vec2::new(0.0, 0.0),
        speed0: 0.0,
        other_v0: Vec2::new(0.0, 0.0),
        dcpa0: f64::INFINITY,
        window_range: f64::INFINITY,
        window_t: f64::INFINITY,
        current: Excursion::NONE,
        in_excursion: false,
        now: History::EMPTY,
        at_cpa: History::EMPTY,
        r_min: f64::INFINITY,
        last_range: f64::INFINITY,
        diverging: false,
        prev_ahead: None,
        bow_crossing_range: None,
    };

    /// Starts the evaluation at time `t` \[s\] from own position/velocity (`p`, `v`), own
    /// system radius `r_sys` \[m\] ([`evaluation`](super) doc, **One geometry**; 0 for a point) and the
    /// other's position/velocity (`p_o`, `v_o`) [m, m/s], freezing the situation
    /// [`classify`] gives now. The start sample is the first update.
    #[allow(clippy::too_many_arguments)] // one sample of two vessels, as `update`, plus R_sys
    pub fn start(
        params: &EvaluatorParams,
        colregs: &ColregsEvalParams,
        r_sys: f64,
        t: f64,
        p: &Vec2,
        v: &Vec2,
        p_o: &Vec2,
        v_o: &Vec2,
    ) -> Self {
        let situation = classify(p, v, p_o, v_o, colregs);
        Self::start_as(params, situation, r_sys, t, p, v, p_o, v_o)
    }

    /// [`start`](Self::start) with a situation the caller already froze (the episode's
    /// `classify` result). [`Situation::None`] gives [`IDLE`](Self::IDLE).
    #[allow(clippy::too_many_arguments)] // as `start`
    pub fn start_as(
        params: &EvaluatorParams,
        situation: Situation,
        r_sys: f64,
        t: f64,
        p: &Vec2,
        v: &Vec2,
        p_o: &Vec2,
        v_o: &Vec2,
    ) -> Self {
        if situation == Situation::None {
            return Self::IDLE;
        }
        let rel = p_o - p;
        let mut ev = Self {
            situation,
            side: Side::of(situation, params),
            r_collision: params.r_collision,
            r_sys,
            v0: *v,
            speed0: v.norm(),
            other_v0: *v_o,
            dcpa0: cpa(&rel, &(v_o - v)).dcpa - r_sys,
            now: History {
                geometry: Geometry {
                    rel,
                    dir: *v,
                    other_dir: *v_o,
                },
                ..History::EMPTY
            },
            ..Self::IDLE
        };
        ev.update(params, t, p, v, p_o, v_o);
        ev
    }

    /// This evaluator with collision range `r_collision` \[m\] (from the system circle: the
    /// obstacle radius the caller knows) in place of `params.r_collision`.
    pub fn with_collision_range(mut self, r_collision: f64) -> Self {
        self.r_collision = r_collision;
        self
    }

    /// Whether the evaluation has started.
    pub fn is_started(&self) -> bool {
        self.situation != Situation::None
    }

    /// The frozen situation ([`Situation::None`] before the start).
    pub fn situation(&self) -> Situation {
        self.situation
    }

    /// Adds the sample at time `t` \[s\] (after the previous one): own position/velocity
    /// (`p`, `v`) and the other's (`p_o`, `v_o`) [m, m/s]. Allocation-free; does nothing
    /// before the start.
    pub fn update(
        &mut self,
        params: &EvaluatorParams,
        t: f64,
        p: &Vec2,
        v: &Vec2,
        p_o: &Vec2,
        v_o: &Vec2,
    ) {
        if !self.is_started() {
            return;
        }
        let rel = p_o - p;
        let range = rel.norm() - self.r_sys;
        let speed = v.norm();
        let g = &mut self.now.geometry;
        g.rel = rel;
        // A course is undefined at rest: keep the last one.
        if speed > 1e-6 {
            g.dir = *v;
            if self.v0.norm() <= 1e-6 {
                // Started at rest: the first course sailed is the reference.
                self.v0 = *v;
            }
        }
        if v_o.norm() > 1e-6 {
            g.other_dir = *v_o;
        }
        // One atan2 per sample: χ − χ₀ from the velocity vectors; β and α wait for the
        // verdict.
        let dchi = angle_between(&self.v0, &g.dir);
        let du = speed - self.speed0;
        self.track_manoeuvre(params, range, t, dchi, du);
        if self.situation.stands_on() {
            self.track_stand_on(params, range, t, &cpa(&rel, &(v_o - v)), v_o, dchi, du);
        }
        self.now.t = t;
        self.track_bow_crossing(params, range);
        if range < self.r_min {
            self.r_min = range;
            self.at_cpa = self.now;
        }
        self.last_range = range;
        self.diverging = rel.dot(&(v_o - v)) > 0.0;
    }

    /// Opens, grows and closes manoeuvre excursions and keeps the judged one.
    fn track_manoeuvre(
        &mut self,
        params: &EvaluatorParams,
        range: f64,
        t: f64,
        dchi: f64,
        du: f64,
    ) {
        let toward = match self.side {
            Side::Either => dchi.abs(),
            Side::Starboard | Side::StarboardCourse => dchi.max(0.0),
        };
        let slower = if self.side == Side::StarboardCourse {
            0.0
        } else {
            (-du).max(0.0)
        };
        let measure = (toward / params.apparent_course_change_for(self.situation))
            .max(slower / params.apparent_speed_change);
        let detectable =
            toward >= params.detectable_course_change || slower >= params.detectable_speed_change;
        let h = &mut self.now;
        if !h.apparent {
            h.port_before = h.port_before.max((-dchi).max(0.0));
        }
        h.max_measure = h.max_measure.max(measure);
        h.course_change = h.course_change.max(toward);
        h.speed_reduction = h.speed_reduction.max((-du).max(0.0));
        if !detectable {
            self.in_excursion = false;
            return;
        }
        if !self.in_excursion {
            self.in_excursion = true;
            self.current = Excursion {
                onset_range: range,
                onset_t: t,
                peak: 0.0,
            };
        }
        self.current.peak = self.current.peak.max(measure);
        if !h.apparent && self.current.peak > h.judged.peak {
            h.judged = self.current;
            h.apparent = self.current.peak >= 1.0;
        }
    }

    /// Rule 17 ([`evaluation`](super) doc, **Stand-on window**): opens the window, and counts own course
    /// and speed changes while it is closed and port turns under 17(a)(ii) after.
    /// `c` is the CPA predicted from this sample (centre to centre), `v_o` the other's
    /// velocity [m/s].
    #[allow(clippy::too_many_arguments)] // one sample, split as `update` computed it
    fn track_stand_on(
        &mut self,
        params: &EvaluatorParams,
        range: f64,
        t: f64,
        c: &Cpa,
        v_o: &Vec2,
        dchi: f64,
        du: f64,
    ) {
        if !self.window_open() {
            // The give-way vessel's manoeuvre, on its velocity: a course change of its
            // Δχ_app (cos test, no atan2) or a speed reduction of ΔU_app.
            let (u0, u) = (self.other_v0.norm(), v_o.norm());
            let other_app = params.apparent_course_change_for(match self.situation {
                Situation::BeingOvertaken => Situation::Overtaking,
                s => s,
            });
            let turned =
                u0 > 1e-6 && u > 1e-6 && self.other_v0.dot(v_o) < u0 * u * math::cos(other_app);
            self.other_apparent |= turned || u0 - u >= params.apparent_speed_change;
            let in_extremis = range < params.critical_range;
            let due = range <= params.stand_on_window_range
                || (c.tcpa > 0.0 && c.tcpa <= params.stand_on_window_time);
            if in_extremis || (due && !self.other_apparent) {
                self.window_range = range;
                self.window_t = t;
            }
        }
        let open = self.window_open();
        let h = &mut self.now;
        if !open {
            h.stand_on_course = h.stand_on_course.max(dchi.abs());
            h.stand_on_speed = h.stand_on_speed.max(du.abs());
        } else if self.situation == Situation::CrossingStandOn
            && range >= params.critical_range
            && h.geometry.other_to_port()
        {
            h.stand_on_port = h.stand_on_port.max((-dchi).max(0.0));
        }
    }

    /// Whether the stand-on window has opened.
    pub(super) fn window_open(&self) -> bool {
        self.window_t.is_finite()
    }

    /// Records the first crossing of the other's bow line within `crossing_ahead_range`.
    fn track_bow_crossing(&mut self, params: &EvaluatorParams, range: f64) {
        let (ahead_now, starboard_now) = self.now.geometry.ahead_and_starboard_of_other();
        let Some((ahead_prev, starboard_prev)) =
            self.prev_ahead.replace((ahead_now, starboard_now))
        else {
            return;
        };
        if self.situation == Situation::Static
            || self.bow_crossing_range.is_some()
            || range > params.crossing_ahead_range
        {
            return;
        }
        // The aspect changed sign while own ship stayed ahead of the other's beam.
        if ahead_prev && ahead_now && starboard_prev != starboard_now {
            self.bow_crossing_range = Some(range);
        }
    }
}
