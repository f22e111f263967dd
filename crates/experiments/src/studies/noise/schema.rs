//! `[study] kind = "noise"`: what the noise study reads ([`NoiseConfig`]) and what it resolves
//! to ([`NoisePlan`]). This file is the study's schema: it is compiled into the configuration's
//! layer ([`crate::config::study`]), below the checked experiment that holds its plan, and sits
//! in the study's folder beside what the study does with it ([`crate::studies::noise`]).

use context_detect::DetectorValidParams;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::TestDef;
use crate::config::study::{Checking, DetectorOverrides};

/// `[study] kind = "noise"`: a sweep of Brownian noise strengths through one test schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// The test schedule (a name of `[[evaluation.tests]]`).
    pub test: String,
    /// `k_BT` values, scaled units (0 = none).
    pub kt: Vec<f64>,
    /// The detector's constants during the sweep, laid over the trained ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detector: Option<DetectorOverrides>,
}

/// `kind = "noise"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisePlan {
    /// The test the agents are driven through.
    pub test: TestDef,
    /// The `k_BT` values, each in [0, 1000].
    pub kt: Vec<f64>,
    /// The detector's parameters during the sweep (`None`: as trained).
    pub detector: Option<DetectorValidParams>,
}

impl NoiseConfig {
    /// The plan, every name resolved and every value checked (errors name the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<NoisePlan, ExperimentError> {
        let detector = cx.retuned(&self.detector)?;
        let test = cx.test("test", &self.test)?;
        let kt = &self.kt;
        if kt.is_empty() || kt.len() > 64 {
            return cx.bad("kt", "1 to 64 values".into());
        }
        if let Some(k) = kt.iter().find(|k| !(k.is_finite() && **k >= 0.0 && **k <= 1e3)) {
            return cx.bad("kt", format!("each in [0, 1000], got {k}"));
        }
        Ok(NoisePlan { test, kt: kt.clone(), detector })
    }
}
