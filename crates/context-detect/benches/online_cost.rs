//! What one more observation costs as the stream grows: context-detect against Bayesian online
//! change-point detection (`cargo bench -p context-detect --bench online_cost`).
//!
//! Both see the same stationary stream, N(0, 1) from a seeded `Pcg64`, one value per step, and
//! are timed on one observation after `T` of them, for T = 10³ … 2.56·10⁵ (BOCPD to 1.6·10⁴; criterion, the state
//! cloned outside the timing so that every timed step is step T + 1).
//!
//! * **context-detect**: `Detector` with its defaults and a Gaussian per context
//!   (`LinearGaussian::gaussian`, what `microbot detect --y` runs). Its state is the contexts'
//!   sufficient statistics and a window of fixed length, so a step should cost the same at any T.
//! * **BOCPD** (Adams & MacKay 2007), λ = 100, with the full run-length distribution
//!   (benches/reference/bocpd.rs states its equations): a step costs O(t).
//!
//! The memory of the two is a test, tests/online_memory.rs (heap counted by `dhat`).

use context_detect::{Detector, DetectorParams, GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams};
use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use std::hint::black_box;

#[path = "reference/bocpd.rs"]
mod bocpd;
use bocpd::Bocpd;

/// Lengths for context-detect; BOCPD's state takes O(T²) to build, so it stops at 16 000.
const LENGTHS: [usize; 5] = [1_000, 4_000, 16_000, 64_000, 256_000];
const BOCPD_LENGTHS: usize = 3;

fn detector() -> Detector<LinearGaussian> {
    let prior = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
    let model = LinearGaussian::gaussian(1, prior.check().unwrap()).unwrap();
    Detector::new(DetectorParams::default().check().unwrap(), model).unwrap()
}

/// The stream: N(0, 1), seed 7.
fn stream() -> impl FnMut() -> f64 {
    let mut rng = Pcg64::seed_from_u64(7);
    move || StandardNormal.sample(&mut rng)
}

fn warmed_detector(t: usize) -> Detector<LinearGaussian> {
    let mut det = detector();
    let mut next = stream();
    for _ in 0..t {
        det.observe(&[], &[next()]).unwrap();
    }
    det
}

fn warmed_bocpd(t: usize) -> Bocpd {
    let mut b = Bocpd::new(100.0);
    let mut next = stream();
    for _ in 0..t {
        b.observe(next());
    }
    b
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("one_step_after_t");
    for &t in &LENGTHS {
        let det = warmed_detector(t);
        group.bench_with_input(BenchmarkId::new("context-detect", t), &t, |b, _| {
            b.iter_batched_ref(|| det.clone(), |d| black_box(d.observe(&[], &[0.3]).unwrap()), BatchSize::SmallInput)
        });
        if !LENGTHS[..BOCPD_LENGTHS].contains(&t) {
            continue;
        }
        let bocpd = warmed_bocpd(t);
        group.bench_with_input(BenchmarkId::new("bocpd", t), &t, |b, _| {
            b.iter_batched_ref(|| bocpd.clone(), |s| black_box(s.observe(0.3)), BatchSize::LargeInput)
        });
    }
    group.finish();
}

criterion_group!(name = benches; config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3)).warm_up_time(std::time::Duration::from_secs(1)); targets = bench);
criterion_main!(benches);
