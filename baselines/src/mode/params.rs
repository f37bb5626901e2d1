//! Tuning of the CAA reference policy ([`CaaParams`]): the thesis' chapter-8 values as
//! defaults, the extensions documented field by field, validation and the `[policy]` table.

use serde::{Deserialize, Serialize};

use super::Suggestion;
use crate::caa::{Compensation, CpaReading, THESIS_ALPHA0, THESIS_CRITICAL_ALPHA0};
use crate::colregs::ColregsParams;
use colav_env::error::{check_positive, check_range, Result};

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
    /// the collision rates that chose it are in `docs/design/decisions.md` ("Time-based stand-on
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
    /// Compensation angle of the cone edges: `identity_5_4` (default, erratum E6) or
    /// `as_printed_5_7`, only to reproduce the thesis' chapter-8 simulations (see
    /// [`Compensation`]).
    pub compensation: Compensation,
    /// Path update in collision-avoidance mode.
    pub suggestion: Suggestion,
    /// Inscribed circles (6.58)–(6.60) on avoidance path updates (radius `cfg.path.r_c`).
    pub circles: bool,
    /// Required clear distance between inflated obstacle circles for passing between them
    /// \[m\]; `None` is 2·R_sys ([`default_min_gap`](crate::caa::default_min_gap)).
    pub min_gap: Option<f64>,
    /// COLREGs rules.
    pub colregs: ColregsParams,
    /// While towing the cable: the most course lead \[rad\] the commanded course may
    /// have over the barycenter's course (the formation frame turns with the command, so
    /// a larger lead swings the slots round faster than the hulls can follow with the
    /// tow); default 20° (π: no limit). No effect without a cable.
    pub tow_course_lead: f64,
    /// While towing: the share of the cable's working load above which the policy slows
    /// to `tow_slow_factor`·U_d; default 0.6 (above 1e3: never). No effect without a cable.
    pub tow_slow_tension: f64,
    /// Speed factor over U_d above `tow_slow_tension`; default 0.8.
    pub tow_slow_factor: f64,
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
            tow_course_lead: 20f64.to_radians(),
            tow_slow_tension: 0.6,
            tow_slow_factor: 0.8,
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
        check_range(
            "policy.tow_course_lead",
            self.tow_course_lead,
            0.0,
            std::f64::consts::PI,
        )?;
        check_range("policy.tow_slow_tension", self.tow_slow_tension, 0.0, 1e6)?;
        check_range("policy.tow_slow_factor", self.tow_slow_factor, 0.1, 1.0)?;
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
