//! `[study]`: which study to run on the trained agents of a reproduction, as written
//! ([`StudyConfig`]) and checked ([`StudyPlan`]: every name resolved, every detector setting
//! checked, so that the study itself trusts it). The studies themselves are [`crate::studies`].
//!
//! **A study is one folder**, `studies/<name>/`: its `schema.rs` (what `[study]` reads, the
//! plan it resolves to and the check between them) and its `mod.rs` (what it runs and finds).
//! The schema is compiled here, into the configuration's layer, so that a checked [`Experiment`]
//! holds its plan and `[study]`'s keys are refused as the text is read; the registry
//! (`with_studies!` in `config/study.rs`, one line per study) makes the tagged
//! [`StudyConfig`], [`StudyPlan`] and the check, and [`crate::studies`] makes every output's
//! dispatch from the same line. A new study is its folder, its `#[path]` module below, a line of
//! the registry and its module line in [`crate::studies`].

use context_detect::DetectorValidParams;
use serde::{Deserialize, Serialize};

use super::{Experiment, TestDef};
use crate::ExperimentError;
use crate::text::abbreviated;
use crate::world::MediumIx;

#[path = "../studies/adaptation/schema.rs"]
pub mod adaptation;
#[path = "../studies/breakeven/schema.rs"]
pub mod breakeven;
#[path = "../studies/constants/schema.rs"]
pub mod constants;
#[path = "../studies/crossing/schema.rs"]
pub mod crossing;
#[path = "../studies/heldout/schema.rs"]
pub mod heldout;
#[path = "../studies/noise/schema.rs"]
pub mod noise;
#[path = "../studies/similar/schema.rs"]
pub mod similar;

/// The registry of studies: calls the macro `$m` with one line per study, `Variant:
/// module::Config => Plan;` (the variant's snake case is `[study]`'s `kind`; `module` is the
/// study's folder and its schema's module here), in report order. The configuration
/// makes its schema of it here, the studies their outputs ([`crate::studies::StudyOutcome`]).
macro_rules! with_studies {
    ($m:ident) => {
        $m! {
            /// A sweep of Brownian noise strengths through one test schedule.
            Noise: noise::NoiseConfig => NoisePlan;
            /// One switch from a base medium to each variant medium.
            Similar: similar::SimilarConfig => SimilarPlan;
            /// Tests through interface media.
            Crossing: crossing::CrossingConfig => CrossingPlan;
            /// The detector's constants swept on the trained detecting agents.
            Constants: constants::ConstantsConfig => ConstantsPlan;
            /// A medium never seen in training, frozen and learning.
            Adaptation: adaptation::AdaptationConfig => AdaptationPlan;
            /// The break-even map.
            Breakeven: breakeven::BreakevenConfig => BreakevenPlan;
            /// The pre-registered held-out benchmark.
            Heldout: heldout::HeldoutConfig => HeldoutPlan;
        }
    };
}
pub(crate) use with_studies;

/// Makes the schema of the registry's studies: [`StudyConfig`], [`StudyPlan`] and the check.
macro_rules! schema {
    ($($(#[doc = $doc:literal])* $variant:ident: $module:ident::$config:ident => $plan:ident;)*) => {
        /// `[study]`: which study to run on the trained agents (see [`crate::studies`]), by its
        /// `kind`, with that study's keys.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum StudyConfig {
            $($(#[doc = $doc])* $variant($module::$config),)*
        }

        /// A checked `[study]`: what [`crate::studies`] runs.
        #[derive(Debug, Clone, PartialEq)]
        pub enum StudyPlan {
            $($(#[doc = $doc])* $variant($module::$plan),)*
        }

        impl StudyConfig {
            /// Check names, sizes and detector settings against the experiment, naming the key;
            /// resolve them into the plan.
            pub fn check(&self, exp: &Experiment) -> Result<StudyPlan, ExperimentError> {
                let cx = Checking { exp };
                match self {
                    $(StudyConfig::$variant(c) => c.check(&cx).map(StudyPlan::$variant),)*
                }
            }
        }
    };
}

with_studies!(schema);

/// `[study.detector]`: detector constants a study runs the trained detecting agents with
/// (each key left out keeps the run's value) — a boundary measured again at another `ε` or `κ`
/// on the same agents.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorOverrides {
    /// The threshold `h`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// The new-context sensitivity `κ`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa: Option<f64>,
    /// The variance floor `ε`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variance_epsilon: Option<f64>,
    /// The trust gate `min_samples`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_samples: Option<u64>,
    /// The floors in each context's own units (`context_scale`; the per-context moments are
    /// learned from the study's first step on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub context_scale: Option<bool>,
}

impl DetectorOverrides {
    /// The override of one constant, by its `[detection.detector]` key (`threshold`, `kappa`,
    /// `variance_epsilon`, `min_samples`; a gate must be a whole number of samples in [0, 10⁹]);
    /// an error names `study.<key>`.
    ///
    /// ```
    /// use experiments::config::DetectorOverrides;
    /// let d = DetectorOverrides::one("kappa", 3.0).unwrap();
    /// assert_eq!(d, DetectorOverrides { kappa: Some(3.0), ..DetectorOverrides::default() });
    /// assert!(DetectorOverrides::one("min_samples", 2.5).is_err() && DetectorOverrides::one("h", 1.0).is_err());
    /// ```
    pub fn one(key: &str, value: f64) -> Result<Self, ExperimentError> {
        let bad = |why: String| Err(ExperimentError::config(format!("study.{}", abbreviated(key)), why));
        let mut d = DetectorOverrides::default();
        match key {
            "threshold" => d.threshold = Some(value),
            "kappa" => d.kappa = Some(value),
            "variance_epsilon" => d.variance_epsilon = Some(value),
            "min_samples" if value.fract() == 0.0 && (0.0..=1e9).contains(&value) => d.min_samples = Some(value as u64),
            "min_samples" => return bad(format!("a whole number of samples in [0, 10⁹], got {value}")),
            other => return bad(format!("`{}` is not a constant the study sweeps", abbreviated(other))),
        }
        Ok(d)
    }

    /// `run` with the keys given replaced.
    pub fn over(&self, run: &context_detect::DetectorParams) -> context_detect::DetectorParams {
        let mut p = run.clone();
        p.threshold = self.threshold.unwrap_or(p.threshold);
        p.kappa = self.kappa.unwrap_or(p.kappa);
        p.variance_epsilon = self.variance_epsilon.unwrap_or(p.variance_epsilon);
        p.min_samples = self.min_samples.unwrap_or(p.min_samples);
        p.context_scale = self.context_scale.unwrap_or(p.context_scale);
        p
    }
}

/// What every study's check needs: the experiment, and errors that name the `study.` key.
pub(crate) struct Checking<'a> {
    /// The experiment checked.
    pub(crate) exp: &'a Experiment,
}

impl Checking<'_> {
    /// An error of `study.<key>`.
    pub(crate) fn bad<T>(&self, key: &str, why: String) -> Result<T, ExperimentError> {
        Err(ExperimentError::config(format!("study.{key}"), why))
    }
    /// The test named `t`.
    pub(crate) fn test(&self, key: &str, t: &str) -> Result<TestDef, ExperimentError> {
        self.exp.test(t).cloned().ok_or_else(|| {
            ExperimentError::config(format!("study.{key}"), format!("no test named `{}`", abbreviated(t)))
        })
    }
    /// The medium named `m`.
    pub(crate) fn medium(&self, key: &str, m: &str) -> Result<MediumIx, ExperimentError> {
        self.exp.medium_index(m).ok_or_else(|| {
            ExperimentError::config(format!("study.{key}"), format!("no medium named `{}`", abbreviated(m)))
        })
    }
    /// The trained detector with `d` laid over it, checked.
    pub(crate) fn retuned(
        &self,
        d: &Option<DetectorOverrides>,
    ) -> Result<Option<DetectorValidParams>, ExperimentError> {
        d.as_ref()
            .map(|d| d.over(self.exp.detector().params()).check())
            .transpose()
            .map_err(|e| ExperimentError::config("study.detector", e.to_string()))
    }
}
