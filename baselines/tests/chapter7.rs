//! The chapter-7 guarantee (Theorem 1, (7.43): d_ob ≥ d_safe (7.14)) for one USV on a
//! straight LOS path and one obstacle, tested where its premises hold, and the premises
//! that other tunings violate. See `docs/design/chapter7.md`; the table there is printed by
//! `cargo test --release -p colav-baselines --test integration chapter7:: -- --ignored --nocapture`.
//!
//! d_ob is measured as in Lemma 7.1, from the *inflated* obstacle circle: ‖p_o − p_b‖ −
//! R_obs − R_sys. The lemmas' R_o is that inflated radius, and `CaaParams::d_ca` counts
//! from the system circle, so the mode is entered at d_ob ≤ d_ca − R_obs: (7.35) needs
//! d_ca − R_obs ≥ d_switch, not d_ca ≥ d_switch.
//!
//! Premises per tuning ([`Premises::check`]):
//! - lemma tuning (d_ca = d_switch + R_obs ≈ 1161 m, α₀ = (7.41) ≈ 89.3°, r_fp = 0.025
//!   rad/s): all hold.
//! - thesis tuning (d_ca = 300 m, d_critical = 150 m, α₀ = 22.5°/52.5°, r_fp = 0.1 rad/s):
//!   (7.12), (7.8), the turn rate of (7.36)/(7.37), both d_switch conditions (7.35), both
//!   α₀ bounds (7.41) and the lookahead (7.42) fail; only the obstacle-speed, U_b,sup and
//!   ε/σ premises hold. Entry alone happens below d_safe (d_ca − R_obs < d_safe).
//! - 60° at the lemma d_ca: only (7.41) fails (for both safety angles).
//!
//! One premise no number checks: Lemmas 7.1/7.4 and (7.49) assume the vessel *steers the
//! course* χ_dca. The baseline follows a *path* (suggestion 2 line through an inscribed
//! circle) with LOS, whose course differs from the line's by up to 45° (Δ = √(μ + e²))
//! when the line starts far from the vessel. Before commit 55d2cfd a re-entry while
//! rejoining anchored the line on the nominal path ~1 km away, and the LOS steered the
//! vessel towards the obstacle: that is why 60° once measured 13 m (docs/design/chapter7.md).

use colav_baselines::bounds::{BoundInputs, Premises, Tuning};
use colav_baselines::mode::{CaaParams, Mode};
use colav_baselines::policy::CaaNsbPolicy;
use colav_env::config::EnvConfig;
use colav_env::episode::{Collision, Episode};
use colav_env::episode_rng;
use colav_env::evaluation::Situation;
use colav_env::scenario::sampler::SamplerParams;
use colav_env::scenario::Scenario;

/// Obstacle radius of every sampled encounter R_obs [m].
const R_OBS: f64 = 5.0;

/// Everything one tuning's run needs.
struct Setup {
    name: &'static str,
    cfg: EnvConfig,
    inputs: BoundInputs,
    params: CaaParams,
    sampler: SamplerParams,
}

impl Setup {
    /// One USV with heading saturation `r_fp` [rad/s] and policy `params`; the bounds are
    /// the thesis' chapter-8 numbers with this plant's R_o and k_f.
    fn new(name: &'static str, params: CaaParams, r_fp: f64) -> Self {
        let mut cfg = EnvConfig {
            num_vessels: 1,
            ..EnvConfig::default()
        };
        cfg.usv.autopilot.r_fp = r_fp;
        let inputs = BoundInputs {
            r_o: R_OBS + cfg.vessel_radius,
            k_f: cfg.usv.autopilot.k_f,
            r_fp,
            ..BoundInputs::thesis_ch8()
        };
        let sampler = SamplerParams {
            // No being_overtaken (faster than u_o,max) and no traffic (one obstacle).
            kinds: vec![
                Situation::Static.into(),
                Situation::HeadOn.into(),
                Situation::CrossingGiveWay.into(),
                Situation::CrossingStandOn.into(),
                Situation::Overtaking.into(),
            ],
            num_vessels: 1,
            speed_fraction_range: [0.1, inputs.u_o_max / 5.0],
            radius_range: [R_OBS, R_OBS],
            random_maneuver_probability: 0.0,
            // Centre distance: the obstacle starts 100 m outside the avoidance range.
            min_start_distance: params.d_ca + cfg.vessel_radius + 100.0,
            tcpa_range: [300.0, 500.0],
            path_length: 8000.0,
            duration: Some(900.0),
            ..SamplerParams::default()
        };
        sampler.validate().unwrap();
        params.validate().unwrap();
        Self {
            name,
            cfg,
            inputs,
            params,
            sampler,
        }
    }

    /// The lemma tuning: d_ca = d_critical = max(d_switch, d_switch,critical) + R_obs
    /// (7.35), α₀ = critical α₀ = (7.41), r_fp = 0.025 rad/s ≤ σ·F_kd (7.12). Every
    /// encounter is handled as critical (shortest way out, (7.39)) with the same α₀: the
    /// lemma is about the avoidance turn, not COLREGs stand-on.
    fn lemma() -> Self {
        let r_fp = BoundInputs::thesis_ch8().r_fp;
        let probe = Self::new("lemma", CaaParams::default(), r_fp);
        let b = probe.inputs.evaluate();
        let d_ca = b.d_switch.max(b.d_switch_critical) + R_OBS;
        let params = CaaParams {
            d_ca,
            d_critical: d_ca,
            alpha0: b.alpha0_min,
            critical_alpha0: b.alpha0_min,
            ..CaaParams::default()
        };
        Self::new("lemma", params, r_fp)
    }

    /// The thesis' chapter-8 tuning: `CaaParams::default()` (d_ca = 300 m, d_critical =
    /// 150 m, α₀ = 22.5°, critical α₀ = 52.5°) and the env's autopilot (r_fp = 0.1 rad/s).
    fn thesis() -> Self {
        Self::new(
            "thesis",
            CaaParams::default(),
            EnvConfig::default().usv.autopilot.r_fp,
        )
    }

    /// The lemma tuning with α₀ = critical α₀ = 60°.
    fn sixty_degrees() -> Self {
        let lemma = Self::lemma();
        let a = 60f64.to_radians();
        let params = CaaParams {
            alpha0: a,
            critical_alpha0: a,
            ..lemma.params
        };
        Self::new("60deg", params, lemma.inputs.r_fp)
    }

    /// The numbers of this set-up that the premises are checked against.
    fn tuning(&self) -> Tuning {
        Tuning {
            d_ca: self.params.d_ca,
            d_critical: self.params.d_critical,
            alpha0: self.params.alpha0,
            critical_alpha0: self.params.critical_alpha0,
            heading_rate_max: self.cfg.usv.autopilot.heading_rate_max,
            turn_radius: if self.params.circles {
                self.cfg.path.r_c
            } else {
                0.0
            },
            lookahead: self.cfg.mu.sqrt(),
            obstacle_radius_max: self.sampler.radius_range[1],
            obstacle_speed_max: self.sampler.speed_fraction_range[1] * self.sampler.speed,
        }
    }

    fn premises(&self) -> Premises {
        Premises::check(&self.inputs, &self.tuning())
    }
}

/// What `n` sampled encounters of a set-up gave.
struct Measured {
    n: u64,
    /// Smallest d_ob over all encounters and times [m].
    worst: f64,
    worst_case: String,
    /// Encounters whose smallest d_ob was below d_safe.
    below: usize,
    collisions: usize,
    /// Smallest d_ob at a mode entry [m].
    min_entry: f64,
    /// Mode entries at d_ob below the d_switch of the mode entered (the premise of
    /// Lemma 7.4, per entry). The mode machine decides once per `decision_interval`, so
    /// an entry can come up to (U_b + u_o)·1 s ≈ 8 m inside d_ca.
    late_entries: usize,
}

fn measure(s: &Setup, n: u64) -> Measured {
    let b = s.inputs.evaluate();
    let mut m = Measured {
        n,
        worst: f64::INFINITY,
        worst_case: String::new(),
        below: 0,
        collisions: 0,
        min_entry: f64::INFINITY,
        late_entries: 0,
    };
    for k in 0..n {
        let mut rng = episode_rng(77, 0, k);
        let (kind, spec) = s.sampler.sample(&mut rng);
        let mut ep = Episode::new(&s.cfg, &Scenario::new(&spec, &s.cfg).unwrap(), rng);
        let mut policy = CaaNsbPolicy::with_params(s.params, &s.cfg, &ep);
        let mut a = [0f32; 2];
        let mut worst = f64::INFINITY;
        let d_ob = |ep: &Episode| {
            let p = ep.barycenter();
            let r_sys = ep.system_radius(&s.cfg);
            ep.obstacles()
                .iter()
                .map(|o| (o.position() - p).norm() - o.radius - r_sys)
                .fold(f64::INFINITY, f64::min)
        };
        while !ep.is_done() {
            let before = policy.mode();
            policy.act(&s.cfg, &ep, &mut a);
            if before == Mode::PathFollowing && policy.mode() != Mode::PathFollowing {
                let d = d_ob(&ep);
                m.min_entry = m.min_entry.min(d);
                // (7.35) with (7.39) for the critical mode, with (7.36) otherwise.
                let d_switch = if policy.mode() == Mode::Critical {
                    b.d_switch_critical
                } else {
                    b.d_switch
                };
                if d < d_switch {
                    m.late_entries += 1;
                }
            }
            ep.step(&s.cfg, &a);
            let d = d_ob(&ep);
            if d < worst {
                worst = d;
                if d < m.worst {
                    m.worst = d;
                    m.worst_case = format!(
                        "encounter {k} ({kind}) at t = {:.0} s: {:?}",
                        ep.time(),
                        spec.obstacles
                    );
                }
            }
        }
        m.below += usize::from(worst < b.d_safe);
        m.collisions += usize::from(ep.metrics().collision != Collision::None);
    }
    m
}

/// (a) Theorem 1 where every premise holds: d_ob ≥ d_safe in every sampled encounter.
#[test]
fn lemma_tuning_meets_every_premise_and_keeps_d_safe() {
    let s = Setup::lemma();
    let b = s.inputs.evaluate();
    let p = s.premises();
    assert!(p.all(), "premises fail: {:?}", p.violated());
    let m = measure(&s, 300);
    eprintln!(
        "lemma: worst d_ob {:.1} m, d_safe {:.1} m, smallest entry d_ob {:.1} m (d_switch {:.1} m)",
        m.worst, b.d_safe, m.min_entry, b.d_switch
    );
    // Lemma 7.4's premise per entry: the encounters start outside d_ca, so every entry
    // happens at d_ob ≥ d_switch. An entry below it would fall outside the theorem.
    assert_eq!(m.late_entries, 0, "entries below d_switch: {}", m.min_entry);
    assert!(
        m.worst >= b.d_safe,
        "d_ob {:.1} m < d_safe {:.1} m in {}",
        m.worst,
        b.d_safe,
        m.worst_case
    );
    assert_eq!(m.below, 0);
    assert_eq!(m.collisions, 0);
}

/// The harness can fail: where d_ca − R_obs < d_safe and the trigger is distance-only
/// (5.12b) (`ca_time` 0), the mode is entered below d_safe, so any encounter that
/// triggers it must be reported below d_safe (whatever the policy does afterwards).
#[test]
fn measurement_reports_d_safe_violations_where_entry_is_below_d_safe() {
    let thesis = Setup::thesis();
    let params = CaaParams {
        ca_time: 0.0,
        ..thesis.params
    };
    let s = Setup::new("thesis, distance-only trigger", params, thesis.inputs.r_fp);
    let b = s.inputs.evaluate();
    assert!(s.params.d_ca - R_OBS < b.d_safe);
    let m = measure(&s, 10);
    assert!(m.min_entry < b.d_safe && m.worst < b.d_safe);
    assert_eq!(m.below, 10);
    assert!(m.late_entries >= 10);
}

/// (b) Which premises the thesis tuning and the 60° tuning violate, computed from the
/// bounds.
#[test]
fn thesis_and_sixty_degree_tunings_violate_named_premises() {
    let thesis = Setup::thesis().premises();
    assert_eq!(
        thesis.violated(),
        vec![
            "(7.12) r_fp <= sigma F_kd",
            "(7.8) heading_rate_max + r_fp < sway limit",
            "(7.36)/(7.37) turn rate >= min(r_fp, k_f pi)",
            "(7.35) d_ca - R_obs >= d_switch",
            "(7.35)/(7.39) d_critical - R_obs >= d_switch_critical",
            "(7.41) alpha0 >= arccos(R_o/(R_o + d_safe)) + eps",
            "(7.41) critical alpha0",
            "(7.42) lookahead",
        ]
    );
    // With the lemma's r_fp the thesis distances and angles still fail, and only those.
    let with_lemma_r_fp = Premises::check(&Setup::lemma().inputs, &Setup::thesis().tuning());
    assert_eq!(
        with_lemma_r_fp.violated(),
        vec![
            "(7.35) d_ca - R_obs >= d_switch",
            "(7.35)/(7.39) d_critical - R_obs >= d_switch_critical",
            "(7.41) alpha0 >= arccos(R_o/(R_o + d_safe)) + eps",
            "(7.41) critical alpha0",
        ]
    );
    let sixty = Setup::sixty_degrees().premises();
    assert_eq!(
        sixty.violated(),
        vec![
            "(7.41) alpha0 >= arccos(R_o/(R_o + d_safe)) + eps",
            "(7.41) critical alpha0",
        ]
    );
    // The test's old set-up (d_ca = d_switch, d_ob counted from the uninflated surface)
    // misses (7.35) by R_obs.
    let lemma = Setup::lemma();
    let old = Tuning {
        d_ca: lemma.inputs.evaluate().d_switch,
        ..lemma.tuning()
    };
    assert_eq!(
        Premises::check(&lemma.inputs, &old).violated(),
        vec!["(7.35) d_ca - R_obs >= d_switch"]
    );
    // α₀ at π/2 is outside (7.41) (the old test clamped to it silently).
    let clamped = Tuning {
        alpha0: std::f64::consts::FRAC_PI_2,
        ..lemma.tuning()
    };
    assert!(!Premises::check(&lemma.inputs, &clamped).alpha0_admissible);
}

/// Prints the table of docs/design/chapter7.md (measurement, not a check).
#[test]
#[ignore]
fn chapter7_table() {
    let issue_thesis = {
        let p = CaaParams {
            d_critical: 300.0,
            critical_alpha0: CaaParams::default().alpha0,
            ..CaaParams::default()
        };
        Setup::new("300m/22.5deg, d_crit = d_ca, r_fp 0.025", p, 0.025)
    };
    println!("| tuning | d_ca [m] | alpha0 [deg] | r_fp [rad/s] | premises violated | worst d_ob [m] | d_safe [m] | below d_safe | collisions | smallest entry d_ob [m] |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for s in [
        Setup::thesis(),
        issue_thesis,
        Setup::lemma(),
        Setup::sixty_degrees(),
    ] {
        let b = s.inputs.evaluate();
        let m = measure(&s, 500);
        let v = s.premises().violated();
        println!(
            "| {} | {:.0} | {:.1} / {:.1} | {} | {} | {:.1} | {:.1} | {}/{} | {} | {:.1} |",
            s.name,
            s.params.d_ca,
            s.params.alpha0.to_degrees(),
            s.params.critical_alpha0.to_degrees(),
            s.inputs.r_fp,
            if v.is_empty() {
                "none".to_owned()
            } else {
                v.join("; ")
            },
            m.worst,
            b.d_safe,
            m.below,
            m.n,
            m.collisions,
            m.min_entry
        );
        println!("  worst: {}", m.worst_case);
    }
}
