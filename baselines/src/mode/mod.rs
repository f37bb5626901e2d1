//! The collision-avoidance mode machine of thesis 5.2, 5.4.2 and 5.7: entry (5.12),
//! critical mode (5.26)–(5.27), exit (5.13)–(5.15) with the side condition of erratum E13, and the
//! CPA-time hysteresis (5.29, corrected by erratum E1) plus a configurable margin.
//!
//! Each decision step the policy builds a [`Perception`] — the compensated extended vision
//! cones of the obstacles in range, merged (5.6) — and [`ModeState::update`] applies the
//! rules:
//! - **Entry** (5.12): in path following, when the nominal desired course χ_d lies inside a
//!   merged cone of obstacles within d_ca. The side comes from [`crate::colregs::resolve`] over
//!   the cone's members (static → shortest way out (5.16), COLREGs classes (5.17)–(5.25),
//!   our rule for conflicting classes). A cone of vessels that are only overtaking us
//!   asks for no action, so no entry.
//! - **Critical** (5.26): whenever the course being steered (χ_d, the avoidance course, or
//!   the stand-on course) is inside a merged cone of an obstacle within d_critical — or,
//!   while standing on, of one at most `stand_on_critical_time` from its CPA (ours, see
//!   [`CaaParams::stand_on_critical_time`]). The side is the shortest way out (5.27) of
//!   the cone built with the critical α₀.
//! - **Exit** (5.13)–(5.15), erratum E13: once the hysteresis t₁ + t_CPA(t₁) + margin has
//!   elapsed, χ_d is inside no cone, and χ_d has passed the chosen edge of the cone that
//!   holds the triggering obstacle (j = 1: wrap(χ_d − χ⁽¹⁾) ≤ 0; j = 2: wrap(χ_d − χ⁽²⁾) ≥ 0).
//!
//! The chosen side is kept for the whole encounter; the avoidance course follows the
//! chosen edge continuously (γ_new is updated every decision).
//!
//! The concerns: [`params`] (the tuning, [`CaaParams`]), [`perception`] (the cones of one
//! decision step, [`perceive`]) and, here, the machine itself ([`ModeState`]).

pub mod params;
pub mod perception;

pub use params::CaaParams;
pub use perception::{perceive, perceive_with, Perception, SeenCone, SeenCones};

use colav_env::limits::MAX_OBSTACLES;
use serde::{Deserialize, Serialize};

use crate::caa::{MergedCone, Side};
use crate::colregs::{resolve, Action, Blocked, Rule};

colav_env::named_enum! {
    ("mode", "policy mode", serde);
    /// Where the policy is. Its code (0 path following, 1 collision avoidance, 2 critical) is
    /// the CLI's `mode` column; names and codes: `colav_env::vocabulary`.
    #[derive(Default)]
    pub enum Mode {
        /// Following the waypoint path (mode 0).
        #[default]
        PathFollowing,
        /// Collision-avoidance mode (mode 1).
        CollisionAvoidance,
        /// Critical mode (mode 2).
        Critical,
    }
}

/// Which path update is used in collision-avoidance mode (thesis 6.3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Suggestion {
    /// (6.56): a new line from the barycenter; back to the original path at the grown θ.
    One,
    /// (6.57): a new line from the path point; afterwards a new leg to the next waypoint.
    #[default]
    Two,
}

/// State of the mode machine of one episode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeState {
    /// Current mode.
    pub mode: Mode,
    /// What the baseline does in the current encounter.
    pub action: Action,
    /// Obstacles (bit mask) whose cone triggered the current encounter.
    pub trigger: u8,
    /// Entry time t₁ \[s\].
    pub entered_at: f64,
    /// Earliest exit time t₁ + t_CPA(t₁) + margin \[s\] (5.29, erratum E1).
    pub hold_until: f64,
    /// Stand-on course χ_b(t₁) \[rad\] (5.23a).
    pub keep_course: f64,
    /// Stand-on speed U_b(t₁) [m/s] (5.23b).
    pub keep_speed: f64,
    /// Current avoidance course χ_dca⁽ʲ⁾ \[rad\] (the chosen edge).
    pub avoidance_course: f64,
    /// Rule of [`resolve`] that decided the current encounter.
    pub rule: Rule,
    /// Entries into collision avoidance per obstacle (chattering check).
    pub entries: [u16; MAX_OBSTACLES],
}

impl Default for ModeState {
    fn default() -> Self {
        Self {
            mode: Mode::PathFollowing,
            action: Action::NoAction,
            trigger: 0,
            entered_at: 0.0,
            hold_until: 0.0,
            keep_course: 0.0,
            keep_speed: 0.0,
            avoidance_course: 0.0,
            rule: Rule::NoObstacle,
            entries: [0; MAX_OBSTACLES],
        }
    }
}

/// What changed in one update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    /// Nothing.
    Stay,
    /// Entered collision avoidance (or critical) from path following.
    Enter,
    /// Went from collision avoidance to critical.
    Escalate,
    /// Back to path following.
    Exit,
    /// Still avoiding, but the avoidance line must be re-planned onto the current
    /// avoidance course (the obstacle manoeuvred, or the encounter changed cone).
    Replan,
}

impl ModeState {
    /// The course the policy is steering now: χ_d in path following, the avoidance edge
    /// when turning, the held course when standing on. (The policy passes the course its
    /// avoidance line actually has to [`ModeState::update`]; this is the mode machine's own
    /// view, without the line.)
    pub fn steered_course(&self, chi_d: f64) -> f64 {
        match (self.mode, self.action) {
            (Mode::PathFollowing, _) => chi_d,
            (_, Action::KeepCourse) => self.keep_course,
            (_, Action::Turn(_)) => self.avoidance_course,
            (_, Action::NoAction) => chi_d,
        }
    }

    /// One decision of the mode machine at time `t` \[s\]. `chi_d` \[rad\] is the course the
    /// policy steers when it does not avoid (the nominal LOS course, or its own rejoin
    /// leg's); `line` \[rad\], while turning, is the direction of the avoidance line actually
    /// followed (its target while its inscribed circle still turns), `None` otherwise.
    ///
    /// Every cone is checked against the course actually steered at every decision:
    /// - **critical** (5.26): from any mode but critical, when that course lies inside a
    ///   merged cone holding an obstacle within d_critical (or, standing on, one close in
    ///   time); a turn already under way keeps its side when that edge is realisable
    ///   (reversing a 2.2°/s turn costs twice the time and swings the formation);
    /// - **re-plan** (ours, [`CaaParams::replan_margin`]): turning, when the line lies
    ///   inside the cone being avoided by more than the margin → [`Transition::Replan`] to
    ///   the current edge; when it lies inside the cone of *other* obstacles, the encounter
    ///   switches to that cone with the side [`resolve`] gives for it (unless that asks for
    ///   no turn), also as a re-plan.
    pub fn update(
        &mut self,
        params: &CaaParams,
        per: &Perception,
        t: f64,
        chi_d: f64,
        line: Option<f64>,
    ) -> Transition {
        // Follow the chosen edge of the cone that holds the triggering obstacles first, so
        // the tests below see the current edge.
        if self.mode != Mode::PathFollowing {
            if let (Action::Turn(side), Some(c)) = (self.action, self.holding_cone(per)) {
                self.avoidance_course = c.edges.edge(side);
            }
        }
        let steered = match (self.mode, self.action, line) {
            (Mode::PathFollowing, _, _) => chi_d,
            (_, Action::Turn(_), Some(l)) => l,
            _ => self.steered_course(chi_d),
        };
        if let Some(transition) = self.escalate(params, per, t, steered) {
            return transition;
        }
        match self.mode {
            Mode::PathFollowing => self.enter(params, per, t, chi_d),
            Mode::CollisionAvoidance | Mode::Critical => {
                if let Some(transition) = self.replan(params, per, t, steered) {
                    return transition;
                }
                self.try_exit(params, per, t, chi_d)
            }
        }
    }

    /// Critical (5.26): `steered` inside a normal merged cone of an obstacle within
    /// d_critical (or urgent while standing on). Already critical, only a cone of other
    /// obstacles than the ones being avoided can start a new critical encounter.
    fn escalate(
        &mut self,
        params: &CaaParams,
        per: &Perception,
        t: f64,
        steered: f64,
    ) -> Option<Transition> {
        let c = per.merged.containing(steered)?;
        if self.mode == Mode::Critical && c.members & self.trigger != 0 {
            return None;
        }
        // A line being followed escalates only once it is inside by the re-plan margin,
        // like the re-plan itself: a line exactly on a drifting edge is no emergency.
        let m = params.replan_margin;
        if matches!(self.action, Action::Turn(_))
            && !(params.replan && c.contains(steered - m) && c.contains(steered + m))
        {
            return None;
        }
        // Standing on, an obstacle close in time is critical too (`stand_on_critical_time`).
        let urgent = if self.action == Action::KeepCourse {
            per.urgent
        } else {
            0
        };
        let close = members(c, per.count)
            .filter(|&j| per.assessments[j].critical || urgent & (1 << j) != 0)
            .fold(0u8, |m, j| m | 1 << j);
        if close == 0 {
            return None;
        }
        let was_pf = self.mode == Mode::PathFollowing;
        let cc = critical_cone_of(per, close, c);
        let side = match self.action {
            Action::Turn(side) if !was_pf && (cc.avoidable(side) || cc.is_full()) => side,
            _ => crate::colregs::shortest_way_out(
                &cc.edges,
                per.course,
                params.colregs.tie_tolerance,
            ),
        };
        self.begin(
            params,
            per,
            t,
            close,
            Action::Turn(side),
            Rule::Critical,
            was_pf,
        );
        self.mode = Mode::Critical;
        self.avoidance_course = cc.edges.edge(side);
        Some(if was_pf {
            Transition::Enter
        } else {
            Transition::Escalate
        })
    }

    /// Entry (5.12): in path following, `chi_d` inside a merged cone whose COLREGs
    /// decision asks for an action.
    fn enter(&mut self, params: &CaaParams, per: &Perception, t: f64, chi_d: f64) -> Transition {
        let Some(c) = per.merged.containing(chi_d) else {
            return Transition::Stay;
        };
        let decision = decide(params, per, c);
        if decision.action == Action::NoAction {
            return Transition::Stay;
        }
        self.take(params, per, t, c, decision, true);
        Transition::Enter
    }

    /// Re-planning while turning (see [`ModeState::update`]).
    fn replan(
        &mut self,
        params: &CaaParams,
        per: &Perception,
        t: f64,
        steered: f64,
    ) -> Option<Transition> {
        let Action::Turn(side) = self.action else {
            return None;
        };
        if !params.replan {
            return None;
        }
        let cones = if self.mode == Mode::Critical {
            &per.merged_critical
        } else {
            &per.merged
        };
        let m = params.replan_margin;
        // Inside by more than the margin: the margin both ways must be inside too.
        let deep = |c: &&MergedCone| c.contains(steered - m) && c.contains(steered + m);
        if let Some(c) = cones.containing(steered).filter(deep) {
            if c.members & self.trigger != 0 {
                self.avoidance_course = c.edges.edge(side);
                return Some(Transition::Replan);
            }
        }
        // A cone of other obstacles (normal α₀; one holding a critical obstacle was taken
        // by `escalate`) across the line: a new encounter, decided by COLREGs.
        let c = per
            .merged
            .containing(steered)
            .filter(deep)
            .filter(|c| c.members & self.trigger == 0)?;
        let decision = decide(params, per, c);
        if !matches!(decision.action, Action::Turn(_)) {
            return None;
        }
        self.take(params, per, t, c, decision, false);
        Some(Transition::Replan)
    }

    /// Takes on the encounter of merged cone `c` as `decision` says, in collision-avoidance
    /// mode (`new_entry`: counted as an entry, which also restarts the hysteresis).
    fn take(
        &mut self,
        params: &CaaParams,
        per: &Perception,
        t: f64,
        c: &MergedCone,
        decision: crate::colregs::Decision,
        new_entry: bool,
    ) {
        self.begin(
            params,
            per,
            t,
            c.members,
            decision.action,
            decision.rule,
            new_entry,
        );
        self.mode = Mode::CollisionAvoidance;
        if let Action::Turn(side) = decision.action {
            self.avoidance_course = c.edges.edge(side);
        }
    }

    /// Exit (5.13)–(5.15), erratum E13, with the angular margin.
    fn try_exit(&mut self, params: &CaaParams, per: &Perception, t: f64, chi_d: f64) -> Transition {
        let holding = self.holding_cone(per);
        let m = params.exit_angle_margin;
        let side_cleared = match (self.action, holding) {
            (Action::Turn(Side::Starboard), Some(c)) => c.edges.cleared(Side::Starboard, chi_d - m),
            (Action::Turn(Side::Port), Some(c)) => c.edges.cleared(Side::Port, chi_d + m),
            _ => true,
        };
        let clear_of = |a: f64| per.merged.containing(a).is_none();
        let free = clear_of(chi_d) && clear_of(chi_d - m) && clear_of(chi_d + m) && side_cleared;
        if t >= self.hold_until && free {
            self.mode = Mode::PathFollowing;
            self.action = Action::NoAction;
            self.trigger = 0;
            return Transition::Exit;
        }
        Transition::Stay
    }

    /// The merged cone (critical cones in critical mode) that holds the obstacles which
    /// triggered the current encounter.
    fn holding_cone<'a>(&self, per: &'a Perception) -> Option<&'a MergedCone> {
        let cones = if self.mode == Mode::Critical {
            &per.merged_critical
        } else {
            &per.merged
        };
        cones
            .as_slice()
            .iter()
            .find(|c| c.members & self.trigger != 0)
    }

    #[allow(clippy::too_many_arguments)]
    fn begin(
        &mut self,
        params: &CaaParams,
        per: &Perception,
        t: f64,
        members_mask: u8,
        action: Action,
        rule: Rule,
        count_entry: bool,
    ) {
        let mut tcpa: f64 = 0.0;
        for j in 0..per.count {
            if members_mask & (1 << j) != 0 {
                tcpa = tcpa.max(per.assessments[j].tcpa);
                if count_entry {
                    self.entries[j] = self.entries[j].saturating_add(1);
                }
            }
        }
        if count_entry {
            self.entered_at = t;
            self.keep_course = per.course;
            self.keep_speed = per.speed;
        }
        self.trigger = members_mask;
        self.action = action;
        self.rule = rule;
        self.hold_until = self.hold_until.max(t + tcpa + params.hysteresis_margin);
        if count_entry {
            self.hold_until = t + tcpa + params.hysteresis_margin;
        }
    }
}

/// The COLREGs decision of [`resolve`] for the members of merged cone `c`.
fn decide(params: &CaaParams, per: &Perception, c: &MergedCone) -> crate::colregs::Decision {
    let mut list = [per.assessments[0]; MAX_OBSTACLES];
    let mut k = 0;
    for j in members(c, per.count) {
        list[k] = per.assessments[j];
        k += 1;
    }
    let blocked = Blocked {
        port: !c.avoidable(Side::Port),
        starboard: !c.avoidable(Side::Starboard),
    };
    resolve(&list[..k], &c.edges, per.course, blocked, &params.colregs)
}

/// Indices of the obstacles in merged cone `c`.
fn members(c: &MergedCone, count: usize) -> impl Iterator<Item = usize> + '_ {
    (0..count).filter(move |&j| c.has_member(j))
}

/// The critical merged cone holding any of `mask`, else `fallback` (the normal cone).
fn critical_cone_of(per: &Perception, mask: u8, fallback: &MergedCone) -> MergedCone {
    per.merged_critical
        .as_slice()
        .iter()
        .find(|c| c.members & mask != 0)
        .copied()
        .unwrap_or(*fallback)
}
