//! PPO hyper-parameters, validated once ([`PpoParams::check`] → [`PpoValidParams`], what
//! [`crate::Ppo::new`] takes). Defaults are CleanRL's `ppo_continuous_action.py`.

use serde::{Deserialize, Serialize};

use crate::RlError;
use crate::error::PpoParam;

/// Widest hidden layer a learner may have (a 4096 × 4096 layer already holds 16·10⁶ weights).
pub const MAX_WIDTH: usize = 4096;
/// Most hidden layers per network.
pub const MAX_LAYERS: usize = 16;
/// Most passes over a rollout per update ([`PpoParams::epochs`]; PPO uses 3–30).
pub const MAX_EPOCHS: usize = 1000;

/// Hidden-layer activation.
///
/// ```
/// use microbot_rl::{Activation, PpoParams};
/// let relu = PpoParams { activation: Activation::Relu, ..PpoParams::default() };
/// assert!(relu.check().is_ok());
/// assert_eq!(PpoParams::default().activation, Activation::Tanh, "CleanRL's default");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// `tanh` (CleanRL's choice).
    Tanh,
    /// `max(0, x)`.
    Relu,
}

impl Activation {
    /// The activation of one pre-activation value.
    ///
    /// ```
    /// use microbot_rl::Activation;
    /// assert_eq!((Activation::Relu.apply(-2.0), Activation::Tanh.apply(0.0)), (0.0, 0.0));
    /// ```
    pub fn apply(self, z: f32) -> f32 {
        match self {
            Activation::Tanh => z.tanh(),
            Activation::Relu => z.max(0.0),
        }
    }

    /// Its derivative, written in terms of the output `y = act(z)`: `1 − y²` (tanh) or
    /// `[y > 0]` (ReLU).
    ///
    /// ```
    /// use microbot_rl::Activation;
    /// assert_eq!((Activation::Tanh.derivative_at_output(0.0), Activation::Relu.derivative_at_output(0.0)), (1.0, 0.0));
    /// ```
    pub fn derivative_at_output(self, y: f32) -> f32 {
        match self {
            Activation::Tanh => 1.0 - y * y,
            Activation::Relu => f32::from(u8::from(y > 0.0)),
        }
    }
}

pub use burn_flat::Backend;

/// PPO hyper-parameters (serde). See `docs/ppo.md` for the objective they enter.
///
/// ```
/// use microbot_rl::PpoParams;
/// let c = PpoParams::default();
/// assert_eq!((c.learning_rate, c.gamma, c.epochs, c.minibatch_size), (3e-4, 0.99, 10, 64));
/// assert!(PpoParams { gamma: 1.5, ..PpoParams::default() }.check().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoParams {
    /// Actor hidden layer sizes (default `[64, 64]`).
    pub actor_hidden: Vec<usize>,
    /// Critic hidden layer sizes (default `[64, 64]`).
    pub critic_hidden: Vec<usize>,
    /// Hidden activation (default tanh).
    pub activation: Activation,
    /// Adam learning rate (default 3e-4).
    pub learning_rate: f64,
    /// Anneal the learning rate linearly to 0 over `total_updates` (default true).
    pub anneal_lr: bool,
    /// Number of updates the annealing spans (required when `anneal_lr`; default 500).
    pub total_updates: u64,
    /// Discount `γ` (default 0.99).
    pub gamma: f64,
    /// GAE `λ` (default 0.95).
    pub gae_lambda: f64,
    /// Optimisation epochs per update (default 10).
    pub epochs: usize,
    /// Minibatch size (default 64).
    pub minibatch_size: usize,
    /// Surrogate clipping `ε` (default 0.2).
    pub clip_coef: f64,
    /// Clip the value loss around the old values (default true).
    pub clip_value_loss: bool,
    /// Value-loss coefficient (default 0.5).
    pub vf_coef: f64,
    /// Entropy-bonus coefficient (default 0).
    pub ent_coef: f64,
    /// Global gradient-norm clip (default 0.5).
    pub max_grad_norm: f64,
    /// Normalise advantages per minibatch (default true).
    pub norm_adv: bool,
    /// Stop the epochs of an update once the approximate KL exceeds this (default off).
    pub target_kl: Option<f64>,
    /// Adam `ε` (default 1e-5).
    pub adam_eps: f64,
    /// Initial state-independent log standard deviation (default 0).
    pub init_log_std: f64,
    /// Running normalisation of observations (default false).
    pub normalize_obs: bool,
    /// The burn device (default ndarray).
    pub backend: Backend,
    /// Seed of every random stream of the learner.
    pub seed: u64,
}

impl Default for PpoParams {
    fn default() -> Self {
        Self {
            actor_hidden: vec![64, 64],
            critic_hidden: vec![64, 64],
            activation: Activation::Tanh,
            learning_rate: 3e-4,
            anneal_lr: true,
            total_updates: 500,
            gamma: 0.99,
            gae_lambda: 0.95,
            epochs: 10,
            minibatch_size: 64,
            clip_coef: 0.2,
            clip_value_loss: true,
            vf_coef: 0.5,
            ent_coef: 0.0,
            max_grad_norm: 0.5,
            norm_adv: true,
            target_kl: None,
            adam_eps: 1e-5,
            init_log_std: 0.0,
            normalize_obs: false,
            backend: Backend::Ndarray,
            seed: 0,
        }
    }
}

impl PpoParams {
    /// Validate every field.
    pub fn check(&self) -> Result<PpoValidParams, RlError> {
        let bad = |field, reason: String| Err(RlError::InvalidParam { field, reason });
        let pos = |v: f64| v.is_finite() && v > 0.0;
        for (field, h) in [(PpoParam::ActorHidden, &self.actor_hidden), (PpoParam::CriticHidden, &self.critic_hidden)] {
            if h.contains(&0) {
                return bad(field, "layer sizes must be ≥ 1".into());
            }
            if h.len() > MAX_LAYERS {
                return bad(field, format!("at most {MAX_LAYERS} hidden layers, got {}", h.len()));
            }
            if let Some(w) = h.iter().find(|w| **w > MAX_WIDTH) {
                return bad(field, format!("layer sizes must be at most {MAX_WIDTH}, got {w}"));
            }
        }
        if !pos(self.learning_rate) {
            return bad(PpoParam::LearningRate, format!("must be finite and > 0, got {}", self.learning_rate));
        }
        if self.anneal_lr && self.total_updates == 0 {
            return bad(PpoParam::TotalUpdates, "must be ≥ 1 when anneal_lr is on".into());
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return bad(PpoParam::Gamma, format!("must be in (0, 1], got {}", self.gamma));
        }
        if !(0.0..=1.0).contains(&self.gae_lambda) {
            return bad(PpoParam::GaeLambda, format!("must be in [0, 1], got {}", self.gae_lambda));
        }
        if !(1..=MAX_EPOCHS).contains(&self.epochs) {
            return bad(PpoParam::Epochs, format!("must be in 1..={MAX_EPOCHS}, got {}", self.epochs));
        }
        if self.minibatch_size == 0 {
            return bad(PpoParam::MinibatchSize, "must be ≥ 1".into());
        }
        if !pos(self.clip_coef) {
            return bad(PpoParam::ClipCoef, format!("must be finite and > 0, got {}", self.clip_coef));
        }
        for (field, v) in [(PpoParam::VfCoef, self.vf_coef), (PpoParam::EntCoef, self.ent_coef)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, format!("must be finite and ≥ 0, got {v}"));
            }
        }
        if !pos(self.max_grad_norm) {
            return bad(PpoParam::MaxGradNorm, format!("must be finite and > 0, got {}", self.max_grad_norm));
        }
        if let Some(k) = self.target_kl
            && !pos(k)
        {
            return bad(PpoParam::TargetKl, format!("must be finite and > 0 when set, got {k}"));
        }
        if !pos(self.adam_eps) {
            return bad(PpoParam::AdamEps, format!("must be finite and > 0, got {}", self.adam_eps));
        }
        if !self.init_log_std.is_finite() {
            return bad(PpoParam::InitLogStd, "must be finite".into());
        }
        let Ok(backend) = self.backend.available() else {
            return bad(PpoParam::Backend, "the flex backend needs microbot-rl's cargo feature `flex`".into());
        };
        Ok(PpoValidParams { params: self.clone(), backend })
    }
}

/// Validated [`PpoParams`] (from [`PpoParams::check`]).
///
/// ```
/// use microbot_rl::{PpoParams, PpoValidParams};
/// let valid: PpoValidParams = PpoParams::default().check().unwrap();
/// assert_eq!(valid.params().gamma, 0.99);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PpoValidParams {
    params: PpoParams,
    /// `params.backend`, known to be built in.
    backend: burn_flat::AvailableBackend,
}

impl PpoValidParams {
    /// The parameters as written (every field checked).
    pub fn params(&self) -> &PpoParams {
        &self.params
    }

    /// Parameters that passed [`PpoParams::check`] as `params` with `backend` (a learner built
    /// from them hands them back).
    pub(crate) fn checked(params: PpoParams, backend: burn_flat::AvailableBackend) -> Self {
        PpoValidParams { params, backend }
    }

    /// The backend, one this build runs (its devices need no further check).
    pub fn backend(&self) -> burn_flat::AvailableBackend {
        self.backend
    }

    /// The same configuration with another seed (every seed is valid).
    ///
    /// ```
    /// let c = microbot_rl::PpoParams::default().check().unwrap().with_seed(7);
    /// assert_eq!(c.params().seed, 7);
    /// ```
    pub fn with_seed(self, seed: u64) -> PpoValidParams {
        PpoValidParams { params: PpoParams { seed, ..self.params }, ..self }
    }
}
