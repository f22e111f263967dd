//! `[study] kind = "similar"`: what the similar-media study reads ([`SimilarConfig`]) and what
//! it resolves to ([`SimilarPlan`]). This file is the study's schema: it is compiled into the
//! configuration's layer ([`crate::config::study`]), below the checked experiment that holds its
//! plan, and sits in the study's folder beside what the study does with it
//! ([`crate::studies::similar`]).

use context_detect::DetectorValidParams;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::study::{Checking, DetectorOverrides};
use crate::world::MediumIx;

/// `[study] kind = "similar"`: one switch from `base` to each variant medium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimilarConfig {
    /// The medium the agents start in (a training medium).
    pub base: String,
    /// The variant media, in sweep order.
    pub variants: Vec<String>,
    /// What the x axis shows for each variant (e.g. its friction share).
    pub parameter: Vec<f64>,
    /// The parameter's name on the axis.
    pub parameter_name: String,
    /// Steps in `base` before the switch.
    pub before: u64,
    /// Steps in the variant after it.
    pub after: u64,
    /// Initial states per detecting agent.
    pub repeats: u64,
    /// The detector's constants during the sweep, laid over the trained ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detector: Option<DetectorOverrides>,
}

/// `kind = "similar"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct SimilarPlan {
    /// The medium the agents start in.
    pub base: MediumIx,
    /// The variant media, each with its parameter, in sweep order.
    pub variants: Vec<(MediumIx, f64)>,
    /// The parameter's name on the axis.
    pub parameter_name: String,
    /// Steps before the switch.
    pub before: u64,
    /// Steps after it.
    pub after: u64,
    /// Initial states per detecting agent.
    pub repeats: u64,
    /// The detector's parameters during the sweep (`None`: as trained).
    pub detector: Option<DetectorValidParams>,
}

impl SimilarConfig {
    /// The plan, every name resolved and every value checked (errors name the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<SimilarPlan, ExperimentError> {
        let SimilarConfig { base, variants, parameter, parameter_name, before, after, repeats, detector } = self;
        let detector = cx.retuned(detector)?;
        let base = cx.medium("base", base)?;
        if variants.is_empty() || variants.len() > 64 || parameter.len() != variants.len() {
            return cx.bad("variants", "1 to 64 media, and one `parameter` value each".into());
        }
        let variants = variants
            .iter()
            .zip(parameter)
            .enumerate()
            .map(|(i, (v, &p))| Ok((cx.medium(&format!("variants[{i}]"), v)?, p)))
            .collect::<Result<Vec<_>, ExperimentError>>()?;
        if *before == 0 || *after == 0 || before + after > 1_000_000 {
            return cx.bad("before", "before, after ≥ 1 and before + after ≤ 10⁶".into());
        }
        if *repeats == 0 || *repeats > 1000 {
            return cx.bad("repeats", format!("must be in 1..=1000, got {repeats}"));
        }
        Ok(SimilarPlan {
            base,
            variants,
            parameter_name: parameter_name.clone(),
            before: *before,
            after: *after,
            repeats: *repeats,
            detector,
        })
    }
}
