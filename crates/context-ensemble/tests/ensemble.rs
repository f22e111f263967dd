//! Statistical facts about the learned ensemble: it fits a non-smooth function, its epistemic
//! uncertainty shrinks with data, its predictive intervals are calibrated, it is deterministic
//! and it saves exactly; inside the detector it tells two regimes apart without being told their
//! form.

use context_detect::{Detector, DetectorParams, Event, PartialModel};
use context_ensemble::{Ensemble, EnsembleParams};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

fn params() -> EnsembleParams {
    EnsembleParams { members: 5, hidden: vec![32, 32], max_epochs: 40, seed: 11, ..EnsembleParams::default() }
}

/// `median(x₁, x₂, x₃)`: piecewise linear with kinks on the planes `xᵢ = xⱼ`.
fn median3(x: &[f64]) -> f64 {
    let (a, b, c) = (x[0], x[1], x[2]);
    a + b + c - a.max(b).max(c) - a.min(b).min(c)
}

fn sample(rng: &mut Pcg64) -> [f64; 3] {
    [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]
}

/// A ReLU ensemble learns the median of its inputs (a function no polynomial represents): the
/// held-out NLL falls from fit to fit and the final error is a small fraction of the target's
/// spread.
#[test]
fn fits_a_median_with_falling_holdout_nll() {
    let p = EnsembleParams { first_fit: 200, max_fit_interval: 100_000, ..params() };
    let mut model = Ensemble::new(3, 1, &p.check().unwrap()).unwrap();
    let mut rng = Pcg64::seed_from_u64(1);
    let mut nll = vec![];
    for _ in 0..3200 {
        let x = sample(&mut rng);
        let fits = model.fits();
        model.observe(&x, &[median3(&x)]);
        if model.fits() > fits {
            nll.push(model.last_fit().unwrap().holdout_nll);
        }
    }
    assert_eq!(nll.len(), 5, "fits at 200, 400, 800, 1600, 3200: {nll:?}");
    assert!(nll.windows(2).all(|w| w[1] < w[0]), "held-out NLL falls: {nll:?}");
    let (mut mean, mut var) = ([0.0], [0.0]);
    let mut sq = 0.0;
    for _ in 0..500 {
        let x = sample(&mut rng);
        model.predict(&x, &mut mean, &mut var);
        sq += (mean[0] - median3(&x)).powi(2);
    }
    let rmse = (sq / 500.0).sqrt();
    // The median of three U(−1, 1) has standard deviation ≈ 0.45.
    assert!(rmse < 0.05, "rmse {rmse}");
}

/// The members disagree less where they have seen more data: the mean epistemic spread on fresh
/// inputs after 3200 transitions is well below that after 200.
#[test]
fn epistemic_uncertainty_shrinks_with_data() {
    let spread = |n: usize| {
        let p = EnsembleParams { first_fit: n as u64, ..params() };
        let mut model = Ensemble::new(3, 1, &p.check().unwrap()).unwrap();
        let mut rng = Pcg64::seed_from_u64(2);
        for _ in 0..n {
            let x = sample(&mut rng);
            model.observe(&x, &[median3(&x)]);
        }
        assert_eq!(model.fits(), 1);
        (0..300).map(|_| model.epistemic(&sample(&mut rng))).sum::<f64>() / 300.0
    };
    let (small, large) = (spread(200), spread(3200));
    assert!(large < 0.5 * small, "spread {small} with 200 samples, {large} with 3200");
}

/// With Gaussian noise of known σ on the target, about 95 % of fresh targets fall within two
/// predictive standard deviations (a calibrated model: neither over- nor under-confident).
#[test]
fn predictive_intervals_are_calibrated() {
    let sigma = 0.1;
    let p = EnsembleParams { first_fit: 4000, ..params() };
    let mut model = Ensemble::new(3, 1, &p.check().unwrap()).unwrap();
    let mut rng = Pcg64::seed_from_u64(3);
    let noisy = |rng: &mut Pcg64| {
        let x = sample(rng);
        let z: f64 = rng.sample(StandardNormal);
        (x, median3(&x) + sigma * z)
    };
    for _ in 0..4000 {
        let (x, y) = noisy(&mut rng);
        model.observe(&x, &[y]);
    }
    let (mut mean, mut var) = ([0.0], [0.0]);
    let n = 2000;
    let inside = (0..n)
        .filter(|_| {
            let (x, y) = noisy(&mut rng);
            model.predict(&x, &mut mean, &mut var);
            (y - mean[0]).abs() <= 2.0 * var[0].sqrt()
        })
        .count() as f64
        / n as f64;
    assert!((0.90..=0.99).contains(&inside), "coverage of ±2σ: {inside}");
}

fn trained(seed: u64) -> Ensemble {
    let p = EnsembleParams { seed, first_fit: 300, max_epochs: 10, ..params() };
    let mut model = Ensemble::new(3, 1, &p.check().unwrap()).unwrap();
    let mut rng = Pcg64::seed_from_u64(4);
    for _ in 0..700 {
        let x = sample(&mut rng);
        model.observe(&x, &[median3(&x)]);
    }
    model
}

/// The same seed and data give bit-identical parameters; another seed does not.
#[test]
fn same_seed_gives_identical_models() {
    let (a, b, c) = (trained(5), trained(5), trained(6));
    assert_eq!(a.fits(), 2);
    assert_eq!(a.parameters(), b.parameters());
    assert_ne!(a.parameters(), c.parameters());
}

/// A saved model restores exactly: predictions, later fits and the saved form itself agree.
#[test]
fn save_and_restore_is_exact() {
    let mut a = trained(7);
    let json = serde_json::to_string(&a.state()).unwrap();
    let mut b = Ensemble::from_state(serde_json::from_str(&json).unwrap()).unwrap();
    assert_eq!(serde_json::to_string(&b.state()).unwrap(), json);
    let mut rng = Pcg64::seed_from_u64(8);
    for _ in 0..700 {
        let x = sample(&mut rng);
        a.observe(&x, &[median3(&x)]);
        b.observe(&x, &[median3(&x)]);
    }
    assert_eq!(a.fits(), 3);
    assert_eq!(a.parameters(), b.parameters());
    let (mut m1, mut v1, mut m2, mut v2) = ([0.0], [0.0], [0.0], [0.0]);
    let x = sample(&mut rng);
    a.predict(&x, &mut m1, &mut v1);
    b.predict(&x, &mut m2, &mut v2);
    assert_eq!((m1, v1), (m2, v2));
    // A state whose parameters do not fit its configuration is refused.
    assert!(json.contains(r#""hidden":[32,32]"#));
    let broken = json.replace(r#""hidden":[32,32]"#, r#""hidden":[32,31]"#);
    let err = Ensemble::from_state(serde_json::from_str(&broken).unwrap()).unwrap_err();
    assert!(err.to_string().contains("theta"), "{err}");
}

/// Forgetting removes the newest stored copy of a pair and the sample count follows.
#[test]
fn forget_removes_the_pair() {
    let mut model = Ensemble::new(1, 1, &params().check().unwrap()).unwrap();
    for k in 0..10 {
        model.observe(&[k as f64], &[1.0]);
    }
    model.forget(&[9.0], &[1.0]);
    model.forget(&[3.0], &[1.0]);
    assert_eq!((model.samples(), model.memory_len()), (8, 8));
}

/// Before its first fit the model knows nothing: infinite epistemic uncertainty (the detector's
/// gate stays closed on it).
#[test]
fn an_unfitted_model_is_untrusted() {
    let model = Ensemble::new(2, 1, &params().check().unwrap()).unwrap();
    assert_eq!(model.epistemic(&[0.0, 1.0]), f64::INFINITY);
}

/// Two piecewise-linear regimes, A: y = |x₁| − x₂/2 and B: y = max(0, x₁) + x₂/2, visited A, B, A, B:
/// with learned models and no hint of their form the detector creates exactly two contexts and
/// re-identifies each regime when it recurs, within a few steps of each change.
#[test]
fn detector_with_learned_models_separates_and_reidentifies_two_regimes() {
    let p = EnsembleParams { members: 3, hidden: vec![32, 32], max_epochs: 30, ..EnsembleParams::default() };
    let proto = Ensemble::new(2, 1, &p.check().unwrap()).unwrap();
    let dp = DetectorParams { min_samples: 1000, threshold: 50.0, ..DetectorParams::mbcd() };
    let mut det = Detector::new(dp.check().unwrap(), proto).unwrap();
    let mut rng = Pcg64::seed_from_u64(9);
    let segment = 3000;
    let mut events = vec![];
    for t in 0..4 * segment {
        let x = [rng.random_range(-1.0..1.0f64), rng.random_range(-1.0..1.0f64)];
        let z: f64 = rng.sample(StandardNormal);
        let y = if (t / segment) % 2 == 0 { x[0].abs() - 0.5 * x[1] } else { x[0].max(0.0) + 0.5 * x[1] };
        let e = det.observe(&x, &[y + 0.01 * z]).unwrap();
        if e != Event::Stay {
            events.push((t, e));
        }
    }
    assert_eq!(det.n_contexts(), 2, "{events:?}");
    assert_eq!(events.len(), 3, "{events:?}");
    for (k, &(t, e)) in events.iter().enumerate() {
        let change = (k + 1) * segment;
        assert!((change..change + 10).contains(&t), "change {k} at {change} detected at {t}: {events:?}");
        let (from, to) = match e {
            Event::Created { from, id, .. } => (from, id),
            Event::Switched { from, to, .. } => (from, to),
            Event::Stay => unreachable!(),
        };
        assert_eq!((from, to), if k % 2 == 0 { (0, 1) } else { (1, 0) });
    }
}
