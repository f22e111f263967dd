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
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::constants`].

use std::fmt::Write as _;
use std::path::Path;

use context_detect::Event;
use plotters::prelude::RGBColor;
use serde_json::{Value, json};

use super::ReadError;
use super::figures::{Panel, delay_panel, draw_sweep, miss_and_alarm_panels};
use super::{DetectionColumns, Findings, RowCells, RowReader, Study, Tally, TrainedAgents, num, rows_of};
use crate::ExperimentError;
use crate::agent::{drive, test_start};
use crate::config::Experiment;
pub use crate::config::study::constants::CONSTANTS;
use crate::config::study::constants::ConstantsPlan;
use crate::jobs::DetectionLog;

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
    pub fn cells(&self) -> RowCells {
        let mut row: RowCells = vec![("parameter".into(), json!(self.parameter)), ("value".into(), num(self.value))];
        row.extend(self.detection.cells("false_alarms"));
        row.extend([
            ("llr_per_step".into(), num(self.llr_per_step)),
            ("cusum_delay".into(), self.cusum_delay.map_or(Value::Null, num)),
            ("lorden_alarms_per_1e4".into(), num(self.lorden_alarms_per_1e4)),
        ]);
        row
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(row: &Value) -> Result<Self, ReadError> {
        let r = RowReader(row);
        Ok(ConstantRow {
            parameter: r.text("parameter")?,
            value: r.f64("value")?,
            detection: DetectionColumns::from_row(row, "false_alarms")?,
            llr_per_step: r.f64("llr_per_step")?,
            cusum_delay: r.opt_f64("cusum_delay")?,
            lorden_alarms_per_1e4: r.f64("lorden_alarms_per_1e4")?,
        })
    }
}

impl Findings for Vec<ConstantRow> {
    fn x(&self) -> &str {
        "parameter"
    }

    fn cells(&self) -> Vec<RowCells> {
        self.iter().map(ConstantRow::cells).collect()
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        rows_of(study)?.iter().map(ConstantRow::from_row).collect()
    }

    fn description(&self) -> &'static str {
        "the detector's constants: each swept on the trained detecting agents (no retraining), the others at the run's values, through one test, frozen; `llr_per_step` the mean per-step log-likelihood ratio between a switch and its detection D, `cusum_delay` CUSUM's h / D, `lorden_alarms_per_1e4` Lorden's bound 10⁴ e^(−h) for exact models"
    }

    /// One figure per swept constant, `study-<constant>.svg`.
    fn report_tail(&self, r: &mut String) {
        for p in CONSTANTS.iter().filter(|p| self.iter().any(|r| r.parameter == **p)) {
            let _ = writeln!(r, "\n![study: {p}](study-{p}.svg)");
        }
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        let rows = self;
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        let (blue, grey) = (crate::kinds::CD_COLOUR, RGBColor(120, 120, 120));
        for p in CONSTANTS {
            let of: Vec<&ConstantRow> = rows.iter().filter(|r| r.parameter == p).collect();
            if of.is_empty() {
                continue;
            }
            let delay = delay_panel(
                of.iter().map(|r| r.detection.delay_median).collect(),
                of.iter().map(|r| r.cusum_delay).collect(),
                of.iter().map(|r| &r.detection),
            );
            let [missed, mut alarms] = miss_and_alarm_panels(of.iter().map(|r| &r.detection), "false alarms");
            if p == "threshold" {
                alarms.lines.push((
                    "Lorden's bound 10⁴ e^(−h), exact models".into(),
                    grey,
                    of.iter().map(|r| Some(r.lorden_alarms_per_1e4).filter(|v| *v >= 1e-3)).collect(),
                ));
            }
            let llr = Panel {
                y: "log-likelihood ratio per step D (nats)".into(),
                lines: vec![("D after a switch".into(), blue, of.iter().map(|r| finite(r.llr_per_step)).collect())],
                ..Panel::default()
            };
            let xs: Vec<f64> = of.iter().map(|r| r.value).collect();
            let note = "Detection figures of the trained detecting agents (all seeds pooled); the other constants at the run's values.";
            draw_sweep(
                dir,
                &format!("study-{p}.svg"),
                &format!("Study — the detector's constants: detection against {p}"),
                note,
                p,
                &xs,
                &[delay, missed, alarms, llr],
            )?;
        }
        Ok(())
    }
}

impl Study for ConstantsPlan {
    const KIND: &'static str = "constants";
    type Outcome = Vec<ConstantRow>;

    fn run(&self, on: &TrainedAgents<'_>) -> Result<Vec<ConstantRow>, ExperimentError> {
        let exp = match self.kt {
            Some(kt) => on.exp.with_kt(kt)?,
            None => on.exp.clone(),
        };
        sweep(&exp, on, self)
    }
}

/// The sweep: each constant's values in turn through the plan's test.
fn sweep(exp: &Experiment, on: &TrainedAgents<'_>, plan: &ConstantsPlan) -> Result<Vec<ConstantRow>, ExperimentError> {
    let t = &plan.test;
    // D at the run's own constants: the threshold sweep's prediction divides by it.
    let (_, run_drift) = run(exp, on, t, exp.detector())?;
    let mut rows = vec![];
    for (parameter, values) in &plan.sweeps {
        let parameter = *parameter;
        for (value, params) in values {
            let value = *value;
            let h = params.threshold();
            let (tally, measured) = run(exp, on, t, params)?;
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
    on: &TrainedAgents<'_>,
    t: &crate::config::TestDef,
    params: &context_detect::DetectorValidParams,
) -> Result<(Tally, f64), ExperimentError> {
    let (mut tally, mut drifts) = (Tally::default(), vec![]);
    for (job, agent) in on.agents.iter().filter(|(j, _)| j.kind.detects()) {
        let agent = agent.with_detector_params(params)?;
        let mut previous = Some(on.record(job).and_then(|r| r.training.last_medium()).unwrap_or(exp.cycle()[0]));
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
