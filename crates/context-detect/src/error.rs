//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong configuring or feeding a detector.
#[derive(Debug, Clone, PartialEq, Error)]
///
/// ```
/// use context_detect::{DetectError, DetectParam, DetectorParams};
/// let err = DetectorParams { threshold: -1.0, ..DetectorParams::mbcd() }.check().unwrap_err();
/// assert!(matches!(err, DetectError::InvalidParam { field: DetectParam::Threshold, .. }));
/// ```
pub enum DetectError {
    /// A parameter is out of range; the field is named as in configuration files.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: DetectParam,
        /// What is wrong.
        reason: String,
    },
    /// A partial model of another crate refused a parameter or a state of its own (named as
    /// that crate names it).
    #[error("invalid parameter `{field}`: {reason}")]
    Model {
        /// The model's name for what it refused.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// An input or target vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// `input` or `target`.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// An input or target value is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// `input` or `target`.
        what: &'static str,
        /// Position in the vector.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// What an [`DetectError::InvalidParam`] names: a parameter (as configuration files spell it) or
/// an argument. Match on it; its `Display` is the name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DetectParam {
    /// `threshold`.
    Threshold,
    /// `kappa`.
    Kappa,
    /// `sigma_max`.
    SigmaMax,
    /// `density_floor`.
    DensityFloor,
    /// `variance_epsilon`.
    VarianceEpsilon,
    /// `likelihood_on`.
    LikelihoodOn,
    /// `max_contexts`.
    MaxContexts,
    /// `forget_on_switch`.
    ForgetOnSwitch,
    /// `prior_precision`.
    PriorPrecision,
    /// `prior_variance`.
    PriorVariance,
    /// `variance_floor`.
    VarianceFloor,
    /// `prior_count`.
    PriorCount,
    /// `refresh_every`.
    RefreshEvery,
    /// `outputs`.
    Outputs,
    /// `degree`.
    Degree,
    /// `dim`.
    Dim,
    /// `features`.
    Features,
    /// `models`: the known contexts.
    Models,
    /// `state`: a saved state.
    State,
    /// `stretch`: a calibration stretch.
    Stretch,
    /// `dims`.
    Dims,
    /// `mean`.
    Mean,
    /// `var`.
    Var,
}

impl DetectParam {
    /// The name, as configuration files and messages spell it.
    pub fn name(self) -> &'static str {
        match self {
            DetectParam::Threshold => "threshold",
            DetectParam::Kappa => "kappa",
            DetectParam::SigmaMax => "sigma_max",
            DetectParam::DensityFloor => "density_floor",
            DetectParam::VarianceEpsilon => "variance_epsilon",
            DetectParam::LikelihoodOn => "likelihood_on",
            DetectParam::MaxContexts => "max_contexts",
            DetectParam::ForgetOnSwitch => "forget_on_switch",
            DetectParam::PriorPrecision => "prior_precision",
            DetectParam::PriorVariance => "prior_variance",
            DetectParam::VarianceFloor => "variance_floor",
            DetectParam::PriorCount => "prior_count",
            DetectParam::RefreshEvery => "refresh_every",
            DetectParam::Outputs => "outputs",
            DetectParam::Degree => "degree",
            DetectParam::Dim => "dim",
            DetectParam::Features => "features",
            DetectParam::Models => "models",
            DetectParam::State => "state",
            DetectParam::Stretch => "stretch",
            DetectParam::Dims => "dims",
            DetectParam::Mean => "mean",
            DetectParam::Var => "var",
        }
    }
}

impl std::fmt::Display for DetectParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
