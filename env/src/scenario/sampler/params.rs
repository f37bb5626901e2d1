//! The sampler's parameters, [`SamplerParams`], declared once: each field with its
//! summary, details, unit and default in one place, from which `sampler_params!` generates
//! the struct (serde keys and docs), [`Default`], [`SamplerParams::KEYS`] and the table of
//! [`SamplerParams::describe`]; and their validation.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{EncounterKind, DURATION_FACTOR, MAX_SAMPLED_OBSTACLES};
use crate::config::EnvConfig;
use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::evaluation::Situation;
use crate::math;
use crate::scenario::clear_start;
use crate::thesis::THESIS_D_CA;

/// `‖f·e(δ) − e(0)‖`: the relative speed over U_d of an obstacle at speed fraction `f`
/// and relative course `δ` [rad].
#[inline]
pub(super) fn closing_fraction(delta: f64, f: f64) -> f64 {
    (1.0 + f * f - 2.0 * f * math::cos(delta)).max(0.0).sqrt()
}

/// How [`SamplerParams::describe`] shows a value.
trait Cell {
    fn cell(&self) -> String;
}

impl Cell for f64 {
    fn cell(&self) -> String {
        format!("{self}")
    }
}

impl Cell for bool {
    fn cell(&self) -> String {
        format!("{self}")
    }
}

impl Cell for usize {
    fn cell(&self) -> String {
        format!("{self}")
    }
}

impl Cell for [f64; 2] {
    fn cell(&self) -> String {
        format!("{self:?}")
    }
}

impl Cell for Vec<EncounterKind> {
    fn cell(&self) -> String {
        self.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
    }
}

/// Declares the parameter struct. Per field: the first doc line is its summary (the
/// `describe` "meaning"), further doc lines the details; `#[param(unit = …)]` its unit
/// (and optionally `show = |p| …`, how `describe` shows the value); `= default`. The
/// generated field doc ends with the unit and the default. For example
///
/// ```text
/// sampler_params! {
///     /// The parameters.
///     #[derive(Debug)]
///     pub struct P {
///         /// Path length.
///         ///
///         /// From the origin.
///         #[param(unit = "m")]
///         pub length: f64 = 3000.0,
///     }
/// }
/// ```
///
/// expands to
///
/// ```text
/// /// The parameters.
/// #[derive(Debug)]
/// pub struct P {
///     /// Path length.
///     ///
///     /// From the origin.
///     ///
///     /// Unit: m. Default: `3000.0`.
///     pub length: f64,
/// }
/// impl Default for P {
///     fn default() -> Self { Self { length: 3000.0 } }
/// }
/// impl P {
///     pub const KEYS: [&'static str; 1] = ["length"];
///     /// One row per field: `| length | <Cell::cell(&self.length)> | m | Path length |`
///     /// (with `show`, `(show)(self)` instead), under the header row.
///     pub fn describe(&self) -> String { … }
/// }
/// ```
macro_rules! sampler_params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                #[doc = $summary:literal]
                $(#[doc = $doc:literal])*
                #[param(unit = $unit:literal $(, show = $show:expr)?)]
                pub $field:ident: $ty:ty = $default:expr,
            )*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(
                #[doc = $summary]
                $(#[doc = $doc])*
                #[doc = ""]
                #[doc = concat!("Unit: ", $unit, ". Default: `", stringify!($default), "`.")]
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    $($field: $default,)*
                }
            }
        }

        impl $name {
            /// Every parameter name (the TOML keys), in declaration order.
            pub const KEYS: [&'static str; [$(stringify!($field)),*].len()] =
                [$(stringify!($field)),*];

            /// A Markdown table of every parameter: field, current value, unit and meaning
            /// (the first line of the field's doc).
            pub fn describe(&self) -> String {
                let mut s = String::from("| field | value | unit | meaning |\n|---|---|---|---|\n");
                $(
                    let value: String = sampler_params!(@show self, $field $(, $show)?);
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} |",
                        stringify!($field),
                        value,
                        $unit,
                        $summary.trim().trim_end_matches('.'),
                    );
                )*
                s
            }
        }
    };
    (@show $self:ident, $field:ident) => {
        Cell::cell(&$self.$field)
    };
    (@show $self:ident, $field:ident, $show:expr) => {
        ($show)($self)
    };
}

sampler_params! {
    /// Parameters of the encounter sampler; every field has a default. Call
    /// [`SamplerParams::validate_for`] with the config once before sampling: `sample_into`
    /// assumes parameters valid under it. [`SamplerParams::describe`] tabulates them with their current values.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    pub struct SamplerParams {
        /// Encounter kinds drawn from.
        ///
        /// A kind may repeat, which weighs it up. The default is all seven.
        #[param(unit = "—")]
        pub kinds: Vec<EncounterKind> = EncounterKind::ALL.to_vec(),
        /// Relative weight (≥ 0) of each entry of `kinds`.
        ///
        /// Same length as `kinds`; empty (the default) means uniform. `traffic` draws its
        /// obstacles' kinds from the non-traffic entries of `kinds` with these weights
        /// (uniformly among those entries if their weights are all zero, so `kinds =
        /// ["traffic", "head_on"]`, `weights = [1, 0]` is head-on traffic only), or
        /// uniformly from all six one-obstacle kinds if there are no such entries.
        #[param(unit = "—", show = |p: &Self| if p.weights.is_empty() {
            "uniform".to_owned()
        } else {
            format!("{:?}", p.weights)
        })]
        pub weights: Vec<f64> = Vec::new(),
        /// Time to CPA `[min, max]`.
        #[param(unit = "s")]
        pub tcpa_range: [f64; 2] = [60.0, 240.0],
        /// CPA distance obstacle centre–barycenter `[min, max]`.
        ///
        /// The default is a collision course.
        #[param(unit = "m")]
        pub miss_distance_range: [f64; 2] = [0.0, 20.0],
        /// Speed of slower moving obstacles as a fraction of `speed` `[min, max]`.
        ///
        /// Every moving obstacle but `being_overtaken`; below 1.
        #[param(unit = "· U_d")]
        pub speed_fraction_range: [f64; 2] = [0.3, 0.8],
        /// Speed of `being_overtaken` obstacles as a fraction of `speed` `[min, max]`.
        ///
        /// Above 1, which breaks Assumption 3.5 ([`sampler`](super) doc, **Kinds**).
        #[param(unit = "· U_d")]
        pub being_overtaken_speed_fraction_range: [f64; 2] = [1.1, 1.4],
        /// Obstacle radius R_o `[min, max]`.
        #[param(unit = "m")]
        pub radius_range: [f64; 2] = [3.0, 15.0],
        /// Chance a moving obstacle is `random_maneuver`, else `constant_velocity`.
        ///
        /// `being_overtaken` obstacles always move at constant velocity.
        #[param(unit = "—")]
        pub random_maneuver_probability: f64 = 0.3,
        /// Chance a moving obstacle is a reactive target ship (behaviour `colregs`).
        ///
        /// A reactive target keeps the COLREGs by its own logic ([`crate::traffic`]),
        /// as a small craft. Above 0, every moving obstacle draws two numbers more from the
        /// episode's RNG (reactive or not, its compliance); at 0 (the default) the
        /// sampler draws exactly what it did before reactive traffic existed.
        #[param(unit = "—")]
        pub reactive_probability: f64 = 0.0,
        /// Chance a reactive target is late (acts only within `late_range`).
        #[param(unit = "—")]
        pub late_probability: f64 = 0.0,
        /// Chance a reactive target is rogue (never acts).
        ///
        /// `late_probability + rogue_probability` is at most 1; the rest are compliant.
        #[param(unit = "—")]
        pub rogue_probability: f64 = 0.0,
        /// Range a late target looks within, between the circles.
        #[param(unit = "m")]
        pub late_range: f64 = 150.0,
        /// Length of the straight path from the origin.
        #[param(unit = "m")]
        pub path_length: f64 = 3000.0,
        /// Whether the path angle γ is uniform in (−π, π]; else it is `path_angle_deg`.
        #[param(unit = "—")]
        pub random_path_angle: bool = true,
        /// Path angle when `random_path_angle` is false.
        ///
        /// NED: 0 = north, 90 = east.
        #[param(unit = "deg")]
        pub path_angle_deg: f64 = 0.0,
        /// Number of vessels, 1 or 2.
        #[param(unit = "—")]
        pub num_vessels: usize = 2,
        /// Episode length.
        ///
        /// `None` means `path_length / speed · 1.3` ([`DURATION_FACTOR`]), 780 s with the
        /// defaults.
        #[param(unit = "s", show = |p: &Self| match p.duration {
            Some(d) => format!("{d}"),
            None => format!("{} (path_length/speed·{DURATION_FACTOR})", p.duration()),
        })]
        pub duration: Option<f64> = None,
        /// Desired along-path speed U_d.
        #[param(unit = "m/s")]
        pub speed: f64 = 5.0,
        /// Most obstacles of a `traffic` encounter.
        ///
        /// A traffic encounter has 2..=`max_obstacles` obstacles (uniform);
        /// 2..=[`MAX_SAMPLED_OBSTACLES`].
        #[param(unit = "—")]
        pub max_obstacles: usize = 4,
        /// Head-on course deviation from reciprocal.
        ///
        /// The largest deviation of the obstacle course from the reciprocal of the path
        /// angle; the default is within the ±6° of Rule 14.
        #[param(unit = "deg")]
        pub head_on_tolerance_deg: f64 = 5.0,
        /// Crossing relative course magnitude `[min, max]`.
        ///
        /// The magnitude of χ_o − γ, to port (negative) for give-way, to starboard for
        /// stand-on. The default starts at 3π/8 ([`sampler`](super) doc, **Kinds**).
        #[param(unit = "deg")]
        pub crossing_angle_range_deg: [f64; 2] = [67.5, 120.0],
        /// Overtaking course deviation from own course.
        ///
        /// Overtaking and being overtaken: the largest deviation of the obstacle course
        /// from the path angle.
        #[param(unit = "deg")]
        pub overtaking_tolerance_deg: f64 = 10.0,
        /// Least start distance barycenter–obstacle centre.
        ///
        /// The default is the thesis' d_ca, [`THESIS_D_CA`] (300 m). Must exceed `radius_range[1]` +
        /// the formation's half width ‖`nsb.sigma_fd_p`‖ + `vessel_radius` (25 m by default).
        #[param(unit = "m")]
        pub min_start_distance: f64 = THESIS_D_CA,
    }
}

/// Checks an interval parameter `field = [lo, hi]`: both in `[min, max]` and `lo ≤ hi`.
fn check_interval(field: &str, r: [f64; 2], min: f64, max: f64) -> Result<()> {
    check_range(&format!("{field}[0]"), r[0], min, max)?;
    check_range(&format!("{field}[1]"), r[1], min, max)?;
    if r[0] > r[1] {
        return Err(ConfigError::Inconsistent {
            fields: format!("{field}[0], {field}[1]"),
            reason: format!(
                "{field}[0] = {} must not exceed {field}[1] = {}",
                r[0], r[1]
            ),
        });
    }
    Ok(())
}

impl SamplerParams {
    /// Episode length \[s\]: `duration`, or `path_length / speed · 1.3` if unset.
    pub fn duration(&self) -> f64 {
        self.duration
            .unwrap_or(self.path_length / self.speed * DURATION_FACTOR)
    }

    /// [`Self::validate`], and that no sampled obstacle can start overlapping a vessel or
    /// the sweep under `cfg`: the clear-start rule's hull distance
    /// ([`clear_start::hull_gap`]) of an obstacle of radius `radius_range[1]` at its nearest
    /// start, `min_start_distance` from the barycenter's start, to a hull ‖`nsb.sigma_fd_p`‖
    /// (two vessels; 0 for one) from it must be positive — so every sampled scenario passes
    /// the clear-start check of [`crate::scenario::Scenario::new`]. (Every obstacle starts
    /// at least `min_start_distance` from the barycenter's start and each hull and the sweep
    /// lie within ‖σ‖ of it, so every hull's surface distance is at least that one, and the
    /// sweep's more.)
    pub fn validate_for(&self, cfg: &EnvConfig) -> Result<()> {
        self.validate()?;
        let spread = if cfg.num_vessels == 2 {
            cfg.nsb.sigma_fd_p.norm()
        } else {
            0.0
        };
        self.check_start_clear(spread, cfg.vessel_radius, "under this config")
    }

    /// The clear start of [`Self::validate_for`] for a formation whose hulls lie `spread`
    /// \[m\] from the barycenter, of radius `vessel_radius` \[m\]; `under` says which
    /// formation (for the error).
    fn check_start_clear(&self, spread: f64, vessel_radius: f64, under: &str) -> Result<()> {
        let radius = self.radius_range[1];
        let gap = clear_start::hull_gap(self.min_start_distance - spread, radius, vessel_radius);
        if gap <= 0.0 {
            return Err(ConfigError::Inconsistent {
                fields: "min_start_distance, radius_range[1], nsb.sigma_fd_p, vessel_radius".into(),
                reason: format!(
                    "min_start_distance = {} m must exceed radius_range[1] + \
                     ‖nsb.sigma_fd_p‖ + vessel_radius = {} m {under}, else an obstacle could \
                     start overlapping a vessel",
                    self.min_start_distance,
                    radius + spread + vessel_radius
                ),
            });
        }
        Ok(())
    }

    /// Validates every field; errors name it (`tcpa_range[1]`, `weights[2]`, …), and
    /// inconsistent combinations name every field involved. Also checks that every kind
    /// that can be drawn can start `min_start_distance` away within `tcpa_range`, and that
    /// no kind is `Single(Situation::None)`.
    pub fn validate(&self) -> Result<()> {
        if self.kinds.is_empty() {
            return Err(ConfigError::Invalid {
                field: "kinds".into(),
                message: "no encounter kind given".into(),
                expected: "a non-empty list of encounter kinds".into(),
            });
        }
        if let Some(i) = self
            .kinds
            .iter()
            .position(|k| *k == EncounterKind::Single(Situation::None))
        {
            return Err(ConfigError::Invalid {
                field: format!("kinds[{i}]"),
                message: "\"none\" is not an encounter kind".into(),
                expected: format!(
                    "one of {}",
                    EncounterKind::ALL
                        .map(|k| format!("{:?}", k.name()))
                        .join(", ")
                ),
            });
        }
        if !self.weights.is_empty() {
            if self.weights.len() != self.kinds.len() {
                return Err(ConfigError::Inconsistent {
                    fields: "kinds, weights".into(),
                    reason: format!(
                        "weights has {} entries but kinds has {} (one weight per kind, \
                         or none for uniform)",
                        self.weights.len(),
                        self.kinds.len()
                    ),
                });
            }
            for (i, w) in self.weights.iter().enumerate() {
                check_range(&format!("weights[{i}]"), *w, 0.0, 1e9)?;
            }
            if self.weights.iter().sum::<f64>() <= 0.0 {
                return Err(ConfigError::Invalid {
                    field: "weights".into(),
                    message: "every weight is zero".into(),
                    expected: "at least one positive weight".into(),
                });
            }
        }
        check_interval("tcpa_range", self.tcpa_range, 1.0, 1e5)?;
        check_interval("miss_distance_range", self.miss_distance_range, 0.0, 1e4)?;
        check_interval("speed_fraction_range", self.speed_fraction_range, 0.0, 0.99)?;
        check_interval(
            "being_overtaken_speed_fraction_range",
            self.being_overtaken_speed_fraction_range,
            1.01,
            10.0,
        )?;
        check_interval("radius_range", self.radius_range, 0.1, 1e3)?;
        check_range(
            "random_maneuver_probability",
            self.random_maneuver_probability,
            0.0,
            1.0,
        )?;
        check_range("reactive_probability", self.reactive_probability, 0.0, 1.0)?;
        check_range("late_probability", self.late_probability, 0.0, 1.0)?;
        check_range("rogue_probability", self.rogue_probability, 0.0, 1.0)?;
        let sum = self.late_probability + self.rogue_probability;
        if sum > 1.0 + 1e-12 {
            return Err(ConfigError::Inconsistent {
                fields: "late_probability, rogue_probability".into(),
                reason: format!("late_probability + rogue_probability = {sum} must be at most 1"),
            });
        }
        check_positive("late_range", self.late_range, 1e5)?;
        check_positive("path_length", self.path_length, 1e6)?;
        check_range("path_angle_deg", self.path_angle_deg, -360.0, 360.0)?;
        crate::limits::check_num_vessels(self.num_vessels)?;
        check_range("speed", self.speed, 0.1, 20.0)?;
        if let Some(d) = self.duration {
            check_positive("duration", d, 1e7)?;
        }
        if !(2..=MAX_SAMPLED_OBSTACLES).contains(&self.max_obstacles) {
            return Err(ConfigError::OutOfRange {
                field: "max_obstacles".into(),
                value: self.max_obstacles as f64,
                expected: format!("2..={MAX_SAMPLED_OBSTACLES}"),
            });
        }
        check_range(
            "head_on_tolerance_deg",
            self.head_on_tolerance_deg,
            0.0,
            30.0,
        )?;
        check_interval(
            "crossing_angle_range_deg",
            self.crossing_angle_range_deg,
            1.0,
            179.0,
        )?;
        check_range(
            "overtaking_tolerance_deg",
            self.overtaking_tolerance_deg,
            0.0,
            60.0,
        )?;
        check_range("min_start_distance", self.min_start_distance, 0.0, 1e5)?;

        // Consistency of the combination.
        let t_max = self.tcpa_range[1];
        // The clear start of the default formation; `validate_for` checks the config's.
        let default = EnvConfig::default();
        self.check_start_clear(
            default.nsb.sigma_fd_p.norm(),
            default.vessel_radius,
            "under the default formation",
        )?;
        if self.speed * t_max > self.path_length {
            return Err(ConfigError::Inconsistent {
                fields: "path_length, speed, tcpa_range[1]".into(),
                reason: format!(
                    "the CPA at speed·tcpa_range[1] = {} m lies beyond the end of the \
                     path_length = {} m path",
                    self.speed * t_max,
                    self.path_length
                ),
            });
        }
        if self.duration() < t_max {
            return Err(ConfigError::Inconsistent {
                fields: "duration, tcpa_range[1]".into(),
                reason: format!(
                    "duration = {} s ends before the latest CPA, tcpa_range[1] = {} s",
                    self.duration(),
                    t_max
                ),
            });
        }
        let fastest = self.being_overtaken_speed_fraction_range[1] * self.speed;
        if fastest > 50.0 {
            return Err(ConfigError::Inconsistent {
                fields: "being_overtaken_speed_fraction_range[1], speed".into(),
                reason: format!(
                    "the fastest obstacle would move at {fastest} m/s, above the 50 m/s \
                     a scenario allows"
                ),
            });
        }
        let traffic = self.kinds.contains(&EncounterKind::Traffic);
        let has_single = self.kinds.iter().any(|k| *k != EncounterKind::Traffic);
        let check_kind = |kind: Situation| -> Result<()> {
            let (delta, f) = self.fastest_closing(kind);
            let reach = closing_fraction(delta, f) * self.speed * t_max;
            if reach < self.min_start_distance {
                return Err(ConfigError::Inconsistent {
                    fields: format!(
                        "min_start_distance, tcpa_range[1], {}",
                        self.speed_field(kind)
                    ),
                    reason: format!(
                        "a {kind} obstacle cannot start min_start_distance = {} m away: \
                         at its fastest closing speed it is at most {reach:.1} m away \
                         tcpa_range[1] = {t_max} s before the CPA",
                        self.min_start_distance
                    ),
                });
            }
            Ok(())
        };
        for kind in &self.kinds {
            if let Some(situation) = kind.situation() {
                check_kind(situation)?;
            }
        }
        if traffic && !has_single {
            for situation in Situation::ENCOUNTERS {
                check_kind(situation)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_field() {
        let err = |f: fn(&mut SamplerParams)| {
            let mut p = SamplerParams::default();
            f(&mut p);
            p.validate().unwrap_err().to_string()
        };
        type Edit = fn(&mut SamplerParams);
        let cases: [(Edit, &str); 14] = [
            (|p| p.tcpa_range[1] = f64::NAN, "tcpa_range[1]"),
            (
                |p| p.tcpa_range = [200.0, 100.0],
                "tcpa_range[0], tcpa_range[1]",
            ),
            (
                |p| p.miss_distance_range[0] = -1.0,
                "miss_distance_range[0]",
            ),
            (
                |p| p.speed_fraction_range[1] = 1.2,
                "speed_fraction_range[1]",
            ),
            (
                |p| p.being_overtaken_speed_fraction_range[0] = 0.9,
                "being_overtaken_speed_fraction_range[0]",
            ),
            (|p| p.radius_range[0] = 0.0, "radius_range[0]"),
            (
                |p| p.random_maneuver_probability = 1.5,
                "random_maneuver_probability",
            ),
            (|p| p.num_vessels = 3, "num_vessels"),
            (|p| p.max_obstacles = 9, "max_obstacles"),
            (
                |p| p.weights = vec![1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                "weights[1]",
            ),
            (|p| p.weights = vec![1.0], "kinds, weights"),
            (|p| p.kinds.clear(), "kinds"),
            (
                |p| p.min_start_distance = 30.0,
                "min_start_distance, radius_range[1]",
            ),
            (
                |p| p.path_length = 1000.0,
                "path_length, speed, tcpa_range[1]",
            ),
        ];
        for (f, field) in cases {
            let e = err(f);
            assert!(e.contains(field), "{field}: {e}");
        }
        // A kind that cannot start far enough away within tcpa_range.
        let e = err(|p| {
            p.kinds = vec![EncounterKind::Single(Situation::BeingOvertaken)];
            p.being_overtaken_speed_fraction_range = [1.05, 1.1];
        });
        assert!(
            e.contains("min_start_distance")
                && e.contains("being_overtaken_speed_fraction_range")
                && e.contains("being_overtaken obstacle"),
            "{e}"
        );
        let e = err(|p| p.duration = Some(100.0));
        assert!(e.contains("duration, tcpa_range[1]"), "{e}");
    }

    #[test]
    fn params_round_trip_through_toml_and_reject_unknown_fields() {
        let p = SamplerParams {
            kinds: vec![
                EncounterKind::Single(Situation::HeadOn),
                EncounterKind::Single(Situation::CrossingGiveWay),
            ],
            weights: vec![2.0, 1.0],
            duration: Some(900.0),
            ..SamplerParams::default()
        };
        let text = toml::to_string(&p).unwrap();
        let back: SamplerParams = toml::from_str(&text).unwrap();
        assert_eq!(back, p);
        let d = SamplerParams::default();
        let back: SamplerParams = toml::from_str(&toml::to_string(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        let partial: SamplerParams =
            toml::from_str("kinds = [\"static\", \"being_overtaken\"]\nspeed = 4.0").unwrap();
        assert_eq!(
            partial.kinds,
            [
                EncounterKind::Single(Situation::Static),
                EncounterKind::Single(Situation::BeingOvertaken)
            ]
        );
        assert_eq!(partial.tcpa_range, d.tcpa_range);
        let e = toml::from_str::<SamplerParams>("tcpa = [1.0, 2.0]").unwrap_err();
        assert!(e.to_string().contains("tcpa"), "{e}");
        let e = toml::from_str::<SamplerParams>("kinds = [\"ramming\"]").unwrap_err();
        assert!(e.to_string().contains("ramming"), "{e}");
    }

    #[test]
    fn describe_and_keys_list_every_field_once() {
        let d = SamplerParams::default().describe();
        let table = toml::Value::try_from(SamplerParams::default()).unwrap();
        let mut fields: Vec<String> = table.as_table().unwrap().keys().cloned().collect();
        fields.push("duration".into()); // None is not serialised
        fields.sort();
        let mut keys = SamplerParams::KEYS.map(String::from).to_vec();
        keys.sort();
        assert_eq!(fields, keys);
        assert_eq!(d.lines().count(), 2 + keys.len());
        for field in SamplerParams::KEYS {
            assert_eq!(
                d.matches(&format!("| {field} |")).count(),
                1,
                "{field}:\n{d}"
            );
        }
        assert!(d.contains("| duration | 780 (path_length/speed·1.3) | s | Episode length |"));
        assert!(d.contains("| weights | uniform | — |"));
        assert!(
            d.contains("| crossing_angle_range_deg | [67.5, 120.0] | deg |"),
            "{d}"
        );
        assert!(d.contains("| kinds | static, head_on, crossing_give_way, crossing_stand_on, overtaking, being_overtaken, traffic | — | Encounter kinds drawn from |"), "{d}");
    }

    #[test]
    fn the_invalid_kind_none_is_rejected() {
        let p = SamplerParams {
            kinds: vec![EncounterKind::Traffic, Situation::None.into()],
            ..SamplerParams::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("kinds[1]: \"none\" is not an encounter kind"),
            "{e}"
        );
    }
}
