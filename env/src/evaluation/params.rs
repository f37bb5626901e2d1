//! The parameters of the referee's verdict, [`EvaluatorParams`]: the judgement thresholds
//! and weights of the scoring the [`evaluation`](super) doc specifies, their defaults
//! (scaled from ships to 5 m/s USVs in a 40 m formation), their validation and their
//! sensitivity scaling ([`EvaluatorParams::scaled`]).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::situation::{ColregsEvalParams, Situation};
use crate::error::{check_ordered, check_positive, check_range, ConfigError, Result};
use crate::thesis::THESIS_D_CA;

/// Parameters of the per-encounter verdict ([`EncounterEvaluator`](super::EncounterEvaluator)), scaled to 5 m/s
/// vessels in a 40 m formation. Angles in radians (defaults quoted in degrees); every range
/// is counted from own ship's system circle to the other's centre \[m\] ([`evaluation`](super) doc, **One
/// geometry**); times in seconds; speeds in m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaluatorParams {
    /// r_col: closest range that counts as a collision \[m\]; default 5 = the obstacle
    /// radius R_o (the system circle touches the obstacle). Callers that know R_o override
    /// it per encounter ([`EncounterEvaluator::with_collision_range`](super::EncounterEvaluator::with_collision_range)). Woerner: 200 m for
    /// ships. Not scaled by [`EvaluatorParams::scaled`] (physical, not a judgement).
    pub r_collision: f64,
    /// r_nm: near-miss range \[m\]; default 25 (Woerner: 800 m for ships): 20 m between the
    /// system circle and the hull of a 5 m obstacle, as the former 50 m barycenter range
    /// for the 40 m formation.
    pub r_near_miss: f64,
    /// r_safe: minimum acceptable passing range, full safety score above it \[m\];
    /// default 150 = the thesis d_critical, now counted as the thesis counts it (Woerner's
    /// r_min: 1000 m for ships). Also the predicted-DCPA threshold of risk of collision
    /// (Rule 7).
    pub r_safe: f64,
    /// γ_nm: safety lost between r_safe and r_nm [-]; default 0.4 (Woerner).
    pub gamma_near_miss: f64,
    /// γ_col: safety lost between r_nm and r_col [-]; default 0.6 (Woerner); γ_nm + γ_col
    /// ≤ 1.
    pub gamma_collision: f64,
    /// Range by which a give-way or head-on manoeuvre must have begun \[m\]; default 225:
    /// the thesis activates avoidance at d_ca = 300 m from the system circle and a towed
    /// formation needs 5–10 s to make its turn show as a detectable course change (40–80 m
    /// at up to 8 m/s closing), so 225 m — still ≥ 30 s before a collision at 8 m/s
    /// closing — is the latest onset that counts as early action (Rule 16) at these speeds
    /// (own choice; 250 m from the barycenter of the 40 m formation, the former value).
    pub action_range: f64,
    /// Range below which the stand-on vessel must act and any action is allowed
    /// (Rule 17(b), \[CL\] stage 4, Minne's r_colregs,4) \[m\]; default 150 = the thesis
    /// d_critical.
    pub critical_range: f64,
    /// Range at which the give-way vessel should have acted, so that the stand-on window
    /// of Rule 17(a)(ii) opens if it is not taking appropriate action (\[CL\] stage 3,
    /// Minne's r_colregs,3) \[m\]; default 225 = `action_range` ([`evaluation`](super) doc, **Stand-on
    /// window**). At least `critical_range`.
    pub stand_on_window_range: f64,
    /// Time to CPA (constant velocities, predicted at each sample) at which the give-way
    /// vessel should have acted (the time half of \[K\]'s range-or-time test) \[s\]; default
    /// 45: the thesis crossing (5 and 3 m/s at 90°) reaches `stand_on_window_range` 43 s
    /// before its CPA. 0 disables the time test.
    pub stand_on_window_time: f64,
    /// Range within which crossing the other's bow line counts as crossing ahead \[m\];
    /// default [`THESIS_D_CA`] (300, the thesis d_ca): farther ahead it is not a
    /// close-quarters crossing.
    pub crossing_ahead_range: f64,
    /// Δχ_app: course change readily apparent to the other (Rule 8(b)) \[rad\]; default 15°
    /// (Woerner and Minne use 30° for ships; halved for small, agile USVs, which make it in
    /// about 6 s at the 112.5 m sweep-limit turning radius — own choice).
    pub apparent_course_change: f64,
    /// Δχ_app,13: course change readily apparent when own ship overtakes \[rad\]; default
    /// 10° ([`evaluation`](super) doc, **Overtaking**: the right-sized turn past a slow vessel is
    /// 12–20°; NTNU's colav-simulator evaluator counts 10° as a manoeuvre).
    pub apparent_course_change_overtaking: f64,
    /// ΔU_app: speed reduction readily apparent to the other [m/s]; default 2.5 = half of
    /// 5 m/s, Minne's apparent speed reduction of 50 %.
    pub apparent_speed_change: f64,
    /// Course change that opens a manoeuvre excursion \[rad\]; default 3° (Minne's minimum
    /// detectable heading change is 2°; a little above it so course-keeping noise of the
    /// barycenter does not open excursions).
    pub detectable_course_change: f64,
    /// Speed reduction that opens a manoeuvre excursion [m/s]; default 0.2 (Minne).
    pub detectable_speed_change: f64,
    /// tol_χ: course change (either side) a stand-on vessel may make before the window
    /// opens without penalty \[rad\]; default 10° (own choice, below `apparent_course_change`
    /// so a tolerated change is not one the give-way vessel would read as a manoeuvre).
    pub stand_on_course_tolerance: f64,
    /// tol_U: speed change (either sign) a stand-on vessel may make before the window
    /// opens without penalty [m/s]; default 1.0 = 20 % of 5 m/s (own choice, below
    /// `apparent_speed_change`).
    pub stand_on_speed_tolerance: f64,
    /// Port course change a crossing stand-on vessel acting under Rule 17(a)(ii) may make
    /// while the other is on its port side before it counts as a turn to port (Rule 17(c))
    /// \[rad\]; default 3° = `detectable_course_change` (a port component that shows at all
    /// is one). Below `apparent_course_change`.
    pub stand_on_port_turn_tolerance: f64,
    /// r_oc: overtaking clearance \[m\], below which P_clear grows (soft only); default 75
    /// (own choice: about 50 m from the nearer hull of the 40 m formation to the overtaken
    /// hull, as the former 100 m barycenter range).
    pub overtake_clearance: f64,
    /// Whether an overtaking own ship may alter course to either side (Rule 13 names no
    /// side); default true. False judges overtaking like a crossing give-way: starboard
    /// course change or speed reduction, and the non-starboard penalty.
    pub overtake_either_side: bool,
    /// R_na: largest non-apparent-manoeuvre penalty [-]; default 0.5 (Minne's R_max).
    pub not_apparent_penalty: f64,
    /// γ_ahead,15: weight of crossing ahead in a crossing [-]; default 0.5 (Woerner).
    pub gamma_ahead_crossing: f64,
    /// γ_ahead,13: weight of crossing ahead when overtaking [-]; default 0.3 (Woerner).
    pub gamma_ahead_overtaking: f64,
    /// γ_nsb: weight of a non-starboard manoeuvre [-]; default 0.6 (Woerner, Rule 14; also
    /// used for crossing give-way).
    pub gamma_non_starboard: f64,
    /// γ_delay: weight of the delay penalty in head-on [-]; default 0.2 (Woerner, Rule 14).
    pub gamma_delay_head_on: f64,
    /// γ_ptp: weight of a starboard-to-starboard passing in head-on [-]; default 1.0
    /// (Woerner's γ on the passing side at CPA).
    pub gamma_port_to_port: f64,
    /// γ_17c: weight of a stand-on port turn (Rule 17(c)) [-]; default 0.7 (Minne's
    /// γ_17,port).
    pub gamma_stand_on_port_turn: f64,
}

impl Default for EvaluatorParams {
    fn default() -> Self {
        Self {
            r_collision: 5.0,
            r_near_miss: 25.0,
            r_safe: 150.0,
            gamma_near_miss: 0.4,
            gamma_collision: 0.6,
            action_range: 225.0,
            critical_range: 150.0,
            stand_on_window_range: 225.0,
            stand_on_window_time: 45.0,
            crossing_ahead_range: THESIS_D_CA,
            apparent_course_change: 15f64.to_radians(),
            apparent_course_change_overtaking: 10f64.to_radians(),
            apparent_speed_change: 2.5,
            detectable_course_change: 3f64.to_radians(),
            detectable_speed_change: 0.2,
            stand_on_course_tolerance: 10f64.to_radians(),
            stand_on_speed_tolerance: 1.0,
            stand_on_port_turn_tolerance: 3f64.to_radians(),
            overtake_clearance: 75.0,
            overtake_either_side: true,
            not_apparent_penalty: 0.5,
            gamma_ahead_crossing: 0.5,
            gamma_ahead_overtaking: 0.3,
            gamma_non_starboard: 0.6,
            gamma_delay_head_on: 0.2,
            gamma_port_to_port: 1.0,
            gamma_stand_on_port_turn: 0.7,
        }
    }
}

/// `lo ≤ hi` for two parameters where equality is allowed; the error names both.
fn check_at_most(lo_field: &str, lo: f64, hi_field: &str, hi: f64) -> Result<()> {
    if lo <= hi {
        Ok(())
    } else {
        Err(ConfigError::Inconsistent {
            fields: format!("{lo_field}, {hi_field}"),
            reason: format!("{lo_field} = {lo} must be at most {hi_field} = {hi}"),
        })
    }
}

impl EvaluatorParams {
    /// These parameters with every judgement threshold multiplied by `factor` (for a
    /// sensitivity table, e.g. 0.8 / 1 / 1.2): the ranges `r_near_miss`, `r_safe`,
    /// `action_range`, `critical_range`, `stand_on_window_range`, `crossing_ahead_range`,
    /// `overtake_clearance`; the time `stand_on_window_time`; the angles
    /// `apparent_course_change`, `apparent_course_change_overtaking`,
    /// `detectable_course_change`, `stand_on_course_tolerance`,
    /// `stand_on_port_turn_tolerance`; the speeds `apparent_speed_change`,
    /// `detectable_speed_change`, `stand_on_speed_tolerance`. Unscaled: `r_collision`
    /// (the physical contact range), the weights γ and R_na, `overtake_either_side`, and
    /// the classification geometry, which lives in [`ColregsEvalParams`] (head-on ±6°,
    /// 22.5° abaft the beam, the evaluation range). The orderings `validate` checks among
    /// scaled fields are kept; the caller validates the result (a small factor can bring
    /// `r_near_miss` below `r_collision`, a large one an angle above π).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            r_near_miss: self.r_near_miss * factor,
            r_safe: self.r_safe * factor,
            action_range: self.action_range * factor,
            critical_range: self.critical_range * factor,
            stand_on_window_range: self.stand_on_window_range * factor,
            stand_on_window_time: self.stand_on_window_time * factor,
            crossing_ahead_range: self.crossing_ahead_range * factor,
            apparent_course_change: self.apparent_course_change * factor,
            apparent_course_change_overtaking: self.apparent_course_change_overtaking * factor,
            apparent_speed_change: self.apparent_speed_change * factor,
            detectable_course_change: self.detectable_course_change * factor,
            detectable_speed_change: self.detectable_speed_change * factor,
            stand_on_course_tolerance: self.stand_on_course_tolerance * factor,
            stand_on_speed_tolerance: self.stand_on_speed_tolerance * factor,
            stand_on_port_turn_tolerance: self.stand_on_port_turn_tolerance * factor,
            overtake_clearance: self.overtake_clearance * factor,
            ..*self
        }
    }

    /// Validates every field; errors name `evaluator.<field>`.
    pub fn validate(&self) -> Result<()> {
        self.validate_at("evaluator")
    }

    /// [`validate`](Self::validate), and that every range threshold a verdict can reach is
    /// at most the evaluation range `colregs.range` (both counted from the system circle):
    /// a threshold beyond it could never be crossed after the start. Errors name
    /// `evaluator.<field>` and `colregs.range`.
    pub fn validate_within(&self, colregs: &ColregsEvalParams) -> Result<()> {
        self.validate()?;
        for (name, v) in [
            ("r_safe", self.r_safe),
            ("action_range", self.action_range),
            ("critical_range", self.critical_range),
            ("stand_on_window_range", self.stand_on_window_range),
            ("crossing_ahead_range", self.crossing_ahead_range),
            ("overtake_clearance", self.overtake_clearance),
        ] {
            check_at_most(
                &format!("evaluator.{name}"),
                v,
                "colregs.range",
                colregs.range,
            )?;
        }
        Ok(())
    }

    /// Validates every field; errors name `<prefix>.<field>`, for a config that nests
    /// these parameters under another name.
    pub fn validate_at(&self, prefix: &str) -> Result<()> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_positive(&f("r_collision"), self.r_collision, 1e4)?;
        check_positive(&f("r_near_miss"), self.r_near_miss, 1e4)?;
        check_positive(&f("r_safe"), self.r_safe, 1e5)?;
        check_ordered(
            &f("r_collision"),
            self.r_collision,
            &f("r_near_miss"),
            self.r_near_miss,
        )?;
        check_ordered(
            &f("r_near_miss"),
            self.r_near_miss,
            &f("r_safe"),
            self.r_safe,
        )?;
        check_range(&f("gamma_near_miss"), self.gamma_near_miss, 0.0, 1.0)?;
        check_range(&f("gamma_collision"), self.gamma_collision, 0.0, 1.0)?;
        if self.gamma_near_miss + self.gamma_collision > 1.0 + 1e-12 {
            return Err(ConfigError::Inconsistent {
                fields: format!("{}, {}", f("gamma_near_miss"), f("gamma_collision")),
                reason: format!(
                    "gamma_near_miss + gamma_collision = {} must be at most 1",
                    self.gamma_near_miss + self.gamma_collision
                ),
            });
        }
        check_positive(&f("action_range"), self.action_range, 1e5)?;
        check_positive(&f("critical_range"), self.critical_range, 1e5)?;
        check_ordered(
            &f("critical_range"),
            self.critical_range,
            &f("action_range"),
            self.action_range,
        )?;
        check_positive(&f("stand_on_window_range"), self.stand_on_window_range, 1e5)?;
        check_at_most(
            &f("critical_range"),
            self.critical_range,
            &f("stand_on_window_range"),
            self.stand_on_window_range,
        )?;
        check_range(
            &f("stand_on_window_time"),
            self.stand_on_window_time,
            0.0,
            3600.0,
        )?;
        check_positive(&f("crossing_ahead_range"), self.crossing_ahead_range, 1e5)?;
        for (name, v) in [
            ("apparent_course_change", self.apparent_course_change),
            (
                "apparent_course_change_overtaking",
                self.apparent_course_change_overtaking,
            ),
            ("detectable_course_change", self.detectable_course_change),
        ] {
            check_positive(&f(name), v, PI)?;
        }
        check_positive(
            &f("apparent_speed_change"),
            self.apparent_speed_change,
            20.0,
        )?;
        check_positive(
            &f("detectable_speed_change"),
            self.detectable_speed_change,
            20.0,
        )?;
        for (name, v) in [
            ("apparent_course_change", self.apparent_course_change),
            (
                "apparent_course_change_overtaking",
                self.apparent_course_change_overtaking,
            ),
        ] {
            check_ordered(
                &f("detectable_course_change"),
                self.detectable_course_change,
                &f(name),
                v,
            )?;
        }
        check_ordered(
            &f("detectable_speed_change"),
            self.detectable_speed_change,
            &f("apparent_speed_change"),
            self.apparent_speed_change,
        )?;
        for (name, v) in [
            ("stand_on_course_tolerance", self.stand_on_course_tolerance),
            (
                "stand_on_port_turn_tolerance",
                self.stand_on_port_turn_tolerance,
            ),
        ] {
            check_range(&f(name), v, 0.0, PI)?;
            check_ordered(
                &f(name),
                v,
                &f("apparent_course_change"),
                self.apparent_course_change,
            )?;
        }
        check_range(
            &f("stand_on_speed_tolerance"),
            self.stand_on_speed_tolerance,
            0.0,
            20.0,
        )?;
        check_ordered(
            &f("stand_on_speed_tolerance"),
            self.stand_on_speed_tolerance,
            &f("apparent_speed_change"),
            self.apparent_speed_change,
        )?;
        check_positive(&f("overtake_clearance"), self.overtake_clearance, 1e5)?;
        check_ordered(
            &f("r_near_miss"),
            self.r_near_miss,
            &f("overtake_clearance"),
            self.overtake_clearance,
        )?;
        for (name, v) in [
            ("not_apparent_penalty", self.not_apparent_penalty),
            ("gamma_ahead_crossing", self.gamma_ahead_crossing),
            ("gamma_ahead_overtaking", self.gamma_ahead_overtaking),
            ("gamma_non_starboard", self.gamma_non_starboard),
            ("gamma_delay_head_on", self.gamma_delay_head_on),
            ("gamma_port_to_port", self.gamma_port_to_port),
            ("gamma_stand_on_port_turn", self.gamma_stand_on_port_turn),
        ] {
            check_range(&f(name), v, 0.0, 1.0)?;
        }
        Ok(())
    }

    /// Δχ_app of `situation` \[rad\]: `apparent_course_change_overtaking` when own ship
    /// overtakes, `apparent_course_change` otherwise.
    pub fn apparent_course_change_for(&self, situation: Situation) -> f64 {
        if situation == Situation::Overtaking {
            self.apparent_course_change_overtaking
        } else {
            self.apparent_course_change
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    #[test]
    fn params_validate_and_errors_name_the_field() {
        let p = EvaluatorParams::default();
        p.validate().unwrap();
        let bad = EvaluatorParams {
            r_safe: f64::NAN,
            ..p
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("evaluator.r_safe"));
        let bad = EvaluatorParams {
            r_near_miss: 200.0,
            ..p
        };
        let e = bad.validate_at("colregs").unwrap_err().to_string();
        assert!(
            e.contains("colregs.r_near_miss") && e.contains("colregs.r_safe"),
            "{e}"
        );
        let bad = EvaluatorParams {
            gamma_near_miss: 0.7,
            ..p
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("gamma_collision"));
        let bad = EvaluatorParams {
            stand_on_course_tolerance: deg(20.0),
            ..p
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("stand_on_course_tolerance"));
        let bad = EvaluatorParams {
            critical_range: 400.0,
            ..p
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("critical_range"));
        // Unknown names are rejected, missing ones take the defaults.
        let t: toml::Table = toml::from_str("r_safe = 200.0").unwrap();
        let q: EvaluatorParams = toml::Value::Table(t).try_into().unwrap();
        assert_eq!(q.r_safe, 200.0);
        assert_eq!(q.action_range, EvaluatorParams::default().action_range);
        let t: toml::Table = toml::from_str("r_saf = 200.0").unwrap();
        assert!(toml::Value::Table(t).try_into::<EvaluatorParams>().is_err());
    }
}
