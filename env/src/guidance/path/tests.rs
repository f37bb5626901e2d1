//! Closed-form and continuity tests of the paths, the route and LOS.

use super::*;
use crate::error::ConfigError;
use crate::geometry::{angle_of, cross, rotate, rotate_into, unit, wrap_angle};
use crate::math;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

fn circle_params(r_c: f64) -> PathParams {
    PathParams {
        r_c,
        ..PathParams::default()
    }
}

/// Sweeps θ over `[from, to]` in steps `h`, calling `step(path, θ)` to get each path
/// point, and returns the largest position [m] and angle [rad] change between steps.
fn sweep(
    path: &mut ReferencePath,
    from: f64,
    to: f64,
    h: f64,
    mut step: impl FnMut(&mut ReferencePath, f64) -> PathPoint,
) -> (f64, f64) {
    let mut prev = step(path, from);
    let (mut max_dp, mut max_dg) = (0.0_f64, 0.0_f64);
    let n = ((to - from) / h).round() as usize;
    for k in 1..=n {
        let pp = step(path, from + k as f64 * h);
        max_dp = max_dp.max((pp.p - prev.p).norm());
        max_dg = max_dg.max(wrap_angle(pp.gamma - prev.gamma).abs());
        prev = pp;
    }
    (max_dp, max_dg)
}

#[test]
fn straight_leg_is_origin_plus_arc_length_and_errors_are_the_path_frame_offset() {
    let origin = Vec2::new(10.0, -20.0);
    let gamma = 2.4;
    let leg = Leg::straight(origin, gamma, 5.0);
    let pp = leg.point(42.0);
    assert!((pp.p - (origin + unit(gamma) * 37.0)).norm() < 1e-12);
    assert_eq!((pp.gamma, pp.kappa), (gamma, 0.0));
    let (a, c) = (-3.5, 7.25);
    let p_b = pp.p + rotate(gamma, &Vec2::new(a, c));
    let err = path_errors(&pp, &p_b);
    assert!(
        (err.x - a).abs() < 1e-12 && (err.y - c).abs() < 1e-12,
        "{err:?}"
    );
}

#[test]
fn circle_is_at_radius_with_signed_curvature_and_tangent_arc_length() {
    let from = PathPoint {
        p: Vec2::new(100.0, 30.0),
        gamma: 0.3,
        kappa: 0.0,
    };
    for (gamma_new, dir) in [(1.8, 1.0), (-1.2, -1.0)] {
        for (r_c, f_c) in [(50.0, 1.0 / 50.0), (125.0, 0.01)] {
            let leg = Leg::enter_circle(&from, 7.0, gamma_new, r_c, f_c);
            let Leg::Circle {
                centre, theta_exit, ..
            } = leg
            else {
                panic!("expected a circle")
            };
            assert!((theta_exit - (7.0 + 1.5 / f_c)).abs() < 1e-9);
            // (6.58): the centre is abeam, on the side of the turn.
            assert!(
                (rotate_into(from.gamma, &(centre - from.p)) - Vec2::new(0.0, dir * r_c)).norm()
                    < 1e-9
            );
            let start = leg.point(7.0);
            assert!((start.p - from.p).norm() < 1e-9 && (start.gamma - from.gamma).abs() < 1e-12);
            let h = 1e-4;
            for k in 0..40 {
                let theta = 7.0 + (theta_exit - 7.0 - h) * k as f64 / 40.0;
                let pp = leg.point(theta);
                assert!(leg.turning_at(theta + h));
                assert!(((pp.p - centre).norm() - r_c).abs() < 1e-9);
                assert_eq!(pp.kappa, dir / r_c);
                let d = (leg.point(theta + h).p - leg.point(theta - h).p) / (2.0 * h);
                let t = unit(pp.gamma);
                assert!(cross(&d, &t).abs() < 1e-6, "not tangent at θ={theta}");
                assert!((d.dot(&t) - r_c * f_c).abs() < 1e-6, "speed {}", d.norm());
            }
        }
    }
}

#[test]
fn retarget_by_90_degrees_turns_continuously_and_exits_at_the_target() {
    let params = circle_params(50.0);
    let mut path = ReferencePath::new_straight(Vec2::zeros(), 0.0, 0.0);
    let mut turning = path;
    turning.retarget(100.0, FRAC_PI_2, &params);
    assert!(turning.is_turning(100.0) && turning.point(150.0).kappa == 1.0 / 50.0);
    let h = 0.01;
    let mut started = false;
    let (dp, dg) = sweep(&mut path, 0.0, 400.0, h, |path, theta| {
        if !started && theta >= 100.0 - 1e-9 {
            path.retarget(theta, FRAC_PI_2, &params);
            started = true;
        }
        path.update(theta)
    });
    println!("90° retarget: max position step {dp:.6} m, max angle step {dg:.2e} rad");
    assert!(dp <= 0.011, "position jump {dp}");
    assert!(
        dg <= h * params.circle_frequency() + 1e-12,
        "angle jump {dg}"
    );
    // The quarter circle ends at the exact tangent point, then runs east.
    let Leg::Straight {
        origin,
        gamma,
        theta0,
        ..
    } = path.leg()
    else {
        panic!("the turn did not end")
    };
    assert!((gamma - FRAC_PI_2).abs() <= params.eps_c);
    assert!(
        (origin - Vec2::new(150.0, 50.0)).norm() < 1e-9,
        "{origin:?}"
    );
    assert!((theta0 - (100.0 + 50.0 * FRAC_PI_2)).abs() < 1e-9);
}

#[test]
fn retarget_with_a_drifting_target_and_a_reversal_stays_continuous() {
    let params = circle_params(40.0);
    let mut path = ReferencePath::new_straight(Vec2::new(5.0, 5.0), -0.5, 0.0);
    let h = 0.01;
    // An avoidance angle growing while the circle turns (6.3.3), then flipping to port.
    let (dp, dg) = sweep(&mut path, 0.0, 300.0, h, |path, theta| {
        let target = if theta < 150.0 {
            0.2 + 0.004 * theta
        } else {
            -1.5
        };
        if theta >= 20.0 {
            path.retarget(theta, target, &params);
        }
        path.update(theta)
    });
    println!("drifting target + reversal: max position step {dp:.6} m, angle step {dg:.2e} rad");
    assert!(dp <= 1.1 * h, "position jump {dp}");
    // Only the circle's own turning and the ε_c snaps can change the angle.
    assert!(dg <= params.eps_c + h / 40.0 + 1e-12, "angle jump {dg}");
    assert!((path.point(300.0).gamma - -1.5).abs() <= params.eps_c);
}

#[test]
fn small_changes_and_disabled_circles_jump_to_a_straight_from_the_path_point() {
    let params = circle_params(50.0);
    let mut path = ReferencePath::new_straight(Vec2::zeros(), 1.0, 0.0);
    let before = path.point(30.0);
    path.retarget(30.0, 1.0 + 0.5 * params.eps_c, &params);
    assert!(matches!(path.leg(), Leg::Straight { .. }));
    assert!((path.point(30.0).p - before.p).norm() < 1e-12);
    let no_circles = circle_params(0.0);
    path.retarget(30.0, -2.0, &no_circles);
    let pp = path.point(30.0);
    assert!(matches!(path.leg(), Leg::Straight { .. }) && pp.gamma == -2.0);
    assert!((pp.p - before.p).norm() < 1e-12);
}

#[test]
fn a_saved_leg_restores_the_original_path_at_the_grown_theta() {
    let params = circle_params(50.0);
    let route = WaypointRoute::new(vec![Vec2::zeros(), Vec2::new(1000.0, 0.0)]).unwrap();
    let mut path = route.initial_path();
    let saved = path.leg();
    path.retarget(100.0, 0.7, &params);
    path.update(180.0);
    path.set_leg(saved);
    assert!((path.point(180.0).p - Vec2::new(180.0, 0.0)).norm() < 1e-12);
}

/// Drives a route by advancing θ with the barycenter placed on the path; returns the
/// (θ, waypoint index) of each switch, the max steps and the final θ.
fn drive(
    route: &mut WaypointRoute,
    params: &PathParams,
    h: f64,
) -> (Vec<(f64, usize)>, f64, f64, f64) {
    let mut path = route.initial_path();
    let mut prev = path.point(0.0);
    let mut switches = Vec::new();
    let (mut dp, mut dg) = (0.0_f64, 0.0_f64);
    let mut theta = 0.0;
    while !route.finished() {
        theta += h;
        assert!(theta < 1e5, "the route never finished");
        let p_b = path.point(theta).p;
        let next = route.next_index();
        let pp = route.update(&mut path, theta, &p_b, params);
        if route.next_index() != next {
            switches.push((theta, next));
        }
        dp = dp.max((pp.p - prev.p).norm());
        dg = dg.max(wrap_angle(pp.gamma - prev.gamma).abs());
        prev = pp;
    }
    (switches, dp, dg, theta)
}

#[test]
fn a_route_with_right_angle_corners_switches_in_order_and_finishes() {
    let params = circle_params(50.0);
    // North, east, north, east: starboard, port, starboard turns.
    let wps = [
        (0.0, 0.0),
        (400.0, 0.0),
        (400.0, 400.0),
        (800.0, 400.0),
        (800.0, 800.0),
    ];
    let wps: Vec<Vec2> = wps.iter().map(|&(n, e)| Vec2::new(n, e)).collect();
    let mut route = WaypointRoute::new(wps.clone()).unwrap();
    let h = 0.01;
    let (switches, dp, dg, theta_end) = drive(&mut route, &params, h);
    println!("route: max position step {dp:.6} m, max angle step {dg:.2e} rad");
    assert_eq!(
        switches.iter().map(|s| s.1).collect::<Vec<_>>(),
        vec![1, 2, 3]
    );
    assert!(dp <= 1.1 * h, "position jump {dp}");
    assert!(dg <= params.eps_c, "angle jump {dg}");
    // Each switch comes r_c·tan(45°) = 50 m of arc length before the corner, and each
    // quarter circle saves 2·50 − 50·π/2 of length over the corner.
    let leg = 400.0;
    for (k, &(theta, _)) in switches.iter().enumerate() {
        let expected = (k + 1) as f64 * leg - 50.0 - k as f64 * (100.0 - 25.0 * PI);
        assert!(
            (theta - expected).abs() < 0.05,
            "switch {k} at θ={theta}, expected {expected}"
        );
    }
    let total = 4.0 * leg - 3.0 * (100.0 - 25.0 * PI);
    assert!(
        (theta_end - total).abs() < 0.1,
        "finished at θ={theta_end}, expected {total}"
    );
    assert!(route.finished() && route.next_index() == 4);
    route.reset();
    assert!(!route.finished() && route.next_index() == 1 && route.leg_start() == wps[0]);
}

#[test]
fn a_late_switch_still_ends_the_turn_on_the_line_to_the_next_waypoint() {
    // A fixed switching distance below the tangent distance: the circle overshoots the
    // next leg's line, and the continuously re-aimed target brings it to the waypoint.
    let params = PathParams {
        r_c: 50.0,
        r_switch: Some(10.0),
        ..PathParams::default()
    };
    let wps = vec![
        Vec2::zeros(),
        Vec2::new(300.0, 0.0),
        Vec2::new(300.0, 600.0),
        Vec2::new(0.0, 600.0),
    ];
    let mut route = WaypointRoute::new(wps.clone()).unwrap();
    let mut path = route.initial_path();
    let mut theta = 0.0;
    for (next, aim_at) in [(2, wps[2]), (3, wps[3])] {
        while route.next_index() < next || path.is_turning(theta) {
            theta += 0.05;
            let p_b = path.point(theta).p;
            route.update(&mut path, theta, &p_b, &params);
        }
        let Leg::Straight { origin, gamma, .. } = path.leg() else {
            panic!("still turning")
        };
        let aim = angle_of(&(aim_at - origin));
        assert!(
            wrap_angle(gamma - aim).abs() < 1e-3,
            "γ = {gamma}, aim = {aim}"
        );
        // The turn at waypoint 1 went beyond 90° (its circle crosses the next leg).
        if next == 2 {
            assert!(gamma > FRAC_PI_2 + 0.01, "γ = {gamma}");
        }
    }
}

#[test]
fn rejoin_aims_the_path_at_the_next_waypoint() {
    let params = circle_params(60.0);
    let mut route = WaypointRoute::new(vec![Vec2::zeros(), Vec2::new(1000.0, 0.0)]).unwrap();
    // Left by an avoidance line heading 60° to starboard (suggestion 2's situation).
    let mut path = ReferencePath::new_straight(Vec2::new(200.0, 0.0), PI / 3.0, 200.0);
    route.rejoin(&mut path, 300.0, &params);
    assert!(path.is_turning(300.0) && path.point(301.0).kappa < 0.0);
    let mut theta = 300.0;
    while path.is_turning(theta) {
        theta += 0.05;
        let p_b = path.point(theta).p;
        route.update(&mut path, theta, &p_b, &params);
    }
    let Leg::Straight { origin, gamma, .. } = path.leg() else {
        unreachable!()
    };
    let aim = angle_of(&(Vec2::new(1000.0, 0.0) - origin));
    assert!(
        wrap_angle(gamma - aim).abs() < 1e-3,
        "γ = {gamma}, aim = {aim}"
    );
}

#[test]
fn route_validation_names_the_bad_waypoint() {
    let e = WaypointRoute::new(vec![Vec2::zeros()]).unwrap_err();
    assert!(e.to_string().contains("waypoints.len"), "{e}");
    let e = WaypointRoute::new(vec![
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        Vec2::new(f64::NAN, 3.0),
    ])
    .unwrap_err();
    assert!(matches!(e, ConfigError::NonFinite { .. }));
    assert!(e.to_string().contains("waypoints[2].north"), "{e}");
    let e = WaypointRoute::new(vec![
        Vec2::zeros(),
        Vec2::new(5.0, 5.0),
        Vec2::new(5.0, 5.0),
    ])
    .unwrap_err();
    assert!(e.to_string().contains("waypoints[1], waypoints[2]"), "{e}");
    assert!(WaypointRoute::new(vec![Vec2::zeros(), Vec2::new(0.0, 1.0)]).is_ok());
}

#[test]
fn path_params_validation_names_the_field() {
    assert!(PathParams::default().validate().is_ok());
    let bad = PathParams {
        r_c: -1.0,
        ..PathParams::default()
    };
    assert!(bad.validate().unwrap_err().to_string().contains("path.r_c"));
    let bad = PathParams {
        f_c: Some(0.0),
        ..PathParams::default()
    };
    assert!(bad.validate().unwrap_err().to_string().contains("path.f_c"));
    assert_eq!(PathParams::default().circle_frequency(), 1.0 / 125.0);
}

#[test]
fn los_follows_the_path_angle_and_is_bounded_by_a_right_angle() {
    let pp = PathPoint {
        p: Vec2::new(3.0, 4.0),
        gamma: 3.0,
        kappa: 0.0,
    };
    let mu = 1.0e4;
    assert_eq!(los_course(&pp, &Vec2::new(25.0, 0.0), mu), 3.0);
    assert!((lookahead(&Vec2::zeros(), mu) - 100.0).abs() < 1e-12);
    // Far to starboard: steer towards port. Since Δ of (6.34) contains y², the LOS
    // angle atan(y/Δ) is below π/4 in magnitude (well inside the ∓π/2 of plain LOS) and
    // tends to it as |y| → ∞.
    for (y, side) in [(1.0e6, -1.0), (-1.0e6, 1.0)] {
        let chi = los_course(&pp, &Vec2::new(0.0, y), mu);
        assert!(chi > -PI && chi <= PI, "not wrapped: {chi}");
        let rel = wrap_angle(chi - pp.gamma);
        assert!(rel * side > 0.0 && rel.abs() < FRAC_PI_4, "{rel}");
        assert!((rel.abs() - FRAC_PI_4).abs() < 1e-3, "{rel}");
    }
    // A point 100 m to starboard at Δ = 100√2 m: atan(1/√2).
    let rel = wrap_angle(los_course(&pp, &Vec2::new(0.0, 100.0), mu) - pp.gamma);
    assert!((rel + math::atan(1.0 / 2.0_f64.sqrt())).abs() < 1e-12);
}

#[test]
fn theta_dot_is_the_along_speed_at_zero_along_error() {
    let v1 = unit(0.4) * 5.0;
    let v2 = unit(-0.2) * 4.0;
    let gamma = 0.1;
    let mean = 0.5 * (along_speed(&v1, gamma) + along_speed(&v2, gamma));
    let expected = 0.5 * (5.0 * math::cos(0.3_f64) + 4.0 * math::cos(0.3_f64));
    assert!((mean - expected).abs() < 1e-12);
    assert_eq!(theta_dot(mean, 0.0, 1.0), mean);
    // Ahead of the path point, θ speeds up, by at most k_θ.
    let faster = theta_dot(mean, 50.0, 2.0);
    assert!(faster > mean && faster < mean + 2.0);
    assert!((f_theta(1.0) - 1.0 / 2.0_f64.sqrt()).abs() < 1e-15);
}
