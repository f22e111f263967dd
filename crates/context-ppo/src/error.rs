//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong building or feeding a [`crate::ContextualPpo`].
#[derive(Debug, Error)]
pub enum ContextError {
    /// A parameter is out of range (the field is named as in configuration files).
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A learner failed.
    #[error(transparent)]
    Rl(#[from] microbot_rl::RlError),
    /// The detector failed.
    #[error(transparent)]
    Detect(#[from] context_detect::DetectError),
}
