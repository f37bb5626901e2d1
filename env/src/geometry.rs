//! Geometry used by everything else: angle wrapping (erratum E7), planar vectors and rotations,
//! and the closest point of approach (CPA) — computed here once for the baseline, the
//! observation and the metrics alike.

use crate::math;
use std::f64::consts::{PI, TAU};

/// A planar vector in NED, `[north, east]`.
pub type Vec2 = nalgebra::Vector2<f64>;

/// Wraps an angle \[rad\] to (−π, π] (erratum E7: every angle difference goes through here).
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let w = a - TAU * ((a + PI) / TAU).floor();
    // `w` is in [−π, π); map −π to π so the interval is (−π, π].
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// Unit vector of a NED angle \[rad\]: `[cos a, sin a]`.
#[inline]
pub fn unit(a: f64) -> Vec2 {
    let (s, c) = math::sin_cos(a);
    Vec2::new(c, s)
}

/// NED angle \[rad\] of a vector (east over north, erratum E2): `atan2(v.y, v.x)`.
#[inline]
pub fn angle_of(v: &Vec2) -> f64 {
    math::atan2(v.y, v.x)
}

/// The z component of `a × b` (NED, so positive when `b` is clockwise of `a`).
#[inline]
pub fn cross(a: &Vec2, b: &Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Signed angle \[rad\] in [−π, π] from `a` to `b`, clockwise positive: the same as
/// `wrap_angle(angle_of(b) − angle_of(a))` in one `atan2`, and independent of the lengths.
/// Zero if either vector is zero.
#[inline]
pub fn angle_between(a: &Vec2, b: &Vec2) -> f64 {
    math::atan2(cross(a, b), a.dot(b))
}

/// Rotates a vector given in a frame at angle `a` \[rad\] into NED: `R(a)·v` (3.2).
#[inline]
pub fn rotate(a: f64, v: &Vec2) -> Vec2 {
    let (s, c) = math::sin_cos(a);
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Rotates a NED vector into the frame at angle `a` \[rad\]: `R(a)ᵀ·v` (6.23).
#[inline]
pub fn rotate_into(a: f64, v: &Vec2) -> Vec2 {
    rotate_into_at(math::sin_cos(a), v)
}

/// [`rotate_into`] with the angle's sine and cosine `sin_cos` already evaluated.
#[inline]
pub fn rotate_into_at(sin_cos: (f64, f64), v: &Vec2) -> Vec2 {
    let (s, c) = sin_cos;
    Vec2::new(c * v.x + s * v.y, -s * v.x + c * v.y)
}

/// Closest point of approach of two constant-velocity points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cpa {
    /// Time to CPA \[s\], clamped at 0 for diverging tracks (erratum E1).
    pub tcpa: f64,
    /// Distance at CPA \[m\] (centre to centre).
    pub dcpa: f64,
}

/// CPA of an obstacle relative to own ship: eq. (5.29) as corrected by erratum E1,
/// `t_CPA = −(p_o − p_b)ᵀ(v_o − v_b)/‖v_o − v_b‖²`, clamped at 0; `d_CPA` is the distance
/// at that time. `rel_pos = p_o − p_b` \[m\], `rel_vel = v_o − v_b` [m/s]. With no relative
/// motion the CPA is now.
#[inline]
pub fn cpa(rel_pos: &Vec2, rel_vel: &Vec2) -> Cpa {
    let vv = rel_vel.norm_squared();
    let tcpa = if vv > 1e-12 {
        (-rel_pos.dot(rel_vel) / vv).max(0.0)
    } else {
        0.0
    };
    let dcpa = (rel_pos + rel_vel * tcpa).norm();
    Cpa { tcpa, dcpa }
}

/// Radius R_sys \[m\] of the formation treated as one system (6.2.3.3, design spec §6): half the
/// distance between the two vessels plus one vessel radius, so that the barycenter can be
/// treated as a point against obstacle circles inflated by it. `p1`, `p2` are the vessel
/// positions \[m\] (NED), `vessel_radius` \[m\] (thesis: 5). One vessel is its own system:
/// R_sys = `vessel_radius` ([`Episode::system_radius`](crate::episode::Episode::system_radius)).
#[inline]
pub fn system_radius(p1: &Vec2, p2: &Vec2, vessel_radius: f64) -> f64 {
    0.5 * (p1 - p2).norm() + vessel_radius
}

/// Distance \[m\] from `p` to the segment `a`–`b` (a sweep segment).
#[inline]
pub fn segment_distance(p: &Vec2, a: &Vec2, b: &Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * s)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn angle_between_is_the_wrapped_difference_of_angles() {
        for i in 0..400 {
            for j in 0..40 {
                let (a, b) = (-9.0 + 0.045 * f64::from(i), -3.0 + 0.153 * f64::from(j));
                let (u, v) = (unit(a) * 2.5, unit(b) * 0.3);
                let expected = wrap_angle(b - a);
                let got = angle_between(&u, &v);
                // Equal up to rounding, except that ±π may come out as either sign.
                let diff = wrap_angle(got - expected).abs();
                assert!(diff < 1e-12, "{a} {b}: {got} vs {expected}");
                assert!((cross(&u, &v) - 0.75 * math::sin(b - a)).abs() < 1e-12);
            }
        }
        assert_eq!(
            angle_between(&Vec2::new(1.0, 0.0), &Vec2::new(0.0, 1.0)),
            FRAC_PI_2
        );
        assert_eq!(angle_between(&Vec2::zeros(), &Vec2::new(0.0, 1.0)), 0.0);
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval_and_keeps_the_angle() {
        for k in -2000..2000 {
            let a = k as f64 * 0.0137 - 3.0;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(3.0 * PI), PI);
    }

    #[test]
    fn rotations_are_inverse_and_match_unit() {
        let v = Vec2::new(3.0, -4.0);
        let a = 0.7;
        let back = rotate_into(a, &rotate(a, &v));
        assert!((back - v).norm() < 1e-12);
        assert!((rotate(a, &Vec2::new(1.0, 0.0)) - unit(a)).norm() < 1e-15);
        assert!((angle_of(&unit(a)) - a).abs() < 1e-15);
    }

    #[test]
    fn cpa_of_head_on_and_diverging_tracks() {
        // Obstacle 100 m north, closing at 10 m/s with a 20 m lateral offset.
        let c = cpa(&Vec2::new(100.0, 20.0), &Vec2::new(-10.0, 0.0));
        assert!((c.tcpa - 10.0).abs() < 1e-12 && (c.dcpa - 20.0).abs() < 1e-12);
        // Diverging: CPA is now (the clamp of erratum E1), distance is the current one.
        let c = cpa(&Vec2::new(100.0, 0.0), &Vec2::new(5.0, 0.0));
        assert_eq!(c.tcpa, 0.0);
        assert!((c.dcpa - 100.0).abs() < 1e-12);
    }
}
