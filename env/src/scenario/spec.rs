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

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::EnvConfig;
use crate::error::{check_positive, check_range, check_range_with, ConfigError, Result};
use crate::geometry::Vec2;
use crate::guidance::path::WaypointRoute;
use crate::model::obstacle::Behaviour;
use crate::model::target_ship::ShipKind;
use crate::traffic::{ComplianceKind, TargetHelm};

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

/// One obstacle at the start of the scenario.
///
/// An obstacle of behaviour `colregs` is a reactive target ship ([`crate::traffic`]) and
/// may override how it sails: `ship` (`"small_craft"`, the default, or `"coaster"`: the
/// preset of the config's `traffic` section), `compliance` (`"compliant"`, the default,
/// `"late"` or `"rogue"`), `late_range` (the range a late target looks within \[m\];
/// default the traffic default 150, only with `compliance = "late"`), and the Nomoto
/// `nomoto_t` \[s\] and `nomoto_k` [1/s] of its ship (the autopilot keeps the preset's
/// natural frequency and damping). These keys are errors on other behaviours.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "ObstacleSpecText")]
pub struct ObstacleSpec {
    /// Centre `[north, east]` \[m\].
    pub position: [f64; 2],
    /// NED course \[deg\].
    pub course_deg: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// Radius \[m\].
    pub radius: f64,
    /// How it moves; when a file leaves it out, `static` at speed 0 and
    /// `constant_velocity` otherwise.
    pub behaviour: Behaviour,
    /// `colregs` only: the ship preset (default small craft).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ship: Option<ShipKind>,
    /// `colregs` only: how it keeps the rules (default compliant).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compliance: Option<ComplianceKind>,
    /// `colregs` with `compliance = "late"` only: its late range \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub late_range: Option<f64>,
    /// `colregs` only: the Nomoto time constant T of its ship \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nomoto_t: Option<f64>,
    /// `colregs` only: the Nomoto gain K of its ship [1/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nomoto_k: Option<f64>,
}

/// [`ObstacleSpec`] as written in a file, with `behaviour` optional and the names
/// (`behaviour`, `ship`, `compliance`) as text, parsed with the obstacle's index in the
/// error ([`obstacles`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleSpecText {
    #[serde(deserialize_with = "point")]
    position: [f64; 2],
    course_deg: f64,
    speed: f64,
    radius: f64,
    #[serde(default)]
    behaviour: Option<String>,
    #[serde(default)]
    ship: Option<String>,
    #[serde(default)]
    compliance: Option<String>,
    #[serde(default)]
    late_range: Option<f64>,
    #[serde(default)]
    nomoto_t: Option<f64>,
    #[serde(default)]
    nomoto_k: Option<f64>,
}

impl ObstacleSpecText {
    /// The obstacle, its names parsed; errors name `obstacles[i].<key>` (`i` the index
    /// when known, else `obstacles.<key>`).
    fn parse(self, i: Option<usize>) -> Result<ObstacleSpec> {
        let at = |e: ConfigError| match i {
            Some(i) => prefix(&format!("obstacles[{i}]"), ".", e),
            None => prefix("obstacles", ".", e),
        };
        let behaviour = match self.behaviour {
            Some(b) => Behaviour::parse(&b).map_err(at)?,
            None if self.speed > 0.0 => Behaviour::ConstantVelocity,
            None => Behaviour::Static,
        };
        Ok(ObstacleSpec {
            position: self.position,
            course_deg: self.course_deg,
            speed: self.speed,
            radius: self.radius,
            behaviour,
            ship: self
                .ship
                .map(|n| ShipKind::parse(&n))
                .transpose()
                .map_err(at)?,
            compliance: self
                .compliance
                .map(|n| ComplianceKind::parse(&n))
                .transpose()
                .map_err(at)?,
            late_range: self.late_range,
            nomoto_t: self.nomoto_t,
            nomoto_k: self.nomoto_k,
        })
    }
}

impl TryFrom<ObstacleSpecText> for ObstacleSpec {
    type Error = ConfigError;
    fn try_from(o: ObstacleSpecText) -> Result<Self> {
        o.parse(None)
    }
}

/// The `obstacles` list; a bad name's error names the obstacle's index.
fn obstacles<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<ObstacleSpec>, D::Error> {
    Vec::<ObstacleSpecText>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(|(i, o)| o.parse(Some(i)).map_err(serde::de::Error::custom))
        .collect()
}

impl ObstacleSpec {
    /// Checks the reactive-traffic keys of obstacle `i` (struct doc): only on `colregs`,
    /// `late_range` only for a late target, every number positive; errors name
    /// `obstacles[i].<key>`.
    pub fn validate_traffic(&self, i: usize) -> Result<()> {
        let reactive = self.behaviour == Behaviour::Colregs;
        let given = [
            ("ship", self.ship.is_some()),
            ("compliance", self.compliance.is_some()),
            ("late_range", self.late_range.is_some()),
            ("nomoto_t", self.nomoto_t.is_some()),
            ("nomoto_k", self.nomoto_k.is_some()),
        ];
        if let (false, Some((key, _))) = (reactive, given.iter().find(|g| g.1)) {
            return Err(ConfigError::Invalid {
                field: format!("obstacles[{i}].{key}"),
                message: format!(
                    "is set on an obstacle of behaviour \"{}\"",
                    self.behaviour.name()
                ),
                expected: "behaviour = \"colregs\" (a reactive target ship) for ship, \
                           compliance, late_range, nomoto_t and nomoto_k"
                    .into(),
            });
        }
        // The field names are formatted only on error: a reset allocates nothing.
        let positive = |key: &str, v: f64, hi: f64| {
            if v.is_finite() && v > 0.0 && v <= hi {
                Ok(())
            } else {
                check_positive(&format!("obstacles[{i}].{key}"), v, hi)
            }
        };
        if let Some(r) = self.late_range {
            positive("late_range", r, 1e5)?;
            if self.compliance != Some(ComplianceKind::Late) {
                return Err(ConfigError::Inconsistent {
                    fields: format!("obstacles[{i}].late_range, obstacles[{i}].compliance"),
                    reason: format!(
                        "late_range is the range of a late target, but obstacle {i} is {}",
                        self.compliance.unwrap_or_default().name()
                    ),
                });
            }
        }
        if let Some(t) = self.nomoto_t {
            positive("nomoto_t", t, 1e4)?;
        }
        if let Some(k) = self.nomoto_k {
            positive("nomoto_k", k, 100.0)?;
        }
        Ok(())
    }

    /// The helm of obstacle `i` if it is a reactive target (behaviour `colregs`): its
    /// ship (the preset of `cfg.traffic`, with its own Nomoto T and K), validated at
    /// `cfg.dt` (errors name `obstacles[i].<ship>.<field>` and `dt`), and its watch
    /// officer on the obstacle's course and speed.
    pub fn target_helm(&self, i: usize, cfg: &EnvConfig) -> Result<Option<TargetHelm>> {
        if self.behaviour != Behaviour::Colregs {
            return Ok(None);
        }
        self.validate_traffic(i)?;
        let kind = self.ship.unwrap_or_default();
        let preset = *cfg.traffic.ship(kind);
        // The presets are validated at dt with the config; an obstacle's own T and K here
        // (the only allocating check of a reset, and only with them).
        let handling = if self.nomoto_t.is_some() || self.nomoto_k.is_some() {
            let h = preset.with_nomoto(
                self.nomoto_t.unwrap_or(preset.t),
                self.nomoto_k.unwrap_or(preset.k),
            );
            h.validate_at(&format!("obstacles[{i}].{}", kind.name()), cfg.dt)?;
            h
        } else {
            preset
        };
        let late_range = self
            .late_range
            .unwrap_or(crate::traffic::ComplianceMix::default().late_range);
        Ok(Some(TargetHelm::new(
            handling,
            self.course_deg.to_radians(),
            self.speed,
            self.compliance.unwrap_or_default().with_range(late_range),
        )))
    }
}

/// One `[north, east]` point: exactly two numbers (serde's fixed-size arrays would drop a
/// third one silently).
fn point<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 2]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!(
            "a point has {} numbers, expected 2 ([north, east])",
            v.len()
        ))
    })
}

/// A list of `[north, east]` points; the error names the index of a malformed one.
fn points<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec<[f64; 2]>, D::Error> {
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
    /// Episode length \[s\]; the episode is truncated after it.
    pub duration: f64,
    /// 1 (a single USV on the path) or 2 (the formation towing the sweep).
    pub num_vessels: usize,
    /// The barycenter path.
    pub path: PathSpec,
    /// Obstacles, at most [`crate::episode::MAX_OBSTACLES`].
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
        crate::config::check_num_vessels(self.num_vessels)?;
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

/// Largest scenario file [`read_scenario_text`] reads: 1 MiB, far above any hand-written
/// scenario (the largest shipped one is a few KiB).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// The scenario files (`*.toml`) of the folder `dir`, in file-name order (the readers'
/// `load_dir`s parse them).
pub fn scenario_files(dir: &Path) -> Result<Vec<std::path::PathBuf>> {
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
    Ok(files)
}

/// The one reader of scenario files: the text of `path`, which must be a regular file
/// (checked on its metadata before it is opened, so a FIFO, a character device such as
/// `/dev/zero` or a folder is refused without blocking) of at most
/// [`MAX_SCENARIO_BYTES`] bytes of UTF-8 (at most that many are read, so a file that
/// grows while being read cannot exhaust memory either). Errors name the path.
pub fn read_scenario_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let origin = || path.display().to_string();
    let io_err = |e: std::io::Error| ConfigError::Invalid {
        field: origin(),
        message: e.to_string(),
        expected: "a readable TOML scenario file".into(),
    };
    let meta = std::fs::metadata(path).map_err(io_err)?;
    if !meta.is_file() {
        return Err(ConfigError::Invalid {
            field: origin(),
            message: format!("is not a regular file ({})", file_kind(&meta.file_type())),
            expected: "a regular TOML scenario file".into(),
        });
    }
    let file = std::fs::File::open(path).map_err(io_err)?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err)?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(ConfigError::Invalid {
            field: origin(),
            message: format!(
                "is larger than the scenario file limit of {MAX_SCENARIO_BYTES} bytes"
            ),
            expected: format!("a scenario file of at most {MAX_SCENARIO_BYTES} bytes (1 MiB)"),
        });
    }
    String::from_utf8(bytes).map_err(|e| ConfigError::Invalid {
        field: origin(),
        message: format!("is not UTF-8 text ({e})"),
        expected: "a UTF-8 TOML scenario file".into(),
    })
}

/// A file type in words, for the error of [`read_scenario_text`].
fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else if t.is_symlink() {
        "a symbolic link"
    } else {
        "not a file"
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
