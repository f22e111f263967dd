//! Per-dimension standardisation of the memory, refitted at every fit (MBPO's scaler): the
//! members learn and predict in `z = (v − mean) / std` units.

use serde::{Deserialize, Serialize};

/// Per-dimension standardisation `z = (v − mean) / std`, fitted on the memory at every fit
/// (MBPO's scaler; a standard deviation below 10⁻¹² counts as 1).
///
/// ```
/// use context_detect::PartialModel;
/// use context_ensemble::{Ensemble, EnsembleParams};
/// let params = EnsembleParams { members: 2, hidden: vec![8], weight_decay: vec![1e-4, 1e-4], max_epochs: 2, ..EnsembleParams::default() };
/// let mut e = Ensemble::new(1, 1, &params.check().unwrap()).unwrap();
/// for t in 0..64 {
///     let x = t as f64 / 32.0 - 1.0;
///     e.observe(&[x], &[3.0 * x + 1.0]);
/// }
/// e.fit();
/// let s = e.scaler().unwrap();
/// assert!((s.y_mean[0] - 1.0).abs() < 0.1 && s.x_std[0] > 0.5);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaler {
    /// Mean of each input.
    pub x_mean: Vec<f64>,
    /// Standard deviation of each input.
    pub x_std: Vec<f64>,
    /// Mean of each target.
    pub y_mean: Vec<f64>,
    /// Standard deviation of each target.
    pub y_std: Vec<f64>,
}

/// Mean and standard deviation of each column of the flat rows `data` (dimension `dim`; a
/// standard deviation below 10⁻¹² counts as 1).
pub(crate) fn moments(data: &[f64], dim: usize) -> (Vec<f64>, Vec<f64>) {
    let n = (data.len() / dim) as f64;
    let mut mean = vec![0.0; dim];
    for (i, v) in data.iter().enumerate() {
        mean[i % dim] += v;
    }
    mean.iter_mut().for_each(|m| *m /= n);
    let mut var = vec![0.0; dim];
    for (i, v) in data.iter().enumerate() {
        var[i % dim] += (v - mean[i % dim]).powi(2);
    }
    let std = var.into_iter().map(|v| (v / n).sqrt()).map(|s| if s < 1e-12 { 1.0 } else { s }).collect();
    (mean, std)
}

/// `(v − mean) / std` of every value of the flat rows `data` (dimension `mean.len()`), in `f32`.
pub(crate) fn standardised(data: &[f64], mean: &[f64], std: &[f64]) -> Vec<f32> {
    let dim = mean.len();
    data.iter().enumerate().map(|(i, v)| ((v - mean[i % dim]) / std[i % dim]) as f32).collect()
}
