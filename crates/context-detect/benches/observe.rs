//! Cost of one detector observation (`cargo bench -p context-detect`): K = 4 contexts, 4 inputs,
//! 1 target, degree-3 polynomial features (35 per model), gate open.

use context_detect::{Detector, DetectorParams, Features, LinearGaussian, LinearParams, PartialModel};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let proto = LinearGaussian::new(4, 1, Features::Polynomial { degree: 3 }, LinearParams::default().check().unwrap())
        .unwrap();
    let xs: Vec<[f64; 4]> = (0..1024)
        .map(|k| {
            let k = k as f64;
            [(k * 0.37).sin(), (k * 0.91).cos(), (k * 0.13).sin(), (k * 0.07).cos()]
        })
        .collect();
    let target = |ctx: usize, x: &[f64; 4]| ctx as f64 * 0.1 + x[0] * x[1] - 0.5 * x[2] + 0.01 * (x[3] * 97.0).sin();
    let mut models = vec![];
    for ctx in 0..4 {
        let mut m = proto.clone();
        for x in &xs {
            m.observe(x, &[target(ctx, x)]);
        }
        models.push(m);
    }
    let params =
        DetectorParams { min_samples: 100, threshold: 1e12, sigma_max: f64::INFINITY, ..DetectorParams::mbcd() };
    let mut det = Detector::with_models(params.check().unwrap(), proto, models).unwrap();
    let mut k = 0;
    c.bench_function("observe_k4_in4_out1_deg3", |b| {
        b.iter(|| {
            k = (k + 1) & 1023;
            let x = &xs[k];
            black_box(det.observe(black_box(x), &[target(0, x)]).unwrap())
        })
    });
    assert!(det.statistics().gate_open);
}

criterion_group!(name = benches; config = Criterion::default().measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1)); targets = bench);
criterion_main!(benches);
