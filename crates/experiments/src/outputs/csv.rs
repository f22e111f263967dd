//! The output contract: one CSV per figure, written atomically.
//!
//! | file | columns |
//! |---|---|
//! | `fig3a.csv` | `kind,seed,episode,medium,reward,context` — every training episode |
//! | `fig3b.csv`, `fig3c.csv`, … | `kind,seed,step,l1,…,lk,displacement` — gaits in each training medium, in order (the paper: fluid, friction) |
//! | `<test>.csv` (`fig4a`, `fig4b`, `fig5`, …) | `kind,seed,step,medium,displacement,context,event` |
//!
//! `kind` is `cd`, `<medium>_specialist` (the paper: `viscous_specialist`,
//! `friction_specialist`), `single` or `oracle`; `seed` the seed index; `medium` a medium's name; `event` is `none`,
//! `switch` or `new` (a detection at that step). `summary.json` holds the key numbers
//! ([`super::summary`]).

use std::fmt::Write as _;
use std::path::Path;

use serde::Deserialize;

use crate::ExperimentError;
use crate::config::Experiment;
use crate::fsio::write_atomic;
use crate::jobs::{JobResult, Trace};

/// One row of `fig3a.csv`: a training episode.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct EpisodeRow {
    /// Agent kind.
    pub kind: String,
    /// Seed index.
    pub seed: usize,
    /// Episode index.
    pub episode: usize,
    /// Medium of the episode.
    pub medium: String,
    /// Undiscounted reward.
    pub reward: f64,
    /// Context active at the episode's end.
    pub context: u16,
}

impl EpisodeRow {
    /// The header, in field order.
    pub const HEADER: &str = "kind,seed,episode,medium,reward,context";
}

/// One row of `fig3b.csv`, `fig3c.csv`, …: a step of a gait (read by
/// [`GaitRow::read`]: the number of arm columns follows the robot).
#[derive(Debug, Clone, PartialEq)]
pub struct GaitRow {
    /// Agent kind.
    pub kind: String,
    /// Seed index.
    pub seed: usize,
    /// Step (0: the initial state).
    pub step: usize,
    /// Arm lengths `L_1, …, L_k`.
    pub arms: Vec<f64>,
    /// Centroid displacement since the start.
    pub displacement: f64,
}

impl GaitRow {
    /// The header for a robot of `k` arms: `kind,seed,step,l1,…,lk,displacement`.
    pub fn header(k: usize) -> String {
        let arms: Vec<String> = (1..=k).map(|i| format!("l{i}")).collect();
        format!("kind,seed,step,{},displacement", arms.join(","))
    }

    /// The rows of a gait file (its header names the arm columns).
    pub fn read(path: &Path) -> Result<Vec<GaitRow>, ExperimentError> {
        let corrupt = |reason: String| ExperimentError::Corrupt { path: path.to_path_buf(), reason };
        let mut rd = csv::Reader::from_path(path).map_err(|e| corrupt(e.to_string()))?;
        let header = rd.headers().map_err(|e| corrupt(e.to_string()))?.clone();
        let k = header.len().saturating_sub(4);
        if header.len() < 5 || header.iter().collect::<Vec<_>>().join(",") != GaitRow::header(k) {
            return Err(corrupt(format!(
                "header {:?}, expected {:?}",
                header.iter().collect::<Vec<_>>(),
                GaitRow::header(k)
            )));
        }
        let mut rows = vec![];
        for (line, rec) in rd.records().enumerate() {
            let rec = rec.map_err(|e| corrupt(e.to_string()))?;
            let bad = |what: &str| corrupt(format!("row {}: bad {what}", line + 2));
            let num = |i: usize, what: &str| rec.get(i).and_then(|v| v.parse::<f64>().ok()).ok_or_else(|| bad(what));
            rows.push(GaitRow {
                kind: rec.get(0).unwrap_or_default().to_string(),
                seed: rec.get(1).and_then(|v| v.parse().ok()).ok_or_else(|| bad("seed"))?,
                step: rec.get(2).and_then(|v| v.parse().ok()).ok_or_else(|| bad("step"))?,
                arms: (0..k).map(|i| num(3 + i, "arm length")).collect::<Result<_, _>>()?,
                displacement: num(3 + k, "displacement")?,
            });
        }
        Ok(rows)
    }
}

/// One row of `fig4a.csv`, `fig4b.csv`, `fig5.csv`: a step of a test trace, after the agent's
/// `kind,seed` ([`TRACE_COLUMNS`] alone is what `microbot evaluate` prints).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TraceRow {
    /// Agent kind.
    pub kind: String,
    /// Seed index.
    pub seed: usize,
    /// Step (0-based).
    pub step: usize,
    /// Medium of the step.
    pub medium: String,
    /// Centroid displacement after the step.
    pub displacement: f64,
    /// Context acting at the step.
    pub context: u16,
    /// `none`, `switch` or `new`.
    pub event: String,
    /// The displacement relative to the background flow (the column `relative`, written when
    /// `evaluation.relative_displacement` is set).
    #[serde(default)]
    pub relative: Option<f64>,
}

/// The columns of a test trace.
pub const TRACE_COLUMNS: &str = "step,medium,displacement,context,event";

impl TraceRow {
    /// The header, in field order: `kind,seed,` then [`TRACE_COLUMNS`].
    pub fn header() -> String {
        format!("kind,seed,{TRACE_COLUMNS}")
    }
}

/// Append the rows of `tr` in [`TRACE_COLUMNS`] (and `relative` when the experiment reports
/// it), each after `prefix` (e.g. `cd,0,`).
fn push_trace(s: &mut String, prefix: &str, tr: &Trace, exp: &Experiment) {
    for (k, ((m, x), e)) in tr.media.iter().zip(&tr.displacement).zip(tr.events()).enumerate() {
        let _ = write!(s, "{prefix}{k},{},{x},{},{e}", exp.media()[*m as usize].name, tr.contexts[k]);
        if exp.relative_displacement() {
            let _ = write!(s, ",{}", tr.relative.get(k).copied().unwrap_or(*x));
        }
        s.push('\n');
    }
}

/// The trace header's tail for `exp`: `,relative` when it reports the displacement relative to
/// the flow.
fn relative_column(exp: &Experiment) -> &'static str {
    if exp.relative_displacement() { ",relative" } else { "" }
}

/// A trace as CSV with the header [`TRACE_COLUMNS`] (what `microbot evaluate` prints; a last
/// column `relative` when `evaluation.relative_displacement` is set).
pub fn trace_csv(tr: &Trace, exp: &Experiment) -> String {
    let mut s = format!("{TRACE_COLUMNS}{}\n", relative_column(exp));
    push_trace(&mut s, "", tr, exp);
    s
}

/// The file of the gait in training medium number `p` (0-based): `fig3b`, `fig3c`, …
pub fn gait_file(p: usize) -> String {
    format!("fig3{}", (b'b' + p.min(24) as u8) as char)
}

/// Write every CSV of `results` into `dir`.
pub fn write(dir: &Path, results: &[JobResult], exp: &Experiment) -> Result<(), ExperimentError> {
    // The figures show the main jobs; ablations enter the summary only.
    let results: Vec<&JobResult> = results.iter().filter(|r| r.model.is_none()).collect();
    let results = results.as_slice();
    let mut s = format!("{}\n", EpisodeRow::HEADER);
    for r in results {
        let t = &r.training;
        for (e, reward) in t.episode_rewards.iter().enumerate() {
            let (m, c) = (&exp.media()[t.episode_media[e] as usize].name, t.episode_contexts[e]);
            let _ = writeln!(s, "{},{},{e},{m},{reward},{c}", r.kind.name(), r.seed_index);
        }
    }
    write_atomic(&dir.join("fig3a.csv"), s.as_bytes())?;
    for p in 0..exp.training_media().len() {
        let mut s = format!("{}\n", GaitRow::header(exp.arms()));
        for r in results {
            let g = &r.gaits[p];
            for (k, (a, x)) in g.arms.iter().zip(&g.displacement).enumerate() {
                let arms: Vec<String> = a.iter().map(|l| l.to_string()).collect();
                let _ = writeln!(s, "{},{},{k},{},{x}", r.kind.name(), r.seed_index, arms.join(","));
            }
        }
        write_atomic(&dir.join(format!("{}.csv", gait_file(p))), s.as_bytes())?;
    }
    for test in exp.tests() {
        let mut s = format!("{}{}\n", TraceRow::header(), relative_column(exp));
        for r in results {
            let Some((_, tr)) = r.tests.iter().find(|t| t.0 == test.name) else { continue };
            push_trace(&mut s, &format!("{},{},", r.kind.name(), r.seed_index), tr, exp);
        }
        write_atomic(&dir.join(format!("{}.csv", test.name)), s.as_bytes())?;
    }
    Ok(())
}
