//! Decision-by-decision trace of the reference policy on one sampled encounter, for
//! debugging: `cargo run --release -p colav-baselines --example trace -- SEED [EVERY_S]`,
//! or a thesis scenario by name in place of SEED (run with the towed cable).

use colav_baselines::mode::Mode;
use colav_baselines::policy::CaaNsbPolicy;
use colav_baselines::rollout::sample_encounter;
use colav_env::config::EnvConfig;
use colav_env::episode::Episode;
use colav_env::geometry::angle_of;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::Scenario;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let seed = args.first().copied().unwrap_or(0.0) as u64;
    let every = args.get(1).copied().unwrap_or(5.0);
    let mut cfg = EnvConfig::default();
    let mut enc = sample_encounter(&cfg, &SamplerParams::default(), seed);
    if let Some(name) = std::env::args()
        .nth(1)
        .filter(|a| a.parse::<f64>().is_err())
    {
        let file = colav_baselines::reproduction::thesis_scenarios()
            .expect("the embedded set")
            .into_iter()
            .map(|(_, f)| f)
            .find(|f| f.spec.name == name)
            .expect("a thesis scenario name");
        cfg = file.spec.config(&cfg).expect("valid");
        enc.spec = file.spec;
    }
    println!("seed {seed}: {} ", enc.kind);
    for o in &enc.spec.obstacles {
        println!("  obstacle {o:?}");
    }
    let mut ep = Episode::new(
        &cfg,
        &Scenario::new(&enc.spec, &cfg).expect("valid"),
        enc.rng,
    );
    let mut policy = CaaNsbPolicy::new(&cfg, &ep);
    let mut action = [0f32; 2];
    let mut next = 0.0;
    let mut last = (Mode::PathFollowing, policy.mode_state().action);
    while !ep.is_done() {
        policy.act(&cfg, &ep, &mut action);
        let t = ep.time();
        let now = (policy.mode(), policy.mode_state().action);
        if t + 1e-9 >= next || now != last {
            last = now;
            next = t + every;
            if std::env::var("TRACE_CONES").is_ok() {
                let mut mem = [None; 8];
                let per = colav_baselines::mode::perceive(policy.params(), &cfg, &ep, &mut mem);
                for c in per.merged.as_slice() {
                    println!(
                        "    cone port={:.1} width={:.1} members={:b} full={}",
                        c.edges.port().to_degrees(),
                        c.edges.width().to_degrees(),
                        c.members,
                        c.is_full()
                    );
                }
                for a in &per.assessments[..per.count] {
                    println!("    {a:?}");
                }
            }
            let p = ep.barycenter();
            if let Some(c) = ep.cable() {
                let u = ep.usvs();
                println!(
                    "    d12={:.1} T=[{:.0},{:.0}] u=[{:.2},{:.2}] psi=[{:.0},{:.0}] U_b={:.2}",
                    (u[0].state.position() - u[1].state.position()).norm(),
                    c.end_tension[0],
                    c.end_tension[1],
                    u[0].state.u,
                    u[1].state.u,
                    u[0].state.psi.to_degrees(),
                    u[1].state.psi.to_degrees(),
                    ep.barycenter_velocity().norm()
                );
            }
            let ms = policy.mode_state();
            let mut obs = String::new();
            for o in ep.obstacles() {
                let d = (o.position() - p).norm() - o.radius;
                obs += &format!(
                    " [d={:.0} brg={:.0} crs={:.0} u={:.1}]",
                    d,
                    angle_of(&(o.position() - p)).to_degrees(),
                    o.psi.to_degrees(),
                    o.u
                );
            }
            println!(
                "t={t:6.1} p=({:7.1},{:7.1}) chi={:6.1} los={:6.1} mode={:?} act={:?} rule={:?} ca={:6.1} trig={:b} phase={:?} a=[{:.2},{:.2}]{obs}",
                p.x,
                p.y,
                ep.barycenter_course().to_degrees(),
                ep.guidance_view().chi_los.to_degrees(),
                ms.mode,
                ms.action,
                ms.rule,
                ms.avoidance_course.to_degrees(),
                ms.trigger,
                policy.trajectory().phase(),
                action[0],
                action[1]
            );
        }
        ep.step(&cfg, &action);
    }
    println!(
        "end t={:.1} collision={:?} min_b={:.1}",
        ep.time(),
        ep.metrics().collision,
        ep.metrics().min_barycenter_obstacle
    );
}
