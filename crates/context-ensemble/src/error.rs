//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong configuring or restoring an [`crate::Ensemble`].
///
/// ```
/// use context_ensemble::{EnsembleError, EnsembleParam, EnsembleParams};
/// let err = EnsembleParams { members: 0, ..EnsembleParams::default() }.check().unwrap_err();
/// assert!(matches!(err, EnsembleError::InvalidParam { field: EnsembleParam::Members, .. }));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnsembleError {
    /// A parameter is out of range; the field is named as in configuration files.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: EnsembleParam,
        /// What is wrong.
        reason: String,
    },
    /// A saved state does not fit the configuration it carries.
    #[error("corrupt ensemble state: {0}")]
    Corrupt(String),
}

impl From<EnsembleError> for context_detect::DetectError {
    fn from(e: EnsembleError) -> Self {
        match e {
            EnsembleError::InvalidParam { field, reason } => {
                context_detect::DetectError::Model { field: field.name(), reason }
            }
            EnsembleError::Corrupt(reason) => context_detect::DetectError::Model { field: "ensemble state", reason },
        }
    }
}

/// What an [`EnsembleError::InvalidParam`] names: a parameter (as configuration files spell it) or
/// an argument. Match on it; its `Display` is the name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EnsembleParam {
    /// `members`.
    Members,
    /// `hidden`.
    Hidden,
    /// `weight_decay`.
    WeightDecay,
    /// `learning_rate`.
    LearningRate,
    /// `batch_size`.
    BatchSize,
    /// `holdout_fraction`.
    HoldoutFraction,
    /// `max_holdout`.
    MaxHoldout,
    /// `max_epochs`.
    MaxEpochs,
    /// `capacity`.
    Capacity,
    /// `first_fit`.
    FirstFit,
    /// `max_fit_interval`.
    MaxFitInterval,
    /// `min_logvar`.
    MinLogvar,
    /// `backend`.
    Backend,
    /// `input_dim`.
    InputDim,
    /// `output_dim`.
    OutputDim,
}

impl EnsembleParam {
    /// The name, as configuration files and messages spell it.
    pub fn name(self) -> &'static str {
        match self {
            EnsembleParam::Members => "members",
            EnsembleParam::Hidden => "hidden",
            EnsembleParam::WeightDecay => "weight_decay",
            EnsembleParam::LearningRate => "learning_rate",
            EnsembleParam::BatchSize => "batch_size",
            EnsembleParam::HoldoutFraction => "holdout_fraction",
            EnsembleParam::MaxHoldout => "max_holdout",
            EnsembleParam::MaxEpochs => "max_epochs",
            EnsembleParam::Capacity => "capacity",
            EnsembleParam::FirstFit => "first_fit",
            EnsembleParam::MaxFitInterval => "max_fit_interval",
            EnsembleParam::MinLogvar => "min_logvar",
            EnsembleParam::Backend => "backend",
            EnsembleParam::InputDim => "input_dim",
            EnsembleParam::OutputDim => "output_dim",
        }
    }
}

impl std::fmt::Display for EnsembleParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
