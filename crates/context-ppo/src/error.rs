//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong building or feeding a [`crate::ContextualPpo`].
///
/// ```
/// use context_ppo::{ContextError, SwitchingParams};
/// let err = SwitchingParams { update_every: 1, ..SwitchingParams::default() }.check().unwrap_err();
/// assert!(matches!(err, ContextError::InvalidParam { field: "update_every", .. }));
/// ```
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
