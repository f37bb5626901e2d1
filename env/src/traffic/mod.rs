//! Reactive traffic: target ships that keep (or break) the COLREGs by their own logic.
//!
//! A reactive target is a [`TargetShipState`] (Nomoto heading dynamics, speed response,
//! heading autopilot: [`crate::traffic::target_ship`]) steered by a [`ColregsController`]:
//! a small rule-based watch officer that looks at every other vessel as a circle
//! ([`VesselView`]: position, velocity, radius — the own-ship formation is one such
//! vessel of its system-circle size, every other target another), decides which rule
//! applies, and commands a course and a speed. [`ReactiveTarget`] puts the two together.
//!
//! The logic is deliberately independent of the rest of colavgym: it neither calls the
//! reference policy nor the referee ([`crate::evaluation`]), so that a policy is never
//! met by traffic that thinks like it, and the referee can grade the traffic's conduct
//! as it grades the own ship's.
//!
//! # What a reactive target does
//! 1. **Looks** (every `decision_interval`, 1 s): for each other vessel it predicts the
//!    closest point of approach with both velocities held ([`crate::geometry::cpa`]) and
//!    counts every range between the two circles (centre distance minus both radii).
//!    There is *risk of collision* (Rule 7) when the vessels close, the predicted passing
//!    range is below `safety_range`, and the vessel is within the target's horizon:
//!    `reaction_range` and `reaction_time`, each lengthened by the *turn delay* of its
//!    first alteration (below) — the range by the closing speed over it — since a ship
//!    that needs time to turn must look that much farther ahead (at 6.4 m/s closing a
//!    coaster, 38 s delay, acts some 220 m earlier than a small craft, 3.4 s).
//! 2. **Classifies** the encounter by its own relative bearing of the other and the
//!    other's aspect ([`classify()`](classify::classify)): overtaking (Rule 13, it comes
//!    up from more than 22.5° abaft the other's beam), being overtaken, head-on (Rule 14: each sees the other
//!    within `head_on_angle` of its bow), crossing give-way (Rule 15: the other on its
//!    starboard side) or stand-on; a (nearly) stopped vessel is one to keep clear of.
//! 3. **Gives way** (Rules 8, 13–16) where it must: a readily apparent alteration of
//!    `alteration` (40°) to starboard — to the side that opens the passing range when
//!    overtaking or keeping clear of a stopped vessel — enlarged in steps up to
//!    `max_alteration` while the planned passing range stays below `safety_range` (or,
//!    crossing, while the plan would cross ahead of the other: Rule 15), and, when no
//!    alteration is enough, a speed reduction to `reduced_speed_factor` of its speed. A
//!    plan is judged as the ship will sail it: on its present velocity for the turn delay
//!    T + |Δψ|/(2 K δ_max) (the Nomoto lag, then half the turn at the hard-over rate: to
//!    first order an arc is the old course for half its time and the new one after),
//!    then on the new course, the other vessel holding its velocity; the watch officer
//!    knows his ship's handling, as the manoeuvring information posted on every bridge
//!    gives it. An alteration once made is never reduced before the vessel is passed (no
//!    back-and-forth a stand-on vessel could misread).
//! 4. **Stands on** (Rule 17(a)(i)) otherwise: keeps course and speed — the ones it is
//!    on, also when it has not yet returned to its route after an earlier manoeuvre.
//! 5. **Acts in extremis** (Rule 17(b)) as the stand-on vessel when the range is below
//!    `critical_range` and the predicted passing range still is too (the give-way vessel
//!    has not acted, or not enough): `max_alteration` to starboard, never to port for a
//!    vessel on its port side (Rule 17(c)); for a vessel on its starboard side (an
//!    overtaker there) to the side that opens the passing range, starboard if both do.
//! 6. **Resumes** its original course and speed once the vessel it yielded to is passed:
//!    the range opens (the CPA is behind, time to CPA negative) and the original course
//!    and speed, planned as above, are predicted to pass clear of it — and that turn back
//!    is clear of every vessel in its horizon (else it holds the course and speed it is
//!    on until it is). A new give-way manoeuvre never starts below an alteration still
//!    held to the same side.
//!
//! It attends to one encounter at a time, the most urgent (in-extremis first, then
//! give-way, then stand-on; the smallest time to CPA first), and keeps it until that
//! vessel is passed.
//!
//! # Compliance
//! Each target carries a [`Compliance`]: `Compliant` (the above), `Late { range }`
//! (the same, but it looks only within `range`, however long its turn: it acts late, at
//! a short range, and under Rule 17(b) only within `range` too) or
//! `Rogue` (never acts: course and speed held whatever happens, the non-reactive
//! traffic of colavgym's other behaviours with ship dynamics). [`ComplianceMix`] draws a
//! compliance from probabilities, one uniform number per target.
//!
//! # Allocation and determinism
//! Everything here is `Copy` and fixed-size; the controller reads the other vessels from a
//! slice the caller owns and refers to the one it yields to by its index in that slice
//! (the caller passes them in the same order every step). No random number is drawn
//! after the compliance.
//!
//! Units: ranges and positions \[m\], times \[s\], angles \[rad\] (defaults quoted in degrees),
//! speeds [m/s].

pub mod classify;
pub mod controller;
pub mod obstacle;
pub mod obstacle_set;
pub mod target_ship;

pub use classify::classify;
pub use controller::{ColregsController, Mode};
pub use obstacle_set::ObstacleSet;

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::geometry::Vec2;
use crate::traffic::target_ship::{ShipKind, TargetShipParams, TargetShipState};

/// Another vessel as a reactive target sees it: a circle with a velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselView {
    /// Centre \[m\] (the formation barycenter for the own ship).
    pub position: Vec2,
    /// Velocity over ground [m/s].
    pub velocity: Vec2,
    /// Radius \[m\] (the system radius for the own-ship formation).
    pub radius: f64,
}

/// The COLREGs knobs of reactive traffic (module doc), scaled to the USV world of
/// colavgym: 3–5 m/s vessels, the own ship a 25 m system circle that starts avoiding at
/// 300 m and counts 150 m as a safe passing range. Every range is between the two
/// circles \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrafficParams {
    /// Range within which a target considers a vessel at all \[m\], lengthened by the
    /// range closed over its turn delay (module doc); default 500 (the own ship's
    /// evaluation range, 475 m from its system circle, plus a margin).
    pub reaction_range: f64,
    /// Time to CPA within which a target acts \[s\], plus its turn delay; default 120: a
    /// vessel closing at 4 m/s is acted on from 480 m, at 2 m/s (an overtaking) from
    /// 240 m.
    pub reaction_time: f64,
    /// Passing range a give-way target keeps and below which there is risk \[m\]; default
    /// 150 (the thesis d_critical, and the referee's safe passing range).
    pub safety_range: f64,
    /// Range below which a stand-on target acts under Rule 17(b) if the predicted passing
    /// range is below it too \[m\]; default 100 (own choice: two-thirds of the safety range,
    /// about 20 s before contact at 5 m/s closing). Below `safety_range`.
    pub critical_range: f64,
    /// First alteration of course when giving way \[rad\]; default 40° — readily apparent
    /// (Rule 8(b)): seamanship guides ask for 30° or more, and 40° is still apparent to a
    /// radar observer of a vessel seen from ahead.
    pub alteration: f64,
    /// Largest alteration, and the one of a Rule 17(b) action \[rad\]; default 90°.
    pub max_alteration: f64,
    /// Fraction of its speed a give-way target slows to when no alteration up to
    /// `max_alteration` clears [-]; default 0.5 (halving speed, readily apparent).
    pub reduced_speed_factor: f64,
    /// Head-on sector \[rad\]: each vessel sees the other within this angle of its bow;
    /// default 15° (Rule 14(c): in doubt, assume head-on; a 6° course tolerance alone
    /// would leave nearly reciprocal courses with an offset to two stand-on vessels).
    pub head_on_angle: f64,
    /// Vessels slower than this are stopped: kept clear of, never stood on for [m/s];
    /// default 0.2.
    pub static_speed: f64,
    /// Time between two decisions of a target \[s\]; default 1 (a watch officer, not a
    /// controller: the command is held between decisions).
    pub decision_interval: f64,
    /// The ship of a `small_craft` target ([`TargetShipParams::small_craft`]).
    pub small_craft: TargetShipParams,
    /// The ship of a `coaster` target ([`TargetShipParams::coaster`]).
    pub coaster: TargetShipParams,
}

impl Default for TrafficParams {
    fn default() -> Self {
        Self {
            reaction_range: 500.0,
            reaction_time: 120.0,
            safety_range: 150.0,
            critical_range: 100.0,
            alteration: 40f64.to_radians(),
            max_alteration: 90f64.to_radians(),
            reduced_speed_factor: 0.5,
            head_on_angle: 15f64.to_radians(),
            static_speed: 0.2,
            decision_interval: 1.0,
            small_craft: TargetShipParams::small_craft(),
            coaster: TargetShipParams::coaster(),
        }
    }
}

/// `lo < hi` for two parameters, the error naming both.
fn check_below(lo_field: String, lo: f64, hi_field: String, hi: f64) -> Result<()> {
    if lo < hi {
        Ok(())
    } else {
        Err(ConfigError::Inconsistent {
            reason: format!("{lo_field} = {lo} must be below {hi_field} = {hi}"),
            fields: format!("{lo_field}, {hi_field}"),
        })
    }
}

impl TrafficParams {
    /// Validates every field; errors name `traffic.<field>`.
    pub fn validate(&self) -> Result<()> {
        self.validate_at("traffic")
    }

    /// Validates the two ship presets at physics step `dt` \[s\] (non-positive fields,
    /// an Euler step too coarse for the Nomoto lag, the speed lag or the autopilot:
    /// [`TargetShipParams::validate_at`]); errors name `traffic.small_craft.<field>` or
    /// `traffic.coaster.<field>` and `dt`.
    pub fn validate_ships(&self, dt: f64) -> Result<()> {
        self.small_craft.validate_at("traffic.small_craft", dt)?;
        self.coaster.validate_at("traffic.coaster", dt)
    }

    /// The ship preset of `kind`.
    pub fn ship(&self, kind: ShipKind) -> &TargetShipParams {
        match kind {
            ShipKind::SmallCraft => &self.small_craft,
            ShipKind::Coaster => &self.coaster,
        }
    }

    /// Validates every field; errors name `<prefix>.<field>` (e.g. `obstacles[1].traffic`
    /// for a per-obstacle override).
    pub fn validate_at(&self, prefix: &str) -> Result<()> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_positive(&f("reaction_range"), self.reaction_range, 1e5)?;
        check_positive(&f("reaction_time"), self.reaction_time, 3600.0)?;
        check_positive(&f("safety_range"), self.safety_range, 1e5)?;
        check_positive(&f("critical_range"), self.critical_range, 1e5)?;
        check_below(
            f("critical_range"),
            self.critical_range,
            f("safety_range"),
            self.safety_range,
        )?;
        check_below(
            f("critical_range"),
            self.critical_range,
            f("reaction_range"),
            self.reaction_range,
        )?;
        check_range(
            &f("alteration"),
            self.alteration,
            5f64.to_radians(),
            std::f64::consts::FRAC_PI_2,
        )?;
        check_range(
            &f("max_alteration"),
            self.max_alteration,
            5f64.to_radians(),
            std::f64::consts::FRAC_PI_2,
        )?;
        if self.alteration > self.max_alteration {
            return Err(ConfigError::Inconsistent {
                fields: format!("{}, {}", f("alteration"), f("max_alteration")),
                reason: format!(
                    "{} = {} must be at most {} = {}",
                    f("alteration"),
                    self.alteration,
                    f("max_alteration"),
                    self.max_alteration
                ),
            });
        }
        check_positive(&f("reduced_speed_factor"), self.reduced_speed_factor, 1.0)?;
        check_positive(
            &f("head_on_angle"),
            self.head_on_angle,
            std::f64::consts::FRAC_PI_4,
        )?;
        check_range(&f("static_speed"), self.static_speed, 0.0, 10.0)?;
        check_positive(&f("decision_interval"), self.decision_interval, 600.0)
    }
}

/// How a reactive target keeps the rules.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Compliance {
    /// Keeps them (module doc).
    #[default]
    Compliant,
    /// Keeps them late: considers a vessel only within `range` \[m\] (between the
    /// circles), so it gives way — and acts under Rule 17(b) — only at a short range.
    Late {
        /// Range within which it looks \[m\].
        range: f64,
    },
    /// Never acts: holds its course and speed whatever happens.
    Rogue,
}

impl Compliance {
    /// Validates a `Late` range (finite, positive); the error names `field`.
    pub fn validate_at(&self, field: &str) -> Result<()> {
        match *self {
            Compliance::Late { range } => check_positive(&format!("{field}.range"), range, 1e5),
            Compliance::Compliant | Compliance::Rogue => Ok(()),
        }
    }

    /// Snake-case name, as in serde: its [`ComplianceKind`]'s.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

crate::named_enum! {
    ("compliance", "target compliance", serde);
    /// The compliance of a reactive target by name, as scenario files give it
    /// (`compliance = "late"`, the range then `late_range`) and the statistics count it.
    #[derive(Default)]
    pub enum ComplianceKind {
        /// [`Compliance::Compliant`].
        #[default]
        Compliant,
        /// [`Compliance::Late`].
        Late,
        /// [`Compliance::Rogue`].
        Rogue,
    }
}

impl ComplianceKind {
    /// The [`Compliance`] of this kind, a late one looking within `late_range` \[m\].
    pub fn with_range(self, late_range: f64) -> Compliance {
        match self {
            ComplianceKind::Compliant => Compliance::Compliant,
            ComplianceKind::Late => Compliance::Late { range: late_range },
            ComplianceKind::Rogue => Compliance::Rogue,
        }
    }
}

impl Compliance {
    /// Its [`ComplianceKind`].
    pub fn kind(&self) -> ComplianceKind {
        match self {
            Compliance::Compliant => ComplianceKind::Compliant,
            Compliance::Late { .. } => ComplianceKind::Late,
            Compliance::Rogue => ComplianceKind::Rogue,
        }
    }
}

/// Probabilities of the compliance of a reactive target: late with
/// `late_probability`, rogue with `rogue_probability`, compliant otherwise. (Whether an
/// obstacle is reactive at all is drawn before, with the sampler's own probability.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComplianceMix {
    /// P(late) [-], in [0, 1].
    pub late_probability: f64,
    /// P(rogue) [-], in [0, 1]; `late_probability + rogue_probability ≤ 1`.
    pub rogue_probability: f64,
    /// Range of a late target \[m\]; default 150 (the safety range: a late target starts
    /// to give way where a compliant one would want to have finished).
    pub late_range: f64,
}

impl Default for ComplianceMix {
    /// Every target compliant.
    fn default() -> Self {
        Self {
            late_probability: 0.0,
            rogue_probability: 0.0,
            late_range: 150.0,
        }
    }
}

impl ComplianceMix {
    /// Validates the probabilities (each in [0, 1], sum ≤ 1) and the late range; errors
    /// name `<prefix>.<field>`.
    pub fn validate_at(&self, prefix: &str) -> Result<()> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_range(&f("late_probability"), self.late_probability, 0.0, 1.0)?;
        check_range(&f("rogue_probability"), self.rogue_probability, 0.0, 1.0)?;
        let sum = self.late_probability + self.rogue_probability;
        if sum > 1.0 + 1e-12 {
            return Err(ConfigError::Inconsistent {
                fields: format!("{}, {}", f("late_probability"), f("rogue_probability")),
                reason: format!("late_probability + rogue_probability = {sum} must be at most 1"),
            });
        }
        check_positive(&f("late_range"), self.late_range, 1e5)
    }

    /// Draws one target's compliance with exactly one uniform number from `rng` (so the
    /// stream consumed does not depend on the outcome): rogue below `rogue_probability`,
    /// late below `rogue_probability + late_probability`, compliant above. Assumes
    /// validated probabilities.
    pub fn draw(&self, rng: &mut impl Rng) -> Compliance {
        let x: f64 = rng.random();
        if x < self.rogue_probability {
            Compliance::Rogue
        } else if x < self.rogue_probability + self.late_probability {
            Compliance::Late {
                range: self.late_range,
            }
        } else {
            Compliance::Compliant
        }
    }
}

/// Validates `late_probability`, `rogue_probability` and `late_range` (errors name
/// `traffic.<field>`) and draws a compliance from them ([`ComplianceMix::draw`]).
pub fn draw_compliance(
    late_probability: f64,
    rogue_probability: f64,
    late_range: f64,
    rng: &mut impl Rng,
) -> Result<Compliance> {
    let mix = ComplianceMix {
        late_probability,
        rogue_probability,
        late_range,
    };
    mix.validate_at("traffic")?;
    Ok(mix.draw(rng))
}

/// A reactive target: the ship and the watch officer that steers it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReactiveTarget {
    /// The ship (its dynamics and state).
    pub ship: TargetShipState,
    /// Its COLREGs logic.
    pub controller: ColregsController,
}

impl ReactiveTarget {
    /// A target at `position` \[m\] on its route course `course` \[rad\] at speed `speed`
    /// [m/s], of radius `radius` \[m\], keeping the rules as `compliance` says.
    pub fn new(
        position: Vec2,
        course: f64,
        speed: f64,
        radius: f64,
        compliance: Compliance,
    ) -> Self {
        Self {
            ship: TargetShipState::new(position, course, speed, radius),
            controller: ColregsController::new(course, speed, compliance),
        }
    }

    /// How other vessels (and other targets) see this one.
    #[inline]
    pub fn view(&self) -> VesselView {
        VesselView {
            position: self.ship.position(),
            velocity: self.ship.velocity(),
            radius: self.ship.radius,
        }
    }

    /// One physics step of `dt` \[s\]: the controller decides (when due) from the other
    /// vessels `others` (never this one), the ship follows the command. Allocation-free.
    #[inline]
    pub fn step(
        &mut self,
        ship_params: &TargetShipParams,
        params: &TrafficParams,
        others: &[VesselView],
        dt: f64,
    ) {
        let cmd = self
            .controller
            .update(&self.ship, ship_params, others, params, dt);
        self.ship.step(ship_params, &cmd, dt);
    }
}

/// The part of a reactive obstacle the episode keeps beside its
/// [`ObstacleState`](crate::traffic::obstacle::ObstacleState) (which holds the ship's
/// motion: [`ObstacleState::ship`](crate::traffic::obstacle::ObstacleState::ship)): its
/// ship's handling and its watch officer. `Copy`, fixed size.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TargetHelm {
    /// The ship's dynamics and autopilot (a preset of [`TrafficParams`], maybe with the
    /// obstacle's own Nomoto T and K).
    pub handling: TargetShipParams,
    /// Its COLREGs logic.
    pub controller: ColregsController,
    /// Whether it has altered course or speed for another vessel (given way or acted in
    /// extremis) at some decision of the episode.
    pub manoeuvred: bool,
}

impl TargetHelm {
    /// An unused slot (a small craft standing still, compliant).
    pub fn blank() -> Self {
        Self::new(
            TargetShipParams::small_craft(),
            0.0,
            0.0,
            Compliance::Compliant,
        )
    }

    /// The helm of an obstacle on route course `course` \[rad\] at speed `speed` [m/s]
    /// with ship `handling`, keeping the rules as `compliance` says.
    pub fn new(
        handling: TargetShipParams,
        course: f64,
        speed: f64,
        compliance: Compliance,
    ) -> Self {
        Self {
            handling,
            controller: ColregsController::new(course, speed, compliance),
            manoeuvred: false,
        }
    }

    /// One physics step of `dt` \[s\] of the target `ship` among the other vessels
    /// `others` (never this one, in the same order every step). Allocation-free.
    #[inline]
    pub fn step(
        &mut self,
        ship: &mut TargetShipState,
        params: &TrafficParams,
        others: &[VesselView],
        dt: f64,
    ) {
        let cmd = self
            .controller
            .update(ship, &self.handling, others, params, dt);
        self.manoeuvred |= matches!(self.controller.mode(), Mode::GiveWay | Mode::InExtremis);
        ship.step(&self.handling, &cmd, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn defaults_validate_and_errors_name_the_field() {
        TrafficParams::default().validate().unwrap();
        let p = TrafficParams::default();
        let e = TrafficParams {
            critical_range: 200.0,
            ..p
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("traffic.critical_range"), "{e}");
        let e = TrafficParams {
            alteration: 1.2,
            max_alteration: 1.0,
            ..p
        }
        .validate_at("obstacles[2].traffic")
        .unwrap_err();
        assert!(
            e.to_string().contains("obstacles[2].traffic.alteration"),
            "{e}"
        );
        let e = TrafficParams {
            reaction_time: f64::NAN,
            ..p
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("traffic.reaction_time"), "{e}");
        assert!(Compliance::Late { range: -1.0 }
            .validate_at("obstacles[0].compliance")
            .unwrap_err()
            .to_string()
            .contains("obstacles[0].compliance.range"));
    }

    #[test]
    fn compliance_probabilities_are_validated_by_name() {
        let mut rng = crate::episode_rng(1, 0, 0);
        for (late, rogue, field) in [
            (1.5, 0.0, "traffic.late_probability"),
            (0.0, -0.1, "traffic.rogue_probability"),
            (
                0.7,
                0.4,
                "traffic.late_probability, traffic.rogue_probability",
            ),
            (f64::NAN, 0.0, "traffic.late_probability"),
        ] {
            let e = draw_compliance(late, rogue, 100.0, &mut rng).unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        }
        let e = draw_compliance(0.2, 0.2, 0.0, &mut rng).unwrap_err();
        assert!(e.to_string().contains("traffic.late_range"), "{e}");
        assert_eq!(
            draw_compliance(0.0, 1.0, 100.0, &mut rng).unwrap(),
            Compliance::Rogue
        );
        assert_eq!(
            draw_compliance(1.0, 0.0, 100.0, &mut rng).unwrap(),
            Compliance::Late { range: 100.0 }
        );
        assert_eq!(
            draw_compliance(0.0, 0.0, 100.0, &mut rng).unwrap(),
            Compliance::Compliant
        );
    }

    #[test]
    fn compliance_frequencies_follow_the_probabilities_and_the_stream() {
        let mix = ComplianceMix {
            late_probability: 0.3,
            rogue_probability: 0.2,
            late_range: 120.0,
        };
        mix.validate_at("traffic").unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let n = 100_000;
        let (mut late, mut rogue) = (0, 0);
        for _ in 0..n {
            match mix.draw(&mut rng) {
                Compliance::Late { range } => {
                    assert_eq!(range, 120.0);
                    late += 1
                }
                Compliance::Rogue => rogue += 1,
                Compliance::Compliant => {}
            }
        }
        // 5 standard deviations of a binomial count.
        let tol = |p: f64| 5.0 * (n as f64 * p * (1.0 - p)).sqrt();
        assert!((late as f64 - 0.3 * n as f64).abs() < tol(0.3), "{late}");
        assert!((rogue as f64 - 0.2 * n as f64).abs() < tol(0.2), "{rogue}");
        // One number per draw whatever the outcome: the streams stay in step.
        let (mut a, mut b) = (
            rand_chacha::ChaCha8Rng::seed_from_u64(3),
            rand_chacha::ChaCha8Rng::seed_from_u64(3),
        );
        for _ in 0..100 {
            mix.draw(&mut a);
            let _: f64 = b.random();
        }
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }
}
