//! Seeded encounter sampler (design spec §7.5): one random COLREGs encounter per episode, written
//! into a reused [`Scenario`] without allocating, so the vectorised environment can
//! reset episodes inside its step loop. This module draws the kind and the path and fills
//! the scenario; one concern per submodule:
//!
//! - [`kind`]: what is set up, [`EncounterKind`] — a [`crate::evaluation::Situation`] or traffic;
//! - [`params`]: the parameters, [`SamplerParams`], declared once with their docs, units and
//!   defaults (the table of [`SamplerParams::describe`]), and their validation;
//! - [`placement`]: one obstacle on a collision course.
//!
//! # What a sample is
//!
//! A straight two-waypoint path from `(0, 0)` of length `path_length` at path angle γ
//! (uniform in (−π, π] by default), desired speed U_d = `speed`, `num_vessels` vessels,
//! episode length `duration`, no `[config]` overrides and a zero `[start]` perturbation;
//! and one obstacle (or 2..=`max_obstacles` for [`EncounterKind::Traffic`]) on a
//! collision course with the **barycenter**.
//!
//! # Placement on a collision course
//!
//! The nominal barycenter starts at the origin and moves along the path at constant
//! velocity `v_b = U_d·e(γ)`. For each obstacle the sampler draws its course χ_o and speed
//! `u_o = f·U_d` from the kind's ranges (table below), so the relative velocity is
//! `v_rel = v_o − v_b`; then a time to CPA `t_c` and a miss distance `d`, with a random
//! passing side `s = ±1`. The CPA point is
//! `p_c = v_b·t_c + s·d·n`, with `n` the unit normal of `v_rel`, and the obstacle starts
//! at `p_o(0) = p_c − v_o·t_c`. Both moving at constant velocity, the relative position is
//! `s·d·n + v_rel·(t − t_c)`, so [`crate::geometry::cpa`] gives exactly `t_CPA = t_c` and
//! `d_CPA = d` (the offset is normal to the relative velocity, not to the path, which is
//! what makes both exact; for a static obstacle the two coincide).
//!
//! # Start clearance and rejection
//!
//! Every obstacle must start at least `min_start_distance` (default 300 m, the thesis'
//! collision-avoidance range d_ca of chapter 8) from the barycenter, so the encounter
//! starts before the avoidance range and no obstacle overlaps a vessel: by the hull
//! distance of the clear-start rule ([`crate::scenario::clear_start`]), `validate`
//! requires `min_start_distance > radius_range[1] + ‖nsb.sigma_fd_p‖ + vessel_radius` for
//! the default formation (40 m wide, hulls of radius 5 m: 25 m) and `validate_for` for
//! the config's. Since the start distance is at
//! least `‖v_rel‖·t_c`, `t_c` is drawn uniformly in
//! `[max(tcpa_range[0], min_start_distance/‖v_rel‖), tcpa_range[1]]` — the time to CPA is
//! uniform on the feasible part of its range. A course/speed draw for which that interval
//! is empty (a slow overtaking) is rejected and redrawn; so is, in traffic, an obstacle
//! that would start within [`MIN_OBSTACLE_GAP`] of another's surface. After
//! [`MAX_TRIES`] rejections (probability below 1e-18 with the defaults) the sampler falls
//! back to the kind's fastest-closing course and speed with `t_c = tcpa_range[1]`, which
//! [`SamplerParams::validate`] guarantees clears `min_start_distance` (obstacles may then
//! overlap each other, which is harmless: obstacles do not interact). Every draw comes from
//! the RNG passed in, in a fixed order, so the same RNG state gives the same scenario bit
//! for bit.
//!
//! # Kinds (relative course δ = χ_o − γ, f = u_o/U_d)
//!
//! | kind | δ | f | obstacle starts |
//! |---|---|---|---|
//! | `static` | — (course 0) | 0 | on the path, `U_d·t_c` ahead, within the miss distance |
//! | `head_on` | π ± `head_on_tolerance_deg` | `speed_fraction_range` | ahead |
//! | `crossing_give_way` | −`crossing_angle_range_deg` (crossing from starboard to port) | `speed_fraction_range` | on own starboard side |
//! | `crossing_stand_on` | +`crossing_angle_range_deg` (from port to starboard) | `speed_fraction_range` | on own port side |
//! | `overtaking` | 0 ± `overtaking_tolerance_deg` | `speed_fraction_range` (slower) | ahead; own ship overtakes |
//! | `being_overtaken` | 0 ± `overtaking_tolerance_deg` | `being_overtaken_speed_fraction_range` (faster) | astern; it overtakes own ship |
//! | `traffic` | 2..=`max_obstacles` obstacles, each of a one-obstacle kind (see `weights`) | | |
//!
//! `being_overtaken` obstacles are faster than the USV, which **breaks Assumption 3.5**
//! (u_o,max < U): the thesis' CAA guarantee does not cover them (an obstacle that is
//! faster can always catch the vessel), and by COLREGs Rule 13 the overtaking obstacle
//! must keep out of the way. They always move at constant velocity: a `random_maneuver`
//! obstacle has its speed clamped to `ObstacleParams::u_max` (4 m/s by default) on its
//! first manoeuvre, which would stop it overtaking.
//!
//! The default crossing range starts at 67.5° (= 3π/8): below it the thesis'
//! course-difference classifier (5.24) would call the encounter overtaking while the
//! relative-bearing classifier of the metrics (erratum E16) calls it crossing; starting there keeps
//! the baseline and the evaluation in agreement on every sampled crossing.
//!
//!
//! # Parameters
//!
//! [`SamplerParams`]: every field has a default; its doc gives the meaning, unit and
//! default, and [`SamplerParams::describe`] prints them as a table with the current values.

use std::f64::consts::{PI, TAU};

use rand::Rng;

use super::spec::{ObstacleSpec, PathSpec, ScenarioSpec, StartSpec};
use super::validated::Sampled;
use super::Scenario;
use crate::config::EnvConfig;
use crate::error::Result;
use crate::evaluation::Situation;
use crate::geometry::{unit, wrap_angle, Vec2};

pub mod kind;
pub mod params;
pub mod placement;

pub use kind::EncounterKind;
pub use params::SamplerParams;

/// Most obstacles a sampled scenario can have [–]: [`crate::limits::MAX_OBSTACLES`]
/// (8), which a scenario may not exceed.
pub const MAX_SAMPLED_OBSTACLES: usize = crate::limits::MAX_OBSTACLES;

/// Least gap between the surfaces of two obstacles of a `traffic` encounter at the
/// start \[m\].
pub const MIN_OBSTACLE_GAP: f64 = 10.0;

/// Longest [`EncounterKind::name`] in bytes (`crossing_give_way`), reserved once in
/// the name of a [`Scenario`] buffer.
const MAX_NAME_LEN: usize = 17;

/// Draws of course and speed (and, in traffic, placement) per obstacle before the
/// deterministic fallback (module docs).
pub const MAX_TRIES: usize = 64;

/// Default episode length as a multiple of the nominal path time `path_length/speed`.
pub const DURATION_FACTOR: f64 = 1.3;

impl SamplerParams {
    /// Picks an index of `kinds` by `weights` (uniform if empty or not `weighted`), among
    /// the entries `admit` accepts; `None` if no admitted entry has positive weight.
    fn pick(
        &self,
        rng: &mut impl Rng,
        admit: impl Fn(EncounterKind) -> bool,
        weighted: bool,
    ) -> Option<usize> {
        let weight = |i: usize| {
            if !admit(self.kinds[i]) {
                0.0
            } else if self.weights.is_empty() || !weighted {
                1.0
            } else {
                self.weights[i]
            }
        };
        let total: f64 = (0..self.kinds.len()).map(weight).sum();
        if total <= 0.0 {
            return None;
        }
        let x = rng.random::<f64>() * total;
        let mut acc = 0.0;
        let mut last = None;
        for i in 0..self.kinds.len() {
            let w = weight(i);
            if w > 0.0 {
                acc += w;
                last = Some(i);
                if x < acc {
                    return Some(i);
                }
            }
        }
        last
    }

    /// Every draw of one encounter, in the fixed order (module doc): the kind, the path
    /// angle, the obstacles. Allocates nothing.
    fn draw(&self, rng: &mut impl Rng) -> Draw {
        let kind = self
            .pick(rng, |_| true, true)
            .map_or(EncounterKind::Single(Situation::Static), |i| self.kinds[i]);
        let gamma = if self.random_path_angle {
            // u ∈ [0, 1) gives π − 2πu ∈ (−π, π].
            PI - TAU * rng.random::<f64>()
        } else {
            wrap_angle(self.path_angle_deg.to_radians())
        };
        let mut d = Draw {
            kind,
            end: unit(gamma) * self.path_length,
            obstacles: [ObstacleSpec::default(); MAX_SAMPLED_OBSTACLES],
            len: 0,
        };
        match kind {
            EncounterKind::Traffic => {
                let n = rng.random_range(2..=self.max_obstacles);
                for _ in 0..n {
                    let single = |k: EncounterKind| k != EncounterKind::Traffic;
                    let sub = self
                        .pick(rng, single, true)
                        .or_else(|| self.pick(rng, single, false))
                        .and_then(|i| self.kinds[i].situation())
                        .unwrap_or_else(|| {
                            Situation::ENCOUNTERS[rng.random_range(0..Situation::ENCOUNTERS.len())]
                        });
                    let o = self.sample_obstacle(sub, gamma, &d.obstacles[..d.len], rng);
                    d.obstacles[d.len] = o;
                    d.len += 1;
                }
            }
            EncounterKind::Single(situation) => {
                d.obstacles[0] = self.sample_obstacle(situation, gamma, &[], rng);
                d.len = 1;
            }
        }
        d
    }

    /// Samples one encounter into `out` under `cfg`, reusing its allocations: after the
    /// first call on a buffer nothing allocates. Writes a straight two-waypoint path from
    /// (0, 0), speed, duration, `cfg.num_vessels` vessels, the obstacles (with the helms
    /// of reactive ones), `name` = the kind's [`EncounterKind::name`], an empty
    /// description and a zero start perturbation; the scenario passes the same
    /// clear-start check against `cfg` as a file's ([`Scenario::new`]). Returns the kind
    /// drawn. The parameters must have passed [`Self::validate_for`] with `cfg`, which
    /// makes the check pass; an error (allocating) means they did not, and leaves `out` a
    /// scenario that starts in a collision.
    pub fn sample_into(
        &self,
        cfg: &EnvConfig,
        rng: &mut impl Rng,
        out: &mut Scenario,
    ) -> Result<EncounterKind> {
        let d = self.draw(rng);
        let sampled = Sampled {
            name: d.kind.name(),
            name_capacity: MAX_NAME_LEN,
            duration: self.duration(),
            speed: self.speed,
            end: d.end,
            obstacles: &d.obstacles[..d.len],
        };
        out.assign_sampled(cfg, &sampled)?;
        Ok(d.kind)
    }

    /// The same draws as [`Self::sample_into`] as a [`ScenarioSpec`] of
    /// `self.num_vessels` vessels (allocates; for tools, files and tests).
    pub fn sample(&self, rng: &mut impl Rng) -> (EncounterKind, ScenarioSpec) {
        let d = self.draw(rng);
        let spec = ScenarioSpec {
            name: d.kind.name().to_owned(),
            description: String::new(),
            duration: self.duration(),
            num_vessels: self.num_vessels,
            path: PathSpec {
                waypoints: vec![[0.0, 0.0], [d.end.x, d.end.y]],
                speed: self.speed,
            },
            obstacles: d.obstacles[..d.len].to_vec(),
            start: StartSpec::default(),
            config: toml::Table::new(),
        };
        (d.kind, spec)
    }
}

/// What [`SamplerParams::draw`] drew: the kind, the path's end \[m\] (it starts at the
/// origin) and the obstacles.
struct Draw {
    kind: EncounterKind,
    end: Vec2,
    obstacles: [ObstacleSpec; MAX_SAMPLED_OBSTACLES],
    len: usize,
}

#[cfg(test)]
mod tests;
