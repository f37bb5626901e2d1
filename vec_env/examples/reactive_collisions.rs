//! Why the reference policy collides in reactive traffic: replays the collided encounters
//! of a `traffic-reactive` (or `colregs-reactive`) bench and decomposes each collision by
//! who was hit and what that target was doing, with two counterfactual re-runs of the same
//! encounter (the hit target made rogue — course and speed held; every target rogue).
//!
//! `cargo run --release -p colav-vec-env --example reactive_collisions -- [SUITE] [EPISODES]
//! [SEED] [THREADS] [-v]` with SUITE `traffic` (default) or `colregs`: encounter `j` is
//! seed `SEED + j`, the row of `colavgym bench --suite SUITE-reactive --seed SEED`.
//! Prints one line per collided encounter (`-v`: also the hit target's decisions) and the
//! table of causes.

use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::rollout::{par_map, sample_encounter};
use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::{Collision, Episode};
use colav_env::evaluation::Situation;
use colav_env::geometry::{angle_between, wrap_angle};
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::traffic::obstacle::Behaviour;
use colav_env::traffic::{ComplianceKind, Mode};
use colav_env::EpisodeRng;

/// One agent step of the hit target, as recorded.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    mode: Mode,
    /// Whom it attends to: `None`, the own ship (`Some(None)`) or obstacle `Some(Some(k))`.
    attends: Option<Option<usize>>,
    /// Commanded course minus route course \[deg\], commanded over route speed [-].
    alteration_deg: f64,
    speed_ratio: f64,
    psi: f64,
    /// The own ship (barycenter) from the target: range between the centres \[m\],
    /// relative bearing from its heading \[deg\]; own course minus target heading \[deg\].
    own_range: f64,
    own_bearing_deg: f64,
    own_course_deg: f64,
}

/// Obstacle index in the scenario of slot `k` of target `j`'s view slice (the episode's
/// `step_targets`: slot 0 is the own ship, slot `j + 1` holds the last obstacle).
fn slot_obstacle(j: usize, k: usize, n: usize) -> Option<usize> {
    match k {
        0 => None,
        _ if k == j + 1 => Some(n - 1),
        _ => Some(k - 1),
    }
}

struct Run {
    collision: Collision,
    time: f64,
    /// Per obstacle, per agent step.
    history: Vec<Vec<Sample>>,
    situations: Vec<Situation>,
    policy_mode_at_end: String,
}

fn run(cfg: &EnvConfig, spec: &ScenarioSpec, rng: EpisodeRng, record: bool) -> Run {
    let scenario = Scenario::new(spec, cfg).expect("a sampled scenario is valid");
    let mut ep = Episode::new(cfg, &scenario, rng);
    let mut policy = CaaNsbPolicy::new(cfg, &ep);
    let n = spec.obstacles.len();
    let mut history = vec![Vec::new(); n];
    let mut action = [0f32; 2];
    while !ep.is_done() {
        if record {
            for (j, h) in history.iter_mut().enumerate() {
                let o = &ep.obstacles()[j];
                let rel = ep.barycenter() - o.position();
                let heading = colav_env::geometry::unit(o.psi);
                let (own_range, own_bearing_deg, own_course_deg) = (
                    rel.norm(),
                    angle_between(&heading, &rel).to_degrees(),
                    wrap_angle(ep.barycenter_course() - o.psi).to_degrees(),
                );
                let s = match ep.target_helm(j) {
                    Some(helm) => {
                        let c = &helm.controller;
                        let cmd = c.command();
                        Sample {
                            t: ep.time(),
                            mode: c.mode(),
                            attends: c.other().map(|k| slot_obstacle(j, k, n)),
                            alteration_deg: wrap_angle(cmd.course - c.original_course())
                                .to_degrees(),
                            speed_ratio: cmd.speed / c.original_speed().max(1e-9),
                            psi: o.psi,
                            own_range,
                            own_bearing_deg,
                            own_course_deg,
                        }
                    }
                    None => Sample {
                        t: ep.time(),
                        mode: Mode::Transit,
                        attends: None,
                        alteration_deg: 0.0,
                        speed_ratio: 1.0,
                        psi: o.psi,
                        own_range,
                        own_bearing_deg,
                        own_course_deg,
                    },
                };
                h.push(s);
            }
        }
        policy.act(cfg, &ep, &mut action);
        ep.step(cfg, &action);
    }
    Run {
        collision: ep.metrics().collision,
        time: ep.time(),
        history,
        situations: ep.situations().to_vec(),
        policy_mode_at_end: format!("{:?}", policy.mode()),
    }
}

fn hit_obstacle(c: Collision) -> Option<usize> {
    match c {
        Collision::Hull { obstacle, .. } | Collision::Sweep { obstacle } => {
            Some(usize::from(obstacle))
        }
        _ => None,
    }
}

/// Window before the collision over which a target counts as having manoeuvred \[s\].
const WINDOW: f64 = 60.0;

fn cause(spec: &ScenarioSpec, r: &Run, i: usize) -> String {
    let o = &spec.obstacles[i];
    if o.behaviour == Behaviour::Static {
        return "static obstacle".into();
    }
    if o.behaviour != Behaviour::Colregs {
        return format!("non-reactive {:?}", o.behaviour);
    }
    if o.compliance == Some(ComplianceKind::Rogue) {
        return "rogue target (held course and speed)".into();
    }
    let h = &r.history[i];
    let whom = |a: Option<Option<usize>>| match a {
        Some(None) => "own ship",
        Some(Some(_)) => "other target",
        None => "-",
    };
    // The hit target's last change of command (course by more than 1°, or speed) in the
    // window before the collision, and what it was.
    let changed = |a: &Sample, b: &Sample| {
        (a.alteration_deg - b.alteration_deg).abs() > 1.0
            || (a.speed_ratio - b.speed_ratio).abs() > 1e-6
    };
    let last = h
        .windows(2)
        .rposition(|w| w[1].t >= r.time - WINDOW && changed(&w[0], &w[1]))
        .map(|k| (h[k], h[k + 1]));
    let Some((before, after)) = last else {
        let x = h.last().expect("at least one step");
        return format!(
            "steady {WINDOW:.0} s: {} ({})",
            match x.mode {
                Mode::Transit => "transit",
                Mode::StandOn => "standing on",
                Mode::GiveWay => "giving way",
                Mode::InExtremis => "in extremis",
            },
            whom(x.attends)
        );
    };
    let turn = after.alteration_deg - before.alteration_deg;
    let what = match after.mode {
        Mode::Transit | Mode::StandOn => format!(
            "resumed route ({}) while {}",
            whom(before.attends),
            if after.mode == Mode::StandOn {
                "standing on for own ship"
            } else {
                "in transit"
            }
        ),
        Mode::GiveWay => format!(
            "gave way to {}{}",
            whom(after.attends),
            if before.mode == Mode::GiveWay && before.attends == after.attends {
                " (enlarged)"
            } else {
                ""
            }
        ),
        Mode::InExtremis => format!("in extremis for {}", whom(after.attends)),
    };
    let undo = if turn.abs() > 1.0 && turn.signum() != after.alteration_deg.signum()
        || after.alteration_deg == 0.0
    {
        ", turn back"
    } else {
        ""
    };
    format!(
        "manoeuvre ≤{:.0} s: {what}{undo}",
        (r.time - after.t).div_euclid(20.0) * 20.0 + 20.0
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v");
    let pos: Vec<&String> = args.iter().filter(|a| *a != "-v").collect();
    let suite = pos.first().map_or("traffic", |s| s.as_str());
    let num: u64 = pos.get(1).map_or(2000, |s| s.parse().expect("EPISODES"));
    let seed0: u64 = pos.get(2).map_or(0, |s| s.parse().expect("SEED"));
    let threads: usize = pos.get(3).map_or(2, |s| s.parse().expect("THREADS"));
    let cfg = EnvConfig {
        action_level: ActionLevel::Guidance,
        ..EnvConfig::default()
    };
    let kinds = match suite {
        "traffic" => vec![EncounterKind::Traffic],
        "colregs" => EncounterKind::ALL
            .iter()
            .copied()
            .filter(|k| *k != EncounterKind::Traffic)
            .collect(),
        other => panic!("SUITE: traffic or colregs, not {other:?}"),
    };
    let sampler = SamplerParams {
        kinds,
        reactive_probability: 1.0,
        late_probability: 0.2,
        rogue_probability: 0.1,
        ..SamplerParams::default()
    };
    sampler.validate().expect("valid sampler");
    let seeds: Vec<u64> = (seed0..seed0 + num).collect();
    // Pass 1: which encounters collide (no recording).
    let collided: Vec<u64> = par_map(&seeds, threads, |&s| {
        let e = sample_encounter(&cfg, &sampler, s);
        let r = run(&cfg, &e.spec, e.rng, false);
        hit_obstacle(r.collision).map(|_| s)
    })
    .into_iter()
    .flatten()
    .collect();
    // Pass 2: the collided ones, recorded, and their counterfactuals.
    let rows = par_map(&collided, threads, |&s| {
        let e = sample_encounter(&cfg, &sampler, s);
        let r = run(&cfg, &e.spec, e.rng.clone(), true);
        let i = hit_obstacle(r.collision).expect("collided in pass 1");
        let c = cause(&e.spec, &r, i);
        let rogue = |spec: &mut ScenarioSpec, k: usize| {
            if spec.obstacles[k].behaviour == Behaviour::Colregs {
                spec.obstacles[k].compliance = Some(ComplianceKind::Rogue);
                spec.obstacles[k].late_range = None;
            }
        };
        let mut one = e.spec.clone();
        rogue(&mut one, i);
        let cf_one = hit_obstacle(run(&cfg, &one, e.rng.clone(), false).collision).is_some();
        let mut all = e.spec.clone();
        for k in 0..all.obstacles.len() {
            rogue(&mut all, k);
        }
        let cf_all = hit_obstacle(run(&cfg, &all, e.rng.clone(), false).collision).is_some();
        let h = &r.history[i];
        let psi_end = h.last().map_or(0.0, |x| x.psi);
        let psi_before = h
            .iter()
            .find(|x| x.t >= r.time - WINDOW)
            .map_or(psi_end, |x| x.psi);
        let o = &e.spec.obstacles[i];
        let mut line = format!(
            "seed {s:5} t={:6.1} hit obstacle {i} of {} ({:?}, {}, R={:.1} m, u={:.1} m/s) \
             own-ship situation {:?}; |Δψ| over {WINDOW:.0} s {:5.1}°; policy {}; cause: {c}; \
             collides with it rogue: {cf_one}, all rogue: {cf_all}",
            r.time,
            e.spec.obstacles.len(),
            o.behaviour,
            o.compliance.map_or("-", |c| c.name()),
            o.radius,
            o.speed,
            r.situations[i],
            angle_between(
                &colav_env::geometry::unit(psi_before),
                &colav_env::geometry::unit(psi_end)
            )
            .abs()
            .to_degrees(),
            r.policy_mode_at_end,
        );
        if verbose {
            let mut prev: Option<(Mode, Option<Option<usize>>, i64)> = None;
            for x in h {
                let key = (x.mode, x.attends, x.alteration_deg.round() as i64);
                if prev != Some(key) {
                    line += &format!(
                        "\n    t={:6.1} {:?} for {:?} alteration {:+.0}° speed ×{:.2} ψ={:.0}° own: {:.0} m at {:+.0}° course {:+.0}°",
                        x.t,
                        x.mode,
                        x.attends,
                        x.alteration_deg,
                        x.speed_ratio,
                        x.psi.to_degrees(),
                        x.own_range,
                        x.own_bearing_deg,
                        x.own_course_deg
                    );
                    prev = Some(key);
                }
            }
        }
        (c, r.situations[i], cf_one, cf_all, line)
    });
    for r in &rows {
        println!("{}", r.4);
    }
    // Table of causes: count, how many vanish with the hit target rogue / all rogue.
    let mut causes: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
    causes.sort();
    causes.dedup();
    println!(
        "\n{} of {num} encounters collided (suite {suite}-reactive, seeds {seed0}..)",
        rows.len()
    );
    println!(
        "{:<62} {:>4} {:>11} {:>11} {:>10}",
        "cause (the hit target's conduct)", "n", "overtaking", "≠ if rogue", "≠ all rog."
    );
    for c in &causes {
        let of: Vec<_> = rows.iter().filter(|r| &r.0 == c).collect();
        println!(
            "{:<62} {:>4} {:>11} {:>11} {:>10}",
            c,
            of.len(),
            of.iter().filter(|r| r.1 == Situation::Overtaking).count(),
            of.iter().filter(|r| !r.2).count(),
            of.iter().filter(|r| !r.3).count()
        );
    }
}
