//! A formation run with the towed cable and no obstacles, zero guidance action (the NSB
//! and LOS alone): prints every 20 s the inter-vessel distance, the end tensions, each
//! hull's speed and the swept width, so the tow's steady state and the autopilots'
//! tracking under it can be read off (`cargo run --release -p colav-env --example
//! tow_run -- [cable|segment] [path: straight|turn]`).

use colav_env::config::{EnvConfig, SweepModel};
use colav_env::episode::Episode;
use colav_env::scenario::{Scenario, ScenarioSpec};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sweep = if args.iter().any(|a| a == "segment") {
        SweepModel::Segment
    } else {
        SweepModel::Cable
    };
    let turn = args.iter().any(|a| a == "turn");
    let waypoints = if turn {
        "[[0.0, 0.0], [1000.0, 0.0], [1000.0, 1500.0]]"
    } else {
        "[[0.0, 0.0], [3000.0, 0.0]]"
    };
    let text = format!(
        "name = \"tow\"\nduration = 500.0\nnum_vessels = 2\n[path]\nwaypoints = {waypoints}\nspeed = 5.0\n"
    );
    let spec = ScenarioSpec::from_toml_str(&text, "tow").expect("scenario");
    let cfg = EnvConfig {
        sweep,
        ..EnvConfig::default()
    };
    let scenario = Scenario::new(&spec, &cfg).expect("valid");
    let mut ep = Episode::new(&cfg, &scenario, colav_env::episode_rng(0, 0, 0));
    let mut k = 0;
    while !ep.is_done() {
        ep.step(&cfg, &[0.0, 0.0]);
        k += 1;
        if k % 20 == 0 {
            let u = ep.usvs();
            let d = (u[0].state.position() - u[1].state.position()).norm();
            let (t0, t1, w) = match ep.cable() {
                Some(c) => (
                    c.end_tension[0],
                    c.end_tension[1],
                    c.swept_width(
                        &cfg.cable,
                        &colav_env::geometry::unit(ep.barycenter_course()),
                    ),
                ),
                None => (0.0, 0.0, d),
            };
            println!(
                "t {:5.0} s  d12 {d:5.1} m  T {t0:6.0} {t1:6.0} N  u {:.3} {:.3} m/s  psi {:6.1} {:6.1} deg  width {w:5.1} m  xte {:6.1} m",
                ep.time(),
                u[0].state.u,
                u[1].state.u,
                u[0].state.psi.to_degrees(),
                u[1].state.psi.to_degrees(),
                ep.guidance_view().errors.y
            );
        }
    }
    println!("metrics: {:?}", ep.metrics());
}
