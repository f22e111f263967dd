//! Tests of the linear-Gaussian model: the features, the recursion against the batch solution,
//! forgetting, and the predictive distribution.

use super::*;
use approx::assert_abs_diff_eq;

/// Polynomial features of 4 inputs up to degree 3: C(7, 3) = 35 distinct monomials.
#[test]
fn polynomial_feature_count_is_binomial() {
    assert_eq!(super::monomial_count(4, 3), 35);
    assert_eq!(super::monomial_count(10, 2), 66);
    // C(100 008, 8) ≈ 2.5·10³⁵ does not fit a usize: the count saturates instead of overflowing.
    assert_eq!(super::monomial_count(100_000, 8), usize::MAX);
    for (m, deg, count) in [(4, 3, 35), (2, 2, 6), (1, 5, 6), (3, 0, 1)] {
        assert_eq!(Monomials::new(m, deg).parent.len(), count);
    }
    let mono = Monomials::new(2, 2);
    let mut out = [0.0; 6];
    mono.eval(&[2.0, 3.0], &mut out);
    let mut sorted = out.to_vec();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(sorted, vec![1.0, 2.0, 3.0, 4.0, 6.0, 9.0]); // 1, x, y, x², xy, y²
}

/// The recursive update equals the batch ridge solution (refactorised from Λ), and
/// forgetting the last pairs gives back the fit without them.
#[test]
fn recursion_equals_batch_and_forgetting_is_exact() {
    let params = LinearParams { refresh_every: u64::MAX, ..LinearParams::default() };
    let mut m = LinearGaussian::new(2, 2, Features::Polynomial { degree: 2 }, params.check().unwrap()).unwrap();
    let mut reference = m.clone();
    let data: Vec<([f64; 2], [f64; 2])> = (0..300)
        .map(|k| {
            let (a, b) = ((k as f64 * 0.37).sin(), (k as f64 * 0.11).cos());
            ([a, b], [1.0 + a - 2.0 * b * b + 0.01 * (k as f64 * 1.7).sin(), a * b])
        })
        .collect();
    for (x, y) in &data {
        m.observe(x, y);
    }
    for (x, y) in &data[..250] {
        reference.observe(x, y);
    }
    let mut batch = m.clone();
    batch.refresh();
    for i in 0..m.state.w.len() {
        assert_abs_diff_eq!(m.state.w[i], batch.state.w[i], epsilon = 1e-8);
    }
    for j in 0..2 {
        assert_abs_diff_eq!(m.state.sse[j], batch.state.sse[j], epsilon = 1e-8);
    }
    for (x, y) in data[250..].iter().rev() {
        m.forget(x, y);
    }
    assert_eq!(m.samples(), 250);
    for i in 0..m.state.w.len() {
        assert_abs_diff_eq!(m.state.w[i], reference.state.w[i], epsilon = 1e-7);
    }
}

/// The noise variance converges to the true one for a correctly specified model.
#[test]
fn noise_variance_is_estimated_from_residuals() {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let mut m = LinearGaussian::new(1, 1, Features::Raw, LinearValidParams::default()).unwrap();
    for k in 0..20000 {
        let x = (k as f64 * 0.001).sin();
        let eps: f64 = StandardNormal.sample(&mut rng);
        m.observe(&[x], &[0.3 - x + 0.2 * eps]);
    }
    assert_abs_diff_eq!(m.noise_variance(0), 0.04, epsilon = 0.002);
}

/// Without inputs the model is a Gaussian of the targets with the closed-form posterior of
/// `p = 1`: `Λ = λ₀ + n`, mean `Σy / (λ₀ + n)`, residual sum `Σy² − (Σy)² / (λ₀ + n)` (so
/// `σ² = S / n`), predictive variance `σ² (1 + 1/Λ)` — per output, independently. Forgetting a
/// pair gives back the fit without it.
#[test]
fn an_input_free_model_is_the_gaussian_of_its_targets() {
    let params = LinearValidParams::default();
    let lambda0 = params.params().prior_precision;
    let mut m = LinearGaussian::gaussian(2, params).unwrap();
    assert_eq!((m.input_dim(), m.output_dim(), m.feature_dim()), (0, 2, 1));
    let ys: Vec<[f64; 2]> = (0..400).map(|k| [2.0 + (k as f64 * 0.7).sin(), -3.0 * (k as f64 * 0.3).cos()]).collect();
    for y in &ys {
        m.observe(&[], y);
    }
    let (mut mu, mut var) = ([0.0; 2], [0.0; 2]);
    m.predict(&[], &mut mu, &mut var);
    let n = ys.len() as f64;
    let lam = lambda0 + n;
    for j in 0..2 {
        let (s1, s2) = (ys.iter().map(|y| y[j]).sum::<f64>(), ys.iter().map(|y| y[j] * y[j]).sum::<f64>());
        let sigma2 = (s2 - s1 * s1 / lam) / n;
        assert_abs_diff_eq!(mu[j], s1 / lam, epsilon = 1e-9);
        assert_abs_diff_eq!(var[j], sigma2 * (1.0 + 1.0 / lam), epsilon = 1e-9);
    }
    let mut without_last = LinearGaussian::gaussian(2, params).unwrap();
    for y in &ys[..ys.len() - 1] {
        without_last.observe(&[], y);
    }
    m.forget(&[], &ys[ys.len() - 1]);
    let (mut mu2, mut var2) = ([0.0; 2], [0.0; 2]);
    without_last.predict(&[], &mut mu2, &mut var2);
    m.predict(&[], &mut mu, &mut var);
    for j in 0..2 {
        assert_abs_diff_eq!(mu[j], mu2[j], epsilon = 1e-9);
        assert_abs_diff_eq!(var[j], var2[j], epsilon = 1e-9);
    }
    assert!(LinearGaussian::gaussian(0, params).is_err(), "a model needs an output");
}
