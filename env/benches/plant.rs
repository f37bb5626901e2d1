#![allow(missing_docs)]
//! Cost of one physics step of one vessel with its autopilot and water jets (issue target:
//! ≤ 150 ns per vessel-step). Run with `cargo bench -p colav-env`.

use colav_env::model::vessel::VesselState;
use colav_env::plant::{Usv, UsvCommand, UsvParams};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn vessel_step(c: &mut Criterion) {
    let p = UsvParams::default();
    let start = VesselState {
        u: 5.0,
        ..Default::default()
    };
    let mut usv = Usv::trimmed(&p, start);
    let mut k = 0u64;
    c.bench_function("vessel_step_autopilot", |b| {
        b.iter(|| {
            // A slowly alternating heading command keeps the autopilot and nozzle busy.
            k = k.wrapping_add(1);
            let heading = if (k / 600) % 2 == 0 { 0.8 } else { -0.8 };
            let cmd = UsvCommand::Autopilot {
                surge: 5.0,
                heading,
            };
            usv.step(black_box(&p), black_box(&cmd), 0.1);
            black_box(&usv);
        })
    });
}

criterion_group!(benches, vessel_step);
criterion_main!(benches);
