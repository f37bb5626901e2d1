//! `CaaNsbPolicy`: the thesis' analytic controller as a reference policy — the constant
//! avoidance angle method with COLREGs, critical mode and CPA hysteresis (`mode`), path
//! updates with inscribed circles (`trajectory`), run from the barycenter inside the NSB
//! scheme — one state per episode.
//!
//! It reads the episode's privileged state (positions and velocities of every vessel and
//! obstacle) and never mutates it. At the `guidance` level it outputs exactly the action an
//! agent would: `[course offset from the nominal LOS course, speed factor]`, which is
//! `[0, 0]` while it follows the waypoint path. At the `vessel` and `actuator` levels it
//! runs the episode's own command chain ([`Episode::formation_commands`]: NSB
//! (6.9)–(6.11)) and, for `actuator`, its own copy of the autopilot, and encodes the result
//! with the inverse scalings of `colav_env::episode::action`, so its actions there equal
//! what the episode's lower layers would have done. The actuator-level
//! action is held for a whole decision interval, so that level is faithful only with
//! `decision_interval = dt`.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::action::{actuator_action, guidance_action, vessel_action};
use colav_env::episode::{Episode, MAX_OBSTACLES, MAX_VESSELS};
use colav_env::geometry::{unit, wrap_angle};
use colav_env::plant::{autopilot::AutopilotState, usv::autopilot_step};

use crate::colregs::Action;
use crate::mode::{perceive_with, CaaParams, Mode, ModeState, SeenCones, Transition};
use crate::trajectory::{CaTrajectory, Phase};

/// The barycenter velocity reference the policy decided on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceCommand {
    /// Desired barycenter course χ_b,d \[rad\].
    pub course: f64,
    /// Desired barycenter speed U_b,d [m/s].
    pub speed: f64,
}

/// The CAA/COLREGs/NSB reference policy of one episode.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CaaNsbPolicy {
    params: CaaParams,
    mode: ModeState,
    trajectory: CaTrajectory,
    last_time: f64,
    time_in_ca: f64,
    unavoidable: bool,
    autopilots: [AutopilotState; MAX_VESSELS],
    alpha0_memory: [Option<f64>; MAX_OBSTACLES],
    seen: SeenCones,
}

impl CaaNsbPolicy {
    /// A policy with the thesis' default tuning for episode `ep`.
    pub fn new(cfg: &EnvConfig, ep: &Episode) -> Self {
        Self::with_params(CaaParams::default(), cfg, ep)
    }

    /// A policy with `params` (validate them with [`CaaParams::validate`]).
    pub fn with_params(params: CaaParams, cfg: &EnvConfig, ep: &Episode) -> Self {
        let mut p = Self {
            params,
            mode: ModeState::default(),
            trajectory: CaTrajectory::new(ep),
            last_time: 0.0,
            time_in_ca: 0.0,
            unavoidable: false,
            autopilots: [AutopilotState::default(); MAX_VESSELS],
            alpha0_memory: [None; MAX_OBSTACLES],
            seen: SeenCones::default(),
        };
        p.reset(cfg, ep);
        p
    }

    /// Checks a decoded policy (a saved state's): its tuning ([`CaaParams::validate`]),
    /// its trajectory ([`CaTrajectory::validate`]), its perception's count of at most
    /// [`MAX_OBSTACLES`] cones, and its clocks finite. The error names what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        self.params.validate().map_err(|e| e.to_string())?;
        self.trajectory
            .validate()
            .map_err(|e| format!("trajectory: {e}"))?;
        if self.seen.count > MAX_OBSTACLES {
            return Err(format!(
                "{} cones seen, expected at most {MAX_OBSTACLES}",
                self.seen.count
            ));
        }
        if !(self.last_time.is_finite() && self.time_in_ca.is_finite()) {
            return Err(format!(
                "its clocks are {} s and {} s, expected finite numbers",
                self.last_time, self.time_in_ca
            ));
        }
        Ok(())
    }

    /// The tuning.
    pub fn params(&self) -> &CaaParams {
        &self.params
    }

    /// Replaces the tuning (takes effect at the next decision).
    pub fn set_params(&mut self, params: CaaParams) {
        self.params = params;
    }

    /// Starts over for the (just reset) episode `ep`. Allocates nothing.
    pub fn reset(&mut self, _cfg: &EnvConfig, ep: &Episode) {
        self.mode = ModeState::default();
        self.trajectory.reset(ep);
        self.last_time = ep.time();
        self.time_in_ca = 0.0;
        self.unavoidable = false;
        self.alpha0_memory = [None; MAX_OBSTACLES];
        self.seen = SeenCones::default();
        for (ap, usv) in self.autopilots.iter_mut().zip(ep.usvs()) {
            *ap = usv.autopilot;
        }
    }

    /// The mode (0/1/2 by [`Mode::code`]).
    pub fn mode(&self) -> Mode {
        self.mode.mode
    }

    /// The mode machine's state (side, trigger, hysteresis, entries).
    pub fn mode_state(&self) -> &ModeState {
        &self.mode
    }

    /// The avoidance trajectory (its own path and θ).
    pub fn trajectory(&self) -> &CaTrajectory {
        &self.trajectory
    }

    /// Time spent in collision-avoidance or critical mode so far \[s\].
    pub fn time_in_ca_mode(&self) -> f64 {
        self.time_in_ca
    }

    /// True once an encounter was met where Assumption 5.1 fails (erratum E6: not avoidable by CAA).
    pub fn saw_unavoidable(&self) -> bool {
        self.unavoidable
    }

    /// The obstacle set and vision cones of the last decision (positions as they were
    /// then; empty before the first decision after a reset): the cones the policy steered
    /// by, with the α₀ it used (δ-tuned (5.31) where the tuning sets `delta`).
    pub fn last_perception(&self) -> &SeenCones {
        &self.seen
    }

    /// Heap bytes owned by the policy.
    pub fn heap_bytes(&self) -> usize {
        self.trajectory.heap_bytes()
    }

    /// One decision: updates the mode machine and the avoidance trajectory for the current
    /// state of `ep` and returns the barycenter velocity reference. Calling it twice at the
    /// same episode time gives the same command.
    pub fn decide(&mut self, cfg: &EnvConfig, ep: &Episode) -> GuidanceCommand {
        let t = ep.time();
        let dt = (t - self.last_time).max(0.0);
        self.last_time = t;
        if self.mode.mode != Mode::PathFollowing {
            self.time_in_ca += dt;
        }
        let pparams = CaTrajectory::path_params(cfg, self.params.circles);
        self.trajectory.advance(cfg, ep, dt, &pparams);
        let p_b = ep.barycenter();
        // The course the policy steers when it does not avoid: the nominal LOS course, or
        // while rejoining (suggestion 2) the LOS course of its own rejoin leg. Mode entry
        // and exit are tested against it, not against a course nobody steers.
        let chi_d = if self.trajectory.phase() == Phase::Rejoining {
            self.trajectory.course(cfg, &p_b).0
        } else {
            ep.guidance_view().chi_los
        };
        let retune = self.trajectory.phase() == Phase::Avoiding && self.trajectory.is_turning();
        let per = perceive_with(&self.params, cfg, ep, &mut self.alpha0_memory, retune);
        self.unavoidable |= per.unavoidable;
        self.seen = per.seen;
        let avoiding = self.trajectory.phase() == Phase::Avoiding;
        let line = avoiding.then(|| self.trajectory.line_course());
        let transition = self.mode.update(&self.params, &per, t, chi_d, line);
        let turning =
            matches!(self.mode.action, Action::Turn(_)) && self.mode.mode != Mode::PathFollowing;
        match transition {
            Transition::Exit if avoiding => {
                self.trajectory.end(ep, self.params.suggestion, &pparams);
            }
            Transition::Exit => {}
            Transition::Replan | Transition::Escalate if turning && avoiding => {
                self.trajectory.replan(self.mode.avoidance_course, &pparams);
            }
            _ if turning && avoiding => {
                let cones = if self.mode.mode == Mode::Critical {
                    &per.merged_critical
                } else {
                    &per.merged
                };
                self.trajectory
                    .steer(self.mode.avoidance_course, &pparams, |c| {
                        cones.containing(c).is_none()
                    });
            }
            _ if turning => {
                self.trajectory.begin(
                    ep,
                    self.params.suggestion,
                    self.mode.avoidance_course,
                    &pparams,
                );
            }
            _ => {}
        }
        let u_d = ep.desired_speed();
        match (self.mode.mode, self.mode.action) {
            (Mode::PathFollowing, _) | (_, Action::NoAction) => {
                if self.trajectory.phase() == Phase::Rejoining {
                    GuidanceCommand {
                        course: self.trajectory.course(cfg, &p_b).0,
                        speed: u_d,
                    }
                } else {
                    GuidanceCommand {
                        course: ep.guidance_view().chi_los,
                        speed: u_d,
                    }
                }
            }
            (_, Action::KeepCourse) => GuidanceCommand {
                course: self.mode.keep_course,
                speed: self.mode.keep_speed,
            },
            (_, Action::Turn(_)) => GuidanceCommand {
                course: self.trajectory.course(cfg, &p_b).0,
                speed: u_d,
            },
        }
    }

    /// The policy's action for the current state of `ep` at `cfg.action_level`, written
    /// into `out` (length `action_dim`; components in [−1, 1]).
    pub fn act(&mut self, cfg: &EnvConfig, ep: &Episode, out: &mut [f32]) {
        let cmd = self.decide(cfg, ep);
        let cmd = sweep_guard(&self.params, cfg, ep, cmd);
        let view = ep.guidance_view();
        let u_d = ep.desired_speed();
        match cfg.action_level {
            ActionLevel::Guidance => {
                let a = guidance_action(cfg, u_d, view.chi_los, cmd.course, cmd.speed);
                write(out, 0, a[0]);
                write(out, 1, a[1]);
            }
            ActionLevel::Vessel | ActionLevel::Actuator => {
                // The episode's own command chain, with the formation frame turned by the
                // course offset as a guidance-level action would turn it.
                let v_bd = unit(cmd.course) * cmd.speed;
                let gamma_f = wrap_angle(view.point.gamma + cmd.course - view.chi_los);
                let refs = ep.formation_commands(cfg, gamma_f, &v_bd);
                for (i, (usv, sh)) in ep.usvs().iter().zip(&refs).enumerate() {
                    let a = if cfg.action_level == ActionLevel::Vessel {
                        vessel_action(cfg, u_d, view.point.gamma, sh)
                    } else {
                        // The policy's own autopilot copy, run over the decision interval
                        // against the current vessel state; the last demand is the action.
                        let st = &mut self.autopilots[i];
                        let mut demand = None;
                        for _ in 0..cfg.substeps() {
                            demand = Some(autopilot_step(
                                &cfg.usv,
                                st,
                                &usv.state,
                                sh.surge,
                                sh.heading,
                                ep.tow_load(i),
                                cfg.dt,
                            ));
                        }
                        match demand {
                            Some(d) => actuator_action(cfg, &d),
                            None => continue,
                        }
                    };
                    write(out, 2 * i, a[0]);
                    write(out, 2 * i + 1, a[1]);
                }
            }
        }
    }
}

#[inline]
fn write(out: &mut [f32], i: usize, v: f64) {
    if let Some(o) = out.get_mut(i) {
        *o = if v.is_finite() { v as f32 } else { 0.0 };
    }
}

/// The reference policy's respect for the towed sweep: while a cable is towed, the
/// commanded course leads the barycenter's course by at most `tow_course_lead` (the turn
/// still goes at the hulls' full heading rate, but the formation frame turns with the
/// formation instead of ahead of it), and above `tow_slow_tension` of the working load
/// the speed drops to `tow_slow_factor`·U_d ([`CaaParams`]). Without a cable the command
/// is unchanged (the thesis' setting).
fn sweep_guard(
    p: &CaaParams,
    cfg: &EnvConfig,
    ep: &Episode,
    cmd: GuidanceCommand,
) -> GuidanceCommand {
    let Some(cable) = ep.cable() else {
        return cmd;
    };
    let chi = ep.barycenter_course();
    let lead = wrap_angle(cmd.course - chi).clamp(-p.tow_course_lead, p.tow_course_lead);
    let tension = cable.end_tension[0].max(cable.end_tension[1]);
    let speed = if tension > p.tow_slow_tension * cfg.cable.working_load {
        cmd.speed.min(p.tow_slow_factor * ep.desired_speed())
    } else {
        cmd.speed
    };
    GuidanceCommand {
        course: wrap_angle(chi + lead),
        speed,
    }
}
