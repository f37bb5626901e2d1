//! The two water jets of one vessel, thesis (3.11)–(3.19) and their inversion (4.16)–(4.17)
//! (design spec §2.2). Both jets always get the same demand and the reverse buckets stay fully
//! raised, so the pair acts as one thruster with a steerable nozzle.
//!
//! # Nozzle sign convention (erratum E4)
//! A positive nozzle angle δ gives a positive (starboard) sway force τ_v = 2T sin δ at the
//! jets. The jets sit aft of the pivot (l_x = −3.82 m), so τ_r = l_x τ_v is then *negative*
//! (bow to port). A positive yaw-moment demand is therefore met with δ < 0; the
//! allocation [`WaterjetParams::allocate`] does this, and a test checks that a positive τ_r
//! demand gives a positive yaw rate.
//!
//! # Calibration of the withheld coefficients (this project's assumption)
//! FFI did not release a₀..a₂, b₀..b₂ of (3.13)–(3.14). We choose
//! - speed factor a(u) = a₀ + a₁u + a₂u² with u in knots: a₀ = 1, a₁ = −0.01 /kn, a₂ = 0 —
//!   thrust falls by 1 % per knot of water speed (a momentum-theory jet loses thrust as the
//!   inflow speed rises; 10 % at 10 kn is a moderate loss for a small jet);
//! - RPM factor α(ω) = b₀ + b₁ω + b₂ω² \[N\]: b₀ = 0, b₁ = 200·b₂, b₂ = 0.003161641345465531 —
//!   thrust grows about with ω² (plus a small linear term so that the inverse (4.17) is
//!   exercised as a real quadratic), and b₂ is fixed by the one operating point FFI gave:
//!   at 1096 RPM and 10 kn the thrust of each jet equals half the Appendix A drag at 10 kn,
//!   T = ½(50·5.1444 + 143·5.1444²) = 2020.88 N, so 10 kn is the steady state at 1096 RPM.
//!
//! Resulting straight-line steady states: 2.09 m/s at 400 RPM, 5.144 m/s (10 kn) at
//! 1096 RPM, 8.81 m/s at 2000 RPM — inside the surge band [0.5, 9] m/s of Assumption 3.3.

use super::vessel::Tau;
use crate::error::{check_ordered, check_positive, check_range, Result};
use crate::math;

/// Metres per second in one knot.
pub const KNOT: f64 = 1852.0 / 3600.0;

/// Water-jet parameters. All rates are per second; the discrete rate limit of one step is
/// `rate·dt` (3.12), (3.16) with erratum E3.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaterjetParams {
    /// Minimum shaft speed ω_min \[RPM\] (3.11).
    pub rpm_min: f64,
    /// Maximum shaft speed ω_max \[RPM\] (3.11).
    pub rpm_max: f64,
    /// Maximum shaft acceleration [RPM/s] (3.12); the thesis gives none, 300 RPM/s spins
    /// the full range in 5.3 s.
    pub rpm_rate_max: f64,
    /// Nozzle limit δ_max = −δ_min \[rad\] (3.15); 27°.
    pub nozzle_max: f64,
    /// Maximum nozzle rate [rad/s] (3.16); the thesis gives none, 20°/s crosses the full
    /// ±27° range in 2.7 s, typical of hydraulic jet steering.
    pub nozzle_rate_max: f64,
    /// Speed coefficients a₀ [-], a₁ [1/kn], a₂ [1/kn²] of (3.13).
    pub a: [f64; 3],
    /// RPM coefficients b₀ \[N\], b₁ [N/RPM], b₂ [N/RPM²] of (3.14).
    pub b: [f64; 3],
    /// Longitudinal lever arm l_x of both jets \[m\] (Appendix A), negative: aft of the pivot.
    pub l_x: f64,
    /// Lateral lever arm |l_y| of each jet \[m\] (Appendix A); cancels out of (3.18).
    pub l_y: f64,
}

impl Default for WaterjetParams {
    fn default() -> Self {
        let b2 = 0.003_161_641_345_465_531;
        Self {
            rpm_min: 400.0,
            rpm_max: 2000.0,
            rpm_rate_max: 300.0,
            nozzle_max: 27f64.to_radians(),
            nozzle_rate_max: 20f64.to_radians(),
            a: [1.0, -0.01, 0.0],
            b: [0.0, 200.0 * b2, b2],
            l_x: -3.82,
            l_y: 0.475,
        }
    }
}

/// The actuator state of the jet pair: what the engines and nozzles are doing now.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaterjetState {
    /// Shaft speed ω \[RPM\], in [rpm_min, rpm_max].
    pub rpm: f64,
    /// Nozzle angle δ \[rad\], in [−nozzle_max, nozzle_max].
    pub nozzle: f64,
}

/// A demand to the jet pair, before range and rate limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JetDemand {
    /// Demanded shaft speed ω_rpm,d \[RPM\].
    pub rpm: f64,
    /// Demanded nozzle angle \[rad\].
    pub nozzle: f64,
}

/// The result of the allocation (4.16)–(4.17).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    /// The demand to send to the jets.
    pub demand: JetDemand,
    /// True when the demanded force could not be met within the RPM and nozzle ranges.
    pub saturated: bool,
}

impl WaterjetParams {
    /// Validates ranges, rates and the calibration (thrust must be positive over the whole
    /// RPM range at speeds up to 20 kn, so that (4.17) is well posed).
    pub fn validate(&self) -> Result<()> {
        check_range("waterjet.rpm_min", self.rpm_min, 0.0, 1e5)?;
        check_range("waterjet.rpm_max", self.rpm_max, 0.0, 1e5)?;
        check_ordered(
            "waterjet.rpm_min",
            self.rpm_min,
            "waterjet.rpm_max",
            self.rpm_max,
        )?;
        check_positive("waterjet.rpm_rate_max", self.rpm_rate_max, 1e6)?;
        check_positive(
            "waterjet.nozzle_max",
            self.nozzle_max,
            std::f64::consts::FRAC_PI_2,
        )?;
        check_positive("waterjet.nozzle_rate_max", self.nozzle_rate_max, 100.0)?;
        for (i, &a) in self.a.iter().enumerate() {
            check_range(&format!("waterjet.a[{i}]"), a, -1e6, 1e6)?;
        }
        for (i, &b) in self.b.iter().enumerate() {
            check_range(&format!("waterjet.b[{i}]"), b, -1e6, 1e6)?;
        }
        check_positive("waterjet.b[2]", self.b[2], 1e6)?;
        check_range("waterjet.l_x", self.l_x, -100.0, -1e-3)?;
        check_range("waterjet.l_y", self.l_y, 0.0, 100.0)?;
        for kn in [0.0, 10.0, 20.0] {
            let t = self.thrust(self.rpm_min, kn * KNOT);
            if t.is_nan() || t <= 0.0 {
                return Err(crate::error::ConfigError::Inconsistent {
                    fields: "waterjet.a, waterjet.b".into(),
                    reason: format!(
                        "thrust at rpm_min and {kn} kn is {t} N; it must be positive over \
                         [rpm_min, rpm_max] × [0, 20] kn"
                    ),
                });
            }
        }
        Ok(())
    }

    /// Speed factor a₀ + a₁u + a₂u² of (3.13), `u` the water-relative surge speed [m/s].
    #[inline]
    fn speed_factor(&self, u: f64) -> f64 {
        let kn = u / KNOT;
        self.a[0] + self.a[1] * kn + self.a[2] * kn * kn
    }

    /// α_rpm(ω) of (3.14) \[N\].
    #[inline]
    pub fn alpha_rpm(&self, rpm: f64) -> f64 {
        self.b[0] + self.b[1] * rpm + self.b[2] * rpm * rpm
    }

    /// Thrust of one jet T \[N\] at shaft speed `rpm` and surge speed `u` [m/s], (3.13).
    #[inline]
    pub fn thrust(&self, rpm: f64, u: f64) -> f64 {
        0.5 * self.alpha_rpm(rpm) * self.speed_factor(u)
    }

    /// Shaft speed \[RPM\] that gives thrust `thrust` \[N\] per jet at surge speed `u` [m/s]:
    /// (4.17), the exact inverse of (3.13)–(3.14) on the increasing branch of α_rpm. Not
    /// range-limited; a thrust below what the quadratic can reach maps to its vertex.
    #[inline]
    pub fn rpm_for_thrust(&self, thrust: f64, u: f64) -> f64 {
        // (3.13) has the factor ½ that the printed (4.17) drops: α = 2T / a(u).
        let alpha = 2.0 * thrust / self.speed_factor(u).max(1e-6);
        let [b0, b1, b2] = self.b;
        let disc = (b1 * b1 - 4.0 * b2 * (b0 - alpha)).max(0.0);
        (-b1 + disc.sqrt()) / (2.0 * b2)
    }

    /// Demanded RPM from a throttle in [0, 1], (3.11).
    #[inline]
    pub fn rpm_from_throttle(&self, throttle: f64) -> f64 {
        self.rpm_min + throttle.clamp(0.0, 1.0) * (self.rpm_max - self.rpm_min)
    }

    /// Throttle in [0, 1] of a demanded RPM, the inverse of (3.11).
    #[inline]
    pub fn throttle_from_rpm(&self, rpm: f64) -> f64 {
        ((rpm - self.rpm_min) / (self.rpm_max - self.rpm_min)).clamp(0.0, 1.0)
    }

    /// Nozzle angle \[rad\] from a steering demand in [−1, 1]; (3.15) with u_nozzle ∈ [0, 1]
    /// written as `(demand + 1)/2`.
    #[inline]
    pub fn nozzle_from_steering(&self, steering: f64) -> f64 {
        steering.clamp(-1.0, 1.0) * self.nozzle_max
    }

    /// One physics step of the actuators: range limits of (3.11)/(3.15), then the rate
    /// limits (3.12)/(3.16) as corrected by erratum E3 — the step is ±rate·dt towards the demand,
    /// and the demand itself once it is within reach. A non-finite demand holds the state.
    #[inline]
    pub fn actuate(&self, s: &mut WaterjetState, demand: &JetDemand, dt: f64) {
        let rpm_d = demand.rpm.clamp(self.rpm_min, self.rpm_max);
        let noz_d = demand.nozzle.clamp(-self.nozzle_max, self.nozzle_max);
        let drpm = self.rpm_rate_max * dt;
        let dnoz = self.nozzle_rate_max * dt;
        if rpm_d.is_finite() {
            s.rpm = (s.rpm + (rpm_d - s.rpm).clamp(-drpm, drpm)).clamp(self.rpm_min, self.rpm_max);
        }
        if noz_d.is_finite() {
            s.nozzle = (s.nozzle + (noz_d - s.nozzle).clamp(-dnoz, dnoz))
                .clamp(-self.nozzle_max, self.nozzle_max);
        }
    }

    /// Generalised force of the jet pair at surge speed `u` [m/s], (3.17)–(3.18):
    /// τ = [2T cos δ, 2T sin δ, l_x·2T sin δ].
    #[inline]
    pub fn force(&self, s: &WaterjetState, u: f64) -> Tau {
        let t2 = 2.0 * self.thrust(s.rpm, u);
        let (sin, cos) = math::sin_cos(s.nozzle);
        let tau_v = t2 * sin;
        Tau {
            u: t2 * cos,
            v: tau_v,
            r: self.l_x * tau_v,
        }
    }

    /// Thrust and nozzle demand for a surge force `tau_u` \[N\] and yaw moment `tau_r` [N m]
    /// at surge speed `u` [m/s]: (4.16) with the sign of erratum E4, then (4.17).
    ///
    /// Unsaturated, this is (4.16) exactly: T = ½‖[τ_u, τ_r/l_x]‖ and δ the angle of that
    /// force. When δ would leave ±δ_max (a large moment, or a braking demand τ_u < 0), δ is
    /// held at the limit and T is the least-squares thrust along it, T = ½ max(0, τ·e(δ)),
    /// which meets the yaw moment as far as the limits allow and never drives the boat
    /// backwards; the RPM is clamped to its range. Finite in, finite out.
    #[inline]
    pub fn allocate(&self, tau_u: f64, tau_r: f64, u: f64) -> Allocation {
        let tau_v = tau_r / self.l_x;
        let raw = math::atan2(tau_v.abs(), tau_u); // in [0, π]
        let mut saturated = raw > self.nozzle_max;
        let mag = raw.min(self.nozzle_max);
        let nozzle = if tau_v == 0.0 {
            0.0
        } else {
            mag.copysign(tau_v)
        };
        let thrust = if saturated {
            let (s, c) = math::sin_cos(nozzle);
            0.5 * (tau_u * c + tau_v * s).max(0.0)
        } else {
            // No overflow for forces below 1e150 N: sqrt is exact-rounded and cheaper than hypot.
            0.5 * (tau_u * tau_u + tau_v * tau_v).sqrt()
        };
        let rpm_raw = self.rpm_for_thrust(thrust, u);
        let rpm = rpm_raw.clamp(self.rpm_min, self.rpm_max);
        saturated |= rpm != rpm_raw;
        let finite = rpm.is_finite() && nozzle.is_finite();
        Allocation {
            demand: if finite {
                JetDemand { rpm, nozzle }
            } else {
                JetDemand {
                    rpm: self.rpm_min,
                    nozzle: 0.0,
                }
            },
            saturated: saturated || !finite,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::vessel::{VesselParams, VesselState};

    #[test]
    fn thrust_and_its_inverse_round_trip_over_the_whole_range() {
        let p = WaterjetParams::default();
        for i in 0..=160 {
            let rpm = p.rpm_min + (p.rpm_max - p.rpm_min) * i as f64 / 160.0;
            for j in 0..=90 {
                let u = 9.0 * j as f64 / 90.0;
                let t = p.thrust(rpm, u);
                let back = p.rpm_for_thrust(t, u);
                assert!(((back - rpm) / rpm).abs() < 1e-9, "rpm {rpm} u {u}: {back}");
                let t_back = p.thrust(back, u);
                assert!(((t_back - t) / t).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn calibration_point_is_ten_knots_at_1096_rpm() {
        let (p, v) = (WaterjetParams::default(), VesselParams::default());
        let u = 10.0 * KNOT;
        let drag_per_jet = 0.5 * v.steady_surge_force(u);
        assert!((p.thrust(1096.0, u) - drag_per_jet).abs() < 1e-6);
        // Thrust grows about with RPM² and falls with speed (design spec §2.2 (ii)).
        let ratio = p.thrust(2000.0, u) / p.thrust(1000.0, u);
        assert!(ratio > 3.5 && ratio < 4.5, "{ratio}");
        assert!(p.thrust(1096.0, 8.0) < p.thrust(1096.0, 2.0));
    }

    #[test]
    fn allocation_is_exact_when_unsaturated_and_graceful_when_not() {
        let p = WaterjetParams::default();
        let u = 5.0;
        let a = p.allocate(4000.0, 1500.0, u);
        assert!(!a.saturated);
        let s = WaterjetState {
            rpm: a.demand.rpm,
            nozzle: a.demand.nozzle,
        };
        let tau = p.force(&s, u);
        assert!((tau.u - 4000.0).abs() < 1e-6 && (tau.r - 1500.0).abs() < 1e-6);
        // Erratum E4: positive yaw moment with l_x < 0 needs a negative nozzle angle.
        assert!(a.demand.nozzle < 0.0);
        // Braking, huge moments, zero demand, infinities: always inside the limits, never NaN.
        for (tu, tr) in [
            (-5e3, 0.0),
            (-5e3, 1e4),
            (0.0, 0.0),
            (1e9, -1e9),
            (f64::INFINITY, 1.0),
            (f64::NAN, 0.0),
        ] {
            let a = p.allocate(tu, tr, u);
            assert!(
                a.demand.rpm >= p.rpm_min && a.demand.rpm <= p.rpm_max,
                "{tu} {tr}"
            );
            assert!(a.demand.nozzle.abs() <= p.nozzle_max);
        }
        assert_eq!(p.allocate(-5e3, 0.0, u).demand.nozzle, 0.0);
        assert_eq!(p.allocate(-5e3, 0.0, u).demand.rpm, p.rpm_min);
    }

    #[test]
    fn actuators_respect_range_and_rate_at_every_step() {
        let p = WaterjetParams::default();
        let dt = 0.1;
        let mut s = WaterjetState {
            rpm: 1000.0,
            nozzle: 0.0,
        };
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..100_000 {
            let d = JetDemand {
                rpm: -1000.0 + 4000.0 * rnd(),
                nozzle: -2.0 + 4.0 * rnd(),
            };
            let prev = s;
            p.actuate(&mut s, &d, dt);
            assert!(s.rpm >= p.rpm_min && s.rpm <= p.rpm_max);
            assert!(s.nozzle.abs() <= p.nozzle_max);
            assert!((s.rpm - prev.rpm).abs() <= p.rpm_rate_max * dt * (1.0 + 1e-12));
            assert!((s.nozzle - prev.nozzle).abs() <= p.nozzle_rate_max * dt * (1.0 + 1e-12));
        }
    }

    #[test]
    fn positive_yaw_moment_demand_turns_to_starboard() {
        // Erratum E4, end to end through the plant: hold the allocation for a positive τ_r.
        let (p, v) = (WaterjetParams::default(), VesselParams::default());
        let mut vs = VesselState {
            u: 5.0,
            ..Default::default()
        };
        let mut js = WaterjetState {
            rpm: 1096.0,
            nozzle: 0.0,
        };
        for _ in 0..100 {
            let a = p.allocate(v.steady_surge_force(vs.u), 2000.0, vs.u);
            p.actuate(&mut js, &a.demand, 0.1);
            let tau = p.force(&js, vs.u);
            v.step(&mut vs, &tau, 0.1);
        }
        assert!(vs.r > 0.0 && vs.psi > 0.0, "r = {}", vs.r);
    }
}
