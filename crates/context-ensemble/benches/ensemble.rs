//! Cost of the ensemble partial model: one prediction (what the detector pays per observed
//! transition and context) and one fit on a full memory.

use context_detect::PartialModel;
use context_ensemble::{Ensemble, EnsembleParams};
use criterion::{Criterion, criterion_group, criterion_main};

fn data(k: usize) -> ([f64; 4], [f64; 1]) {
    let f = |a: usize, m: usize| ((k * a) % m) as f64 / m as f64;
    let x = [0.6 + 0.4 * f(37, 101), 0.6 + 0.4 * f(53, 103), 2.0 * f(71, 107) - 1.0, 2.0 * f(89, 109) - 1.0];
    let s = [0.0, x[2], x[2] + x[3]];
    let median =
        s[0] + s[1] + s[2] - s.iter().copied().fold(f64::MIN, f64::max) - s.iter().copied().fold(f64::MAX, f64::min);
    (x, [0.1 * ((s[1] + s[2]) / 3.0 - median)])
}

fn bench(c: &mut Criterion) {
    let params = EnsembleParams { first_fit: u64::MAX, ..EnsembleParams::default() }.check().unwrap();
    let mut model = Ensemble::new(4, 1, &params).unwrap();
    for k in 0..20_000 {
        let (x, y) = data(k);
        model.observe(&x, &y);
    }
    c.bench_function("ensemble fit (20 000 transitions, 5 × 2×32)", |b| {
        b.iter_batched(|| model.clone(), |mut m| m.fit(), criterion::BatchSize::LargeInput)
    });
    model.fit();
    let (mut mean, mut var) = ([0.0], [0.0]);
    let mut k = 0;
    c.bench_function("ensemble predict_with_epistemic (5 × 4→32→32→2)", |b| {
        b.iter(|| {
            k += 1;
            let (x, _) = data(k);
            std::hint::black_box(model.predict_with_epistemic(&x, &mut mean, &mut var))
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
