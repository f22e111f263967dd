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
    },
    /// Tests through interface media.
    Crossing {
        /// Names of `[[evaluation.tests]]` (each through an interface medium).
        tests: Vec<String>,
    },
}

impl StudyConfig {
    /// Check names and sizes against the experiment, naming the key.
    pub fn check(&self, exp: &Experiment) -> Result<(), ExperimentError> {
        let bad = |key: &str, why: String| Err(ExperimentError::config(format!("study.{key}"), why));
        let test_exists = |t: &str| exp.tests().iter().any(|d| d.name == t);
        match self {
            StudyConfig::Noise { test, kt } => {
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
