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
        let [a, b] = self.tow_ends(cfg);
        let astern = -unit(self.usvs[0].state.psi);
        self.cable = CableState::laid(&cfg.cable, &a.position, &b.position, &astern, &a.velocity);
        self.update_loads(cfg);
    }

    /// The tow point and its velocity of each vessel in its current state.
    fn tow_ends(&self, cfg: &EnvConfig) -> [CableEnd; 2] {
        let end = |i: usize| {
            let s = &self.usvs[i].state;
            let (position, velocity) =
                cfg.cable
                    .tow_point_motion(&s.position(), s.psi, &s.velocity_ned(), s.r);
            CableEnd { position, velocity }
        };
        [end(0), end(1)]
    }

    /// One cable step with its ends at the hulls' new tow points, then the loads for the
    /// next hull step.
    pub(super) fn step_cable(&mut self, cfg: &EnvConfig, dt: f64) {
        let [a, b] = self.tow_ends(cfg);
        self.cable.step(&cfg.cable, &a, &b, dt);
        self.update_loads(cfg);
    }

    fn update_loads(&mut self, cfg: &EnvConfig) {
        for i in 0..2 {
            self.loads[i] = cfg
                .cable
                .hull_load(self.usvs[i].state.psi, &self.cable.end_force[i]);
        }
    }

    /// Whether the cable is finite and inside its sound range (always, without one).
    pub(super) fn cable_is_sound(&self, cfg: &EnvConfig) -> bool {
        !self.towing || self.cable.is_sound(&cfg.cable)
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

    /// The cable's node positions [m], empty without a cable.
    pub fn cable_nodes<'a>(&'a self, cfg: &EnvConfig) -> &'a [Vec2] {
        if self.towing {
            self.cable.nodes(&cfg.cable)
        } else {
            &[]
        }
    }
}
