//! Partial models: one per context, each a predictive Gaussian over the target `y` given the
//! input `x`.

/// A model of one context's dynamics, fitted online.
///
/// Any model that gives a predictive mean and per-dimension variance fits the detector: the
/// crate ships [`crate::LinearGaussian`] (Bayesian linear regression on a feature map) and
/// [`FixedGaussian`] (a known distribution, for calibration and oracles); an ensemble of neural
/// networks implements the same trait by moment matching its members.
///
/// ```
/// use context_detect::{FixedGaussian, PartialModel};
/// let m = FixedGaussian::new(1, vec![3.0], vec![4.0]).unwrap();
/// let (mut mean, mut var) = ([0.0], [0.0]);
/// m.predict(&[0.0], &mut mean, &mut var);
/// assert_eq!((mean, var, m.output_dim()), ([3.0], [4.0], 1));
/// ```
pub trait PartialModel {
    /// Length of `x`.
    fn input_dim(&self) -> usize;
    /// Length of `y`.
    fn output_dim(&self) -> usize;
    /// Add one `(x, y)` pair to the fit.
    fn observe(&mut self, x: &[f64], y: &[f64]);
    /// Remove a pair previously observed (the detector drops the transitions that most likely
    /// came after a change). Models that cannot forget may ignore the call.
    fn forget(&mut self, x: &[f64], y: &[f64]);
    /// Predictive mean and variance of each target dimension at `x`.
    fn predict(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]);
    /// [`PartialModel::predict`] and [`PartialModel::epistemic`] at once (override when the two
    /// share work, as they do for [`crate::LinearGaussian`]).
    fn predict_with_epistemic(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) -> f64 {
        self.predict(x, mean, var);
        self.epistemic(x)
    }
    /// Epistemic uncertainty at `x` (the spread of the model's belief about the mean, in the
    /// units of `y`): small once the model has seen enough data near `x`.
    fn epistemic(&self, x: &[f64]) -> f64;
    /// Number of pairs the fit currently holds.
    fn samples(&self) -> u64;
}

/// A known Gaussian `y ~ N(μ, diag σ²)` independent of `x`: it learns nothing and is always
/// trusted (zero epistemic uncertainty, unlimited samples). With two of them the detector is the
/// classical CUSUM on exact log-likelihood ratios.
///
/// ```
/// use context_detect::{FixedGaussian, PartialModel};
/// let m = FixedGaussian::new(1, vec![0.5], vec![4.0]).unwrap();
/// let (mut mu, mut var) = ([0.0], [0.0]);
/// m.predict(&[3.0], &mut mu, &mut var);
/// assert_eq!((mu[0], var[0]), (0.5, 4.0));
/// assert!(FixedGaussian::new(1, vec![0.0], vec![-1.0]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FixedGaussian {
    input_dim: usize,
    mean: Vec<f64>,
    var: Vec<f64>,
}

impl FixedGaussian {
    /// A fixed model for inputs of length `input_dim`; `mean` and `var` must have the same
    /// length and every variance must be finite and positive.
    pub fn new(input_dim: usize, mean: Vec<f64>, var: Vec<f64>) -> Result<Self, crate::DetectError> {
        if mean.len() != var.len() {
            return Err(crate::DetectError::Dimension { what: "variance", expected: mean.len(), got: var.len() });
        }
        if let Some(v) = var.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(crate::DetectError::InvalidParam {
                field: crate::DetectParam::Var,
                reason: format!("variances must be finite and positive, got {v}"),
            });
        }
        if let Some(m) = mean.iter().find(|m| !m.is_finite()) {
            return Err(crate::DetectError::InvalidParam {
                field: crate::DetectParam::Mean,
                reason: format!("must be finite, got {m}"),
            });
        }
        Ok(Self { input_dim, mean, var })
    }
}

impl PartialModel for FixedGaussian {
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn output_dim(&self) -> usize {
        self.mean.len()
    }
    fn observe(&mut self, _x: &[f64], _y: &[f64]) {}
    fn forget(&mut self, _x: &[f64], _y: &[f64]) {}
    fn predict(&self, _x: &[f64], mean: &mut [f64], var: &mut [f64]) {
        mean.copy_from_slice(&self.mean);
        var.copy_from_slice(&self.var);
    }
    fn epistemic(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn samples(&self) -> u64 {
        u64::MAX
    }
}
