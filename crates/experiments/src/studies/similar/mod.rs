//! The similar-environments study: from `base`, a single switch to each medium of `variants`
//! (e.g. a lubricated substrate with a vanishing friction share), `before` + `after` steps,
//! `repeats` initial states per detecting agent. Per variant: delay, missed, false alarms before
//! the switch (the detector's first switch back to the base medium's own context — the agent
//! starts in its last training context — is not one), and the measured distance — the mean
//! per-step log-likelihood ratio the detector accumulates after the switch,
//! `D = ⟨max(ℓ_new, max_k ℓ_k) − ℓ_c⟩` — with the CUSUM prediction `h / D` (Page: the statistic
//! drifts by `D` per step and alarms at `h`).
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::similar`].

use std::path::Path;

use context_detect::{DetectorValidParams, Event};
use serde_json::{Value, json};

use super::ReadError;
use super::figures::{Panel, delay_panel, draw_sweep, miss_and_alarm_panels};
use super::{DetectionColumns, Findings, RowCells, RowReader, Study, Tally, TrainedAgents, num, rows_of};
use crate::ExperimentError;
use crate::agent::drive;
use crate::config::study::similar::SimilarPlan;
use crate::seeds::{self, Stream};
use crate::world::Schedule;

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
    pub fn cells(&self) -> RowCells {
        let mut row: RowCells =
            vec![("variant".into(), json!(self.variant)), ("parameter".into(), num(self.parameter))];
        row.extend(self.detection.cells("false_alarms_before"));
        row.extend([
            ("llr_per_step".into(), num(self.llr_per_step)),
            ("cusum_delay_h_over_llr".into(), self.cusum_delay_h_over_llr.map_or(Value::Null, num)),
        ]);
        row
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(row: &Value) -> Result<Self, ReadError> {
        let r = RowReader(row);
        Ok(SimilarRow {
            variant: r.text("variant")?,
            parameter: r.f64("parameter")?,
            detection: DetectionColumns::from_row(row, "false_alarms_before")?,
            llr_per_step: r.f64("llr_per_step")?,
            cusum_delay_h_over_llr: r.opt_f64("cusum_delay_h_over_llr")?,
        })
    }
}

/// What the similar-environments study finds: a row per variant, and the name of the swept
/// parameter (the figure's axis, `summary.json`'s `x`).
#[derive(Debug, Clone, PartialEq)]
pub struct SimilarOutcome {
    /// The parameter's name on the axis.
    pub parameter_name: String,
    /// One row per variant.
    pub rows: Vec<SimilarRow>,
}

impl Findings for SimilarOutcome {
    fn x(&self) -> &str {
        &self.parameter_name
    }

    fn cells(&self) -> Vec<RowCells> {
        self.rows.iter().map(SimilarRow::cells).collect()
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        Ok(SimilarOutcome {
            parameter_name: study["x"]
                .as_str()
                .ok_or_else(|| ReadError::Missing { whose: "the study", key: "x".into() })?
                .to_string(),
            rows: rows_of(study)?.iter().map(SimilarRow::from_row).collect::<Result<_, _>>()?,
        })
    }

    fn description(&self) -> &'static str {
        "similar environments: one switch from the base medium to each variant, several initial states per detecting agent; `llr_per_step` is the mean per-step log-likelihood ratio the detector accumulated after the switch, `cusum_delay_h_over_llr` the CUSUM prediction h / llr"
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        let (rows, parameter_name) = (&self.rows, &self.parameter_name);
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        let blue = crate::kinds::CD_COLOUR;
        let delay = delay_panel(
            rows.iter().map(|r| r.detection.delay_median).collect(),
            rows.iter().map(|r| r.cusum_delay_h_over_llr).collect(),
            rows.iter().map(|r| &r.detection),
        );
        let [missed, alarms] =
            miss_and_alarm_panels(rows.iter().map(|r| &r.detection), "false alarms before the switch");
        let llr = Panel {
            y: "log-likelihood ratio per step D (nats)".into(),
            lines: vec![("D after the switch".into(), blue, rows.iter().map(|r| finite(r.llr_per_step)).collect())],
            ..Panel::default()
        };
        let panels = vec![delay, missed, alarms, llr];
        let xs: Vec<f64> = rows.iter().map(|r| r.parameter).collect();
        let note = "Detection figures of the detecting agents (all seeds and initial states pooled).";
        draw_sweep(
            dir,
            "study.svg",
            "Study — similar environments: detection against the variant's distance",
            note,
            parameter_name,
            &xs,
            &panels,
        )
    }
}

impl Study for SimilarPlan {
    const KIND: &'static str = "similar";
    type Outcome = SimilarOutcome;

    fn detector(&self) -> Option<&DetectorValidParams> {
        self.detector.as_ref()
    }

    fn run(&self, on: &TrainedAgents<'_>) -> Result<SimilarOutcome, ExperimentError> {
        Ok(SimilarOutcome { parameter_name: self.parameter_name.clone(), rows: sweep(on, self)? })
    }
}

/// The sweep over the variants (module documentation).
fn sweep(on: &TrainedAgents<'_>, plan: &SimilarPlan) -> Result<Vec<SimilarRow>, ExperimentError> {
    let exp = on.exp;
    let (base_ix, before, after, repeats) = (plan.base, plan.before, plan.after, plan.repeats);
    // The threshold the agents' detectors run with (the study's, or as trained).
    let h = plan.detector.as_ref().unwrap_or(exp.detector()).threshold();
    let mut rows = vec![];
    for &(vix, p) in &plan.variants {
        let v = &exp.media()[vix].name;
        let schedule = Schedule::Segments { segments: vec![(base_ix, before), (vix, after)] };
        let (mut tally, mut drifts) = (Tally::default(), vec![]);
        for (job, agent) in on.agents.iter().filter(|(j, _)| j.kind.detects()) {
            // The agent starts in its last training context: its detector's first move to the
            // base medium's own context is the expected re-identification, not an alarm.
            let own = on.record(job).map(|r| r.training.context_for(base_ix));
            for r in 0..repeats {
                tally.switches += 1;
                tally.stationary += before;
                let seed = seeds::derive(exp.state_seed(), Stream::StudyStart(r));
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
