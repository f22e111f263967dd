//! Ensemble hyper-parameters, validated once.

use serde::{Deserialize, Serialize};

use crate::EnsembleError;

/// Widest layer the host prediction path supports (its activations live on the stack).
pub const MAX_WIDTH: usize = 256;
/// Most target dimensions.
pub const MAX_OUTPUT: usize = 32;
/// Most members an ensemble may have.
pub const MAX_MEMBERS: usize = 64;
/// Most hidden layers.
pub const MAX_LAYERS: usize = 8;
/// Largest memory (transitions kept per model).
pub const MAX_CAPACITY: usize = 10_000_000;

/// The burn device the members train on (`ndarray`, or `flex` with this crate's `flex` feature).
pub use burn_flat::Backend;

/// Which transitions a full memory keeps.
///
/// ```
/// use context_ensemble::{EnsembleParams, MemoryKind};
/// assert_eq!(EnsembleParams::default().memory, MemoryKind::Reservoir);
/// let fifo = EnsembleParams { memory: MemoryKind::Newest, ..EnsembleParams::default() };
/// assert!(fifo.check().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MemoryKind {
    /// A uniform random sample of every transition observed (reservoir sampling, Vitter's
    /// algorithm R, from the model's seeded stream). A context is stationary by definition, so
    /// every transition it ever saw is evidence about it; in particular the broad exploration
    /// of a young policy stays represented when the policy has narrowed down to one gait.
    #[default]
    Reservoir,
    /// The newest `capacity` transitions (MBCD's and MBPO's FIFO replay memory).
    Newest,
}

/// User-facing hyper-parameters of an [`crate::Ensemble`] (serde). Defaults follow MBCD's
/// ensemble (Alegre et al. 2021, after PETS/MBPO: 5 members, Adam 10⁻³, batch 256, 10 % holdout,
/// stop after 5 epochs without a 1 % holdout improvement, weight decay growing with depth, learned
/// log-variance bounds) with smaller members (2 × 32 instead of 4 × 200): the members are
/// evaluated on the host for every observed transition, and a 4-input, 1-output regression does
/// not need more (the width is a measured choice; see `docs/context-detection.md`).
///
/// ```
/// use context_ensemble::EnsembleParams;
/// let p = EnsembleParams { members: 3, hidden: vec![16], weight_decay: vec![1e-4, 1e-4], ..EnsembleParams::default() };
/// let checked = p.check().unwrap();
/// assert_eq!(checked.params().members, 3);
/// let bad = EnsembleParams { holdout_fraction: 1.5, ..EnsembleParams::default() };
/// assert!(bad.check().unwrap_err().to_string().contains("holdout_fraction"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnsembleParams {
    /// Members `E` (default 5).
    pub members: usize,
    /// Hidden layer widths of each member (ReLU; default `[32, 32]`).
    pub hidden: Vec<usize>,
    /// L2 weight decay per layer, hidden layers then the output layer (default
    /// `[2.5e-5, 5e-5, 1e-4]`, MBCD's values for its first, second and output layers). Biases
    /// are not decayed.
    pub weight_decay: Vec<f64>,
    /// Adam learning rate (default 10⁻³).
    pub learning_rate: f64,
    /// Minibatch per member (default 256).
    pub batch_size: usize,
    /// Fraction of the memory held out to choose each member's best epoch (default 0.1, at
    /// most `max_holdout` samples).
    pub holdout_fraction: f64,
    /// Largest holdout set (default 5000, as MBPO).
    pub max_holdout: usize,
    /// Most epochs of one fit (default 20; the weights carry over from one fit to the next).
    pub max_epochs: usize,
    /// A fit stops after this many epochs in which no member improved its holdout error by more
    /// than 1 % (default 5).
    pub patience: usize,
    /// Transitions kept per model (default 20 000).
    pub capacity: usize,
    /// Which ones a full memory keeps (default: a uniform sample of all).
    pub memory: MemoryKind,
    /// First fit once this many transitions were observed (default 250).
    pub first_fit: u64,
    /// Fits follow at twice the count of the previous one, but at most this many transitions
    /// apart (default 100 000).
    pub max_fit_interval: u64,
    /// Initial upper bound of the log-variance in standardised units (default 0.5, PETS).
    pub max_logvar: f64,
    /// Initial lower bound (default −10, PETS).
    pub min_logvar: f64,
    /// Seed of initialisation, holdout split, bootstrap and shuffles (default 0).
    pub seed: u64,
    /// Training device (default ndarray).
    pub backend: Backend,
}

impl Default for EnsembleParams {
    fn default() -> Self {
        Self {
            members: 5,
            hidden: vec![32, 32],
            weight_decay: vec![2.5e-5, 5e-5, 1e-4],
            learning_rate: 1e-3,
            batch_size: 256,
            holdout_fraction: 0.1,
            max_holdout: 5000,
            max_epochs: 20,
            patience: 5,
            capacity: 20_000,
            memory: MemoryKind::Reservoir,
            first_fit: 250,
            max_fit_interval: 100_000,
            max_logvar: 0.5,
            min_logvar: -10.0,
            seed: 0,
            backend: Backend::Ndarray,
        }
    }
}

/// Validated [`EnsembleParams`] (what [`crate::Ensemble::new`] takes).
///
/// ```
/// use context_ensemble::{Ensemble, EnsembleParams, EnsembleValidParams};
/// let valid: EnsembleValidParams = EnsembleParams::default().check().unwrap();
/// assert!(Ensemble::new(2, 1, &valid).is_ok());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleValidParams {
    raw: EnsembleParams,
    /// `raw.backend`, known to be built in.
    backend: burn_flat::AvailableBackend,
}

impl EnsembleValidParams {
    /// The parameters as written (every field checked).
    pub fn params(&self) -> &EnsembleParams {
        &self.raw
    }

    /// The same parameters with another seed (every seed is valid).
    ///
    /// ```
    /// let c = context_ensemble::EnsembleParams::default().check().unwrap().with_seed(9);
    /// assert_eq!(c.params().seed, 9);
    /// ```
    pub fn with_seed(self, seed: u64) -> EnsembleValidParams {
        EnsembleValidParams { raw: EnsembleParams { seed, ..self.raw }, ..self }
    }

    /// The backend, one this build runs (its devices need no further check).
    pub fn backend(&self) -> burn_flat::AvailableBackend {
        self.backend
    }
}

impl EnsembleParams {
    /// Validate every field, naming the first one out of range.
    pub fn check(&self) -> Result<EnsembleValidParams, EnsembleError> {
        let bad = |field, reason: String| Err(EnsembleError::InvalidParam { field, reason });
        if !(1..=MAX_MEMBERS).contains(&self.members) {
            return bad(crate::EnsembleParam::Members, format!("must be in 1..={MAX_MEMBERS}, got {}", self.members));
        }
        if self.hidden.is_empty() || self.hidden.len() > MAX_LAYERS {
            return bad(
                crate::EnsembleParam::Hidden,
                format!("must list 1 to {MAX_LAYERS} layer widths, got {}", self.hidden.len()),
            );
        }
        if let Some(w) = self.hidden.iter().find(|w| !(1..=MAX_WIDTH).contains(*w)) {
            return bad(crate::EnsembleParam::Hidden, format!("every width must be in 1..={MAX_WIDTH}, got {w}"));
        }
        if self.weight_decay.len() != self.hidden.len() + 1 {
            return bad(
                crate::EnsembleParam::WeightDecay,
                format!(
                    "needs one value per layer ({} hidden + output = {}), got {}",
                    self.hidden.len(),
                    self.hidden.len() + 1,
                    self.weight_decay.len()
                ),
            );
        }
        if let Some(d) = self.weight_decay.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
            return bad(crate::EnsembleParam::WeightDecay, format!("values must be finite and ≥ 0, got {d}"));
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return bad(
                crate::EnsembleParam::LearningRate,
                format!("must be finite and > 0, got {}", self.learning_rate),
            );
        }
        if !(1..=1 << 16).contains(&self.batch_size) {
            return bad(crate::EnsembleParam::BatchSize, format!("must be in 1..=65536, got {}", self.batch_size));
        }
        if !(self.holdout_fraction > 0.0 && self.holdout_fraction < 1.0) {
            return bad(
                crate::EnsembleParam::HoldoutFraction,
                format!("must be in (0, 1), got {}", self.holdout_fraction),
            );
        }
        if self.max_holdout == 0 {
            return bad(crate::EnsembleParam::MaxHoldout, "must be ≥ 1".into());
        }
        if !(1..=100_000).contains(&self.max_epochs) {
            return bad(crate::EnsembleParam::MaxEpochs, format!("must be in 1..=100000, got {}", self.max_epochs));
        }
        if !(2..=MAX_CAPACITY).contains(&self.capacity) {
            return bad(
                crate::EnsembleParam::Capacity,
                format!("must be in 2..={MAX_CAPACITY}, got {}", self.capacity),
            );
        }
        if self.first_fit < 2 {
            return bad(
                crate::EnsembleParam::FirstFit,
                format!("must be ≥ 2 (a holdout needs data), got {}", self.first_fit),
            );
        }
        if self.max_fit_interval == 0 {
            return bad(crate::EnsembleParam::MaxFitInterval, "must be ≥ 1".into());
        }
        if !(self.max_logvar.is_finite() && self.min_logvar.is_finite() && self.min_logvar < self.max_logvar) {
            return bad(
                crate::EnsembleParam::MinLogvar,
                format!("bounds must be finite with min < max, got {} and {}", self.min_logvar, self.max_logvar),
            );
        }
        let Ok(backend) = self.backend.available() else {
            return bad(crate::EnsembleParam::Backend, "`flex` needs context-ensemble's `flex` feature".into());
        };
        Ok(EnsembleValidParams { raw: self.clone(), backend })
    }
}
