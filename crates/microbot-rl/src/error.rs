//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong configuring, running or checkpointing a learner.
///
/// ```
/// use microbot_rl::{PpoParams, RlError};
/// let err = PpoParams { gamma: 1.5, ..PpoParams::default() }.check().unwrap_err();
/// assert!(matches!(err, RlError::InvalidParam { field: "gamma", .. }));
/// ```
#[derive(Debug, Error)]
pub enum RlError {
    /// A configuration value is out of range (the field is named as in config files).
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The environment's dimensions do not match the learner's.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// The environment produced a NaN or infinite value.
    #[error("environment produced a non-finite {what}")]
    NonFinite {
        /// `observation` or `reward`.
        what: &'static str,
    },
    /// The rollout buffer is not ready for an update.
    #[error("rollout buffer: {0}")]
    Buffer(String),
    /// Reading or writing a checkpoint failed.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}
