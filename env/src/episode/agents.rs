//! The formation as two agents, Odin (vessel 0) and Frigg (vessel 1): the per-vessel
//! observation (its field tables, declared once here with the same `obs_group!` tables as
//! the single-agent observation of [`super::observation`]), the per-vessel reward terms
//! and [`Episode::step_agents`].
//!
//! # Actions
//! Each agent acts on its own vessel: its slice `[2i, 2i + 2)` of the vessel-level action
//! (`[surge, heading]`, the default) or of the actuator-level action (`[throttle,
//! nozzle]`), scaled as in [`super::action`]. The guidance level is one action for the
//! whole formation and has no per-vessel form ([`check_agent_config`]).
//!
//! # Observation
//! `float32`, [`AGENT_HEADER`] + 9K entries per agent (K = `observed_obstacles`, the same
//! K as the single agent): the [`OWN`] fields (own state, own course and the path errors
//! of the vessel's lane), the [`PARTNER`] fields (the other vessel in the own body frame,
//! the own offset from the formation slot) and the [`AGENT_OBSTACLE`] fields of each of
//! the K obstacles nearest to the own hull by surface distance, in the own body frame
//! (zero-padded, with a presence flag). Each raw value is divided by its field's scale and
//! clipped to its range; a non-finite value reads 0. "Body frame" is the frame of the own
//! heading ψ_i (x forward, y starboard); "path frame" that of the path point at θ (γ_p).
//! The vessel's *lane* is the path shifted by its formation slot: vessel i's lane point
//! is its position minus R(γ_p)σ_i, with σ_0 = σ_f,d^p and σ_1 = −σ_f,d^p (so the two
//! lanes' errors average to the barycenter's (6.23)).
//!
//! # Reward
//! Per agent step, agent i gets the mean over its physics steps of
//! `+ progress·(v_b·e(γ_p))/U_d − cross_track·min(|y_i|/cross_track_scale, 1)
//!  − ½·formation·min(‖σ̃_f‖/formation_scale, 1) − proximity·Σ_j max(0, 1 − d_ij/proximity_range)²
//!  − ½·sweep_limit·[sweep limit violated] − ½·tension·min(max(0, T_max/WLL − 1), 1)
//!  − colregs·[port turn in a give-way/head-on]`,
//! with the weights of the single-agent reward ([`crate::config::RewardWeights`]): the
//! barycenter's progress and its port turns are shared (each agent gets the full term),
//! the cross-track error y_i is that of the own lane, the pair's formation, sweep and tension
//! terms are split in halves (their sum over the agents is the single agent's term), and the
//! proximity sum runs over the own hull's distances d_ij only (its sum over the agents is
//! the single agent's). On the step that ends the episode: `− collision` for the vessel
//! whose hull touched an obstacle (both for a sweep or inter-vessel collision), `+ goal`
//! for both on reaching the last waypoint; 0 for both on a numerical failure. The
//! formation ends as one: both agents terminate (or are truncated) in the same step.

use super::monitor::{Collision, Measured};
use super::observation::{markdown_rows, obs_group, obs_groups, ObsEntry, ObsField, Writer};
use super::reward;
use super::{Episode, StepOutcome, MAX_OBSTACLES, MAX_VESSELS};
use crate::config::{ActionLevel, EnvConfig};
use crate::error::{ConfigError, Result};
use crate::geometry::{cpa, Vec2};
use crate::guidance::nsb::formation_error_p;
use crate::math;

/// The agents' names, in vessel order: agent i acts on vessel i.
pub const AGENTS: [&str; MAX_VESSELS] = ["odin", "frigg"];

/// Action components per agent: `[surge, heading]` (vessel level) or `[throttle, nozzle]`
/// (actuator level).
pub const AGENT_ACTION_DIM: usize = 2;

/// Checks that `cfg` has a per-vessel form: two vessels, and the vessel or actuator
/// action level (a guidance-level action steers the formation as a whole).
pub fn check_agent_config(cfg: &EnvConfig) -> Result<()> {
    if cfg.num_vessels != 2 {
        return Err(ConfigError::Invalid {
            field: "num_vessels".into(),
            message: format!(
                "{} vessel(s): the multi-agent env is the formation's two vessels as two agents",
                cfg.num_vessels
            ),
            expected: "2".into(),
        });
    }
    if cfg.action_level == ActionLevel::Guidance {
        return Err(ConfigError::Invalid {
            field: "action_level".into(),
            message: "\"guidance\" is one action for the whole formation, with no per-vessel \
                      form"
                .into(),
            expected: "\"vessel\" or \"actuator\" for the multi-agent env".into(),
        });
    }
    Ok(())
}

obs_group! {
    /// The slots of an agent's own block.
    enum Own;
    /// The own fields, entries 0 … 10 of an agent's observation.
    table OWN;
    Surge: "surge", "1", 1.0, [0.0, 3.0],
        "own surge u_i / U_d";
    Sway: "sway", "m/s", 1.0, [-3.0, 3.0],
        "own sway v_i";
    YawRate: "yaw_rate", "rad/s", 0.3, [-3.0, 3.0],
        "own yaw rate r_i";
    SinHeading: "sin_heading", "1", 1.0, [-1.0, 1.0],
        "sin(ψ_i − γ_p) of the own heading ψ_i";
    CosHeading: "cos_heading", "1", 1.0, [-1.0, 1.0],
        "cos(ψ_i − γ_p)";
    AlongTrack: "along_track", "m", 500.0, [-1.0, 1.0],
        "along-track error of the own lane point p_i − R(γ_p)σ_i (6.23)";
    CrossTrack: "cross_track", "m", 500.0, [-1.0, 1.0],
        "cross-track error of the own lane point, + starboard (6.23)";
    SinCourseError: "sin_course_error", "1", 1.0, [-1.0, 1.0],
        "sin(χ_i − γ_p) of the own course over ground χ_i";
    CosCourseError: "cos_course_error", "1", 1.0, [-1.0, 1.0],
        "cos(χ_i − γ_p)";
    Speed: "speed", "1", 1.0, [0.0, 3.0],
        "own speed over ground U_i / U_d";
    NextWaypointDistance: "next_waypoint_distance", "m", 1000.0, [0.0, 10.0],
        "distance from the own position to the next waypoint";
}

obs_group! {
    /// The slots of an agent's partner block.
    enum Partner;
    /// The partner fields (the other vessel j), entries 11 … 19 of an agent's observation.
    table PARTNER;
    Forward: "partner_forward", "m", 40.0, [-5.0, 5.0],
        "p_j − p_i along the own heading (body x)";
    Starboard: "partner_starboard", "m", 40.0, [-5.0, 5.0],
        "p_j − p_i to starboard (body y)";
    VelForward: "partner_vel_forward", "m/s", 5.0, [-3.0, 3.0],
        "v_j − v_i along the own heading";
    VelStarboard: "partner_vel_starboard", "m/s", 5.0, [-3.0, 3.0],
        "v_j − v_i to starboard";
    SinHeading: "partner_sin_heading", "1", 1.0, [-1.0, 1.0],
        "sin(ψ_j − ψ_i)";
    CosHeading: "partner_cos_heading", "1", 1.0, [-1.0, 1.0],
        "cos(ψ_j − ψ_i)";
    Distance: "partner_distance", "m", 40.0, [0.0, 5.0],
        "inter-vessel distance ‖p_j − p_i‖";
    SlotAlong: "slot_along", "m", 20.0, [-5.0, 5.0],
        "own offset from the formation slot along the path, R(γ_f)ᵀ(p_i − p_b) − σ_i: −σ̃_f^p (6.20) for Odin, +σ̃_f^p for Frigg";
    SlotCross: "slot_cross", "m", 20.0, [-5.0, 5.0],
        "own offset from the formation slot across the path";
}

obs_group! {
    /// The slots of one obstacle block of an agent's observation.
    enum AgentObstacle;
    /// The fields of obstacle slot `k`'s block (nearest to the own hull first; zero for an
    /// empty slot).
    table AGENT_OBSTACLE;
    Forward: "obstacle{k}_forward", "m", 1000.0, [-10.0, 10.0],
        "p_o − p_i along the own heading (body x)";
    Starboard: "obstacle{k}_starboard", "m", 1000.0, [-10.0, 10.0],
        "p_o − p_i to starboard (body y)";
    VelForward: "obstacle{k}_vel_forward", "m/s", 10.0, [-5.0, 5.0],
        "v_o − v_i along the own heading";
    VelStarboard: "obstacle{k}_vel_starboard", "m/s", 10.0, [-5.0, 5.0],
        "v_o − v_i to starboard";
    Radius: "obstacle{k}_radius", "m", 50.0, [0.0, 10.0],
        "obstacle radius R_o";
    SurfaceDistance: "obstacle{k}_surface_distance", "m", 1000.0, [0.0, 10.0],
        "own hull surface distance ‖p_o − p_i‖ − R_o − vessel_radius, at least 0";
    Tcpa: "obstacle{k}_tcpa", "s", 600.0, [0.0, 1.0],
        "time to CPA of the own vessel (erratum E1)";
    Dcpa: "obstacle{k}_dcpa", "m", 1000.0, [0.0, 10.0],
        "distance at CPA, obstacle centre to the own vessel";
    Present: "obstacle{k}_present", "1", 1.0, [0.0, 1.0],
        "1 if the slot holds an obstacle, else 0";
}

obs_groups! {
    /// A group of an agent's observation fields and how often it repeats.
    enum AgentGroup;
    /// [`OWN`], once.
    Own: "own", OWN, 1, None;
    /// [`PARTNER`], once.
    Partner: "partner", PARTNER, 1, None;
    @per_obstacle
    /// [`AGENT_OBSTACLE`], once per observed obstacle (`{k}` = 0 … K − 1).
    Obstacle: "obstacle", AGENT_OBSTACLE, "{k}";
}

/// Entries of an agent's observation before its obstacle blocks.
pub const AGENT_HEADER: usize = AgentGroup::HEADER_LEN;

/// Number of entries of one agent's observation for a config: `20 + 9K`.
pub fn agent_observation_dim(cfg: &EnvConfig) -> usize {
    AgentGroup::dim(cfg)
}

/// One agent's observation layout (names and bounds from the field tables; the same for
/// both agents), for the PettingZoo spaces.
pub fn agent_observation_layout(cfg: &EnvConfig) -> Vec<ObsEntry> {
    AgentGroup::layout(cfg)
}

/// The per-vessel field tables as a markdown section (the last section of
/// [`super::observation_markdown`], `docs/observation.md`).
pub fn agent_observation_markdown() -> String {
    let mut s = format!(
        "## Per-vessel observation (multi-agent)\n\n\
         Generated from the field tables of `env/src/episode/agents.rs`. Each agent of the \
         multi-agent env (`odin` = vessel 0, `frigg` = vessel 1) observes `float32`, \
         `{AGENT_HEADER} + {}K` entries, the same K = `observed_obstacles`, scaled and clipped \
         as above. The body frame is the own heading's (forward, starboard); the own lane is \
         the path shifted by the vessel's formation slot (σ_0 = σ_f,d^p, σ_1 = −σ_f,d^p). \
         Obstacle blocks hold the obstacles nearest to the own hull first, zero-padded.\n\n\
         | index | name | meaning | scale | range |\n\
         |---|---|---|---|---|\n",
        AGENT_OBSTACLE.len()
    );
    AgentGroup::markdown_rows(&mut s);
    s
}

/// The formation slot offset σ_i of vessel `agent` in the path frame \[m\]: σ_f,d^p for
/// Odin, −σ_f,d^p for Frigg (the start and the NSB formation task (6.17) place them so).
fn slot_offset(cfg: &EnvConfig, agent: usize) -> Vec2 {
    if agent == 0 {
        cfg.nsb.sigma_fd_p
    } else {
        -cfg.nsb.sigma_fd_p
    }
}

/// What both agents' observations and rewards share of one state: the path angle's sine
/// and cosine, the barycenter and its path errors.
struct Common {
    /// sin γ_p, cos γ_p.
    sin_cos_gamma: (f64, f64),
    /// Barycenter p_b \[m\].
    p_b: Vec2,
    /// Barycenter path errors \[m\] (6.23).
    errors: Vec2,
}

impl Episode {
    fn common(&self) -> Common {
        Common {
            sin_cos_gamma: math::sin_cos(self.view.point.gamma),
            p_b: self.barycenter(),
            errors: self.view.errors,
        }
    }

    /// Path errors `[along, cross]` \[m\] of vessel `agent`'s lane point p_i − R(γ_p)σ_i:
    /// the barycenter's errors (6.23) plus R(γ_p)ᵀ(p_i − p_b) − σ_i (path_errors is linear
    /// in the position), so the two lanes' errors average to the barycenter's; the
    /// vessel's own errors for one vessel.
    pub fn agent_path_errors(&self, cfg: &EnvConfig, agent: usize) -> Vec2 {
        self.lane_errors(cfg, agent, &self.common())
    }

    fn lane_errors(&self, cfg: &EnvConfig, agent: usize, c: &Common) -> Vec2 {
        let (s, co) = c.sin_cos_gamma;
        let d = self.usvs[agent].state.position() - c.p_b;
        let sigma = if self.num_vessels == 2 {
            slot_offset(cfg, agent)
        } else {
            Vec2::zeros()
        };
        c.errors + Vec2::new(co * d.x + s * d.y, -s * d.x + co * d.y) - sigma
    }

    /// Vessel `agent`'s offset from its formation slot in the frame the formation is held
    /// in, R(γ_f)ᵀ(p_i − p_b) − σ_i \[m\]: −σ̃_f^p (6.20) for Odin, +σ̃_f^p for Frigg; zero
    /// for one vessel.
    pub fn agent_slot_error(&self, cfg: &EnvConfig, agent: usize) -> Vec2 {
        if self.num_vessels != 2 {
            return Vec2::zeros();
        }
        let (p1, p2) = (self.usvs[0].state.position(), self.usvs[1].state.position());
        let f = formation_error_p(&cfg.nsb, &p1, &p2, self.formation_gamma);
        if agent == 0 {
            -f
        } else {
            f
        }
    }

    /// Writes vessel `agent`'s observation (the field tables of this module) into
    /// `out[..agent_observation_dim(cfg)]`; returns the number of entries written. Every
    /// entry is finite and within its field's range; an `agent` beyond the episode's
    /// vessels reads all zeros. Allocates nothing.
    pub fn observe_agent(&self, cfg: &EnvConfig, agent: usize, out: &mut [f32]) -> usize {
        let slot = (self.num_vessels == 2).then(|| self.agent_slot_error(cfg, 0));
        self.write_agent(cfg, agent, &self.common(), slot, out)
    }

    /// Both agents' observations, Odin's then Frigg's, into `out` (`2 ×
    /// agent_observation_dim(cfg)` entries; [`Episode::observe_agent`] of each, computing
    /// what they share once). Allocates nothing.
    pub fn observe_agents(&self, cfg: &EnvConfig, out: &mut [f32]) {
        let d = agent_observation_dim(cfg);
        let c = self.common();
        let slot = (self.num_vessels == 2).then(|| self.agent_slot_error(cfg, 0));
        for (agent, o) in out.chunks_mut(d).take(MAX_VESSELS).enumerate() {
            self.write_agent(cfg, agent, &c, slot, o);
        }
    }

    /// [`Episode::observe_agent`] with the shared quantities `c` and Odin's slot error
    /// `slot0` (`None` for one vessel) given.
    fn write_agent(
        &self,
        cfg: &EnvConfig,
        agent: usize,
        c: &Common,
        slot0: Option<Vec2>,
        out: &mut [f32],
    ) -> usize {
        let n = agent_observation_dim(cfg).min(out.len());
        let mut w = Writer { out: &mut out[..n] };
        if agent >= self.num_vessels {
            w.zero(0, n);
            return n;
        }
        let s = &self.usvs[agent].state;
        let (p_i, v_i) = (s.position(), self.velocities[agent]);
        let (sg, cg) = c.sin_cos_gamma;
        let (sp, cp) = math::sin_cos(s.psi);
        // R(a)ᵀ·v with a's sine and cosine given (geometry::rotate_into).
        let into =
            |sa: f64, ca: f64, v: &Vec2| Vec2::new(ca * v.x + sa * v.y, -sa * v.x + ca * v.y);
        // ψ_i − γ_p and χ_i − γ_p by their sines and cosines: the heading's from the
        // angle-difference identities, the course's from the velocity in the path frame.
        let (sin_h, cos_h) = (sp * cg - cp * sg, cp * cg + sp * sg);
        let v_p = into(sg, cg, &v_i);
        let speed = v_i.norm();
        let (sin_c, cos_c) = if speed > 0.0 {
            (v_p.y / speed, v_p.x / speed)
        } else {
            (0.0, 1.0)
        };
        let lane = self.lane_errors(cfg, agent, c);
        let mut own =
            |slot: Own, x: f64| w.put(AgentGroup::Own.entry(0, slot.index()), slot.field(), x);
        own(Own::Surge, s.u / self.u_d);
        own(Own::Sway, s.v);
        own(Own::YawRate, s.r);
        own(Own::SinHeading, sin_h);
        own(Own::CosHeading, cos_h);
        own(Own::AlongTrack, lane.x);
        own(Own::CrossTrack, lane.y);
        own(Own::SinCourseError, sin_c);
        own(Own::CosCourseError, cos_c);
        own(Own::Speed, speed / self.u_d);
        own(
            Own::NextWaypointDistance,
            (self.route.next_waypoint() - p_i).norm(),
        );
        let group = AgentGroup::Partner;
        match slot0 {
            Some(slot0) => {
                let j = 1 - agent;
                let q = &self.usvs[j].state;
                let rel_p = q.position() - p_i;
                let body_p = into(sp, cp, &rel_p);
                let body_v = into(sp, cp, &(self.velocities[j] - v_i));
                let (sin_dh, cos_dh) = math::sin_cos(q.psi - s.psi);
                let slot = if agent == 0 { slot0 } else { -slot0 };
                let mut put = |f: Partner, x: f64| w.put(group.entry(0, f.index()), f.field(), x);
                put(Partner::Forward, body_p.x);
                put(Partner::Starboard, body_p.y);
                put(Partner::VelForward, body_v.x);
                put(Partner::VelStarboard, body_v.y);
                put(Partner::SinHeading, sin_dh);
                put(Partner::CosHeading, cos_dh);
                put(Partner::Distance, rel_p.norm());
                put(Partner::SlotAlong, slot.x);
                put(Partner::SlotCross, slot.y);
            }
            None => w.zero(group.offset(), PARTNER.len()),
        }
        let r = cfg.vessel_radius;
        let mut order = [0usize; MAX_OBSTACLES];
        let nearest = self.nearest_obstacles_to(&p_i, r, &mut order);
        let group = AgentGroup::Obstacle;
        let k_max = cfg.observed_obstacles;
        for (k, &j) in order.iter().take(nearest.min(k_max)).enumerate() {
            let o = &self.obstacles.states()[j];
            let rel_p = o.position() - p_i;
            let rel_v = o.velocity() - v_i;
            let bp = into(sp, cp, &rel_p);
            let bv = into(sp, cp, &rel_v);
            let cp_a = cpa(&rel_p, &rel_v);
            let mut put = |f: AgentObstacle, x: f64| w.put(group.entry(k, f.index()), f.field(), x);
            put(AgentObstacle::Forward, bp.x);
            put(AgentObstacle::Starboard, bp.y);
            put(AgentObstacle::VelForward, bv.x);
            put(AgentObstacle::VelStarboard, bv.y);
            put(AgentObstacle::Radius, o.radius);
            put(
                AgentObstacle::SurfaceDistance,
                (rel_p.norm() - o.radius - r).max(0.0),
            );
            put(AgentObstacle::Tcpa, cp_a.tcpa);
            put(AgentObstacle::Dcpa, cp_a.dcpa);
            put(AgentObstacle::Present, 1.0);
        }
        for k in nearest.min(k_max)..k_max {
            w.zero(group.entry(k, 0), AGENT_OBSTACLE.len());
        }
        n
    }

    /// Indices of the obstacles ordered by surface distance ‖p_o − p‖ − R_o − `radius`
    /// from the circle of `radius` \[m\] about `p` \[m\] (nearest first, ties in scenario
    /// order) in `order`; returns how many there are. No allocation.
    pub fn nearest_obstacles_to(
        &self,
        p: &Vec2,
        radius: f64,
        order: &mut [usize; MAX_OBSTACLES],
    ) -> usize {
        let n = self.obstacles.len();
        let mut dist = [0.0; MAX_OBSTACLES];
        for (j, (slot, d)) in order.iter_mut().zip(&mut dist).enumerate().take(n) {
            *slot = j;
            let o = &self.obstacles.states()[j];
            *d = (o.position() - p).norm() - o.radius - radius;
        }
        // Insertion sort: n ≤ 8, stable (determinism).
        for i in 1..n {
            let mut k = i;
            while k > 0 && dist[order[k]] < dist[order[k - 1]] {
                order.swap(k, k - 1);
                k -= 1;
            }
        }
        n
    }

    /// The per-vessel reward terms of one physics step (the module's formula, before the
    /// end terms), from what the monitor measured `m` and the current state.
    fn agent_physics_rewards(&self, cfg: &EnvConfig, m: &Measured) -> [f64; MAX_VESSELS] {
        let w = &cfg.reward;
        let c = self.common();
        let mut out = [0.0; MAX_VESSELS];
        for (i, r) in out.iter_mut().enumerate().take(self.num_vessels) {
            let y = self.lane_errors(cfg, i, &c).y;
            let mut proximity = 0.0;
            for row in &m.surface[..m.num_obstacles] {
                proximity += reward::proximity_term(w, row[i]);
            }
            *r = reward::terms(w, self.u_d, m, y, proximity, 0.5);
        }
        out
    }

    /// One agent step of the formation as two agents: `action` is the joint action,
    /// agent i's [`AGENT_ACTION_DIM`] components at `[2i, 2i + 2)` (the vessel- or
    /// actuator-level action of [`Episode::step`]; missing components count as 0). The
    /// episode advances exactly as [`Episode::step`] with the same action (the same
    /// state, metrics and returned team reward); `rewards` receives each agent's reward
    /// (the module's formula). A finished episode returns a zero outcome and zero rewards.
    pub fn step_agents(
        &mut self,
        cfg: &EnvConfig,
        action: &[f32],
        rewards: &mut [f64; MAX_VESSELS],
    ) -> StepOutcome {
        *rewards = [0.0; MAX_VESSELS];
        if self.is_done() {
            return self.step(cfg, action);
        }
        let n = cfg.substeps() as f64;
        let mut sum = [0.0; MAX_VESSELS];
        let out = self.step_measured(
            cfg,
            action,
            |_| {},
            |ep, m| {
                for (s, r) in sum.iter_mut().zip(ep.agent_physics_rewards(cfg, m)) {
                    *s += r / n;
                }
            },
        );
        let w = &cfg.reward;
        if self.metrics.numerical {
            return out;
        }
        if out.terminated {
            let both = &mut sum[..self.num_vessels];
            match self.metrics.collision {
                Collision::None => both.iter_mut().for_each(|s| *s += w.goal),
                Collision::Hull { vessel, .. } => both[vessel as usize] -= w.collision,
                Collision::Sweep { .. } | Collision::InterVessel => {
                    both.iter_mut().for_each(|s| *s -= w.collision)
                }
            }
        }
        *rewards = sum;
        out
    }
}
