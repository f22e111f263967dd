//! The similar-environments study: from `base`, a single switch to each medium of `variants`
//! (e.g. a lubricated substrate with a vanishing friction share), `before` + `after` steps,
//! `repeats` initial states per detecting agent. Per variant: delay, missed, false alarms before
//! the switch (the detector's first switch back to the base medium's own context — the agent
//! starts in its last training context — is not one), and the measured distance — the mean
//! per-step log-likelihood ratio the detector accumulates after the switch,
//! `D = ⟨max(ℓ_new, max_k ℓ_k) − ℓ_c⟩` — with the CUSUM prediction `h / D` (Page: the statistic
//! drifts by `D` per step and alarms at `h`).

use context_detect::Event;
use serde_json::{Value, json};

use super::{Cells, DetectionColumns, Tally, json_f64, num, record_of};
use crate::ExperimentError;
use crate::agent::{Agent, drive};
use crate::config::Experiment;
use crate::jobs::{AgentKind, Job, JobResult};
use crate::seeds::{self, Stream};
use crate::world::{MediumIx, Schedule};

/// One variant medium.
#[derive(Debug, Clone, PartialEq)]
pub struct SimilarRow {
    /// The variant's medium name.
    pub variant: String,
    /// Its swept parameter (e.g. the friction share).
    pub parameter: f64,
    /// Detection figures (false alarms: before the switch).
    pub detection: DetectionColumns,
    /// Mean per-step log-likelihood ratio after the switch, `D`.
    pub llr_per_step: f64,
    /// The CUSUM prediction `h / D` (`None` for `D ≤ 0`).
    pub cusum_delay_h_over_llr: Option<f64>,
}

impl SimilarRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> Cells {
        let mut row: Cells = vec![("variant".into(), json!(self.variant)), ("parameter".into(), num(self.parameter))];
        row.extend(self.detection.cells("false_alarms_before"));
        row.extend([
            ("llr_per_step".into(), num(self.llr_per_step)),
            ("cusum_delay_h_over_llr".into(), self.cusum_delay_h_over_llr.map_or(Value::Null, num)),
        ]);
        row
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(row: &Value) -> Self {
        SimilarRow {
            variant: row["variant"].as_str().unwrap_or_default().to_string(),
            parameter: json_f64(&row["parameter"]),
            detection: DetectionColumns::from_row(row, "false_alarms_before"),
            llr_per_step: json_f64(&row["llr_per_step"]),
            cusum_delay_h_over_llr: row["cusum_delay_h_over_llr"].as_f64(),
        }
    }
}

/// The sweep over the variants (module documentation).
pub fn sweep(
    exp: &Experiment,
    agents: &[(Job, Agent)],
    results: &[JobResult],
    base: &str,
    variants: &[String],
    parameter: &[f64],
    (before, after, repeats): (u64, u64, u64),
) -> Result<Vec<SimilarRow>, ExperimentError> {
    // The threshold the agents' detectors run with (a study may retune them).
    let h = agents
        .iter()
        .find_map(|(_, a)| a.detector().map(|d| d.params().threshold))
        .unwrap_or(exp.detector().threshold());
    let base_ix = exp.medium_index(base).expect("checked by StudyConfig::check");
    let mut rows = vec![];
    for (v, &p) in variants.iter().zip(parameter) {
        let vix: MediumIx = exp.medium_index(v).expect("checked by StudyConfig::check");
        let schedule = Schedule::Segments { segments: vec![(base_ix, before), (vix, after)] };
        let (mut tally, mut drifts) = (Tally::default(), vec![]);
        for (job, agent) in agents.iter().filter(|(j, _)| j.kind == AgentKind::ContextDetecting) {
            // The agent starts in its last training context: its detector's first move to the
            // base medium's own context is the expected re-identification, not an alarm.
            let own = record_of(results, job).map(|r| r.training.context_for(base_ix));
            for r in 0..repeats {
                tally.switches += 1;
                tally.stationary += before;
                let seed = seeds::derive(exp.config().evaluation.state_seed, Stream::StudyStart(r));
                let (mut detected, mut llr_sum, mut llr_n) = (None, 0.0, 0u64);
                drive(agent, schedule.clone(), before + after, exp, seed, |step, d| {
                    let fired = d.event != Event::Stay;
                    let to_own = matches!(d.event, Event::Switched { to, .. } if Some(to) == own);
                    if step < before && fired && !to_own {
                        tally.alarms += 1;
                    }
                    if step >= before && detected.is_none() {
                        if let Some((new, known)) = d.llr
                            && !fired
                        {
                            llr_sum += new.max(known);
                            llr_n += 1;
                        }
                        if fired {
                            detected = Some(step - before + 1);
                            tally.created += matches!(d.event, Event::Created { .. }) as u64;
                        }
                    }
                })?;
                match detected {
                    Some(t) => tally.delays.push(t as f64),
                    None => tally.missed += 1,
                }
                if llr_n > 0 {
                    drifts.push(llr_sum / llr_n as f64);
                }
            }
        }
        let drift = drifts.iter().sum::<f64>() / drifts.len().max(1) as f64;
        tracing::info!(variant = %v, drift, missed = tally.missed, "similar-environments study");
        rows.push(SimilarRow {
            variant: v.clone(),
            parameter: p,
            detection: tally.columns(),
            llr_per_step: drift,
            cusum_delay_h_over_llr: (drift > 0.0).then(|| h / drift),
        });
    }
    Ok(rows)
}
