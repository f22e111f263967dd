//! `[study] kind = "crossing"`: what the crossing study reads ([`CrossingConfig`]) and what it
//! resolves to ([`CrossingPlan`]). This file is the study's schema: it is compiled into the
//! configuration's layer ([`crate::config::study`]), below the checked experiment that holds its
//! plan, and sits in the study's folder beside what the study does with it
//! ([`crate::studies::crossing`]).

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::TestDef;
use crate::config::study::Checking;

/// `[study] kind = "crossing"`: tests through interface media.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossingConfig {
    /// Names of `[[evaluation.tests]]` (each through an interface medium).
    pub tests: Vec<String>,
}

/// `kind = "crossing"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossingPlan {
    /// The tests through interface media.
    pub tests: Vec<TestDef>,
}

impl CrossingConfig {
    /// The plan, every test found (errors name the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<CrossingPlan, ExperimentError> {
        if self.tests.is_empty() {
            return cx.bad("tests", "at least one test".into());
        }
        let tests = self
            .tests
            .iter()
            .enumerate()
            .map(|(i, t)| cx.test(&format!("tests[{i}]"), t))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CrossingPlan { tests })
    }
}
