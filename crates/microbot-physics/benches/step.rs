//! Steps per second of the physics step, per medium (`cargo bench -p microbot-physics`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium, PlanarSwimmer};
use microbot_physics::{Chain, Contact, Flow, Medium, RobotValidParams, Simulator};
use std::hint::black_box;

/// A fixed pseudo-random action sequence (so each iteration does a representative step).
fn actions(n_arms: usize) -> Vec<Vec<f64>> {
    (0..256).map(|k| (0..n_arms).map(|i| ((k * 7 + i * 13) as f64 * 0.61).sin()).collect()).collect()
}

fn bench_medium(c: &mut Criterion, name: &str, medium: Medium, n: usize) {
    bench_sim(c, name, Simulator::new(RobotValidParams::default(), medium, n).unwrap());
}

fn bench_sim(c: &mut Criterion, name: &str, mut sim: Simulator) {
    let p = *sim.params();
    let n = sim.n_spheres();
    let mut chain = Chain::from_arms(0.0, &vec![0.8; n - 1], &p).unwrap();
    let acts = actions(n - 1);
    let mut group = c.benchmark_group("step");
    group.throughput(Throughput::Elements(1));
    let mut k = 0;
    group.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            if k == 0 {
                chain.translate(-chain.x1()); // keep an extensional flow from carrying it away
            }
            black_box(sim.step(&mut chain, black_box(&acts[k])).unwrap().reward)
        })
    });
    group.finish();
}

/// A planar linkage of `n` spheres: the length and joint rates of the same pseudo-random sequence,
/// the shape brought back to a gentle bend every 256 steps.
fn bench_planar(c: &mut Criterion, name: &str, medium: PlanarMedium, n: usize) {
    let p = RobotValidParams::default();
    let mut sw = PlanarSwimmer::new(p, medium, n, DEFAULT_JOINT_MAX).unwrap();
    let start = Linkage::new([0.0, 0.0], 0.0, &vec![0.8; n - 1], &vec![0.3; n - 2], &p, DEFAULT_JOINT_MAX).unwrap();
    let mut link = start.clone();
    let lengths = actions(n - 1);
    let joints = actions(n - 2);
    let mut group = c.benchmark_group("step");
    group.throughput(Throughput::Elements(1));
    let mut k = 0;
    group.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) & 255;
            if k == 0 {
                link = start.clone();
            }
            black_box(sw.step(&mut link, black_box(&lengths[k]), black_box(&joints[k])).unwrap().turn)
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_planar(c, "planar_oseen_n3", PlanarMedium::Viscous(Pairwise::Oseen), 3);
    bench_planar(c, "planar_oseen_n4", PlanarMedium::Viscous(Pairwise::Oseen), 4);
    bench_planar(c, "planar_rpy_n4", PlanarMedium::Viscous(Pairwise::Rpy), 4);
    bench_planar(c, "planar_friction_n3", PlanarMedium::Friction { coefficients: vec![1.0, 1.2, 0.9] }, 3);
    bench_medium(c, "viscous_n3", Medium::Viscous, 3);
    bench_medium(c, "friction_n3", Medium::uniform_friction(3), 3);
    bench_medium(
        c,
        "mixed_n3",
        Medium::Mixed { contacts: vec![Contact::Fluid, Contact::Both, Contact::Substrate], coefficients: vec![0.2; 3] },
        3,
    );
    bench_medium(c, "viscous_n8", Medium::Viscous, 8);
    bench_medium(c, "viscoelastic_n3", Medium::jeffreys(0.5, 1.0), 3);
    bench_medium(c, "viscoelastic_n8", Medium::jeffreys(0.5, 1.0), 8);
    let flow = |f: Flow| Simulator::new(RobotValidParams::default(), Medium::Viscous, 3).unwrap().with_flow(f).unwrap();
    bench_sim(c, "viscous_telegraph_n3", flow(Flow::Telegraph { speed: 0.1, rate: 0.5, seed: 1 }));
    bench_sim(c, "viscous_extensional_n3", flow(Flow::Extensional { strain_rate: 0.01 }));
}

criterion_group!(name = step; config = Criterion::default().measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1)); targets = benches);
criterion_main!(step);
