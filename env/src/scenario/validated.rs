//! [`Scenario`]: a [`ScenarioSpec`] parsed once under an [`EnvConfig`] into what an episode
//! starts from — NED positions, radians, the start state and the obstacles with their
//! helms — with every check done, so that [`Episode::new`](crate::episode::Episode::new)
//! and [`Episode::reset`](crate::episode::Episode::reset) cannot fail ("parse, don't
//! validate").
//!
//! A scenario read from a file holds its waypoints as one shared list
//! ([`Waypoints::Shared`]): every episode (and reference policy) started from it shares
//! that list instead of copying it. The sampler writes sampled scenarios into a reused
//! `Scenario` with an owned two-waypoint buffer
//! ([`SamplerParams::sample_into`](crate::scenario::sampler::SamplerParams::sample_into)).
//!
//! A `Scenario` is valid for the config it was built under: its start positions follow the
//! formation `nsb.sigma_fd_p`, its clear start `vessel_radius`, its target helms the
//! `traffic` presets validated at `dt`, its vessel count `num_vessels`. An episode started
//! from it under another config uses those precomputed values as they are.

use std::sync::Arc;

use super::clear_start;
use super::spec::{ObstacleSpec, ScenarioSpec, StartSpec};
use crate::config::EnvConfig;
use crate::error::{ConfigError, Result};
use crate::geometry::{angle_of, rotate, wrap_angle, Vec2};
use crate::guidance::path::Waypoints;
use crate::limits::MAX_VESSELS;
use crate::traffic::obstacle::ObstacleState;
use crate::traffic::ObstacleSet;

/// What the sampler draws for [`Scenario::assign_sampled`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sampled<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// Room reserved for the name \[bytes\], so names of other lengths later fit.
    pub name_capacity: usize,
    /// Episode length \[s\].
    pub duration: f64,
    /// Desired along-path speed U_d [m/s].
    pub speed: f64,
    /// End of the straight two-waypoint path from (0, 0) \[m\].
    pub end: Vec2,
    /// The obstacles.
    pub obstacles: &'a [ObstacleSpec],
}

/// A validated scenario under a config (module doc).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scenario {
    name: String,
    description: String,
    /// Episode length \[s\].
    duration: f64,
    num_vessels: usize,
    /// Desired along-path speed U_d [m/s].
    speed: f64,
    waypoints: Waypoints,
    /// Sum of the leg lengths \[m\].
    route_length: f64,
    obstacles: ObstacleSet,
    /// Initial position of each vessel \[m\] (only `num_vessels` in use).
    starts: [Vec2; MAX_VESSELS],
    /// Angle of the first leg γ_0 \[rad\].
    gamma0: f64,
    /// Initial heading of every vessel ψ_0 \[rad\].
    heading: f64,
}

impl Default for Scenario {
    /// [`ScenarioSpec::default`] (an empty straight-north scenario of two vessels) under
    /// the default config: a buffer for
    /// [`SamplerParams::sample_into`](crate::scenario::sampler::SamplerParams::sample_into).
    fn default() -> Self {
        Self::new(&ScenarioSpec::default(), &EnvConfig::default())
            .expect("the default scenario is valid under the default config")
    }
}

impl Scenario {
    /// `spec` validated under `cfg`: every number of the spec ([`ScenarioSpec::validate`]),
    /// its vessel count against `cfg.num_vessels`, the helm of each reactive target
    /// ([`ObstacleSpec::target_helm`], at `cfg.dt`), and a clear start (the hulls clear of
    /// each other, no obstacle overlapping a hull or the sweep at t = 0:
    /// [`clear_start`]). Errors name the field.
    pub fn new(spec: &ScenarioSpec, cfg: &EnvConfig) -> Result<Self> {
        spec.validate()?;
        if spec.num_vessels != cfg.num_vessels {
            return Err(ConfigError::Inconsistent {
                fields: "num_vessels".into(),
                reason: format!(
                    "the scenario has {} vessels but the config {}",
                    spec.num_vessels, cfg.num_vessels
                ),
            });
        }
        let waypoints: Arc<[Vec2]> = spec.waypoints_ned().into();
        let mut s = Self {
            name: spec.name.clone(),
            description: spec.description.clone(),
            duration: spec.duration,
            num_vessels: spec.num_vessels,
            speed: spec.path.speed,
            waypoints: Waypoints::Shared(waypoints),
            route_length: 0.0,
            obstacles: ObstacleSet::default(),
            starts: [Vec2::zeros(); MAX_VESSELS],
            gamma0: 0.0,
            heading: 0.0,
        };
        s.finish(cfg, &spec.start, &spec.obstacles)?;
        Ok(s)
    }

    /// Writes a sampled scenario into this buffer, reusing its allocations: `cfg.num_vessels`
    /// vessels on the straight from (0, 0) to `s.end`, no start perturbation, and what
    /// [`Sampled`] gives; then the same helms and clear-start check as [`Scenario::new`].
    /// The numbers must be valid (the sampler's parameters validated); allocates only on
    /// error, or to grow a buffer.
    pub(crate) fn assign_sampled(&mut self, cfg: &EnvConfig, s: &Sampled<'_>) -> Result<()> {
        self.name.clear();
        self.name.reserve(s.name_capacity.max(s.name.len()));
        self.name.push_str(s.name);
        self.description.clear();
        self.duration = s.duration;
        self.num_vessels = cfg.num_vessels;
        self.speed = s.speed;
        let ends = [Vec2::zeros(), s.end];
        self.waypoints.assign_from(2, |i| ends[i]);
        self.finish(cfg, &StartSpec::default(), s.obstacles)
    }

    /// The derived start: route length, γ_0, start positions and heading, the obstacles
    /// and their helms, and the clear-start check.
    fn finish(
        &mut self,
        cfg: &EnvConfig,
        start: &StartSpec,
        obstacles: &[ObstacleSpec],
    ) -> Result<()> {
        let w = self.waypoints.as_slice();
        self.route_length = (1..w.len()).map(|i| (w[i] - w[i - 1]).norm()).sum();
        (self.starts, self.gamma0) = start_positions(cfg, self.num_vessels, w, start);
        self.heading = wrap_angle(self.gamma0 + start.heading_deg.to_radians());
        self.obstacles.clear();
        for (i, o) in obstacles.iter().enumerate() {
            let helm = o.target_helm(i, cfg)?;
            let state = ObstacleState::new(
                Vec2::new(o.position[0], o.position[1]),
                o.course_deg.to_radians(),
                o.speed,
                o.radius,
                o.behaviour,
            );
            self.obstacles.push(state, helm)?;
        }
        clear_start::check(cfg, self.num_vessels, &self.obstacles, &self.starts)
    }

    /// A short name (tables and figures).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// What the scenario shows.
    pub fn description(&self) -> &str {
        &self.description
    }
    /// Episode length \[s\]; the episode is truncated after it.
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Number of vessels (1 or 2).
    pub fn num_vessels(&self) -> usize {
        self.num_vessels
    }
    /// Desired along-path speed U_d [m/s].
    pub fn desired_speed(&self) -> f64 {
        self.speed
    }
    /// The barycenter path's waypoints \[m\], NED.
    pub fn waypoints(&self) -> &Waypoints {
        &self.waypoints
    }
    /// Sum of the route's leg lengths \[m\].
    pub fn route_length(&self) -> f64 {
        self.route_length
    }
    /// The obstacles at t = 0, with the helms of the reactive ones.
    pub fn obstacles(&self) -> &ObstacleSet {
        &self.obstacles
    }
    /// Initial position of each vessel \[m\].
    pub fn start_positions(&self) -> &[Vec2] {
        &self.starts[..self.num_vessels]
    }
    /// Angle of the first leg γ_0 \[rad\] (the formation's initial frame).
    pub fn first_leg_angle(&self) -> f64 {
        self.gamma0
    }
    /// Initial heading of every vessel ψ_0 \[rad\]: γ_0 turned by the start perturbation.
    pub fn start_heading(&self) -> f64 {
        self.heading
    }
    /// Heap bytes this scenario owns alone: name, description and an owned waypoint
    /// buffer (a shared list is [`Scenario::shared_bytes`]).
    pub fn heap_bytes(&self) -> usize {
        self.name.capacity() + self.description.capacity() + self.waypoints.heap_bytes()
    }
    /// Bytes of the shared waypoint list (0 when owned), held once however many episodes
    /// use it.
    pub fn shared_bytes(&self) -> usize {
        self.waypoints.shared_bytes()
    }
}

/// Initial vessel positions for `num_vessels` vessels on waypoints `w` under `cfg`
/// (barycenter on the first waypoint moved by `start`, vessels in their formation slots)
/// and the first leg's angle \[rad\].
fn start_positions(
    cfg: &EnvConfig,
    num_vessels: usize,
    w: &[Vec2],
    start: &StartSpec,
) -> ([Vec2; MAX_VESSELS], f64) {
    let gamma0 = angle_of(&(w[1] - w[0]));
    let s = start;
    let p_b = w[0] + rotate(gamma0, &Vec2::new(s.along_track, s.cross_track));
    let slot = cfg.nsb.sigma_fd_p + Vec2::new(s.formation_error[0], s.formation_error[1]);
    let offset = rotate(gamma0, &slot);
    let mut out = [p_b; MAX_VESSELS];
    if num_vessels == 2 {
        out[0] = p_b + offset;
        out[1] = p_b - offset;
    }
    (out, gamma0)
}
