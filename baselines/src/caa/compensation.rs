//! Obstacle-velocity compensation of the extended vision cone, eqs. (5.1)–(5.10): the own
//! courses at barycenter speed U_b whose relative velocity runs along an edge, by the vector
//! identity of erratum E6 (or (5.7) as printed, to reproduce chapter 8), giving V_c of (5.12).

use colav_env::geometry::{cross, unit, wrap_angle, Vec2};
use colav_env::math;

use super::{Cone, Side, VisionCone, REL_SPEED_EPS};

/// One edge of the obstacle-velocity compensated extended vision cone, eq. (5.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompensatedEdge {
    /// Compensated course χ_dca⁽ʲ⁾ = ψ_α⁽ʲ⁾ + γ_ca⁽ʲ⁾ \[rad\], wrapped.
    pub course: f64,
    /// Compensation angle γ_ca⁽ʲ⁾ \[rad\] in [−π/2, π/2], eq. (5.4) with (5.9) (erratum E6).
    pub gamma_ca: f64,
    /// Speed u_α [m/s] along the edge in the obstacle's frame, eq. (5.1):
    /// U_b·e(χ) − v_o = u_α·e(ψ_α).
    pub u_alpha: f64,
    /// False when the edge cannot be realised at speed U_b: Assumption 5.1 (5.5) fails
    /// (‖v_o‖·|sin(χ_o − ψ_α)| > U_b, the asin argument was clamped) or u_α ≤ 0 (the
    /// obstacle outruns the barycenter along the edge). The course is still finite.
    pub avoidable: bool,
}

colav_env::named_enum! {
    ("policy.compensation", "compensation", serde);
    /// Which formula gives the compensation angle γ_ca of an edge.
    #[derive(Default)]
    pub enum Compensation {
        /// (5.4), the vector identity U_b·e(χ) = u_α·e(ψ_α) + v_o (erratum E6): correct, and what the
        /// thesis' chapter-9 experiments ran. The default.
        #[default]
        #[serde(rename = "identity_5_4")]
        #[strum(serialize = "identity_5_4")]
        Identity,
        /// (5.7) as printed: γ_ca = sgn(π − γ_vo)·asin(‖v_o‖ sin γ_vo / U_b) with γ_vo of
        /// (5.8) taken in [0, 2π) makes γ_ca = |asin(…)| ≥ 0, measured in the triangle of
        /// Figure 5.3 — away from the cone for edge 2, and (mirrored) for edge 1: every edge is
        /// pushed outwards, whatever side the obstacle moves to, so the cone only widens. The
        /// thesis' chapter-8 simulations ran this: it reproduces their overtaking case (a 44.7°
        /// port turn, ideal pass 296 m, > 250 m) and their stand-on case (55.8 m with the
        /// distance-only escalation), where (5.4) asks an 11.7° turn past the slower vessel.
        /// Use it only to reproduce those numbers.
        #[serde(rename = "as_printed_5_7")]
        #[strum(serialize = "as_printed_5_7")]
        AsPrinted,
    }
}

/// Velocity compensation of one edge, eqs. (5.1)–(5.10) by the vector identity of erratum E6:
/// find χ with U_b·e(χ) = u_α·e(ψ_α) + v_o and u_α > 0, i.e.
/// χ = ψ_α + asin(‖v_o‖·sin(χ_o − ψ_α)/U_b).
///
/// `psi_alpha` ψ_α⁽ʲ⁾ \[rad\] (an extended edge, (5.11c)); `v_o` obstacle velocity [m/s]
/// (its course χ_o replaces the heading by Assumption 5.1, (5.9)); `u_b` barycenter speed
/// U_b [m/s], (5.3). A static obstacle (v_o = 0) leaves the edge unchanged and is always
/// avoidable.
pub fn compensate_edge(psi_alpha: f64, v_o: &Vec2, u_b: f64) -> CompensatedEdge {
    compensate_edge_with(psi_alpha, v_o, u_b, Compensation::Identity, Side::Port)
}

/// [`compensate_edge`] with the compensation angle of `compensation`: (5.4) (erratum E6), or
/// (5.7) as printed for the edge of `side` (see [`Compensation`]). With (5.7) the edge is
/// in general not the course whose relative velocity runs along ψ_α; `u_alpha` is then
/// the along-edge component U_b·cos γ_ca − v_o·e(ψ_α) of that course.
pub fn compensate_edge_with(
    psi_alpha: f64,
    v_o: &Vec2,
    u_b: f64,
    compensation: Compensation,
    side: Side,
) -> CompensatedEdge {
    let psi_alpha = wrap_angle(psi_alpha);
    if v_o.norm() <= REL_SPEED_EPS {
        return CompensatedEdge {
            course: psi_alpha,
            gamma_ca: 0.0,
            u_alpha: u_b.max(0.0),
            avoidable: true,
        };
    }
    let u_b = u_b.max(0.0);
    let e = unit(psi_alpha);
    // ‖v_o‖ sin(χ_o − ψ_α) and ‖v_o‖ cos(χ_o − ψ_α), without forming χ_o.
    let v_perp = cross(&e, v_o);
    let v_along = e.dot(v_o);
    let assumption_5_1 = v_perp.abs() <= u_b;
    let arg = if assumption_5_1 {
        if u_b > 0.0 {
            v_perp / u_b
        } else {
            0.0
        }
    } else {
        v_perp.signum()
    };
    let identity = math::asin(arg.clamp(-1.0, 1.0));
    let gamma_ca = match (compensation, side) {
        (Compensation::Identity, _) => identity,
        // Away from the cone: counter-clockwise on the port edge, clockwise on starboard.
        (Compensation::AsPrinted, Side::Port) => -identity.abs(),
        (Compensation::AsPrinted, Side::Starboard) => identity.abs(),
    };
    let u_alpha = u_b * math::cos(gamma_ca) - v_along;
    CompensatedEdge {
        course: wrap_angle(psi_alpha + gamma_ca),
        gamma_ca,
        u_alpha,
        avoidable: assumption_5_1 && u_alpha > 0.0,
    }
}

/// The obstacle-velocity compensated extended vision cone V_c of (5.12), eq. (5.10) for
/// both edges: the own courses (at speed U_b) whose relative velocity lies in the extended
/// cone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompensatedCone {
    /// The extended vision cone it was built from.
    pub vision: VisionCone,
    /// Compensated port edge χ_dca⁽¹⁾.
    pub port: CompensatedEdge,
    /// Compensated starboard edge χ_dca⁽²⁾.
    pub starboard: CompensatedEdge,
    /// The arc of own courses from χ_dca⁽¹⁾ clockwise to χ_dca⁽²⁾.
    pub edges: Cone,
}

impl CompensatedCone {
    /// The placeholder of an obstacle out of range: an empty arc (width 0), which holds
    /// no course and which [`merge_cones`](super::merge_cones) leaves out.
    pub fn empty() -> Self {
        Self {
            vision: VisionCone::new(&Vec2::zeros(), &Vec2::new(1.0, 0.0), 0.0, 0.0),
            port: compensate_edge(0.0, &Vec2::zeros(), 1.0),
            starboard: compensate_edge(0.0, &Vec2::zeros(), 1.0),
            edges: Cone::from_port(0.0, 0.0),
        }
    }

    /// Whether the arc is empty (see [`empty`](Self::empty)).
    pub fn is_empty(&self) -> bool {
        !self.edges.is_full() && self.edges.width() == 0.0
    }

    /// Whether both edges are realisable (see [`CompensatedEdge::avoidable`]). When false
    /// the encounter is not avoidable by CAA at this speed and `edges` is only indicative.
    pub fn avoidable(&self) -> bool {
        self.port.avoidable && self.starboard.avoidable
    }

    /// Eq. (5.12a): whether own course `course` \[rad\] lies strictly inside V_c. For an
    /// avoidable cone this equals [`VisionCone::course_on_collision_course`] at speed U_b.
    pub fn contains(&self, course: f64) -> bool {
        self.edges.contains(course)
    }

    /// The compensated edge of `side`.
    pub fn edge(&self, side: Side) -> &CompensatedEdge {
        match side {
            Side::Port => &self.port,
            Side::Starboard => &self.starboard,
        }
    }
}

/// Compensates both edges of `vision` for obstacle velocity `v_o` [m/s] at barycenter
/// speed `u_b` [m/s], eq. (5.10) (erratum E6).
///
/// The compensated width is w + γ_ca⁽²⁾ − γ_ca⁽¹⁾. When ‖v_o‖ < U_b this is exact: seen
/// from the tip of v_o, which lies inside the circle of radius U_b, each ray hits that
/// circle once, in the same order, so the arc of courses is the image of the arc of edge
/// directions. When ‖v_o‖ ≥ U_b the set of collision courses can split, and the flags say
/// so.
pub fn compensate(vision: &VisionCone, v_o: &Vec2, u_b: f64) -> CompensatedCone {
    compensate_with(vision, v_o, u_b, Compensation::Identity)
}

/// [`compensate`] with the compensation angle of `compensation` (see [`Compensation`]).
pub fn compensate_with(
    vision: &VisionCone,
    v_o: &Vec2,
    u_b: f64,
    compensation: Compensation,
) -> CompensatedCone {
    let port = compensate_edge_with(vision.edges.port(), v_o, u_b, compensation, Side::Port);
    let starboard = compensate_edge_with(
        vision.edges.starboard(),
        v_o,
        u_b,
        compensation,
        Side::Starboard,
    );
    let width = vision.edges.width() + starboard.gamma_ca - port.gamma_ca;
    CompensatedCone {
        vision: *vision,
        port,
        starboard,
        edges: Cone::from_port(port.course, width),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::caa::tests::random_vec;
    use crate::caa::THESIS_ALPHA0;
    use colav_env::geometry::angle_of;
    use rand::Rng;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};

    #[test]
    fn compensated_edge_satisfies_the_vector_identity() {
        let mut rng = colav_env::episode_rng(2, 0, 0);
        let mut checked = 0;
        for _ in 0..5000 {
            let psi = rng.random_range(-PI..PI);
            let u_b = rng.random_range(0.5..9.0);
            let v_o = random_vec(&mut rng, 8.0);
            let e = compensate_edge(psi, &v_o, u_b);
            assert!(e.course.is_finite() && e.gamma_ca.is_finite() && e.u_alpha.is_finite());
            let w = unit(e.course) * u_b - v_o;
            let perp = cross(&unit(psi), &v_o).abs();
            if perp > u_b {
                assert!(!e.avoidable, "Assumption 5.1 fails but flagged avoidable");
                continue;
            }
            if v_o.norm() < u_b {
                assert!(e.avoidable, "a slower obstacle is always avoidable");
            }
            if e.avoidable {
                // Parallel to e(ψ_α) with a positive coefficient u_α.
                assert!(cross(&w, &unit(psi)).abs() < 1e-9, "{w:?} vs {psi}");
                assert!(w.dot(&unit(psi)) > 0.0);
                assert!((w.dot(&unit(psi)) - e.u_alpha).abs() < 1e-9);
                checked += 1;
            }
        }
        assert!(checked > 2000);
        // A static obstacle leaves the edge alone.
        let e = compensate_edge(0.3, &Vec2::zeros(), 5.0);
        assert_eq!(
            (e.course, e.gamma_ca, e.u_alpha, e.avoidable),
            (0.3, 0.0, 5.0, true)
        );
    }

    #[test]
    fn assumption_5_1_failure_is_flagged_and_finite() {
        // Edge north, obstacle 8 m/s east, own speed 5 m/s: ‖v_o‖|sin| = 8 > 5.
        let e = compensate_edge(0.0, &Vec2::new(0.0, 8.0), 5.0);
        assert!(!e.avoidable);
        assert_eq!(e.gamma_ca, FRAC_PI_2);
        assert!(e.course.is_finite() && e.u_alpha.is_finite());
        // Zero own speed against a moving obstacle: clamped, flagged, finite.
        let e = compensate_edge(1.0, &Vec2::new(3.0, -1.0), 0.0);
        assert!(!e.avoidable && e.course.is_finite() && e.u_alpha.is_finite());
        // Obstacle outrunning along the edge (u_α ≤ 0) though |sin| is small.
        let e = compensate_edge(0.0, &Vec2::new(8.0, 1.0), 5.0);
        assert!(!e.avoidable && e.u_alpha < 0.0);
        let cone = VisionCone::new(&Vec2::zeros(), &Vec2::new(300.0, 0.0), 30.0, 0.3);
        let cc = compensate(&cone, &Vec2::new(0.0, 8.0), 5.0);
        assert!(!cc.avoidable());
        assert!(cc.edges.port().is_finite() && cc.edges.width().is_finite());
    }

    #[test]
    fn compensated_cone_is_the_set_of_collision_courses() {
        // For ‖v_o‖ < U_b: χ ∈ V_c ⇔ U_b e(χ) − v_o points into the extended cone.
        let mut rng = colav_env::episode_rng(3, 0, 0);
        let mut inside = 0;
        for _ in 0..300 {
            let p_o = random_vec(&mut rng, 800.0);
            let u_b = rng.random_range(1.0..8.0);
            let v_o = unit(rng.random_range(-PI..PI)) * rng.random_range(0.0..0.95 * u_b);
            let vc = VisionCone::new(&Vec2::zeros(), &p_o, rng.random_range(5.0..300.0), 0.4);
            let cc = compensate(&vc, &v_o, u_b);
            assert!(cc.avoidable());
            for k in 0..720 {
                let chi = -PI + (k as f64 + 0.5) * TAU / 720.0;
                let rel = unit(chi) * u_b - v_o;
                let rel_angle = angle_of(&rel);
                // Skip courses within 1e-7 rad of an edge, where rounding decides.
                let near_edge = [vc.edges.port(), vc.edges.starboard()]
                    .iter()
                    .any(|&e| wrap_angle(rel_angle - e).abs() < 1e-7);
                if near_edge {
                    continue;
                }
                let expected = vc.contains_relative_velocity(rel_angle);
                assert_eq!(cc.contains(chi), expected, "chi {chi}");
                assert_eq!(vc.course_on_collision_course(chi, u_b, &v_o), expected);
                inside += usize::from(expected);
            }
        }
        assert!(inside > 1000);
    }

    #[test]
    fn head_on_compensation_keeps_the_cone_symmetric_and_crossing_shifts_it() {
        // Obstacle 300 m north coming south at 3 m/s: compensation is symmetric.
        let vc = VisionCone::new(&Vec2::zeros(), &Vec2::new(300.0, 0.0), 30.0, THESIS_ALPHA0);
        let cc = compensate(&vc, &Vec2::new(-3.0, 0.0), 5.0);
        assert!((cc.port.course + cc.starboard.course).abs() < 1e-12);
        // An oncoming obstacle widens the cone: the closing speed must be cancelled.
        assert!(cc.starboard.course > vc.edges.starboard());
        assert!(cc.edges.width() > vc.edges.width());
        // Crossing from starboard (moving west): both edges shift to port.
        let cc = compensate(&vc, &Vec2::new(0.0, -3.0), 5.0);
        assert!(cc.port.gamma_ca < 0.0 && cc.starboard.gamma_ca < 0.0);
    }
}
