//! `EnvConfig`: every parameter of an episode, with the thesis defaults (design spec §8), validated
//! once by [`EnvConfig::validate`]. Scenario files and Python keyword arguments override
//! fields by name through [`EnvConfig::with_overrides`].

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::evaluation::ColregsEvalParams;
use crate::guidance::nsb::NsbParams;
use crate::guidance::path::PathParams;
use crate::limits::check_num_vessels;
use crate::plant::cable::CableParams;
use crate::plant::UsvParams;
use crate::traffic::obstacle::ObstacleParams;

/// Smallest physics step `dt` \[s\] [`EnvConfig::validate`] accepts: below it a decision
/// takes unreasonably many physics steps.
pub const MIN_DT: f64 = 1e-3;

/// Largest number of physics steps per agent step (`decision_interval / dt`), so that one
/// `step()` call is bounded work.
pub const MAX_SUBSTEPS: usize = 10_000;

crate::named_enum! {
    ("action_level", "action level", serde);
    /// Which layer the agent's action replaces (design spec §7.1). Names and parsing:
    /// [`vocabulary`](crate::vocabulary).
    #[derive(Default)]
    pub enum ActionLevel {
        /// `[course offset, speed factor]` ∈ [−1, 1]²: the barycenter velocity reference that
        /// enters the NSB path task in place of LOS (6.32). The CAA baseline acts here.
        #[default]
        Guidance,
        /// Per vessel `[surge, heading offset]` ∈ [−1, 1]² → autopilots; NSB bypassed.
        Vessel,
        /// Per vessel `[throttle, nozzle]` ∈ [−1, 1]² → water jets; autopilot bypassed.
        Actuator,
    }
}

crate::named_enum! {
    ("sweep", "sweep model", serde);
    /// How the mine sweep between the two vessels is modelled (one vessel has none).
    #[derive(Default)]
    pub enum SweepModel {
        /// The towed cable ([`crate::plant::cable`]): a lumped-mass line between the tow
        /// points whose tension acts on both hulls; collisions with its polyline.
        #[default]
        Cable,
        /// The thesis' setting: a straight span between the hulls with no dynamics;
        /// collisions with that segment.
        Segment,
        /// No sweep: only hull and inter-vessel collisions.
        None,
    }
}

/// Scaling of the actions (design spec §7.1). Each component is in [−1, 1]; 0 is the nominal
/// value and ±1 the ends of the range, linearly on each side (so 0 is always nominal even
/// when the range is not centred on it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionParams {
    /// Largest course offset from the nominal LOS course (`guidance`) or heading offset
    /// from the path angle (`vessel`) \[rad\]; default π, so every course is reachable — the
    /// reference policy needs offsets beyond 90° when it avoids with a large α₀ or turns
    /// back to the path behind an obstacle.
    pub max_course_offset: f64,
    /// Barycenter speed at speed factor −1 (`guidance`) [m/s].
    pub speed_min: f64,
    /// Barycenter speed at speed factor +1 (`guidance`) [m/s]; factor 0 is the path's U_d.
    pub speed_max: f64,
}

impl Default for ActionParams {
    fn default() -> Self {
        Self {
            max_course_offset: std::f64::consts::PI,
            speed_min: 2.0,
            speed_max: 7.0,
        }
    }
}

/// Weights of the reward terms (design spec §7.3), all ≥ 0; the sign of each term is fixed.
/// Per-step terms are averaged over the physics steps of one agent step, so at the nominal
/// state the progress term gives about +w_progress per agent step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardWeights {
    /// + w·(v_b·e(γ_p))/U_d: barycenter progress along the path, 1 at nominal speed.
    pub progress: f64,
    /// − w·min(|y_pb|/cross_track_scale, 1): cross-track error.
    pub cross_track: f64,
    /// Cross-track error at which the cross-track penalty saturates \[m\].
    pub cross_track_scale: f64,
    /// − w·min(‖σ̃_f‖/formation_scale, 1): formation error (two vessels only).
    pub formation: f64,
    /// Formation error at which the formation penalty saturates \[m\].
    pub formation_scale: f64,
    /// − w·Σ_j max(0, 1 − d_j/proximity_range)²: closeness of every vessel hull surface (and
    /// the sweep) to every obstacle surface.
    pub proximity: f64,
    /// Surface distance inside which the proximity penalty acts \[m\].
    pub proximity_range: f64,
    /// − w once, on the step a collision ends the episode.
    pub collision: f64,
    /// − w while a sweep limit is violated (barycenter turning radius below
    /// `sweep_limits.min_turn_radius`, or inter-vessel distance outside its band).
    pub sweep_limit: f64,
    /// − w·min(max(0, T_max/cable.working_load − 1), 1): the towed cable's largest tension
    /// over its working load limit (saturating at twice the limit).
    pub tension: f64,
    /// − w while the independent COLREGs classifier sees a give-way or head-on situation
    /// and the barycenter course turns to port of the nominal path course by more than
    /// `colregs.port_turn_tolerance`.
    pub colregs: f64,
    /// + w once, on reaching the last waypoint without collision.
    pub goal: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        Self {
            progress: 1.0,
            cross_track: 0.5,
            cross_track_scale: 100.0,
            formation: 0.3,
            formation_scale: 10.0,
            proximity: 1.0,
            proximity_range: 100.0,
            collision: 100.0,
            sweep_limit: 0.5,
            tension: 1.0,
            colregs: 0.5,
            goal: 10.0,
        }
    }
}

/// Limits the towed mine sweep puts on the formation (metrics and the sweep penalty).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepLimits {
    /// Smallest allowed turning radius of the barycenter track \[m\]; 0.9·R_c by default.
    pub min_turn_radius: f64,
    /// Smallest allowed inter-vessel distance \[m\].
    pub min_distance: f64,
    /// Largest allowed inter-vessel distance \[m\].
    pub max_distance: f64,
}

impl Default for SweepLimits {
    fn default() -> Self {
        Self {
            min_turn_radius: 112.5,
            min_distance: 30.0,
            max_distance: 50.0,
        }
    }
}

/// Every parameter of an episode. Defaults are the thesis values (design spec §8) where the thesis
/// gives one, and documented project choices elsewhere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Physics step \[s\], default 0.1.
    pub dt: f64,
    /// Agent step \[s\], a whole multiple of `dt`; default 1.0 (10 physics steps).
    pub decision_interval: f64,
    /// Where the agent's action enters (design spec §7.1).
    pub action_level: ActionLevel,
    /// Number of vessels, 1 or 2, when a scenario does not say.
    pub num_vessels: usize,
    /// Hull, jets and autopilot of every vessel.
    pub usv: UsvParams,
    /// NSB tasks (6.12)–(6.22).
    pub nsb: NsbParams,
    /// Inscribed circles and waypoint switching (6.55)–(6.60).
    pub path: PathParams,
    /// Lookahead constant μ of (6.34) \[m²\]; 10 000 bounds the lookahead below by 100 m.
    pub mu: f64,
    /// Gain k_θ of the θ update law (6.29) [m/s].
    pub k_theta: f64,
    /// Hull radius of each vessel for collisions and the CAA system radius \[m\].
    pub vessel_radius: f64,
    /// Obstacle motion bounds (Assumptions 3.4–3.5).
    pub obstacle: ObstacleParams,
    /// Action scaling.
    pub action: ActionParams,
    /// Number K of nearest obstacles in the observation.
    pub observed_obstacles: usize,
    /// Reward weights.
    pub reward: RewardWeights,
    /// The sweep model: `cable` (default), `segment` (the thesis') or `none`.
    pub sweep: SweepModel,
    /// The towed cable's properties (used with `sweep = "cable"` and two vessels).
    pub cable: CableParams,
    /// Mine-sweep limits on the formation's geometry (turn radius, distance band).
    pub sweep_limits: SweepLimits,
    /// Independent COLREGs classifier.
    pub colregs: ColregsEvalParams,
    /// Independent COLREGs evaluator (per-encounter verdicts and scores).
    pub evaluator: crate::evaluation::EvaluatorParams,
    /// Reactive traffic (obstacles of behaviour `colregs`): the targets' COLREGs knobs
    /// and their ship presets (`traffic.small_craft`, `traffic.coaster`).
    pub traffic: crate::traffic::TrafficParams,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            dt: 0.1,
            decision_interval: 1.0,
            action_level: ActionLevel::Guidance,
            num_vessels: 2,
            usv: UsvParams::default(),
            nsb: NsbParams::default(),
            path: PathParams::default(),
            mu: 10_000.0,
            k_theta: 1.0,
            vessel_radius: 5.0,
            obstacle: ObstacleParams::default(),
            action: ActionParams::default(),
            observed_obstacles: 4,
            reward: RewardWeights::default(),
            sweep: SweepModel::Cable,
            cable: CableParams::default(),
            sweep_limits: SweepLimits::default(),
            colregs: ColregsEvalParams::default(),
            evaluator: Default::default(),
            traffic: Default::default(),
        }
    }
}

impl EnvConfig {
    /// Validates every field; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        check_range("dt", self.dt, MIN_DT, 1.0)?;
        check_positive("decision_interval", self.decision_interval, 3600.0)?;
        let ratio = self.decision_interval / self.dt;
        if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
            return Err(ConfigError::Inconsistent {
                fields: "decision_interval, dt".into(),
                reason: format!(
                    "decision_interval = {} must be a whole multiple of dt = {}",
                    self.decision_interval, self.dt
                ),
            });
        }
        if ratio.round() > MAX_SUBSTEPS as f64 {
            return Err(ConfigError::Inconsistent {
                fields: "decision_interval, dt".into(),
                reason: format!(
                    "decision_interval / dt = {} / {} = {} physics steps per agent step \
                     (expected at most {MAX_SUBSTEPS})",
                    self.decision_interval,
                    self.dt,
                    ratio.round()
                ),
            });
        }
        check_num_vessels(self.num_vessels)?;
        self.check_dt_against_autopilot()?;
        self.usv.validate(self.dt)?;
        self.usv
            .vessel
            .validate_step(self.dt, self.usv.autopilot.u_max)?;
        self.nsb.validate()?;
        self.path.validate()?;
        check_positive("mu", self.mu, 1e8)?;
        check_positive("k_theta", self.k_theta, 100.0)?;
        check_positive("vessel_radius", self.vessel_radius, 100.0)?;
        self.obstacle.validate()?;
        self.traffic.validate()?;
        self.traffic.validate_ships(self.dt)?;
        let a = &self.action;
        check_positive(
            "action.max_course_offset",
            a.max_course_offset,
            std::f64::consts::PI,
        )?;
        check_positive("action.speed_min", a.speed_min, 20.0)?;
        check_positive("action.speed_max", a.speed_max, 20.0)?;
        crate::error::check_ordered(
            "action.speed_min",
            a.speed_min,
            "action.speed_max",
            a.speed_max,
        )?;
        if self.observed_obstacles > crate::limits::MAX_OBSTACLES {
            return Err(ConfigError::OutOfRange {
                field: "observed_obstacles".into(),
                value: self.observed_obstacles as f64,
                expected: format!("0..={}", crate::limits::MAX_OBSTACLES),
            });
        }
        let r = &self.reward;
        for (f, v) in [
            ("reward.progress", r.progress),
            ("reward.cross_track", r.cross_track),
            ("reward.formation", r.formation),
            ("reward.proximity", r.proximity),
            ("reward.collision", r.collision),
            ("reward.sweep_limit", r.sweep_limit),
            ("reward.tension", r.tension),
            ("reward.colregs", r.colregs),
            ("reward.goal", r.goal),
        ] {
            check_range(f, v, 0.0, 1e6)?;
        }
        check_positive("reward.cross_track_scale", r.cross_track_scale, 1e6)?;
        check_positive("reward.formation_scale", r.formation_scale, 1e6)?;
        check_positive("reward.proximity_range", r.proximity_range, 1e6)?;
        let s = &self.sweep_limits;
        check_range("sweep_limits.min_turn_radius", s.min_turn_radius, 0.0, 1e5)?;
        check_range("sweep_limits.min_distance", s.min_distance, 0.0, 1e5)?;
        check_positive("sweep_limits.max_distance", s.max_distance, 1e5)?;
        crate::error::check_ordered(
            "sweep_limits.min_distance",
            s.min_distance,
            "sweep_limits.max_distance",
            s.max_distance,
        )?;
        if self.sweep == SweepModel::Cable {
            self.cable.validate()?;
        }
        self.colregs.validate()?;
        self.evaluator.validate_within(&self.colregs)
    }

    /// The forward-Euler limits of the autopilot gains (k·dt ≤ 1, ω·dt ≤ 0.5) as
    /// conditions on `dt`: a gain that is valid on its own but too large for this `dt` is
    /// an error naming `dt` and the gain (the autopilot's own check would name the gain
    /// only, as if it were the one to change).
    fn check_dt_against_autopilot(&self) -> Result<()> {
        let ap = &self.usv.autopilot;
        for (field, k, limit) in [
            ("autopilot.k_pu", ap.k_pu, 1.0),
            ("autopilot.k_pr", ap.k_pr, 1.0),
            ("autopilot.k_iu", ap.k_iu, 1.0),
            ("autopilot.k_ir", ap.k_ir, 1.0),
            ("autopilot.k_f", ap.k_f, 1.0),
            ("autopilot.heading_ref.omega", ap.heading_ref.omega, 0.5),
            ("autopilot.surge_ref.omega", ap.surge_ref.omega, 0.5),
            ("autopilot.yaw_rate_ref.omega", ap.yaw_rate_ref.omega, 0.5),
        ] {
            // Gains that are invalid at any dt are left to the autopilot's own check.
            if k.is_finite() && k > 0.0 && k * MIN_DT <= limit && k * self.dt > limit {
                return Err(ConfigError::Inconsistent {
                    fields: format!("dt, {field}"),
                    reason: format!(
                        "dt = {} s is too long for {field} = {k}: its forward-Euler step \
                         needs {field}·dt ≤ {limit} (expected dt ≤ {} s)",
                        self.dt,
                        limit / k
                    ),
                });
            }
        }
        Ok(())
    }

    /// Physics steps per agent step, `decision_interval / dt` (validated to be whole).
    #[inline]
    pub fn substeps(&self) -> usize {
        (self.decision_interval / self.dt).round().max(1.0) as usize
    }

    /// This config with the fields of `overrides` replaced, by name, nested as in the
    /// struct (`dt = 0.05`, `[usv.autopilot] k_f = 0.4`), then validated. An unknown name
    /// or a value of the wrong type is an error that names it; `self` is never changed.
    pub fn with_overrides(&self, overrides: &toml::Table) -> Result<Self> {
        let mut base = toml::Table::try_from(self).map_err(|e| ConfigError::Invalid {
            field: "config".into(),
            message: e.to_string(),
            expected: "a serialisable config".into(),
        })?;
        merge(&mut base, overrides, "");
        let cfg: EnvConfig =
            toml::Value::Table(base)
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Invalid {
                    field: "config".into(),
                    message: e.message().to_owned(),
                    expected: "EnvConfig field names and types (see colav_env::config)".into(),
                })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The config as a TOML table (every field, by name).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("EnvConfig serialises")
    }
}

/// Deep-merges `over` into `base`: tables merge key by key, anything else replaces. Keys
/// absent from `base` are inserted so that deserialisation reports them as unknown.
fn merge(base: &mut toml::Table, over: &toml::Table, prefix: &str) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                merge(b, o, &format!("{prefix}{k}."));
            }
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_are_the_thesis_values() {
        let c = EnvConfig::default();
        c.validate().unwrap();
        assert_eq!(c.substeps(), 10);
        assert_eq!(c.nsb.d_o, 20.0);
        assert_eq!(c.path.r_c, 125.0);
        assert_eq!(c.mu, 10_000.0);
    }

    #[test]
    fn overrides_apply_by_name_and_unknown_names_are_errors() {
        let c = EnvConfig::default();
        let t: toml::Table = toml::from_str("dt = 0.05\n[usv.autopilot]\nk_f = 0.4\n").unwrap();
        let o = c.with_overrides(&t).unwrap();
        assert_eq!(o.dt, 0.05);
        assert_eq!(o.usv.autopilot.k_f, 0.4);
        assert_eq!(o.substeps(), 20);
        let t: toml::Table = toml::from_str("[usv.autopilot]\nk_fff = 0.4\n").unwrap();
        let e = c.with_overrides(&t).unwrap_err().to_string();
        assert!(e.contains("k_fff"), "{e}");
        let t: toml::Table = toml::from_str("dt = nan\n").unwrap();
        let e = c.with_overrides(&t).unwrap_err().to_string();
        assert!(e.contains("dt") && e.contains("NaN"), "{e}");
        let t: toml::Table = toml::from_str("decision_interval = 0.25\n").unwrap();
        assert!(c.with_overrides(&t).is_err());
    }
}
