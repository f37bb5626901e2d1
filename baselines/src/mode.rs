//! The collision-avoidance mode machine of thesis 5.2, 5.4.2 and 5.7: entry (5.12),
//! critical mode (5.26)–(5.27), exit (5.13)–(5.15) with the side condition of E13, and the
//! CPA-time hysteresis (5.29, corrected E1) plus a configurable margin.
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
//! - **Exit** (5.13)–(5.15), E13: once the hysteresis t₁ + t_CPA(t₁) + margin has
//!   elapsed, χ_d is inside no cone, and χ_d has passed the chosen edge of the cone that
//!   holds the triggering obstacle (j = 1: wrap(χ_d − χ⁽¹⁾) ≤ 0; j = 2: wrap(χ_d − χ⁽²⁾) ≥ 0).
//!
//! The chosen side is kept for the whole encounter; the avoidance course follows the
//! chosen edge continuously (γ_new is updated every decision).

use colav_env::config::EnvConfig;
use colav_env::episode::{Episode, MAX_OBSTACLES};
use colav_env::geometry::cpa;
use serde::{Deserialize, Serialize};

use crate::caa::{
    alpha0_dynamic, best_passing_course, collision_courses, compensate_with, default_min_gap,
    merge_cones, CompensatedCone, Compensation, CpaReading, MergedCone, MergedCones, Side,
    VisionCone, THESIS_ALPHA0, THESIS_CRITICAL_ALPHA0,
};
use crate::colregs::{classify, resolve, Action, Assessment, Blocked, ColregsParams, Rule};
use colav_env::error::{check_positive, check_range, Result};

/// Where the policy is. Its code (0 path following, 1 collision avoidance, 2 critical) is
/// the CLI's `mode` column; names and codes: `colav_env::vocabulary`.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    strum::IntoStaticStr,
    strum::EnumString,
    strum::VariantArray,
    strum::EnumCount,
    strum::Display,
)]
#[strum(serialize_all = "snake_case")]
pub enum Mode {
    /// Following the waypoint path (mode 0).
    #[default]
    PathFollowing,
    /// Collision-avoidance mode (mode 1).
    CollisionAvoidance,
    /// Critical mode (mode 2).
    Critical,
}

colav_env::named_enum!(Mode, "mode", "policy mode");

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

/// Tuning of the CAA baseline. Defaults are the thesis' chapter-8 values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CaaParams {
    /// Collision-avoidance activation distance d_ca \[m\] (5.12b), counted from the system
    /// circle: an obstacle counts when ‖p_o − p_b‖ ≤ d_ca + R_sys (thesis 8: 300 m "in
    /// addition to" the formation half-width and hull radius).
    pub d_ca: f64,
    /// Critical distance d_critical \[m\] (5.26b), counted like d_ca (thesis: 150 m).
    pub d_critical: f64,
    /// Safety angle α₀ \[rad\] (5.11c) (thesis: π/8).
    pub alpha0: f64,
    /// Safety angle of the critical mode \[rad\] (thesis: 7π/24).
    pub critical_alpha0: f64,
    /// While standing on (5.23), an obstacle within d_ca whose time to CPA is at most this
    /// \[s\] also escalates to the critical mode (5.26), not only one within d_critical —
    /// not in the thesis; 0 restores its distance-only rule. With the sweep-limited turn
    /// rate (2.2°/s) d_critical = 150 m is too late at high closing speeds (at 8 m/s it
    /// leaves 19 s, in which the formation turns about 40°). COLREGs Rule 17(a)(ii) allows
    /// the stand-on vessel to act once the give-way vessel is seen not to. Default 45 s;
    /// the collision rates that chose it are in `docs/decisions.md` ("Time-based stand-on
    /// escalation").
    pub stand_on_critical_time: f64,
    /// Desired minimum distance δ \[m\] from the obstacle boundary: when set, α₀ comes from
    /// (5.28)/(5.31) instead of `alpha0`.
    pub delta: Option<f64>,
    /// Which distance (5.31) divides δ by (see [`CpaReading`]).
    pub delta_reading: CpaReading,
    /// Extra time \[s\] on top of the CPA-time hysteresis (5.29).
    pub hysteresis_margin: f64,
    /// Angular hysteresis of the exit \[rad\] (not in the thesis): χ_d must clear every cone,
    /// and pass the chosen edge, by this much. Without it a cone edge that swings back
    /// over χ_d as the geometry changes re-enters the mode seconds after the exit (seen in
    /// the chapter-9 overtaking experiment). Default 5°.
    pub exit_angle_margin: f64,
    /// Re-planning margin \[rad\] (not in the thesis): while avoiding, once the avoidance
    /// line's direction lies this far inside the cone of the obstacles being avoided (the
    /// obstacle manoeuvred, or a second one joined its cone), the line is re-planned onto
    /// the current edge through the same inscribed-circle turn. The thesis' line is never
    /// re-planned, which meets a manoeuvring obstacle with a course that has become a
    /// collision course. For a static or constant-velocity obstacle the line's bearing
    /// margin only grows (the bearing of the obstacle changes faster than the half-width
    /// asin(R/d) of its cone as d shrinks), so this never fires there. Default 2°.
    pub replan_margin: f64,
    /// Time-to-CPA trigger \[s\] beside d_ca (not in the thesis): an obstacle whose time to
    /// CPA is in (0, `ca_time`] counts as in range even beyond d_ca + R_sys, so the trigger
    /// range grows with the closing speed. With the sweep-limited turn rate (2.2°/s) a
    /// 45° turn takes about 20 s; at d_ca = 300 m a crosser closing at 7.5 m/s leaves 40 s.
    /// 0 restores the thesis' distance-only trigger (5.12b). Default 60 s (= d_ca / U_d).
    pub ca_time: f64,
    /// Whether the avoidance line is re-planned (`replan_margin`, and the escalation of a
    /// line being followed); false is the thesis' plan-once line. Default true.
    pub replan: bool,
    /// Compensation angle of the cone edges: `identity_5_4` (default, E6) or
    /// `as_printed_5_7`, only to reproduce the thesis' chapter-8 simulations (see
    /// [`Compensation`]).
    pub compensation: Compensation,
    /// Path update in collision-avoidance mode.
    pub suggestion: Suggestion,
    /// Inscribed circles (6.58)–(6.60) on avoidance path updates (radius `cfg.path.r_c`).
    pub circles: bool,
    /// Required clear distance between inflated obstacle circles for passing between them
    /// \[m\]; `None` is 2·R_sys ([`default_min_gap`]).
    pub min_gap: Option<f64>,
    /// COLREGs rules.
    pub colregs: ColregsParams,
}

impl Default for CaaParams {
    fn default() -> Self {
        Self {
            d_ca: 300.0,
            d_critical: 150.0,
            alpha0: THESIS_ALPHA0,
            critical_alpha0: THESIS_CRITICAL_ALPHA0,
            stand_on_critical_time: 45.0,
            delta: None,
            delta_reading: CpaReading::AlongTrack,
            hysteresis_margin: 5.0,
            exit_angle_margin: 5f64.to_radians(),
            replan_margin: 2f64.to_radians(),
            ca_time: 60.0,
            replan: true,
            compensation: Compensation::Identity,
            suggestion: Suggestion::Two,
            circles: true,
            min_gap: None,
            colregs: ColregsParams::default(),
        }
    }
}

impl CaaParams {
    /// Validates every field (errors name `policy.<field>`).
    pub fn validate(&self) -> Result<()> {
        check_positive("policy.d_ca", self.d_ca, 1e5)?;
        check_range("policy.d_critical", self.d_critical, 0.0, self.d_ca)?;
        check_range(
            "policy.alpha0",
            self.alpha0,
            0.0,
            std::f64::consts::FRAC_PI_2,
        )?;
        check_range(
            "policy.critical_alpha0",
            self.critical_alpha0,
            0.0,
            std::f64::consts::FRAC_PI_2,
        )?;
        if let Some(d) = self.delta {
            check_positive("policy.delta", d, 1e5)?;
        }
        check_range(
            "policy.stand_on_critical_time",
            self.stand_on_critical_time,
            0.0,
            1e4,
        )?;
        check_range("policy.hysteresis_margin", self.hysteresis_margin, 0.0, 1e5)?;
        check_range("policy.exit_angle_margin", self.exit_angle_margin, 0.0, 0.5)?;
        check_range("policy.replan_margin", self.replan_margin, 0.0, 0.5)?;
        check_range("policy.ca_time", self.ca_time, 0.0, 1e4)?;
        if let Some(g) = self.min_gap {
            check_range("policy.min_gap", g, 0.0, 1e5)?;
        }
        self.colregs.validate()
    }

    /// Parses the `[policy]` table of a scenario over the defaults; unknown keys are
    /// errors naming them.
    pub fn from_table(table: &toml::Table) -> Result<Self> {
        let parse = |t: toml::Table| toml::Value::Table(t).try_into::<CaaParams>();
        let p = parse(table.clone()).map_err(|e| {
            // Name the offending key: the first one that fails on its own (a key that is
            // fine alone fails only through another, which is then the one named).
            let field = table
                .iter()
                .find(|(k, v)| {
                    let mut one = toml::Table::new();
                    one.insert((*k).clone(), (*v).clone());
                    parse(one).is_err()
                })
                .map_or_else(|| "policy".to_owned(), |(k, _)| format!("policy.{k}"));
            colav_env::ConfigError::Invalid {
                field,
                message: e.message().to_owned(),
                expected: "a CaaParams field with a valid value (see colav_baselines::mode)".into(),
            }
        })?;
        p.validate()?;
        Ok(p)
    }
}

/// The extended vision cone (5.11) of one obstacle as a decision built it, seen from the
/// barycenter at the decision.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SeenCone {
    /// Bearing γ_o \[rad\] from the barycenter to the obstacle centre (5.11a); 0 without a
    /// cone.
    pub bearing: f64,
    /// Centre distance d = ‖p_o − p_b‖ \[m\].
    pub distance: f64,
    /// Half-width γ_t + α₀ \[rad\] of the cone with the α₀ the policy used in
    /// collision-avoidance mode (δ-tuned by (5.31) when `delta` is set); 0 without a cone.
    pub half_width: f64,
    /// Half-width γ_t + α₀ \[rad\] of the cone with the critical α₀ (5.26); 0 without one.
    pub critical_half_width: f64,
}

/// The obstacle set and the vision cones one decision was taken on: what the policy
/// exposes of its last perception ([`CaaNsbPolicy::last_perception`]), e.g. for
/// rendering the cones it steered by.
///
/// [`CaaNsbPolicy::last_perception`]: crate::policy::CaaNsbPolicy::last_perception
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SeenCones {
    /// Per obstacle of the episode (the first `count`).
    pub cones: [SeenCone; MAX_OBSTACLES],
    /// Number of obstacles perceived (0 before the first decision).
    pub count: usize,
    /// Obstacles with a cone (bit i is obstacle i): within d_ca + R_sys, or at most
    /// `ca_time` from their CPA.
    pub in_range: u8,
    /// Obstacles with a critical cone (bit mask): within d_critical + R_sys, or urgent.
    pub critical: u8,
}

impl SeenCones {
    /// The cone of obstacle `j` in `mode`: the critical one in critical mode where it was
    /// built, else the normal one; `None` if obstacle `j` had no cone.
    pub fn cone(&self, j: usize, mode: Mode) -> Option<(f64, f64)> {
        let c = self.cones.get(j).filter(|_| j < self.count)?;
        let bit = |mask: u8| j < 8 && (mask >> j) & 1 == 1;
        if mode == Mode::Critical && bit(self.critical) {
            Some((c.bearing, c.critical_half_width))
        } else if bit(self.in_range) {
            Some((c.bearing, c.half_width))
        } else {
            None
        }
    }
}

/// The cones of one decision step.
#[derive(Debug, Clone, Copy)]
pub struct Perception {
    /// Merged compensated cones (normal α₀) of the obstacles within d_ca; member bit i is
    /// obstacle i of the episode.
    pub merged: MergedCones,
    /// Merged cones with the critical α₀ of the obstacles within d_critical, and of the
    /// `urgent` ones (which need them once standing on escalates).
    pub merged_critical: MergedCones,
    /// Per obstacle: its assessment (class, critical flag, TCPA, distance).
    pub assessments: [Assessment; MAX_OBSTACLES],
    /// Number of obstacles of the episode.
    pub count: usize,
    /// Obstacles within d_ca whose time to CPA is in (0, `stand_on_critical_time`] (bit
    /// mask, bit i is obstacle i): critical while standing on.
    pub urgent: u8,
    /// Barycenter course χ_b \[rad\].
    pub course: f64,
    /// Barycenter speed U_b [m/s].
    pub speed: f64,
    /// True when some cone in range could not be compensated (Assumption 5.1 fails).
    pub unavoidable: bool,
    /// The obstacle set and the vision cones of this step.
    pub seen: SeenCones,
}

/// Builds the cones of every obstacle of `ep` from the barycenter (SPEC 6).
///
/// With a minimum distance δ, α₀ of (5.28)/(5.31) is computed when the obstacle first
/// comes within d_ca (the thesis' construction: a circle of radius d_ca around the
/// position at entry) and kept in `alpha0_memory` until it leaves that range (see
/// [`perceive_with`] for the update during the turn).
pub fn perceive(
    params: &CaaParams,
    cfg: &EnvConfig,
    ep: &Episode,
    alpha0_memory: &mut [Option<f64>; MAX_OBSTACLES],
) -> Perception {
    perceive_with(params, cfg, ep, alpha0_memory, false)
}

/// [`perceive`], recomputing the δ-tuned α₀ (5.31) of the obstacles in range when
/// `retune` is set: the policy sets it while its avoidance turn is running, as thesis
/// 8.2.3 does ("d_CPA calculated and updated throughout the turning manoeuvre"); once on
/// the straight the last value is kept, so the cone does not widen without bound as the
/// obstacle comes closer.
pub fn perceive_with(
    params: &CaaParams,
    cfg: &EnvConfig,
    ep: &Episode,
    alpha0_memory: &mut [Option<f64>; MAX_OBSTACLES],
    retune: bool,
) -> Perception {
    let p_b = ep.barycenter();
    let v_b = ep.barycenter_velocity();
    let speed = v_b.norm().max(0.1);
    let course = colav_env::geometry::angle_of(&v_b);
    let r_sys = ep.system_radius(cfg);
    let min_gap = params.min_gap.unwrap_or_else(|| default_min_gap(r_sys));
    let none = CompensatedCone::empty();
    let mut cones = [none; MAX_OBSTACLES];
    let mut critical = [none; MAX_OBSTACLES];
    let blank = Assessment {
        encounter: crate::colregs::Situation::Static,
        critical: false,
        tcpa: 0.0,
        distance: f64::INFINITY,
    };
    let mut assessments = [blank; MAX_OBSTACLES];
    let obstacles = ep.obstacles();
    let mut unavoidable = false;
    let mut urgent = 0u8;
    let mut seen = SeenCones {
        count: obstacles.len(),
        ..SeenCones::default()
    };
    for (j, o) in obstacles.iter().enumerate() {
        let p_o = o.position();
        let v_o = o.velocity();
        let rel_p = p_o - p_b;
        let rel_v = v_o - v_b;
        let d = rel_p.norm();
        let radius = o.radius + r_sys;
        let tcpa = cpa(&rel_p, &rel_v).tcpa;
        let in_range = d <= params.d_ca + r_sys || (tcpa > 0.0 && tcpa <= params.ca_time);
        let alpha0 = match params.delta {
            Some(delta) if in_range => {
                let kept = &mut alpha0_memory[j];
                if retune || kept.is_none() {
                    *kept = Some(alpha0_dynamic(
                        delta + o.radius,
                        &rel_p,
                        &rel_v,
                        params.delta_reading,
                    ));
                }
                kept.unwrap_or(params.alpha0)
            }
            Some(_) => {
                alpha0_memory[j] = None;
                params.alpha0
            }
            None => params.alpha0,
        };
        let in_critical = d <= params.d_critical + r_sys;
        let is_urgent = in_range && tcpa > 0.0 && tcpa <= params.stand_on_critical_time;
        if is_urgent {
            urgent |= 1 << j;
        }
        // Obstacles out of range get an empty cone (width 0 contains nothing).
        // Where Assumption 5.1 fails (the obstacle is too fast for U_b, E6) the compensated
        // cone is meaningless — it can cover every course — so its arc is replaced by the
        // scanned set of collision courses (`collision_courses`), whose edges lead across
        // the faster vessel's track. The encounter is flagged as not avoidable by CAA.
        let cone = |alpha0: f64| {
            let vision = VisionCone::new(&p_b, &p_o, radius, alpha0);
            let mut c = compensate_with(&vision, &v_o, speed, params.compensation);
            // A faster obstacle (‖v_o‖ ≥ U_b) can split the collision courses into two
            // arcs, and the compensated edges (u_α > 0) then bound only one of them — the
            // one without own course, for a vessel coming up from astern: every such
            // obstacle gets the exact set.
            let ok = c.avoidable() && v_o.norm() < speed;
            if !ok {
                c.edges = collision_courses(&vision, &v_o, speed, course);
            }
            (c, ok)
        };
        let seen_j = &mut seen.cones[j];
        seen_j.distance = d;
        if in_range {
            let (c, ok) = cone(alpha0);
            cones[j] = c;
            unavoidable |= !ok;
            seen.in_range |= 1 << j;
            seen_j.bearing = c.vision.bearing;
            seen_j.half_width = c.vision.half_angle + c.vision.alpha0;
        }
        if in_critical || is_urgent {
            critical[j] = cone(params.critical_alpha0.max(alpha0)).0;
            let v = &critical[j].vision;
            seen.critical |= 1 << j;
            seen_j.bearing = v.bearing;
            seen_j.critical_half_width = v.half_angle + v.alpha0;
        }
        assessments[j] = Assessment {
            encounter: classify(&v_b, &v_o, &params.colregs),
            critical: in_critical,
            tcpa,
            distance: d,
        };
    }
    let n = obstacles.len();
    let mut merged = merge_cones(&cones[..n], min_gap);
    let mut merged_critical = merge_cones(&critical[..n], min_gap);
    // A full cone has no edge: its way out is the course of the largest predicted passing
    // distance to its members (`best_passing_course`).
    let aim = |members: u8| {
        let mut list = [(p_b, v_b, 0.0); MAX_OBSTACLES];
        let mut k = 0;
        for (j, o) in obstacles.iter().enumerate() {
            if members & (1 << j) != 0 {
                list[k] = (o.position(), o.velocity(), o.radius + r_sys);
                k += 1;
            }
        }
        best_passing_course(&p_b, speed, course, &list[..k])
    };
    merged.aim_full(aim);
    merged_critical.aim_full(aim);
    Perception {
        merged,
        merged_critical,
        assessments,
        count: n,
        urgent,
        course,
        speed,
        unavoidable,
        seen,
    }
}

/// State of the mode machine of one episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeState {
    /// Current mode.
    pub mode: Mode,
    /// What the baseline does in the current encounter.
    pub action: Action,
    /// Obstacles (bit mask) whose cone triggered the current encounter.
    pub trigger: u8,
    /// Entry time t₁ \[s\].
    pub entered_at: f64,
    /// Earliest exit time t₁ + t_CPA(t₁) + margin \[s\] (5.29, E1).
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

    /// Exit (5.13)–(5.15), E13, with the angular margin.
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
