//! `[study] kind = "heldout"`: what the held-out benchmark reads ([`HeldoutConfig`]) and what it
//! resolves to ([`HeldoutPlan`]). This file is the study's schema: it is compiled into the
//! configuration's layer ([`crate::config::study`]), below the checked experiment that holds its
//! plan, and sits in the study's folder beside what the study does with it
//! ([`crate::studies::heldout`]).

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::TestDef;
use crate::config::study::Checking;
use crate::kinds::AgentKind;
use crate::world::Schedule;

/// Most random starts per seed and condition.
pub const MAX_STARTS: u64 = 1000;

/// `[study] kind = "heldout"`: pre-registered conditions, random starts, declared claims.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeldoutConfig {
    /// Random starts per seed and condition (initial arm lengths drawn uniformly in
    /// `[L_min, L_max]`, noise streams, and for a course its distance to the line).
    pub starts: u64,
    /// The seed of the starts' streams.
    pub seed: u64,
    /// The family's level (default 0.05): a claim holds when its Holm-adjusted p is below it.
    #[serde(default = "default_level")]
    pub level: f64,
    /// The conditions, in order.
    pub conditions: Vec<ConditionConfig>,
    /// The claims, the family Holm's correction runs over.
    pub claims: Vec<ClaimConfig>,
    /// The kinds driven (default: every kind of the run); every kind a claim names must be
    /// among them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinds: Option<Vec<String>>,
}

fn default_level() -> f64 {
    0.05
}

/// `[[study.conditions]]`: a test of `[[evaluation.tests]]`, and for a course through one
/// interface line the distance its front sphere starts before the line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionConfig {
    /// The test's name.
    pub test: String,
    /// `[lo, hi]`: the front sphere starts a distance drawn uniformly in it before the line
    /// (only for a test in one interface medium with one boundary).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<[f64; 2]>,
}

/// What a claim compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// The centroid's displacement over the test, less what a background flow carried it.
    Displacement,
    /// Per-medium efficiency: each contact class's displacement over its steps at the rate of
    /// that class's specialist, averaged over the classes met.
    Efficiency,
}

impl Measure {
    /// Its name in files.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Displacement => "displacement",
            Measure::Efficiency => "efficiency",
        }
    }
}

/// How a claim reads the conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Over {
    /// In every condition: an intersection–union test, whose p is the largest of the
    /// conditions' (the claim holds only if it holds in each).
    Every,
    /// On each seed's mean over the conditions.
    Pooled,
}

/// The test a claim names (`test`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestName {
    /// [`ClaimTest::Noninferior`], with `margin`.
    Noninferior,
    /// [`ClaimTest::Ahead`].
    Ahead,
}

/// The form of a claim about `a − b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClaimTest {
    /// `a` is not worse than `b` by more than `margin` of `b`'s mean: the one-sided signed-rank
    /// test of `a_i − b_i + margin·|mean b|` > 0.
    Noninferior {
        /// The margin, a fraction of `|mean b|` (0.05: −5 %).
        margin: f64,
    },
    /// `a` is ahead of `b`: the one-sided signed-rank test of `a_i − b_i` > 0.
    Ahead,
}

/// `[[study.claims]]`: one pre-registered claim.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimConfig {
    /// Its name in the table.
    pub name: String,
    /// The kind claimed for.
    pub a: String,
    /// The kind it is compared with.
    pub b: String,
    /// What is compared.
    pub measure: Measure,
    /// Over which conditions.
    pub over: Over,
    /// The test.
    pub test: TestName,
    /// The non-inferiority margin, a fraction of `|mean b|` (only with `noninferior`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
}

/// One condition, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// The test.
    pub test: TestDef,
    /// `(line, lo, hi)`: the front sphere starts at `line − U[lo, hi]`.
    pub distance: Option<(f64, f64, f64)>,
}

/// One claim, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Its name.
    pub name: String,
    /// The kind claimed for.
    pub a: AgentKind,
    /// The kind compared with.
    pub b: AgentKind,
    /// What is compared.
    pub measure: Measure,
    /// Over which conditions.
    pub over: Over,
    /// The test.
    pub test: ClaimTest,
}

/// `kind = "heldout"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldoutPlan {
    /// Random starts per seed and condition.
    pub starts: u64,
    /// The starts' seed.
    pub seed: u64,
    /// The family's level.
    pub level: f64,
    /// The conditions.
    pub conditions: Vec<Condition>,
    /// The claims.
    pub claims: Vec<Claim>,
    /// The kinds driven (`None`: every kind).
    pub kinds: Option<Vec<AgentKind>>,
}

impl HeldoutConfig {
    /// The plan: every test and kind found, the sizes bounded, a distance only where a line is
    /// (errors name the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<HeldoutPlan, ExperimentError> {
        if !(1..=MAX_STARTS).contains(&self.starts) {
            return cx.bad("starts", format!("between 1 and {MAX_STARTS}, got {}", self.starts));
        }
        if !(self.level > 0.0 && self.level < 1.0) {
            return cx.bad("level", format!("in (0, 1), got {}", self.level));
        }
        if self.conditions.is_empty() {
            return cx.bad("conditions", "at least one condition".into());
        }
        if self.claims.is_empty() {
            return cx.bad("claims", "at least one claim".into());
        }
        let conditions =
            self.conditions.iter().enumerate().map(|(i, c)| c.check(cx, i)).collect::<Result<Vec<_>, _>>()?;
        let all = AgentKind::all(cx.exp);
        let in_run = |key: String, name: &str| -> Result<AgentKind, ExperimentError> {
            AgentKind::from_name(name)
                .filter(|k| all.contains(k))
                .map_or_else(|| cx.bad(&key, format!("no kind `{name}` in this run")), Ok)
        };
        let driven = match &self.kinds {
            None => None,
            Some(names) => Some(
                names
                    .iter()
                    .enumerate()
                    .map(|(i, n)| in_run(format!("kinds[{i}]"), n))
                    .collect::<Result<Vec<_>, _>>()?,
            ),
        };
        let kind = |key: String, name: &str| -> Result<AgentKind, ExperimentError> {
            let k = in_run(key.clone(), name)?;
            match &driven {
                Some(d) if !d.contains(&k) => cx.bad(&key, format!("`{name}` is not among `study.kinds`")),
                _ => Ok(k),
            }
        };
        let claims = self
            .claims
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let margin_key = format!("claims[{i}].margin");
                let test = match (c.test, c.margin) {
                    (TestName::Noninferior, Some(m)) if (0.0..1.0).contains(&m) => ClaimTest::Noninferior { margin: m },
                    (TestName::Noninferior, Some(m)) => return cx.bad(&margin_key, format!("in [0, 1), got {m}")),
                    (TestName::Noninferior, None) => return cx.bad(&margin_key, "a margin for `noninferior`".into()),
                    (TestName::Ahead, None) => ClaimTest::Ahead,
                    (TestName::Ahead, Some(_)) => return cx.bad(&margin_key, "no margin for `ahead`".into()),
                };
                let (a, b) = (kind(format!("claims[{i}].a"), &c.a)?, kind(format!("claims[{i}].b"), &c.b)?);
                if a == b {
                    return cx.bad(&format!("claims[{i}].b"), "a kind other than `a`".into());
                }
                Ok(Claim { name: c.name.clone(), a, b, measure: c.measure, over: c.over, test })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(HeldoutPlan { starts: self.starts, seed: self.seed, level: self.level, conditions, claims, kinds: driven })
    }
}

impl ConditionConfig {
    fn check(&self, cx: &Checking<'_>, i: usize) -> Result<Condition, ExperimentError> {
        let test = cx.test(&format!("conditions[{i}].test"), &self.test)?;
        let Some([lo, hi]) = self.distance else { return Ok(Condition { test, distance: None }) };
        let key = format!("conditions[{i}].distance");
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi) {
            return cx.bad(&key, format!("0 ≤ lo ≤ hi, got [{lo}, {hi}]"));
        }
        let line = match &test.schedule {
            Schedule::Fixed { medium } => match &cx.exp.media()[*medium].medium {
                microbot_physics::Medium::Interface { boundaries, .. } if boundaries.len() == 1 => Some(boundaries[0]),
                _ => None,
            },
            _ => None,
        };
        let Some(line) = line else {
            return cx.bad(&key, format!("test `{}` is not one interface medium with one line", test.name));
        };
        Ok(Condition { test, distance: Some((line, lo, hi)) })
    }
}
