//! Throughput of the vectorised env (issue 5):
//! `cargo run --release -p colav-vec-env --bin throughput [-- --quick]`.
//!
//! Prints agent steps/s and physics steps/s (agent steps × substeps) over
//! `num_envs` ∈ {1, 64, 1024, 4096, 16384} × threads ∈ {1, 2}, stepping with zero actions
//! and with the reference policy's actions computed every step, the 2-thread speed-up per
//! `num_envs`, and the bytes of state per env.
//!
//! Setup: the default config (guidance level, two vessels, dt = 0.1 s, decision interval
//! 1 s), next-step autoreset, and episodes of exactly 4 obstacles: the sampler's traffic
//! encounters draw 2..=`max_obstacles` obstacles, so the benchmark samples a pool of 256
//! traffic encounters with `max_obstacles = 4`, keeps those of 4, and gives every episode
//! one of them (`ScenarioSource::Fixed`); `--sampler` uses the sampler directly instead
//! (every kind, 1–4 obstacles).
//!
//! Interleaved measurement: for each `num_envs`, one `VecEnv` per thread count is built and
//! warmed up, then they take turns in slices of 0.25 s until each has stepped for the
//! cell's wall time; a cell's figure is its steps over its own time. Host disturbances
//! (this machine is shared) then fall on 1 and 2 threads alike, so the speed-up is
//! comparable run to run, which back-to-back cells were not (1.4× to 1.8× on the same
//! build). "CPUs busy" is the process's CPU time over the wall time of the cell: about the thread
//! count on an idle machine; less means other processes took the cores (then the 2-thread
//! figures and the speed-up are not meaningful). The parallel efficiency compares agent
//! steps per CPU-second of 2 threads with 1 (1.00: no loss to threading), which stays
//! meaningful on a shared machine.
//!
//! Multi-agent (issue 15): then the same comparison for [`MultiAgentVecEnv`] (N formations
//! × 2 agents) against the single-agent `VecEnv` on the same work — the vessel level
//! (the multi-agent env's default), the same scenarios, zero actions — interleaved the
//! same way, at `--multiagent-envs` (default 4096) formations: formation steps/s (both
//! agents; agent steps are twice that) and the ratio to the single-agent rate. Target:
//! ≥ 150 k formation steps/s at N = 4096 and at most 10 % below the single agent.
//!
//! Options: `--quick` (0.3 s per cell), `--seconds S` (per cell, default 1.5),
//! `--envs 1,64,…`, `--threads 1,2`, `--sampler`, `--multiagent-envs 4096,…`,
//! `--multiagent` (the multi-agent table only).

use std::time::{Duration, Instant};

use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::{ActionLevel, EnvConfig};
use colav_env::episode::Episode;
use colav_env::episode_rng;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::ScenarioSpec;
use colav_vec_env::{AutoresetMode, BatchEnv, MultiAgentVecEnv, ScenarioSource, VecEnv};

/// Obstacles of every benchmark episode (issue 5).
const OBSTACLES: usize = 4;
/// Distinct fixed scenarios the episodes draw from.
const POOL: usize = 256;

struct Options {
    seconds: f64,
    envs: Vec<usize>,
    threads: Vec<usize>,
    sampler: bool,
    multiagent_envs: Vec<usize>,
    multiagent_only: bool,
}

fn parse_list(s: &str, what: &str) -> Vec<usize> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse()
                .unwrap_or_else(|_| usage(&format!("{what}: {x:?} is not a whole number")))
        })
        .collect()
}

fn usage(msg: &str) -> ! {
    eprintln!(
        "throughput: {msg}\nusage: throughput [--quick] [--seconds S] [--repeat R] \
         [--envs 1,64,1024] [--threads 1,2] [--sampler] [--multiagent-envs 4096] \
         [--multiagent]"
    );
    std::process::exit(2)
}

fn options() -> Options {
    let mut o = Options {
        seconds: 1.5,
        envs: vec![1, 64, 1024, 4096, 16384],
        threads: vec![1, 2],
        sampler: false,
        multiagent_envs: vec![4096],
        multiagent_only: false,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| usage(&format!("{a} needs a value")))
        };
        match a.as_str() {
            "--quick" => o.seconds = 0.3,
            "--seconds" => {
                o.seconds = value()
                    .parse()
                    .ok()
                    .filter(|s: &f64| *s > 0.0)
                    .unwrap_or_else(|| usage("--seconds needs a positive number"))
            }
            "--envs" => o.envs = parse_list(&value(), "--envs"),
            "--threads" => o.threads = parse_list(&value(), "--threads"),
            "--sampler" => o.sampler = true,
            "--multiagent-envs" => o.multiagent_envs = parse_list(&value(), "--multiagent-envs"),
            "--multiagent" => o.multiagent_only = true,
            "-h" | "--help" => usage("help"),
            other => usage(&format!("unknown argument {other:?}")),
        }
    }
    if o.envs.contains(&0) || o.threads.contains(&0) || o.multiagent_envs.contains(&0) {
        usage("--envs, --multiagent-envs and --threads must be at least 1");
    }
    o
}

/// `POOL` traffic encounters of exactly `OBSTACLES` obstacles, drawn from the sampler.
fn four_obstacle_pool() -> Vec<ScenarioSpec> {
    let p = SamplerParams {
        kinds: vec![EncounterKind::Traffic],
        max_obstacles: OBSTACLES,
        ..SamplerParams::default()
    };
    p.validate().expect("valid sampler parameters");
    (0u64..)
        .map(|i| p.sample(&mut episode_rng(2024, i, 0)).1)
        .filter(|s| s.obstacles.len() == OBSTACLES)
        .take(POOL)
        .collect()
}

/// CPU time \[s\] of this process so far, all threads (Linux `/proc/self/stat`, in 10 ms
/// ticks); `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let mut fields = stat.rsplit_once(')')?.1.split_whitespace().skip(11);
    let utime: f64 = fields.next()?.parse().ok()?;
    let stime: f64 = fields.next()?.parse().ok()?;
    // USER_HZ is 100 on Linux.
    Some((utime + stime) / 100.0)
}

/// Length \[s\] of one interleaved measurement slice.
const SLICE: f64 = 0.25;

/// One measured cell, accumulated over its slices.
#[derive(Default)]
struct Cell {
    /// Batched steps taken.
    batched_steps: usize,
    /// Agent steps taken (batched steps × `num_envs`).
    agent_steps: usize,
    /// Wall time \[s\] spent stepping.
    seconds: f64,
    /// CPU time \[s\] of the process while stepping (`None` where unknown).
    cpu_seconds: Option<f64>,
}

impl Cell {
    fn agent_steps_per_s(&self) -> f64 {
        self.agent_steps as f64 / self.seconds
    }

    /// CPUs kept busy on average (CPU time / wall time); below the thread count when the
    /// machine is shared or threads wait.
    fn cpus(&self) -> Option<f64> {
        self.cpu_seconds.map(|c| c / self.seconds)
    }
}

/// One batched step of `v`: with `reference`, the reference actions are computed first
/// and stepped with, else `actions` (zeros) are.
fn one_step(v: &mut dyn BatchEnv, reference: bool, actions: &mut [f32]) {
    if reference {
        v.reference_actions(actions)
            .expect("buffer of the right length");
    }
    v.step(actions).expect("finite actions of the right length");
}

/// Steps every env of `envs` (one per thread count, or per kind of batch) for `seconds`
/// each, in turns of [`SLICE`], after a warm-up of each; returns one cell per env.
fn measure_interleaved(envs: &mut [&mut dyn BatchEnv], reference: bool, seconds: f64) -> Vec<Cell> {
    let mut actions: Vec<Vec<f32>> = envs
        .iter()
        .map(|v| vec![0.0f32; v.num_envs() * v.action_dim()])
        .collect();
    let warm_up = Duration::from_secs_f64((seconds / 5.0).clamp(0.05, SLICE));
    for (v, a) in envs.iter_mut().zip(&mut actions) {
        let start = Instant::now();
        while start.elapsed() < warm_up {
            one_step(*v, reference, a);
        }
    }
    let mut cells: Vec<Cell> = envs.iter().map(|_| Cell::default()).collect();
    let slice = SLICE.min(seconds);
    let done = |c: &Cell| c.seconds >= seconds && c.batched_steps > 0;
    while !cells.iter().all(done) {
        for ((v, a), cell) in envs.iter_mut().zip(&mut actions).zip(&mut cells) {
            if done(cell) {
                continue;
            }
            let budget = Duration::from_secs_f64(slice.min(seconds - cell.seconds).max(1e-3));
            let cpu0 = cpu_seconds();
            let start = Instant::now();
            let mut steps = 0;
            while steps == 0 || start.elapsed() < budget {
                one_step(*v, reference, a);
                steps += 1;
            }
            cell.seconds += start.elapsed().as_secs_f64();
            cell.batched_steps += steps;
            cell.agent_steps += steps * v.num_envs();
            cell.cpu_seconds = cpu0
                .zip(cpu_seconds())
                .map(|(c0, c1)| cell.cpu_seconds.unwrap_or(0.0) + (c1 - c0));
        }
    }
    cells
}

/// `12345678` → `12 345 678`.
fn thousands(x: f64) -> String {
    let s = format!("{:.0}", x);
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

fn main() {
    let o = options();
    let cfg = EnvConfig::default();
    let substeps = cfg.substeps();
    let (source, source_name) = if o.sampler {
        (
            ScenarioSource::Sampler(SamplerParams::default()),
            "the default sampler (every kind, 1 to 4 obstacles)".to_owned(),
        )
    } else {
        (
            ScenarioSource::Fixed(four_obstacle_pool().into_iter().map(Into::into).collect()),
            format!("{POOL} sampled traffic encounters of exactly {OBSTACLES} obstacles"),
        )
    };
    println!("colav-vec-env throughput");
    println!(
        "config: {:?} level, {} vessels, dt = {} s, decision interval = {} s ({substeps} physics \
         steps per agent step), next-step autoreset",
        cfg.action_level, cfg.num_vessels, cfg.dt, cfg.decision_interval
    );
    println!("scenarios: {source_name}");
    if !o.multiagent_only {
        single_agent(&o, &cfg, &source);
    }
    multiagent(&o, &cfg, &source);
}

/// The single-agent table: every `num_envs` × thread count, plain and with the reference.
fn single_agent(o: &Options, cfg: &EnvConfig, source: &ScenarioSource) {
    let substeps = cfg.substeps();
    println!(
        "{} s per cell after a warm-up, thread counts interleaved in {SLICE} s slices; \
         \"+ reference\" computes the reference policy's actions every step and steps with \
         them, else zero actions",
        o.seconds
    );
    println!();
    println!(
        "| num_envs | threads | agent steps/s | physics steps/s | CPUs busy | + reference: agent \
         steps/s | + reference: physics steps/s | CPUs busy | bytes/env |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut results = Vec::new();
    let mut bytes = None;
    for &n in &o.envs {
        let mut envs: Vec<VecEnv> = o
            .threads
            .iter()
            .map(|&t| {
                let mut v = VecEnv::new(cfg.clone(), source.clone(), n, t, AutoresetMode::NextStep)
                    .expect("valid setup");
                v.reset(Some(0), None, None).expect("no seed list");
                v
            })
            .collect();
        let mut batches: Vec<&mut dyn BatchEnv> = envs.iter_mut().map(|v| v as _).collect();
        let plain = measure_interleaved(&mut batches, false, o.seconds);
        let with_ref = measure_interleaved(&mut batches, true, o.seconds);
        for (((&t, v), plain), with_ref) in o.threads.iter().zip(&envs).zip(plain).zip(with_ref) {
            let b = v.bytes_per_env();
            bytes.get_or_insert((b, v.episode(0).clone(), v.policy(0).clone()));
            let cpus = |c: &Cell| c.cpus().map_or("n/a".to_owned(), |x| format!("{x:.2}"));
            println!(
                "| {n} | {t} | {} | {} | {} | {} | {} | {} | {b} |",
                thousands(plain.agent_steps_per_s()),
                thousands(plain.agent_steps_per_s() * substeps as f64),
                cpus(&plain),
                thousands(with_ref.agent_steps_per_s()),
                thousands(with_ref.agent_steps_per_s() * substeps as f64),
                cpus(&with_ref),
            );
            if plain.batched_steps < 5 || with_ref.batched_steps < 5 {
                println!(
                    "|  |  | ({} and {} batched steps only: raise --seconds for a steadier \
                     figure) | | | | | | |",
                    plain.batched_steps, with_ref.batched_steps
                );
            }
            results.push((n, t, plain, with_ref));
        }
    }
    if o.threads.contains(&1) && o.threads.contains(&2) {
        println!();
        println!(
            "| num_envs | 2-thread speed-up | + reference: 2-thread speed-up | parallel \
             efficiency | + reference: parallel efficiency |"
        );
        println!("|---:|---:|---:|---:|---:|");
        // Agent steps per CPU-second, 2 threads over 1: what the speed-up would be over 2×
        // on two idle cores (time a worker spins or waits counts against it).
        let efficiency = |a: &Cell, b: &Cell| match (a.cpus(), b.cpus()) {
            (Some(ca), Some(cb)) if ca > 0.0 && cb > 0.0 => {
                format!(
                    "{:.2}",
                    (b.agent_steps_per_s() / cb) / (a.agent_steps_per_s() / ca)
                )
            }
            _ => "n/a".to_owned(),
        };
        for &n in &o.envs {
            let get = |t| results.iter().find(|r| r.0 == n && r.1 == t);
            if let (Some(a), Some(b)) = (get(1), get(2)) {
                println!(
                    "| {n} | {:.2}× | {:.2}× | {} | {} |",
                    b.2.agent_steps_per_s() / a.2.agent_steps_per_s(),
                    b.3.agent_steps_per_s() / a.3.agent_steps_per_s(),
                    efficiency(&a.2, &b.2),
                    efficiency(&a.3, &b.3),
                );
            }
        }
    }
    if let Some((b, ep, policy)) = bytes {
        let episode = std::mem::size_of::<Episode>() + ep.heap_bytes();
        let policy = std::mem::size_of::<CaaNsbPolicy>() + policy.heap_bytes();
        println!();
        println!(
            "state per env: {b} bytes = episode {episode} + reference policy {policy} + scenario \
             buffer and bookkeeping {} (episode + policy: {} bytes, {:.2} KiB)",
            b - episode - policy,
            episode + policy,
            (episode + policy) as f64 / 1024.0
        );
    }
}

/// The multi-agent table: [`MultiAgentVecEnv`] against the single-agent [`VecEnv`] on the
/// same work (vessel level, the same scenarios, zero actions), interleaved.
fn multiagent(o: &Options, cfg: &EnvConfig, source: &ScenarioSource) {
    let cfg = EnvConfig {
        action_level: ActionLevel::Vessel,
        ..cfg.clone()
    };
    println!();
    println!(
        "multi-agent: N formations × 2 agents (MultiAgentVecEnv) against the single-agent \
         VecEnv, both at the vessel level with zero actions, interleaved in {SLICE} s slices, \
         {} s per cell; a formation step is one agent step of both agents",
        o.seconds
    );
    println!();
    println!(
        "| formations N | threads | single-agent env steps/s | multi-agent formation steps/s | \
         agent steps/s | multi / single | CPUs busy (single, multi) | single per CPU-s | multi \
         per CPU-s | multi / single per CPU-s |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &n in &o.multiagent_envs {
        for &t in &o.threads {
            let mut single =
                VecEnv::new(cfg.clone(), source.clone(), n, t, AutoresetMode::NextStep)
                    .expect("valid setup");
            single.reset(Some(0), None, None).expect("no seed list");
            let mut multi =
                MultiAgentVecEnv::new(cfg.clone(), source.clone(), n, t, AutoresetMode::NextStep)
                    .expect("valid setup");
            multi.reset(Some(0), None, None).expect("no seed list");
            let mut batches: [&mut dyn BatchEnv; 2] = [&mut single, &mut multi];
            let cells = measure_interleaved(&mut batches, false, o.seconds);
            let cpus = |c: &Cell| c.cpus().map_or("n/a".to_owned(), |x| format!("{x:.2}"));
            let (s, m) = (&cells[0], &cells[1]);
            // Steps per CPU-second: what the rate would be on idle cores, comparable on a
            // shared machine where the wall-clock rates follow the load.
            let per_cpu = |c: &Cell| c.cpu_seconds.map(|cpu| c.agent_steps as f64 / cpu);
            let (sc, mc) = (per_cpu(s), per_cpu(m));
            let show = |x: Option<f64>| x.map_or("n/a".to_owned(), thousands);
            println!(
                "| {n} | {t} | {} | {} | {} | {:.3} | {}, {} | {} | {} | {} |",
                thousands(s.agent_steps_per_s()),
                thousands(m.agent_steps_per_s()),
                thousands(2.0 * m.agent_steps_per_s()),
                m.agent_steps_per_s() / s.agent_steps_per_s(),
                cpus(s),
                cpus(m),
                show(sc),
                show(mc),
                sc.zip(mc)
                    .map_or("n/a".to_owned(), |(a, b)| format!("{:.3}", b / a)),
            );
        }
    }
}
