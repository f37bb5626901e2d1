//! The COLREGs situation as an independent observer judges it (SPEC 7.4, erratum E16): by
//! relative bearing and aspect, not by the course difference the CAA baseline uses, so the
//! metrics do not grade a policy with its own classifier.
//!
//! Rules 13–15 as usually operationalised (e.g. Woerner et al.; Minne, in NTNU's
//! colav-simulator): own ship is *overtaking* when it comes up from more than 22.5° abaft
//! the other vessel's beam (Rule 13), *being overtaken* when the other comes up from more
//! than 22.5° abaft own beam; *head-on* when the courses are reciprocal within ±6° and the
//! other is ahead (Rule 14); otherwise *crossing* (Rule 15), give-way when the other is on
//! own starboard side, stand-on when it is on the port side.

use std::f64::consts::{FRAC_PI_2, PI};

use serde::{Deserialize, Serialize};

use crate::config::ColregsEvalParams;
use crate::geometry::{angle_of, wrap_angle, Vec2};

/// The situation of one encounter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Situation {
    /// Not (yet) within the evaluation range.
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

impl Situation {
    /// All situations in code order (`code()` is the index).
    pub const ALL: [Situation; 7] = [
        Situation::None,
        Situation::Static,
        Situation::HeadOn,
        Situation::CrossingGiveWay,
        Situation::CrossingStandOn,
        Situation::Overtaking,
        Situation::BeingOvertaken,
    ];

    /// A small integer for fixed-layout buffers: the index in [`Situation::ALL`].
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Snake-case name, as in serde.
    pub fn name(self) -> &'static str {
        match self {
            Situation::None => "none",
            Situation::Static => "static",
            Situation::HeadOn => "head_on",
            Situation::CrossingGiveWay => "crossing_give_way",
            Situation::CrossingStandOn => "crossing_stand_on",
            Situation::Overtaking => "overtaking",
            Situation::BeingOvertaken => "being_overtaken",
        }
    }

    /// True where COLREGs require own ship to manoeuvre to starboard (head-on, give-way).
    pub fn requires_starboard(self) -> bool {
        matches!(self, Situation::HeadOn | Situation::CrossingGiveWay)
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
}
