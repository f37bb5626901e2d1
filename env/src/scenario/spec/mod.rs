//! A scenario as a user writes it by hand, in TOML (or JSON through serde):
//!
//! ```toml
//! duration = 600.0                 # seconds, then truncation
//! num_vessels = 2                  # 1 or 2
//! [path]
//! waypoints = [[0.0, 0.0], [1500.0, 1500.0]]   # barycenter path, metres [north, east]
//! speed = 5.0                      # desired along-path speed U_d, m/s
//! [[obstacles]]
//! position = [424.3, 424.3]        # metres [north, east]
//! course_deg = 0.0                 # NED course, degrees
//! speed = 0.0                      # m/s
//! radius = 5.0                     # metres
//! behaviour = "static"             # static | constant_velocity | random_maneuver | colregs
//! [config]                         # optional overrides of EnvConfig fields by name
//! ```
//!
//! Optional extras: `name`, `description`, and a `[start]` table perturbing the initial
//! state (see [`StartSpec`]). A `[policy]` table (the reference policy's tuning) belongs
//! to the policy, not to the environment: this reader refuses it, and the reader of
//! colav-baselines (`colav_baselines::scenario_file::ScenarioFile`) takes a file with
//! one. Unknown fields are errors, and so is a point (waypoint,
//! obstacle position) with other than two numbers. An obstacle without `behaviour` is
//! `static` when its speed is 0 and `constant_velocity` when it moves; an explicit
//! `static` with a speed above 0 is an error. `num_vessels` belongs at the top level: a
//! `[config] num_vessels` that contradicts it is an error.

//!
//! This module holds the scenario and its path and start; [`obstacle`] the obstacles (their
//! text form and the checks of reactive targets), [`files`] the one bounded reader of
//! scenario files.

pub mod files;
pub mod obstacle;

pub use files::{read_scenario_text, scenario_files, MAX_SCENARIO_BYTES};
pub use obstacle::ObstacleSpec;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::EnvConfig;
use crate::error::{check_range, check_range_with, ConfigError, Result};
use crate::geometry::Vec2;
use crate::guidance::path::WaypointRoute;
use crate::traffic::obstacle::Behaviour;

use obstacle::obstacles;

/// The barycenter path of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Waypoints `[north, east]` \[m\]; the barycenter starts at the first.
    #[serde(deserialize_with = "points")]
    pub waypoints: Vec<[f64; 2]>,
    /// Desired along-path speed U_d [m/s].
    pub speed: f64,
}

/// One `[north, east]` point: exactly two numbers (serde's fixed-size arrays would drop a
/// third one silently).
pub(super) fn point<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 2]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!(
            "a point has {} numbers, expected 2 ([north, east])",
            v.len()
        ))
    })
}

/// A list of `[north, east]` points; the error names the index of a malformed one.
pub(super) fn points<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<[f64; 2]>, D::Error> {
    let v = Vec::<Vec<f64>>::deserialize(d)?;
    v.iter()
        .enumerate()
        .map(|(i, p)| {
            <[f64; 2]>::try_from(p.as_slice()).map_err(|_| {
                serde::de::Error::custom(format!(
                    "waypoints[{i}] has {} numbers, expected 2 ([north, east])",
                    p.len()
                ))
            })
        })
        .collect()
}

/// Perturbation of the initial state, relative to the nominal start (barycenter on the
/// first waypoint, heading along the first leg at U_d, vessels in formation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct StartSpec {
    /// Barycenter offset along the first leg \[m\].
    pub along_track: f64,
    /// Barycenter offset across the first leg, + starboard \[m\].
    pub cross_track: f64,
    /// Heading offset of every vessel from the first leg's angle \[deg\].
    pub heading_deg: f64,
    /// Offset of vessel 1 from its formation slot, path frame `[along, cross]` \[m\]
    /// (vessel 2 gets the opposite, so the barycenter stays put).
    pub formation_error: [f64; 2],
}

/// A whole scenario as written: [`Scenario::new`](crate::scenario::Scenario::new) validates it
/// into what `Episode::reset` starts from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// A short name (tables and figures).
    #[serde(default)]
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Episode length \[s\]; the episode is truncated after it.
    pub duration: f64,
    /// 1 (a single USV on the path) or 2 (the formation towing the sweep).
    pub num_vessels: usize,
    /// The barycenter path.
    pub path: PathSpec,
    /// Obstacles, at most [`crate::limits::MAX_OBSTACLES`].
    #[serde(default, deserialize_with = "obstacles")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Initial-state perturbation.
    #[serde(default)]
    pub start: StartSpec,
    /// Overrides of `EnvConfig` fields by name.
    #[serde(default)]
    pub config: toml::Table,
}

/// Top-level tables of a scenario file that belong to another reader, and that reader:
/// [`ScenarioSpec::from_toml_str`] refuses them with an error naming both.
pub const FOREIGN_TABLES: [(&str, &str); 1] = [(
    "policy",
    "the reference policy's reader (colav_baselines::scenario_file::ScenarioFile, used by \
     `colavgym run`, `reproduce` and the fixed scenarios of the vectorised env)",
)];

impl Default for ScenarioSpec {
    /// An empty straight-north scenario of two vessels (useful as a sampler buffer).
    fn default() -> Self {
        Self {
            name: String::new(),
            description: String::new(),
            duration: 600.0,
            num_vessels: 2,
            path: PathSpec {
                waypoints: vec![[0.0, 0.0], [3000.0, 0.0]],
                speed: 5.0,
            },
            obstacles: Vec::new(),
            start: StartSpec::default(),
            config: toml::Table::new(),
        }
    }
}

impl ScenarioSpec {
    /// Parses and validates a scenario from TOML text; `origin` (a file name) prefixes
    /// every error. A top-level table of another reader ([`FOREIGN_TABLES`]: `[policy]`)
    /// is an error that names it and its reader.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let table: toml::Table = toml::from_str(text).map_err(|e| syntax_error(origin, e))?;
        refuse_foreign(&table, origin)?;
        // Parsed again from the text, so that errors keep their line and column.
        let spec: ScenarioSpec = toml::from_str(text).map_err(|e| syntax_error(origin, e))?;
        spec.validate().map_err(|e| prefix(origin, ": ", e))?;
        Ok(spec)
    }

    /// Parses and validates a scenario from a parsed TOML table (a scenario file with the
    /// tables of other readers taken out); `origin` prefixes every error, and a foreign
    /// table left in is refused as by [`ScenarioSpec::from_toml_str`].
    pub fn from_toml_table(table: toml::Table, origin: &str) -> Result<Self> {
        refuse_foreign(&table, origin)?;
        let spec: ScenarioSpec = toml::Value::Table(table)
            .try_into()
            .map_err(|e| syntax_error(origin, e))?;
        spec.validate().map_err(|e| prefix(origin, ": ", e))?;
        Ok(spec)
    }

    /// Reads, parses and validates a scenario file (a regular file of at most
    /// [`MAX_SCENARIO_BYTES`], see [`read_scenario_text`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read_scenario_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Every scenario file (`*.toml`) of the folder `dir`, parsed and validated, in
    /// file-name order.
    pub fn load_dir(dir: impl AsRef<Path>) -> Result<Vec<(std::path::PathBuf, ScenarioSpec)>> {
        scenario_files(dir.as_ref())?
            .into_iter()
            .map(|p| Self::from_file(&p).map(|s| (p, s)))
            .collect()
    }

    /// The fixed workload of the benchmarks and profiling examples: a two-vessel formation
    /// on a straight 1000 km path with 4 obstacles at 3 m/s (two constant-velocity, two
    /// manoeuvring), none close enough to end the episode early.
    pub fn benchmark_traffic() -> Self {
        let mut spec = ScenarioSpec {
            name: "benchmark_traffic".into(),
            duration: 1e6,
            ..ScenarioSpec::default()
        };
        spec.path.waypoints = vec![[0.0, 0.0], [1e6, 0.0]];
        for k in 0..4 {
            spec.obstacles.push(ObstacleSpec {
                position: [3000.0 + 500.0 * k as f64, 2000.0 - 1000.0 * k as f64],
                course_deg: 90.0 * k as f64,
                speed: 3.0,
                radius: 5.0,
                behaviour: if k % 2 == 0 {
                    Behaviour::ConstantVelocity
                } else {
                    Behaviour::RandomManeuver
                },
                ..ObstacleSpec::default()
            });
        }
        spec
    }

    /// The scenario as TOML text.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("ScenarioSpec serialises")
    }

    /// Checks every number: finite, in range, and named in the error
    /// (`obstacles[1].speed`, `path.waypoints[2].north`).
    pub fn validate(&self) -> Result<()> {
        check_range("duration", self.duration, 1e-3, 1e7)?;
        crate::limits::check_num_vessels(self.num_vessels)?;
        let w = &self.path.waypoints;
        WaypointRoute::validate_waypoints_with(w.len(), |i| Vec2::new(w[i][0], w[i][1]))
            .map_err(|e| prefix("path", ".", e))?;
        check_range("path.speed", self.path.speed, 0.1, 20.0)?;
        if self.obstacles.len() > crate::limits::MAX_OBSTACLES {
            return Err(ConfigError::OutOfRange {
                field: "obstacles".into(),
                value: self.obstacles.len() as f64,
                expected: format!("at most {} obstacles", crate::limits::MAX_OBSTACLES),
            });
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_range_with(
                || format!("obstacles[{i}].position[0]"),
                o.position[0],
                -1e7,
                1e7,
            )?;
            check_range_with(
                || format!("obstacles[{i}].position[1]"),
                o.position[1],
                -1e7,
                1e7,
            )?;
            check_range_with(
                || format!("obstacles[{i}].course_deg"),
                o.course_deg,
                -1e4,
                1e4,
            )?;
            check_range_with(|| format!("obstacles[{i}].speed"), o.speed, 0.0, 50.0)?;
            check_range_with(|| format!("obstacles[{i}].radius"), o.radius, 0.01, 1e4)?;
            if o.behaviour == Behaviour::Static && o.speed > 0.0 {
                return Err(ConfigError::OutOfRange {
                    field: format!("obstacles[{i}].speed"),
                    value: o.speed,
                    expected: "0 for behaviour \"static\" (or a moving behaviour)".into(),
                });
            }
            o.validate_traffic(i)?;
        }
        if let Some(v) = self.config.get("num_vessels") {
            if v.as_integer() != Some(self.num_vessels as i64) {
                return Err(ConfigError::Inconsistent {
                    fields: "num_vessels, config.num_vessels".into(),
                    reason: format!(
                        "config.num_vessels = {v} contradicts num_vessels = {} \
                         (set the vessel count once, at the top level)",
                        self.num_vessels
                    ),
                });
            }
        }
        let s = &self.start;
        check_range("start.along_track", s.along_track, -1e5, 1e5)?;
        check_range("start.cross_track", s.cross_track, -1e5, 1e5)?;
        check_range("start.heading_deg", s.heading_deg, -360.0, 360.0)?;
        check_range("start.formation_error[0]", s.formation_error[0], -1e4, 1e4)?;
        check_range("start.formation_error[1]", s.formation_error[1], -1e4, 1e4)
    }

    /// The waypoints as NED vectors.
    pub fn waypoints_ned(&self) -> Vec<Vec2> {
        self.path
            .waypoints
            .iter()
            .map(|w| Vec2::new(w[0], w[1]))
            .collect()
    }

    /// `base` with this scenario's `[config]` overrides and its `num_vessels` applied.
    pub fn config(&self, base: &EnvConfig) -> Result<EnvConfig> {
        let mut cfg = base
            .with_overrides(&self.config)
            .map_err(|e| prefix("config", ".", e))?;
        cfg.num_vessels = self.num_vessels;
        Ok(cfg)
    }
}

/// A TOML or schema error of the scenario text from `origin`, on one line.
fn syntax_error(origin: &str, e: toml::de::Error) -> ConfigError {
    ConfigError::Invalid {
        field: origin.to_owned(),
        message: e.to_string().trim_end().replace('\n', " | "),
        expected: "a scenario with duration, num_vessels, [path] waypoints and speed, \
                   optional [[obstacles]] and [config]"
            .into(),
    }
}

/// Refuses a top-level table of another reader ([`FOREIGN_TABLES`]).
fn refuse_foreign(table: &toml::Table, origin: &str) -> Result<()> {
    match FOREIGN_TABLES.iter().find(|(k, _)| table.contains_key(*k)) {
        None => Ok(()),
        Some((key, reader)) => Err(ConfigError::Invalid {
            field: format!("{origin}: [{key}]"),
            message: format!("the [{key}] table is not read by the environment's scenario reader"),
            expected: format!("a scenario without [{key}], or {reader}"),
        }),
    }
}

/// Prefixes the field of an error with where it came from: `origin` and `sep` give
/// `bad.toml: obstacles[0].speed` (sep ": ") or `path.waypoints[1].east` (sep ".").
pub(crate) fn prefix(origin: &str, sep: &str, e: ConfigError) -> ConfigError {
    let join = |f: String| {
        if f.is_empty() {
            origin.to_owned()
        } else {
            format!("{origin}{sep}{f}")
        }
    };
    match e {
        ConfigError::NonFinite {
            field,
            value,
            expected,
        } => ConfigError::NonFinite {
            field: join(field),
            value,
            expected,
        },
        ConfigError::OutOfRange {
            field,
            value,
            expected,
        } => ConfigError::OutOfRange {
            field: join(field),
            value,
            expected,
        },
        ConfigError::Invalid {
            field,
            message,
            expected,
        } => ConfigError::Invalid {
            field: join(field),
            message,
            expected,
        },
        ConfigError::Inconsistent { fields, reason } => ConfigError::Inconsistent {
            fields: join(fields),
            reason,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"
duration = 600.0
num_vessels = 2
[path]
waypoints = [[0.0, 0.0], [1500.0, 1500.0]]
speed = 5.0
[[obstacles]]
position = [424.3, 424.3]
course_deg = 0.0
speed = 0.0
radius = 5.0
behaviour = "static"
[config]
dt = 0.05
"#;

    #[test]
    fn the_documented_example_loads() {
        let s = ScenarioSpec::from_toml_str(EXAMPLE, "example.toml").unwrap();
        assert_eq!(s.obstacles.len(), 1);
        assert_eq!(s.obstacles[0].behaviour, Behaviour::Static);
        let cfg = s.config(&EnvConfig::default()).unwrap();
        assert_eq!(cfg.dt, 0.05);
        let back = ScenarioSpec::from_toml_str(&s.to_toml_string(), "round-trip").unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn a_policy_table_is_refused_naming_its_reader() {
        let text = format!("{EXAMPLE}[policy]\nd_ca = 300.0\n");
        let e = ScenarioSpec::from_toml_str(&text, "tuned.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tuned.toml") && e.contains("[policy]") && e.contains("ScenarioFile"),
            "{e}"
        );
        let mut table: toml::Table = text.parse().unwrap();
        let e = ScenarioSpec::from_toml_table(table.clone(), "tuned.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("[policy]"), "{e}");
        table.remove("policy");
        let s = ScenarioSpec::from_toml_table(table, "tuned.toml").unwrap();
        assert_eq!(
            s,
            ScenarioSpec::from_toml_str(EXAMPLE, "example.toml").unwrap()
        );
    }

    #[test]
    fn a_missing_field_is_named_with_the_file() {
        let text = EXAMPLE.replace("speed = 5.0\n", "");
        let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("speed"), "{e}");
        let text = EXAMPLE.replace("duration = 600.0\n", "");
        let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("duration"), "{e}");
    }

    #[test]
    fn an_unknown_field_is_named_with_the_file() {
        let text = EXAMPLE.replace("radius = 5.0", "radius = 5.0\ncolour = \"red\"");
        let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("colour"), "{e}");
        let text = EXAMPLE.replace("dt = 0.05", "dtt = 0.05");
        let s = ScenarioSpec::from_toml_str(&text, "bad.toml").unwrap();
        let e = s.config(&EnvConfig::default()).unwrap_err().to_string();
        assert!(e.contains("dtt"), "{e}");
    }

    #[test]
    fn a_non_finite_number_is_named_with_the_file() {
        let text = EXAMPLE.replace("speed = 0.0", "speed = nan");
        let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.toml") && e.contains("obstacles[0].speed") && e.contains("NaN"),
            "{e}"
        );
        let text = EXAMPLE.replace("[1500.0, 1500.0]", "[1500.0, inf]");
        let e = ScenarioSpec::from_toml_str(&text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.toml") && e.contains("waypoints[1].east"),
            "{e}"
        );
    }
}
