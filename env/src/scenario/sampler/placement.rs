//! Placement of one obstacle on a collision course with the barycenter (module doc,
//! **Placement on a collision course** and **Start clearance and rejection**): the draw
//! of its relative course and speed for its situation, the time to CPA and miss distance,
//! the rejection of infeasible or overlapping draws and the deterministic fallback.

use std::f64::consts::PI;

use rand::Rng;

use super::params::closing_fraction;
use super::{SamplerParams, MAX_TRIES, MIN_OBSTACLE_GAP};
use crate::evaluation::Situation;
use crate::geometry::{unit, wrap_angle, Vec2};
use crate::scenario::spec::ObstacleSpec;
use crate::traffic::obstacle::Behaviour;
use crate::traffic::{Compliance, ComplianceMix};

/// A uniform draw in `[r[0], r[1]]` (a point interval gives its point).
#[inline]
pub(super) fn uniform(rng: &mut impl Rng, r: [f64; 2]) -> f64 {
    r[0] + (r[1] - r[0]) * rng.random::<f64>()
}

/// The draws of one obstacle. Situations are the one-obstacle kinds
/// ([`EncounterKind::Single`](super::EncounterKind::Single)); `Situation::None`, which
/// `validate` rejects, would be drawn like overtaking.
impl SamplerParams {
    /// The speed-range field that governs `kind` (for error messages).
    pub(super) fn speed_field(&self, kind: Situation) -> &'static str {
        match kind {
            Situation::Static => "speed",
            Situation::BeingOvertaken => "being_overtaken_speed_fraction_range",
            _ => "speed_fraction_range",
        }
    }

    /// The speed-fraction range of `kind` [–].
    fn fraction_range(&self, kind: Situation) -> [f64; 2] {
        match kind {
            Situation::Static => [0.0, 0.0],
            Situation::BeingOvertaken => self.being_overtaken_speed_fraction_range,
            _ => self.speed_fraction_range,
        }
    }

    /// Draws the relative course δ = χ_o − γ [rad] and speed fraction f of a one-obstacle
    /// `kind`.
    fn draw_motion(&self, kind: Situation, rng: &mut impl Rng) -> (f64, f64) {
        let delta = match kind {
            Situation::Static => 0.0,
            Situation::HeadOn => {
                PI + self.head_on_tolerance_deg.to_radians() * (2.0 * rng.random::<f64>() - 1.0)
            }
            Situation::CrossingGiveWay => -uniform(rng, self.crossing_angle_range_deg).to_radians(),
            Situation::CrossingStandOn => uniform(rng, self.crossing_angle_range_deg).to_radians(),
            Situation::Overtaking | Situation::BeingOvertaken | Situation::None => {
                self.overtaking_tolerance_deg.to_radians() * (2.0 * rng.random::<f64>() - 1.0)
            }
        };
        let f = uniform(rng, self.fraction_range(kind));
        (delta, f)
    }

    /// The relative course [rad] and speed fraction of `kind` with the largest closing
    /// speed `‖v_o − v_b‖`: the largest |δ| of the kind's range (cos is decreasing on
    /// [0, π]) and whichever end of the speed range closes faster.
    pub(super) fn fastest_closing(&self, kind: Situation) -> (f64, f64) {
        let delta = match kind {
            Situation::Static => 0.0,
            Situation::HeadOn => PI,
            Situation::CrossingGiveWay => -self.crossing_angle_range_deg[1].to_radians(),
            Situation::CrossingStandOn => self.crossing_angle_range_deg[1].to_radians(),
            Situation::Overtaking | Situation::BeingOvertaken | Situation::None => {
                self.overtaking_tolerance_deg.to_radians()
            }
        };
        let [lo, hi] = self.fraction_range(kind);
        let f = if closing_fraction(delta, lo) > closing_fraction(delta, hi) {
            lo
        } else {
            hi
        };
        (delta, f)
    }

    /// The compliance probabilities of reactive obstacles.
    pub(super) fn compliance_mix(&self) -> ComplianceMix {
        ComplianceMix {
            late_probability: self.late_probability,
            rogue_probability: self.rogue_probability,
            late_range: self.late_range,
        }
    }

    /// Draws one obstacle of the one-obstacle `kind` for path angle `gamma` [rad], placed
    /// clear of `placed` (module docs).
    pub(super) fn sample_obstacle(
        &self,
        kind: Situation,
        gamma: f64,
        placed: &[ObstacleSpec],
        rng: &mut impl Rng,
    ) -> ObstacleSpec {
        let radius = uniform(rng, self.radius_range);
        for _ in 0..MAX_TRIES {
            let (delta, f) = self.draw_motion(kind, rng);
            if let Some(o) = self.place(kind, gamma, delta, f, radius, placed, false, rng) {
                return o;
            }
        }
        let (delta, f) = self.fastest_closing(kind);
        self.place(kind, gamma, delta, f, radius, placed, true, rng)
            .expect("the fallback placement always succeeds")
    }

    /// Places an obstacle of relative course `delta` [rad], speed fraction `f` and radius
    /// `radius` [m] on a collision course; `None` if it cannot start `min_start_distance`
    /// away or overlaps `placed` (unless `fallback`, which takes `t_c = tcpa_range[1]` and
    /// accepts any overlap with other obstacles).
    #[allow(clippy::too_many_arguments)]
    fn place(
        &self,
        kind: Situation,
        gamma: f64,
        delta: f64,
        f: f64,
        radius: f64,
        placed: &[ObstacleSpec],
        fallback: bool,
        rng: &mut impl Rng,
    ) -> Option<ObstacleSpec> {
        let u_d = self.speed;
        let v_b = unit(gamma) * u_d;
        let chi = wrap_angle(gamma + delta);
        let speed = f * u_d;
        let v_o = unit(chi) * speed;
        let v_rel = v_o - v_b;
        let closing = v_rel.norm();
        if closing < 1e-9 {
            return None;
        }
        let [t_lo, t_hi] = self.tcpa_range;
        let t_min = t_lo.max(self.min_start_distance / closing);
        if t_min > t_hi && !fallback {
            return None;
        }
        let t_c = if fallback {
            t_hi
        } else {
            t_min + (t_hi - t_min) * rng.random::<f64>()
        };
        let miss = uniform(rng, self.miss_distance_range);
        let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let normal = Vec2::new(-v_rel.y, v_rel.x) / closing;
        let p_c = v_b * t_c + normal * (side * miss);
        let p0 = p_c - v_o * t_c;
        if !fallback
            && placed.iter().any(|q| {
                (Vec2::new(q.position[0], q.position[1]) - p0).norm()
                    < q.radius + radius + MIN_OBSTACLE_GAP
            })
        {
            return None;
        }
        // A reactive episode (reactive_probability > 0) draws two numbers more per moving
        // obstacle, whatever their outcome: reactive or not, then its compliance. A
        // non-reactive one draws exactly what it always did.
        let (reactive, compliance) = if kind != Situation::Static && self.reactive_probability > 0.0
        {
            let reactive = rng.random::<f64>() < self.reactive_probability;
            (reactive, self.compliance_mix().draw(rng))
        } else {
            (false, Compliance::Compliant)
        };
        let behaviour = match kind {
            Situation::Static => Behaviour::Static,
            Situation::BeingOvertaken => Behaviour::ConstantVelocity,
            _ => {
                if rng.random::<f64>() < self.random_maneuver_probability {
                    Behaviour::RandomManeuver
                } else {
                    Behaviour::ConstantVelocity
                }
            }
        };
        let behaviour = if reactive {
            Behaviour::Colregs
        } else {
            behaviour
        };
        let (course_deg, speed) = if kind == Situation::Static {
            (0.0, 0.0)
        } else {
            (chi.to_degrees(), speed)
        };
        Some(ObstacleSpec {
            position: [p0.x, p0.y],
            course_deg,
            speed,
            radius,
            behaviour,
            compliance: reactive.then(|| compliance.kind()),
            late_range: match compliance {
                Compliance::Late { range } if reactive => Some(range),
                _ => None,
            },
            ..ObstacleSpec::default()
        })
    }
}
