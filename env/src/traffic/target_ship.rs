//! The target-ship model of reactive traffic: a ship that turns and changes speed like a
//! ship, steered by a heading autopilot towards the course and speed its COLREGs logic
//! ([`crate::traffic`]) commands.
//!
//! # Dynamics
//! - Heading: Nomoto's first-order model (Nomoto, Taguchi, Honda, Hirano, "On the steering
//!   qualities of ships", *International Shipbuilding Progress* 4, 1957; Fossen, *Handbook
//!   of Marine Craft Hydrodynamics and Motion Control*, Wiley 2011, ch. 7)
//!   `T ṙ + r = K δ`, `ψ̇ = r`, with the rudder bounded, |δ| ≤ δ_max, so the turn rate is
//!   bounded by the steady hard-over rate r_max = K δ_max.
//! - Speed: a first-order response towards the commanded speed u_c with bounded
//!   acceleration, `u̇ = clamp((u_c − u)/T_u, −a_max, a_max)`, u ≥ 0.
//! - Autopilot: a PD law on the wrapped heading error, saturated at the rudder limit,
//!   `δ = sat(K_p·wrap(ψ_d − ψ) − K_d·r)`. Unsaturated, the closed loop is
//!   `T ψ̈ + (1 + K K_d) ψ̇ + K K_p ψ = K K_p ψ_d`: natural frequency ω_n = √(K K_p/T),
//!   relative damping ζ = (1 + K K_d)/(2 √(T K K_p)); [`TargetShipParams::with_pole_placement`]
//!   inverts these (Fossen's pole-placement design of the PID heading autopilot for the
//!   Nomoto model, without the integral term: no current or wind acts on the targets).
//! - Kinematics: the ship does not crab, so its course over ground is its heading:
//!   `ẋ = u cos ψ`, `ẏ = u sin ψ` (NED).
//!
//! # Discretisation and its stability
//! One step of length h = `dt` is forward Euler on every state, all derivatives taken at
//! the start of the step. Three conditions follow, and [`TargetShipParams::validate`]
//! checks them for the configured `dt`:
//! - Rate lag, rudder saturated (δ constant): `r⁺ = r + (h/T)(Kδ − r)` is stable for
//!   h < 2T and monotone — r⁺ a convex combination of r and Kδ, so |r| ≤ K δ_max holds at
//!   every step — for h ≤ T. The check asks for the latter.
//! - Speed lag: likewise stable for h < 2T_u and without overshooting the commanded speed
//!   for h ≤ T_u; the check asks for the latter.
//! - Closed heading loop, unsaturated: with a = K K_p/T = ω_n² and b = (1 + K K_d)/T =
//!   2ζω_n, Euler's map of the error and the rate is `[[1, h], [−h a, 1 − h b]]`, whose
//!   eigenvalues lie inside the unit circle exactly when (Jury) `h a < b` (det < 1) and
//!   `4 − 2 h b + h² a > 0` (−tr < 1 + det); the first is h < 2ζ/ω_n.
//!
//! Units: positions \[m\], angles \[rad\] (defaults quoted in degrees), time \[s\], speed [m/s].

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::geometry::{unit, wrap_angle, Vec2};

/// Hard-over rudder angle [rad] of both presets: 35°, the angle SOLAS requires the main
/// steering gear to reach on either side (Ch. II-1, Reg. 29) and the one IMO's
/// manoeuvrability standards test the turning circle with.
const HARD_OVER: f64 = 35.0 * std::f64::consts::PI / 180.0;

/// Parameters of one target ship: Nomoto heading dynamics, speed response, autopilot.
/// Module doc for the equations; the two presets [`small_craft`](Self::small_craft) and
/// [`coaster`](Self::coaster) argue their values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetShipParams {
    /// Nomoto time constant T \[s\].
    pub t: f64,
    /// Nomoto gain K [1/s]: steady turn rate per radian of rudder.
    pub k: f64,
    /// Rudder limit δ_max \[rad\]; the turn rate is bounded by K·δ_max.
    pub rudder_max: f64,
    /// Time constant T_u of the speed response \[s\].
    pub speed_time_constant: f64,
    /// Acceleration bound a_max [m/s²], both speeding up and slowing down.
    pub accel_max: f64,
    /// Autopilot proportional gain K_p [rad of rudder per rad of heading error].
    pub kp: f64,
    /// Autopilot derivative gain K_d [rad of rudder per rad/s of turn rate], i.e. \[s\].
    pub kd: f64,
}

impl Default for TargetShipParams {
    /// The small craft: the kind of vessel a USV meets most.
    fn default() -> Self {
        Self::small_craft()
    }
}

impl TargetShipParams {
    /// A small craft: a 10 m motor boat or workboat at 5 m/s (≈ 10 kn), the size of the
    /// USVs themselves.
    ///
    /// - Rudder limit 35° (hard over, SOLAS).
    /// - K from the turning circle: a steady turning diameter of 4 lengths (40 m, inside
    ///   the 5-length tactical diameter IMO's *Standards for Ship Manoeuvrability*,
    ///   MSC.137(76), allows) gives r_max = U/R = 5/20 = 0.25 rad/s (14°/s), so
    ///   K = r_max/δ_max = 0.41 s⁻¹. This is the equivalent linear gain at hard over:
    ///   the small-rudder gain of a real hull is larger, but a linear model with it would
    ///   turn at hard over far inside the hull's own length.
    /// - T from the initial-turning criterion of the same standard (10° of heading within
    ///   2.5 lengths of track after 10° of rudder): T = 2 s reaches 10° after about
    ///   4.2 s = 21 m = 2.1 lengths (1 − e^(−t/T) integrated), with margin.
    /// - Speed: T_u = 10 s and a_max = 0.5 m/s², a planing-capable boat reaching 5 m/s
    ///   from rest in about 10 s.
    /// - Autopilot: ω_n = 0.5 rad/s, ζ = 1 (critically damped: no overshoot while
    ///   unsaturated), [`with_pole_placement`](Self::with_pole_placement).
    pub fn small_craft() -> Self {
        Self {
            t: 2.0,
            k: 0.25 / HARD_OVER,
            rudder_max: HARD_OVER,
            speed_time_constant: 10.0,
            accel_max: 0.5,
            kp: 0.0,
            kd: 0.0,
        }
        .with_pole_placement(0.5, 1.0)
    }

    /// A coaster: an 80 m short-sea cargo ship at 5 m/s (≈ 10 kn).
    ///
    /// - Rudder limit 35° (hard over, SOLAS).
    /// - K from the turning circle: a steady turning diameter of 3 lengths (240 m, a
    ///   usual value for merchant hulls, inside IMO's 5-length tactical diameter) gives
    ///   r_max = 5/120 = 0.042 rad/s (2.4°/s), so K = 0.068 s⁻¹ (equivalent linear gain at
    ///   hard over, as for the small craft).
    /// - T from IMO's initial-turning criterion: T = 30 s reaches 10° of heading after
    ///   10° of rudder in about 36 s = 180 m = 2.2 lengths (limit 2.5). In Nomoto's
    ///   non-dimensional form T' = T U/L = 1.9, K' = K L/U = 1.1: a more responsive hull
    ///   than the Mariner-class cargo ship of Fossen's handbook (L = 161 m, U = 7.7 m/s,
    ///   first-order T = T₁ + T₂ − T₃ = 118 + 7.8 − 18.5 = 107 s, i.e. T' = 5.1), whose T'
    ///   scaled to 80 m at 5 m/s (82 s) would fail the initial-turning criterion with the
    ///   hard-over K above.
    /// - Speed: T_u = 60 s and a_max = 0.02 m/s², from stopping ability: IMO allows a
    ///   full-astern track reach of 15 lengths; a coaster stopping from 5 m/s in about
    ///   8 lengths (640 m) decelerates at 25/(2·640) ≈ 0.02 m/s² on average.
    /// - Autopilot: ω_n = 0.1 rad/s, ζ = 1.
    pub fn coaster() -> Self {
        Self {
            t: 30.0,
            k: (5.0 / 120.0) / HARD_OVER,
            rudder_max: HARD_OVER,
            speed_time_constant: 60.0,
            accel_max: 0.02,
            kp: 0.0,
            kd: 0.0,
        }
        .with_pole_placement(0.1, 1.0)
    }

    /// These parameters with the autopilot gains that place the unsaturated closed loop at
    /// natural frequency `omega_n` [rad/s] and relative damping `zeta` [-] (module doc):
    /// K_p = T ω_n²/K, K_d = (2ζω_n T − 1)/K, the latter clamped at 0 (a slow loop on a
    /// quick hull needs no derivative action; its damping is then 1/(2√(T K K_p)) > ζ).
    pub fn with_pole_placement(mut self, omega_n: f64, zeta: f64) -> Self {
        self.kp = self.t * omega_n * omega_n / self.k;
        self.kd = ((2.0 * zeta * omega_n * self.t - 1.0) / self.k).max(0.0);
        self
    }

    /// Steady hard-over turn rate r_max = K δ_max [rad/s]: the bound of |r|.
    pub fn max_turn_rate(&self) -> f64 {
        self.k * self.rudder_max
    }

    /// Validates every field and the stability of the step at physics step `dt` \[s\]
    /// (module doc, **Discretisation**); errors name `target_ship.<field>`.
    pub fn validate(&self, dt: f64) -> Result<()> {
        self.validate_at("target_ship", dt)
    }

    /// [`validate`](Self::validate) with errors naming `<prefix>.<field>` (e.g.
    /// `obstacles[2].ship.t` for a per-obstacle override).
    pub fn validate_at(&self, prefix: &str, dt: f64) -> Result<()> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_positive("dt", dt, 10.0)?;
        check_positive(&f("t"), self.t, 1e4)?;
        check_positive(&f("k"), self.k, 100.0)?;
        check_positive(
            &f("rudder_max"),
            self.rudder_max,
            std::f64::consts::FRAC_PI_2,
        )?;
        check_positive(&f("speed_time_constant"), self.speed_time_constant, 1e4)?;
        check_positive(&f("accel_max"), self.accel_max, 20.0)?;
        check_positive(&f("kp"), self.kp, 1e4)?;
        check_range(&f("kd"), self.kd, 0.0, 1e4)?;
        let too_coarse = |field: &str, value: f64, reason: String| ConfigError::Inconsistent {
            fields: format!("{}, dt", f(field)),
            reason: format!("{} = {value} with dt = {dt}: {reason}", f(field)),
        };
        if dt > self.t {
            return Err(too_coarse(
                "t",
                self.t,
                "the Euler step of the turn-rate lag needs dt ≤ T (stable below 2T, \
                 monotone and within K·rudder_max up to T)"
                    .into(),
            ));
        }
        if dt > self.speed_time_constant {
            return Err(too_coarse(
                "speed_time_constant",
                self.speed_time_constant,
                "the Euler step of the speed lag needs dt ≤ T_u (no overshoot of the \
                 commanded speed)"
                    .into(),
            ));
        }
        let a = self.k * self.kp / self.t;
        let b = (1.0 + self.k * self.kd) / self.t;
        if dt * a >= b || 4.0 - 2.0 * dt * b + dt * dt * a <= 0.0 {
            return Err(ConfigError::Inconsistent {
                fields: format!("{}, {}, {}, {}, dt", f("kp"), f("kd"), f("k"), f("t")),
                reason: format!(
                    "the heading autopilot is unstable at dt = {dt}: the Euler step needs \
                     dt·K·kp/T < (1 + K·kd)/T and 4 − 2·dt·(1 + K·kd)/T + dt²·K·kp/T > 0 \
                     (here K·kp/T = {a}, (1 + K·kd)/T = {b})"
                ),
            });
        }
        Ok(())
    }
}

crate::named_enum! {
    ("ship", "target ship kind", serde);
    /// The kind of a reactive target ship: which preset of `traffic` (the config) it sails
    /// with. Names: snake_case, as in scenario files (`ship = "coaster"`).
    #[derive(Default)]
    pub enum ShipKind {
        /// [`TargetShipParams::small_craft`]: a 10 m motor boat, the kind a USV meets most.
        #[default]
        SmallCraft,
        /// [`TargetShipParams::coaster`]: an 80 m short-sea cargo ship.
        Coaster,
    }
}

impl TargetShipParams {
    /// These parameters with the Nomoto time constant `t` \[s\] and gain `k` [1/s]
    /// replaced and the autopilot re-placed at the loop's present natural frequency ω_n
    /// and relative damping ζ (module doc: ω_n = √(K K_p/T), ζ = (1 + K K_d)/(2√(T K K_p))),
    /// so that an override of the hull keeps the preset's steering quality. Assumes
    /// positive `t`, `k` and gains.
    pub fn with_nomoto(self, t: f64, k: f64) -> Self {
        let omega_n = (self.k * self.kp / self.t).sqrt();
        let zeta = (1.0 + self.k * self.kd) / (2.0 * (self.t * self.k * self.kp).sqrt());
        Self { t, k, ..self }.with_pole_placement(omega_n, zeta)
    }
}

/// What the COLREGs logic asks of the autopilot: a heading and a speed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TargetCommand {
    /// Commanded heading ψ_d \[rad\] (= course: targets do not crab).
    pub course: f64,
    /// Commanded speed u_c [m/s], ≥ 0.
    pub speed: f64,
}

/// State of one target ship. `Copy`, fixed size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetShipState {
    /// Position, north \[m\].
    pub x: f64,
    /// Position, east \[m\].
    pub y: f64,
    /// Heading ψ \[rad\] in (−π, π].
    pub psi: f64,
    /// Turn rate r [rad/s].
    pub r: f64,
    /// Forward speed u [m/s].
    pub u: f64,
    /// Rudder angle δ \[rad\] applied in the last step (for inspection).
    pub delta: f64,
    /// Radius of the circle other vessels keep clear of \[m\].
    pub radius: f64,
    /// Unit vector of ψ, kept with it so that a ship on a steady course costs no
    /// trigonometry.
    heading_unit: Vec2,
}

impl TargetShipState {
    /// A ship at `position` \[m\] on heading `course` \[rad\], at speed `speed` [m/s] (≥ 0),
    /// not turning, of radius `radius` \[m\].
    pub fn new(position: Vec2, course: f64, speed: f64, radius: f64) -> Self {
        let psi = wrap_angle(course);
        Self {
            x: position.x,
            y: position.y,
            psi,
            r: 0.0,
            u: speed.max(0.0),
            delta: 0.0,
            radius,
            heading_unit: unit(psi),
        }
    }

    /// A ship from its parts: `position` \[m\], heading `psi` \[rad\] with its unit vector
    /// `heading_unit` (the caller keeps the two consistent, as
    /// [`ObstacleState`](crate::traffic::obstacle::ObstacleState) does), turn rate `r`
    /// [rad/s], speed `u` [m/s], radius `radius` \[m\]. No trigonometry.
    #[inline]
    pub fn from_parts(
        position: Vec2,
        psi: f64,
        heading_unit: Vec2,
        r: f64,
        u: f64,
        radius: f64,
    ) -> Self {
        Self {
            x: position.x,
            y: position.y,
            psi,
            r,
            u,
            delta: 0.0,
            radius,
            heading_unit,
        }
    }

    /// Position \[m\].
    #[inline]
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Unit vector of the heading.
    #[inline]
    pub fn heading_unit(&self) -> Vec2 {
        self.heading_unit
    }

    /// Velocity over ground [m/s] in NED.
    #[inline]
    pub fn velocity(&self) -> Vec2 {
        self.heading_unit * self.u
    }

    /// One forward-Euler step of length `dt` \[s\] towards `cmd` (module doc): the autopilot
    /// sets the rudder from the state at the start of the step, then position, heading,
    /// turn rate and speed advance on their derivatives there. Allocation-free and
    /// deterministic; `params` are assumed validated at this `dt`.
    #[inline]
    pub fn step(&mut self, params: &TargetShipParams, cmd: &TargetCommand, dt: f64) {
        if self.r == 0.0 && cmd.course == self.psi && cmd.speed == self.u && self.u >= 0.0 {
            // Settled on the command (no heading error, no turn, no speed error): every
            // derivative below is exactly 0, so the step is the straight-line move alone,
            // bit for bit what the full step gives.
            self.x += dt * self.u * self.heading_unit.x;
            self.y += dt * self.u * self.heading_unit.y;
            self.delta = 0.0;
            return;
        }
        let error = wrap_angle(cmd.course - self.psi);
        let delta =
            (params.kp * error - params.kd * self.r).clamp(-params.rudder_max, params.rudder_max);
        let r_dot = (params.k * delta - self.r) / params.t;
        let u_dot = ((cmd.speed.max(0.0) - self.u) / params.speed_time_constant)
            .clamp(-params.accel_max, params.accel_max);
        self.x += dt * self.u * self.heading_unit.x;
        self.y += dt * self.u * self.heading_unit.y;
        if self.r != 0.0 {
            self.psi = wrap_angle(self.psi + dt * self.r);
            self.heading_unit = unit(self.psi);
        }
        self.r += dt * r_dot;
        self.u = (self.u + dt * u_dot).max(0.0);
        self.delta = delta;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.1;

    #[test]
    fn presets_validate_and_have_their_argued_turn_rates() {
        for p in [TargetShipParams::small_craft(), TargetShipParams::coaster()] {
            p.validate(DT).unwrap();
            // Critically damped by construction.
            let zeta = (1.0 + p.k * p.kd) / (2.0 * (p.t * p.k * p.kp).sqrt());
            assert!((zeta - 1.0).abs() < 1e-12);
        }
        assert!((TargetShipParams::small_craft().max_turn_rate() - 0.25).abs() < 1e-12);
        assert!((TargetShipParams::coaster().max_turn_rate() - 5.0 / 120.0).abs() < 1e-12);
    }

    /// IMO's initial-turning criterion the presets' T is chosen by: 10° of rudder held,
    /// 10° of heading within 2.5 lengths of track.
    #[test]
    fn presets_meet_the_initial_turning_criterion() {
        for (p, length) in [
            (TargetShipParams::small_craft(), 10.0),
            (TargetShipParams::coaster(), 80.0),
        ] {
            // Rudder fixed at 10°: a fixed-rudder "autopilot" (kp as a plain gain on a
            // huge error, kd = 0, limit 10°).
            let fixed = TargetShipParams {
                kp: 1e3,
                kd: 0.0,
                rudder_max: 10f64.to_radians(),
                ..p
            };
            let mut s = TargetShipState::new(Vec2::zeros(), 0.0, 5.0, 5.0);
            let cmd = TargetCommand {
                course: 3.0,
                speed: 5.0,
            };
            let mut track = 0.0;
            while s.psi < 10f64.to_radians() {
                s.step(&fixed, &cmd, DT);
                track += s.u * DT;
            }
            assert!(track < 2.5 * length, "{track} m for L = {length} m");
        }
    }

    #[test]
    fn turns_within_the_rate_bound_and_settles_on_the_commanded_course() {
        for p in [TargetShipParams::small_craft(), TargetShipParams::coaster()] {
            let mut s = TargetShipState::new(Vec2::zeros(), 0.0, 5.0, 5.0);
            let cmd = TargetCommand {
                course: 60f64.to_radians(),
                speed: 2.5,
            };
            let mut overshoot: f64 = 0.0;
            let mut prev_u = s.u;
            for _ in 0..(600.0 / DT) as usize {
                s.step(&p, &cmd, DT);
                assert!(s.r.abs() <= p.max_turn_rate() * (1.0 + 1e-12));
                assert!(s.delta.abs() <= p.rudder_max);
                assert!((s.u - prev_u).abs() <= p.accel_max * DT + 1e-12);
                assert!(
                    s.u >= cmd.speed - 1e-12,
                    "no undershoot of the speed command"
                );
                prev_u = s.u;
                overshoot = overshoot.max(wrap_angle(s.psi - cmd.course));
            }
            assert!(wrap_angle(s.psi - cmd.course).abs() < 1e-3);
            assert!((s.u - cmd.speed).abs() < 1e-3);
            // Saturated turn, critically damped loop: a small overshoot at most.
            assert!(overshoot < 3f64.to_radians(), "overshoot {overshoot}");
        }
    }

    #[test]
    fn a_steady_ship_keeps_course_and_speed_exactly() {
        let p = TargetShipParams::coaster();
        let mut s = TargetShipState::new(Vec2::zeros(), 0.3, 4.0, 40.0);
        let cmd = TargetCommand {
            course: 0.3,
            speed: 4.0,
        };
        for _ in 0..1000 {
            s.step(&p, &cmd, DT);
        }
        assert_eq!(s.psi, wrap_angle(0.3));
        assert_eq!(s.u, 4.0);
        assert!((s.position() - unit(0.3) * 400.0).norm() < 1e-9);
    }

    #[test]
    fn validate_names_the_field_and_rejects_unstable_steps() {
        let p = TargetShipParams::small_craft();
        let e = TargetShipParams { t: 0.0, ..p }.validate(DT).unwrap_err();
        assert!(e.to_string().contains("target_ship.t"), "{e}");
        let e = TargetShipParams { k: -1.0, ..p }.validate(DT).unwrap_err();
        assert!(e.to_string().contains("target_ship.k"), "{e}");
        let e = TargetShipParams { kd: f64::NAN, ..p }
            .validate_at("obstacles[3].ship", DT)
            .unwrap_err();
        assert!(e.to_string().contains("obstacles[3].ship.kd"), "{e}");
        // T below the step.
        let e = p.validate(2.5).unwrap_err();
        assert!(e.to_string().contains("target_ship.t, dt"), "{e}");
        let e = TargetShipParams {
            speed_time_constant: 0.05,
            ..p
        }
        .validate(DT)
        .unwrap_err();
        assert!(e.to_string().contains("speed_time_constant"), "{e}");
        // A stiff autopilot the Euler step cannot follow: h·ω_n² ≥ 2ζω_n.
        let stiff = p.with_pole_placement(30.0, 1.0);
        let e = stiff.validate(DT).unwrap_err();
        assert!(e.to_string().contains("autopilot is unstable"), "{e}");
        // ... and the same at a finer step is fine.
        stiff.validate(0.01).unwrap();
    }

    #[test]
    fn the_stability_check_matches_the_simulated_loop() {
        // Just inside and just outside h < 2ζ/ω_n, unsaturated (a huge rudder limit).
        let base = TargetShipParams {
            rudder_max: 1.5,
            ..TargetShipParams::small_craft()
        };
        for (omega, stable) in [(15.0, true), (25.0, false)] {
            let p = base.with_pole_placement(omega, 1.0);
            // ζ = 1 places both conditions at h < 2/ω_n (0.133 and 0.08 s).
            assert_eq!(p.validate(DT).is_ok(), stable, "ω_n = {omega}");
            let mut s = TargetShipState::new(Vec2::zeros(), 0.0, 0.0, 1.0);
            // A step small enough that K_p·e stays below the rudder limit.
            let cmd = TargetCommand {
                course: 1e-4,
                speed: 0.0,
            };
            for _ in 0..2000 {
                s.step(&p, &cmd, DT);
            }
            let err = wrap_angle(s.psi - cmd.course).abs();
            assert_eq!(err < 1e-9, stable, "ω_n = {omega}: error {err}");
        }
    }
}
