//! The job files: `jobs/<job>.json` holds a finished job — the configuration it ran with, its
//! result, its wall time and its detector's cost. A job whose file matches the configuration is
//! loaded instead of run again, so an interrupted reproduction resumes where it stopped.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::agent::{Agent, evaluate_trained};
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

/// Write the job file of `job` into `dir` (atomically): finished in `exp`'s configuration.
pub(crate) fn write_job_file(
    dir: &Path,
    job: &Job,
    exp: &Experiment,
    result: &JobResult,
    seconds: f64,
    detector: Option<DetectorCost>,
) -> Result<(), ExperimentError> {
    let file = JobFile { format: JOB_FORMAT.into(), config: exp.job_key(), result: result.clone(), seconds, detector };
    let json = serde_json::to_string(&file).expect("job results serialise");
    crate::fsio::write_atomic(&job_path(dir, job), json.as_bytes())
}

/// Load a finished job if its file exists and matches the configuration.
pub(crate) fn load_job(
    dir: &Path,
    job: &Job,
    exp: &Experiment,
) -> Result<Option<(JobResult, f64, Option<DetectorCost>)>, ExperimentError> {
    let Some(file) = read_job_file(dir, job)? else { return Ok(None) };
    // The job file keeps the key it was run with (`Experiment::job_key`).
    if !exp.is_job_key(&file.config) {
        tracing::warn!(job = %job.name(), "saved job was run with another configuration: running it again");
        return Ok(None);
    }
    Ok(Some((file.result, file.seconds, file.detector)))
}

/// What [`adopt_jobs`] took from another run folder.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Adopted {
    /// Jobs copied whole: the same configuration, so the same results.
    pub copied: Vec<Job>,
    /// Jobs whose trained agent was taken — the same training ([`Job::training_key`]), other
    /// media, tests or evaluation — and scored, recorded and tested here.
    pub evaluated: Vec<Job>,
    /// Seconds spent evaluating them (on `run.threads` threads).
    pub seconds: f64,
}

impl Adopted {
    /// Jobs taken, copied or evaluated.
    pub fn len(&self) -> usize {
        self.copied.len() + self.evaluated.len()
    }
    /// Whether no job was taken.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Take over into `to` the jobs of `exp` that the run folder `from` holds finished and `to` does
/// not: a study on the agents of another run — the paper's — without training them again.
///
/// * A job `from` ran with the same configuration but for the study (what a job file is keyed
///   by) is copied: its job file and its saved agent.
/// * A job whose *training* was the same ([`Job::training_key`]: the configuration but for the
///   evaluation, the study, which other kinds exist and the media after the job's own) has its
///   saved agent loaded and evaluated in `exp`: scores, gaits and every test of this
///   configuration, with the training record `from` kept (padded to this run's media). Its job
///   file records the training's seconds as measured in `from`. The agent evaluated is the one
///   training left, bit for bit ([`crate::agent::Agent::load`]), so the job file is what training
///   it here would have written (`tests/adopt_agents.rs` checks it).
///
/// Files are written through a temporary and a rename, an agent's before its job file, so that a
/// copy cut short is run again, not half-loaded. `to` is locked for the call.
pub fn adopt_jobs(exp: &Experiment, from: &Path, to: &Path) -> Result<Adopted, ExperimentError> {
    let _lock = crate::fsio::lock_folder(to)?;
    let mut adopted = Adopted::default();
    let mut retest = vec![];
    for job in Job::all(exp) {
        if job_path(to, &job).exists() {
            continue;
        }
        let Some(file) = read_job_file(from, &job)? else { continue };
        if exp.is_job_key(&file.config) {
            copy_agent(from, to, &job)?;
            copy(&job_path(from, &job), &job_path(to, &job))?;
            adopted.copied.push(job);
        } else if same_training(&job, exp, &file.config)? {
            retest.push((job, file));
        }
    }
    let start = std::time::Instant::now();
    let pool = super::thread_pool(exp.threads())?;
    let evaluated: Vec<Result<Job, ExperimentError>> = pool.install(|| {
        use rayon::prelude::*;
        retest.into_par_iter().map(|(job, file)| evaluate_adopted(exp, from, to, job, file)).collect()
    });
    adopted.evaluated = evaluated.into_iter().collect::<Result<_, _>>()?;
    adopted.seconds = start.elapsed().as_secs_f64();
    Ok(adopted)
}

fn copy(src: &Path, dst: &Path) -> Result<(), ExperimentError> {
    let bytes = std::fs::read(src).map_err(|source| ExperimentError::Io { path: src.to_path_buf(), source })?;
    crate::fsio::write_atomic(dst, &bytes)
}

/// The job `job`'s kind trains as ([`crate::kinds::AgentKind::trains_as`]), the same seed and
/// partial model, if there is one.
pub(crate) fn twin_of(exp: &Experiment, job: &Job) -> Result<Option<Job>, ExperimentError> {
    Ok(job.kind.trains_as(exp)?.map(|kind| Job { kind, ..job.clone() }))
}

/// Finish `job` from its twin's trained agent, if its kind trains as another
/// ([`crate::kinds::AgentKind::trains_as`]) whose job `dir` holds finished in this configuration:
/// load that agent, evaluate it as `job` and save both into `dir`. What is written is what
/// training `job` would have written (`reproduce/twin_tests.rs` trains both and compares), but
/// for its seconds, which are this evaluation's; the detector's cost is the twin's training's.
pub(crate) fn finish_from_twin(
    exp: &Experiment,
    dir: &Path,
    job: &Job,
    start: std::time::Instant,
) -> Result<Option<(JobResult, f64, Option<DetectorCost>)>, ExperimentError> {
    let Some(twin) = twin_of(exp, job)? else { return Ok(None) };
    let Some(file) = read_job_file(dir, &twin)? else { return Ok(None) };
    if !exp.is_job_key(&file.config) {
        return Ok(None);
    }
    let job_exp = job.experiment(exp)?;
    let saved = dir.join("jobs").join(twin.name());
    let agent = Agent::load(job, &job_exp, &saved)?;
    let result = evaluate_trained(job, &agent, file.result.training, &job_exp)?;
    copy_files(&saved, &dir.join("jobs").join(job.name()))?;
    let seconds = start.elapsed().as_secs_f64();
    write_job_file(dir, job, exp, &result, seconds, file.detector)?;
    tracing::info!(job = %job.name(), twin = %twin.name(), seconds = seconds.round(), "trains as its twin: its agent taken and evaluated");
    Ok(Some((result, seconds, file.detector)))
}

/// Copy the saved agent of `job` (the files of `from/jobs/<job>/`) into `to/jobs/<job>/`.
fn copy_agent(from: &Path, to: &Path, job: &Job) -> Result<(), ExperimentError> {
    copy_files(&from.join("jobs").join(job.name()), &to.join("jobs").join(job.name()))
}

/// Copy the files of the folder `src` into the folder `dst` (made if missing).
fn copy_files(src: &Path, dst: &Path) -> Result<(), ExperimentError> {
    let (src, dst) = (src.to_path_buf(), dst.to_path_buf());
    std::fs::create_dir_all(&dst).map_err(|source| ExperimentError::Io { path: dst.clone(), source })?;
    let entries = std::fs::read_dir(&src).map_err(|source| ExperimentError::Io { path: src.clone(), source })?;
    for entry in entries {
        let entry = entry.map_err(|source| ExperimentError::Io { path: src.clone(), source })?;
        if entry.file_type().map(|t| t.is_file()).unwrap_or(false) {
            copy(&entry.path(), &dst.join(entry.file_name()))?;
        }
    }
    Ok(())
}

/// The job file of `job` in `dir`, if there is one (of any configuration).
fn read_job_file(dir: &Path, job: &Job) -> Result<Option<JobFile>, ExperimentError> {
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
    Ok(Some(file))
}

/// Whether `job` trained under the stored job key `stored` trains as it does in `exp`. A stored
/// configuration this version cannot read or check, or without the job's kind, trained
/// something else.
fn same_training(job: &Job, exp: &Experiment, stored: &str) -> Result<bool, ExperimentError> {
    let Ok(source) = crate::config::ExperimentConfig::from_toml(stored).and_then(|c| c.check()) else {
        return Ok(false);
    };
    let theirs = job.training_key(&source).ok();
    Ok(theirs.is_some() && theirs == Some(job.training_key(exp)?))
}

/// Load the agent `from` trained for `job`, evaluate it in `exp`, and save the job into `to`.
fn evaluate_adopted(exp: &Experiment, from: &Path, to: &Path, job: Job, file: JobFile) -> Result<Job, ExperimentError> {
    let job_exp = job.experiment(exp)?;
    let agent = Agent::load(&job, &job_exp, &from.join("jobs").join(job.name()))?;
    let mut training = file.result.training;
    for row in &mut training.context_media {
        row.resize(job_exp.media().len(), 0);
    }
    let result = evaluate_trained(&job, &agent, training, &job_exp)?;
    copy_agent(from, to, &job)?;
    write_job_file(to, &job, exp, &result, file.seconds, file.detector)?;
    tracing::info!(job = %job.name(), "trained agent taken over and evaluated");
    Ok(job)
}
