//! `[study] kind = "adaptation"`: what the never-seen-medium study reads
//! ([`AdaptationConfig`]) and what it resolves to ([`AdaptationPlan`]). This file is the
//! study's schema: it is compiled into the configuration's layer ([`crate::config::study`]),
//! below the checked experiment that holds its plan, and sits in the study's folder beside what
//! the study does with it ([`crate::studies::adaptation`]).

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::TestDef;
use crate::config::study::Checking;
use crate::kinds::AgentKind;
use crate::text::abbreviated;
use crate::world::MediumIx;

/// `[study] kind = "adaptation"`: a medium never seen in training, frozen and learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptationConfig {
    /// The cases: a medium's tests and its reference specialist.
    pub cases: Vec<AdaptationCase>,
    /// Steps of the window of the displacement rate (default 500).
    #[serde(default = "default_window")]
    pub window: u64,
    /// Recovered: the windowed rate reaches this fraction of the reference rate (default 0.9).
    #[serde(default = "default_fraction")]
    pub fraction: f64,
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
    /// medium of the cycle or of `training.specialists`). Left out with `medium`, the case has
    /// no reference and no recovery step (a schedule that switches: its rows count detections).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// The medium the reference is driven in (the one the robot ends up in).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium: Option<String>,
}

/// `kind = "adaptation"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationPlan {
    /// The cases.
    pub cases: Vec<AdaptationCasePlan>,
    /// Steps of the window of the displacement rate.
    pub window: u64,
    /// Recovered: the windowed rate reaches this fraction of the reference rate.
    pub fraction: f64,
}

/// One `[[study.cases]]`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationCasePlan {
    /// Its tests, in order (frozen first, then learning).
    pub tests: Vec<TestDef>,
    /// The reference: the specialist (of a medium that has one) and the medium it is driven in
    /// (`None`: no reference, no recovery step).
    pub reference: Option<(AgentKind, MediumIx)>,
}

impl AdaptationConfig {
    /// The plan, every test and reference resolved (errors name the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<AdaptationPlan, ExperimentError> {
        let AdaptationConfig { cases, window, fraction } = self;
        if cases.is_empty() || cases.len() > 64 {
            return cx.bad("cases", "1 to 64 cases".into());
        }
        if *window == 0 || *window > 1_000_000 {
            return cx.bad("window", format!("must be in 1..=1000000, got {window}"));
        }
        if !(fraction.is_finite() && *fraction > 0.0 && *fraction <= 10.0) {
            return cx.bad("fraction", format!("must be in (0, 10], got {fraction}"));
        }
        let plans = cases.iter().enumerate().map(|(i, c)| c.check(cx, i)).collect::<Result<_, _>>()?;
        Ok(AdaptationPlan { cases: plans, window: *window, fraction: *fraction })
    }
}

impl AdaptationCase {
    /// Case `i`, checked.
    fn check(&self, cx: &Checking<'_>, i: usize) -> Result<AdaptationCasePlan, ExperimentError> {
        if self.tests.is_empty() {
            return cx.bad(&format!("cases[{i}].tests"), "at least one test".into());
        }
        let tests = self
            .tests
            .iter()
            .enumerate()
            .map(|(k, t)| cx.test(&format!("cases[{i}].tests[{k}]"), t))
            .collect::<Result<Vec<_>, _>>()?;
        let reference = match (&self.reference, &self.medium) {
            (None, None) => None,
            (Some(reference), Some(m)) => {
                let specialised = cx.exp.training_media().iter().chain(cx.exp.other_specialists());
                if !specialised.map(|&m| &cx.exp.media()[m].name).any(|m| m == reference) {
                    let why = format!(
                        "`{}` has no specialist (a medium of training.cycle or training.specialists)",
                        abbreviated(reference)
                    );
                    return cx.bad(&format!("cases[{i}].reference"), why);
                }
                let specialist = AgentKind::Specialist(reference.clone());
                Some((specialist, cx.medium(&format!("cases[{i}].medium"), m)?))
            }
            (Some(_), None) | (None, Some(_)) => {
                return cx.bad(&format!("cases[{i}]"), "`reference` and `medium` come together".into());
            }
        };
        Ok(AdaptationCasePlan { tests, reference })
    }
}
