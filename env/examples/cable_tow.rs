//! The default sweep cable towed broadside at a steady speed by two hulls 40 m apart:
//! prints the end tensions, the tow force per hull and the cable's depth and swept width,
//! the figures behind the cable defaults (`cargo run --release -p colav-env --example
//! cable_tow -- [speed m/s]`).

use colav_env::geometry::Vec2;
use colav_env::plant::cable::{CableEnd, CableParams, CableState};
use colav_env::plant::UsvParams;

fn main() {
    let speed: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5.0);
    let mut p = CableParams::default();
    if let Some(d) = std::env::args().nth(2).and_then(|s| s.parse().ok()) {
        p.diameter = d;
    }
    let v = Vec2::new(speed, 0.0);
    let (a0, b0) = (Vec2::new(0.0, -20.0), Vec2::new(0.0, 20.0));
    let mut st = CableState::laid(&p, &a0, &b0, &Vec2::new(-1.0, 0.0), &v);
    for k in 1..=3000 {
        let t = k as f64 * 0.1;
        let end = |x: Vec2| CableEnd {
            position: x + v * t,
            velocity: v,
        };
        st.step(&p, &end(a0), &end(b0), 0.1);
        if k % 500 == 0 {
            println!(
                "t = {t:5.0} s: end tensions {:7.1} {:7.1} N",
                st.end_tension[0], st.end_tension[1]
            );
        }
    }
    let x = st.nodes(&p);
    let depth = x.iter().map(|q| q.x).fold(f64::INFINITY, f64::min) - x[0].x;
    println!(
        "at {speed} m/s: tow force per hull {:.1} N (aft {:.1} N, inwards {:.1} N), max tension {:.1} N, depth {:.1} m, swept width {:.1} m",
        st.end_force[0].norm(),
        -st.end_force[0].x,
        st.end_force[0].y,
        st.max_tension,
        -depth,
        st.swept_width(&p, &Vec2::new(1.0, 0.0))
    );
    let usv = UsvParams::default();
    let jets = 2.0 * usv.waterjet.thrust(usv.waterjet.rpm_max, speed);
    let hull = usv.vessel.steady_surge_force(speed);
    println!(
        "Odin at {speed} m/s: hull drag {hull:.0} N, jets at full RPM {jets:.0} N: the tow takes {:.0} % of the jets ({:.0} % of the spare {:.0} N)",
        100.0 * -st.end_force[0].x / jets,
        100.0 * -st.end_force[0].x / (jets - hull),
        jets - hull
    );
}
