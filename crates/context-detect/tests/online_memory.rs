//! An online detector must not grow with the stream: the heap context-detect holds after T
//! observations of a stationary stream is the same for every T, and a step allocates nothing,
//! while Bayesian online change-point detection (the reference in benches/reference/bocpd.rs)
//! holds the whole run-length distribution, O(T). Heap counted by `dhat` in testing mode (one
//! profiler per process, hence one test, alone in its binary).

use context_detect::{Detector, DetectorParams, Event, GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

#[path = "../benches/reference/bocpd.rs"]
mod bocpd;
use bocpd::Bocpd;

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

fn detector() -> Detector<LinearGaussian> {
    let prior = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
    let model = LinearGaussian::gaussian(1, prior.check().unwrap()).unwrap();
    Detector::new(DetectorParams::default().check().unwrap(), model).unwrap()
}

/// Heap bytes held by what `make` builds, and blocks allocated by 1000 more `step`s of it.
fn footprint<S>(make: impl FnOnce() -> S, mut step: impl FnMut(&mut S, f64)) -> (usize, u64) {
    let mut rng = Pcg64::seed_from_u64(99);
    let before = dhat::HeapStats::get().curr_bytes;
    let mut state = make();
    let held = dhat::HeapStats::get().curr_bytes - before;
    let blocks = dhat::HeapStats::get().total_blocks;
    for _ in 0..1000 {
        step(&mut state, StandardNormal.sample(&mut rng));
    }
    let blocks = dhat::HeapStats::get().total_blocks - blocks;
    (held, blocks)
}

fn stream(seed: u64, n: usize) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

#[test]
fn context_detect_holds_a_constant_heap_and_bocpd_a_growing_one() {
    let _profiler = dhat::Profiler::builder().testing().build();

    // The reference is a working BOCPD: after 200 points of N(0, 1) and 40 of N(4, 1) its most
    // probable run is the 40 since the change, give or take a few.
    let mut b = Bocpd::new(100.0);
    let mut map = 0;
    for (t, &y) in stream(3, 240).iter().enumerate() {
        map = b.observe(y + if t >= 200 { 4.0 } else { 0.0 });
    }
    assert!((35..=41).contains(&map), "MAP run length {map}");

    // context-detect: the same bytes after 1000, 4000 and 16 000 points, no allocation per step
    let mut held = vec![];
    for t in [1_000, 4_000, 16_000] {
        let ys = stream(7, t);
        let (bytes, blocks) = footprint(
            || {
                let mut det = detector();
                for &y in &ys {
                    assert_eq!(det.observe(&[], &[y]).unwrap(), Event::Stay, "a stationary stream opens no context");
                }
                det
            },
            |det, y| {
                det.observe(&[], &[y]).unwrap();
            },
        );
        eprintln!("context-detect after {t}: {bytes} bytes held, {blocks} blocks allocated in 1000 steps");
        assert_eq!(blocks, 0, "a step of context-detect allocates nothing");
        held.push(bytes);
    }
    assert!(held.windows(2).all(|w| w[0] == w[1]), "context-detect's heap is the same at every length: {held:?}");

    // BOCPD: at least 5 numbers per run length (its distribution and the runs' statistics)
    for t in [1_000, 4_000] {
        let ys = stream(7, t);
        let (bytes, _) = footprint(
            || {
                let mut b = Bocpd::new(100.0);
                for &y in &ys {
                    b.observe(y);
                }
                b
            },
            |b, y| {
                b.observe(y);
            },
        );
        eprintln!("BOCPD after {t}: {bytes} bytes held");
        assert!(bytes >= 5 * 8 * t, "BOCPD holds O(t): {bytes} bytes after {t}");
    }
}
