//! The action of an agent step (design spec §7.1): its size per level, its scaling to physical
//! references, decoded here for the episode and encoded here for the reference policy (the
//! inverse maps sit beside the forward ones, so a level's scaling is written once).
//!
//! Every component is clamped to [−1, 1] (a non-finite component counts as 0 here; the
//! vectorised env rejects such batches before stepping). 0 is the nominal value and ±1 the
//! ends of the range, linearly on each side ([`scale_centered`]).
//!
//! | level | components | physical value |
//! |---|---|---|
//! | `guidance` | `[course, speed]` | χ_b,d = χ_LOS + a₀·`max_course_offset`; U_b = `speed_min` … U_d … `speed_max` |
//! | `vessel` | per vessel `[surge, heading]` | u_d = u_min … U_d … u_max; ψ_d = γ_p + a₁·`max_course_offset` |
//! | `actuator` | per vessel `[throttle, nozzle]` | ω = ω_min + (a₀+1)/2·(ω_max−ω_min) (3.11); δ = a₁·27° (3.15) |
//!
//! A guidance-level action runs the command chain of
//! [`formation_commands`](crate::guidance::nsb::formation_commands) (NSB (6.9)–(6.11)) into
//! the autopilots; `vessel` feeds the autopilots directly and `actuator` the jets.
//!
//! The components of each level are declared once, in [`GUIDANCE`], [`VESSEL`] and
//! [`ACTUATOR`] ([`action_fields`]): name, unit, the physical value at −1, 0 and +1, and
//! the decoding [`commands`](Episode) applies. [`action_dim`], the binding's
//! `action_fields()` and the documentation's action tables come from these tables.

use super::{Episode, MAX_VESSELS};
use crate::config::{ActionLevel, EnvConfig};
use crate::geometry::{unit, wrap_angle};
use crate::guidance::nsb::SurgeHeading;
use crate::guidance::path::PathPoint;
use crate::plant::waterjet::JetDemand;
use crate::plant::UsvCommand;

/// Maps a ∈ [−1, 1] to [lo, hi] with 0 ↦ mid, linearly on each side.
#[inline]
pub fn scale_centered(a: f64, lo: f64, mid: f64, hi: f64) -> f64 {
    let a = if a.is_finite() {
        a.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    if a >= 0.0 {
        mid + a * (hi - mid)
    } else {
        mid + a * (mid - lo)
    }
}

/// The inverse of [`scale_centered`]: the action component in [−1, 1] that gives `x`.
#[inline]
pub fn unscale_centered(x: f64, lo: f64, mid: f64, hi: f64) -> f64 {
    let a = if x >= mid {
        if hi > mid {
            (x - mid) / (hi - mid)
        } else {
            0.0
        }
    } else if mid > lo {
        (x - mid) / (mid - lo)
    } else {
        0.0
    };
    if a.is_finite() {
        a.clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// One component of the action at one level.
#[derive(Debug, Clone, Copy)]
pub struct ActionField {
    /// Name; per-vessel components carry `{i}` for the vessel index.
    pub name: &'static str,
    /// What the component sets (with the thesis' equation where there is one).
    pub meaning: &'static str,
    /// Unit of the physical value.
    pub unit: &'static str,
    /// The physical value at −1, 0 and +1, in terms of the config keys (linear between).
    pub range: [&'static str; 3],
    /// The decoding: the physical value \[`unit`\] of component `a` under a config and the
    /// desired speed U_d [m/s].
    pub decode: fn(&EnvConfig, f64, f64) -> f64,
}

/// Declares the components of one action level: an enum of slots (its discriminant is
/// the component within the block) and the table of components in the same order.
macro_rules! action_group {
    (
        $(#[$enum_doc:meta])* enum $Enum:ident;
        $(#[$table_doc:meta])* table $TABLE:ident;
        $($Slot:ident: $name:literal, $unit:literal, [$low:literal, $mid:literal, $high:literal],
            $decode:expr, $meaning:literal;)+
    ) => {
        $(#[$enum_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $Enum {
            $(#[doc = $meaning] $Slot,)+
        }

        impl $Enum {
            /// The component of the slot.
            #[inline]
            pub fn field(self) -> &'static ActionField {
                &$TABLE[self as usize]
            }

            /// The physical value of component `a` of this slot (its field's `decode`).
            #[inline]
            pub fn decode(self, cfg: &EnvConfig, u_d: f64, a: f64) -> f64 {
                (self.field().decode)(cfg, u_d, a)
            }
        }

        $(#[$table_doc])*
        pub const $TABLE: [ActionField; [$(stringify!($Slot)),+].len()] = [$(ActionField {
            name: $name,
            meaning: $meaning,
            unit: $unit,
            range: [$low, $mid, $high],
            decode: $decode,
        }),+];
    };
}

action_group! {
    /// The components of a guidance-level action.
    enum GuidanceSlot;
    /// The guidance-level action: the barycenter velocity reference v_b,d that replaces
    /// LOS in the NSB path task (6.32), for the whole formation.
    table GUIDANCE;
    Course: "course", "rad",
        ["−action.max_course_offset", "0", "action.max_course_offset"],
        |cfg, _u_d, a| scale_centered(a, -1.0, 0.0, 1.0) * cfg.action.max_course_offset,
        "course offset χ_b,d − χ_LOS of the barycenter from the LOS course (6.32)";
    Speed: "speed", "m/s", ["action.speed_min", "U_d", "action.speed_max"],
        |cfg, u_d, a| scale_centered(a, cfg.action.speed_min, u_d, cfg.action.speed_max),
        "barycenter speed U_b,d";
}

action_group! {
    /// The components of one vessel's block of a vessel-level action.
    enum VesselSlot;
    /// Vessel `i`'s block of the vessel-level action: the autopilot references (NSB
    /// bypassed).
    table VESSEL;
    Surge: "vessel{i}_surge", "m/s",
        ["usv.autopilot.u_min", "U_d", "usv.autopilot.u_max"],
        |cfg, u_d, a| {
            let ap = &cfg.usv.autopilot;
            scale_centered(a, ap.u_min, u_d.clamp(ap.u_min, ap.u_max), ap.u_max)
        },
        "surge reference u_d of vessel i's autopilot (U_d clamped to [u_min, u_max])";
    Heading: "vessel{i}_heading", "rad",
        ["−action.max_course_offset", "0", "action.max_course_offset"],
        |cfg, _u_d, a| scale_centered(a, -1.0, 0.0, 1.0) * cfg.action.max_course_offset,
        "heading reference ψ_d − γ_p of vessel i's autopilot, from the path angle";
}

action_group! {
    /// The components of one vessel's block of an actuator-level action.
    enum ActuatorSlot;
    /// Vessel `i`'s block of the actuator-level action: the water-jet demands (autopilot
    /// bypassed).
    table ACTUATOR;
    Throttle: "vessel{i}_throttle", "RPM",
        ["usv.waterjet.rpm_min", "(rpm_min + rpm_max)/2", "usv.waterjet.rpm_max"],
        |cfg, _u_d, a| cfg
            .usv
            .waterjet
            .rpm_from_throttle(0.5 * (scale_centered(a, -1.0, 0.0, 1.0) + 1.0)),
        "jet RPM demand ω of vessel i (3.11)";
    Nozzle: "vessel{i}_nozzle", "rad",
        ["−usv.waterjet.nozzle_max", "0", "usv.waterjet.nozzle_max"],
        |cfg, _u_d, a| cfg.usv.waterjet.nozzle_from_steering(a),
        "nozzle angle demand δ of vessel i (3.15)";
}

/// The components of one block of `level`: once for `guidance`, once per vessel for
/// `vessel` and `actuator`.
pub const fn action_fields(level: ActionLevel) -> &'static [ActionField] {
    match level {
        ActionLevel::Guidance => &GUIDANCE,
        ActionLevel::Vessel => &VESSEL,
        ActionLevel::Actuator => &ACTUATOR,
    }
}

/// Number of blocks of [`action_fields`] at `level` for `num_vessels` vessels.
pub const fn action_blocks(level: ActionLevel, num_vessels: usize) -> usize {
    match level {
        ActionLevel::Guidance => 1,
        ActionLevel::Vessel | ActionLevel::Actuator => num_vessels,
    }
}

/// Number of action components at a level for `num_vessels` vessels.
pub const fn action_dim(level: ActionLevel, num_vessels: usize) -> usize {
    action_fields(level).len() * action_blocks(level, num_vessels)
}

/// The guidance-level action `[course, speed]` that asks for the barycenter course
/// `course` \[rad\] and speed `speed` [m/s] when the nominal LOS course is `chi_los` \[rad\]
/// and the desired speed `u_d` [m/s]: the inverse of the decoding in the table above
/// (the course offset clamped to ±`max_course_offset`).
#[inline]
pub fn guidance_action(
    cfg: &EnvConfig,
    u_d: f64,
    chi_los: f64,
    course: f64,
    speed: f64,
) -> [f64; 2] {
    let a = &cfg.action;
    let offset = wrap_angle(course - chi_los) / a.max_course_offset;
    [
        offset.clamp(-1.0, 1.0),
        unscale_centered(speed, a.speed_min, u_d, a.speed_max),
    ]
}

/// The vessel-level action `[surge, heading]` of one vessel whose autopilot should get
/// `refs` (surge [m/s], heading \[rad\]) when the path angle is `gamma_p` \[rad\] and the
/// desired speed `u_d` [m/s]: the inverse of the decoding in the table above.
#[inline]
pub fn vessel_action(cfg: &EnvConfig, u_d: f64, gamma_p: f64, refs: &SurgeHeading) -> [f64; 2] {
    let ap = &cfg.usv.autopilot;
    let mid = u_d.clamp(ap.u_min, ap.u_max);
    let h = wrap_angle(refs.heading - gamma_p) / cfg.action.max_course_offset;
    [
        unscale_centered(refs.surge, ap.u_min, mid, ap.u_max),
        h.clamp(-1.0, 1.0),
    ]
}

/// The actuator-level action `[throttle, nozzle]` of one vessel whose jets should get
/// `demand` (RPM, nozzle angle \[rad\]): the inverse of (3.11) and (3.15) as decoded here.
#[inline]
pub fn actuator_action(cfg: &EnvConfig, demand: &JetDemand) -> [f64; 2] {
    let wj = &cfg.usv.waterjet;
    [
        2.0 * wj.throttle_from_rpm(demand.rpm) - 1.0,
        (demand.nozzle / wj.nozzle_max).clamp(-1.0, 1.0),
    ]
}

/// The action of one agent step, read once from the raw components.
#[derive(Debug, Clone, Copy)]
pub(super) enum Decoded {
    Guidance { course: f64, speed: f64 },
    Vessel([[f64; 2]; MAX_VESSELS]),
    Actuator([[f64; 2]; MAX_VESSELS]),
}

impl Decoded {
    /// Reads `action` at `level`: missing components count as 0, extra ones are ignored.
    pub(super) fn new(level: ActionLevel, action: &[f32]) -> Self {
        let a = |i: usize| action.get(i).map_or(0.0, |&x| x as f64);
        match level {
            ActionLevel::Guidance => Decoded::Guidance {
                course: a(0),
                speed: a(1),
            },
            ActionLevel::Vessel => Decoded::Vessel([[a(0), a(1)], [a(2), a(3)]]),
            ActionLevel::Actuator => Decoded::Actuator([[a(0), a(1)], [a(2), a(3)]]),
        }
    }
}

impl Episode {
    /// The plant commands of one physics step for `action`, at the path point `pp` and
    /// nominal LOS course `chi_los` [rad] of this step; sets the formation angle (the path
    /// angle, turned by the course offset at the guidance level).
    pub(super) fn commands(
        &mut self,
        cfg: &EnvConfig,
        action: &Decoded,
        pp: &PathPoint,
        chi_los: f64,
    ) -> [UsvCommand; MAX_VESSELS] {
        let mut cmds = [UsvCommand::Jets(JetDemand {
            rpm: 0.0,
            nozzle: 0.0,
        }); MAX_VESSELS];
        match *action {
            Decoded::Guidance { course, speed } => {
                let offset = GuidanceSlot::Course.decode(cfg, self.u_d, course);
                let u = GuidanceSlot::Speed.decode(cfg, self.u_d, speed);
                let v_bd = unit(chi_los + offset) * u;
                // The formation frame turns with the course offset, as the thesis' NSB
                // takes the path angle of the updated (avoidance) path (6.17).
                self.formation_gamma = wrap_angle(pp.gamma + offset);
                let refs = self.formation_commands(cfg, self.formation_gamma, &v_bd);
                for (cmd, r) in cmds.iter_mut().zip(&refs).take(self.num_vessels) {
                    *cmd = UsvCommand::Autopilot {
                        surge: r.surge,
                        heading: r.heading,
                    };
                }
            }
            Decoded::Vessel(per) => {
                self.formation_gamma = pp.gamma;
                for i in 0..self.num_vessels {
                    cmds[i] = UsvCommand::Autopilot {
                        surge: VesselSlot::Surge.decode(cfg, self.u_d, per[i][0]),
                        heading: wrap_angle(
                            pp.gamma + VesselSlot::Heading.decode(cfg, self.u_d, per[i][1]),
                        ),
                    };
                }
            }
            Decoded::Actuator(per) => {
                self.formation_gamma = pp.gamma;
                for i in 0..self.num_vessels {
                    cmds[i] = UsvCommand::Jets(JetDemand {
                        rpm: ActuatorSlot::Throttle.decode(cfg, self.u_d, per[i][0]),
                        nozzle: ActuatorSlot::Nozzle.decode(cfg, self.u_d, per[i][1]),
                    });
                }
            }
        }
        cmds
    }
}
