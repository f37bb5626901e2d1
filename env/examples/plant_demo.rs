//! The plant at a glance: steady states, turning circle and heading-step responses of one
//! Odin/Frigg model with the default calibration and autopilot tuning.
//! Run with `cargo run --release -p colav-env --example plant_demo`.

use colav_env::geometry::wrap_angle;
use colav_env::plant::vessel::VesselState;
use colav_env::plant::waterjet::{JetDemand, KNOT};
use colav_env::plant::{Usv, UsvCommand, UsvParams};

const DT: f64 = 0.1;

/// Straight-line steady surge [m/s] at a fixed RPM with the nozzle centred.
fn steady_speed(p: &UsvParams, rpm: f64) -> f64 {
    let mut usv = Usv::trimmed(
        p,
        VesselState {
            u: 3.0,
            ..Default::default()
        },
    );
    let cmd = UsvCommand::Jets(JetDemand { rpm, nozzle: 0.0 });
    for _ in 0..(600.0 / DT) as usize {
        usv.step(p, &cmd, DT);
    }
    usv.state.u
}

/// Steady turning circle at `rpm` with the nozzle at `nozzle` [rad]: (speed, yaw rate, radius).
fn turning_circle(p: &UsvParams, rpm: f64, nozzle: f64) -> (f64, f64, f64) {
    let mut usv = Usv::trimmed(
        p,
        VesselState {
            u: 5.0,
            ..Default::default()
        },
    );
    let cmd = UsvCommand::Jets(JetDemand { rpm, nozzle });
    for _ in 0..(600.0 / DT) as usize {
        usv.step(p, &cmd, DT);
    }
    let s = usv.state;
    (s.speed(), s.r, s.speed() / s.r.abs())
}

/// Heading step of `step_deg` at 5 m/s: (time to within 2° [s], overshoot [deg], peak r [rad/s]).
fn heading_step(p: &UsvParams, step_deg: f64) -> (f64, f64, f64) {
    let mut usv = Usv::trimmed(
        p,
        VesselState {
            u: 5.0,
            ..Default::default()
        },
    );
    let target = step_deg.to_radians();
    let cmd = UsvCommand::Autopilot {
        surge: 5.0,
        heading: target,
    };
    let (mut settle, mut overshoot, mut peak_r) = (f64::NAN, 0.0f64, 0.0f64);
    for n in 0..(200.0 / DT) as usize {
        usv.step(p, &cmd, DT);
        let err = wrap_angle(usv.state.psi - target).to_degrees();
        overshoot = overshoot.max(err * step_deg.signum());
        peak_r = peak_r.max(usv.state.r.abs());
        if err.abs() > 2.0 {
            settle = f64::NAN;
        } else if settle.is_nan() {
            settle = (n + 1) as f64 * DT;
        }
    }
    (settle, overshoot, peak_r)
}

fn main() {
    let p = UsvParams::default();
    println!(
        "colavgym plant (Appendix A hull, calibrated water jets, default autopilot), dt = {DT} s\n"
    );
    println!("Steady states, nozzle centred");
    println!("| RPM  | surge [m/s] | surge [kn] |");
    println!("|------|-------------|------------|");
    for rpm in [400.0, 1096.0, 2000.0] {
        let u = steady_speed(&p, rpm);
        println!("| {rpm:>4} | {u:>11.3} | {:>10.3} |", u / KNOT);
    }
    println!("\nTurning circle at full nozzle (±27°)");
    println!("| RPM  | nozzle | speed [m/s] | yaw rate [deg/s] | radius [m] |");
    println!("|------|--------|-------------|------------------|------------|");
    for rpm in [1096.0, 2000.0] {
        for nozzle in [27f64, -27.0] {
            let (u, r, radius) = turning_circle(&p, rpm, nozzle.to_radians());
            println!(
                "| {rpm:>4} | {nozzle:>5}° | {u:>11.3} | {:>16.2} | {radius:>10.1} |",
                r.to_degrees()
            );
        }
    }
    println!("\nHeading steps at 5 m/s through the autopilot");
    println!("| step [deg] | within 2° after [s] | overshoot [deg] | peak |r| [deg/s] |");
    println!("|------------|---------------------|-----------------|------------------|");
    for step in [10.0, 45.0, 90.0, -90.0, 180.0] {
        let (t, os, r) = heading_step(&p, step);
        println!(
            "| {step:>10} | {t:>19.1} | {os:>15.2} | {:>16.2} |",
            r.to_degrees()
        );
    }
}
