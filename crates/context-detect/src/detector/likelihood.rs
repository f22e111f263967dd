//! The likelihoods the statistics add up (the module documentation of [`super`] states them):
//! each model's floored Gaussian log-density, in the stream's units or standardised, with the
//! floors of `standardise` and `context_scale`, and the running moments ([`Scale`]) they are
//! measured against.

use super::Detector;
use crate::PartialModel;

/// Welford's running mean and sum of squared deviations of each target.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct Scale {
    pub(super) n: u64,
    pub(super) mean: Vec<f64>,
    pub(super) m2: Vec<f64>,
}

impl Scale {
    pub(super) fn new(dims: usize) -> Self {
        Self { n: 0, mean: vec![0.0; dims], m2: vec![0.0; dims] }
    }

    pub(super) fn push(&mut self, y: &[f64]) {
        self.n += 1;
        let n = self.n as f64;
        for ((m, m2), &v) in self.mean.iter_mut().zip(&mut self.m2).zip(y) {
            let d = v - *m;
            *m += d / n;
            *m2 += d * (v - *m);
        }
    }

    /// The sample variance of target `j`, or 1 while it is not yet positive (fewer than two
    /// observations, or a constant so far).
    pub(super) fn variance(&self, j: usize) -> f64 {
        self.variance_or(j, 1.0)
    }

    /// The mean square of target `j` (about 0, not about its mean), or `fallback` while it is
    /// not yet positive or fewer than two have been seen.
    fn mean_square_or(&self, j: usize, fallback: f64) -> f64 {
        let v = if self.n >= 2 { self.m2[j] / self.n as f64 + self.mean[j] * self.mean[j] } else { 0.0 };
        if v > 0.0 && v.is_finite() { v } else { fallback }
    }

    /// The sample variance of target `j`, or `fallback` while it is not yet positive.
    fn variance_or(&self, j: usize, fallback: f64) -> f64 {
        let v = if self.n >= 2 { self.m2[j] / (self.n - 1) as f64 } else { 0.0 };
        if v > 0.0 && v.is_finite() { v } else { fallback }
    }
}

/// `log(e^a + e^b)` without overflow or underflow.
fn log_add_exp(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    let gap = lo - hi;
    // Both −∞, or e^{gap} < e^{-40} ≈ 4e-18: below half an ulp of the sum.
    if hi == f64::NEG_INFINITY || gap < -40.0 { hi } else { hi + gap.exp().ln_1p() }
}

impl<M: PartialModel + Clone> Detector<M> {
    /// `log N(y_D; μ, σ²)` of model `k` at `x`, floored as configured, and the normalising
    /// part `d log 2π + Σ log σ²`.
    pub(super) fn log_lik(&mut self, k: usize, x: &[f64], y: &[f64]) -> (f64, f64) {
        self.models[k].predict(x, &mut self.mean, &mut self.var);
        self.log_lik_of_prediction(k, y)
    }

    /// As [`Self::log_lik`], for model `k`'s prediction already in `self.mean`, `self.var`.
    pub(super) fn log_lik_of_prediction(&self, k: usize, y: &[f64]) -> (f64, f64) {
        let raw = self.params.params();
        let eps = raw.variance_epsilon;
        let (mut quad, mut logdet) = (0.0, 0.0);
        for &j in &self.dims {
            let r = y[j] - self.mean[j];
            let (r2, v) = if raw.context_scale {
                // In the stream's units, the floor a fraction of context k's own spread.
                (r * r, self.var[j] + eps * self.context_variance(k, j))
            } else {
                // In units of s_j when standardising: r²/s² over σ²/s² + ε.
                let s2 = if raw.standardise { self.cusum.scale.variance(j) } else { 1.0 };
                (r * r / s2, self.var[j] / s2 + eps)
            };
            quad += r2 / v;
            logdet += v.ln();
        }
        let d = self.dims.len() as f64;
        let base = d * (2.0 * std::f64::consts::PI).ln() + logdet;
        let ld = -0.5 * (base + quad);
        (self.floor(k, ld), base)
    }

    /// The variance of target `j` among the observations of context `k` (the stream's while
    /// `k` has too few; 1 while the stream has too few too).
    fn context_variance(&self, k: usize, j: usize) -> f64 {
        let stream = self.cusum.scale.variance(j);
        let by_residuals = self.params.params().scale_by_residuals;
        self.cusum
            .context_scales
            .get(k)
            .map_or(stream, |s| if by_residuals { s.mean_square_or(j, stream) } else { s.variance_or(j, stream) })
    }

    /// `log_density` of context `k`'s model with the density floor: `φ`, or with
    /// `context_scale` `φ / Π_j s_kj` (a density in the stream's units).
    pub(super) fn floor(&self, k: usize, log_density: f64) -> f64 {
        let raw = self.params.params();
        match raw.density_floor {
            Some(f) if raw.context_scale => {
                let log_spread: f64 = self.dims.iter().map(|&j| 0.5 * self.context_variance(k, j).ln()).sum();
                log_add_exp(log_density, f.ln() - log_spread)
            }
            Some(f) => log_add_exp(log_density, f.ln()),
            None => log_density,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::log_add_exp;

    /// log-add-exp agrees with the naive formula where that is representable, and stays finite
    /// where it is not.
    #[test]
    fn log_add_exp_is_stable() {
        for (a, b) in [(0.0f64, 0.0f64), (-3.0, 2.0), (10.0, -30.0), (-700.0, -701.0)] {
            approx::assert_abs_diff_eq!(log_add_exp(a, b), (a.exp() + b.exp()).ln(), epsilon = 1e-12);
        }
        approx::assert_abs_diff_eq!(log_add_exp(-2000.0, 1e-8f64.ln()), 1e-8f64.ln(), epsilon = 0.0);
        assert_eq!(log_add_exp(f64::NEG_INFINITY, -1.0), -1.0);
    }
}
