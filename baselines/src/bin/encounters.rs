//! Collision table of the reference policy on sampled encounters, grouped by the kind the
//! sampler drew: `cargo run --release -p colav-baselines --bin encounters -- [EPISODES]
//! [SEED] [THREADS] [--list]`. Encounter j has env seed SEED + j, as in `colavgym bench`
//! and `colavgym demo`; `--list` prints every collided encounter; `key=value` arguments
//! are TOML overrides of the reference policy's `[policy]` table (e.g. `ca_time=0`);
//! `--sweep=MODEL` sets the env's sweep model (`cable`, the default, `segment`, `none`),
//! `--config=KEY=VALUE` any other env config field (TOML, e.g. `--config=cable.length=80.0`).

use colav_baselines::mode::CaaParams;
use colav_baselines::rollout::{par_map, run_episode, sample_encounter, Reference, RunSummary};
use colav_env::config::EnvConfig;
use colav_env::episode::Collision;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let list = args.iter().any(|a| a == "--list");
    let nums: Vec<u64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let overrides = args
        .iter()
        .filter(|a| a.contains('=') && !a.starts_with("--"))
        .cloned()
        .collect::<Vec<_>>()
        .join("\n");
    let params = match overrides
        .parse::<toml::Table>()
        .map_err(|e| e.to_string())
        .and_then(|t| CaaParams::from_table(&t).map_err(|e| e.to_string()))
    {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: policy overrides: {e}");
            std::process::exit(2);
        }
    };
    let n = nums.first().copied().unwrap_or(2000) as usize;
    let seed = nums.get(1).copied().unwrap_or(1000);
    let threads = nums.get(2).copied().unwrap_or(2) as usize;
    let mut cfg = EnvConfig::default();
    let config_overrides = args
        .iter()
        .filter_map(|a| a.strip_prefix("--config="))
        .collect::<Vec<_>>()
        .join("\n");
    cfg = match config_overrides
        .parse::<toml::Table>()
        .map_err(|e| e.to_string())
        .and_then(|t| cfg.with_overrides(&t).map_err(|e| e.to_string()))
    {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: --config: {e}");
            std::process::exit(2);
        }
    };
    if let Some(m) = args.iter().find_map(|a| a.strip_prefix("--sweep=")) {
        cfg.sweep = match m.parse() {
            Ok(m) => m,
            Err(_) => {
                eprintln!("error: --sweep={m}: expected cable, segment or none");
                std::process::exit(2);
            }
        };
    }
    let sampler = SamplerParams::default();
    let seeds: Vec<u64> = (0..n as u64).map(|j| seed + j).collect();
    let t0 = std::time::Instant::now();
    let rows = par_map(&seeds, threads, |&s| {
        let enc = sample_encounter(&cfg, &sampler, s);
        let r = run_episode(&cfg, &enc.spec, enc.rng, params, &mut Reference)
            .expect("sampled scenarios are valid");
        (s, enc.kind, r)
    });
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "| sampled kind | episodes | collisions | rate | inter-vessel contacts | sweep limit violated (episodes) | sweep limit violated, mean [s] | beyond CAA | COLREGs: episodes with a violation | cable: over the working load or slack > 10 s | cable: max tension, median / max [kN] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let row = |name: &str, mine: &[&(u64, EncounterKind, RunSummary)]| {
        let n = mine.len().max(1) as f64;
        let c = mine.iter().filter(|r| r.2.obstacle_collision()).count();
        let iv = mine
            .iter()
            .filter(|r| r.2.metrics.collision == Collision::InterVessel)
            .count();
        let sw = mine
            .iter()
            .filter(|r| r.2.metrics.sweep_violation_time > 0.0)
            .count();
        let sw_t: f64 = mine.iter().map(|r| r.2.metrics.sweep_violation_time).sum();
        let bc = mine.iter().filter(|r| r.2.beyond_caa).count();
        let scored = mine.iter().filter(|r| r.2.colregs.0 > 0).count();
        let bad = mine.iter().filter(|r| r.2.colregs.1 > 0).count();
        let broken = mine
            .iter()
            .filter(|r| {
                r.2.metrics.tension_over_limit_time > 0.0 || r.2.metrics.cable_slack_time > 10.0
            })
            .count();
        let mut tmax: Vec<f64> = mine.iter().map(|r| r.2.metrics.tension_max).collect();
        tmax.sort_by(f64::total_cmp);
        let median = tmax.get(tmax.len() / 2).copied().unwrap_or(0.0);
        let top = tmax.last().copied().unwrap_or(0.0);
        println!(
            "| {name} | {} | {c} | {:.2} % | {iv} | {sw} | {:.1} | {bc} | {bad}/{scored} ({:.1} %) | {broken} ({:.2} %) | {:.1} / {:.1} |",
            mine.len(),
            100.0 * c as f64 / n,
            sw_t / n,
            100.0 * bad as f64 / scored.max(1) as f64,
            100.0 * broken as f64 / n,
            median / 1000.0,
            top / 1000.0
        );
    };
    for kind in EncounterKind::ALL {
        let mine: Vec<_> = rows.iter().filter(|r| r.1 == kind).collect();
        row(kind.name(), &mine);
    }
    row("all", &rows.iter().collect::<Vec<_>>());
    // Which sweep limit (cfg.sweep_limits) the episodes violated, over all kinds.
    let lim = &cfg.sweep_limits;
    let count = |f: &dyn Fn(&colav_env::episode::EpisodeMetrics) -> bool| {
        rows.iter().filter(|r| f(&r.2.metrics)).count()
    };
    println!(
        "\nsweep limits: turn radius below {} m in {} episodes, inter-vessel distance below {} m in {}, above {} m in {}",
        lim.min_turn_radius,
        count(&|m| m.min_turn_radius < lim.min_turn_radius),
        lim.min_distance,
        count(&|m| m.inter_vessel_min < lim.min_distance),
        lim.max_distance,
        count(&|m| m.inter_vessel_max > lim.max_distance),
    );
    eprintln!("{n} encounters in {wall:.1} s");
    if list {
        for (s, k, r) in &rows {
            if r.obstacle_collision() || r.metrics.collision == Collision::InterVessel {
                println!(
                    "seed {s} {k} {} t={:.1} s min_b={:.1} m beyond_caa={}",
                    r.metrics.collision.name(),
                    r.metrics.time,
                    r.metrics.min_barycenter_obstacle,
                    r.beyond_caa
                );
            }
        }
        for (s, k, r) in &rows {
            let m = &r.metrics;
            if m.tension_over_limit_time > 0.0 || m.cable_slack_time > 10.0 {
                println!(
                    "seed {s} {k} cable: max tension {:.1} kN, {:.1} s over the working load, slack {:.1} s, inter-vessel {:.1}..{:.1} m",
                    m.tension_max / 1000.0,
                    m.tension_over_limit_time,
                    m.cable_slack_time,
                    m.inter_vessel_min,
                    m.inter_vessel_max
                );
            }
        }
    }
}
