//! The job files: `jobs/<job>.json` holds a finished job — the configuration it ran with, its
//! result, its wall time and its detector's cost. A job whose file matches the configuration is
//! loaded instead of run again, so an interrupted reproduction resumes where it stopped.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::jobs::{DetectorCost, Job, JobResult};

/// The file of a finished job.
#[derive(Serialize, Deserialize)]
pub(crate) struct JobFile {
    pub(crate) format: String,
    /// The configuration (TOML, `run.threads` zeroed) the job ran with.
    pub(crate) config: String,
    pub(crate) result: JobResult,
    pub(crate) seconds: f64,
    /// What the detector cost during training (absent for jobs without one).
    #[serde(default)]
    pub(crate) detector: Option<DetectorCost>,
}

pub(crate) const JOB_FORMAT: &str = "microbot job v1";

pub(crate) fn job_path(dir: &Path, job: &Job) -> PathBuf {
    dir.join("jobs").join(format!("{}.json", job.name()))
}

/// Load a finished job if its file exists and matches the configuration.
pub(crate) fn load_job(
    dir: &Path,
    job: &Job,
    exp: &Experiment,
) -> Result<Option<(JobResult, f64, Option<DetectorCost>)>, ExperimentError> {
    let path = job_path(dir, job);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(ExperimentError::Io { path, source }),
    };
    // A file that is there but unreadable as a job (random bytes, not UTF-8, truncated) is
    // corrupt, not missing.
    let file: JobFile = serde_json::from_slice(&bytes)
        .map_err(|e| ExperimentError::Corrupt { path: path.clone(), reason: format!("not a job file: {e}") })?;
    if file.format != JOB_FORMAT {
        return Err(ExperimentError::Corrupt {
            path,
            reason: format!("format {:?}, expected {JOB_FORMAT:?}", file.format),
        });
    }
    // The job file keeps the key it was run with (`Experiment::job_key`).
    if !exp.is_job_key(&file.config) {
        tracing::warn!(job = %job.name(), "saved job was run with another configuration: running it again");
        return Ok(None);
    }
    Ok(Some((file.result, file.seconds, file.detector)))
}

/// Copy into `to/jobs/` every job of `exp` that `from` holds finished with the same
/// configuration (its job file and its saved agent) and `to` does not: a study run on the agents
/// of another run without training them again (the study is not part of a job's configuration,
/// what a job file is keyed by). The agent's files are copied first and the job file last, each through a
/// temporary and a rename, so that a copy cut short is run again, not half-loaded. Returns the
/// jobs copied.
pub fn adopt_jobs(exp: &Experiment, from: &Path, to: &Path) -> Result<Vec<Job>, ExperimentError> {
    let copy = |src: &Path, dst: &Path| -> Result<(), ExperimentError> {
        let bytes = std::fs::read(src).map_err(|source| ExperimentError::Io { path: src.to_path_buf(), source })?;
        crate::fsio::write_atomic(dst, &bytes)
    };
    let mut adopted = vec![];
    for job in Job::all(exp) {
        if job_path(to, &job).exists() || load_job(from, &job, exp)?.is_none() {
            continue;
        }
        let (src, dst) = (from.join("jobs").join(job.name()), to.join("jobs").join(job.name()));
        std::fs::create_dir_all(&dst).map_err(|source| ExperimentError::Io { path: dst.clone(), source })?;
        let entries = std::fs::read_dir(&src).map_err(|source| ExperimentError::Io { path: src.clone(), source })?;
        for entry in entries {
            let entry = entry.map_err(|source| ExperimentError::Io { path: src.clone(), source })?;
            if entry.file_type().map(|t| t.is_file()).unwrap_or(false) {
                copy(&entry.path(), &dst.join(entry.file_name()))?;
            }
        }
        copy(&job_path(from, &job), &job_path(to, &job))?;
        adopted.push(job);
    }
    Ok(adopted)
}
