//! The autopilot of one vessel, thesis chapter 4: heading reference model (4.15), heading
//! controller with saturation (4.6)–(4.7) (sign of erratum E15), velocity reference model
//! (4.9)–(4.14), feedback-linearising surge and yaw-rate controllers (4.1) with optional
//! integral terms (4.4), and the water-jet allocation (4.16)–(4.17).
//!
//! # Default tuning (this project's; the thesis publishes none)
//! Chosen so the loops nest with well-separated bandwidths, each inner loop at least ~3×
//! faster than the one around it, and the ideal case of thesis §8.1 stays clear of the
//! actuator limits (the thesis reports throttle below 75 % and nozzle below 5°):
//! - yaw rate: k_p,r = 1.5 1/s inside a yaw-rate reference filter of ω = 1.5 rad/s, ζ = 1;
//! - heading reference rate limit 0.038 rad/s (2.2°/s), the sweep's turn-rate limit;
//! - heading: k_f = 0.3 1/s, saturated at r_fp = 0.1 rad/s (≈ 5.7°/s; R = U/r_fp = 50 m
//!   at 5 m/s, well inside the 125 m inscribed circles), r_fp ≤ k_f·π (4.8);
//! - heading reference: ω = 0.4 rad/s, ζ = 1 (no overshoot in the reference itself; its
//!   ramp lag 2ζ/ω = 5 s keeps the barycenter within ~16 m of a 125 m inscribed circle);
//! - surge: k_p,u = 0.5 1/s inside a surge reference filter of ω = 0.3 rad/s, ζ = 1;
//! - integral gains 0 (the thesis uses them only in real experiments).
//!
//! The heading loop's phase margin with these values is about 60° (k_f crossover at
//! 0.3 rad/s, lag of the yaw-rate filter 2·atan(0.3/1.5) ≈ 23° and of the yaw-rate loop
//! atan(0.3/1.5) ≈ 11°), which is why the 90° step test sees little overshoot.

use super::refmodel::{RefState, SecondOrder};
use super::vessel::{VesselParams, VesselState};
use crate::error::{check_ordered, check_positive, check_range, Result};
use crate::geometry::wrap_angle;

/// Tuning of the autopilot. Gains in 1/s, rates in rad/s, speeds in m/s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AutopilotParams {
    /// Surge error gain k_p,u [1/s] (4.1a).
    pub k_pu: f64,
    /// Yaw-rate error gain k_p,r [1/s] (4.1b).
    pub k_pr: f64,
    /// Surge integral gain k_i,u [1/s²] (4.4a); 0 disables the integral term.
    pub k_iu: f64,
    /// Yaw-rate integral gain k_i,r [1/s²] (4.4b); 0 disables the integral term.
    pub k_ir: f64,
    /// Heading error gain k_f [1/s] (4.6).
    pub k_f: f64,
    /// Saturation of the heading feedback r_fp [rad/s] (4.7), with r_fp ≤ k_f·π (4.8).
    pub r_fp: f64,
    /// Heading reference model (4.15).
    pub heading_ref: SecondOrder,
    /// Rate limit of the heading reference ψ̇_d [rad/s] (a saturating reference model,
    /// Fossen 2011 §12.1.2; not in the thesis). The towed mine sweep limits how sharply
    /// the formation may turn: 0.038 rad/s (2.2°/s) keeps the barycenter track of the
    /// thesis scenarios at R ≥ 0.9·R_c = 112.5 m at 5 m/s (measured 114.4 m), where the
    /// unsaturated loop overshoots the entry of the 125 m circles and turns at 84 m.
    pub heading_rate_max: f64,
    /// Surge channel of the velocity reference model (4.9)–(4.14).
    pub surge_ref: SecondOrder,
    /// Yaw-rate channel of the velocity reference model (4.9)–(4.14).
    pub yaw_rate_ref: SecondOrder,
    /// Lower surge bound u_min [m/s] (Assumption 3.3): surge references are clamped to it.
    pub u_min: f64,
    /// Upper surge bound u_max [m/s] (Assumption 3.3).
    pub u_max: f64,
}

impl Default for AutopilotParams {
    fn default() -> Self {
        Self {
            k_pu: 0.5,
            k_pr: 1.5,
            k_iu: 0.0,
            k_ir: 0.0,
            k_f: 0.3,
            r_fp: 0.1,
            heading_ref: SecondOrder {
                omega: 0.4,
                zeta: 1.0,
            },
            heading_rate_max: 0.038,
            surge_ref: SecondOrder {
                omega: 0.3,
                zeta: 1.0,
            },
            yaw_rate_ref: SecondOrder {
                omega: 1.5,
                zeta: 1.0,
            },
            u_min: 0.5,
            u_max: 9.0,
        }
    }
}

impl AutopilotParams {
    /// Validates gains and filters for the physics step `dt` \[s\]: positive gains, explicit
    /// Euler stable (k·dt ≤ 1), Assumption 4.1, and u_min < u_max.
    pub fn validate(&self, dt: f64) -> Result<()> {
        check_positive("autopilot.k_pu", self.k_pu, 1.0 / dt)?;
        check_positive("autopilot.k_pr", self.k_pr, 1.0 / dt)?;
        check_range("autopilot.k_iu", self.k_iu, 0.0, 1.0 / dt)?;
        check_range("autopilot.k_ir", self.k_ir, 0.0, 1.0 / dt)?;
        check_positive("autopilot.k_f", self.k_f, 1.0 / dt)?;
        check_positive("autopilot.r_fp", self.r_fp, self.k_f * std::f64::consts::PI)?;
        self.heading_ref.validate("autopilot.heading_ref", dt)?;
        check_positive("autopilot.heading_rate_max", self.heading_rate_max, 10.0)?;
        self.surge_ref.validate("autopilot.surge_ref", dt)?;
        self.yaw_rate_ref.validate("autopilot.yaw_rate_ref", dt)?;
        check_range("autopilot.u_min", self.u_min, 0.0, 20.0)?;
        check_range("autopilot.u_max", self.u_max, 0.0, 20.0)?;
        check_ordered("autopilot.u_min", self.u_min, "autopilot.u_max", self.u_max)
    }

    /// Desired yaw rate from the heading reference, (4.6)–(4.7) with the error sign of
    /// Erratum E15: r_d = ψ̇_d − sat(k_f·wrap(ψ − ψ_d)) [rad/s].
    #[inline]
    pub fn heading_to_yaw_rate(&self, psi: f64, psi_d: f64, psi_dot_d: f64) -> f64 {
        psi_dot_d - (self.k_f * wrap_angle(psi - psi_d)).clamp(-self.r_fp, self.r_fp)
    }
}

/// Internal state of one autopilot: the three reference channels and the integrators.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct AutopilotState {
    /// Heading reference [ψ_d, ψ̇_d] (erratum E8).
    pub heading: RefState,
    /// Surge reference [u_d, u̇_d].
    pub surge: RefState,
    /// Yaw-rate reference [r_d, ṙ_d].
    pub yaw_rate: RefState,
    /// ∫ũ dt \[m\] (4.4a).
    pub int_u: f64,
    /// ∫r̃ dt \[rad\] (4.4b).
    pub int_r: f64,
}

impl AutopilotState {
    /// A settled autopilot for a vessel in state `s`: references equal to the current
    /// heading, surge and yaw rate, so the first step applies no transient.
    pub fn settled(s: &VesselState) -> Self {
        Self {
            heading: RefState {
                x: s.psi,
                x_dot: 0.0,
            },
            surge: RefState { x: s.u, x_dot: 0.0 },
            yaw_rate: RefState { x: s.r, x_dot: 0.0 },
            int_u: 0.0,
            int_r: 0.0,
        }
    }
}

/// The forces the controllers ask for, before allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceDemand {
    /// Surge force τ_u \[N\].
    pub tau_u: f64,
    /// Yaw moment τ_r [N m].
    pub tau_r: f64,
}

/// Surge and yaw-rate controllers (4.1), with the integral terms of (4.4) when the gains
/// are non-zero: τ_u = m(u̇_d − F_u − k_p,u ũ − k_i,u∫ũ), τ_r = I_z(ṙ_d − F_r − k_p,r r̃ −
/// k_i,r∫r̃), ũ = u − u_d, r̃ = r − r_d. With perfect actuation the errors obey (4.2).
#[inline]
pub fn velocity_control(
    ap: &AutopilotParams,
    st: &AutopilotState,
    vp: &VesselParams,
    s: &VesselState,
) -> ForceDemand {
    let u_err = s.u - st.surge.x;
    let r_err = s.r - st.yaw_rate.x;
    ForceDemand {
        tau_u: vp.m
            * (st.surge.x_dot - vp.f_u(s.u, s.v, s.r) - ap.k_pu * u_err - ap.k_iu * st.int_u),
        tau_r: vp.iz
            * (st.yaw_rate.x_dot - vp.f_r(s.v, s.r) - ap.k_pr * r_err - ap.k_ir * st.int_r),
    }
}
