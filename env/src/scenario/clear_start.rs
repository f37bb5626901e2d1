//! The clear-start rule, in one place: at t = 0 the two hulls do not overlap each other,
//! no obstacle overlaps a hull or the sweep, and a towed cable is longer than the tow
//! points' distance — else the episode would end (or its cable break) before it began.
//! The distances are those of the collision check of every step (a hull is a circle of
//! `vessel_radius`, the sweep the segment between the two hulls' centres).
//!
//! [`Scenario`](super::Scenario) refuses a start that breaks the rule (`check`); the
//! sampler's parameters are validated by the same hull distance ([`hull_gap`]) at the
//! nearest an obstacle can start, so that no sampled scenario can break it
//! ([`SamplerParams::validate_for`](super::sampler::SamplerParams::validate_for)).

use crate::config::{EnvConfig, SweepModel};
use crate::error::{ConfigError, Result};
use crate::geometry::{segment_distance, Vec2};
use crate::traffic::ObstacleSet;

/// Surface distance between an obstacle and a hull \[m\]: their centres `centre_distance`
/// \[m\] apart, the obstacle of radius `obstacle_radius` \[m\], the hull of `vessel_radius`
/// \[m\]. Negative when they overlap.
#[inline]
pub fn hull_gap(centre_distance: f64, obstacle_radius: f64, vessel_radius: f64) -> f64 {
    centre_distance - obstacle_radius - vessel_radius
}

/// Least distance between the two hulls' centres \[m\] for them not to overlap: twice
/// `vessel_radius` \[m\].
#[inline]
pub fn min_hull_distance(vessel_radius: f64) -> f64 {
    2.0 * vessel_radius
}

/// Refuses a start of `n` vessels at `starts` \[m\] with `obstacles` under `cfg` that breaks
/// the clear-start rule (module doc), with an error naming what overlaps, the distance and
/// the least one expected. Allocates only on error.
pub(crate) fn check(
    cfg: &EnvConfig,
    n: usize,
    obstacles: &ObstacleSet,
    starts: &[Vec2],
) -> Result<()> {
    let starts = &starts[..n];
    if let [p0, p1] = starts {
        let d = (p0 - p1).norm();
        let min = min_hull_distance(cfg.vessel_radius);
        if d < min {
            return Err(ConfigError::Inconsistent {
                fields: "start.formation_error, nsb.sigma_fd_p, vessel_radius".into(),
                reason: format!(
                    "vessels 0 and 1 overlap at t = 0 (their centres [{}, {}] and [{}, {}] \
                     are {d} m apart; expected at least 2 · vessel_radius = {min} m)",
                    p0.x, p0.y, p1.x, p1.y
                ),
            });
        }
        if cfg.sweep == SweepModel::Cable && d >= cfg.cable.length {
            // The tow points are on the centre lines; at the start both hulls head the
            // same way, so the tow points are as far apart as the hulls.
            return Err(ConfigError::Inconsistent {
                fields: "cable.length, start positions".into(),
                reason: format!(
                    "the cable ({} m) is shorter than the tow points' distance at t = 0 \
                     ({d:.1} m); expected cable.length greater than the vessels' start \
                     distance",
                    cfg.cable.length
                ),
            });
        }
    }
    for (j, o) in obstacles.states().iter().enumerate() {
        let p_o = o.position();
        for (i, p) in starts.iter().enumerate() {
            let d = hull_gap((p_o - p).norm(), o.radius, cfg.vessel_radius);
            if d < 0.0 {
                return Err(ConfigError::Inconsistent {
                    fields: format!("obstacles[{j}].position, obstacles[{j}].radius"),
                    reason: format!(
                        "obstacle {j} overlaps vessel {i} at t = 0 (surface distance {d} m; \
                         expected obstacle radius + vessel_radius = {} m clear of the hull \
                         centre at [{}, {}])",
                        o.radius + cfg.vessel_radius,
                        p.x,
                        p.y
                    ),
                });
            }
        }
        if let [p0, p1] = starts {
            let d = segment_distance(&p_o, p0, p1) - o.radius;
            if d < 0.0 {
                return Err(ConfigError::Inconsistent {
                    fields: format!("obstacles[{j}].position, obstacles[{j}].radius"),
                    reason: format!(
                        "obstacle {j} overlaps the sweep between the vessels at t = 0 \
                         (distance {d} m; expected the obstacle radius {} m clear of it)",
                        o.radius
                    ),
                });
            }
        }
    }
    Ok(())
}
