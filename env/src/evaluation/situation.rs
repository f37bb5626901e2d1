//! The COLREGs vocabulary of the workspace — [`Situation`], the situations of one
//! encounter — and the referee's classifier [`classify`].
//!
//! Two classifiers speak this vocabulary, and stay separate by design: the CAA baseline's
//! (`colav_baselines::colregs::classify`, the thesis' course-difference rule (5.17)–(5.24),
//! kept as published, erratum E16) decides what the policy does; [`classify`] here decides
//! how the metrics judge it, so a policy is not graded with its own classifier. The
//! sampler's encounter kinds are situations too (`EncounterKind::Single`), plus traffic.
//!
//! [`classify`] judges an encounter by relative bearing and aspect, not by the course
//! difference the CAA baseline uses. Rules 13–15 as usually operationalised (e.g. Woerner
//! et al.; Minne, in NTNU's colav-simulator): own ship is *overtaking* when it comes up
//! from more than 22.5° abaft the other vessel's beam (Rule 13), *being overtaken* when the
//! other comes up from more than 22.5° abaft own beam; *head-on* when the courses are
//! reciprocal within ±6° and the other is ahead (Rule 14); otherwise *crossing* (Rule 15),
//! give-way when the other is on own starboard side, stand-on when it is on the port side.
//! Angles are NED (module doc of [`evaluation`](super)).

use std::f64::consts::{FRAC_PI_2, PI};

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, Result};
use crate::geometry::{angle_of, wrap_angle, Vec2};

crate::named_enum! {
    ("situation", "situation", serde);
    /// The COLREGs situation of one encounter, seen from own ship (the formation's
    /// barycenter). Its [`code`](Situation::code) is written into the statistics rows
    /// (`situation`), so variants are only ever appended.
    #[derive(Default)]
    pub enum Situation {
        /// No encounter: not (yet) within the evaluation range.
        #[default]
        None,
        /// The other is (nearly) still: land, a buoy, a drifting boat.
        Static,
        /// Reciprocal courses, other ahead (Rule 14): both turn to starboard.
        HeadOn,
        /// Crossing with the other on own starboard side (Rules 15–16): own ship gives way.
        CrossingGiveWay,
        /// Crossing with the other on own port side (Rules 15, 17): own ship stands on.
        CrossingStandOn,
        /// Own ship overtakes the other (Rule 13): own ship keeps clear.
        Overtaking,
        /// The other overtakes own ship (Rules 13, 17): own ship stands on.
        BeingOvertaken,
    }
}

impl Situation {
    /// The situations of an actual encounter: [`ALL`](Self::ALL) but
    /// [`None`](Self::None), in code order.
    pub const ENCOUNTERS: [Situation; 6] = {
        let mut out = [Situation::Static; 6];
        let mut i = 0;
        while i < out.len() {
            out[i] = Situation::ALL[i + 1];
            i += 1;
        }
        out
    };

    /// True where COLREGs require own ship to manoeuvre to starboard (head-on, give-way).
    pub fn requires_starboard(self) -> bool {
        matches!(self, Situation::HeadOn | Situation::CrossingGiveWay)
    }

    /// True where own ship must keep out of the way (head-on, crossing give-way,
    /// overtaking), so a manoeuvre is judged.
    pub fn gives_way(self) -> bool {
        matches!(
            self,
            Situation::HeadOn | Situation::CrossingGiveWay | Situation::Overtaking
        )
    }

    /// True where own ship stands on (crossing stand-on, being overtaken: Rule 17).
    pub fn stands_on(self) -> bool {
        matches!(self, Situation::CrossingStandOn | Situation::BeingOvertaken)
    }
}

/// Classifies an encounter from own position/velocity (`p`, `v`) and the other's
/// (`p_o`, `v_o`) [m, m/s] by relative bearing and aspect.
pub fn classify(
    p: &Vec2,
    v: &Vec2,
    p_o: &Vec2,
    v_o: &Vec2,
    params: &ColregsEvalParams,
) -> Situation {
    if v_o.norm() < params.static_speed {
        return Situation::Static;
    }
    let own_course = angle_of(v);
    let other_course = angle_of(v_o);
    // Bearing of the other from own ship, relative to own course, and of own ship from the
    // other relative to its course (the aspect).
    let bearing = wrap_angle(angle_of(&(p_o - p)) - own_course);
    let aspect = wrap_angle(angle_of(&(p - p_o)) - other_course);
    let abaft = FRAC_PI_2 + params.abaft_beam;
    let reciprocal = wrap_angle(other_course - own_course - PI).abs() <= params.head_on_angle;
    if aspect.abs() > abaft && v.norm() > v_o.norm() {
        Situation::Overtaking
    } else if bearing.abs() > abaft && v_o.norm() > v.norm() {
        Situation::BeingOvertaken
    } else if reciprocal && bearing.abs() < FRAC_PI_2 {
        Situation::HeadOn
    } else if bearing >= 0.0 {
        Situation::CrossingGiveWay
    } else {
        Situation::CrossingStandOn
    }
}

/// The independent COLREGs classifier of the metrics (erratum E16), not the policy's: the
/// classification geometry, which [`EvaluatorParams::scaled`](crate::evaluation::EvaluatorParams::scaled)
/// leaves alone. Angles in radians (defaults quoted in degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ColregsEvalParams {
    /// Range at which an encounter's situation is frozen and its evaluation starts \[m\],
    /// counted like every evaluator range from own system circle (barycenter distance
    /// minus R_sys) to the obstacle centre; default 475 (500 m from the barycenter of the
    /// 40 m formation, R_sys = 25 m).
    pub range: f64,
    /// Head-on: reciprocal courses within this angle \[rad\] (6°).
    pub head_on_angle: f64,
    /// Overtaking sector: more than this abaft the beam \[rad\] (22.5°).
    pub abaft_beam: f64,
    /// Obstacles slower than this are static [m/s].
    pub static_speed: f64,
    /// Course change to port of the path course that counts as a port turn in the reward
    /// \[rad\] (5°).
    pub port_turn_tolerance: f64,
}

impl Default for ColregsEvalParams {
    fn default() -> Self {
        Self {
            range: 475.0,
            head_on_angle: 6f64.to_radians(),
            abaft_beam: 22.5f64.to_radians(),
            static_speed: 0.2,
            port_turn_tolerance: 5f64.to_radians(),
        }
    }
}

impl ColregsEvalParams {
    /// Validates every field; errors name `colregs.<field>`.
    pub fn validate(&self) -> Result<()> {
        check_positive("colregs.range", self.range, 1e5)?;
        check_positive("colregs.head_on_angle", self.head_on_angle, 1.0)?;
        check_positive("colregs.abaft_beam", self.abaft_beam, 1.5)?;
        check_range("colregs.static_speed", self.static_speed, 0.0, 10.0)?;
        check_range(
            "colregs.port_turn_tolerance",
            self.port_turn_tolerance,
            0.0,
            1.5,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::unit;

    fn cls(p_o: Vec2, course_o_deg: f64, speed_o: f64) -> Situation {
        classify(
            &Vec2::zeros(),
            &Vec2::new(5.0, 0.0),
            &p_o,
            &(unit(course_o_deg.to_radians()) * speed_o),
            &ColregsEvalParams::default(),
        )
    }

    #[test]
    fn each_situation_from_its_textbook_geometry() {
        assert_eq!(cls(Vec2::new(500.0, 0.0), 0.0, 0.0), Situation::Static);
        assert_eq!(cls(Vec2::new(500.0, 10.0), 180.0, 3.0), Situation::HeadOn);
        assert_eq!(
            cls(Vec2::new(500.0, 300.0), -90.0, 3.0),
            Situation::CrossingGiveWay
        );
        assert_eq!(
            cls(Vec2::new(500.0, -300.0), 90.0, 3.0),
            Situation::CrossingStandOn
        );
        assert_eq!(cls(Vec2::new(300.0, 0.0), 0.0, 3.0), Situation::Overtaking);
        assert_eq!(
            cls(Vec2::new(-300.0, 0.0), 0.0, 7.0),
            Situation::BeingOvertaken
        );
        // 10° off reciprocal is no longer head-on: a crossing from starboard.
        assert_eq!(
            cls(Vec2::new(500.0, 10.0), 190.0, 3.0),
            Situation::CrossingGiveWay
        );
    }

    #[test]
    fn codes_and_names_are_the_statistics_and_serde_ones() {
        // The codes of the `situation` statistic: never renumbered.
        let names = [
            "none",
            "static",
            "head_on",
            "crossing_give_way",
            "crossing_stand_on",
            "overtaking",
            "being_overtaken",
        ];
        assert_eq!(Situation::ALL.len(), names.len());
        for (code, (s, name)) in Situation::ALL.into_iter().zip(names).enumerate() {
            assert_eq!((s.code() as usize, s.name()), (code, name));
            assert_eq!(s.to_string(), name);
            assert_eq!(Situation::parse(name), Ok(s));
            // serde's names are strum's.
            assert_eq!(toml::Value::try_from(s).unwrap().as_str(), Some(name));
        }
        assert_eq!(Situation::ENCOUNTERS, Situation::ALL[1..]);
        let e = Situation::parse("ramming").unwrap_err().to_string();
        assert!(
            e.contains("\"ramming\"") && e.contains("\"none\", \"static\", \"head_on\""),
            "{e}"
        );
    }
}
