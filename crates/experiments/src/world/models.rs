//! The context-detecting agent's partial models of the reward, `r ~ x = (L_1, L_2, L̇_1, L̇_2)`.
//!
//! `L̇` are the rates the arms actually moved at (the policy's action after the physics'
//! clipping, as the physics returns them, so `L_{t+1} = L_t + L̇ Δt`): what the robot knows of
//! itself, nothing of the medium. Only the reward
//! carries the medium — the next shape is the same in every medium (the arm rates are
//! prescribed) — so the models predict the reward alone.
//!
//! * `ensemble` (the default, the paper's method): a probabilistic ensemble of ReLU networks
//!   learned from each context's own transitions ([`context_ensemble::Ensemble`]);
//! * `polynomial`: Bayesian linear regression on every monomial of `x` (a generic baseline);
//! * `kinematic`: Bayesian linear regression on features built from the physics of both media
//!   ([`super::features`]) — an ablation that is handed the friction law, not a learned model.
//!
//! [`AnyModel`] puts the three behind one [`PartialModel`], so the agent and the saved files do
//! not depend on the choice.

use context_detect::{DetectError, Features, LinearGaussian, LinearState, LinearValidParams, PartialModel};
use context_ensemble::{Ensemble, EnsembleState};
use serde::{Deserialize, Serialize};

/// Inputs of a partial model of a robot with `arms` arms: `(L_1, …, L_k, L̇_1, …, L̇_k)`.
pub fn input_dim(arms: usize) -> usize {
    2 * arms
}

/// One of the configured partial models.
#[derive(Debug, Clone)]
pub enum AnyModel {
    /// A linear-Gaussian model (`polynomial` or `kinematic` features).
    Linear(Box<LinearGaussian>),
    /// A learned ensemble.
    Ensemble(Box<Ensemble>),
}

/// The saved form of an [`AnyModel`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnyModelState {
    /// A linear-Gaussian model (its feature map comes from the configuration).
    Linear(Box<LinearState>),
    /// A learned ensemble.
    Ensemble(Box<EnsembleState>),
}

impl AnyModel {
    /// The saved form (exact: restoring continues bit-identically).
    pub fn state(&self) -> AnyModelState {
        match self {
            AnyModel::Linear(m) => AnyModelState::Linear(Box::new(m.state())),
            AnyModel::Ensemble(m) => AnyModelState::Ensemble(Box::new(m.state())),
        }
    }

    /// Restore a model of kind `kind` saved by [`AnyModel::state`].
    pub fn from_state(state: AnyModelState, kind: PartialModelKind) -> Result<Self, DetectError> {
        match (state, kind) {
            (AnyModelState::Ensemble(s), PartialModelKind::Ensemble) => {
                Ok(AnyModel::Ensemble(Box::new(Ensemble::from_state(*s)?)))
            }
            (AnyModelState::Linear(s), PartialModelKind::Kinematic { .. } | PartialModelKind::Polynomial { .. }) => {
                Ok(AnyModel::Linear(Box::new(LinearGaussian::from_state(*s, kind.features())?)))
            }
            _ => Err(DetectError::Model {
                field: "detection.partial_model",
                reason: "the saved model is of another kind than the configuration's".into(),
            }),
        }
    }

    /// Wall time spent fitting (ensembles; zero for the recursive linear models, whose updates
    /// are part of every observation).
    pub fn fit_time(&self) -> std::time::Duration {
        match self {
            AnyModel::Linear(_) => std::time::Duration::ZERO,
            AnyModel::Ensemble(m) => m.fit_time(),
        }
    }
}

macro_rules! delegate {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            AnyModel::Linear($m) => $e,
            AnyModel::Ensemble($m) => $e,
        }
    };
}

impl PartialModel for AnyModel {
    fn input_dim(&self) -> usize {
        delegate!(self, m => m.input_dim())
    }
    fn output_dim(&self) -> usize {
        delegate!(self, m => m.output_dim())
    }
    fn observe(&mut self, x: &[f64], y: &[f64]) {
        delegate!(self, m => m.observe(x, y))
    }
    fn forget(&mut self, x: &[f64], y: &[f64]) {
        delegate!(self, m => m.forget(x, y))
    }
    fn predict(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) {
        delegate!(self, m => m.predict(x, mean, var))
    }
    fn predict_with_epistemic(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) -> f64 {
        delegate!(self, m => m.predict_with_epistemic(x, mean, var))
    }
    fn epistemic(&self, x: &[f64]) -> f64 {
        delegate!(self, m => m.epistemic(x))
    }
    fn samples(&self) -> u64 {
        delegate!(self, m => m.samples())
    }
}

/// The partial model of each context, `r ~ x = (L_1, L_2, L̇_1, L̇_2)` (this module).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PartialModelKind {
    /// A probabilistic ensemble of neural networks learned from the context's transitions
    /// (`[detection.ensemble]`): the paper's method, and the default.
    Ensemble,
    /// Bayesian linear regression on every monomial of `x` up to `degree` (`[detection.linear]`).
    Polynomial {
        /// Highest total degree.
        degree: usize,
    },
    /// Bayesian linear regression on features that encode both media's physics: monomials of
    /// the arm lengths up to `degree` times `(1, L̇, L̇ L̇ᵀ, order statistics of the sphere
    /// velocities)` ([`super::features`]). An ablation: it is handed the friction law.
    Kinematic {
        /// Degree of the shape monomials.
        degree: usize,
    },
}

impl PartialModelKind {
    /// `ensemble`, `polynomial` or `kinematic`.
    pub fn name(self) -> &'static str {
        match self {
            PartialModelKind::Ensemble => "ensemble",
            PartialModelKind::Polynomial { .. } => "polynomial",
            PartialModelKind::Kinematic { .. } => "kinematic",
        }
    }

    /// The name with the degree: `ensemble`, `polynomial3`, `kinematic2` (job names use it).
    ///
    /// ```
    /// use experiments::world::models::PartialModelKind;
    /// let k = PartialModelKind::Polynomial { degree: 3 };
    /// assert_eq!(k.label(), "polynomial3");
    /// assert_eq!(PartialModelKind::from_label("polynomial3"), Some(k));
    /// assert_eq!(PartialModelKind::from_label("ensemble"), Some(PartialModelKind::Ensemble));
    /// assert_eq!(PartialModelKind::from_label("cubic"), None);
    /// ```
    pub fn label(self) -> String {
        match self {
            PartialModelKind::Ensemble => "ensemble".into(),
            PartialModelKind::Polynomial { degree } | PartialModelKind::Kinematic { degree } => {
                format!("{}{degree}", self.name())
            }
        }
    }

    /// The feature map of the linear-Gaussian kinds (`Raw` for the ensemble, which has none).
    pub fn features(self) -> Features {
        match self {
            PartialModelKind::Polynomial { degree } => Features::Polynomial { degree },
            PartialModelKind::Kinematic { degree } => super::features::kinematic(degree),
            PartialModelKind::Ensemble => Features::Raw,
        }
    }

    /// A fresh partial model of this kind (the prior of every new context): an ensemble with
    /// `ensemble`'s parameters seeded by `seed` (their own `seed` is replaced, as every stream of
    /// a job derives from the job's seed), or a linear-Gaussian model with `linear`'s.
    ///
    /// ```
    /// use context_detect::PartialModel;
    /// use experiments::config::ExperimentConfig;
    /// use experiments::world::models::PartialModelKind;
    /// let d = ExperimentConfig::default().detection;
    /// let model = PartialModelKind::Ensemble.build(2, &d.ensemble.check().unwrap(), &d.linear.check().unwrap(), 1).unwrap();
    /// assert!(matches!(model, experiments::world::models::AnyModel::Ensemble(_)));
    /// assert_eq!((model.input_dim(), model.output_dim(), model.samples()), (4, 1, 0));
    /// // The kinematic features encode the three-sphere friction law: refused for other robots.
    /// assert!(PartialModelKind::Kinematic { degree: 2 }.build(3, &d.ensemble.check().unwrap(), &d.linear.check().unwrap(), 1).is_err());
    /// ```
    pub fn build(
        self,
        arms: usize,
        ensemble: &context_ensemble::EnsembleValidParams,
        linear: &LinearValidParams,
        seed: u64,
    ) -> Result<AnyModel, DetectError> {
        let dim = input_dim(arms);
        Ok(match self {
            PartialModelKind::Ensemble => {
                AnyModel::Ensemble(Box::new(Ensemble::new(dim, 1, &ensemble.clone().with_seed(seed))?))
            }
            PartialModelKind::Kinematic { .. } if arms != 2 => {
                return Err(DetectError::Model {
                    field: "kind",
                    reason: format!(
                        "the kinematic features encode the three-sphere friction law; the robot has {} spheres",
                        arms + 1
                    ),
                });
            }
            _ => AnyModel::Linear(Box::new(LinearGaussian::new(dim, 1, self.features(), *linear)?)),
        })
    }

    /// Parse [`PartialModelKind::label`].
    pub fn from_label(label: &str) -> Option<Self> {
        if label == "ensemble" {
            return Some(PartialModelKind::Ensemble);
        }
        let degree = |prefix: &str| label.strip_prefix(prefix).and_then(|d| d.parse::<usize>().ok());
        degree("polynomial")
            .map(|degree| PartialModelKind::Polynomial { degree })
            .or_else(|| degree("kinematic").map(|degree| PartialModelKind::Kinematic { degree }))
    }
}
