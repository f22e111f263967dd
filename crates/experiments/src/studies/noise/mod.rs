//! The noise study: every medium's Brownian `k_BT` set to each value of `kt` in turn
//! (docs/physics.md §6: thermal forces on the fluid spheres, athermal dry contact), the agents
//! driven through one test. Per value: the detecting agents' detection delays, missed switches,
//! false alarms per 10⁴ stationary steps and contexts opened, and every kind's mean reward per
//! step.
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::noise`].

use std::path::Path;

use context_detect::DetectorValidParams;
use plotters::prelude::RGBColor;
use serde_json::Value;

use super::ReadError;
use super::figures::{Panel, draw_sweep, miss_and_alarm_panels};
use super::{DetectionColumns, Findings, RowCells, RowReader, Study, Tally, TrainedAgents, columns_in, num, rows_of};
use crate::ExperimentError;
use crate::agent::trace;
use crate::config::study::noise::NoisePlan;
use crate::jobs::AgentKind;

/// One swept `k_BT`.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseRow {
    /// `k_BT`, scaled units.
    pub kt: f64,
    /// The detecting agents' detection figures.
    pub detection: DetectionColumns,
    /// Mean reward per step of each agent kind (name, value), in `AgentKind::all` order.
    pub reward_per_step: Vec<(String, f64)>,
}

impl NoiseRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> RowCells {
        let mut row: RowCells = vec![("kt".into(), num(self.kt))];
        row.extend(self.detection.cells("false_alarms"));
        for (k, v) in &self.reward_per_step {
            row.push((format!("reward_per_step_{k}"), num(*v)));
        }
        row
    }

    /// Read back from a row object of `summary.json`, the kinds named in `columns`.
    pub fn from_row(row: &Value, columns: &[String]) -> Result<Self, ReadError> {
        let row = RowReader(row);
        let reward_per_step = columns
            .iter()
            .filter_map(|c| c.strip_prefix("reward_per_step_").map(|k| Ok((k.to_string(), row.f64(c)?))))
            .collect::<Result<_, ReadError>>()?;
        Ok(NoiseRow {
            kt: row.f64("kt")?,
            detection: DetectionColumns::from_row(row.0, "false_alarms")?,
            reward_per_step,
        })
    }
}

impl Findings for Vec<NoiseRow> {
    fn x(&self) -> &str {
        "kt"
    }

    fn cells(&self) -> Vec<RowCells> {
        self.iter().map(NoiseRow::cells).collect()
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        let columns = columns_in(study)?;
        rows_of(study)?.iter().map(|r| NoiseRow::from_row(r, &columns)).collect()
    }

    fn description(&self) -> &'static str {
        "Brownian noise: every medium's k_BT swept during one test, on agents trained in the media of `config.toml`, whose `kt` is their training noise"
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        let rows = self;
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        let (blue, grey) = (crate::kinds::CD_COLOUR, RGBColor(120, 120, 120));
        let d = |f: fn(&DetectionColumns) -> Option<f64>| rows.iter().map(|r| f(&r.detection)).collect();
        let kinds: Vec<&str> =
            rows.first().map_or(vec![], |r| r.reward_per_step.iter().map(|(k, _)| k.as_str()).collect());
        let media: Vec<&str> = kinds.iter().filter_map(|k| k.strip_suffix("_specialist")).collect();
        let rewards = kinds
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let words = crate::jobs::AgentKind::from_name(k).map_or(k.to_string(), |k| k.legend());
                let values = rows.iter().map(|r| r.reward_per_step.get(i).and_then(|v| finite(v.1))).collect();
                (words, crate::kinds::colour_of(k, &media), values)
            })
            .collect();
        let delay = Panel {
            y: "detection delay (action steps)".into(),
            lines: vec![
                ("median delay".into(), blue, d(|c| c.delay_median)),
                ("longest delay".into(), grey, d(|c| c.delay_max)),
            ],
            integer: true,
            marks: super::figures::detected_marks(rows.iter().map(|r| &r.detection)),
            ..Panel::default()
        };
        let [missed, alarms] = miss_and_alarm_panels(rows.iter().map(|r| &r.detection), "false alarms");
        let reward = Panel { y: "reward per step (L)".into(), lines: rewards, ..Panel::default() };
        let panels = vec![delay, missed, alarms, reward];
        let xs: Vec<f64> = rows.iter().map(|r| r.kt).collect();
        let note = "Detection figures of the detecting agents (all seeds pooled); reward per step: mean over seeds and test steps.";
        draw_sweep(
            dir,
            "study.svg",
            "Study — thermal noise: detection and locomotion against k_BT",
            note,
            "k_BT",
            &xs,
            &panels,
        )
    }
}

impl Study for NoisePlan {
    const KIND: &'static str = "noise";
    type Outcome = Vec<NoiseRow>;

    fn detector(&self) -> Option<&DetectorValidParams> {
        self.detector.as_ref()
    }

    fn run(&self, on: &TrainedAgents<'_>) -> Result<Vec<NoiseRow>, ExperimentError> {
        sweep(on, &self.test, &self.kt)
    }
}

/// The sweep: each `kt` through test `t`.
fn sweep(on: &TrainedAgents<'_>, t: &crate::config::TestDef, kts: &[f64]) -> Result<Vec<NoiseRow>, ExperimentError> {
    let exp = on.exp;
    let mut rows = vec![];
    for &kt in kts {
        let noisy = exp.with_kt(kt)?;
        let steps = t.steps;
        let mut tally = Tally::default();
        let mut reward: Vec<(String, Vec<f64>)> = AgentKind::all(exp).iter().map(|k| (k.name(), vec![])).collect();
        for (job, agent) in &on.agents {
            // As in the tests: the last training medium counts as the one before step 0.
            let last = on.record(job).and_then(|r| r.training.last_medium()).unwrap_or(exp.cycle()[0]);
            let tr = trace(agent, last, t, &noisy)?;
            let per_step = tr.displacement.last().copied().unwrap_or(0.0) as f64 / steps as f64;
            if let Some(r) = reward.iter_mut().find(|r| r.0 == job.kind.name()) {
                r.1.push(per_step);
            }
            if job.kind.detects() {
                tally.add_log(&tr.detection, steps);
            }
        }
        let (switches, missed, alarms) = (tally.switches, tally.missed, tally.alarms);
        tracing::info!(kt, switches, missed, alarms, "noise study");
        rows.push(NoiseRow {
            kt,
            detection: tally.columns(),
            reward_per_step: reward
                .into_iter()
                .map(|(k, v)| (k, v.iter().sum::<f64>() / v.len().max(1) as f64))
                .collect(),
        });
    }
    Ok(rows)
}
