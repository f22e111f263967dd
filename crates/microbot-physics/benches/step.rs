//! Steps per second of the physics step, per medium (`cargo bench -p microbot-physics`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use microbot_physics::{Chain, Contact, Medium, RobotValidParams, Simulator};
use std::hint::black_box;

/// A fixed pseudo-random action sequence (so each iteration does a representative step).
fn actions(n_arms: usize) -> Vec<Vec<f64>> {
    (0..256).map(|k| (0..n_arms).map(|i| ((k * 7 + i * 13) as f64 * 0.61).sin()).collect()).collect()
}

fn bench_medium(c: &mut Criterion, name: &str, medium: Medium, n: usize) {
    let p = RobotValidParams::default();
    let mut sim = Simulator::new(p, medium, n).unwrap();
    let mut chain = Chain::from_arms(0.0, &vec![0.8; n - 1], &p).unwrap();
    let acts = actions(n - 1);
    let mut group = c.benchmark_group("step");
    group.throughput(Throughput::Elements(1));
    let mut k = 0;
    group.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            black_box(sim.step(&mut chain, black_box(&acts[k])).unwrap().reward)
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_medium(c, "viscous_n3", Medium::Viscous, 3);
    bench_medium(c, "friction_n3", Medium::uniform_friction(3), 3);
    bench_medium(
        c,
        "mixed_n3",
        Medium::Mixed { contacts: vec![Contact::Fluid, Contact::Both, Contact::Substrate], coefficients: vec![0.2; 3] },
        3,
    );
    bench_medium(c, "viscous_n8", Medium::Viscous, 8);
}

criterion_group!(name = step; config = Criterion::default().measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1)); targets = benches);
criterion_main!(step);
