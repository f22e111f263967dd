//! `[study] kind = "constants"`: what the detector-constants study reads ([`ConstantsConfig`])
//! and what it resolves to ([`ConstantsPlan`]). This file is the study's schema: it is compiled
//! into the configuration's layer ([`crate::config::study`]), below the checked experiment that
//! holds its plan, and sits in the study's folder beside what the study does with it
//! ([`crate::studies::constants`]).

use context_detect::DetectorValidParams;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::TestDef;
use crate::config::study::{Checking, DetectorOverrides};

/// `[study] kind = "constants"`: the detector's constants swept on the trained detecting agents,
/// one at a time, the others at the run's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantsConfig {
    /// The test schedule (a name of `[[evaluation.tests]]`), driven frozen.
    pub test: String,
    /// Thresholds `h`.
    #[serde(default)]
    pub threshold: Vec<f64>,
    /// New-context sensitivities `κ`.
    #[serde(default)]
    pub kappa: Vec<f64>,
    /// Variance floors `ε`.
    #[serde(default)]
    pub variance_epsilon: Vec<f64>,
    /// Trust gates `min_samples`.
    #[serde(default)]
    pub min_samples: Vec<f64>,
    /// Every medium's Brownian `k_BT` during the sweep (as the noise study sets it; default:
    /// the media as configured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
}

/// The constants the constants study can sweep, by their `[detection.detector]` key.
pub const CONSTANTS: [&str; 4] = ["threshold", "kappa", "variance_epsilon", "min_samples"];

/// `kind = "constants"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantsPlan {
    /// The test the agents are driven through, frozen.
    pub test: TestDef,
    /// Per swept constant (its `[detection.detector]` key, in [`CONSTANTS`] order, only those
    /// given): each value and the detector parameters it gives, the others at the run's.
    pub sweeps: Vec<(&'static str, Vec<(f64, DetectorValidParams)>)>,
    /// Every medium's `k_BT` during the sweep (`None`: as configured).
    pub kt: Option<f64>,
}

impl ConstantsConfig {
    /// The plan: each value of each constant laid over the run's detector and checked (errors
    /// name the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<ConstantsPlan, ExperimentError> {
        let test = cx.test("test", &self.test)?;
        if let Some(k) = self.kt.filter(|k| !(k.is_finite() && *k >= 0.0 && *k <= 1e3)) {
            return cx.bad("kt", format!("must be in [0, 1000], got {k}"));
        }
        let lists = [&self.threshold, &self.kappa, &self.variance_epsilon, &self.min_samples];
        if lists.iter().all(|v| v.is_empty()) || lists.iter().any(|v| v.len() > 64) {
            return cx.bad("threshold", "at most 64 values per constant, and at least one in all".into());
        }
        let mut sweeps = vec![];
        for (key, values) in CONSTANTS.into_iter().zip(lists) {
            if values.is_empty() {
                continue;
            }
            let mut sweep = vec![];
            for &v in values.iter() {
                let params = DetectorOverrides::one(key, v)?.over(cx.exp.detector().params());
                match params.check() {
                    Ok(p) => sweep.push((v, p)),
                    Err(why) => return cx.bad(key, why.to_string()),
                }
            }
            sweeps.push((key, sweep));
        }
        Ok(ConstantsPlan { test, sweeps, kt: self.kt })
    }
}
