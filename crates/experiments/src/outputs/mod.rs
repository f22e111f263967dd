//! The outputs of a reproduction: the CSV contract, `summary.json`, the figures and `REPORT.md`.
//!
//! * [`csv`] — one CSV per figure (the rows, their headers, and a trace as CSV);
//! * [`summary`] — `summary.json`, the key numbers ([`summarize`]);
//! * [`figures`] — the SVG figures, drawn from the CSV files alone;
//! * [`report`] — `REPORT.md`, written from `summary.json`, `config.toml` and `timing.json`.
//!
//! [`write()`] writes the data of finished jobs; [`render`] draws everything else, from the run's
//! summary in memory and the CSV files; [`render_folder`] does the same from a folder's files
//! alone, so that `microbot figures` redraws a folder without training.

pub mod csv;
pub mod figures;
pub mod report;
pub mod summary;

use std::path::Path;

pub use csv::{EpisodeRow, GaitRow, TRACE_COLUMNS, TraceRow, gait_file, trace_csv};
pub use summary::{
    Comparison, Delays, FalseAlarms, ModelSummary, Ordered, References, Specialists, Spread, Summary, TestSummary,
    summarize,
};

use crate::ExperimentError;
use crate::config::{Experiment, ExperimentConfig};
use crate::fsio::write_atomic;
use crate::jobs::{JobResult, Timing};
use crate::plot::read_json;

/// Write every CSV of `results` and `summary.json` into `dir`.
pub fn write(dir: &Path, results: &[JobResult], summary: &Summary, exp: &Experiment) -> Result<(), ExperimentError> {
    csv::write(dir, results, exp)?;
    let json = serde_json::to_string_pretty(summary).expect("summary serialises");
    write_atomic(&dir.join("summary.json"), json.as_bytes())
}

/// Draw every SVG (the study's included) and write `REPORT.md` into `dir`, from what the run
/// holds in memory: its summary, its experiment and its timing. The figures are drawn from the
/// folder's CSV files ([`write()`] wrote them).
pub fn render(dir: &Path, summary: &Summary, exp: &Experiment, timing: Option<&Timing>) -> Result<(), ExperimentError> {
    crate::plot::register_font();
    figures::draw(dir, exp)?;
    if let Some(study) = &summary.study {
        // `study.csv` is the study object's rows: written again from it, as the figures are.
        crate::fsio::write_atomic(&dir.join("study.csv"), study.csv().as_bytes())?;
        study.draw(dir)?;
    }
    report::write(dir, summary, exp, timing)
}

/// `REPORT.md` alone from the files of a run folder (`summary.json`, `config.toml`, and
/// `timing.json` when present): for a folder that keeps no figure CSVs.
pub fn report_folder(dir: &Path) -> Result<(), ExperimentError> {
    let summary: Summary = read_json(&dir.join("summary.json"))?;
    let exp = ExperimentConfig::from_run_folder(dir)?.check()?;
    let timing: Option<Timing> = read_json(&dir.join("timing.json")).ok();
    report::write(dir, &summary, &exp, timing.as_ref())
}

/// The study's outputs alone — `study.csv` and its figures — from the `study` object of the
/// folder's `summary.json`: for a committed folder that keeps no figure CSVs, after a change of
/// how a study is drawn.
pub fn study_folder(dir: &Path) -> Result<(), ExperimentError> {
    crate::plot::register_font();
    let study = crate::studies::StudyOutcome::from_run_folder(dir)?;
    crate::fsio::write_atomic(&dir.join("study.csv"), study.csv().as_bytes())?;
    study.draw(dir)
}

/// [`render`] from the files of a run folder: `summary.json`, `config.toml` (checked again) and,
/// when present, `timing.json` — what `microbot figures` redraws a folder with.
pub fn render_folder(dir: &Path) -> Result<(), ExperimentError> {
    let summary: Summary = read_json(&dir.join("summary.json"))?;
    let exp = ExperimentConfig::from_run_folder(dir)?.check()?;
    let timing: Option<Timing> = read_json(&dir.join("timing.json")).ok();
    render(dir, &summary, &exp, timing.as_ref())
}
