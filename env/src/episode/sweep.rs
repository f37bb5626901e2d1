//! The towed cable inside the episode: laid at reset between the tow points, stepped after
//! the hulls every physics step, its pull turned into each hull's load, and read by the
//! monitor, the observation and the reference policy.

use super::Episode;
use crate::config::{EnvConfig, SweepModel};
use crate::geometry::{unit, Vec2};
use crate::plant::cable::{CableEnd, CableState};

impl Episode {
    /// Lays the cable between the vessels' tow points at reset (an arc bulging astern,
    /// moving with the hulls) when this episode tows one; otherwise clears it.
    pub(super) fn lay_cable(&mut self, cfg: &EnvConfig) {
        self.towing = cfg.sweep == SweepModel::Cable && self.num_vessels == 2;
        self.loads = [[0.0; 3]; 2];
        if !self.towing {
            self.cable = CableState::default();
            return;
        }
        let sc = self.headings;
        let [a, b] = self.tow_ends(cfg, &sc);
        let astern = -unit(self.usvs[0].state.psi);
        self.cable = CableState::settled(&cfg.cable, &a, &b, &astern);
        self.update_loads(cfg, &sc);
        // Trim each hull's jets for its drag plus the tow's surge load.
        for (usv, load) in self.usvs.iter_mut().zip(&self.loads) {
            *usv = crate::plant::Usv::trimmed_loaded(&cfg.usv, usv.state, load[0]);
        }
    }

    /// The tow point and its velocity of each vessel in its current state.
    fn tow_ends(&self, cfg: &EnvConfig, sc: &[(f64, f64); 2]) -> [CableEnd; 2] {
        let end = |i: usize| {
            let s = &self.usvs[i].state;
            let (position, velocity) =
                cfg.cable
                    .tow_point_motion(&s.position(), sc[i], s.u, s.v, s.r);
            CableEnd { position, velocity }
        };
        [end(0), end(1)]
    }

    /// One cable step with its ends at the hulls' new tow points, then the loads for the
    /// next hull step.
    pub(super) fn step_cable(&mut self, cfg: &EnvConfig, dt: f64) {
        let sc = self.headings;
        let [a, b] = self.tow_ends(cfg, &sc);
        self.cable.step(&cfg.cable, &a, &b, dt);
        self.update_loads(cfg, &sc);
    }

    fn update_loads(&mut self, cfg: &EnvConfig, sc: &[(f64, f64); 2]) {
        for ((load, sc), force) in self.loads.iter_mut().zip(sc).zip(&self.cable.end_force) {
            *load = cfg.cable.hull_load(*sc, force);
        }
    }

    /// Whether the cable is finite and inside its sound range (always, without one).
    pub(super) fn cable_is_sound(&self, cfg: &EnvConfig) -> bool {
        !self.towing || self.cable.is_sound(&cfg.cable)
    }

    /// The cable's tension and shape metrics of the current state, accumulated over `dt`
    /// \[s\] (0 at reset); returns the tension's excess over the working load, T/WLL − 1
    /// (0 at or below it, and without a cable).
    pub(super) fn monitor_cable(&mut self, cfg: &EnvConfig, dt: f64, v_b: &Vec2) -> f64 {
        if !self.towing {
            return 0.0;
        }
        let p = &cfg.cable;
        let c = &self.cable;
        let m = &mut self.metrics;
        m.tension_max = m.tension_max.max(c.max_tension);
        let speed = v_b.norm();
        let course = if speed > 1e-9 {
            v_b / speed
        } else {
            unit(self.usvs[0].state.psi)
        };
        let width = c.swept_width(p, &course);
        m.swept_width_min = m.swept_width_min.min(width);
        if dt > 0.0 {
            m.sum_tension += c.max_tension;
            m.sum_width += width;
            if c.max_tension > p.working_load {
                m.tension_over_limit_time += dt;
            }
            if c.end_tension[0] < p.slack_tension && c.end_tension[1] < p.slack_tension {
                m.cable_slack_time += dt;
            }
        }
        (c.max_tension / p.working_load - 1.0).max(0.0)
    }

    /// The axis-aligned box of the cable's nodes (an empty box without a cable).
    pub(super) fn cable_box(&self, cfg: &EnvConfig) -> NodeBox {
        let mut b = NodeBox {
            lo: Vec2::new(f64::INFINITY, f64::INFINITY),
            hi: Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        };
        for x in self.cable_nodes(cfg) {
            b.lo = b.lo.inf(x);
            b.hi = b.hi.sup(x);
        }
        b
    }

    /// The towed cable, if this episode tows one.
    pub fn cable(&self) -> Option<&CableState> {
        self.towing.then_some(&self.cable)
    }

    /// The cable's load on vessel `i` [surge N, sway N, yaw N·m] (what its autopilot feeds
    /// forward), if this episode tows one.
    pub fn tow_load(&self, i: usize) -> Option<&[f64; 3]> {
        self.towing.then(|| &self.loads[i])
    }

    /// The cable's node positions \[m\], empty without a cable.
    pub fn cable_nodes<'a>(&'a self, cfg: &EnvConfig) -> &'a [Vec2] {
        if self.towing {
            self.cable.nodes(&cfg.cable)
        } else {
            &[]
        }
    }
}

/// An axis-aligned box around the cable's nodes: a cheap lower bound of the distance from
/// a point to the cable, so obstacles far from it skip the per-segment distances.
#[derive(Debug, Clone, Copy)]
pub(super) struct NodeBox {
    lo: Vec2,
    hi: Vec2,
}

impl NodeBox {
    /// Distance [m] from `q` to the box (0 inside; ∞ for an empty box).
    pub(super) fn distance(&self, q: &Vec2) -> f64 {
        if self.lo.x > self.hi.x {
            return f64::INFINITY;
        }
        let dx = (self.lo.x - q.x).max(q.x - self.hi.x).max(0.0);
        let dy = (self.lo.y - q.y).max(q.y - self.hi.y).max(0.0);
        (dx * dx + dy * dy).sqrt()
    }
}
