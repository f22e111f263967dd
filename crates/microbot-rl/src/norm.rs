//! Running observation normalisation (Welford / parallel-variance update, in f64).

use serde::{Deserialize, Serialize};

/// Running mean and variance per dimension; `normalize(x) = clip((x − μ)/√(σ² + 1e-8), ±10)`.
///
/// ```
/// use microbot_rl::RunningNorm;
/// let mut n = RunningNorm::new(1);
/// n.update(&[1.0, 3.0], 2);
/// let mut x = [3.0f32];
/// n.normalize(&mut x);
/// assert!((x[0] - 1.0).abs() < 1e-3); // mean 2, variance 1 (the prior count of 1e-4 is tiny)
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningNorm {
    mean: Vec<f64>,
    var: Vec<f64>,
    count: f64,
}

impl RunningNorm {
    /// Mean 0, variance 1, count 1e-4 (as Stable-Baselines3's `RunningMeanStd`).
    pub fn new(dim: usize) -> Self {
        Self { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4 }
    }

    /// Dimension of the observations it normalises.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merge a batch of `n` rows (row-major).
    pub fn update(&mut self, batch: &[f32], n: usize) {
        if n == 0 {
            return;
        }
        let d = self.mean.len();
        for j in 0..d {
            let m: f64 = (0..n).map(|r| batch[r * d + j] as f64).sum::<f64>() / n as f64;
            let v: f64 = (0..n).map(|r| (batch[r * d + j] as f64 - m).powi(2)).sum::<f64>() / n as f64;
            let total = self.count + n as f64;
            let delta = m - self.mean[j];
            self.mean[j] += delta * n as f64 / total;
            let m2 = self.var[j] * self.count + v * n as f64 + delta * delta * self.count * n as f64 / total;
            self.var[j] = m2 / total;
        }
        self.count += n as f64;
    }

    /// Normalise `x` (any number of rows) in place.
    pub fn normalize(&self, x: &mut [f32]) {
        let d = self.mean.len();
        for (i, v) in x.iter_mut().enumerate() {
            let j = i % d;
            *v = (((*v as f64 - self.mean[j]) / (self.var[j] + 1e-8).sqrt()).clamp(-10.0, 10.0)) as f32;
        }
    }
}
