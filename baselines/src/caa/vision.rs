//! The extended vision cone of one obstacle seen from the barycenter, eq. (5.11) with the
//! exact tangent (erratum E5), and its safety angle α₀: constant, or from a minimum distance δ by
//! (5.28)–(5.31).

use std::f64::consts::FRAC_PI_2;

use colav_env::geometry::{angle_of, cpa, unit, Vec2};
use colav_env::math;

use super::{Cone, REL_SPEED_EPS};

/// Safety angle from a desired minimum distance, eq. (5.28) and (5.31):
/// α₀ = arctan(δ / d) \[rad\], in [0, π/2].
///
/// `delta` is δ \[m\], the desired minimum distance between the barycenter and the
/// (inflated) obstacle boundary — thesis 8.2.3 expects a minimum centre distance of
/// δ + R_o. `reference_distance` \[m\] is the leg of the triangle of Figure 5.9 along the line
/// of sight: d_ca (the distance at mode entry) for a static obstacle (5.28), the CPA
/// distance of the chosen [`CpaReading`] for a moving one (5.31). Negative inputs are
/// treated as 0; d = 0 gives π/2.
#[inline]
pub fn alpha0_from_min_distance(delta: f64, reference_distance: f64) -> f64 {
    math::atan2(delta.max(0.0), reference_distance.max(0.0))
}

/// Which distance replaces d_ca in (5.31) for a moving obstacle.
///
/// The thesis is ambiguous here. Its text says d_ca "would need to be replaced by the
/// distance *to* the closest point of approach", but (5.31) prints d_CPA, which (5.30)
/// defines as the distance *at* the CPA. The two differ completely on a collision course
/// (d_CPA ≈ 0 gives α₀ ≈ π/2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CpaReading {
    /// As printed: d_CPA of (5.30), the centre distance at the CPA, from
    /// [`colav_env::geometry::cpa`] (erratum E1).
    AsPrinted,
    /// The distance travelled in the obstacle's frame until the CPA, ‖v_o − v_b‖·t_CPA
    /// (= √(d² − d_CPA²) while approaching). In that frame the triangle of Figure 5.9 is
    /// exact: a relative track at arctan(δ/L) from the line of sight passes at δ. It equals
    /// d_ca for a static obstacle straight ahead, so it reduces (5.31) to (5.28). For the
    /// δ = 150 m give-way case of 8.2.3 (d = 300 m, R_o = 5 m) its fixed point passes at
    /// ≈ 156 m from the centre, while the printed reading gives ≈ 190 m. The thesis
    /// measured 150.27 m and expected 155 m. Once the CPA has passed (t_CPA = 0) this uses
    /// the current distance, as (5.28) does.
    AlongTrack,
}

/// Safety angle α₀ \[rad\] for a moving obstacle from a desired minimum distance, eq. (5.31)
/// with (5.29)–(5.30) corrected by erratum E1. `delta` is δ \[m\] (see
/// [`alpha0_from_min_distance`]); `rel_pos = p_o − p_b` \[m\]; `rel_vel = v_o − v_b` [m/s];
/// `reading` picks the distance (see [`CpaReading`]). Result in [0, π/2].
pub fn alpha0_dynamic(delta: f64, rel_pos: &Vec2, rel_vel: &Vec2, reading: CpaReading) -> f64 {
    let c = cpa(rel_pos, rel_vel);
    let d = match reading {
        CpaReading::AsPrinted => c.dcpa,
        CpaReading::AlongTrack if c.tcpa > 0.0 => rel_vel.norm() * c.tcpa,
        CpaReading::AlongTrack => rel_pos.norm(),
    };
    alpha0_from_min_distance(delta, d)
}

/// Extended vision cone of one obstacle seen from the barycenter, eq. (5.11) with the exact
/// tangent of erratum E5. `edges` is the cone of *relative-velocity* directions ψ_α⁽¹⁾..ψ_α⁽²⁾ that
/// lead into the obstacle with margin α₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisionCone {
    /// Obstacle centre p_o \[m\], NED.
    pub centre: Vec2,
    /// Inflated radius R = R_o + R_sys \[m\].
    pub radius: f64,
    /// Bearing γ_o \[rad\] from the barycenter to the obstacle centre, eq. (5.11a) with
    /// atan2 (erratum E2); 0 when the two coincide.
    pub bearing: f64,
    /// Centre distance d = ‖p_o − p_b‖ \[m\].
    pub distance: f64,
    /// Tangent half-angle γ_t = asin(min(1, R/d)) \[rad\] in [0, π/2], eq. (7.6) (erratum E5):
    /// the angle between the line of sight and each tangent; π/2 inside the circle.
    pub half_angle: f64,
    /// Safety angle α₀ \[rad\], in [0, π/2].
    pub alpha0: f64,
    /// Extended edges ψ_α⁽¹⁾ = γ_o − γ_t − α₀ and ψ_α⁽²⁾ = γ_o + γ_t + α₀, eq. (5.11c).
    pub edges: Cone,
}

impl VisionCone {
    /// Eq. (5.11), exact tangent (erratum E5). `p_b` barycenter \[m\]; `p_o` obstacle centre \[m\];
    /// `radius` the inflated radius R \[m\] (negative is treated as 0); `alpha0` the safety
    /// angle α₀ \[rad\], clamped to [0, π/2]. Inside the circle (d ≤ R) the tangent cone is
    /// the half-plane of directions towards the centre (γ_t = π/2).
    pub fn new(p_b: &Vec2, p_o: &Vec2, radius: f64, alpha0: f64) -> Self {
        let rel = p_o - p_b;
        let distance = rel.norm();
        let radius = radius.max(0.0);
        let half_angle = if distance <= radius {
            FRAC_PI_2
        } else {
            math::asin(radius / distance)
        };
        let alpha0 = alpha0.clamp(0.0, FRAC_PI_2);
        let bearing = angle_of(&rel);
        Self {
            centre: *p_o,
            radius,
            bearing,
            distance,
            half_angle,
            alpha0,
            edges: Cone::from_centre(bearing, half_angle + alpha0),
        }
    }

    /// Whether the barycenter is inside the inflated circle (d ≤ R).
    pub fn inside(&self) -> bool {
        self.distance <= self.radius
    }

    /// The pure tangent cone γ_o ± γ_t (α₀ removed), the vision cone of Figure 5.1a.
    pub fn tangents(&self) -> Cone {
        Cone::from_centre(self.bearing, self.half_angle)
    }

    /// Collision-course test of (5.12a) in relative terms: whether a relative velocity of
    /// direction `rel_angle` = ∠(v_b − v_o) \[rad\] points strictly into the extended cone.
    pub fn contains_relative_velocity(&self, rel_angle: f64) -> bool {
        self.edges.contains(rel_angle)
    }

    /// Whether own velocity `v_b` [m/s] against obstacle velocity `v_o` [m/s] is on
    /// collision course: v_b − v_o points into the extended cone. No relative motion is no
    /// collision course (the distance stays constant).
    pub fn on_collision_course(&self, v_b: &Vec2, v_o: &Vec2) -> bool {
        let rel = v_b - v_o;
        rel.norm() > REL_SPEED_EPS && self.contains_relative_velocity(angle_of(&rel))
    }

    /// Whether own course `course` \[rad\] at speed `speed` U_b [m/s] is on collision course
    /// with an obstacle moving at `v_o` [m/s]: (5.12a) with χ_d = `course`.
    pub fn course_on_collision_course(&self, course: f64, speed: f64, v_o: &Vec2) -> bool {
        self.on_collision_course(&(unit(course) * speed), v_o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::caa::tests::random_vec;
    use crate::caa::THESIS_CRITICAL_ALPHA0;
    use colav_env::geometry::{cross, wrap_angle};
    use rand::Rng;
    use std::f64::consts::PI;

    fn line_distance(p: &Vec2, through: &Vec2, angle: f64) -> f64 {
        cross(&unit(angle), &(p - through)).abs()
    }

    #[test]
    fn tangent_edges_are_tangent_to_the_inflated_circle() {
        let mut rng = colav_env::episode_rng(1, 0, 0);
        for _ in 0..2000 {
            let p_b = random_vec(&mut rng, 1000.0);
            let p_o = random_vec(&mut rng, 1000.0);
            let r = rng.random_range(0.0..200.0);
            let alpha0 = rng.random_range(0.0..1.0);
            let c = VisionCone::new(&p_b, &p_o, r, alpha0);
            if c.inside() {
                continue;
            }
            // Remove α₀ from the extended edges: the pure tangents.
            let t1 = c.edges.port() + c.alpha0;
            let t2 = c.edges.starboard() - c.alpha0;
            assert!((line_distance(&p_o, &p_b, t1) - r).abs() < 1e-9);
            assert!((line_distance(&p_o, &p_b, t2) - r).abs() < 1e-9);
            // Tangents lie ahead (towards the obstacle), port edge counter-clockwise.
            assert!(unit(t1).dot(&(p_o - p_b)) > 0.0 && unit(t2).dot(&(p_o - p_b)) > 0.0);
            assert!(wrap_angle(t1 - c.bearing) <= 0.0 && wrap_angle(t2 - c.bearing) >= 0.0);
            assert_eq!(c.tangents().port(), wrap_angle(c.bearing - c.half_angle));
            assert!((c.edges.width() - 2.0 * (c.half_angle + c.alpha0)).abs() < 1e-12);
        }
    }

    #[test]
    fn inside_the_circle_the_cone_is_the_half_plane() {
        let p_o = Vec2::new(100.0, 50.0);
        for p_b in [Vec2::new(95.0, 52.0), p_o] {
            let c = VisionCone::new(&p_b, &p_o, 30.0, 0.0);
            assert!(c.inside());
            assert_eq!(c.half_angle, FRAC_PI_2);
            assert!((c.edges.width() - PI).abs() < 1e-12);
            assert!(c.edges.port().is_finite() && c.bearing.is_finite());
        }
        let p_b = Vec2::new(95.0, 52.0);
        let c = VisionCone::new(&p_b, &p_o, 30.0, 0.0);
        // Every direction with a positive component towards the centre is in the cone.
        for k in 0..360 {
            let a = (k as f64).to_radians();
            let towards = unit(a).dot(&(p_o - p_b));
            if towards.abs() > 1e-6 {
                assert_eq!(c.contains_relative_velocity(a), towards > 0.0, "{a}");
            }
        }
        // With α₀ the half-plane widens by α₀ on each side.
        let c = VisionCone::new(&p_b, &p_o, 30.0, THESIS_CRITICAL_ALPHA0);
        assert!((c.edges.width() - (PI + 2.0 * THESIS_CRITICAL_ALPHA0)).abs() < 1e-12);
    }

    #[test]
    fn safety_angle_from_minimum_distance() {
        // (5.28): δ = 150 m at d_ca = 300 m → atan(0.5).
        assert!((alpha0_from_min_distance(150.0, 300.0) - math::atan(0.5f64)).abs() < 1e-15);
        assert_eq!(alpha0_from_min_distance(150.0, 0.0), FRAC_PI_2);
        // Static obstacle 300 m ahead on collision course: the along-track reading of
        // (5.31) reduces to (5.28), the printed one (d_CPA = 0) to π/2.
        let rel_pos = Vec2::new(300.0, 0.0);
        let rel_vel = Vec2::new(-5.0, 0.0);
        let along = alpha0_dynamic(150.0, &rel_pos, &rel_vel, CpaReading::AlongTrack);
        let printed = alpha0_dynamic(150.0, &rel_pos, &rel_vel, CpaReading::AsPrinted);
        assert!((along - math::atan(0.5f64)).abs() < 1e-12);
        assert!((printed - FRAC_PI_2).abs() < 1e-12);
        // 40 m lateral offset: d_CPA = 40, along-track 300.
        let rel_pos = Vec2::new(300.0, 40.0);
        let p = alpha0_dynamic(150.0, &rel_pos, &rel_vel, CpaReading::AsPrinted);
        let a = alpha0_dynamic(150.0, &rel_pos, &rel_vel, CpaReading::AlongTrack);
        assert!((p - math::atan(150.0f64 / 40.0)).abs() < 1e-12);
        assert!((a - math::atan(0.5f64)).abs() < 1e-12);
        // Diverging: the along-track reading uses the current distance.
        let d = alpha0_dynamic(150.0, &rel_pos, &-rel_vel, CpaReading::AlongTrack);
        assert!((d - math::atan(150.0 / rel_pos.norm())).abs() < 1e-12);
    }
}
