//! 3-DOF displacement model of Odin and Frigg, thesis (3.1)–(3.10) with the Appendix A
//! coefficients (design spec §2.1). Added mass is zero, so M = M_RB and C = C_RB.

use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::geometry::Vec2;
use crate::math;

/// Hydrodynamic and rigid-body coefficients (Appendix A, duplicated labels resolved as in
/// design spec §2.1). Damping coefficients follow Fossen's sign convention: a negative `X_u` is
/// positive damping.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VesselParams {
    /// Mass m \[kg\].
    pub m: f64,
    /// Yaw moment of inertia I_z [kg m²].
    pub iz: f64,
    /// Linear surge damping X_u [kg/s].
    pub x_u: f64,
    /// Quadratic surge damping X_|u|u [kg/m].
    pub x_uu: f64,
    /// Cubic surge damping X_uuu [kg s/m²].
    pub x_uuu: f64,
    /// Linear sway damping Y_v [kg/s].
    pub y_v: f64,
    /// Quadratic sway damping Y_|v|v [kg/m].
    pub y_vv: f64,
    /// Cubic sway damping Y_vvv [kg s/m²].
    pub y_vvv: f64,
    /// Sway force from yaw rate Y_r [kg m/s].
    pub y_r: f64,
    /// Yaw moment from sway N_v [kg m/s].
    pub n_v: f64,
    /// Linear yaw damping N_r [kg m²/s]; +1281 as given (erratum E14): destabilising below
    /// |r| ≈ N_r/|N_|r|r| ≈ 0.0128 rad/s, and cancelled by the yaw-rate controller.
    pub n_r: f64,
    /// Quadratic yaw damping N_|r|r [kg m²].
    pub n_rr: f64,
    /// Cubic yaw damping N_rrr [kg m² s].
    pub n_rrr: f64,
}

impl Default for VesselParams {
    /// Appendix A of the thesis (FFI's values for Odin and Frigg).
    fn default() -> Self {
        Self {
            m: 4900.14,
            iz: 20928.0,
            x_u: -50.0,
            x_uu: -143.0,
            x_uuu: 0.0,
            y_v: -2000.0,
            y_vv: -4000.0,
            y_vvv: 0.0,
            y_r: 0.0,
            n_v: 0.0,
            n_r: 1281.0,
            n_rr: -100000.44,
            n_rrr: 0.0,
        }
    }
}

/// Yaw-rate envelope of [`VesselParams::validate_step`] [rad/s]: far above what the jets
/// can produce (the autopilot saturates near 0.1 rad/s).
pub const YAW_RATE_ENVELOPE: f64 = 1.0;

/// Generalised force in the body frame, (3.19).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tau {
    /// Surge force τ_u \[N\].
    pub u: f64,
    /// Sway force τ_v \[N\].
    pub v: f64,
    /// Yaw moment τ_r [N m].
    pub r: f64,
}

/// Pose η and body velocity ν of one vessel.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct VesselState {
    /// North position x \[m\].
    pub x: f64,
    /// East position y \[m\].
    pub y: f64,
    /// Heading ψ \[rad\], wrapped to (−π, π].
    pub psi: f64,
    /// Surge velocity u [m/s].
    pub u: f64,
    /// Sway velocity v [m/s].
    pub v: f64,
    /// Yaw rate r [rad/s].
    pub r: f64,
}

impl VesselState {
    /// Position `[x, y]` \[m\] in NED.
    #[inline]
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Velocity over ground in NED [m/s], (3.8a)–(3.8b).
    #[inline]
    pub fn velocity_ned(&self) -> Vec2 {
        self.velocity_ned_at(math::sin_cos(self.psi))
    }

    /// [`VesselState::velocity_ned`] with the heading's sine and cosine `sin_cos` already
    /// evaluated (the same bits, one `sin_cos` fewer).
    #[inline]
    pub fn velocity_ned_at(&self, sin_cos: (f64, f64)) -> Vec2 {
        let (s, c) = sin_cos;
        Vec2::new(self.u * c - self.v * s, self.u * s + self.v * c)
    }

    /// Speed over ground U = ‖[u, v]‖ [m/s].
    #[inline]
    pub fn speed(&self) -> f64 {
        math::hypot(self.u, self.v)
    }

    /// Course χ = ψ + β_c \[rad\], with the crab angle β_c = atan2(v, u) of (4.5).
    #[inline]
    pub fn course(&self) -> f64 {
        crate::geometry::wrap_angle(self.psi + math::atan2(self.v, self.u))
    }
}

impl VesselParams {
    /// Validates the coefficients: positive mass and inertia, non-positive damping on the
    /// diagonal (so the model dissipates energy at speed), everything finite.
    pub fn validate(&self) -> Result<()> {
        check_positive("vessel.m", self.m, 1e7)?;
        check_positive("vessel.iz", self.iz, 1e9)?;
        for (f, v) in [
            ("vessel.x_u", self.x_u),
            ("vessel.x_uu", self.x_uu),
            ("vessel.x_uuu", self.x_uuu),
            ("vessel.y_v", self.y_v),
            ("vessel.y_vv", self.y_vv),
            ("vessel.y_vvv", self.y_vvv),
            ("vessel.n_rr", self.n_rr),
            ("vessel.n_rrr", self.n_rrr),
        ] {
            check_range(f, v, -1e8, 0.0)?;
        }
        // Off-diagonal and the (sic) positive N_r may take either sign.
        for (f, v) in [
            ("vessel.y_r", self.y_r),
            ("vessel.n_v", self.n_v),
            ("vessel.n_r", self.n_r),
        ] {
            check_range(f, v, -1e8, 1e8)?;
        }
        Ok(())
    }

    /// Checks that the semi-implicit Euler step (3.10) of length `dt` \[s\] is numerically
    /// stable for speeds up to `speed_max` [m/s] (surge and sway) and yaw rates up to
    /// [`YAW_RATE_ENVELOPE`]; the error names `dt` and the parameters of the offending
    /// degree of freedom.
    ///
    /// Derivation. Each velocity is advanced by ν[n+1] = ν\[n\] + dt·(F(ν\[n\]) + τ/m), so a
    /// perturbation δ of, say, the surge grows by the factor 1 + dt·∂F_u/∂u per step, with
    /// ∂F_u/∂u = (X_u + 2·X_|u|u·|u| + 3·X_uuu·u²)/m (the quadratic term's derivative is
    /// 2·X_|u|u·|u|). The factor stays above −1 — no growing sign-alternating oscillation,
    /// the forward-Euler divergence — iff dt·(−∂F_u/∂u) < 2. With the diagonal damping
    /// coefficients ≤ 0 (checked by [`VesselParams::validate`]) −∂F_u/∂u grows with |u|, so
    /// the condition over |u| ≤ u_max is its value at u_max:
    ///
    /// - surge: dt·|X_u + 2·X_|u|u·u_max + 3·X_uuu·u_max²| / m < 2,
    /// - sway:  dt·|Y_v + 2·Y_|v|v·v_max + 3·Y_vvv·v_max²| / m < 2 with v_max = u_max
    ///   (the sway speed is below the speed over ground),
    /// - yaw:   dt·(−N_r − 2·N_|r|r·r_max − 3·N_rrr·r_max²) / I_z < 2.
    ///
    /// A factor above +1 (the positive N_r near r = 0, erratum E14) is the model's own, physical
    /// instability, bounded by the nonlinear damping, not a numerical one. The Coriolis
    /// terms (v·r, −u·r) and the off-diagonal Y_r, N_v couple the degrees of freedom
    /// without damping and are left out.
    pub fn validate_step(&self, dt: f64, speed_max: f64) -> Result<()> {
        let (s, r) = (speed_max, YAW_RATE_ENVELOPE);
        for (dof, fields, rate, at) in [
            (
                "surge",
                "dt, vessel.m, vessel.x_u, vessel.x_uu, vessel.x_uuu",
                -(self.x_u + 2.0 * self.x_uu * s + 3.0 * self.x_uuu * s * s) / self.m,
                format!("u = {s} m/s"),
            ),
            (
                "sway",
                "dt, vessel.m, vessel.y_v, vessel.y_vv, vessel.y_vvv",
                -(self.y_v + 2.0 * self.y_vv * s + 3.0 * self.y_vvv * s * s) / self.m,
                format!("v = {s} m/s"),
            ),
            (
                "yaw",
                "dt, vessel.iz, vessel.n_r, vessel.n_rr, vessel.n_rrr",
                -(self.n_r + 2.0 * self.n_rr * r + 3.0 * self.n_rrr * r * r) / self.iz,
                format!("r = {r} rad/s"),
            ),
        ] {
            let factor = dt * rate;
            if factor.is_nan() || factor >= 2.0 {
                return Err(ConfigError::Inconsistent {
                    fields: fields.into(),
                    reason: format!(
                        "dt = {dt} s makes the semi-implicit Euler step of the {dof} damping \
                         diverge: dt·(damping rate at {at}) = {factor} (expected below 2, \
                         i.e. dt < {} s, or more mass / inertia, or less damping)",
                        2.0 / rate
                    ),
                });
            }
        }
        Ok(())
    }

    /// Surge terms from Coriolis and damping, F_u of (3.9a) [m/s²].
    #[inline]
    pub fn f_u(&self, u: f64, v: f64, r: f64) -> f64 {
        v * r + (self.x_u * u + self.x_uu * u.abs() * u + self.x_uuu * u * u * u) / self.m
    }

    /// Sway terms from Coriolis and damping, F_v of (3.9b) [m/s²].
    #[inline]
    pub fn f_v(&self, u: f64, v: f64, r: f64) -> f64 {
        -u * r
            + (self.y_r * r + self.y_v * v + self.y_vv * v.abs() * v + self.y_vvv * v * v * v)
                / self.m
    }

    /// Yaw terms from damping, F_r of (3.9c) [rad/s²].
    #[inline]
    pub fn f_r(&self, v: f64, r: f64) -> f64 {
        (self.n_v * v + self.n_r * r + self.n_rr * r.abs() * r + self.n_rrr * r * r * r) / self.iz
    }

    /// One step of the thesis' semi-implicit Euler scheme (3.10): ν is advanced first from
    /// the forces at ν\[n\], then η with the new ν[n+1] and the old heading ψ\[n\]. `dt` \[s\].
    #[inline]
    pub fn step(&self, s: &mut VesselState, tau: &Tau, dt: f64) {
        self.step_at(s, tau, dt, math::sin_cos(s.psi));
    }

    /// [`VesselParams::step`] with the sine and cosine `sin_cos` of the heading ψ\[n\]
    /// already evaluated.
    #[inline]
    pub fn step_at(&self, s: &mut VesselState, tau: &Tau, dt: f64, sin_cos: (f64, f64)) {
        let du = self.f_u(s.u, s.v, s.r) + tau.u / self.m;
        let dv = self.f_v(s.u, s.v, s.r) + tau.v / self.m;
        let dr = self.f_r(s.v, s.r) + tau.r / self.iz;
        s.u += dt * du;
        s.v += dt * dv;
        s.r += dt * dr;
        let (sin, cos) = sin_cos;
        s.x += dt * (s.u * cos - s.v * sin);
        s.y += dt * (s.u * sin + s.v * cos);
        s.psi = crate::geometry::wrap_angle(s.psi + dt * s.r);
    }

    /// Surge force \[N\] that holds a straight course at surge speed `u` [m/s]:
    /// the steady state of (3.8d) with v = r = 0.
    pub fn steady_surge_force(&self, u: f64) -> f64 {
        -self.m * self.f_u(u, 0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appendix_a_drag_at_ten_knots_matches_spec() {
        // Design spec §2.2 (i): T ≈ 2020 N per jet at 5.144 m/s from the Appendix A drag.
        let p = VesselParams::default();
        let f = p.steady_surge_force(5.144);
        assert!((f - (50.0 * 5.144 + 143.0 * 5.144 * 5.144)).abs() < 1e-9);
        assert!((f / 2.0 - 2020.6).abs() < 1.0, "{f}");
    }

    #[test]
    fn free_yaw_settles_on_the_e14_limit_cycle() {
        // Erratum E14: with no moment, r converges to ±N_r/|N_|r|r| (the +1281 makes r = 0 unstable).
        let p = VesselParams::default();
        let r_star = p.n_r / -p.n_rr;
        for r0 in [1e-4, 0.005, 0.3] {
            let mut s = VesselState {
                u: 5.0,
                r: r0,
                ..Default::default()
            };
            for _ in 0..20_000 {
                p.step(&mut s, &Tau::default(), 0.1);
            }
            assert!((s.r - r_star).abs() < 1e-6, "r0 {r0}: r = {}", s.r);
        }
    }

    #[test]
    fn semi_implicit_euler_uses_the_new_velocity_for_the_pose() {
        let p = VesselParams::default();
        let mut s = VesselState {
            u: 2.0,
            ..Default::default()
        };
        let tau = Tau {
            u: 1000.0,
            ..Default::default()
        };
        let u_new = 2.0 + 0.1 * (p.f_u(2.0, 0.0, 0.0) + 1000.0 / p.m);
        p.step(&mut s, &tau, 0.1);
        assert_eq!(s.u, u_new);
        assert_eq!(s.x, 0.1 * u_new);
    }

    #[test]
    fn validation_names_the_field() {
        let p = VesselParams {
            m: f64::NAN,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("vessel.m"));
        let p = VesselParams {
            y_v: 10.0,
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("vessel.y_v"));
        assert!(VesselParams::default().validate().is_ok());
    }
}
