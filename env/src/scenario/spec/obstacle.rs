//! A scenario's obstacles: [`ObstacleSpec`], its text form (defaults by speed, the
//! reactive-target keys) and the checks and helm of a reactive target ship.

use serde::{Deserialize, Serialize};

use crate::config::EnvConfig;
use crate::error::{check_positive, ConfigError, Result};
use crate::traffic::obstacle::Behaviour;
use crate::traffic::target_ship::ShipKind;
use crate::traffic::{ComplianceKind, TargetHelm};

use super::{point, prefix};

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
pub(super) fn obstacles<'de, D: serde::Deserializer<'de>>(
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
