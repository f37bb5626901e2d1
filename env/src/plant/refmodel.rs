//! Second-order reference models, thesis (4.9)–(4.15).
//!
//! Each channel is the low-pass filter ω²/(s² + 2ζωs + ω²) (4.9) in the state-space form
//! (4.12)–(4.13), discretised by forward Euler (4.14). The velocity model (4.10)–(4.13) is
//! diagonal, so it is two independent scalar channels (surge and yaw rate); the heading
//! model (4.15) is one more channel whose state is [ψ_d, ψ̇_d] (erratum E8) and whose
//! error is wrapped (erratum E7).

use crate::error::{check_positive, check_range, Result};
use crate::geometry::wrap_angle;

/// Parameters of one second-order channel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondOrder {
    /// Natural frequency ω_n [rad/s].
    pub omega: f64,
    /// Relative damping ratio ζ [-]; 1 is critically damped (no overshoot).
    pub zeta: f64,
}

/// State of one channel: the filtered reference and its derivative, x_d = [v_d, v̇_d].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RefState {
    /// Filtered reference (unit of the channel).
    pub x: f64,
    /// Its time derivative (unit per second).
    pub x_dot: f64,
}

impl SecondOrder {
    /// Validates ω_n > 0, ζ > 0, and that forward Euler at step `dt` \[s\] is stable with
    /// margin (ω_n·dt ≤ 0.5).
    pub fn validate(&self, name: &str, dt: f64) -> Result<()> {
        check_positive(&format!("{name}.omega"), self.omega, 0.5 / dt)?;
        check_range(&format!("{name}.zeta"), self.zeta, 0.05, 5.0)
    }

    /// One forward-Euler step (4.14) of ẍ = ω²·e − 2ζω·ẋ, where `error` = r − x is the
    /// reference error (already wrapped for angles). `h` \[s\].
    #[inline]
    pub fn step_with_error(&self, s: &mut RefState, error: f64, h: f64) {
        let x_ddot = self.omega * self.omega * error - 2.0 * self.zeta * self.omega * s.x_dot;
        s.x += h * s.x_dot;
        s.x_dot += h * x_ddot;
    }

    /// One step of a velocity channel (4.10)–(4.14) towards the reference `r`.
    #[inline]
    pub fn step(&self, s: &mut RefState, r: f64, h: f64) {
        self.step_with_error(s, r - s.x, h);
    }

    /// One step of the heading channel (4.15) towards the heading `psi_ref` \[rad\]: the
    /// error is wrapped (erratum E7) so the filter turns the short way, and ψ_d stays in (−π, π].
    #[inline]
    pub fn step_heading(&self, s: &mut RefState, psi_ref: f64, h: f64) {
        self.step_with_error(s, wrap_angle(psi_ref - s.x), h);
        s.x = wrap_angle(s.x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;

    #[test]
    fn critically_damped_step_response_matches_closed_form() {
        // Closed form of a critically damped step: x(t) = 1 − (1 + ωt)e^{−ωt}.
        let f = SecondOrder {
            omega: 0.3,
            zeta: 1.0,
        };
        let h = 0.001;
        let mut s = RefState::default();
        let mut worst: f64 = 0.0;
        for n in 1..=30_000 {
            f.step(&mut s, 1.0, h);
            let t = n as f64 * h;
            let exact = 1.0 - (1.0 + f.omega * t) * math::exp(-f.omega * t);
            worst = worst.max((s.x - exact).abs());
            assert!(s.x <= 1.0 + 1e-12, "no overshoot at ζ = 1");
        }
        assert!(worst < 1e-3, "{worst}");
    }

    #[test]
    fn heading_channel_turns_the_short_way_across_pi() {
        let f = SecondOrder {
            omega: 0.5,
            zeta: 1.0,
        };
        let mut s = RefState { x: 3.0, x_dot: 0.0 };
        // From 3.0 rad to −3.0 rad is 0.28 rad through ±π, not 6 rad the long way.
        for _ in 0..2000 {
            f.step_heading(&mut s, -3.0, 0.05);
            assert!(s.x.abs() > 2.9, "went the long way: {}", s.x);
        }
        assert!((s.x + 3.0).abs() < 1e-6);
    }
}
