//! Parameters of the context-switching learner, validated once.

use serde::{Deserialize, Serialize};

use crate::ContextError;

/// How the learner of a newly created context starts.
///
/// ```
/// use context_ppo::{NewContext, SwitchingParams};
/// assert_eq!(SwitchingParams::default().new_context, NewContext::Copy, "MBCD's");
/// let fresh = SwitchingParams { new_context: NewContext::Fresh, ..SwitchingParams::default() };
/// assert!(fresh.check().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NewContext {
    /// A copy of the current context's learner (weights and optimiser), as MBCD copies its
    /// policy, with a sampling stream of its own.
    #[default]
    Copy,
    /// A freshly initialised learner.
    Fresh,
}

/// User-facing parameters (serde).
///
/// ```
/// use context_ppo::SwitchingParams;
/// assert!(SwitchingParams::default().check().is_ok());
/// let err = SwitchingParams { update_every: 1, ..SwitchingParams::default() }.check().unwrap_err();
/// assert!(err.to_string().contains("update_every"));
/// let fresh = SwitchingParams { probe_steps: 50, new_context: context_ppo::NewContext::Fresh, ..SwitchingParams::default() };
/// assert!(fresh.check().unwrap_err().to_string().contains("probe_steps"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwitchingParams {
    /// A context's learner updates once its rollout holds this many transitions (default 2000,
    /// the paper's 20 episodes of 100 steps).
    pub update_every: usize,
    /// On a switch, drop from the old context's rollout what it received from the detector's
    /// change-point estimate on (default true).
    pub drop_after_change: bool,
    /// How a created context's learner starts (default: a copy).
    pub new_context: NewContext,
    /// Probe the known policies at a new context (0, the default: MBCD's rule, no probe). When
    /// the detector creates a context while two or more exist, each existing context's policy
    /// acts in turn for `probe_steps` steps with its mean action, and the new context's learner
    /// starts as a copy of the one that earned the most reward — the policy that already works
    /// where the world is new, not necessarily the one acting when it changed. Probe steps train
    /// no learner (they are counted as dropped); a probe runs to its end (the detector's events
    /// during it decide the context acting after it, not the turns). Needs `new_context = Copy`.
    pub probe_steps: usize,
    /// Probe also when the detector switches to a known context whose model is not yet trusted
    /// (default false): the context is a world no trusted model explains, as a new one is, and
    /// every policy the agent has — its own included — is tried once, the best copied into it (a
    /// detector with `reuse_untrusted` sends every new-context alarm to such a context). Needs
    /// `probe_steps > 0` to do anything.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub probe_untrusted: bool,
}

impl Default for SwitchingParams {
    fn default() -> Self {
        Self {
            update_every: 2000,
            drop_after_change: true,
            new_context: NewContext::Copy,
            probe_steps: 0,
            probe_untrusted: false,
        }
    }
}

/// Validated [`SwitchingParams`].
///
/// ```
/// use context_ppo::{SwitchingParams, SwitchingValidParams};
/// let valid: SwitchingValidParams = SwitchingParams::default().check().unwrap();
/// assert_eq!(valid.params().update_every, 2000);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchingValidParams(SwitchingParams);

impl SwitchingValidParams {
    /// The parameters as written (every field checked).
    pub fn params(&self) -> &SwitchingParams {
        &self.0
    }
}

impl SwitchingParams {
    /// Validate every field.
    pub fn check(&self) -> Result<SwitchingValidParams, ContextError> {
        if self.update_every < 2 {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::UpdateEvery,
                reason: format!("must be at least 2 transitions, got {}", self.update_every),
            });
        }
        if self.probe_steps > 1_000_000 {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::ProbeSteps,
                reason: format!("at most 1000000 steps per policy, got {}", self.probe_steps),
            });
        }
        if self.probe_steps > 0 && self.new_context != NewContext::Copy {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::ProbeSteps,
                reason: "a probe chooses which learner a new context copies: it needs new_context = copy".into(),
            });
        }
        Ok(SwitchingValidParams(*self))
    }
}
