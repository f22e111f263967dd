//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong configuring or restoring an [`crate::Ensemble`].
///
/// ```
/// use context_ensemble::{EnsembleError, EnsembleParams};
/// let err = EnsembleParams { members: 0, ..EnsembleParams::default() }.check().unwrap_err();
/// assert!(matches!(err, EnsembleError::InvalidParam { field: "members", .. }));
/// ```
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EnsembleError {
    /// A parameter is out of range; the field is named as in configuration files.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: &'static str,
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
                context_detect::DetectError::InvalidParam { field, reason }
            }
            EnsembleError::Corrupt(reason) => {
                context_detect::DetectError::InvalidParam { field: "ensemble state", reason }
            }
        }
    }
}
