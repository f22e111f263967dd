//! The detector's constants measured: the trained detecting agents (no retraining) driven
//! through one test, frozen, with one detector constant changed at a time — the threshold `h`,
//! the new-context sensitivity `κ`, the variance floor `ε` and the trust gate `min_samples` —
//! the others at the run's values. Per value: the detection figures of [`Tally`] (delay, missed
//! switches, false alarms per 10⁴ stationary steps, contexts opened), the mean per-step
//! log-likelihood ratio the detector accumulated between a true switch and its detection,
//! `D = ⟨max(ℓ_new, max_k ℓ_k) − ℓ_c⟩` (for the threshold sweep, `D` at the run's own constants:
//! the statistic's increments do not depend on `h`), and CUSUM's two predictions for exact
//! models:
//!
//! ```text
//!     delay ≈ h / D                         (Page: the statistic drifts by D per step)
//!     false alarms per 10⁴ steps ≤ 10⁴ e^{−h}    (Lorden: average run length ≥ e^h)
//! ```
//!
//! The partial models are not exact, so a measured rate above Lorden's bound is a measurement of
//! how far they are from it, not an error.

use context_detect::Event;
use serde_json::{Value, json};

use super::{Cells, DetectionColumns, Tally, json_f64, num, record_of};
use crate::ExperimentError;
use crate::agent::{Agent, drive, test_start};
use crate::config::{Experiment, TestDetector};
use crate::jobs::{AgentKind, DetectionLog, Job, JobResult};

/// The constants the study can sweep, by their `[detection.detector]` key.
pub const CONSTANTS: [&str; 4] = ["threshold", "kappa", "variance_epsilon", "min_samples"];

/// One value of one constant.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantRow {
    /// The constant's key (`threshold`, `kappa`, `variance_epsilon`, `min_samples`).
    pub parameter: String,
    /// Its value.
    pub value: f64,
    /// The detecting agents' detection figures.
    pub detection: DetectionColumns,
    /// Mean per-step log-likelihood ratio between a switch and its detection, `D`.
    pub llr_per_step: f64,
    /// CUSUM's delay `h / D` (`None` for `D ≤ 0`).
    pub cusum_delay: Option<f64>,
    /// Lorden's bound on false alarms per 10⁴ steps, `10⁴ e^{−h}`.
    pub lorden_alarms_per_1e4: f64,
}

impl ConstantRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> Cells {
        let mut row: Cells = vec![("parameter".into(), json!(self.parameter)), ("value".into(), num(self.value))];
        row.extend(self.detection.cells("false_alarms"));
        row.extend([
            ("llr_per_step".into(), num(self.llr_per_step)),
            ("cusum_delay".into(), self.cusum_delay.map_or(Value::Null, num)),
            ("lorden_alarms_per_1e4".into(), num(self.lorden_alarms_per_1e4)),
        ]);
        row
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(row: &Value) -> Self {
        ConstantRow {
            parameter: row["parameter"].as_str().unwrap_or_default().to_string(),
            value: json_f64(&row["value"]),
            detection: DetectionColumns::from_row(row, "false_alarms"),
            llr_per_step: json_f64(&row["llr_per_step"]),
            cusum_delay: row["cusum_delay"].as_f64(),
            lorden_alarms_per_1e4: json_f64(&row["lorden_alarms_per_1e4"]),
        }
    }
}

/// The sweep: each `(parameter, values)` in turn through test `test`.
pub fn sweep(
    exp: &Experiment,
    agents: &[(Job, Agent)],
    results: &[JobResult],
    test: &str,
    sweeps: &[(&str, &[f64])],
) -> Result<Vec<ConstantRow>, ExperimentError> {
    let t = exp.tests().iter().find(|t| t.name == test).expect("checked by StudyConfig::check");
    // D at the run's own constants: the threshold sweep's prediction divides by it.
    let (_, run_drift) = run(exp, agents, results, t, exp.detector())?;
    let mut rows = vec![];
    for &(parameter, values) in sweeps {
        for &value in values {
            let params = TestDetector::one(parameter, value)
                .expect("checked by StudyConfig::check")
                .over(exp.detector().params())
                .check()?;
            let h = params.threshold();
            let (tally, measured) = run(exp, agents, results, t, &params)?;
            // The statistic's increments do not depend on h, so neither does D; measured before a
            // detection at a small h it would keep only the steps too weak to trigger one.
            let drift = if parameter == "threshold" { run_drift } else { measured };
            tracing::info!(parameter, value, drift, missed = tally.missed, alarms = tally.alarms, "constants study");
            rows.push(ConstantRow {
                parameter: parameter.into(),
                value,
                detection: tally.columns(),
                llr_per_step: drift,
                cusum_delay: (drift > 0.0).then(|| h / drift),
                lorden_alarms_per_1e4: 1e4 * (-h).exp(),
            });
        }
    }
    Ok(rows)
}

/// The detecting agents through test `t` with detector parameters `params`: their tally and the
/// mean per-step log-likelihood ratio between each true switch and its detection.
fn run(
    exp: &Experiment,
    agents: &[(Job, Agent)],
    results: &[JobResult],
    t: &crate::config::TestDef,
    params: &context_detect::DetectorValidParams,
) -> Result<(Tally, f64), ExperimentError> {
    let (mut tally, mut drifts) = (Tally::default(), vec![]);
    for (job, agent) in agents.iter().filter(|(j, _)| j.kind == AgentKind::ContextDetecting) {
        let agent = agent.with_detector_params(params)?;
        let mut previous =
            Some(record_of(results, job).and_then(|r| r.training.last_medium()).unwrap_or(exp.cycle()[0]));
        let mut log = DetectionLog::default();
        let (mut open_switch, mut llr_sum, mut llr_n) = (false, 0.0, 0u64);
        drive(&agent, t.schedule.clone(), t.steps, exp, test_start(exp), |step, d| {
            let switched = previous.is_some_and(|p| p != d.medium);
            log.record(step, d.medium, &mut previous, d.event);
            open_switch |= switched;
            if d.event != Event::Stay {
                open_switch = false;
            } else if open_switch && let Some((new, known)) = d.llr {
                llr_sum += new.max(known);
                llr_n += 1;
            }
        })?;
        tally.add_log(&log, t.steps);
        if llr_n > 0 {
            drifts.push(llr_sum / llr_n as f64);
        }
    }
    Ok((tally, drifts.iter().sum::<f64>() / drifts.len().max(1) as f64))
}
