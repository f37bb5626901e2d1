//! The perception of one decision step: the compensated extended vision cones of the
//! obstacles in range (5.11), merged (5.6), with the assessments they were built on
//! ([`perceive`]), and what the policy exposes of it ([`SeenCones`]).

use colav_env::config::EnvConfig;
use colav_env::episode::{Episode, MAX_OBSTACLES};
use colav_env::geometry::cpa;

use super::{CaaParams, Mode};
use crate::caa::{
    alpha0_dynamic, best_passing_course, collision_courses, compensate_with, default_min_gap,
    merge_cones, CompensatedCone, MergedCones, VisionCone,
};
use crate::colregs::{classify, Assessment};

/// The extended vision cone (5.11) of one obstacle as a decision built it, seen from the
/// barycenter at the decision.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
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

/// Builds the cones of every obstacle of `ep` from the barycenter (design spec §6).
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
        // Where Assumption 5.1 fails (the obstacle is too fast for U_b, erratum E6) the compensated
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
