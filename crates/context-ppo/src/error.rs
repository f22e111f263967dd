//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong building or feeding a [`crate::ContextualPpo`].
///
/// ```
/// use context_ppo::{ContextError, ContextParam, SwitchingParams};
/// let err = SwitchingParams { update_every: 1, ..SwitchingParams::default() }.check().unwrap_err();
/// assert!(matches!(err, ContextError::InvalidParam { field: ContextParam::UpdateEvery, .. }));
/// ```
#[derive(Debug, Error)]
pub enum ContextError {
    /// A parameter is out of range (the field is named as in configuration files).
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: ContextParam,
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

/// What an [`ContextError::InvalidParam`] names: a parameter (as configuration files spell it) or
/// an argument. Match on it; its `Display` is the name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContextParam {
    /// `update_every`.
    UpdateEvery,
    /// `learners`: the learners given.
    Learners,
    /// `announce`: an announced context.
    Announce,
    /// `detector`: the agent's detector.
    Detector,
    /// `env`: the environment trained on.
    Env,
    /// `probe_steps`: the probe of the known policies at a new context.
    ProbeSteps,
}

impl ContextParam {
    /// The name, as configuration files and messages spell it.
    pub fn name(self) -> &'static str {
        match self {
            ContextParam::UpdateEvery => "update_every",
            ContextParam::Learners => "learners",
            ContextParam::Announce => "announce",
            ContextParam::Detector => "detector",
            ContextParam::Env => "env",
            ContextParam::ProbeSteps => "probe_steps",
        }
    }
}

impl std::fmt::Display for ContextParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
