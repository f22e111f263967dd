//! `[study]`: which study to run on the trained agents of a reproduction (the studies
//! themselves are [`crate::studies`]).

use serde::{Deserialize, Serialize};

use super::Experiment;
use crate::ExperimentError;
use crate::text::abbreviated;

/// `[study]`: which study to run on the trained agents (see [`crate::studies`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StudyConfig {
    /// A sweep of Brownian noise strengths through one test schedule.
    Noise {
        /// The test schedule (a name of `[[evaluation.tests]]`).
        test: String,
        /// `k_BT` values, scaled units (0 = none).
        kt: Vec<f64>,
        /// The detector's constants during the sweep, laid over the trained ones.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        detector: Option<TestDetector>,
    },
    /// One switch from `base` to each variant medium.
    Similar {
        /// The medium the agents start in (a training medium).
        base: String,
        /// The variant media, in sweep order.
        variants: Vec<String>,
        /// What the x axis shows for each variant (e.g. its friction share).
        parameter: Vec<f64>,
        /// The parameter's name on the axis.
        parameter_name: String,
        /// Steps in `base` before the switch.
        before: u64,
        /// Steps in the variant after it.
        after: u64,
        /// Initial states per detecting agent.
        repeats: u64,
        /// The detector's constants during the sweep, laid over the trained ones.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        detector: Option<TestDetector>,
    },
    /// Tests through interface media.
    Crossing {
        /// Names of `[[evaluation.tests]]` (each through an interface medium).
        tests: Vec<String>,
    },
    /// The detector's constants swept on the trained detecting agents (`studies::constants`),
    /// one at a time, the others at the run's values.
    Constants {
        /// The test schedule (a name of `[[evaluation.tests]]`), driven frozen.
        test: String,
        /// Thresholds `h`.
        #[serde(default)]
        threshold: Vec<f64>,
        /// New-context sensitivities `κ`.
        #[serde(default)]
        kappa: Vec<f64>,
        /// Variance floors `ε`.
        #[serde(default)]
        variance_epsilon: Vec<f64>,
        /// Trust gates `min_samples`.
        #[serde(default)]
        min_samples: Vec<f64>,
        /// Every medium's Brownian `k_BT` during the sweep (as the noise study sets it; default:
        /// the media as configured).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kt: Option<f64>,
    },
    /// A medium never seen in training, frozen and learning (`studies::adaptation`).
    Adaptation {
        /// The cases: a medium's tests and its reference specialist.
        cases: Vec<AdaptationCase>,
        /// Steps of the window of the displacement rate (default 500).
        #[serde(default = "default_window")]
        window: u64,
        /// Recovered: the windowed rate reaches this fraction of the reference rate (default 0.9).
        #[serde(default = "default_fraction")]
        fraction: f64,
    },
}

/// `[study.detector]`: detector constants a study runs the trained detecting agents with
/// (each key left out keeps the run's value) — a boundary measured again at another `ε` or `κ`
/// on the same agents.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestDetector {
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
}

impl TestDetector {
    /// The override of one constant, by its `[detection.detector]` key (`threshold`, `kappa`,
    /// `variance_epsilon`, `min_samples`; a gate must be a whole number of samples in [0, 10⁹]).
    ///
    /// ```
    /// use experiments::config::TestDetector;
    /// let d = TestDetector::one("kappa", 3.0).unwrap();
    /// assert_eq!(d, TestDetector { kappa: Some(3.0), ..TestDetector::default() });
    /// assert!(TestDetector::one("min_samples", 2.5).is_err() && TestDetector::one("h", 1.0).is_err());
    /// ```
    pub fn one(key: &str, value: f64) -> Result<Self, String> {
        let mut d = TestDetector::default();
        match key {
            "threshold" => d.threshold = Some(value),
            "kappa" => d.kappa = Some(value),
            "variance_epsilon" => d.variance_epsilon = Some(value),
            "min_samples" if value.fract() == 0.0 && (0.0..=1e9).contains(&value) => d.min_samples = Some(value as u64),
            "min_samples" => return Err(format!("a whole number of samples in [0, 10⁹], got {value}")),
            other => return Err(format!("`{}` is not a constant the study sweeps", abbreviated(other))),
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
        p
    }
}

fn default_window() -> u64 {
    500
}

fn default_fraction() -> f64 {
    0.9
}

/// `[[study.cases]]` of the adaptation study: tests through one medium the cycling agents never
/// trained in, and the specialist whose rate says what recovering means there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptationCase {
    /// Names of `[[evaluation.tests]]`: the same medium, frozen first, then learning.
    pub tests: Vec<String>,
    /// The medium whose specialist is the reference (`lubricated`: `lubricated_specialist`; a
    /// medium of the cycle or of `training.specialists`).
    pub reference: String,
    /// The medium the reference is driven in (the one the robot ends up in).
    pub medium: String,
}

impl StudyConfig {
    /// Check names and sizes against the experiment, naming the key.
    pub fn check(&self, exp: &Experiment) -> Result<(), ExperimentError> {
        let bad = |key: &str, why: String| Err(ExperimentError::config(format!("study.{key}"), why));
        let test_exists = |t: &str| exp.tests().iter().any(|d| d.name == t);
        if let StudyConfig::Noise { detector: Some(d), .. } | StudyConfig::Similar { detector: Some(d), .. } = self
            && let Err(e) = d.over(&exp.config().detection.detector).check()
        {
            return bad("detector", e.to_string());
        }
        match self {
            StudyConfig::Noise { test, kt, .. } => {
                if !test_exists(test) {
                    return bad("test", format!("no test named `{}`", abbreviated(test)));
                }
                if kt.is_empty() || kt.len() > 64 {
                    return bad("kt", "1 to 64 values".into());
                }
                if let Some(k) = kt.iter().find(|k| !(k.is_finite() && **k >= 0.0 && **k <= 1e3)) {
                    return bad("kt", format!("each in [0, 1000], got {k}"));
                }
            }
            StudyConfig::Similar { base, variants, parameter, before, after, repeats, .. } => {
                if exp.medium_index(base).is_none() {
                    return bad("base", format!("no medium named `{}`", abbreviated(base)));
                }
                if variants.is_empty() || variants.len() > 64 || parameter.len() != variants.len() {
                    return bad("variants", "1 to 64 media, and one `parameter` value each".into());
                }
                if let Some((i, v)) = variants.iter().enumerate().find(|(_, v)| exp.medium_index(v).is_none()) {
                    return bad(&format!("variants[{i}]"), format!("no medium named `{}`", abbreviated(v)));
                }
                if *before == 0 || *after == 0 || before + after > 1_000_000 {
                    return bad("before", "before, after ≥ 1 and before + after ≤ 10⁶".into());
                }
                if *repeats == 0 || *repeats > 1000 {
                    return bad("repeats", format!("must be in 1..=1000, got {repeats}"));
                }
            }
            StudyConfig::Constants { test, threshold, kappa, variance_epsilon, min_samples, kt } => {
                if !test_exists(test) {
                    return bad("test", format!("no test named `{}`", abbreviated(test)));
                }
                if let Some(k) = kt.filter(|k| !(k.is_finite() && *k >= 0.0 && *k <= 1e3)) {
                    return bad("kt", format!("must be in [0, 1000], got {k}"));
                }
                let lists = [
                    ("threshold", threshold),
                    ("kappa", kappa),
                    ("variance_epsilon", variance_epsilon),
                    ("min_samples", min_samples),
                ];
                if lists.iter().all(|(_, v)| v.is_empty()) || lists.iter().any(|(_, v)| v.len() > 64) {
                    return bad("threshold", "at most 64 values per constant, and at least one in all".into());
                }
                for (key, values) in lists {
                    for &v in values.iter() {
                        let params = TestDetector::one(key, v).map(|d| d.over(&exp.config().detection.detector));
                        if let Err(why) = params.and_then(|p| p.check().map(|_| ()).map_err(|e| e.to_string())) {
                            return bad(key, why);
                        }
                    }
                }
            }
            StudyConfig::Adaptation { cases, window, fraction } => {
                if cases.is_empty() || cases.len() > 64 {
                    return bad("cases", "1 to 64 cases".into());
                }
                if *window == 0 || *window > 1_000_000 {
                    return bad("window", format!("must be in 1..=1000000, got {window}"));
                }
                if !(fraction.is_finite() && *fraction > 0.0 && *fraction <= 10.0) {
                    return bad("fraction", format!("must be in (0, 10], got {fraction}"));
                }
                for (i, c) in cases.iter().enumerate() {
                    if c.tests.is_empty() {
                        return bad(&format!("cases[{i}].tests"), "at least one test".into());
                    }
                    if let Some((k, t)) = c.tests.iter().enumerate().find(|(_, t)| !test_exists(t)) {
                        return bad(&format!("cases[{i}].tests[{k}]"), format!("no test named `{}`", abbreviated(t)));
                    }
                    let specialised = exp.training_media().iter().chain(exp.other_specialists());
                    if !specialised.map(|&m| &exp.media()[m].name).any(|m| *m == c.reference) {
                        let why = format!(
                            "`{}` has no specialist (a medium of training.cycle or training.specialists)",
                            abbreviated(&c.reference)
                        );
                        return bad(&format!("cases[{i}].reference"), why);
                    }
                    if exp.medium_index(&c.medium).is_none() {
                        return bad(
                            &format!("cases[{i}].medium"),
                            format!("no medium named `{}`", abbreviated(&c.medium)),
                        );
                    }
                }
            }
            StudyConfig::Crossing { tests } => {
                if tests.is_empty() {
                    return bad("tests", "at least one test".into());
                }
                if let Some((i, t)) = tests.iter().enumerate().find(|(_, t)| !test_exists(t)) {
                    return bad(&format!("tests[{i}]"), format!("no test named `{}`", abbreviated(t)));
                }
            }
        }
        Ok(())
    }
}
