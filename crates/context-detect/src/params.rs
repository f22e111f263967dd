//! Detector parameters, validated once: [`DetectorParams::check`] → [`DetectorValidParams`].

use serde::{Deserialize, Serialize};

use crate::DetectError;

/// User-facing detector parameters (serde).
///
/// Two sets of values are built in:
///
/// * [`DetectorParams::default`] — for a stream one knows nothing about (docs/context-detection.md,
///   *Defaults for any stream*): scale-free (`standardise`), a gate of 10 samples that suits
///   segments of a few tens of points, the threshold `h ≈ 18.8` that the CUSUM theory of
///   [`crate::tradeoff`] gives for at most one false alarm per 10⁸ steps of a stream the current
///   model explains (the budget chosen on development series, docs/context-detection.md), and forgetting only what came after the estimated change;
/// * [`DetectorParams::mbcd`] — Alegre et al.'s, in the units of their (and the micro-robot's)
///   rewards: `h = 100`, a gate of 5000 samples, absolute ε and floor, the last 100 transitions
///   forgotten on a switch. The robot's configurations spell these out.
///
/// A configuration file names only what it changes; the rest comes from the default:
///
/// ```
/// use context_detect::DetectorParams;
/// let p: DetectorParams = toml::from_str("threshold = 20.0\nlikelihood_on = [0]").unwrap();
/// let checked = p.check().unwrap();
/// assert_eq!(checked.threshold(), 20.0);
/// assert!(p.standardise && p.min_samples == 10);
/// assert!(DetectorParams { kappa: -1.0, ..DetectorParams::mbcd() }.check().is_err());
/// assert_eq!(DetectorParams::mbcd().threshold, 100.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorParams {
    /// Threshold `h` on the CUSUM statistics (default ≈ 18.8: one false alarm per 10⁸ steps,
    /// [`crate::tradeoff::Tradeoff::threshold_for_arl`]; MBCD 100).
    pub threshold: f64,
    /// Sensitivity `κ` of the new-context hypothesis, in standard deviations (default 2).
    pub kappa: f64,
    /// The gate opens only when the current model's epistemic uncertainty is below this, in the
    /// units of the targets (default ∞: the sample count alone; MBCD 0.5). JSON has no
    /// infinity: ∞ is written `null` there and `null` reads back as ∞.
    #[serde(deserialize_with = "null_is_infinite")]
    pub sigma_max: f64,
    /// … and it has seen more than this many samples of its context (default 10; MBCD 5000).
    pub min_samples: u64,
    /// Density floor added inside the logarithm, `log(p + floor)`; `None` switches it off
    /// (default `Some(1e-8)`: one step can then count for at most ≈ 18.4 nats beyond `ℓ_new`).
    pub density_floor: Option<f64>,
    /// Added to every predictive variance (default 1e-6, as the original code).
    pub variance_epsilon: f64,
    /// Measure the likelihoods in units of each target's running standard deviation (over
    /// every observation so far), which makes `variance_epsilon` and `density_floor` relative to
    /// the stream's scale and the detector scale-free; the ratios between models do not change
    /// (default true; MBCD false: absolute units).
    pub standardise: bool,
    /// Transitions dropped from the old context's model on a switch: the most that are
    /// dropped (default 1000; MBCD 100).
    pub forget_on_switch: usize,
    /// On a switch, drop only the transitions from the estimated change point on (at most
    /// `forget_on_switch`); false drops the last `forget_on_switch` whatever the estimate, which
    /// on a segment shorter than that empties the old context's model (default true; MBCD
    /// false).
    pub forget_after_change: bool,
    /// While any statistic is above zero, hold the transitions back from the current model
    /// (committed when the evidence returns to zero; on a switch, split at the estimated change
    /// between the old context and the new), so that a young model does not absorb the change it
    /// should detect (default true; MBCD false: every transition is learned at once).
    pub hold_while_suspect: bool,
    /// Target dimensions that enter the likelihood (default: all).
    pub likelihood_on: Option<Vec<usize>>,
    /// Largest number of contexts (default: unlimited); at the limit no new one is created.
    pub max_contexts: Option<usize>,
    /// Recognise a known context while the current one is untrusted (default false, as MBCD: a
    /// closed gate freezes every statistic). With it, while the gate is closed, each other
    /// context `k` whose own model is trusted (more than `min_samples` samples) accumulates
    /// `W_k ← max(0, W_k + ℓ_k − ℓ_new^(k))`, where `ℓ_new^(k)` is the density of `k`'s own
    /// prediction `κ` standard deviations off in every dimension — the `ℓ_new` of the crate
    /// docs with `k` in the place of the current model — and the detector switches to `k` when
    /// `W_k > h`. A context opened by a false alarm, or at a passing disturbance, then hands
    /// back to a known one as soon as the stream is that one's again, instead of after its own
    /// `min_samples`. Under `k`'s own law the increment's mean is `½ d (κ² − 1)` nats (positive
    /// for `κ > 1`), so recognition takes about `2h / (d (κ² − 1))` steps.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub recognise_while_untrusted: bool,
    /// One unknown world at a time (default false, as MBCD: every alarm of `W_new` creates a
    /// context). With it, while a context with at most `min_samples` samples exists, an alarm
    /// of `W_new` re-selects the youngest such context instead of creating another: what no
    /// trusted model explains goes to the one context still learning what it is, until it is
    /// trusted. Without it, a stream that alternates between a known context and something new
    /// (a robot astride a shoreline, recognised as the substrate and then not) opens a context
    /// at every alternation.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub reuse_untrusted: bool,
    /// Measure `variance_epsilon` and `density_floor` in units of each context's own scale
    /// (default false: the stream's with `standardise`, absolute without). Context `k`'s scale
    /// `s_k` is the running standard deviation of the targets observed while `k` was current
    /// (the stream's while `k` has seen fewer than two): its predictive variance is
    /// `σ_k² + ε s_k²` and its density floor `φ / Π_j s_kj`, in the stream's units, so that every
    /// context's likelihoods stay comparable and `ε`, `φ` and `κ` are the same fraction of each
    /// context's spread — a change much smaller than another context's spread is seen in a
    /// context whose own spread is as small. Multiplying the stream by a constant changes no
    /// event. Replaces `standardise`'s units when set.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub context_scale: bool,
    /// With `context_scale`, measure each context's spread by its own model's error instead of
    /// its targets' spread (default false): `s_k²` is the mean square of the model's prequential
    /// residuals `y − μ_k(x)` (each transition predicted before the model learns it), counted
    /// where the detector has no doubt the transition is `k`'s (no statistic above zero, no
    /// switch). The floor `ε s_k²` then covers what the model gets wrong in its own context.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub scale_by_residuals: bool,
}

/// A float where `null` (JSON's spelling of a non-finite number) means +∞.
fn null_is_infinite<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// The false-alarm budget of the default threshold: one per this many steps.
///
/// ```
/// use context_detect::{DEFAULT_ARL, DetectorParams};
/// // The default h is the Gaussian-shift threshold for one false alarm per DEFAULT_ARL steps.
/// assert_eq!(DEFAULT_ARL, 1e8);
/// assert!(DetectorParams::default().threshold > 10.0);
/// ```
pub const DEFAULT_ARL: f64 = 1e8;

impl Default for DetectorParams {
    fn default() -> Self {
        let kappa = 2.0;
        Self {
            threshold: crate::tradeoff::gaussian_threshold_for_arl(DEFAULT_ARL, kappa)
                .expect("κ = 2 > 1 has a tilt root"),
            kappa,
            sigma_max: f64::INFINITY,
            min_samples: 10,
            density_floor: Some(1e-8),
            variance_epsilon: 1e-6,
            standardise: true,
            forget_on_switch: 1000,
            forget_after_change: true,
            hold_while_suspect: true,
            likelihood_on: None,
            max_contexts: None,
            recognise_while_untrusted: false,
            reuse_untrusted: false,
            context_scale: false,
            scale_by_residuals: false,
        }
    }
}

impl DetectorParams {
    /// The values of Alegre et al.'s experiments (MBCD's public code), in absolute units: `h =
    /// 100`, `κ = 2`, `σ_max = 0.5`, `N_min = 5000`, floor 10⁻⁸, `ε = 10⁻⁶`, not standardised, the
    /// last 100 transitions forgotten on a switch, every transition learned at once.
    ///
    /// ```
    /// use context_detect::DetectorParams;
    /// let p = DetectorParams::mbcd();
    /// assert_eq!((p.threshold, p.min_samples, p.forget_on_switch), (100.0, 5000, 100));
    /// assert!(!p.standardise && !p.forget_after_change && !p.hold_while_suspect);
    /// ```
    pub fn mbcd() -> Self {
        Self {
            threshold: 100.0,
            kappa: 2.0,
            sigma_max: 0.5,
            min_samples: 5000,
            density_floor: Some(1e-8),
            variance_epsilon: 1e-6,
            standardise: false,
            forget_on_switch: 100,
            forget_after_change: false,
            hold_while_suspect: false,
            likelihood_on: None,
            max_contexts: None,
            recognise_while_untrusted: false,
            reuse_untrusted: false,
            context_scale: false,
            scale_by_residuals: false,
        }
    }

    /// Validate every field (the target dimension count is checked when the detector is built).
    pub fn check(&self) -> Result<DetectorValidParams, DetectError> {
        let bad = |field, reason: String| Err(DetectError::InvalidParam { field, reason });
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.threshold) {
            return bad(crate::DetectParam::Threshold, format!("must be finite and > 0, got {}", self.threshold));
        }
        if !pos(self.kappa) {
            return bad(crate::DetectParam::Kappa, format!("must be finite and > 0, got {}", self.kappa));
        }
        if !pos(self.sigma_max) && self.sigma_max != f64::INFINITY {
            return bad(crate::DetectParam::SigmaMax, format!("must be > 0, got {}", self.sigma_max));
        }
        if let Some(f) = self.density_floor
            && !pos(f)
        {
            return bad(crate::DetectParam::DensityFloor, format!("must be finite and > 0 when set, got {f}"));
        }
        if !(self.variance_epsilon.is_finite() && self.variance_epsilon >= 0.0) {
            return bad(
                crate::DetectParam::VarianceEpsilon,
                format!("must be finite and ≥ 0, got {}", self.variance_epsilon),
            );
        }
        if let Some(dims) = &self.likelihood_on {
            if dims.is_empty() {
                return bad(crate::DetectParam::LikelihoodOn, "must name at least one target dimension".into());
            }
            let mut sorted = dims.clone();
            sorted.sort_unstable();
            sorted.dedup();
            if sorted.len() != dims.len() {
                return bad(crate::DetectParam::LikelihoodOn, "dimensions must be distinct".into());
            }
        }
        if self.max_contexts == Some(0) {
            return bad(crate::DetectParam::MaxContexts, "must be ≥ 1".into());
        }
        Ok(DetectorValidParams { raw: self.clone() })
    }
}

/// Validated detector parameters (from [`DetectorParams::check`]; what
/// [`Detector::new`](crate::Detector::new) takes).
///
/// ```
/// use context_detect::{DetectorParams, DetectorValidParams};
/// let valid: DetectorValidParams = DetectorParams::mbcd().check().unwrap();
/// assert_eq!((valid.threshold(), valid.params().kappa), (100.0, 2.0));
/// ```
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
