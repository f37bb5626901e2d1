//! The action and reward tables (`episode::action`, `episode::reward`) describe what the
//! episode does: each action component decodes to the physical value its `range` names,
//! the inverse maps undo the decoding, and the reward table has exactly the fields of
//! `RewardWeights`.

use colav_env::config::{ActionLevel, EnvConfig, RewardWeights};
use colav_env::episode::action::{
    action_blocks, action_dim, action_fields, actuator_action, guidance_action, vessel_action,
    ActuatorSlot, GuidanceSlot, VesselSlot, ACTUATOR, GUIDANCE, VESSEL,
};
use colav_env::episode::reward::{RewardWhen, REWARD_PARAMS};
use colav_env::guidance::nsb::SurgeHeading;
use colav_env::plant::waterjet::JetDemand;

const U_D: f64 = 5.0;

/// The physical values at −1, 0, +1 of a slot.
fn ends(decode: impl Fn(f64) -> f64) -> [f64; 3] {
    [decode(-1.0), decode(0.0), decode(1.0)]
}

#[test]
fn every_component_decodes_to_the_values_its_range_names() {
    let cfg = EnvConfig::default();
    let (a, ap, wj) = (&cfg.action, &cfg.usv.autopilot, &cfg.usv.waterjet);
    let m = a.max_course_offset;
    let d = |f: fn(&EnvConfig, f64, f64) -> f64| ends(|x| f(&cfg, U_D, x));
    assert_eq!(d(GuidanceSlot::Course.field().decode), [-m, 0.0, m]);
    assert_eq!(
        d(GuidanceSlot::Speed.field().decode),
        [a.speed_min, U_D, a.speed_max]
    );
    assert_eq!(
        d(VesselSlot::Surge.field().decode),
        [ap.u_min, U_D.clamp(ap.u_min, ap.u_max), ap.u_max]
    );
    assert_eq!(d(VesselSlot::Heading.field().decode), [-m, 0.0, m]);
    let t = d(ActuatorSlot::Throttle.field().decode);
    assert_eq!([t[0], t[2]], [wj.rpm_min, wj.rpm_max]);
    assert!((t[1] - 0.5 * (wj.rpm_min + wj.rpm_max)).abs() < 1e-9 * wj.rpm_max);
    assert_eq!(
        d(ActuatorSlot::Nozzle.field().decode),
        [-wj.nozzle_max, 0.0, wj.nozzle_max]
    );
    // Beyond [−1, 1] a component is clamped.
    for f in GUIDANCE.iter().chain(&VESSEL).chain(&ACTUATOR) {
        assert_eq!(
            (f.decode)(&cfg, U_D, 3.0),
            (f.decode)(&cfg, U_D, 1.0),
            "{}",
            f.name
        );
        assert_eq!(
            (f.decode)(&cfg, U_D, -3.0),
            (f.decode)(&cfg, U_D, -1.0),
            "{}",
            f.name
        );
    }
}

#[test]
fn the_inverse_maps_undo_the_decoding() {
    let cfg = EnvConfig::default();
    for k in -8..=8 {
        let a = k as f64 / 8.0;
        let course = GuidanceSlot::Course.decode(&cfg, U_D, a);
        let speed = GuidanceSlot::Speed.decode(&cfg, U_D, a);
        let g = guidance_action(&cfg, U_D, 0.0, course, speed);
        let refs = SurgeHeading {
            surge: VesselSlot::Surge.decode(&cfg, U_D, a),
            heading: VesselSlot::Heading.decode(&cfg, U_D, a),
        };
        let v = vessel_action(&cfg, U_D, 0.0, &refs);
        let demand = JetDemand {
            rpm: ActuatorSlot::Throttle.decode(&cfg, U_D, a),
            nozzle: ActuatorSlot::Nozzle.decode(&cfg, U_D, a),
        };
        let j = actuator_action(&cfg, &demand);
        // ±1 course offsets are both ±π, the same course: the inverse gives one of them.
        let course_ok = |x: f64| (x - a).abs() < 1e-12 || (a.abs() == 1.0 && x.abs() == 1.0);
        assert!(
            course_ok(g[0]) && (g[1] - a).abs() < 1e-12,
            "guidance {a}: {g:?}"
        );
        assert!(
            (v[0] - a).abs() < 1e-12 && course_ok(v[1]),
            "vessel {a}: {v:?}"
        );
        assert!(
            j.iter().all(|x| (x - a).abs() < 1e-12),
            "actuator {a}: {j:?}"
        );
    }
}

#[test]
fn action_dim_is_the_tables_size() {
    for level in ActionLevel::ALL {
        for n in [1, 2] {
            assert_eq!(
                action_dim(level, n),
                action_fields(level).len() * action_blocks(level, n)
            );
        }
    }
    assert_eq!(action_dim(ActionLevel::Guidance, 2), 2);
    assert_eq!(action_dim(ActionLevel::Vessel, 2), 4);
    assert_eq!(action_dim(ActionLevel::Actuator, 1), 2);
    for f in VESSEL.iter().chain(&ACTUATOR) {
        assert!(f.name.contains("{i}"), "{}", f.name);
    }
}

#[test]
fn the_reward_table_has_exactly_the_fields_of_reward_weights() {
    let w = RewardWeights::default();
    let toml::Value::Table(t) = toml::Value::try_from(w).unwrap() else {
        panic!("RewardWeights does not serialize to a table");
    };
    let mut fields: Vec<&str> = t.keys().map(String::as_str).collect();
    let mut names: Vec<&str> = REWARD_PARAMS.iter().map(|p| p.name).collect();
    fields.sort_unstable();
    names.sort_unstable();
    assert_eq!(names, fields);
    for p in &REWARD_PARAMS {
        assert_eq!(Some((p.value)(&w)), t[p.name].as_float(), "{}", p.name);
        match p.when {
            RewardWhen::Scale => {
                assert_eq!(p.sign, 0.0, "{}", p.name);
                let term = REWARD_PARAMS.iter().find(|q| q.name == p.formula);
                assert!(
                    term.is_some_and(|q| q.when != RewardWhen::Scale && q.formula.contains(p.name)),
                    "scale {} names no term using it",
                    p.name
                );
            }
            _ => assert!(p.sign == 1.0 || p.sign == -1.0, "{}", p.name),
        }
    }
}
