//! The transcendental functions of the whole workspace, in one place.
//!
//! Every `sin`, `cos`, `atan2`, `exp`, … in colavgym goes through here (clippy's
//! `disallowed-methods` in `clippy.toml` rejects the `f64` methods), for two reasons:
//! - Determinism across machines: the `f64` methods call the platform's libm, whose last
//!   bit differs between libc builds and versions; these are the pure-Rust port of musl's
//!   libm (the `libm` crate), so a seed gives the same bits on every machine, not only for
//!   every thread count.
//! - Speed: they inline into the step loop and skip glibc's rounding-mode save/restore,
//!   and trigonometry is a large share of an agent step; the measurement behind this
//!   choice is in `docs/design/decisions.md`.
//!
//! Accuracy: musl's functions are within 1 ulp (the comparison over 10⁶ angles in the tests
//! of this module finds at most 2 ulp of π against glibc for `atan2`, 1 ulp for `sin_cos`).

/// `sin a` (`a` in rad).
#[inline]
pub fn sin(a: f64) -> f64 {
    libm::sin(a)
}

/// `cos a` (`a` in rad).
#[inline]
pub fn cos(a: f64) -> f64 {
    libm::cos(a)
}

/// `(sin a, cos a)` in one argument reduction (`a` in rad).
#[inline]
pub fn sin_cos(a: f64) -> (f64, f64) {
    libm::sincos(a)
}

/// `tan a` (`a` in rad).
#[inline]
pub fn tan(a: f64) -> f64 {
    libm::tan(a)
}

/// `asin x` \[rad\] in [−π/2, π/2]; NaN outside [−1, 1].
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// `acos x` \[rad\] in [0, π]; NaN outside [−1, 1].
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}

/// `atan x` \[rad\] in (−π/2, π/2).
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// `atan2(y, x)` \[rad\] in [−π, π]: the angle of the point `(x, y)`.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// `eˣ`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Natural logarithm `ln x`; NaN for x < 0, −∞ at 0.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `xʸ`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// `√(x² + y²)` without intermediate overflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::disallowed_methods)] // compares against the platform's libm

    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Distance in units in the last place between two finite doubles of equal sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn identities_hold_to_rounding() {
        for i in 0..10_000 {
            let a = -20.0 + 40.0 * f64::from(i) / 10_000.0;
            let (s, c) = sin_cos(a);
            assert_eq!(s, sin(a));
            assert_eq!(c, cos(a));
            assert!((s * s + c * c - 1.0).abs() < 4.0 * f64::EPSILON);
            // atan2 inverts the unit vector within the wrapped period.
            let back = atan2(s, c);
            let wrapped = crate::geometry::wrap_angle(a);
            assert!((back - wrapped).abs() < 1e-14 || (back.abs() - PI).abs() < 1e-14);
            assert!((exp(ln(a.abs() + 0.5)) - (a.abs() + 0.5)).abs() < 1e-14 * (a.abs() + 1.0));
        }
        assert_eq!(atan2(1.0, 0.0), FRAC_PI_2);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-0.0, -1.0), -PI);
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert_eq!(asin(1.0), FRAC_PI_2);
        assert_eq!(acos(-1.0), PI);
        assert_eq!(hypot(3.0, 4.0), 5.0);
        assert_eq!(powf(10.0, 2.0), 100.0);
        assert!((tan(PI / 4.0) - 1.0).abs() < 2.0 * f64::EPSILON);
        assert!((atan(1.0) - PI / 4.0).abs() < f64::EPSILON);
    }

    #[test]
    fn agrees_with_the_platform_libm_to_two_ulp() {
        for i in 0..1_000_000 {
            let a = -7.0 + 14.0 * f64::from(i) / 1e6;
            let (s, c) = sin_cos(a);
            let (s0, c0) = a.sin_cos();
            assert!(ulps(s, s0) <= 1 || (s - s0).abs() < 1e-300, "sin({a})");
            assert!(ulps(c, c0) <= 1 || (c - c0).abs() < 1e-300, "cos({a})");
            let (y, x) = (1.7 * s, 0.9 * c + 0.05);
            assert!(ulps(atan2(y, x), y.atan2(x)) <= 2, "atan2({y}, {x})");
        }
    }
}
