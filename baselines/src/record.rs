//! One scenario run with the reference policy beside whatever acts, recorded: the single
//! run loop of the CLI's `run` (through the binding's `NativeRun`) and of the reproduction
//! table ([`crate::reproduction::run_with`]), so `colavgym reproduce` gets the table row,
//! the trajectory file and the metrics of a scenario from one episode.
//!
//! A [`Recorder`] owns the config, the [`Episode`] and the reference policy. Each agent
//! step is [`Recorder::reference_action`] (the reference policy decides, its mode machine
//! advances, the per-decision bookkeeping of [`ReproResult`] is updated) then
//! [`Recorder::step`] with whichever action acts; with [`Recorder::keep_rows`] every
//! physics step appends one trajectory row (the schema of [`columns`]).

use colav_env::config::EnvConfig;
use colav_env::episode::{action_dim, Episode, StepOutcome};
use colav_env::geometry::{cpa, unit};
use colav_env::guidance::nsb::formation_error_p;
use colav_env::scenario::{Scenario, ScenarioSpec};

use crate::caa::Side;
use crate::colregs::{Action, Rule};
use crate::mode::{CaaParams, Mode};
use crate::policy::CaaNsbPolicy;
use colav_env::episode::Collision;

/// Columns of a trajectory row before the obstacles: time \[s\]; per vessel its NED
/// position \[m\], heading \[rad\], surge and sway \[m/s\] and yaw rate \[rad/s\]; the
/// barycenter \[m\]; the reference policy's mode code.
pub const LEADING_COLUMNS: [&str; 16] = [
    "t", "x1", "y1", "psi1", "u1", "v1", "r1", "x2", "y2", "psi2", "u2", "v2", "r2", "xb", "yb",
    "mode",
];

/// Columns of a trajectory row after the obstacles: the path errors of the barycenter
/// (6.23) and the formation error σ̃_f^p (6.20), all in metres.
pub const ERROR_COLUMNS: [&str; 4] = [
    "along_track",
    "cross_track",
    "formation_along",
    "formation_cross",
];

/// Entries of a trajectory row with `m` obstacles and a towed cable of `k` nodes (0:
/// none): the length of [`columns`]`(m, k)`.
pub const fn row_width(m: usize, k: usize) -> usize {
    LEADING_COLUMNS.len() + 2 * m + ERROR_COLUMNS.len() + cable_width(k)
}

/// Entries of the cable's part of a row: none without a cable, else the two end
/// tensions and each node's position.
const fn cable_width(k: usize) -> usize {
    if k == 0 {
        0
    } else {
        2 + 2 * k
    }
}

/// The columns of a trajectory row with `m` obstacles and a cable of `k` nodes:
/// [`LEADING_COLUMNS`], then `ox{j}, oy{j}` \[m\] per obstacle (j from 1), then
/// [`ERROR_COLUMNS`], then with a cable `tension1, tension2` \[N\] (Odin's and Frigg's
/// end) and `cx{i}, cy{i}` \[m\] per node (i from 1, Odin's tow point first).
pub fn columns(m: usize, k: usize) -> Vec<String> {
    let mut c: Vec<String> = LEADING_COLUMNS.iter().map(|s| (*s).to_owned()).collect();
    for j in 1..=m {
        c.push(format!("ox{j}"));
        c.push(format!("oy{j}"));
    }
    c.extend(ERROR_COLUMNS.iter().map(|s| (*s).to_owned()));
    if k > 0 {
        c.push("tension1".to_owned());
        c.push("tension2".to_owned());
        for i in 1..=k {
            c.push(format!("cx{i}"));
            c.push(format!("cy{i}"));
        }
    }
    c
}

/// Appends the row of [`columns`] for the current state of `ep` to `rows` (vessel 2 and
/// the formation error NaN for one vessel).
fn push_row(rows: &mut Vec<f64>, cfg: &EnvConfig, ep: &Episode, mode: Mode) {
    rows.push(ep.time());
    let n = ep.num_vessels();
    for i in 0..2 {
        match ep.usvs().get(i).filter(|_| i < n) {
            Some(u) => {
                let s = &u.state;
                rows.extend_from_slice(&[s.x, s.y, s.psi, s.u, s.v, s.r]);
            }
            None => rows.extend_from_slice(&[f64::NAN; 6]),
        }
    }
    let p_b = ep.barycenter();
    rows.extend_from_slice(&[p_b.x, p_b.y, f64::from(mode.code())]);
    for o in ep.obstacles() {
        rows.extend_from_slice(&[o.x, o.y]);
    }
    let e = ep.guidance_view().errors;
    rows.extend_from_slice(&[e.x, e.y]);
    if n == 2 {
        let (p1, p2) = (ep.usvs()[0].state.position(), ep.usvs()[1].state.position());
        let f = formation_error_p(&cfg.nsb, &p1, &p2, ep.formation_angle());
        rows.extend_from_slice(&[f.x, f.y]);
    } else {
        rows.extend_from_slice(&[f64::NAN; 2]);
    }
    if let Some(c) = ep.cable() {
        rows.extend_from_slice(&c.end_tension);
        for x in ep.cable_nodes(cfg) {
            rows.extend_from_slice(&[x.x, x.y]);
        }
    }
}

/// One scenario run agent step by agent step with the reference policy beside it.
#[derive(Debug, Clone)]
pub struct Recorder {
    cfg: EnvConfig,
    spec: ScenarioSpec,
    seed: u64,
    episode: Episode,
    policy: CaaNsbPolicy,
    keep_rows: bool,
    rows: Vec<f64>,
    max_mode: Mode,
    first: Option<(Rule, Action)>,
    ideal_bound: Option<f64>,
    samples: Vec<Sample>,
}

impl Recorder {
    /// Scenario `spec` under `cfg` (the final config: defaults, the scenario's `[config]`,
    /// any overrides), its episode seeded with `episode_rng(seed, 0, 0)` (the first
    /// episode of env 0 of a vector env reset with `seed`) and the reference policy tuned
    /// by `params`. Keeps no rows until [`Recorder::keep_rows`].
    pub fn new(
        cfg: EnvConfig,
        spec: &ScenarioSpec,
        params: CaaParams,
        seed: u64,
    ) -> colav_env::Result<Self> {
        let episode = Episode::new(
            &cfg,
            &Scenario::new(spec, &cfg)?,
            colav_env::episode_rng(seed, 0, 0),
        );
        let policy = CaaNsbPolicy::with_params(params, &cfg, &episode);
        Ok(Self {
            cfg,
            spec: spec.clone(),
            seed,
            episode,
            policy,
            keep_rows: false,
            rows: Vec::new(),
            max_mode: Mode::PathFollowing,
            first: None,
            ideal_bound: None,
            samples: Vec::new(),
        })
    }

    /// Whether [`Recorder::step`] appends one trajectory row per physics step.
    pub fn keep_rows(mut self, keep: bool) -> Self {
        self.keep_rows = keep;
        self
    }

    /// Runs to the end with the reference policy acting (the reproduction runs).
    pub fn run_reference(&mut self) {
        self.run_reference_while(&|| true);
    }

    /// [`Recorder::run_reference`], asking `go_on` before each agent step whether to
    /// continue (the binding's answer to Ctrl-C in a long run); returns whether the
    /// episode ran to its end.
    pub fn run_reference_while(&mut self, go_on: &dyn Fn() -> bool) -> bool {
        let mut action = vec![0f32; self.action_dim()];
        while !self.episode.is_done() {
            if !go_on() {
                return false;
            }
            self.reference_action(&mut action);
            self.step(&action);
        }
        true
    }

    /// The reference policy's action for the current state into `out` (length
    /// [`Recorder::action_dim`]). It advances the policy's mode machine, which the `mode`
    /// column records, and the per-decision figures of [`Recorder::result`] (first
    /// encounter, ideal bound, highest mode, one [`Sample`]): call it once per agent step,
    /// whichever policy acts.
    pub fn reference_action(&mut self, out: &mut [f32]) {
        let (cfg, ep) = (&self.cfg, &self.episode);
        self.policy.act(cfg, ep, out);
        let st = self.policy.mode_state();
        if st.mode != Mode::PathFollowing {
            if self.first.is_none() {
                self.first = Some((st.rule, st.action));
            }
            if self.ideal_bound.is_none() {
                if let Action::Turn(_) = st.action {
                    let p_b = ep.barycenter();
                    let v_b = unit(st.avoidance_course) * ep.desired_speed();
                    // The closest-approach distance (5.30) of the avoidance course held.
                    self.ideal_bound = ep
                        .obstacles()
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| st.trigger & (1 << j) != 0)
                        .map(|(_, o)| cpa(&(o.position() - p_b), &(o.velocity() - v_b)).dcpa)
                        .reduce(f64::min);
                }
            }
        }
        if st.mode.code() > self.max_mode.code() {
            self.max_mode = st.mode;
        }
        let p_b = ep.barycenter();
        let d = ep
            .obstacles()
            .iter()
            .map(|o| (o.position() - p_b).norm())
            .fold(f64::INFINITY, f64::min);
        self.samples.push(Sample {
            t: ep.time(),
            barycenter: [p_b.x, p_b.y],
            obstacle_distance: d,
            cross_track: ep.guidance_view().errors.y,
            mode: st.mode.code(),
        });
    }

    /// One agent step with `action` (length [`Recorder::action_dim`]), appending a row per
    /// physics step when rows are kept; the episode's outcome of the step.
    pub fn step(&mut self, action: &[f32]) -> StepOutcome {
        let mode = self.policy.mode();
        let (ep, cfg, rows) = (&mut self.episode, &self.cfg, &mut self.rows);
        if self.keep_rows {
            ep.step_observed(cfg, action, |e| push_row(rows, cfg, e, mode))
        } else {
            ep.step(cfg, action)
        }
    }

    /// The rows kept so far, row-major, [`Recorder::columns`] wide.
    pub fn rows(&self) -> &[f64] {
        &self.rows
    }

    /// Forgets the rows kept so far (a caller streaming them agent step by agent step).
    pub fn clear_rows(&mut self) {
        self.rows.clear();
    }

    /// Entries of a row of this scenario ([`row_width`]).
    pub fn row_width(&self) -> usize {
        row_width(self.episode.obstacles().len(), self.cable_nodes())
    }

    /// Nodes of the towed cable in the rows (0 without one).
    fn cable_nodes(&self) -> usize {
        self.episode.cable_nodes(&self.cfg).len()
    }

    /// The columns of a row of this scenario ([`columns`]).
    pub fn columns(&self) -> Vec<String> {
        columns(self.episode.obstacles().len(), self.cable_nodes())
    }

    /// The run's figures so far (final once the episode is done).
    pub fn result(&self) -> ReproResult {
        let ep = &self.episode;
        let m = ep.metrics();
        let (rule, action) = self.first.unwrap_or((Rule::NoObstacle, Action::NoAction));
        ReproResult {
            name: self.spec.name.clone(),
            min_distance: m.min_barycenter_obstacle,
            rule,
            action,
            max_mode: self.max_mode,
            min_turn_radius: m.min_turn_radius,
            cross_track_max: m.cross_track_max,
            cross_track_final: ep.guidance_view().errors.y.abs(),
            formation_max: m.formation_max,
            collision: m.collision,
            inter_vessel_min: m.inter_vessel_min,
            sweep_violation_time: m.sweep_violation_time,
            tension_max: m.tension_max,
            tension_over_limit_time: m.tension_over_limit_time,
            ideal_bound: self.ideal_bound,
            max_entries: self
                .policy
                .mode_state()
                .entries
                .iter()
                .copied()
                .max()
                .unwrap_or(0),
            time: m.time,
            samples: self.samples.clone(),
        }
    }

    /// Action components at the config's action level.
    pub fn action_dim(&self) -> usize {
        action_dim(self.cfg.action_level, self.spec.num_vessels)
    }

    /// The config in use.
    pub fn cfg(&self) -> &EnvConfig {
        &self.cfg
    }

    /// The scenario.
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }

    /// The seed of the episode's RNG.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The episode.
    pub fn episode(&self) -> &Episode {
        &self.episode
    }

    /// The reference policy.
    pub fn policy(&self) -> &CaaNsbPolicy {
        &self.policy
    }

    /// The highest mode the reference policy reached so far.
    pub fn max_mode(&self) -> Mode {
        self.max_mode
    }
}

/// One sample of a run per agent step, at the decision (for figures and tests; the
/// trajectory file has one row per physics step, [`crate::record::columns`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// Barycenter position \[m\].
    pub barycenter: [f64; 2],
    /// Barycenter–obstacle centre distance to the nearest obstacle \[m\].
    pub obstacle_distance: f64,
    /// Cross-track error \[m\].
    pub cross_track: f64,
    /// Mode code of the policy.
    pub mode: u8,
}

/// The outcome of one reproduction scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproResult {
    /// Scenario name.
    pub name: String,
    /// Minimum barycenter–obstacle centre distance \[m\].
    pub min_distance: f64,
    /// Rule that decided the (first) encounter.
    pub rule: Rule,
    /// Action of the first encounter.
    pub action: Action,
    /// Highest mode reached.
    pub max_mode: Mode,
    /// Minimum turning radius of the barycenter track \[m\].
    pub min_turn_radius: f64,
    /// Max |cross-track error| \[m\].
    pub cross_track_max: f64,
    /// |Cross-track error| at the end \[m\].
    pub cross_track_final: f64,
    /// Max formation error \[m\].
    pub formation_max: f64,
    /// Collision, if any.
    pub collision: Collision,
    /// Minimum inter-vessel distance \[m\] (∞ for one vessel).
    pub inter_vessel_min: f64,
    /// Time with a sweep limit violated \[s\].
    pub sweep_violation_time: f64,
    /// Largest towed-cable tension \[N\] (0 without a cable).
    pub tension_max: f64,
    /// Time with the cable's tension above its working load \[s\].
    pub tension_over_limit_time: f64,
    /// Closest barycenter–obstacle centre distance \[m\] of an ideal barycenter that, at the
    /// policy's first turn decision, takes the avoidance course at once at U_d and holds
    /// it, against the obstacles being avoided moving at their velocity of that instant
    /// (the closest-approach distance of (5.30) for that course); `None` without a turn.
    pub ideal_bound: Option<f64>,
    /// Most entries into collision avoidance for one obstacle.
    pub max_entries: u16,
    /// Episode time \[s\].
    pub time: f64,
    /// The run, one sample per agent step.
    pub samples: Vec<Sample>,
}

impl ReproResult {
    /// The COLREGs class / rule that decided, in words.
    pub fn class(&self) -> &'static str {
        match self.rule {
            Rule::NoObstacle => "none",
            Rule::Critical => "critical",
            Rule::StarboardObligation => "head-on/give-way",
            Rule::OvertakingWithStandOn => "overtaking+stand-on",
            Rule::Overtaking => "overtaking",
            Rule::StandOn => "stand-on",
            Rule::BeingOvertaken => "being overtaken",
            Rule::StaticOnly => "static",
        }
    }

    /// The turn of the first encounter, in words.
    pub fn turn(&self) -> &'static str {
        match self.action {
            Action::Turn(Side::Starboard) => "starboard",
            Action::Turn(Side::Port) => "port",
            Action::KeepCourse => "keep course",
            Action::NoAction => "none",
        }
    }
}
