//! The noise study: every medium's Brownian `k_BT` set to each value of `kt` in turn
//! (docs/physics.md §6: thermal forces on the fluid spheres, athermal dry contact), the agents
//! driven through one test. Per value: the detecting agents' detection delays, missed switches,
//! false alarms per 10⁴ stationary steps and contexts opened, and every kind's mean reward per
//! step.

use serde_json::Value;

use super::{Cells, DetectionColumns, Tally, json_f64, num, record_of};
use crate::ExperimentError;
use crate::agent::{Agent, trace};
use crate::config::Experiment;
use crate::jobs::{AgentKind, Job, JobResult};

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
    pub fn cells(&self) -> Cells {
        let mut row: Cells = vec![("kt".into(), num(self.kt))];
        row.extend(self.detection.cells("false_alarms"));
        for (k, v) in &self.reward_per_step {
            row.push((format!("reward_per_step_{k}"), num(*v)));
        }
        row
    }

    /// Read back from a row object of `summary.json`, the kinds named in `columns`.
    pub fn from_row(row: &Value, columns: &[String]) -> Self {
        let reward_per_step = columns
            .iter()
            .filter_map(|c| c.strip_prefix("reward_per_step_").map(|k| (k.to_string(), json_f64(&row[c]))))
            .collect();
        NoiseRow {
            kt: json_f64(&row["kt"]),
            detection: DetectionColumns::from_row(row, "false_alarms"),
            reward_per_step,
        }
    }
}

/// The sweep: each `kt` through test `test`.
pub fn sweep(
    exp: &Experiment,
    agents: &[(Job, Agent)],
    results: &[JobResult],
    test: &str,
    kts: &[f64],
) -> Result<Vec<NoiseRow>, ExperimentError> {
    let mut rows = vec![];
    for &kt in kts {
        let noisy = exp.with_kt(kt);
        let t = noisy.tests().iter().find(|t| t.name == test).expect("checked by StudyConfig::check").clone();
        let steps = t.steps;
        let mut tally = Tally::default();
        let mut reward: Vec<(String, Vec<f64>)> = AgentKind::all(exp).iter().map(|k| (k.name(), vec![])).collect();
        for (job, agent) in agents {
            // As in the tests: the last training medium counts as the one before step 0.
            let last = record_of(results, job).and_then(|r| r.training.last_medium()).unwrap_or(exp.cycle()[0]);
            let tr = trace(agent, last, &t, &noisy)?;
            let per_step = tr.displacement.last().copied().unwrap_or(0.0) as f64 / steps as f64;
            if let Some(r) = reward.iter_mut().find(|r| r.0 == job.kind.name()) {
                r.1.push(per_step);
            }
            if job.kind == AgentKind::ContextDetecting {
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
