//! One USV as a whole — hull, water jets and autopilot — and its physics step: the chain
//! autopilot (4.1)–(4.17) → jets (3.11)–(3.18) → dynamics (3.10). This is the unit the
//! `plant` benchmark times ("one vessel-step").

use super::autopilot::{velocity_control, AutopilotParams, AutopilotState};
use super::vessel::{VesselParams, VesselState};
use super::waterjet::{JetDemand, WaterjetParams, WaterjetState};
use crate::error::Result;

/// Everything that defines how one USV responds: hull, jets, autopilot tuning.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UsvParams {
    /// Hull coefficients (Appendix A).
    pub vessel: VesselParams,
    /// Water-jet limits and calibration.
    pub waterjet: WaterjetParams,
    /// Autopilot tuning.
    pub autopilot: AutopilotParams,
}

impl UsvParams {
    /// Validates all three parts for the physics step `dt` \[s\].
    pub fn validate(&self, dt: f64) -> Result<()> {
        self.vessel.validate()?;
        self.waterjet.validate()?;
        self.autopilot.validate(dt)
    }
}

/// What drives a USV during one physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UsvCommand {
    /// Autopilot references: surge [m/s] and heading \[rad\].
    Autopilot {
        /// Desired surge u_d [m/s], clamped to [u_min, u_max].
        surge: f64,
        /// Desired heading ψ_d \[rad\].
        heading: f64,
    },
    /// Direct jet demands (the `actuator` action level); the autopilot is bypassed.
    Jets(JetDemand),
}

/// State of one USV.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Usv {
    /// Pose and body velocity.
    pub state: VesselState,
    /// Shaft speed and nozzle angle.
    pub jets: WaterjetState,
    /// Reference models and integrators.
    pub autopilot: AutopilotState,
}

impl Usv {
    /// A USV in `state` with its jets trimmed for a straight course at the current surge
    /// (thrust = drag, nozzle centred) and a settled autopilot.
    pub fn trimmed(p: &UsvParams, state: VesselState) -> Self {
        Self::trimmed_loaded(p, state, 0.0)
    }

    /// [`Usv::trimmed`] with the jets also carrying an external surge load `load_u` \[N\]
    /// (negative: a tow pulling astern).
    pub fn trimmed_loaded(p: &UsvParams, state: VesselState, load_u: f64) -> Self {
        let t = 0.5 * (p.vessel.steady_surge_force(state.u) - load_u).max(0.0);
        let rpm = p
            .waterjet
            .rpm_for_thrust(t, state.u)
            .clamp(p.waterjet.rpm_min, p.waterjet.rpm_max);
        Self {
            state,
            jets: WaterjetState { rpm, nozzle: 0.0 },
            autopilot: AutopilotState::settled(&state),
        }
    }

    /// One physics step of `dt` \[s\]: demand (autopilot or direct) → rate- and range-limited
    /// jets → generalised force → semi-implicit Euler (3.10). Cannot fail; finite in,
    /// finite out.
    #[inline]
    pub fn step(&mut self, p: &UsvParams, cmd: &UsvCommand, dt: f64) {
        self.step_loaded(p, cmd, None, dt);
    }

    /// [`Usv::step`] with an external generalised force `load` = [surge N, sway N, yaw
    /// N·m] on the hull (the towed cable's pull at the tow point) added to the jets' τ.
    /// The autopilot feeds the measured load forward (a load cell at the tow point): it
    /// asks the jets for the force its model needs minus the load's surge force and yaw
    /// moment, so the tow does not leave a steady speed or heading error for the
    /// integrators to remove. The jets cannot cancel the sway force; the heading loop
    /// takes the resulting drift angle out.
    #[inline]
    pub fn step_loaded(
        &mut self,
        p: &UsvParams,
        cmd: &UsvCommand,
        load: Option<&[f64; 3]>,
        dt: f64,
    ) {
        self.step_at(p, cmd, load, dt, crate::math::sin_cos(self.state.psi));
    }

    /// [`Usv::step_loaded`] with the sine and cosine `sin_cos` of the current heading ψ
    /// already evaluated (the episode keeps them from the end of the last step).
    #[inline]
    pub fn step_at(
        &mut self,
        p: &UsvParams,
        cmd: &UsvCommand,
        load: Option<&[f64; 3]>,
        dt: f64,
        sin_cos: (f64, f64),
    ) {
        let demand = match *cmd {
            UsvCommand::Autopilot { surge, heading } => autopilot_step(
                p,
                &mut self.autopilot,
                &self.state,
                surge,
                heading,
                load,
                dt,
            ),
            UsvCommand::Jets(d) => d,
        };
        p.waterjet.actuate(&mut self.jets, &demand, dt);
        let mut tau = p.waterjet.force(&self.jets, self.state.u);
        if let Some(f) = load {
            tau.u += f[0];
            tau.v += f[1];
            tau.r += f[2];
        }
        p.vessel.step_at(&mut self.state, &tau, dt, sin_cos);
    }
}

/// One physics step of the whole autopilot for the command (surge `u_ref` [m/s], heading
/// `psi_ref` \[rad\]) at step `dt` \[s\]: returns the jet demand for this step and advances the
/// reference models and integrators. Integrators freeze while the allocation saturates
/// (conditional integration, so they do not wind up). A measured external `load` (surge
/// N, sway N, yaw N·m) is fed forward: its surge force and yaw moment are taken off the
/// demanded τ_u, τ_r of (4.1).
#[inline]
pub fn autopilot_step(
    p: &UsvParams,
    st: &mut AutopilotState,
    s: &VesselState,
    u_ref: f64,
    psi_ref: f64,
    load: Option<&[f64; 3]>,
    dt: f64,
) -> JetDemand {
    let ap = &p.autopilot;
    let force = velocity_control(ap, st, &p.vessel, s);
    let (tau_u, tau_r) = match load {
        Some(f) => (force.tau_u - f[0], force.tau_r - f[2]),
        None => (force.tau_u, force.tau_r),
    };
    let alloc = p.waterjet.allocate(tau_u, tau_r, s.u);
    if !alloc.saturated {
        st.int_u += dt * (s.u - st.surge.x);
        st.int_r += dt * (s.r - st.yaw_rate.x);
    }
    // Advance the references: heading (4.15) → heading controller (4.6) → velocity
    // references (4.14). Non-finite commands hold the previous reference.
    let u_ref = if u_ref.is_finite() {
        u_ref.clamp(ap.u_min, ap.u_max)
    } else {
        st.surge.x
    };
    let psi_ref = if psi_ref.is_finite() {
        psi_ref
    } else {
        st.heading.x
    };
    ap.heading_ref.step_heading(&mut st.heading, psi_ref, dt);
    // Saturating reference model (Fossen 2011, 12.1.2): the towed sweep bounds the turn rate.
    st.heading.x_dot = st
        .heading
        .x_dot
        .clamp(-ap.heading_rate_max, ap.heading_rate_max);
    let r_ref = ap.heading_to_yaw_rate(s.psi, st.heading.x, st.heading.x_dot);
    ap.surge_ref.step(&mut st.surge, u_ref, dt);
    ap.yaw_rate_ref.step(&mut st.yaw_rate, r_ref, dt);
    alloc.demand
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::wrap_angle;
    use crate::math;
    use crate::plant::autopilot::velocity_control;
    use crate::plant::refmodel::RefState;
    use crate::plant::waterjet::KNOT;
    use rand::{Rng, SeedableRng};

    const DT: f64 = 0.1;

    fn cruising(u: f64) -> VesselState {
        VesselState {
            u,
            ..Default::default()
        }
    }

    #[test]
    fn steady_state_at_1096_rpm_is_ten_knots() {
        let p = UsvParams::default();
        let mut usv = Usv::trimmed(&p, cruising(2.0));
        let cmd = UsvCommand::Jets(JetDemand {
            rpm: 1096.0,
            nozzle: 0.0,
        });
        for _ in 0..6000 {
            usv.step(&p, &cmd, DT);
        }
        let kn = usv.state.u / KNOT;
        assert!((kn - 10.0).abs() < 0.05, "{kn} kn");
    }

    /// Runs the surge and yaw-rate controllers (4.1) against fixed references and returns
    /// (t, ũ, r̃) at every step; the jets start at the first demand so no rate limit acts.
    fn track_fixed_references(
        u0: f64,
        r0: f64,
        u_d: f64,
        r_d: f64,
        dt: f64,
    ) -> Vec<(f64, f64, f64)> {
        let p = UsvParams::default();
        let mut usv = Usv::trimmed(
            &p,
            VesselState {
                r: r0,
                ..cruising(u0)
            },
        );
        usv.autopilot.surge = RefState { x: u_d, x_dot: 0.0 };
        usv.autopilot.yaw_rate = RefState { x: r_d, x_dot: 0.0 };
        let first = velocity_control(&p.autopilot, &usv.autopilot, &p.vessel, &usv.state);
        let a = p.waterjet.allocate(first.tau_u, first.tau_r, usv.state.u);
        usv.jets = WaterjetState {
            rpm: a.demand.rpm,
            nozzle: a.demand.nozzle,
        };
        let mut out = vec![(0.0, u0 - u_d, r0 - r_d)];
        for n in 1..=(15.0 / dt).round() as usize {
            let f = velocity_control(&p.autopilot, &usv.autopilot, &p.vessel, &usv.state);
            let a = p.waterjet.allocate(f.tau_u, f.tau_r, usv.state.u);
            assert!(!a.saturated, "test must stay inside the actuator limits");
            let prev = usv.jets;
            p.waterjet.actuate(&mut usv.jets, &a.demand, dt);
            assert_eq!(usv.jets.rpm, a.demand.rpm, "rate limit active at step {n}");
            assert_eq!(
                usv.jets.nozzle, a.demand.nozzle,
                "rate limit active at step {n} ({prev:?})"
            );
            let tau = p.waterjet.force(&usv.jets, usv.state.u);
            p.vessel.step(&mut usv.state, &tau, dt);
            out.push((n as f64 * dt, usv.state.u - u_d, usv.state.r - r_d));
        }
        out
    }

    #[test]
    fn surge_and_yaw_rate_errors_decay_as_exp_minus_kp_t() {
        // (4.2): ũ' = −k_p,u ũ and r̃' = −k_p,r r̃ while the jets are not saturated. The
        // continuous law holds within 2 % of the initial error at dt = 0.01 s; at the
        // default dt = 0.1 s the Euler step makes it the discrete law (1 − k_p·dt)ⁿ exactly.
        let ap = AutopilotParams::default();
        let (u0, r0, u_d, r_d) = (4.6, 0.0, 5.0, 0.02);
        for (t, ue, re) in track_fixed_references(u0, r0, u_d, r_d, 0.01) {
            let ue_exact = (u0 - u_d) * math::exp(-ap.k_pu * t);
            let re_exact = (r0 - r_d) * math::exp(-ap.k_pr * t);
            assert!(
                (ue - ue_exact).abs() <= 0.02 * (u0 - u_d).abs(),
                "t {t}: {ue} vs {ue_exact}"
            );
            assert!(
                (re - re_exact).abs() <= 0.02 * (r0 - r_d).abs(),
                "t {t}: {re} vs {re_exact}"
            );
        }
        for (n, (_, ue, re)) in track_fixed_references(u0, r0, u_d, r_d, DT)
            .into_iter()
            .enumerate()
        {
            let ue_discrete = (u0 - u_d) * (1.0 - ap.k_pu * DT).powi(n as i32);
            let re_discrete = (r0 - r_d) * (1.0 - ap.k_pr * DT).powi(n as i32);
            assert!(
                (ue - ue_discrete).abs() <= 1e-9 * (u0 - u_d).abs(),
                "step {n}"
            );
            assert!(
                (re - re_discrete).abs() <= 1e-9 * (r0 - r_d).abs(),
                "step {n}"
            );
        }
    }

    /// Heading-step response: returns (time after which |ψ − ψ_target| stays ≤ 2° [s],
    /// overshoot past the target [deg]).
    fn heading_step(step: f64) -> (f64, f64) {
        let p = UsvParams::default();
        let mut usv = Usv::trimmed(&p, cruising(5.0));
        let cmd = UsvCommand::Autopilot {
            surge: 5.0,
            heading: step,
        };
        let (mut settled_at, mut overshoot) = (f64::INFINITY, 0.0f64);
        for n in 1..=2000 {
            usv.step(&p, &cmd, DT);
            let err = wrap_angle(usv.state.psi - step);
            overshoot = overshoot.max(err * step.signum());
            if err.abs() > 2f64.to_radians() {
                settled_at = f64::INFINITY;
            } else if settled_at.is_infinite() {
                settled_at = n as f64 * DT;
            }
        }
        (settled_at, overshoot.to_degrees())
    }

    #[test]
    fn ninety_degree_heading_step_settles_without_overshoot() {
        // Bound on the settling time: the heading reference is rate-limited to
        // heading_rate_max = 0.038 rad/s, so it needs (π/2)/0.038 ≈ 41.3 s to sweep 90°;
        // its critically damped tail (ω = 0.4) then enters 2° within
        // (1 + ωt)e^{−ωt} < 2/90, ωt ≈ 5.5 → 14 s, and the heading loop adds about three
        // time constants 1/k_f ≈ 3.3 s: 41.3 + 14 + 10 ≈ 65 s. Bound on the overshoot: the
        // reference has none (ζ = 1, rate-limited) and the loop's phase margin is ~60°, so
        // the vessel passes the reference by well under a degree.
        let p = AutopilotParams::default();
        let bound = std::f64::consts::FRAC_PI_2 / p.heading_rate_max
            + 5.5 / p.heading_ref.omega
            + 3.0 / p.k_f;
        for step in [90f64.to_radians(), -90f64.to_radians()] {
            let (t, os) = heading_step(step);
            assert!(t <= bound, "settled after {t} s (bound {bound} s)");
            assert!(os < 1.0, "overshoot {os}°");
        }
    }

    #[test]
    fn random_demands_keep_every_state_finite_and_surge_in_band() {
        // 10⁵ physics steps of random autopilot and jet demands from random initial states.
        // Documented band: u ∈ [u_min, u_max] = [0.5, 9] m/s (Assumption 3.3) — the jets
        // cannot brake below the 400 RPM straight-line speed times the turn losses, nor push
        // beyond the 8.81 m/s of 2000 RPM.
        let p = UsvParams::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
        let mut steps = 0;
        while steps < 100_000 {
            let s0 = VesselState {
                x: rng.random_range(-1e3..1e3),
                y: rng.random_range(-1e3..1e3),
                psi: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                u: rng.random_range(0.5..9.0),
                v: rng.random_range(-0.5..0.5),
                r: rng.random_range(-0.3..0.3),
            };
            let mut usv = Usv::trimmed(&p, s0);
            for _ in 0..20 {
                let cmd = if rng.random::<bool>() {
                    UsvCommand::Autopilot {
                        surge: rng.random_range(-5.0..15.0),
                        heading: rng.random_range(-10.0..10.0),
                    }
                } else {
                    UsvCommand::Jets(JetDemand {
                        rpm: rng.random_range(0.0..3000.0),
                        nozzle: rng.random_range(-1.0..1.0),
                    })
                };
                for _ in 0..rng.random_range(1..200) {
                    let prev = usv.jets;
                    usv.step(&p, &cmd, DT);
                    steps += 1;
                    let s = usv.state;
                    for v in [
                        s.x,
                        s.y,
                        s.psi,
                        s.u,
                        s.v,
                        s.r,
                        usv.jets.rpm,
                        usv.jets.nozzle,
                    ] {
                        assert!(v.is_finite(), "{usv:?}");
                    }
                    assert!(s.u >= 0.5 && s.u <= 9.0, "surge {} left the band", s.u);
                    let w = &p.waterjet;
                    assert!(usv.jets.rpm >= w.rpm_min && usv.jets.rpm <= w.rpm_max);
                    assert!(usv.jets.nozzle.abs() <= w.nozzle_max);
                    assert!((usv.jets.rpm - prev.rpm).abs() <= w.rpm_rate_max * DT * (1.0 + 1e-12));
                    assert!(
                        (usv.jets.nozzle - prev.nozzle).abs()
                            <= w.nozzle_rate_max * DT * (1.0 + 1e-12)
                    );
                }
            }
        }
    }

    /// 300 s of zig-zag manoeuvring through the autopilot at step `dt`; returns the
    /// positions at every whole second.
    fn zigzag(dt: f64) -> Vec<VesselState> {
        let p = UsvParams::default();
        let mut usv = Usv::trimmed(&p, cruising(5.0));
        let per_second = (1.0 / dt).round() as usize;
        let mut out = Vec::new();
        for sec in 0..300 {
            let heading = if (sec / 40) % 2 == 0 { 0.6 } else { -0.6 };
            let cmd = UsvCommand::Autopilot {
                surge: if sec < 150 { 5.0 } else { 3.5 },
                heading,
            };
            for _ in 0..per_second {
                usv.step(&p, &cmd, dt);
            }
            out.push(usv.state);
        }
        out
    }

    #[test]
    fn semi_implicit_euler_at_dt_01_stays_close_to_dt_001() {
        // Stated distance: within 2 m over 300 s (≈ 1 300 m travelled, 7 turns of 69°),
        // i.e. 0.15 % of the distance travelled; heading within 2° (the coarse step lags
        // by about one step of 0.1 s at the ~10°/s peak turn rate). Measured: 0.44 m, 1.08°.
        let coarse = zigzag(0.1);
        let fine = zigzag(0.01);
        let (mut worst, mut worst_psi) = (0.0f64, 0.0f64);
        for (a, b) in coarse.iter().zip(&fine) {
            worst = worst.max((a.position() - b.position()).norm());
            worst_psi = worst_psi.max(wrap_angle(a.psi - b.psi).abs().to_degrees());
        }
        assert!(worst < 2.0, "{worst} m");
        assert!(worst_psi < 2.0, "{worst_psi} deg");
    }

    #[test]
    fn actuator_level_drift_from_positive_n_r_is_bounded() {
        // Erratum E14: with the nozzle centred nothing cancels N_r = +1281; the yaw rate grows from
        // any disturbance but is bounded by the limit cycle |r| = N_r/|N_|r|r|.
        let p = UsvParams::default();
        let r_star = p.vessel.n_r / -p.vessel.n_rr;
        let mut usv = Usv::trimmed(
            &p,
            VesselState {
                r: 1e-4,
                ..cruising(5.0)
            },
        );
        let cmd = UsvCommand::Jets(JetDemand {
            rpm: 1096.0,
            nozzle: 0.0,
        });
        for _ in 0..6000 {
            usv.step(&p, &cmd, DT);
            assert!(usv.state.r.abs() <= r_star * (1.0 + 1e-9));
        }
        assert!(
            usv.state.r > 0.5 * r_star,
            "drift develops: r = {}",
            usv.state.r
        );
    }
}
