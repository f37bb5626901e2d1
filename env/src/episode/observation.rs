//! The observation (design spec §7.2): its field table, declared once here, and [`Episode::observe`].
//!
//! The observation is `float32`, `23 + 9K` entries: a header of [`HEADER`] fields, the
//! [`VESSEL`] fields of each of the [`MAX_VESSELS`] vessels (zero for a missing vessel) and
//! the [`OBSTACLE`] fields of each of the `K = observed_obstacles` nearest obstacles by
//! surface distance (zero-padded, with a presence flag). Each raw value is divided by its
//! field's scale and clipped to the field's range; a non-finite value reads 0. The path
//! frame is the frame of the barycenter's path point at θ (angle γ_p).
//!
//! Everything that describes an entry comes from these tables: the scales and bounds
//! [`Episode::observe`] applies, the names and bounds of [`observation_layout`] (the
//! Gymnasium spaces), the binding's `observation_fields()` (the Python docstrings) and
//! `docs/observation.md` ([`super::observation_markdown`]; a test keeps it current).

use std::fmt::Write as _;

use super::{Episode, MAX_OBSTACLES, MAX_VESSELS};
use crate::config::EnvConfig;
use crate::geometry::{angle_of, cpa, rotate_into, wrap_angle};
use crate::guidance::nsb::formation_error_p;
use crate::math;

/// One field of the observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObsField {
    /// Name; per-vessel fields carry `{i}` and per-obstacle fields `{k}` for the index.
    pub name: &'static str,
    /// Unit of the raw value and of the scale (`1` for a ratio or a pure number).
    pub unit: &'static str,
    /// What the raw value is divided by [`unit`](Self::unit).
    pub scale: f64,
    /// Lower bound of the entry after scaling.
    pub low: f64,
    /// Upper bound of the entry after scaling.
    pub high: f64,
    /// What the raw value is (with the thesis' equation where there is one).
    pub meaning: &'static str,
}

impl ObsField {
    /// The entry of raw value `x`: `x / scale` clipped to `[low, high]`, 0 if not finite.
    #[inline]
    pub fn scaled(&self, x: f64) -> f32 {
        let v = x / self.scale;
        (if v.is_finite() {
            v.clamp(self.low, self.high)
        } else {
            0.0
        }) as f32
    }
}

/// Declares one group of observation fields: an enum of slots (its discriminant is the
/// slot within the group) and the table of fields in the same order.
macro_rules! obs_group {
    (
        $(#[$enum_doc:meta])* enum $Enum:ident;
        $(#[$table_doc:meta])* table $TABLE:ident;
        $($Slot:ident: $name:literal, $unit:literal, $scale:expr, [$low:expr, $high:expr], $meaning:literal;)+
    ) => {
        $(#[$enum_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $Enum {
            $(#[doc = $meaning] $Slot,)+
        }

        impl $Enum {
            /// Every slot, in order.
            pub const ALL: [$Enum; $TABLE.len()] = [$($Enum::$Slot),+];

            /// Index of the slot within its group.
            #[inline]
            pub const fn index(self) -> usize {
                self as usize
            }

            /// The field of the slot.
            #[inline]
            pub fn field(self) -> &'static ObsField {
                &$TABLE[self as usize]
            }
        }

        $(#[$table_doc])*
        pub const $TABLE: [ObsField; [$(stringify!($Slot)),+].len()] = [$(ObsField {
            name: $name,
            unit: $unit,
            scale: $scale,
            low: $low,
            high: $high,
            meaning: $meaning,
        }),+];
    };
}

pub(super) use obs_group;

/// Declares the groups of an observation: an enum of groups in observation order, each a
/// field table repeated a fixed number of times, the last one once per observed obstacle
/// (`observed_obstacles` blocks), with the offsets, the layout and the markdown rows
/// derived from that list (one declaration per observation, the single-agent one here and
/// the per-vessel one of [`super::agents`]).
///
/// Each group is `Variant: "name", TABLE, blocks, placeholder;`, the per-obstacle one
/// `@per_obstacle Variant: "name", TABLE, "placeholder";`. For example
///
/// ```text
/// obs_groups! {
///     /// Two groups.
///     enum G;
///     /// The header.
///     Header: "header", HEADER, 1, None;
///     @per_obstacle
///     /// One block per obstacle.
///     Obstacle: "obstacle", OBSTACLE, "{k}";
/// }
/// ```
///
/// expands to the enum and the per-group `match`es
///
/// ```text
/// /// Two groups.
/// #[derive(Debug, Clone, Copy, PartialEq, Eq)]
/// pub enum G { /** The header. */ Header, /** One block per obstacle. */ Obstacle }
/// impl G {
///     pub const ALL: [G; 2] = [G::Header, G::Obstacle];
///     pub const fn name(self) -> &'static str        // "header", "obstacle"
///     pub const fn fields(self) -> &'static [ObsField] // &HEADER, &OBSTACLE
///     const fn fixed_blocks(self) -> usize             // 1, 0
///     pub const fn placeholder(self) -> Option<&'static str> // None, Some("{k}")
///     // ... and the same body in every declaration, derived from those:
///     // offset(), blocks(cfg) (the last group: cfg.observed_obstacles), stride(),
///     // entry(block, slot), HEADER_LEN, dim(cfg), layout(cfg), markdown_rows(s).
/// }
/// ```
macro_rules! obs_groups {
    (
        $(#[$doc:meta])* enum $Group:ident;
        $($(#[$vdoc:meta])* $Variant:ident: $name:literal, $TABLE:ident, $blocks:expr, $ph:expr;)+
        @per_obstacle $(#[$ldoc:meta])* $Last:ident: $lname:literal, $LTABLE:ident, $lph:literal;
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $Group {
            $($(#[$vdoc])* $Variant,)+
            $(#[$ldoc])* $Last,
        }

        impl $Group {
            /// The groups in observation order.
            pub const ALL: [$Group; [$(stringify!($Variant),)+ stringify!($Last)].len()] =
                [$($Group::$Variant,)+ $Group::$Last];

            /// Snake-case name.
            pub const fn name(self) -> &'static str {
                match self {
                    $($Group::$Variant => $name,)+
                    $Group::$Last => $lname,
                }
            }

            /// The fields of one block of the group.
            pub const fn fields(self) -> &'static [ObsField] {
                match self {
                    $($Group::$Variant => &$TABLE,)+
                    $Group::$Last => &$LTABLE,
                }
            }

            /// Blocks of a group before the per-obstacle one (0 for that one).
            const fn fixed_blocks(self) -> usize {
                match self {
                    $($Group::$Variant => $blocks,)+
                    $Group::$Last => 0,
                }
            }

            /// Index of the group's first entry.
            pub const fn offset(self) -> usize {
                let (mut sum, mut g) = (0, 0);
                while g < self as usize {
                    sum += Self::ALL[g].fixed_blocks() * Self::ALL[g].fields().len();
                    g += 1;
                }
                sum
            }

            /// Number of blocks under `cfg`.
            pub fn blocks(self, cfg: &EnvConfig) -> usize {
                match self {
                    $Group::$Last => cfg.observed_obstacles,
                    g => g.fixed_blocks(),
                }
            }

            /// The placeholder of the block index in the field names (`{i}`, `{k}`), if any.
            pub const fn placeholder(self) -> Option<&'static str> {
                match self {
                    $($Group::$Variant => $ph,)+
                    $Group::$Last => Some($lph),
                }
            }

            /// Entries per block of a repeated group (0 for a group without blocks).
            pub const fn stride(self) -> usize {
                match self.placeholder() {
                    None => 0,
                    Some(_) => self.fields().len(),
                }
            }

            /// Index of entry `slot` of block `block`.
            #[inline]
            pub const fn entry(self, block: usize, slot: usize) -> usize {
                self.offset() + block * self.fields().len() + slot
            }

            /// Entries before the per-obstacle blocks.
            pub const HEADER_LEN: usize = $Group::$Last.offset();

            /// Number of entries under `cfg`.
            pub fn dim(cfg: &EnvConfig) -> usize {
                Self::HEADER_LEN + $LTABLE.len() * cfg.observed_obstacles
            }

            /// The layout under `cfg`: each entry's name (block index filled in) and bounds.
            pub fn layout(cfg: &EnvConfig) -> Vec<ObsEntry> {
                let mut v = Vec::with_capacity(Self::dim(cfg));
                for group in Self::ALL {
                    for block in 0..group.blocks(cfg) {
                        for f in group.fields() {
                            let name = match group.placeholder() {
                                Some(p) => f.name.replace(p, &block.to_string()),
                                None => f.name.to_owned(),
                            };
                            v.push(ObsEntry {
                                name,
                                low: f.low as f32,
                                high: f.high as f32,
                            });
                        }
                    }
                }
                v
            }

            /// Appends every group's markdown table rows to `s`.
            fn markdown_rows(s: &mut String) {
                for group in Self::ALL {
                    markdown_rows(s, group.fields(), group.offset(), group.placeholder());
                }
            }
        }
    };
}

pub(super) use obs_groups;

obs_group! {
    /// The slots of the observation header.
    enum Header;
    /// The header fields, entries 0 … 12.
    table HEADER;
    AlongTrack: "along_track", "m", 500.0, [-1.0, 1.0],
        "along-track error x_pb^p of the barycenter (6.23)";
    CrossTrack: "cross_track", "m", 500.0, [-1.0, 1.0],
        "cross-track error y_pb^p of the barycenter, + starboard (6.23)";
    SinCourseError: "sin_course_error", "1", 1.0, [-1.0, 1.0],
        "sin(χ_b − γ_p) of the barycenter course χ_b";
    CosCourseError: "cos_course_error", "1", 1.0, [-1.0, 1.0],
        "cos(χ_b − γ_p)";
    Speed: "speed", "1", 1.0, [0.0, 3.0],
        "barycenter speed U_b / U_d";
    NextWaypointDistance: "next_waypoint_distance", "m", 1000.0, [0.0, 10.0],
        "distance from the barycenter to the next waypoint";
    FormationAlong: "formation_along", "m", 20.0, [-5.0, 5.0],
        "formation error σ̃_f^p along the path (6.20); 0 for one vessel";
    FormationCross: "formation_cross", "m", 20.0, [-5.0, 5.0],
        "formation error σ̃_f^p across the path; 0 for one vessel";
    InterVesselDistance: "inter_vessel_distance", "m", 40.0, [0.0, 5.0],
        "inter-vessel distance ‖p₁ − p₂‖; 0 for one vessel";
    CableTension0: "cable_tension0", "N", 10_000.0, [0.0, 10.0],
        "towed-cable tension at Odin's tow point, over 10 kN (the default working load); 0 without a cable";
    CableTension1: "cable_tension1", "N", 10_000.0, [0.0, 10.0],
        "towed-cable tension at Frigg's tow point, over 10 kN; 0 without a cable";
    CableMiddleAlong: "cable_middle_along", "m", 100.0, [-5.0, 5.0],
        "the cable's middle node − p_b along the path (negative: astern); 0 without a cable";
    CableMiddleCross: "cable_middle_cross", "m", 100.0, [-5.0, 5.0],
        "the cable's middle node − p_b across the path; 0 without a cable";
}

obs_group! {
    /// The slots of one vessel's block.
    enum Vessel;
    /// The fields of vessel `i`'s block (zero for a missing vessel).
    table VESSEL;
    Surge: "vessel{i}_surge", "1", 1.0, [0.0, 3.0],
        "surge u_i / U_d";
    Sway: "vessel{i}_sway", "m/s", 1.0, [-3.0, 3.0],
        "sway v_i";
    YawRate: "vessel{i}_yaw_rate", "rad/s", 0.3, [-3.0, 3.0],
        "yaw rate r_i";
    SinHeading: "vessel{i}_sin_heading", "1", 1.0, [-1.0, 1.0],
        "sin(ψ_i − γ_p) of the heading ψ_i";
    CosHeading: "vessel{i}_cos_heading", "1", 1.0, [-1.0, 1.0],
        "cos(ψ_i − γ_p)";
}

obs_group! {
    /// The slots of one observed obstacle's block.
    enum Obstacle;
    /// The fields of obstacle slot `k`'s block (slots nearest first; zero for an empty slot).
    table OBSTACLE;
    Along: "obstacle{k}_along", "m", 1000.0, [-10.0, 10.0],
        "p_o − p_b along the path";
    Cross: "obstacle{k}_cross", "m", 1000.0, [-10.0, 10.0],
        "p_o − p_b across the path";
    VelAlong: "obstacle{k}_vel_along", "m/s", 10.0, [-5.0, 5.0],
        "v_o − v_b along the path";
    VelCross: "obstacle{k}_vel_cross", "m/s", 10.0, [-5.0, 5.0],
        "v_o − v_b across the path";
    Radius: "obstacle{k}_radius", "m", 50.0, [0.0, 10.0],
        "obstacle radius R_o";
    SurfaceDistance: "obstacle{k}_surface_distance", "m", 1000.0, [0.0, 10.0],
        "surface distance ‖p_o − p_b‖ − R_o − R_sys, at least 0";
    Tcpa: "obstacle{k}_tcpa", "s", 600.0, [0.0, 1.0],
        "time to CPA of the barycenter (erratum E1)";
    Dcpa: "obstacle{k}_dcpa", "m", 1000.0, [0.0, 10.0],
        "distance at CPA, obstacle centre to barycenter";
    Present: "obstacle{k}_present", "1", 1.0, [0.0, 1.0],
        "1 if the slot holds an obstacle, else 0";
}

obs_groups! {
    /// A group of observation fields and how often it repeats.
    enum ObsGroup;
    /// [`HEADER`], once.
    Header: "header", HEADER, 1, None;
    /// [`VESSEL`], once per vessel slot (`{i}` = 0 … [`MAX_VESSELS`] − 1).
    Vessel: "vessel", VESSEL, MAX_VESSELS, Some("{i}");
    @per_obstacle
    /// [`OBSTACLE`], once per observed obstacle (`{k}` = 0 … K − 1).
    Obstacle: "obstacle", OBSTACLE, "{k}";
}

/// Observation entries before the per-obstacle block.
pub const OBS_HEADER: usize = ObsGroup::HEADER_LEN;
/// Observation entries per observed obstacle.
pub const OBS_PER_OBSTACLE: usize = OBSTACLE.len();

/// Number of observation entries for a config: `23 + 9K`.
pub fn observation_dim(cfg: &EnvConfig) -> usize {
    ObsGroup::dim(cfg)
}

/// One entry of the observation layout.
#[derive(Debug, Clone, PartialEq)]
pub struct ObsEntry {
    /// Name, the field's with the block index filled in.
    pub name: String,
    /// Lower bound after scaling.
    pub low: f32,
    /// Upper bound after scaling.
    pub high: f32,
}

/// The observation layout (names and bounds from the field tables), for Gymnasium spaces.
pub fn observation_layout(cfg: &EnvConfig) -> Vec<ObsEntry> {
    ObsGroup::layout(cfg)
}

/// The single-agent field tables as markdown: the head of `docs/observation.md`
/// ([`super::observation_markdown`] appends the per-vessel tables).
pub fn single_agent_markdown() -> String {
    let mut s = format!(
        "# Observation\n\n\
         Generated from the field tables of `env/src/episode/observation.rs` (a test \
         fails when this file is stale: regenerate it with \
         `COLAV_BLESS=1 cargo test -p colav-env --test integration observation::`).\n\n\
         The observation is `float32`, `{OBS_HEADER} + {OBS_PER_OBSTACLE}K` entries, K = `observed_obstacles`. Each \
         raw value is divided by its scale and clipped to its range (a non-finite value \
         reads 0). The path frame is the frame of the barycenter's path point at θ (angle \
         γ_p). Vessel blocks i = 0, 1 (vessel 1 zero for one vessel); obstacle blocks \
         k = 0 … K − 1 hold the nearest obstacles by surface distance, zero-padded.\n\n\
         | index | name | meaning | scale | range |\n\
         |---|---|---|---|---|\n",
    );
    ObsGroup::markdown_rows(&mut s);
    s.push('\n');
    s
}

/// Appends the markdown table rows of one group of `fields` whose block 0 starts at entry
/// `offset`, repeated per block when `placeholder` (`{i}`, `{k}`) names the block index:
/// the one rendering of a field table (this module's and the per-vessel one of
/// [`super::agents`]).
pub(super) fn markdown_rows(
    s: &mut String,
    fields: &[ObsField],
    offset: usize,
    placeholder: Option<&str>,
) {
    let n = fields.len();
    for (j, f) in fields.iter().enumerate() {
        let index = match placeholder {
            None => format!("{}", offset + j),
            Some(p) => format!("{} + {n}{}", offset + j, &p[1..2]),
        };
        let unit = if f.unit == "1" {
            String::new()
        } else {
            format!(" {}", f.unit)
        };
        let _ = writeln!(
            s,
            "| {index} | `{}` | {} | {}{unit} | [{}, {}] |",
            f.name, f.meaning, f.scale, f.low, f.high
        );
    }
}

/// Writes entries into the observation buffer, each scaled by its field.
pub(super) struct Writer<'a> {
    pub(super) out: &'a mut [f32],
}

impl Writer<'_> {
    #[inline]
    pub(super) fn put(&mut self, entry: usize, field: &ObsField, x: f64) {
        if let Some(o) = self.out.get_mut(entry) {
            *o = field.scaled(x);
        }
    }

    #[inline]
    pub(super) fn zero(&mut self, first: usize, len: usize) {
        let end = (first + len).min(self.out.len());
        if first < end {
            self.out[first..end].fill(0.0);
        }
    }
}

impl Episode {
    /// Writes the observation (the field tables of this module) into
    /// `out[..observation_dim(cfg)]`; returns the number of entries written. Every entry
    /// is finite and within its field's range. Allocates nothing.
    pub fn observe(&self, cfg: &EnvConfig, out: &mut [f32]) -> usize {
        let n = observation_dim(cfg).min(out.len());
        let mut w = Writer { out: &mut out[..n] };
        let gamma = self.view.point.gamma;
        let p_b = self.barycenter();
        let v_b = self.barycenter_velocity();
        let course_err = wrap_angle(angle_of(&v_b) - gamma);
        let mut head = |slot: Header, x: f64| w.put(slot.index(), slot.field(), x);
        head(Header::AlongTrack, self.view.errors.x);
        head(Header::CrossTrack, self.view.errors.y);
        head(Header::SinCourseError, math::sin(course_err));
        head(Header::CosCourseError, math::cos(course_err));
        head(Header::Speed, v_b.norm() / self.u_d);
        head(
            Header::NextWaypointDistance,
            (self.route.next_waypoint() - p_b).norm(),
        );
        if self.num_vessels == 2 {
            let (p1, p2) = (self.usvs[0].state.position(), self.usvs[1].state.position());
            let f = formation_error_p(&cfg.nsb, &p1, &p2, self.formation_gamma);
            head(Header::FormationAlong, f.x);
            head(Header::FormationCross, f.y);
            head(Header::InterVesselDistance, (p1 - p2).norm());
        } else {
            for slot in [
                Header::FormationAlong,
                Header::FormationCross,
                Header::InterVesselDistance,
            ] {
                w.zero(slot.index(), 1);
            }
        }
        match self.cable() {
            Some(c) => {
                let mid = rotate_into(gamma, &(c.position[cfg.cable.body_node()] - p_b));
                w.put(
                    Header::CableTension0.index(),
                    Header::CableTension0.field(),
                    c.end_tension[0],
                );
                w.put(
                    Header::CableTension1.index(),
                    Header::CableTension1.field(),
                    c.end_tension[1],
                );
                w.put(
                    Header::CableMiddleAlong.index(),
                    Header::CableMiddleAlong.field(),
                    mid.x,
                );
                w.put(
                    Header::CableMiddleCross.index(),
                    Header::CableMiddleCross.field(),
                    mid.y,
                );
            }
            None => w.zero(Header::CableTension0.index(), 4),
        }
        let group = ObsGroup::Vessel;
        for i in 0..MAX_VESSELS {
            if i < self.num_vessels {
                let s = &self.usvs[i].state;
                let h = wrap_angle(s.psi - gamma);
                let mut put =
                    |slot: Vessel, x: f64| w.put(group.entry(i, slot.index()), slot.field(), x);
                put(Vessel::Surge, s.u / self.u_d);
                put(Vessel::Sway, s.v);
                put(Vessel::YawRate, s.r);
                put(Vessel::SinHeading, math::sin(h));
                put(Vessel::CosHeading, math::cos(h));
            } else {
                w.zero(group.entry(i, 0), VESSEL.len());
            }
        }
        let r_sys = self.system_radius(cfg);
        let mut order = [0usize; MAX_OBSTACLES];
        let nearest = self.nearest_obstacles(r_sys, &mut order);
        let group = ObsGroup::Obstacle;
        for (k, &j) in order
            .iter()
            .take(nearest.min(cfg.observed_obstacles))
            .enumerate()
        {
            let o = &self.obstacles.states()[j];
            let rel_p = o.position() - p_b;
            let rel_v = o.velocity() - v_b;
            let rp = rotate_into(gamma, &rel_p);
            let rv = rotate_into(gamma, &rel_v);
            let c = cpa(&rel_p, &rel_v);
            let mut put =
                |slot: Obstacle, x: f64| w.put(group.entry(k, slot.index()), slot.field(), x);
            put(Obstacle::Along, rp.x);
            put(Obstacle::Cross, rp.y);
            put(Obstacle::VelAlong, rv.x);
            put(Obstacle::VelCross, rv.y);
            put(Obstacle::Radius, o.radius);
            put(
                Obstacle::SurfaceDistance,
                (rel_p.norm() - o.radius - r_sys).max(0.0),
            );
            put(Obstacle::Tcpa, c.tcpa);
            put(Obstacle::Dcpa, c.dcpa);
            put(Obstacle::Present, 1.0);
        }
        for k in nearest.min(cfg.observed_obstacles)..cfg.observed_obstacles {
            w.zero(group.entry(k, 0), OBS_PER_OBSTACLE);
        }
        n
    }

    /// Indices of the obstacles ordered by surface distance to the barycenter's system
    /// circle (nearest first) in `order`; returns how many there are. No allocation.
    pub fn nearest_obstacles(&self, r_sys: f64, order: &mut [usize; MAX_OBSTACLES]) -> usize {
        self.nearest_obstacles_to(&self.barycenter(), r_sys, order)
    }
}
