//! Collision detection, the episode metrics (design spec §7.4) and the bookkeeping of the
//! independent COLREGs evaluator: everything the episode measures of its state after each
//! physics step. What the measurement means for the agent is the reward's concern
//! ([`super::reward`]); whether it ends the episode, the step loop's.
//!
//! A collision is a hull within `vessel_radius` of an obstacle's circle, an obstacle's
//! circle touching the sweep span (the segment between the two vessels), or the two hulls
//! touching; the first one detected is kept.

use super::{Episode, MAX_EVALUATED, MAX_OBSTACLES, MAX_VESSELS};
use crate::config::{EnvConfig, SweepModel};
use crate::evaluation::{classify, EncounterEvaluator, Situation, Verdict};
use crate::geometry::{angle_of, cpa, segment_distance, unit, wrap_angle, Vec2};
use crate::guidance::nsb::formation_error_p;

/// What hit what. Its kind without the indices is [`CollisionKind`], whose code and name
/// (from the one vocabulary, [`crate::vocabulary`]) go into statistics rows and Python.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    strum::EnumDiscriminants,
    serde::Serialize,
    serde::Deserialize,
)]
#[strum_discriminants(
    name(CollisionKind),
    doc = "The kind of a [`Collision`] (0 none, 1 hull, 2 sweep, 3 inter-vessel).",
    derive(
        strum::IntoStaticStr,
        strum::EnumString,
        strum::VariantArray,
        strum::EnumCount,
        strum::Display,
        Hash
    ),
    strum(serialize_all = "snake_case")
)]
pub enum Collision {
    /// No collision.
    #[default]
    None,
    /// A vessel hull touched an obstacle.
    Hull {
        /// Vessel index (0 = Odin, 1 = Frigg).
        vessel: u8,
        /// Obstacle index in the scenario.
        obstacle: u8,
    },
    /// An obstacle touched the sweep span between the two vessels.
    Sweep {
        /// Obstacle index in the scenario.
        obstacle: u8,
    },
    /// The two hulls touched.
    InterVessel,
}

crate::named_enum!(CollisionKind, "collision", "collision kind");

impl Collision {
    /// The code of its kind: 0 none, 1 hull, 2 sweep, 3 inter-vessel (fixed-layout buffers).
    pub fn code(self) -> u8 {
        CollisionKind::from(self).code()
    }

    /// The snake-case name of its kind.
    pub fn name(self) -> &'static str {
        CollisionKind::from(self).name()
    }
}

/// Episode metrics (design spec §7.4), updated every physics step; final at the episode's end.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeMetrics {
    /// The collision that ended the episode, if any.
    pub collision: Collision,
    /// Minimum barycenter–obstacle centre distance \[m\] (the thesis' figure); ∞ without obstacles.
    pub min_barycenter_obstacle: f64,
    /// Minimum hull-surface to obstacle-surface distance over vessels and obstacles \[m\].
    pub min_vessel_obstacle: f64,
    /// Minimum sweep-span to obstacle-surface distance \[m\] (two vessels): the straight
    /// segment between the hulls, whatever the sweep model.
    pub min_sweep_obstacle: f64,
    /// Minimum towed-cable to obstacle-surface distance \[m\]: the cable's polyline
    /// (`sweep = "cable"`); ∞ without a cable.
    pub min_cable_obstacle: f64,
    /// Largest segment tension of the towed cable \[N\] (0 without a cable).
    pub tension_max: f64,
    /// Time with the cable's largest tension above `cable.working_load` \[s\].
    pub tension_over_limit_time: f64,
    /// Time with the cable slack: both end tensions below `cable.slack_tension` \[s\].
    pub cable_slack_time: f64,
    /// Smallest swept width of the cable, its span across the barycenter's course \[m\]
    /// (∞ without a cable).
    pub swept_width_min: f64,
    /// Maximum |cross-track error| \[m\].
    pub cross_track_max: f64,
    /// Maximum formation error ‖σ̃_f^p‖ \[m\].
    pub formation_max: f64,
    /// Minimum inter-vessel distance \[m\].
    pub inter_vessel_min: f64,
    /// Maximum inter-vessel distance \[m\].
    pub inter_vessel_max: f64,
    /// Minimum turning radius of the barycenter track, U_b/|χ̇_b| \[m\].
    pub min_turn_radius: f64,
    /// Maximum |yaw rate| over the vessels [rad/s].
    pub max_yaw_rate: f64,
    /// Time with a sweep limit violated \[s\].
    pub sweep_violation_time: f64,
    /// Time turning to port in a give-way or head-on situation \[s\].
    pub colregs_violation_time: f64,
    /// Situation of the first obstacle to come within the evaluation range (erratum E16).
    pub first_situation: Situation,
    /// Fraction of the route length covered along track, in [0, 1].
    pub progress: f64,
    /// Time to the last waypoint \[s\], if reached.
    pub time_to_goal: Option<f64>,
    /// Elapsed time \[s\].
    pub time: f64,
    /// Sum of rewards.
    pub episode_return: f64,
    /// Agent steps taken.
    pub agent_steps: u64,
    /// The episode ended on a numerical failure: some state became non-finite or left
    /// [`NUMERICAL_LIMITS`](super::NUMERICAL_LIMITS) (a diverging integration). It is then terminated with zero
    /// reward for that agent step, no goal, no success and a finite (sanitised)
    /// observation; `collision` stays `None`.
    pub numerical: bool,
    sum_cross2: f64,
    sum_form2: f64,
    pub(super) sum_tension: f64,
    pub(super) sum_width: f64,
    sum_speed: f64,
    sum_speed2: f64,
    samples: u64,
}

impl Default for EpisodeMetrics {
    fn default() -> Self {
        Self {
            collision: Collision::None,
            min_barycenter_obstacle: f64::INFINITY,
            min_vessel_obstacle: f64::INFINITY,
            min_sweep_obstacle: f64::INFINITY,
            min_cable_obstacle: f64::INFINITY,
            tension_max: 0.0,
            tension_over_limit_time: 0.0,
            cable_slack_time: 0.0,
            swept_width_min: f64::INFINITY,
            cross_track_max: 0.0,
            formation_max: 0.0,
            inter_vessel_min: f64::INFINITY,
            inter_vessel_max: 0.0,
            min_turn_radius: f64::INFINITY,
            max_yaw_rate: 0.0,
            sweep_violation_time: 0.0,
            colregs_violation_time: 0.0,
            first_situation: Situation::None,
            progress: 0.0,
            time_to_goal: None,
            time: 0.0,
            episode_return: 0.0,
            agent_steps: 0,
            numerical: false,
            sum_cross2: 0.0,
            sum_form2: 0.0,
            sum_tension: 0.0,
            sum_width: 0.0,
            sum_speed: 0.0,
            sum_speed2: 0.0,
            samples: 0,
        }
    }
}

impl EpisodeMetrics {
    /// RMS cross-track error \[m\].
    pub fn cross_track_rms(&self) -> f64 {
        rms(self.sum_cross2, self.samples)
    }
    /// RMS formation error \[m\].
    pub fn formation_rms(&self) -> f64 {
        rms(self.sum_form2, self.samples)
    }
    /// Mean over the episode of the cable's largest tension \[N\] (0 without a cable).
    pub fn tension_mean(&self) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            self.sum_tension / self.samples as f64
        }
    }
    /// Mean swept width of the cable \[m\] (0 without a cable).
    pub fn swept_width_mean(&self) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            self.sum_width / self.samples as f64
        }
    }
    /// Mean barycenter speed [m/s].
    pub fn speed_mean(&self) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            self.sum_speed / self.samples as f64
        }
    }
    /// Standard deviation of the barycenter speed [m/s].
    pub fn speed_std(&self) -> f64 {
        if self.samples == 0 {
            return 0.0;
        }
        let m = self.speed_mean();
        (self.sum_speed2 / self.samples as f64 - m * m)
            .max(0.0)
            .sqrt()
    }
    /// Reached the last waypoint without a collision.
    pub fn success(&self) -> bool {
        self.time_to_goal.is_some() && self.collision == Collision::None && !self.numerical
    }
}

fn rms(sum2: f64, n: u64) -> f64 {
    if n == 0 {
        0.0
    } else {
        (sum2 / n as f64).sqrt()
    }
}

/// What one update of the monitor measured, for the reward and the end of the episode.
#[derive(Debug, Clone, Copy)]
pub(super) struct Measured {
    /// Barycenter velocity along the path direction, v_b·e(γ_p) [m/s].
    pub along_velocity: f64,
    /// Cross-track error y_pb^p of the barycenter [m].
    pub cross_track: f64,
    /// Formation error ‖σ̃_f^p‖ [m]; `None` for one vessel.
    pub formation: Option<f64>,
    /// Hull-surface to obstacle-surface distance [m], `surface[j][i]` for obstacle j and
    /// vessel i (negative on a hull collision).
    pub surface: [[f64; MAX_VESSELS]; MAX_OBSTACLES],
    /// Obstacles in `surface`.
    pub num_obstacles: usize,
    /// Vessels in `surface`.
    pub num_vessels: usize,
    /// A sweep limit is violated (inter-vessel distance out of its band, or the
    /// barycenter turning tighter than `sweep_limits.min_turn_radius`).
    pub sweep_violation: bool,
    /// The barycenter turns to port in a give-way or head-on situation.
    pub port_turn: bool,
    /// How far the cable's largest tension is above its working load, T/WLL − 1 (0 at or
    /// below it, and without a cable).
    pub tension_excess: f64,
    /// The barycenter is abreast of the last waypoint.
    pub finished: bool,
}

impl Episode {
    /// Collisions, metrics and the evaluators of the current state; `dt` [s] is the time
    /// since the last update (0 at reset, when nothing is accumulated).
    pub(super) fn monitor(&mut self, cfg: &EnvConfig, dt: f64) -> Measured {
        let p_b = self.barycenter();
        let v_b = self.barycenter_velocity();
        let speed = v_b.norm();
        let gamma = self.view.point.gamma;
        let progress = self.route_progress(&p_b);
        let finished = self.route.finished();
        // Own system circle: the evaluator's ranges (and `colregs.range`) count from it.
        let r_sys = self.system_radius(cfg);
        let tension_excess = self.monitor_cable(cfg, dt, &v_b);
        let cable_box = self.cable_box(cfg);
        let m = &mut self.metrics;
        let along_velocity = v_b.dot(&unit(gamma));
        let cross = self.view.errors.y;
        m.cross_track_max = m.cross_track_max.max(cross.abs());
        let (p1, p2) = (self.usvs[0].state.position(), self.usvs[1].state.position());
        let mut form = 0.0;
        let mut formation = None;
        let mut sweep_violation = false;
        if self.num_vessels == 2 {
            form = formation_error_p(&cfg.nsb, &p1, &p2, self.formation_gamma).norm();
            let d12 = (p1 - p2).norm();
            m.inter_vessel_min = m.inter_vessel_min.min(d12);
            m.inter_vessel_max = m.inter_vessel_max.max(d12);
            sweep_violation |=
                d12 < cfg.sweep_limits.min_distance || d12 > cfg.sweep_limits.max_distance;
            if d12 < 2.0 * cfg.vessel_radius && m.collision == Collision::None {
                m.collision = Collision::InterVessel;
            }
            formation = Some(form);
            m.formation_max = m.formation_max.max(form);
        }
        // Barycenter track curvature from the course change over the step.
        let course = angle_of(&v_b);
        if dt > 0.0 && speed > 0.5 {
            let chi_dot = wrap_angle(course - self.prev_course) / dt;
            if chi_dot.abs() > 1e-9 {
                let radius = speed / chi_dot.abs();
                m.min_turn_radius = m.min_turn_radius.min(radius);
                sweep_violation |= radius < cfg.sweep_limits.min_turn_radius;
            }
        }
        self.prev_course = course;
        let mut port_turn = false;
        let mut surface = [[0.0; MAX_VESSELS]; MAX_OBSTACLES];
        for (j, row) in surface.iter_mut().enumerate().take(self.obstacles.len()) {
            let o = &self.obstacles.states()[j];
            let p_o = o.position();
            let d_b = (p_o - p_b).norm();
            m.min_barycenter_obstacle = m.min_barycenter_obstacle.min(d_b);
            for (i, usv) in self.usvs[..self.num_vessels].iter().enumerate() {
                let d = (p_o - usv.state.position()).norm() - o.radius - cfg.vessel_radius;
                m.min_vessel_obstacle = m.min_vessel_obstacle.min(d);
                row[i] = d;
                if d < 0.0 && m.collision == Collision::None {
                    m.collision = Collision::Hull {
                        vessel: i as u8,
                        obstacle: j as u8,
                    };
                }
            }
            if self.num_vessels == 2 {
                let d = segment_distance(&p_o, &p1, &p2) - o.radius;
                m.min_sweep_obstacle = m.min_sweep_obstacle.min(d);
                if cfg.sweep == SweepModel::Segment && d < 0.0 && m.collision == Collision::None {
                    m.collision = Collision::Sweep { obstacle: j as u8 };
                }
                if self.towing {
                    // Only an obstacle nearer the cable's box than the closest approach so
                    // far can lower it (or touch the cable).
                    let cutoff = m.min_cable_obstacle.max(0.0) + o.radius;
                    if cable_box.distance(&p_o) < cutoff {
                        let d = self.cable.distance_to(&cfg.cable, &p_o) - o.radius;
                        m.min_cable_obstacle = m.min_cable_obstacle.min(d);
                        if d < 0.0 && m.collision == Collision::None {
                            m.collision = Collision::Sweep { obstacle: j as u8 };
                        }
                    }
                }
            }
            let v_o = o.velocity();
            if self.situations[j] == Situation::None && d_b - r_sys <= cfg.colregs.range {
                self.situations[j] = classify(&p_b, &v_b, &p_o, &v_o, &cfg.colregs);
                if m.first_situation == Situation::None {
                    m.first_situation = self.situations[j];
                }
                // The independent evaluator of this encounter, with the system circle
                // (barycenter, R_sys) as own ship: ranges from it, collision below R_o.
                let slot = self.evaluator_of.iter().filter(|&&k| k != u8::MAX).count();
                if slot < MAX_EVALUATED {
                    self.evaluator_of[j] = slot as u8;
                    self.evaluators[slot] = EncounterEvaluator::start_as(
                        &cfg.evaluator,
                        self.situations[j],
                        r_sys,
                        self.t,
                        &p_b,
                        &v_b,
                        &p_o,
                        &v_o,
                    )
                    .with_collision_range(o.radius);
                }
            } else if let Some(e) = self.evaluators.get_mut(self.evaluator_of[j] as usize) {
                e.update(&cfg.evaluator, self.t, &p_b, &v_b, &p_o, &v_o);
            }
            if self.situations[j].requires_starboard()
                && d_b - r_sys <= cfg.colregs.range
                && cpa(&(p_o - p_b), &(v_o - v_b)).tcpa > 0.0
                && wrap_angle(course - gamma) < -cfg.colregs.port_turn_tolerance
            {
                port_turn = true;
            }
        }
        if sweep_violation {
            m.sweep_violation_time += dt;
        }
        if port_turn {
            m.colregs_violation_time += dt;
        }
        for usv in &self.usvs[..self.num_vessels] {
            m.max_yaw_rate = m.max_yaw_rate.max(usv.state.r.abs());
        }
        if dt > 0.0 {
            m.sum_cross2 += cross * cross;
            m.sum_form2 += form * form;
            m.sum_speed += speed;
            m.sum_speed2 += speed * speed;
            m.samples += 1;
        }
        m.time = self.t;
        m.progress = progress;
        Measured {
            along_velocity,
            cross_track: cross,
            formation,
            surface,
            num_obstacles: self.obstacles.len(),
            num_vessels: self.num_vessels,
            sweep_violation,
            port_turn,
            tension_excess,
            finished,
        }
    }

    /// Along-track distance covered on the waypoint legs, as a fraction of the route.
    fn route_progress(&self, p_b: &Vec2) -> f64 {
        let w = self.route.waypoints();
        let k = self.route.next_index();
        let done: f64 = (1..k).map(|i| (w[i] - w[i - 1]).norm()).sum();
        let leg = w[k] - w[k - 1];
        let along = (p_b - w[k - 1]).dot(&leg) / leg.norm();
        ((done + along.clamp(0.0, leg.norm())) / self.route_length).clamp(0.0, 1.0)
    }

    /// Metrics so far (final once the episode is done).
    pub fn metrics(&self) -> &EpisodeMetrics {
        &self.metrics
    }
    /// The independent COLREGs verdict of every obstacle's encounter so far (issue 7):
    /// `None` for obstacles that never came within the evaluation range (or beyond the
    /// first [`MAX_EVALUATED`] that did).
    pub fn verdicts(&self, cfg: &EnvConfig) -> impl Iterator<Item = Option<Verdict>> + '_ {
        let params = cfg.evaluator;
        self.evaluator_of[..self.obstacles.len()]
            .iter()
            .map(move |&k| {
                self.evaluators
                    .get(k as usize)
                    .filter(|e| e.is_started())
                    .map(|e| e.verdict(&params))
            })
    }
    /// Aggregate of [`Episode::verdicts`]: (mean score, number of encounters evaluated,
    /// number with a violation); a score of 1 when nothing was evaluated.
    pub fn colregs_summary(&self, cfg: &EnvConfig) -> (f64, usize, usize) {
        let (mut sum, mut n, mut bad) = (0.0, 0, 0);
        for v in self.verdicts(cfg).flatten() {
            sum += v.score;
            n += 1;
            bad += v.violation as usize;
        }
        (if n == 0 { 1.0 } else { sum / n as f64 }, n, bad)
    }
    /// The situation the independent classifier froze for each obstacle (erratum E16).
    pub fn situations(&self) -> &[Situation] {
        &self.situations[..self.obstacles.len()]
    }
}
