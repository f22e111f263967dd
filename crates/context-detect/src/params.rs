//! Detector parameters, validated once: [`DetectorParams::check`] → [`DetectorValidParams`].

use serde::{Deserialize, Serialize};

use crate::DetectError;

/// User-facing detector parameters (serde); defaults are those of Alegre et al.'s experiments.
///
/// ```
/// use context_detect::DetectorParams;
/// let p: DetectorParams = toml::from_str("threshold = 20.0\nlikelihood_on = [0]").unwrap();
/// let checked = p.check().unwrap();
/// assert_eq!(checked.threshold(), 20.0);
/// assert!(DetectorParams { kappa: -1.0, ..DetectorParams::default() }.check().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorParams {
    /// Threshold `h` on the CUSUM statistics (default 100).
    pub threshold: f64,
    /// Sensitivity `κ` of the new-context hypothesis, in standard deviations (default 2).
    pub kappa: f64,
    /// The gate opens only when the current model's epistemic uncertainty is below this
    /// (default 0.5).
    pub sigma_max: f64,
    /// … and it has seen more than this many samples of its context (default 5000).
    pub min_samples: u64,
    /// Density floor added inside the logarithm, `log(p + floor)`; `None` switches it off
    /// (default `Some(1e-8)`: one step can then count for at most ≈ 18.4 nats).
    pub density_floor: Option<f64>,
    /// Added to every predictive variance (default 1e-6, as the original code).
    pub variance_epsilon: f64,
    /// Transitions dropped from the old context's model on a switch (default 100).
    pub forget_on_switch: usize,
    /// Target dimensions that enter the likelihood (default: all).
    pub likelihood_on: Option<Vec<usize>>,
    /// Largest number of contexts (default: unlimited); at the limit no new one is created.
    pub max_contexts: Option<usize>,
}

impl Default for DetectorParams {
    fn default() -> Self {
        Self {
            threshold: 100.0,
            kappa: 2.0,
            sigma_max: 0.5,
            min_samples: 5000,
            density_floor: Some(1e-8),
            variance_epsilon: 1e-6,
            forget_on_switch: 100,
            likelihood_on: None,
            max_contexts: None,
        }
    }
}

impl DetectorParams {
    /// Validate every field (the target dimension count is checked when the detector is built).
    pub fn check(&self) -> Result<DetectorValidParams, DetectError> {
        let bad = |field, reason: String| Err(DetectError::InvalidParam { field, reason });
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.threshold) {
            return bad("threshold", format!("must be finite and > 0, got {}", self.threshold));
        }
        if !pos(self.kappa) {
            return bad("kappa", format!("must be finite and > 0, got {}", self.kappa));
        }
        if !pos(self.sigma_max) && self.sigma_max != f64::INFINITY {
            return bad("sigma_max", format!("must be > 0, got {}", self.sigma_max));
        }
        if let Some(f) = self.density_floor
            && !pos(f)
        {
            return bad("density_floor", format!("must be finite and > 0 when set, got {f}"));
        }
        if !(self.variance_epsilon.is_finite() && self.variance_epsilon >= 0.0) {
            return bad("variance_epsilon", format!("must be finite and ≥ 0, got {}", self.variance_epsilon));
        }
        if let Some(dims) = &self.likelihood_on {
            if dims.is_empty() {
                return bad("likelihood_on", "must name at least one target dimension".into());
            }
            let mut sorted = dims.clone();
            sorted.sort_unstable();
            sorted.dedup();
            if sorted.len() != dims.len() {
                return bad("likelihood_on", "dimensions must be distinct".into());
            }
        }
        if self.max_contexts == Some(0) {
            return bad("max_contexts", "must be ≥ 1".into());
        }
        Ok(DetectorValidParams { raw: self.clone() })
    }
}

/// Validated detector parameters (from [`DetectorParams::check`]; what
/// [`Detector::new`](crate::Detector::new) takes).
#[derive(Debug, Clone, PartialEq)]
pub struct DetectorValidParams {
    raw: DetectorParams,
}

impl DetectorValidParams {
    /// `h`.
    pub fn threshold(&self) -> f64 {
        self.raw.threshold
    }
    /// The parameters as written (every field checked).
    pub fn params(&self) -> &DetectorParams {
        &self.raw
    }
}
