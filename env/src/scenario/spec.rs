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
//! behaviour = "static"             # static | constant_velocity | random_maneuver
//! [config]                         # optional overrides of EnvConfig fields by name
//! ```
//!
//! Optional extras: `name`, `description`, and a `[start]` table perturbing the initial
//! state (see [`StartSpec`]). Unknown fields are errors.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::EnvConfig;
use crate::error::{check_range, check_range_with, ConfigError, Result};
use crate::geometry::Vec2;
use crate::guidance::path::WaypointRoute;
use crate::model::obstacle::Behaviour;

/// The barycenter path of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Waypoints `[north, east]` [m]; the barycenter starts at the first.
    pub waypoints: Vec<[f64; 2]>,
    /// Desired along-path speed U_d [m/s].
    pub speed: f64,
}

/// One obstacle at the start of the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Centre `[north, east]` [m].
    pub position: [f64; 2],
    /// NED course [deg].
    pub course_deg: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// Radius [m].
    pub radius: f64,
    /// How it moves.
    #[serde(default)]
    pub behaviour: Behaviour,
}

/// Perturbation of the initial state, relative to the nominal start (barycenter on the
/// first waypoint, heading along the first leg at U_d, vessels in formation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct StartSpec {
    /// Barycenter offset along the first leg [m].
    pub along_track: f64,
    /// Barycenter offset across the first leg, + starboard [m].
    pub cross_track: f64,
    /// Heading offset of every vessel from the first leg's angle [deg].
    pub heading_deg: f64,
    /// Offset of vessel 1 from its formation slot, path frame `[along, cross]` [m]
    /// (vessel 2 gets the opposite, so the barycenter stays put).
    pub formation_error: [f64; 2],
}

/// A whole scenario: what `Episode::reset` starts from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// A short name (tables and figures).
    #[serde(default)]
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Episode length [s]; the episode is truncated after it.
    pub duration: f64,
    /// 1 (a single USV on the path) or 2 (the formation towing the sweep).
    pub num_vessels: usize,
    /// The barycenter path.
    pub path: PathSpec,
    /// Obstacles, at most [`crate::episode::MAX_OBSTACLES`].
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Initial-state perturbation.
    #[serde(default)]
    pub start: StartSpec,
    /// Overrides of `EnvConfig` fields by name.
    #[serde(default)]
    pub config: toml::Table,
    /// Options of the reference policy (interpreted by colav-baselines, not by the env).
    #[serde(default)]
    pub policy: toml::Table,
}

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
            policy: toml::Table::new(),
        }
    }
}

impl ScenarioSpec {
    /// Parses and validates a scenario from TOML text; `origin` (a file name) prefixes
    /// every error.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let spec: ScenarioSpec = toml::from_str(text).map_err(|e| ConfigError::Invalid {
            field: origin.to_owned(),
            message: e.to_string().trim_end().replace('\n', " | "),
            expected: "a scenario with duration, num_vessels, [path] waypoints and speed, \
                       optional [[obstacles]] and [config]"
                .into(),
        })?;
        spec.validate().map_err(|e| prefix(origin, ": ", e))?;
        Ok(spec)
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Invalid {
            field: origin.clone(),
            message: e.to_string(),
            expected: "a readable TOML scenario file".into(),
        })?;
        Self::from_toml_str(&text, &origin)
    }

    /// Every scenario file (`*.toml`) of the folder `dir`, parsed and validated, in
    /// file-name order.
    pub fn load_dir(dir: impl AsRef<Path>) -> Result<Vec<(std::path::PathBuf, ScenarioSpec)>> {
        let dir = dir.as_ref();
        let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| ConfigError::Invalid {
                field: dir.display().to_string(),
                message: e.to_string(),
                expected: "a folder of scenario files (*.toml)".into(),
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        files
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
        if !(1..=2).contains(&self.num_vessels) {
            return Err(ConfigError::OutOfRange {
                field: "num_vessels".into(),
                value: self.num_vessels as f64,
                expected: "1 or 2".into(),
            });
        }
        let w = &self.path.waypoints;
        WaypointRoute::validate_waypoints_with(w.len(), |i| Vec2::new(w[i][0], w[i][1]))
            .map_err(|e| prefix("path", ".", e))?;
        check_range("path.speed", self.path.speed, 0.1, 20.0)?;
        if self.obstacles.len() > crate::episode::MAX_OBSTACLES {
            return Err(ConfigError::OutOfRange {
                field: "obstacles".into(),
                value: self.obstacles.len() as f64,
                expected: format!("at most {} obstacles", crate::episode::MAX_OBSTACLES),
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
