//! Where the thesis' CAA has no answer: the arc of collision courses when Assumption 5.1
//! fails and (5.10) has no solution (erratum E6), and the course that passes farthest when no
//! course is free at all (a full cone). Neither is in the thesis.

use std::f64::consts::TAU;

use colav_env::geometry::{angle_of, cpa, unit, wrap_angle, Vec2};

use super::{clockwise_offset, Cone, VisionCone};

/// The own courses (at speed `u_b` [m/s]) on collision course with an obstacle of velocity
/// `v_o` [m/s]: the fallback of the baseline when Assumption 5.1 fails (‖v_o‖ > U_b, erratum E6),
/// where (5.10) has no solution. The result is the arc of collision courses that contains
/// `course` \[rad\] if `course` is one, else the widest arc; an empty arc (width 0) when no
/// course collides. For a faster vessel coming up from astern the arc is centred on its
/// track, and its edges lead across it.
///
/// Closed form: own velocity U_b·e(χ) is a collision course when U_b·e(χ) − v_o points
/// into the extended cone, i.e. when the point U_b·e(χ) of the speed circle lies in the
/// cone translated to the tip of v_o. The arcs of such courses can only begin or end where
/// an edge ray v_o + t·e(ψ⁽ʲ⁾), t > 0, crosses the circle ‖x‖ = U_b:
/// t² + 2t(v_o·e) + ‖v_o‖² − U_b² = 0, at most two crossings per edge (a tangent ray
/// touches without crossing and bounds nothing). Each arc between consecutive crossings
/// is classified by its midpoint with [`VisionCone::course_on_collision_course`], the
/// predicate the rest of the baseline uses, so the arcs are exact and no arc, however
/// narrow, is missed; neighbouring colliding arcs (split by a crossing that changes
/// nothing, as on the coinciding edges of a full cone) are merged.
pub fn collision_courses(vision: &VisionCone, v_o: &Vec2, u_b: f64, course: f64) -> Cone {
    let hit = |offset: f64| vision.course_on_collision_course(course + offset, u_b, v_o);
    // Crossings, as clockwise offsets from `course` in [0, 2π).
    let mut bounds = [0.0f64; 4];
    let mut n = 0;
    let c = v_o.norm_squared() - u_b * u_b;
    for edge in [vision.edges.port(), vision.edges.starboard()] {
        let e = unit(edge);
        let b = v_o.dot(&e);
        let disc = b * b - c;
        if disc <= 0.0 {
            continue;
        }
        let root = disc.sqrt();
        for t in [-b - root, -b + root] {
            if t > 0.0 {
                bounds[n] = clockwise_offset(course, angle_of(&(v_o + e * t)));
                n += 1;
            }
        }
    }
    if n == 0 {
        // The circle lies wholly inside or wholly outside the translated cone.
        return if hit(0.0) {
            Cone::from_port(0.0, TAU)
        } else {
            Cone::from_port(course, 0.0)
        };
    }
    let bounds = &mut bounds[..n];
    bounds.sort_by(f64::total_cmp);
    // Arc k runs clockwise from bounds[k] to the next crossing; the last one wraps past
    // 2π and ends at the offset of `course` + 2π.
    let arc = |k: usize| {
        let lo = bounds[k];
        let hi = if k + 1 < n {
            bounds[k + 1]
        } else {
            bounds[0] + TAU
        };
        (lo, hi)
    };
    // Each arc classified once by its midpoint: `None` for zero width (a repeated
    // crossing), else whether it collides.
    let mut state = [None; 4];
    for (k, st) in state[..n].iter_mut().enumerate() {
        let (lo, hi) = arc(k);
        *st = (hi > lo).then(|| hit(0.5 * (lo + hi)));
    }
    let Some(start) = (0..n).find(|&k| state[k] == Some(false)) else {
        // No free course at all (the circle lies in the cone, crossings notwithstanding).
        return Cone::from_port(0.0, TAU);
    };
    // Collision arcs, merged across crossings that do not change membership (the edges of
    // a full cone, a ray through the circle's rim): walk once round from the free arc,
    // collecting runs of colliding arcs as (lo, hi) clockwise offsets from `course` [rad],
    // lifted by 2π after the wrap so they increase; zero-width arcs continue the run they
    // sit in.
    let mut own: Option<(f64, f64)> = None;
    let mut widest: Option<(f64, f64)> = None;
    let mut run: Option<(f64, f64)> = None;
    for i in 1..=n {
        let k = (start + i) % n;
        let (mut lo, mut hi) = arc(k);
        if k <= start {
            lo += TAU;
            hi += TAU;
        }
        if i < n && state[k] != Some(false) {
            if state[k] == Some(true) || run.is_some() {
                run = Some(run.map_or((lo, hi), |(l, _)| (l, hi)));
            }
            continue;
        }
        if let Some((l, h)) = run.take() {
            // `course` (offset 0) appears as 2π on the lifted walk.
            if l <= TAU && TAU <= h {
                own = Some((l, h));
            }
            if widest.is_none_or(|(wl, wh)| h - l > wh - wl) {
                widest = Some((l, h));
            }
        }
    }
    let chosen = if hit(0.0) { own.or(widest) } else { widest };
    match chosen {
        Some((lo, hi)) => Cone::from_port(course + lo, hi - lo),
        None => Cone::from_port(course, 0.0),
    }
}

/// Half the courses [`best_passing_course`] scans on each side of the current course,
/// one per degree: ±1°, ±2°, …, ±180°.
const PASSING_SCAN_DEG: usize = 180;

/// A course farther from the current one replaces a nearer candidate in
/// [`best_passing_course`] only when it passes at least this much farther [m].
const PASSING_TIE: f64 = 1.0;

/// The way out when no course is free (a full cone: every course at speed `u_b` [m/s] is
/// a collision course, e.g. a faster vessel from astern seen with the critical safety
/// angle): the own course \[rad\] that maximises the smallest predicted passing distance —
/// the distance at CPA of both moving at constant velocity, minus the inflated radius —
/// over `obstacles` (position \[m\], velocity [m/s], inflated radius \[m\]) seen from the
/// barycenter at `p_b` \[m\]. Courses are tried outwards from `course` \[rad\], the current
/// one, a degree at a time on alternate sides, and a farther course wins only by at least
/// `PASSING_TIE`, so equal options resolve to the smallest turn. Not in the thesis,
/// whose CAA has no answer when Assumption 5.1 fails (erratum E6): a full cone has no edge, and
/// any fixed edge (north, say) would steer one absolute course whatever the geometry.
///
/// A scan, because over several obstacles the passing distance is not unimodal in χ; the
/// case is rare and 361 CPA evaluations per obstacle are cheap.
pub fn best_passing_course(
    p_b: &Vec2,
    u_b: f64,
    course: f64,
    obstacles: &[(Vec2, Vec2, f64)],
) -> f64 {
    let passing = |chi: f64| {
        let v_b = unit(chi) * u_b;
        obstacles
            .iter()
            .map(|(p_o, v_o, r)| cpa(&(p_o - p_b), &(v_o - v_b)).dcpa - r)
            .fold(f64::INFINITY, f64::min)
    };
    let mut best = (course, passing(course));
    for k in 1..=PASSING_SCAN_DEG {
        let step = (k as f64).to_radians();
        for chi in [course + step, course - step] {
            let d = passing(chi);
            if d > best.1 + PASSING_TIE {
                best = (wrap_angle(chi), d);
            }
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::caa::tests::random_vec;
    use crate::caa::{Side, THESIS_ALPHA0};
    use colav_env::math;
    use rand::Rng;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// The arcs of collision courses by brute force: the predicate on a 0.01° grid.
    fn scanned_arcs(vision: &VisionCone, v_o: &Vec2, u_b: f64) -> Vec<(f64, f64)> {
        const N: usize = 36_000;
        let step = TAU / N as f64;
        let hit = |k: usize| vision.course_on_collision_course(k as f64 * step, u_b, v_o);
        let Some(free) = (0..N).find(|&k| !hit(k)) else {
            return vec![(0.0, TAU)];
        };
        let mut arcs = Vec::new();
        let mut start = None;
        for i in 1..=N {
            let k = free + i;
            match (hit(k % N), start) {
                (true, None) => start = Some(k),
                (false, Some(s)) => {
                    arcs.push((s as f64 * step, (k - s) as f64 * step));
                    start = None;
                }
                _ => {}
            }
        }
        arcs
    }

    #[test]
    fn collision_courses_match_a_fine_scan_of_the_predicate() {
        let mut rng = colav_env::episode_rng(11, 0, 0);
        let mut split = 0;
        for k in 0..400 {
            // Every 4th case with the barycenter inside the inflated circle (a cone wider
            // than π), every 10th with α₀ = π/2 (full cones then).
            let p_o = random_vec(&mut rng, if k % 4 == 0 { 60.0 } else { 600.0 });
            let radius = rng.random_range(10.0..60.0);
            let alpha0 = if k % 10 == 0 {
                FRAC_PI_2
            } else {
                THESIS_ALPHA0
            };
            let vision = VisionCone::new(&Vec2::zeros(), &p_o, radius, alpha0);
            let u_b = rng.random_range(2.0..6.0);
            let v_o = unit(rng.random_range(-PI..PI)) * rng.random_range(0.0..12.0);
            let course = rng.random_range(-PI..PI);
            let got = collision_courses(&vision, &v_o, u_b, course);
            let arcs = scanned_arcs(&vision, &v_o, u_b);
            split += usize::from(arcs.len() > 1);
            let tol = 2e-4; // the scan's grid, 0.01°, plus rounding
            if arcs.is_empty() {
                assert_eq!(got.width(), 0.0);
                continue;
            }
            if arcs.len() == 1 && arcs[0].1 >= TAU - tol {
                assert!(got.width() >= TAU - tol, "{got:?}");
                continue;
            }
            // The arc returned is one of the scanned arcs: the one holding `course` when
            // that collides, else the widest.
            let on = |a: &(f64, f64)| clockwise_offset(a.0, course) < a.1;
            let expected = if vision.course_on_collision_course(course, u_b, &v_o) {
                arcs.iter().find(|a| on(a)).copied()
            } else {
                arcs.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1))
            }
            .expect("an arc");
            assert!(
                (got.width() - expected.1).abs() < tol
                    && wrap_angle(got.port() - expected.0).abs() < tol,
                "{got:?} vs scanned {expected:?} of {arcs:?}"
            );
        }
        assert!(
            split > 0,
            "the sample should include split sets of collision courses"
        );
    }

    #[test]
    fn collision_courses_of_a_faster_vessel_from_astern_lead_across_its_track() {
        // Own ship north at 5 m/s; a 7 m/s vessel 300 m astern on the same course.
        let vision = VisionCone::new(&Vec2::zeros(), &Vec2::new(-300.0, 0.0), 30.0, THESIS_ALPHA0);
        let v_o = Vec2::new(7.0, 0.0);
        let arc = collision_courses(&vision, &v_o, 5.0, 0.0);
        assert!(arc.contains(0.0), "holding course is a collision course");
        for side in [Side::Port, Side::Starboard] {
            let edge = arc.edge(side);
            let out = edge + if side == Side::Port { -0.003 } else { 0.003 };
            assert!(
                !vision.course_on_collision_course(out, 5.0, &v_o),
                "{side:?} edge leads out"
            );
            assert!(vision.course_on_collision_course(edge - (out - edge), 5.0, &v_o));
        }
        // A vessel that is not closing gives no collision course at all.
        let far = VisionCone::new(&Vec2::zeros(), &Vec2::new(-300.0, 0.0), 30.0, THESIS_ALPHA0);
        assert_eq!(
            collision_courses(&far, &Vec2::new(-7.0, 0.0), 5.0, 0.0).width(),
            0.0
        );
    }

    /// A faster vessel (speed w) dead astern at distance d, own speed u: the passing
    /// distance of own course χ is d·u·|sin χ| / ‖(w − u cos χ, −u sin χ)‖, maximal at
    /// cos χ = u/w (set the derivative of its square to zero: wu·c² − (w² + u²)·c + wu = 0).
    #[test]
    fn best_passing_course_from_astern_is_acos_of_the_speed_ratio() {
        for (u, w, d) in [(5.0, 6.5, 300.0), (5.0, 5.5, 200.0), (3.0, 7.0, 500.0)] {
            let p_b = Vec2::new(0.0, 0.0);
            let obstacles = [(Vec2::new(-d, 0.0), Vec2::new(w, 0.0), 30.0)];
            let chi = best_passing_course(&p_b, u, 0.0, &obstacles);
            let expected = math::acos(u / w);
            let passing = |c: f64| {
                d * u * math::sin(c).abs() / (w * w + u * u - 2.0 * w * u * math::cos(c)).sqrt()
            };
            // Within the tie tolerance of the optimum, and on the flat top of it.
            assert!(passing(chi) >= passing(expected) - PASSING_TIE - 1e-9);
            assert!(
                (chi.abs() - expected).abs() < 5f64.to_radians(),
                "u={u} w={w}: {} deg, expected ±{} deg",
                chi.to_degrees(),
                expected.to_degrees()
            );
        }
    }

    /// Rotating the whole geometry rotates the chosen course (nothing refers to north).
    #[test]
    fn best_passing_course_turns_with_the_geometry() {
        let base = [(Vec2::new(-250.0, 40.0), Vec2::new(6.0, 0.5), 25.0)];
        let chi0 = best_passing_course(&Vec2::new(0.0, 0.0), 5.0, 0.2, &base);
        for k in 1..12 {
            let a = 0.5 * f64::from(k);
            let rot = |v: &Vec2| {
                Vec2::new(
                    v.x * math::cos(a) - v.y * math::sin(a),
                    v.x * math::sin(a) + v.y * math::cos(a),
                )
            };
            let turned = [(rot(&base[0].0), rot(&base[0].1), 25.0)];
            let chi = best_passing_course(&Vec2::new(0.0, 0.0), 5.0, 0.2 + a, &turned);
            assert!(
                wrap_angle(chi - chi0 - a).abs() < 1e-9,
                "rotation {a}: {chi} vs {chi0}"
            );
        }
    }
}
