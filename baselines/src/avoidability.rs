//! Avoidability of one encounter: could *some* simple manoeuvre, flown through the real
//! plant, autopilot and sweep turn-rate limit, have avoided the collision?
//!
//! [`check`] first runs the encounter with the reference policy alone (the *reference
//! run*), then a grid of manoeuvres ([`AvoidabilityGrid`]). A manoeuvre holds, from its
//! start, an absolute barycenter course χ_m = χ_LOS(t_s) + offset (the nominal LOS course
//! at the start plus a fixed offset) and the speed `speed_factor`·U_d for `hold` seconds,
//! then hands back to the reference policy. It acts at the `guidance` level exactly as an
//! agent would, every decision step: `[wrap(χ_m − χ_LOS(t)) / max_course_offset,
//! unscale_centered(speed_factor·U_d, speed_min, U_d, speed_max)]`, clamped to [−1, 1] —
//! so the speed is clamped to `[action.speed_min, action.speed_max]` and the offset to
//! `±action.max_course_offset`. The reference policy's `act` is called every step during
//! the hold too (its action is discarded), so its mode machine and avoidance path keep
//! tracking the encounter and it takes over in a consistent state. Everything goes
//! through [`Episode::step`]; nothing is predicted or simplified.
//!
//! # Starts ([`ManoeuvreStart`])
//! - `encounter_start`: t_s = 0, the encounter's own start.
//! - `dca_entry`: the first decision step of the reference run at which some obstacle is
//!   within the reference policy's d_ca of the own system circle, ‖p_o − p_b‖ ≤ d_ca +
//!   R_sys (as [`crate::mode::perceive`] counts it). The run up to there *is* the
//!   reference run, so it is taken from a snapshot (clone of episode and policy), not
//!   re-simulated. Skipped (fewer manoeuvres `tried`) when no obstacle ever gets that
//!   close, and when it is already at t = 0 while `encounter_start` is in the grid (the
//!   runs would be the same).
//!
//! # Outcome ([`Avoidability`])
//! The clearance of a run is the least hull-surface or sweep-span to obstacle-surface
//! distance over the run \[m\] (`min(min_vessel_obstacle, min_sweep_obstacle)` of the
//! episode metrics; +∞ without obstacles; negative for a run that ended in a collision).
//! A run *avoids* when the episode ends (goal or time limit) without an obstacle
//! collision, without inter-vessel contact, and with clearance ≥ `min_clearance_m`. The
//! encounter is `avoidable` when the reference run or at least one grid manoeuvre avoids.
//! `best` is the avoiding grid manoeuvre of the largest clearance (the first in grid
//! order on ties), `best_clearance_m` its clearance; when no grid manoeuvre avoids, `best`
//! is `None` and `best_clearance_m` is the largest clearance of any tried manoeuvre (how
//! close the grid came; −∞ if none was tried). The whole grid is always run, so `avoided`
//! counts every avoiding manoeuvre. The result is a pure function of its inputs
//! (same inputs → bit-identical result); `check` runs on the calling thread — callers
//! parallelise over encounters (`colav_vec_env::VecEnv::avoidability`).
//!
//! # Default grid ([`AvoidabilityGrid::default`]): 234 manoeuvres
//!
//! | field | default | unit | meaning |
//! |---|---|---|---|
//! | `course_offsets_deg` | −90, −75, …, 75, 90 (13 values, step 15, with 0) | deg | χ_m − χ_LOS(t_s), + starboard |
//! | `speed_factors` | 0.4, 0.7, 1.0 | · U_d | held barycenter speed (2, 3.5, 5 m/s at U_d = 5 m/s) |
//! | `hold_times_s` | 60, 120, 180 | s | how long χ_m and the speed are held |
//! | `starts` | `encounter_start`, `dca_entry` | — | when the manoeuvre begins |
//! | `min_clearance_m` | 0 | m | least clearance of an avoiding run |
//!
//! Why these: at the sweep's turn-rate limit (2.2°/s) a 90° turn takes about 41 s, so a
//! 60 s hold is the shortest that reaches every offset before handing back; 180 s covers
//! the approach from d_ca entry (300 m from the system circle) to the CPA at closing
//! speeds ≥ 1.7 m/s — slower overtakings hand back before their CPA and the reference
//! policy, which tracked the encounter throughout, finishes them. Offsets beyond ±90° run
//! away from the obstacle, and against the sampled obstacles (mostly slower than U_d,
//! at most 1.4·U_d) a beam-on course reached sooner opens the passing distance faster;
//! the list can be widened to ±180°. 0.4·U_d is the action's least speed at U_d = 5 m/s
//! (`speed_min` = 2 m/s), so "slow right down" is in the grid, 1.0 is "keep speed";
//! factors above 1 are accepted (clamped to `speed_max`) but left out of the default to
//! keep it near 200 manoeuvres. `min_clearance_m`
//! = 0 makes "avoidable" mean "no contact", the criterion of the collision rate it is
//! reported beside.
//!
//! # Cost
//! One check runs the reference run and up to 234 manoeuvre episodes of the encounter at
//! dt = 0.1 s (the d_ca-entry ones from a snapshot, so without their prefix); no run is
//! cut short (obstacles may manoeuvre at random after their CPA). A check therefore costs
//! up to a few hundred episodes of stepping, fewer when d_ca is entered at t = 0 and the
//! d_ca-entry half is skipped; it is meant for the few collided encounters of a bench, not
//! for every encounter. The measured cost is in `docs/design/decisions.md`.
//!
//! # API
//! - Rust: [`check`]`(cfg, spec, rng, params, grid) -> Result<`[`Avoidability`]`>`;
//!   [`search`] (same arguments) returns every run's [`Outcome`] ([`Search`]), and
//!   [`Search::summarise`] makes the verdict. The encounter of an env seed comes from
//!   `colav_vec_env::VecEnv::encounter(seed)` (or [`crate::rollout::sample_encounter`]
//!   for the default sampler); `VecEnv::avoidability(&seeds, &grid)` checks many on the
//!   env's pool.
//! - Python: `NativeVecEnv.avoidability(seeds, grid=None) -> list[dict]` with keys
//!   `seed`, `avoidable`, `best_clearance` \[m\], `best` (None or `{start,
//!   course_offset_deg [deg], speed_factor [· U_d], hold_s [s]}`), `tried`, `avoided`,
//!   `reference_collided`, `reference_clearance` \[m\], `dca_entry_time` [s or None]
//!   (`_native.AVOIDABILITY_KEYS`); `_native.default_avoidability_grid() -> dict` (the
//!   fields of the table above). `grid` is a dict or TOML text over the defaults.
//!
//! # Errors
//! [`AvoidabilityGrid::validate`] names the field as `avoidability.<field>` (and the entry
//! as `avoidability.<field>[i]`) with what was expected: an empty list, a non-finite or
//! out-of-range value, a repeated entry; [`AvoidabilityGrid::from_table`] names a wrongly
//! typed value's key the same way, and an unknown key under `avoidability`.

use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{unscale_centered, Collision, Episode, EpisodeMetrics};
use colav_env::error::{check_range, ConfigError, Result};
use colav_env::geometry::wrap_angle;
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::EpisodeRng;
use serde::{Deserialize, Serialize};

use crate::mode::CaaParams;
use crate::policy::CaaNsbPolicy;
use crate::rollout::{run_to_end, Override};

/// The fields of [`AvoidabilityGrid`], as in TOML and Python.
pub const FIELDS: [&str; 5] = [
    "course_offsets_deg",
    "speed_factors",
    "hold_times_s",
    "starts",
    "min_clearance_m",
];

colav_env::named_enum! {
    ("start", "manoeuvre start", serde);
    /// When a manoeuvre begins. Named `encounter_start`, `dca_entry` in TOML and Python
    /// (`colav_env::vocabulary`).
    pub enum ManoeuvreStart {
        /// At t = 0, the encounter's own start.
        EncounterStart,
        /// At the first decision step of the reference run with an obstacle within d_ca of
        /// the own system circle (‖p_o − p_b‖ ≤ d_ca + R_sys).
        DcaEntry,
    }
}

/// The manoeuvres [`check`] tries (module table for the defaults and units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidabilityGrid {
    /// Course offsets χ_m − χ_LOS(t_s) \[deg\], + starboard, each in [−180, 180].
    pub course_offsets_deg: Vec<f64>,
    /// Held speeds as fractions of U_d [–], each in (0, 4]; the resulting speed is clamped
    /// to `[action.speed_min, action.speed_max]`.
    pub speed_factors: Vec<f64>,
    /// Hold times \[s\], each in (0, 1e5].
    pub hold_times_s: Vec<f64>,
    /// When manoeuvres begin (each at most once).
    pub starts: Vec<ManoeuvreStart>,
    /// Least clearance of an avoiding run \[m\], in [0, 1e4].
    pub min_clearance_m: f64,
}

impl Default for AvoidabilityGrid {
    fn default() -> Self {
        Self {
            course_offsets_deg: (-6..=6).map(|k| 15.0 * f64::from(k)).collect(),
            speed_factors: vec![0.4, 0.7, 1.0],
            hold_times_s: vec![60.0, 120.0, 180.0],
            starts: ManoeuvreStart::ALL.to_vec(),
            min_clearance_m: 0.0,
        }
    }
}

/// One manoeuvre of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Manoeuvre {
    /// When it begins.
    pub start: ManoeuvreStart,
    /// Course offset from the nominal LOS course at its start \[deg\], + starboard.
    pub course_offset_deg: f64,
    /// Held speed as a fraction of U_d [–].
    pub speed_factor: f64,
    /// How long course and speed are held \[s\].
    pub hold_s: f64,
}

/// How one run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The collision that ended it, if any.
    pub collision: Collision,
    /// Least hull/sweep-to-obstacle surface distance \[m\] (+∞ without obstacles).
    pub clearance_m: f64,
    /// Episode time at its end \[s\].
    pub time_s: f64,
}

impl Outcome {
    fn of(m: &EpisodeMetrics) -> Self {
        Self {
            collision: m.collision,
            clearance_m: m.min_vessel_obstacle.min(m.min_sweep_obstacle),
            time_s: m.time,
        }
    }

    /// No collision of any kind and at least `min_clearance_m` \[m\] of clearance.
    pub fn avoids(&self, min_clearance_m: f64) -> bool {
        self.collision == Collision::None && self.clearance_m >= min_clearance_m
    }

    /// Ended in an obstacle collision (hull or sweep).
    pub fn obstacle_collision(&self) -> bool {
        matches!(
            self.collision,
            Collision::Hull { .. } | Collision::Sweep { .. }
        )
    }
}

/// Every run of one check: the reference run and each tried manoeuvre, in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    /// The reference policy alone.
    pub reference: Outcome,
    /// Time of the d_ca entry in the reference run \[s\], if an obstacle came that close.
    pub dca_entry_time_s: Option<f64>,
    /// The tried manoeuvres and how each ended.
    pub runs: Vec<(Manoeuvre, Outcome)>,
}

/// The verdict on one encounter (module doc for the definitions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Avoidability {
    /// The reference run or some grid manoeuvre avoids.
    pub avoidable: bool,
    /// Clearance of `best` \[m\]; without an avoiding manoeuvre the largest clearance of
    /// any tried one (−∞ if none was tried); +∞ when there are no obstacles.
    pub best_clearance_m: f64,
    /// The avoiding grid manoeuvre of the largest clearance.
    pub best: Option<Manoeuvre>,
    /// Grid manoeuvres run.
    pub tried: usize,
    /// Grid manoeuvres that avoid.
    pub avoided: usize,
    /// The reference run ended in a collision (obstacle or inter-vessel).
    pub reference_collided: bool,
    /// Clearance of the reference run \[m\].
    pub reference_clearance_m: f64,
    /// Time of the d_ca entry in the reference run \[s\].
    pub dca_entry_time_s: Option<f64>,
}

impl AvoidabilityGrid {
    /// Checks every field; errors name `avoidability.<field>` and what was expected.
    pub fn validate(&self) -> Result<()> {
        list(
            "course_offsets_deg",
            &self.course_offsets_deg,
            "course offsets [deg], each in [-180, 180]",
            |f, v| check_range(f, v, -180.0, 180.0),
        )?;
        list(
            "speed_factors",
            &self.speed_factors,
            "speed factors [· U_d], each in (0, 4]",
            |f, v| {
                check_range(f, v, 0.0, 4.0)?;
                if v == 0.0 {
                    return Err(ConfigError::OutOfRange {
                        field: f.to_owned(),
                        value: v,
                        expected: "a number in (0, 4]".into(),
                    });
                }
                Ok(())
            },
        )?;
        list(
            "hold_times_s",
            &self.hold_times_s,
            "hold times [s], each in (0, 100000]",
            |f, v| colav_env::error::check_positive(f, v, 1e5),
        )?;
        if self.starts.is_empty() {
            return Err(empty("starts", "\"encounter_start\" and/or \"dca_entry\""));
        }
        for (i, s) in self.starts.iter().enumerate() {
            if let Some(k) = self.starts[..i].iter().position(|x| x == s) {
                return Err(ConfigError::Invalid {
                    field: format!("avoidability.starts[{i}]"),
                    message: format!("{:?} repeats entry {k}", s.name()),
                    expected: "each start at most once".into(),
                });
            }
        }
        check_range(
            "avoidability.min_clearance_m",
            self.min_clearance_m,
            0.0,
            1e4,
        )
    }

    /// A grid from a TOML table (a Python dict) over the defaults, validated; unknown keys
    /// are errors naming them.
    pub fn from_table(table: &toml::Table) -> Result<Self> {
        let parse = |t: toml::Table, field: String| {
            toml::Value::Table(t)
                .try_into::<AvoidabilityGrid>()
                .map_err(|e| ConfigError::Invalid {
                    field,
                    message: e.message().to_owned(),
                    expected: "AvoidabilityGrid fields course_offsets_deg, speed_factors, \
                               hold_times_s (lists of numbers), starts (a list of \
                               \"encounter_start\", \"dca_entry\"), min_clearance_m (a \
                               number); see colav_baselines::avoidability"
                        .into(),
                })
        };
        // A wrongly typed value is reported under its own key (serde names only the
        // type), an unknown key under `avoidability` (serde names the key).
        for (k, v) in table {
            let one = toml::Table::from_iter([(k.clone(), v.clone())]);
            let field = if FIELDS.contains(&k.as_str()) {
                format!("avoidability.{k}")
            } else {
                "avoidability".to_owned()
            };
            parse(one, field)?;
        }
        let g = parse(table.clone(), "avoidability".into())?;
        g.validate()?;
        Ok(g)
    }

    /// The grid as a TOML table (every field).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).unwrap_or_default()
    }

    /// Manoeuvres per start.
    pub fn per_start(&self) -> usize {
        self.course_offsets_deg.len() * self.speed_factors.len() * self.hold_times_s.len()
    }

    /// Every manoeuvre, in grid order: by start, then hold time, speed factor and course
    /// offset (the innermost), each in the order given.
    pub fn manoeuvres(&self) -> impl Iterator<Item = Manoeuvre> + '_ {
        self.starts.iter().flat_map(move |&start| {
            self.hold_times_s.iter().flat_map(move |&hold_s| {
                self.speed_factors.iter().flat_map(move |&speed_factor| {
                    self.course_offsets_deg
                        .iter()
                        .map(move |&course_offset_deg| Manoeuvre {
                            start,
                            course_offset_deg,
                            speed_factor,
                            hold_s,
                        })
                })
            })
        })
    }
}

fn empty(field: &str, expected: &str) -> ConfigError {
    ConfigError::Invalid {
        field: format!("avoidability.{field}"),
        message: "is empty".into(),
        expected: format!("at least one entry: {expected}"),
    }
}

/// Checks a non-empty list of distinct values with `each` (given `avoidability.field[i]`).
fn list(
    field: &str,
    values: &[f64],
    expected: &str,
    each: impl Fn(&str, f64) -> Result<()>,
) -> Result<()> {
    if values.is_empty() {
        return Err(empty(field, expected));
    }
    for (i, &v) in values.iter().enumerate() {
        each(&format!("avoidability.{field}[{i}]"), v)?;
        if let Some(k) = values[..i].iter().position(|&x| x == v) {
            return Err(ConfigError::Invalid {
                field: format!("avoidability.{field}[{i}]"),
                message: format!("{v} repeats entry {k}"),
                expected: "distinct values".into(),
            });
        }
    }
    Ok(())
}

/// True when an obstacle is within the policy's d_ca of the own system circle.
pub fn within_dca(params: &CaaParams, cfg: &EnvConfig, ep: &Episode) -> bool {
    let p_b = ep.barycenter();
    let reach = params.d_ca + ep.system_radius(cfg);
    ep.obstacles()
        .iter()
        .any(|o| (o.position() - p_b).norm() <= reach)
}

/// Holds an absolute course and a speed action for a number of decision steps, then lets
/// the reference action through.
struct Hold {
    course: f64,
    speed: f32,
    steps_left: u64,
}

impl Override for Hold {
    fn apply(&mut self, cfg: &EnvConfig, ep: &Episode, action: &mut [f32]) {
        if self.steps_left == 0 {
            return;
        }
        self.steps_left -= 1;
        let offset =
            wrap_angle(self.course - ep.guidance_view().chi_los) / cfg.action.max_course_offset;
        if let [c, s, ..] = action {
            *c = offset.clamp(-1.0, 1.0) as f32;
            *s = self.speed;
        }
    }
}

/// Runs the reference run and every manoeuvre of `grid` on the encounter `spec` with the
/// generator `rng` (what the episode would own, e.g. from
/// [`crate::rollout::sample_encounter`]) and the reference policy tuned by `params`.
/// Runs at the `guidance` level whatever `cfg.action_level` is. Errors on an invalid grid,
/// policy tuning or scenario.
pub fn search(
    cfg: &EnvConfig,
    spec: &ScenarioSpec,
    rng: EpisodeRng,
    params: CaaParams,
    grid: &AvoidabilityGrid,
) -> Result<Search> {
    let search = search_while(cfg, spec, rng, params, grid, &|| true)?;
    Ok(search.expect("a search that is never stopped ends"))
}

/// [`search`], asking `go_on` before each manoeuvre (about 1/200 of the search each)
/// whether to continue: `None` when it said no (the caller's stop, e.g. Ctrl-C), the
/// search otherwise — the same as [`search`]'s.
pub fn search_while(
    cfg: &EnvConfig,
    spec: &ScenarioSpec,
    rng: EpisodeRng,
    params: CaaParams,
    grid: &AvoidabilityGrid,
    go_on: &dyn Fn() -> bool,
) -> Result<Option<Search>> {
    grid.validate()?;
    params.validate()?;
    let cfg = EnvConfig {
        action_level: ActionLevel::Guidance,
        ..cfg.clone()
    };
    let ep0 = Episode::new(&cfg, &Scenario::new(spec, &cfg)?, rng);
    let pol0 = CaaNsbPolicy::with_params(params, &cfg, &ep0);
    // The reference run, snapshotting the d_ca entry on the way.
    let (mut ep, mut pol) = (ep0.clone(), pol0.clone());
    let mut entry: Option<(Episode, CaaNsbPolicy)> = None;
    let mut action = [0f32; 2];
    while !ep.is_done() {
        if entry.is_none() && within_dca(&params, &cfg, &ep) {
            entry = Some((ep.clone(), pol.clone()));
        }
        pol.act(&cfg, &ep, &mut action);
        ep.step(&cfg, &action);
    }
    let reference = Outcome::of(ep.metrics());
    let dca_entry_time_s = entry.as_ref().map(|(e, _)| e.time());
    let has_start = grid.starts.contains(&ManoeuvreStart::EncounterStart);
    let mut runs = Vec::with_capacity(grid.per_start() * grid.starts.len());
    for m in grid.manoeuvres() {
        if !go_on() {
            return Ok(None);
        }
        let from = match m.start {
            ManoeuvreStart::EncounterStart => (&ep0, &pol0),
            ManoeuvreStart::DcaEntry => match &entry {
                Some((e, _)) if has_start && e.time() == 0.0 => continue,
                Some((e, p)) => (e, p),
                None => continue,
            },
        };
        let (mut ep, mut pol) = (from.0.clone(), from.1.clone());
        let u_d = ep.desired_speed();
        let a = &cfg.action;
        let steps = (m.hold_s / cfg.decision_interval - 1e-9).ceil().max(1.0) as u64;
        let mut hold = Hold {
            course: wrap_angle(ep.guidance_view().chi_los + m.course_offset_deg.to_radians()),
            speed: unscale_centered(m.speed_factor * u_d, a.speed_min, u_d, a.speed_max) as f32,
            steps_left: steps,
        };
        let run = run_to_end(&cfg, &mut ep, &mut pol, &mut hold);
        runs.push((m, Outcome::of(&run.metrics)));
    }
    Ok(Some(Search {
        reference,
        dca_entry_time_s,
        runs,
    }))
}

impl Search {
    /// The verdict, for a least clearance of `min_clearance_m` \[m\].
    pub fn summarise(&self, min_clearance_m: f64) -> Avoidability {
        let mut best: Option<(Manoeuvre, f64)> = None;
        let mut nearest = f64::NEG_INFINITY;
        let mut avoided = 0;
        for (m, o) in &self.runs {
            nearest = nearest.max(o.clearance_m);
            if o.avoids(min_clearance_m) {
                avoided += 1;
                if best.is_none_or(|(_, c)| o.clearance_m > c) {
                    best = Some((*m, o.clearance_m));
                }
            }
        }
        Avoidability {
            avoidable: avoided > 0 || self.reference.avoids(min_clearance_m),
            best_clearance_m: best.map_or(nearest, |(_, c)| c),
            best: best.map(|(m, _)| m),
            tried: self.runs.len(),
            avoided,
            reference_collided: self.reference.collision != Collision::None,
            reference_clearance_m: self.reference.clearance_m,
            dca_entry_time_s: self.dca_entry_time_s,
        }
    }
}

/// The avoidability of one encounter: [`search`] summarised with the grid's
/// `min_clearance_m`.
pub fn check(
    cfg: &EnvConfig,
    spec: &ScenarioSpec,
    rng: EpisodeRng,
    params: CaaParams,
    grid: &AvoidabilityGrid,
) -> Result<Avoidability> {
    Ok(search(cfg, spec, rng, params, grid)?.summarise(grid.min_clearance_m))
}

/// [`check`] through [`search_while`]: `None` when `go_on` stopped it.
pub fn check_while(
    cfg: &EnvConfig,
    spec: &ScenarioSpec,
    rng: EpisodeRng,
    params: CaaParams,
    grid: &AvoidabilityGrid,
    go_on: &dyn Fn() -> bool,
) -> Result<Option<Avoidability>> {
    let search = search_while(cfg, spec, rng, params, grid, go_on)?;
    Ok(search.map(|s| s.summarise(grid.min_clearance_m)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use colav_env::episode_rng;
    use colav_env::scenario::{ObstacleSpec, PathSpec};
    use colav_env::traffic::obstacle::Behaviour;

    /// A straight path north at 5 m/s with one obstacle at `[north, east]`.
    fn scenario(position: [f64; 2], course_deg: f64, speed: f64, radius: f64) -> ScenarioSpec {
        ScenarioSpec {
            duration: 300.0,
            path: PathSpec {
                waypoints: vec![[0.0, 0.0], [3000.0, 0.0]],
                speed: 5.0,
            },
            obstacles: vec![ObstacleSpec {
                position,
                course_deg,
                speed,
                radius,
                behaviour: if speed > 0.0 {
                    Behaviour::ConstantVelocity
                } else {
                    Behaviour::Static
                },
                ..Default::default()
            }],
            ..ScenarioSpec::default()
        }
    }

    /// A policy that never reacts: the obstacle is inside its d_ca only once inside the
    /// system circle, and it has no critical mode.
    fn blind() -> CaaParams {
        CaaParams {
            d_ca: 1e-3,
            d_critical: 0.0,
            stand_on_critical_time: 0.0,
            ca_time: 0.0,
            ..CaaParams::default()
        }
    }

    fn small() -> AvoidabilityGrid {
        AvoidabilityGrid {
            course_offsets_deg: vec![-30.0, 0.0, 30.0],
            speed_factors: vec![1.0],
            hold_times_s: vec![120.0],
            ..AvoidabilityGrid::default()
        }
    }

    fn run(spec: &ScenarioSpec, params: CaaParams, grid: &AvoidabilityGrid) -> Avoidability {
        check(
            &EnvConfig::default(),
            spec,
            episode_rng(7, 0, 0),
            params,
            grid,
        )
        .unwrap()
    }

    #[test]
    fn default_grid_is_the_documented_one() {
        let g = AvoidabilityGrid::default();
        g.validate().unwrap();
        assert_eq!(g.course_offsets_deg.len(), 13);
        assert_eq!(g.course_offsets_deg[0], -90.0);
        assert!(g.course_offsets_deg.contains(&0.0));
        assert_eq!(g.per_start() * g.starts.len(), 234);
        assert_eq!(g.manoeuvres().count(), 234);
        let first = g.manoeuvres().next().unwrap();
        assert_eq!(
            first,
            Manoeuvre {
                start: ManoeuvreStart::EncounterStart,
                course_offset_deg: -90.0,
                speed_factor: 0.4,
                hold_s: 60.0
            }
        );
        let table = g.to_table();
        let mut keys: Vec<&str> = table.keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut fields = FIELDS.to_vec();
        fields.sort_unstable();
        assert_eq!(keys, fields);
        // Round trip through TOML, as the binding passes it.
        assert_eq!(AvoidabilityGrid::from_table(&g.to_table()).unwrap(), g);
        assert_eq!(
            AvoidabilityGrid::from_table(&toml::Table::new()).unwrap(),
            g
        );
    }

    #[test]
    fn a_handled_encounter_is_not_a_reference_collision() {
        // A static obstacle on the path 1 km ahead: the reference policy avoids it.
        let spec = scenario([1000.0, 0.0], 0.0, 0.0, 10.0);
        let a = run(&spec, CaaParams::default(), &small());
        assert!(!a.reference_collided, "{a:?}");
        assert!(a.reference_clearance_m > 0.0);
        assert!(a.avoidable);
        let t = a.dca_entry_time_s.expect("the obstacle enters d_ca");
        // 1000 m − (300 m + R_sys ≈ 21 m) at 5 m/s ≈ 136 s.
        assert!((120.0..150.0).contains(&t), "{t}");
        assert_eq!(a.tried, 6);
    }

    #[test]
    fn a_certain_but_easy_collision_is_avoidable() {
        // A static obstacle on the path 400 m ahead and a policy that never reacts.
        let spec = scenario([400.0, 0.0], 0.0, 0.0, 10.0);
        let a = run(&spec, blind(), &small());
        assert!(
            a.reference_collided && a.reference_clearance_m < 0.0,
            "{a:?}"
        );
        assert!(a.avoidable, "{a:?}");
        // Only the turning manoeuvres from the start avoid: the blind policy's d_ca
        // (0 m from the system circle) is entered about 2 s before the contact, too late
        // for any manoeuvre.
        let t = a.dca_entry_time_s.unwrap();
        assert!((70.0..80.0).contains(&t), "{a:?}");
        assert_eq!((a.tried, a.avoided), (6, 2));
        let best = a.best.unwrap();
        assert_eq!(best.start, ManoeuvreStart::EncounterStart);
        assert_eq!(best.course_offset_deg.abs(), 30.0);
        assert!(a.best_clearance_m > 50.0, "{a:?}");
        // The same with a least clearance above what the grid reaches: not avoidable.
        let strict = AvoidabilityGrid {
            min_clearance_m: a.best_clearance_m + 1.0,
            ..small()
        };
        let b = run(&spec, blind(), &strict);
        assert!(!b.avoidable && b.best.is_none() && b.avoided == 0, "{b:?}");
        assert_eq!(b.best_clearance_m, a.best_clearance_m);
    }

    #[test]
    fn a_fast_obstacle_at_the_bow_is_unavoidable() {
        // 60 m ahead, closing at 15 + 5 m/s: contact in about 2 s, whatever is steered.
        let spec = scenario([60.0, 0.0], 180.0, 15.0, 10.0);
        let grid = AvoidabilityGrid {
            course_offsets_deg: vec![-90.0, 0.0, 90.0],
            speed_factors: vec![0.4, 1.0],
            hold_times_s: vec![60.0],
            ..AvoidabilityGrid::default()
        };
        let a = run(&spec, CaaParams::default(), &grid);
        assert!(a.reference_collided);
        assert!(!a.avoidable && a.best.is_none(), "{a:?}");
        assert_eq!(a.avoided, 0);
        assert!(a.best_clearance_m < 0.0);
        // Inside d_ca at t = 0: the d_ca-entry manoeuvres would repeat the others.
        assert_eq!(a.dca_entry_time_s, Some(0.0));
        assert_eq!(a.tried, 6);
    }

    #[test]
    fn a_held_manoeuvre_flies_its_course_and_speed() {
        let spec = ScenarioSpec {
            obstacles: vec![],
            ..scenario([0.0, 0.0], 0.0, 0.0, 1.0)
        };
        let cfg = EnvConfig::default();
        let mut ep = Episode::new(
            &cfg,
            &Scenario::new(&spec, &cfg).unwrap(),
            episode_rng(1, 0, 0),
        );
        let mut pol = CaaNsbPolicy::new(&cfg, &ep);
        let mut hold = Hold {
            course: 60f64.to_radians(),
            speed: unscale_centered(3.5, 2.0, 5.0, 7.0) as f32,
            steps_left: 150,
        };
        let mut action = [0f32; 2];
        while ep.time() < 140.0 - 1e-9 {
            pol.act(&cfg, &ep, &mut action);
            hold.apply(&cfg, &ep, &mut action);
            ep.step(&cfg, &action);
        }
        let course = ep.barycenter_course().to_degrees();
        let speed = ep.barycenter_velocity().norm();
        assert!((course - 60.0).abs() < 3.0, "{course}");
        assert!((speed - 3.5).abs() < 0.3, "{speed}");
        // Without obstacles every run avoids, with infinite clearance.
        let a = run(&spec, blind(), &small());
        assert!(a.avoidable && a.avoided == a.tried && a.best_clearance_m == f64::INFINITY);
        assert_eq!(a.dca_entry_time_s, None);
    }

    #[test]
    fn checks_are_deterministic() {
        let spec = scenario([400.0, 30.0], 200.0, 2.0, 8.0);
        let grid = small();
        let a = search(
            &EnvConfig::default(),
            &spec,
            episode_rng(3, 0, 0),
            blind(),
            &grid,
        )
        .unwrap();
        let b = search(
            &EnvConfig::default(),
            &spec,
            episode_rng(3, 0, 0),
            blind(),
            &grid,
        )
        .unwrap();
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert_eq!(a.summarise(0.0), b.summarise(0.0));
    }

    #[test]
    fn bad_grids_name_the_field() {
        let err = |g: AvoidabilityGrid| g.validate().unwrap_err().to_string();
        let e = err(AvoidabilityGrid {
            course_offsets_deg: vec![],
            ..AvoidabilityGrid::default()
        });
        assert!(
            e.contains("avoidability.course_offsets_deg") && e.contains("empty"),
            "{e}"
        );
        let e = err(AvoidabilityGrid {
            speed_factors: vec![],
            ..AvoidabilityGrid::default()
        });
        assert!(e.contains("avoidability.speed_factors"), "{e}");
        let e = err(AvoidabilityGrid {
            hold_times_s: vec![],
            ..AvoidabilityGrid::default()
        });
        assert!(e.contains("avoidability.hold_times_s"), "{e}");
        let e = err(AvoidabilityGrid {
            starts: vec![],
            ..AvoidabilityGrid::default()
        });
        assert!(
            e.contains("avoidability.starts") && e.contains("dca_entry"),
            "{e}"
        );
        let e = err(AvoidabilityGrid {
            course_offsets_deg: vec![0.0, f64::NAN],
            ..AvoidabilityGrid::default()
        });
        assert!(e.contains("avoidability.course_offsets_deg[1]"), "{e}");
        let e = err(AvoidabilityGrid {
            speed_factors: vec![0.0],
            ..AvoidabilityGrid::default()
        });
        assert!(
            e.contains("avoidability.speed_factors[0]") && e.contains("(0, 4]"),
            "{e}"
        );
        let e = err(AvoidabilityGrid {
            hold_times_s: vec![60.0, 60.0],
            ..AvoidabilityGrid::default()
        });
        assert!(
            e.contains("avoidability.hold_times_s[1]") && e.contains("repeats"),
            "{e}"
        );
        let e = err(AvoidabilityGrid {
            starts: vec![ManoeuvreStart::DcaEntry, ManoeuvreStart::DcaEntry],
            ..AvoidabilityGrid::default()
        });
        assert!(e.contains("avoidability.starts[1]"), "{e}");
        let e = err(AvoidabilityGrid {
            min_clearance_m: -1.0,
            ..AvoidabilityGrid::default()
        });
        assert!(e.contains("avoidability.min_clearance_m"), "{e}");
        let t: toml::Table = "hold_time = [60]".parse().unwrap();
        let e = AvoidabilityGrid::from_table(&t).unwrap_err().to_string();
        assert!(e.contains("avoidability") && e.contains("hold_time"), "{e}");
        let t: toml::Table = "starts = [\"later\"]".parse().unwrap();
        let e = AvoidabilityGrid::from_table(&t).unwrap_err().to_string();
        assert!(
            e.contains("avoidability.starts:") && e.contains("dca_entry"),
            "{e}"
        );
        let t: toml::Table = "min_clearance_m = \"x\"".parse().unwrap();
        let e = AvoidabilityGrid::from_table(&t).unwrap_err().to_string();
        assert!(e.contains("avoidability.min_clearance_m:"), "{e}");
        let t: toml::Table = "speed_factors = []".parse().unwrap();
        let e = AvoidabilityGrid::from_table(&t).unwrap_err().to_string();
        assert!(e.contains("avoidability.speed_factors"), "{e}");
        // check() refuses a bad grid before running anything.
        let spec = scenario([400.0, 0.0], 0.0, 0.0, 10.0);
        let bad = AvoidabilityGrid {
            starts: vec![],
            ..AvoidabilityGrid::default()
        };
        let e = check(
            &EnvConfig::default(),
            &spec,
            episode_rng(0, 0, 0),
            blind(),
            &bad,
        )
        .unwrap_err();
        assert!(e.to_string().contains("avoidability.starts"));
    }
}
