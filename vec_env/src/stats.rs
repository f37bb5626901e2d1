//! The per-episode statistics, declared once: [`COLUMNS`] is the one table of the
//! columns (name, unit, meaning and how the value is read off the ended episode), and
//! everything else comes from it — [`STATS_LEN`], [`STAT_NAMES`], [`write()`], the
//! binding's `stat_columns()`, the Python tables and CSV headers, and
//! `docs/statistics.md` ([`document`], kept fresh by a golden test).
//!
//! One row of [`STATS_LEN`] `f64` per env is written when an episode ends, so the
//! Python layer hands out arrays and never builds a per-episode object. Conventions of
//! the row: distances without an obstacle are +∞; "not reached" is −1; flags are 0 or 1;
//! enumerations are their code (a column's meaning says which table names the codes).
//! Writing a row reads the episode's metrics and its policy only: no allocation.

use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::{Episode, EpisodeMetrics};
use colav_env::evaluation::Situation;
use colav_env::scenario::sampler::EncounterKind;
use colav_env::traffic::ComplianceKind;

/// What a column's value is read from: the ended episode, its reference policy, the kind
/// the sampler drew for it and the evaluator's summary of its encounters (the last
/// computed once per row, not once per column).
pub struct Inputs<'a> {
    /// The episode's metrics (final once it is done).
    pub metrics: &'a EpisodeMetrics,
    /// The episode itself.
    pub episode: &'a Episode,
    /// The reference policy that ran beside it.
    pub policy: &'a CaaNsbPolicy,
    /// The encounter kind the sampler drew (`None` for a fixed scenario file).
    pub kind: Option<EncounterKind>,
    /// Mean COLREGs score of the scored encounters, in [0, 1] (1 when none).
    pub colregs_score: f64,
    /// Encounters scored by the independent COLREGs evaluator.
    pub colregs_encounters: usize,
    /// Scored encounters with a COLREGs violation.
    pub colregs_violations: usize,
    /// Any scored encounter was a near miss, or a collision by CPA range.
    pub near_miss: bool,
    /// The own ship made a readily apparent manoeuvre in any scored encounter.
    pub own_manoeuvred: bool,
}

impl<'a> Inputs<'a> {
    /// The inputs of a row for `episode` under `cfg` (its evaluator parameters), with
    /// its reference `policy` and the `kind` the sampler drew (`None`: a fixed scenario).
    pub fn new(
        cfg: &EnvConfig,
        episode: &'a Episode,
        policy: &'a CaaNsbPolicy,
        kind: Option<EncounterKind>,
    ) -> Self {
        let (colregs_score, colregs_encounters, colregs_violations) = episode.colregs_summary(cfg);
        let near_miss = episode
            .verdicts(cfg)
            .flatten()
            .any(|v| v.near_miss || v.collision);
        let own_manoeuvred = episode
            .verdicts(cfg)
            .flatten()
            .any(|v| v.manoeuvre_apparent);
        Self {
            metrics: episode.metrics(),
            episode,
            policy,
            kind,
            colregs_score,
            colregs_encounters,
            colregs_violations,
            near_miss,
            own_manoeuvred,
        }
    }

    /// Reactive obstacles (behaviour `colregs`) whose compliance is `kind` (any: `None`).
    fn reactive(&self, kind: Option<ComplianceKind>) -> usize {
        (0..self.episode.obstacles().len())
            .filter_map(|i| self.episode.target_helm(i))
            .filter(|h| kind.is_none_or(|k| h.controller.compliance().kind() == k))
            .count()
    }
}

/// One column of the statistics row.
#[derive(Clone, Copy)]
pub struct Column {
    /// Name (Python keys, CSV headers), snake case.
    pub name: &'static str,
    /// Unit: an SI unit, `1` for a dimensionless number, `0/1` for a flag, `count`,
    /// `steps`, or `code` for an enumeration.
    pub unit: &'static str,
    /// What the value is, in one sentence (the docs and docstrings show it).
    pub meaning: &'static str,
    /// The value of an ended episode.
    pub value: fn(&Inputs<'_>) -> f64,
}

impl std::fmt::Debug for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Column")
            .field("name", &self.name)
            .field("unit", &self.unit)
            .finish_non_exhaustive()
    }
}

fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// The columns of the statistics row, in order: the one declaration of the schema.
pub const COLUMNS: &[Column] = &[
    Column {
        name: "return",
        unit: "1",
        meaning: "Sum of the rewards of the episode.",
        value: |s| s.metrics.episode_return,
    },
    Column {
        name: "length",
        unit: "steps",
        meaning: "Agent steps taken.",
        value: |s| s.metrics.agent_steps as f64,
    },
    Column {
        name: "success",
        unit: "0/1",
        meaning: "1 if the last waypoint was reached without a collision.",
        value: |s| flag(s.metrics.success()),
    },
    Column {
        name: "collision",
        unit: "code",
        meaning: "The collision that ended the episode: 0 none, 1 hull, 2 sweep, \
                  3 inter-vessel (`Collision::code`; names in `COLLISION_KINDS`).",
        value: |s| f64::from(s.metrics.collision.code()),
    },
    Column {
        name: "min_barycenter_obstacle",
        unit: "m",
        meaning: "Minimum barycenter to obstacle-centre distance (the thesis' figure); \
                  +inf without obstacles.",
        value: |s| s.metrics.min_barycenter_obstacle,
    },
    Column {
        name: "min_vessel_obstacle",
        unit: "m",
        meaning: "Minimum hull-surface to obstacle-surface distance over vessels and \
                  obstacles; +inf without obstacles.",
        value: |s| s.metrics.min_vessel_obstacle,
    },
    Column {
        name: "min_sweep_obstacle",
        unit: "m",
        meaning: "Minimum sweep-span to obstacle-surface distance (two vessels); +inf \
                  without obstacles or with one vessel.",
        value: |s| s.metrics.min_sweep_obstacle,
    },
    Column {
        name: "min_cable_obstacle",
        unit: "m",
        meaning: "Minimum towed-cable (its polyline) to obstacle-surface distance; +inf \
                  without obstacles or without a cable (`sweep` other than `cable`).",
        value: |s| s.metrics.min_cable_obstacle,
    },
    Column {
        name: "tension_max",
        unit: "N",
        meaning: "Largest segment tension of the towed cable; 0 without a cable.",
        value: |s| s.metrics.tension_max,
    },
    Column {
        name: "tension_mean",
        unit: "N",
        meaning: "Time mean of the cable's largest segment tension; 0 without a cable.",
        value: |s| s.metrics.tension_mean(),
    },
    Column {
        name: "tension_over_limit_time",
        unit: "s",
        meaning: "Time with the cable's largest tension above `cable.working_load`.",
        value: |s| s.metrics.tension_over_limit_time,
    },
    Column {
        name: "cable_slack_time",
        unit: "s",
        meaning: "Time with both cable end tensions below `cable.slack_tension`.",
        value: |s| s.metrics.cable_slack_time,
    },
    Column {
        name: "swept_width_min",
        unit: "m",
        meaning: "Smallest span of the cable across the barycenter's course; +inf \
                  without a cable.",
        value: |s| s.metrics.swept_width_min,
    },
    Column {
        name: "swept_width_mean",
        unit: "m",
        meaning: "Time mean of the cable's span across the barycenter's course; 0 \
                  without a cable.",
        value: |s| s.metrics.swept_width_mean(),
    },
    Column {
        name: "situation",
        unit: "code",
        meaning: "COLREGs situation of the first encounter by the independent evaluator \
                  (`Situation::code`; names in `SITUATIONS`).",
        value: |s| f64::from(s.metrics.first_situation.code()),
    },
    Column {
        name: "cross_track_rms",
        unit: "m",
        meaning: "RMS cross-track error of the barycenter.",
        value: |s| s.metrics.cross_track_rms(),
    },
    Column {
        name: "cross_track_max",
        unit: "m",
        meaning: "Maximum |cross-track error| of the barycenter.",
        value: |s| s.metrics.cross_track_max,
    },
    Column {
        name: "formation_rms",
        unit: "m",
        meaning: "RMS formation error ‖σ̃_f^p‖ (6.20).",
        value: |s| s.metrics.formation_rms(),
    },
    Column {
        name: "formation_max",
        unit: "m",
        meaning: "Maximum formation error ‖σ̃_f^p‖ (6.20).",
        value: |s| s.metrics.formation_max,
    },
    Column {
        name: "min_turn_radius",
        unit: "m",
        meaning: "Minimum turning radius of the barycenter track, U_b/|χ̇_b|.",
        value: |s| s.metrics.min_turn_radius,
    },
    Column {
        name: "max_yaw_rate",
        unit: "rad/s",
        meaning: "Maximum |yaw rate| over the vessels.",
        value: |s| s.metrics.max_yaw_rate,
    },
    Column {
        name: "inter_vessel_min",
        unit: "m",
        meaning: "Minimum inter-vessel distance; 0 with one vessel.",
        value: |s| {
            if s.episode.num_vessels() == 2 {
                s.metrics.inter_vessel_min
            } else {
                0.0
            }
        },
    },
    Column {
        name: "inter_vessel_max",
        unit: "m",
        meaning: "Maximum inter-vessel distance.",
        value: |s| s.metrics.inter_vessel_max,
    },
    Column {
        name: "time_to_goal",
        unit: "s",
        meaning: "Time to the last waypoint; -1 if not reached.",
        value: |s| s.metrics.time_to_goal.unwrap_or(-1.0),
    },
    Column {
        name: "time",
        unit: "s",
        meaning: "Episode time.",
        value: |s| s.metrics.time,
    },
    Column {
        name: "progress",
        unit: "1",
        meaning: "Fraction of the route length covered along track, in [0, 1].",
        value: |s| s.metrics.progress,
    },
    Column {
        name: "sweep_violation_time",
        unit: "s",
        meaning: "Time with a sweep limit (turn radius, inter-vessel distance band) \
                  violated.",
        value: |s| s.metrics.sweep_violation_time,
    },
    Column {
        name: "colregs_violation_time",
        unit: "s",
        meaning: "Time turning to port in a give-way or head-on situation (the episode's \
                  own port-turn monitor, not the evaluator).",
        value: |s| s.metrics.colregs_violation_time,
    },
    Column {
        name: "speed_mean",
        unit: "m/s",
        meaning: "Mean barycenter speed.",
        value: |s| s.metrics.speed_mean(),
    },
    Column {
        name: "speed_std",
        unit: "m/s",
        meaning: "Standard deviation of the barycenter speed.",
        value: |s| s.metrics.speed_std(),
    },
    Column {
        name: "time_in_ca_mode",
        unit: "s",
        meaning: "Time the reference policy spent in collision-avoidance or critical \
                  mode (counted while its actions are computed).",
        value: |s| s.policy.time_in_ca_mode(),
    },
    Column {
        name: "colregs_score",
        unit: "1",
        meaning: "Mean COLREGs score of the encounters the independent evaluator \
                  scored, in [0, 1] (1 when none).",
        value: |s| s.colregs_score,
    },
    Column {
        name: "colregs_encounters",
        unit: "count",
        meaning: "Encounters scored by the independent COLREGs evaluator.",
        value: |s| s.colregs_encounters as f64,
    },
    Column {
        name: "colregs_violations",
        unit: "count",
        meaning: "Scored encounters the evaluator judged a COLREGs violation.",
        value: |s| s.colregs_violations as f64,
    },
    Column {
        name: "near_miss",
        unit: "0/1",
        meaning: "1 if any scored encounter was a near miss (or a collision by CPA \
                  range).",
        value: |s| flag(s.near_miss),
    },
    Column {
        name: "sampled_kind",
        unit: "code",
        meaning: "Encounter kind the sampler drew for the episode (its index in \
                  `ENCOUNTER_KINDS`), -1 for a fixed scenario file; not the \
                  evaluator's classification (`situation`).",
        value: |s| kind_code(s.kind),
    },
    Column {
        name: "beyond_caa",
        unit: "0/1",
        meaning: "1 if the reference policy met an obstacle for which Assumption 5.1 \
                  fails: beyond what CAA guarantees.",
        value: |s| flag(s.policy.saw_unavoidable()),
    },
    Column {
        name: "numerical",
        unit: "0/1",
        meaning: "1 if the episode ended on the numerical guard (a non-finite or \
                  runaway state): the simulation diverged, not a collision.",
        value: |s| flag(s.metrics.numerical),
    },
    Column {
        name: "reactive_obstacles",
        unit: "count",
        meaning: "Obstacles that are reactive target ships (behaviour `colregs`).",
        value: |s| s.reactive(None) as f64,
    },
    Column {
        name: "late_obstacles",
        unit: "count",
        meaning: "Reactive obstacles of compliance `late` (they act only at a short range).",
        value: |s| s.reactive(Some(ComplianceKind::Late)) as f64,
    },
    Column {
        name: "rogue_obstacles",
        unit: "count",
        meaning: "Reactive obstacles of compliance `rogue` (they never act).",
        value: |s| s.reactive(Some(ComplianceKind::Rogue)) as f64,
    },
    Column {
        name: "targets_manoeuvred",
        unit: "count",
        meaning: "Reactive obstacles that gave way or acted in extremis at some point.",
        value: |s| {
            (0..s.episode.obstacles().len())
                .filter_map(|i| s.episode.target_helm(i))
                .filter(|h| h.manoeuvred)
                .count() as f64
        },
    },
    Column {
        name: "own_manoeuvred",
        unit: "0/1",
        meaning: "1 if the own ship made a readily apparent manoeuvre (the evaluator's) in \
                  any scored encounter.",
        value: |s| flag(s.own_manoeuvred),
    },
];

/// Number of columns.
pub const STATS_LEN: usize = COLUMNS.len();

/// Column names, in order (the names of [`COLUMNS`]).
pub const STAT_NAMES: [&str; STATS_LEN] = {
    let mut names = [""; STATS_LEN];
    let mut i = 0;
    while i < STATS_LEN {
        names[i] = COLUMNS[i].name;
        i += 1;
    }
    names
};

/// The index of the column `name`, if there is one.
pub fn index(name: &str) -> Option<usize> {
    STAT_NAMES.iter().position(|n| *n == name)
}

/// The `sampled_kind` code of `kind`: its index in [`EncounterKind::ALL`], −1 for
/// `None` (a fixed scenario).
pub fn kind_code(kind: Option<EncounterKind>) -> f64 {
    kind.and_then(|k| EncounterKind::ALL.iter().position(|&a| a == k))
        .map_or(-1.0, |i| i as f64)
}

/// Writes the statistics of `episode` (and its policy) into `row` (length
/// [`STATS_LEN`]); `kind` is what the sampler drew for it (`None` for a fixed scenario).
pub fn write(
    row: &mut [f64],
    cfg: &EnvConfig,
    episode: &Episode,
    policy: &CaaNsbPolicy,
    kind: Option<EncounterKind>,
) {
    let inputs = Inputs::new(cfg, episode, policy, kind);
    for (out, column) in row.iter_mut().zip(COLUMNS) {
        *out = (column.value)(&inputs);
    }
}

/// The statistics row of `episode` as an array (tests and single runs; the vector env
/// writes into its own buffer with [`write()`]).
pub fn row(
    cfg: &EnvConfig,
    episode: &Episode,
    policy: &CaaNsbPolicy,
    kind: Option<EncounterKind>,
) -> [f64; STATS_LEN] {
    let mut out = [0.0; STATS_LEN];
    write(&mut out, cfg, episode, policy, kind);
    out
}

/// `docs/statistics.md`: the columns as a Markdown table, then the codes of the
/// enumerated columns (from the enums' own tables).
pub fn document() -> String {
    let mut s = String::from(
        "# Episode statistics\n\n\
         Generated from `vec_env/src/stats.rs` (`COLUMNS`, the one declaration of the \
         schema) by\n`cargo run -p colav-vec-env --bin statistics_doc -- docs/statistics.md`; a test fails when \
         this file is stale.\n\n\
         One row per ended episode: `info[\"metrics\"]` of the envs, the stats rows of \
         `NativeVecEnv.step`,\nthe columns of `colavgym bench`'s `episodes.csv` and \
         `colavgym demo`'s `encounters.csv`\n(`colavgym._native.stat_columns()` gives \
         name, unit and meaning). Distances without an\nobstacle are +inf; \"not \
         reached\" is -1; flags are 0 or 1; enumerations are codes.\n\n\
         | # | column | unit | meaning |\n|---|---|---|---|\n",
    );
    for (i, c) in COLUMNS.iter().enumerate() {
        s.push_str(&format!(
            "| {i} | `{}` | {} | {} |\n",
            c.name,
            c.unit,
            c.meaning.replace('|', "\\|")
        ));
    }
    s.push_str("\n## Codes\n\n`situation` (`SITUATIONS`): ");
    let situations: Vec<String> = Situation::ALL
        .iter()
        .map(|x| format!("{} `{}`", x.code(), x.name()))
        .collect();
    s.push_str(&situations.join(", "));
    s.push_str(".\n\n`sampled_kind` (`ENCOUNTER_KINDS`): -1 a fixed scenario file, ");
    let kinds: Vec<String> = EncounterKind::ALL
        .iter()
        .map(|&k| format!("{} `{}`", kind_code(Some(k)), k.name()))
        .collect();
    s.push_str(&kinds.join(", "));
    s.push_str(".\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_snake_case_and_documented() {
        for (i, c) in COLUMNS.iter().enumerate() {
            assert_eq!(index(c.name), Some(i), "{} is not unique", c.name);
            assert!(
                c.name
                    .chars()
                    .all(|ch| ch.is_ascii_lowercase() || ch == '_'),
                "{}",
                c.name
            );
            assert!(!c.unit.is_empty() && c.meaning.ends_with('.'), "{}", c.name);
        }
        assert_eq!(STAT_NAMES.len(), STATS_LEN);
    }

    #[test]
    fn kind_codes_index_every_kind() {
        for (i, k) in EncounterKind::ALL.into_iter().enumerate() {
            assert_eq!(kind_code(Some(k)), i as f64);
        }
        assert_eq!(kind_code(None), -1.0);
    }
}
