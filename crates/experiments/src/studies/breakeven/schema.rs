//! `[study] kind = "breakeven"`: what the break-even map reads ([`BreakevenConfig`]) and what it
//! resolves to ([`BreakevenPlan`]). This file is the study's schema: it is compiled into the
//! configuration's layer ([`crate::config::study`]), below the checked experiment that holds its
//! plan, and sits in the study's folder beside what the study does with it
//! ([`crate::studies::breakeven`]).

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::study::Checking;
use crate::kinds::AgentKind;
use crate::text::abbreviated;
use crate::world::MediumIx;

/// `[study] kind = "breakeven"`: random two-medium schedules over a grid of the second
/// medium's share and the mean segment length, every kind driven frozen; the detecting agent
/// against each other kind, paired over seeds, per cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BreakevenConfig {
    /// The two media, the share swept being the second's (default: the training cycle's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub media: Vec<String>,
    /// Shares of the second medium in (0, 1), the map's rows.
    pub share: Vec<f64>,
    /// Mean segment lengths in steps (the mean of the two media's), the map's columns.
    pub segment_steps: Vec<u64>,
    /// Random schedules per cell (default 10).
    #[serde(default = "default_schedules")]
    pub schedules: u64,
    /// Steps of each schedule (default 5000).
    #[serde(default = "default_map_steps")]
    pub steps: u64,
    /// Seed of the schedules' segment lengths (default 1).
    #[serde(default = "default_map_seed")]
    pub seed: u64,
    /// Every medium's Brownian `k_BT` during the map (default: the media as configured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
    /// The detecting kind whose map it is, against every other kind (`cd`, the default, or
    /// `adaptive`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detecting: Option<String>,
}

fn default_schedules() -> u64 {
    10
}
fn default_map_steps() -> u64 {
    5000
}
fn default_map_seed() -> u64 {
    1
}

/// `kind = "breakeven"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct BreakevenPlan {
    /// The two media; the share is the second's.
    pub media: [MediumIx; 2],
    /// Shares of the second medium, each in (0, 1).
    pub share: Vec<f64>,
    /// Mean segment lengths (steps), each ≥ 1.
    pub segment_steps: Vec<u64>,
    /// Random schedules per cell.
    pub schedules: u64,
    /// Steps of each schedule.
    pub steps: u64,
    /// Seed of the schedules.
    pub seed: u64,
    /// Every medium's `k_BT` during the map (`None`: as configured).
    pub kt: Option<f64>,
    /// The detecting kind compared with every other (`cd` or `adaptive`).
    pub detecting: AgentKind,
}

impl BreakevenConfig {
    /// The plan: the detecting kind and the two media resolved, the grid checked (errors name
    /// the `study.` key).
    pub(crate) fn check(&self, cx: &Checking<'_>) -> Result<BreakevenPlan, ExperimentError> {
        let BreakevenConfig { media: _, share, segment_steps, schedules, steps, seed, kt, detecting: _ } = self;
        let detecting = self.detecting_kind(cx)?;
        let media = self.two_media(cx)?;
        if share.is_empty() || share.len() > 64 {
            return cx.bad("share", "1 to 64 values".into());
        }
        if let Some(p) = share.iter().find(|p| !(p.is_finite() && **p > 0.0 && **p < 1.0)) {
            return cx.bad("share", format!("each in (0, 1), got {p}"));
        }
        if segment_steps.is_empty() || segment_steps.len() > 64 {
            return cx.bad("segment_steps", "1 to 64 values".into());
        }
        if let Some(l) = segment_steps.iter().find(|l| **l == 0 || **l > 1_000_000) {
            return cx.bad("segment_steps", format!("each in 1..=1000000, got {l}"));
        }
        if *schedules == 0 || *schedules > 1000 {
            return cx.bad("schedules", format!("must be in 1..=1000, got {schedules}"));
        }
        if *steps == 0 || *steps > 10_000_000 {
            return cx.bad("steps", format!("must be in 1..=10000000, got {steps}"));
        }
        if let Some(k) = kt.filter(|k| !(k.is_finite() && *k >= 0.0 && *k <= 1e3)) {
            return cx.bad("kt", format!("must be in [0, 1000], got {k}"));
        }
        Ok(BreakevenPlan {
            media,
            share: share.clone(),
            segment_steps: segment_steps.clone(),
            schedules: *schedules,
            steps: *steps,
            seed: *seed,
            kt: *kt,
            detecting,
        })
    }

    /// A detecting kind this run trains (`cd` by default).
    fn detecting_kind(&self, cx: &Checking<'_>) -> Result<AgentKind, ExperimentError> {
        match self.detecting.as_deref().map(AgentKind::from_name) {
            None => Ok(AgentKind::ContextDetecting),
            Some(Some(kind)) if kind.detects() && AgentKind::all(cx.exp).contains(&kind) => Ok(kind),
            Some(_) => {
                let name = self.detecting.as_deref().unwrap_or_default();
                let why = format!(
                    "`{}` is not a detecting kind of this run (cd; adaptive with [detection.adaptive])",
                    abbreviated(name)
                );
                cx.bad("detecting", why)
            }
        }
    }

    /// The two different media of the map (the training cycle's by default).
    fn two_media(&self, cx: &Checking<'_>) -> Result<[MediumIx; 2], ExperimentError> {
        let names: Vec<String> = if self.media.is_empty() {
            cx.exp.cycle().iter().map(|&m| cx.exp.media()[m].name.clone()).collect()
        } else {
            self.media.clone()
        };
        let mut ix = vec![];
        for (i, n) in names.iter().enumerate() {
            let m = cx.medium(&format!("media[{i}]"), n)?;
            if !ix.contains(&m) {
                ix.push(m);
            }
        }
        let [a, b] = ix[..] else {
            return cx.bad("media", format!("two different media, got {}", ix.len()));
        };
        Ok([a, b])
    }
}
