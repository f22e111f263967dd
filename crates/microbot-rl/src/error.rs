//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong configuring, running or checkpointing a learner.
///
/// ```
/// use microbot_rl::{PpoParam, PpoParams, RlError};
/// let err = PpoParams { gamma: 1.5, ..PpoParams::default() }.check().unwrap_err();
/// assert!(matches!(err, RlError::InvalidParam { field: PpoParam::Gamma, .. }));
/// ```
#[derive(Debug, Error)]
pub enum RlError {
    /// A configuration value is out of range (the field is named as in config files).
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: PpoParam,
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

/// What an [`RlError::InvalidParam`] names: a parameter (as configuration files spell it) or
/// an argument. Match on it; its `Display` is the name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PpoParam {
    /// `actor_hidden`.
    ActorHidden,
    /// `critic_hidden`.
    CriticHidden,
    /// `learning_rate`.
    LearningRate,
    /// `total_updates`.
    TotalUpdates,
    /// `gamma`.
    Gamma,
    /// `gae_lambda`.
    GaeLambda,
    /// `epochs`.
    Epochs,
    /// `minibatch_size`.
    MinibatchSize,
    /// `clip_coef`.
    ClipCoef,
    /// `vf_coef`.
    VfCoef,
    /// `ent_coef`.
    EntCoef,
    /// `max_grad_norm`.
    MaxGradNorm,
    /// `target_kl`.
    TargetKl,
    /// `adam_eps`.
    AdamEps,
    /// `init_log_std`.
    InitLogStd,
    /// `backend`.
    Backend,
    /// `gru_hidden` (recurrent PPO).
    GruHidden,
    /// `bptt_len` (recurrent PPO).
    BpttLen,
}

impl PpoParam {
    /// The name, as configuration files and messages spell it.
    pub fn name(self) -> &'static str {
        match self {
            PpoParam::ActorHidden => "actor_hidden",
            PpoParam::CriticHidden => "critic_hidden",
            PpoParam::LearningRate => "learning_rate",
            PpoParam::TotalUpdates => "total_updates",
            PpoParam::Gamma => "gamma",
            PpoParam::GaeLambda => "gae_lambda",
            PpoParam::Epochs => "epochs",
            PpoParam::MinibatchSize => "minibatch_size",
            PpoParam::ClipCoef => "clip_coef",
            PpoParam::VfCoef => "vf_coef",
            PpoParam::EntCoef => "ent_coef",
            PpoParam::MaxGradNorm => "max_grad_norm",
            PpoParam::TargetKl => "target_kl",
            PpoParam::AdamEps => "adam_eps",
            PpoParam::InitLogStd => "init_log_std",
            PpoParam::Backend => "backend",
            PpoParam::GruHidden => "gru_hidden",
            PpoParam::BpttLen => "bptt_len",
        }
    }
}

impl std::fmt::Display for PpoParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
