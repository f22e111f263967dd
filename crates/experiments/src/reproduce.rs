//! Every job of a configuration: run in parallel, cached, optionally sharded, then assembled.
//!
//! Layout of an output folder:
//!
//! ```text
//! config.toml            the configuration actually used
//! jobs/<job>.json        one finished job (its configuration and its JobResult)
//! jobs/<job>/ctx<k>.json the PPO learner of each context (microbot-rl checkpoints)
//! jobs/<job>/detector.json the detecting agent's detector (context-detect state)
//! fig*.csv, summary.json the output contract (crate::outputs)
//! fig*.svg, REPORT.md    drawn from the CSV/JSON (crate::figures)
//! movie1.svg …          the paper's supplementary movies, from the saved agent cd-s0 (run::movies)
//! timing.json            wall-clock seconds (the only file that differs between runs)
//! ```
//!
//! Each job is a pure function of the configuration and its (kind, seed): jobs run on a rayon
//! pool of `run.threads` workers and the outputs are bit-identical whatever the thread count or
//! the order in which jobs finish. A job whose file exists with the same configuration is not
//! run again, so an interrupted reproduction resumes where it stopped. `--shard I/N` runs only
//! the jobs with index `≡ I−1 (mod N)`; [`merge`] assembles the shards' `jobs/` folders.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::agent::{Agent, AgentKind, DetectorCost};
use crate::config::{Experiment, ExperimentConfig};
use crate::fsio::{lock_folder, write_atomic};
use crate::outputs::{summarize, write_outputs};
use crate::records::{Job, JobResult, Timing};
use crate::run::{movies, run_job};

/// A slice `index/count` (1-based) of the job list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, `1..=count`.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = ExperimentError;
    /// `I/N` with `1 ≤ I ≤ N`.
    ///
    /// ```
    /// use experiments::reproduce::Shard;
    /// assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { index: 2, count: 3 });
    /// assert!("0/3".parse::<Shard>().is_err() && "4/3".parse::<Shard>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ExperimentError::Usage(format!("--shard {}: expected I/N with 1 ≤ I ≤ N", crate::csvio::shown(s)));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The file of a finished job.
#[derive(Serialize, Deserialize)]
struct JobFile {
    format: String,
    /// The configuration (TOML, `run.threads` zeroed) the job ran with.
    config: String,
    result: JobResult,
    seconds: f64,
    /// What the detector cost during training (absent for jobs without one).
    #[serde(default)]
    detector: Option<DetectorCost>,
}

const JOB_FORMAT: &str = "microbot job v1";

/// The configuration text jobs are keyed by (everything that can change a result).
fn fingerprint(cfg: &ExperimentConfig) -> String {
    let mut c = cfg.clone();
    c.run.threads = 0;
    c.run.label = String::new();
    c.run.smoke = false;
    c.study = None; // a study only drives the trained agents
    c.to_toml()
}

fn job_path(dir: &Path, job: &Job) -> PathBuf {
    dir.join("jobs").join(format!("{}.json", job.name()))
}

/// Load a finished job if its file exists and matches the configuration.
fn load_job(
    dir: &Path,
    job: &Job,
    cfg: &ExperimentConfig,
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
    if file.config != fingerprint(cfg) {
        tracing::warn!(job = %job.name(), "saved job was run with another configuration: running it again");
        return Ok(None);
    }
    Ok(Some((file.result, file.seconds, file.detector)))
}

fn progress_style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:>24} [{bar:30}] {pos}/{len} episodes  {elapsed_precise} ETA {eta_precise}")
        .expect("valid template")
        .progress_chars("=> ")
}

/// The jobs of `shard` (all jobs when `None`).
fn shard_jobs(exp: &Experiment, shard: Option<Shard>) -> Vec<Job> {
    Job::all(exp)
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|s| i % s.count == s.index - 1))
        .map(|(_, j)| j)
        .collect()
}

/// Run (or load) the jobs of `shard` (all jobs when `None`), in parallel, writing each finished
/// job under `dir/jobs/`. Returns the results in job order and the timing. The folder is locked
/// for the call ([`crate::fsio::lock_folder`]): a second run into it is refused.
pub fn run_jobs(
    exp: &Experiment,
    dir: &Path,
    shard: Option<Shard>,
) -> Result<(Vec<JobResult>, Timing), ExperimentError> {
    let _lock = lock_folder(dir)?;
    run_unlocked(exp, dir, &shard_jobs(exp, shard))
}

/// Run (or load) the given jobs, in parallel (see [`run_jobs`]).
pub fn run_selected(exp: &Experiment, dir: &Path, jobs: &[Job]) -> Result<(Vec<JobResult>, Timing), ExperimentError> {
    let _lock = lock_folder(dir)?;
    run_unlocked(exp, dir, jobs)
}

fn run_unlocked(exp: &Experiment, dir: &Path, jobs: &[Job]) -> Result<(Vec<JobResult>, Timing), ExperimentError> {
    let start = Instant::now();
    let cfg = exp.config();
    write_atomic(&dir.join("config.toml"), cfg.to_toml().as_bytes())?;
    let threads = exp.threads();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Usage(format!("cannot start {threads} threads: {e}")))?;
    let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
    let on_terminal = !multi.is_hidden();
    let episodes = cfg.training.episodes;
    let timing = Mutex::new(Timing { threads, ..Timing::default() });
    tracing::info!(jobs = jobs.len(), threads, episodes, "starting");
    let results: Vec<Result<JobResult, ExperimentError>> = pool.install(|| {
        jobs.par_iter()
            .map(|job| {
                if let Some((result, seconds, detector)) = load_job(dir, job, cfg)? {
                    tracing::info!(job = %job.name(), "already finished: loaded");
                    let mut t = timing.lock().expect("no panics while locked");
                    t.resumed.push(job.name());
                    t.jobs.push((job.name(), seconds));
                    t.detectors.extend(detector.map(|d| (job.name(), d)));
                    return Ok(result);
                }
                let bar = multi.add(ProgressBar::new(episodes));
                bar.set_style(progress_style());
                bar.set_prefix(job.name());
                let job_start = Instant::now();
                let tick = (episodes / 10).max(1);
                let report = |done: u64| {
                    bar.set_position(done);
                    if !on_terminal && done.is_multiple_of(tick) {
                        let secs = job_start.elapsed().as_secs_f64();
                        let eta = secs / done as f64 * (episodes - done) as f64;
                        tracing::info!(job = %job.name(), done, of = episodes, elapsed_s = secs.round(), eta_s = eta.round(), "training");
                    }
                };
                let (agent, result) = run_job(job.clone(), exp, &report)?;
                bar.finish_and_clear();
                let seconds = job_start.elapsed().as_secs_f64();
                agent.save(&dir.join("jobs").join(job.name()))?;
                let detector = agent.detector().map(|_| agent.detector_cost());
                let file = JobFile {
                    format: JOB_FORMAT.into(),
                    config: fingerprint(cfg),
                    result: result.clone(),
                    seconds,
                    detector,
                };
                let json = serde_json::to_string(&file).expect("job results serialise");
                write_atomic(&job_path(dir, job), json.as_bytes())?;
                tracing::info!(job = %job.name(), seconds = seconds.round(), contexts = agent.n_contexts(), "finished");
                let mut t = timing.lock().expect("no panics while locked");
                t.jobs.push((job.name(), seconds));
                t.detectors.extend(detector.map(|d| (job.name(), d)));
                Ok(result)
            })
            .collect()
    });
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut timing = timing.into_inner().expect("no panics while locked");
    timing.jobs.sort_by(|a, b| a.0.cmp(&b.0));
    timing.detectors.sort_by(|a, b| a.0.cmp(&b.0));
    timing.resumed.sort();
    timing.total_seconds = start.elapsed().as_secs_f64();
    Ok((results, timing))
}

/// Write the CSVs, `summary.json` and `timing.json` of a complete set of results, then draw the
/// figures and the report.
pub fn assemble(exp: &Experiment, dir: &Path, results: &[JobResult], timing: &Timing) -> Result<(), ExperimentError> {
    let mut summary = summarize(results, exp);
    summary.study = crate::study::run(exp, dir, results)?;
    write_outputs(dir, results, &summary, exp)?;
    let json = serde_json::to_string_pretty(timing).expect("timing serialises");
    write_atomic(&dir.join("timing.json"), json.as_bytes())?;
    write_movies(exp, dir)?;
    crate::figures::draw_all(dir)
}

/// Write the [`movies`] into `dir` (which holds the saved agent `jobs/cd-s0`).
pub fn write_movies(exp: &Experiment, dir: &Path) -> Result<(), ExperimentError> {
    use crate::movie::{Movie, MovieOptions};
    let job = Job::main(AgentKind::ContextDetecting, 0);
    let agent = Agent::load(job.kind.clone(), exp, &dir.join("jobs").join(job.name()))?;
    for m in &movies(exp) {
        let film = crate::run::film(&agent, m.schedule.clone(), m.steps, exp, &m.title)?;
        let movie = Movie::new(film, MovieOptions { zoom: m.zoom, ..MovieOptions::default() })?;
        write_atomic(&dir.join(&m.file), movie.svg().as_bytes())?;
    }
    Ok(())
}

/// The whole reproduction: every job, then the outputs. With a shard, only that shard's jobs
/// (assemble them with [`merge`]).
pub fn reproduce(exp: &Experiment, dir: &Path, shard: Option<Shard>) -> Result<Timing, ExperimentError> {
    let _lock = lock_folder(dir)?;
    let (results, timing) = run_unlocked(exp, dir, &shard_jobs(exp, shard))?;
    if shard.is_none() {
        assemble(exp, dir, &results, &timing)?;
    } else {
        let json = serde_json::to_string_pretty(&timing).expect("timing serialises");
        write_atomic(&dir.join("timing.json"), json.as_bytes())?;
    }
    Ok(timing)
}

/// Assemble the outputs in `out` from the `jobs/` folders of shard output folders `inputs` (all
/// run with the same configuration); every job must be present exactly as configured.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<(), ExperimentError> {
    let first = inputs.first().ok_or_else(|| ExperimentError::Usage("merge needs at least one folder".into()))?;
    // Everything is read and checked before anything is written: a refused merge leaves `out`
    // as it was (not even created).
    let cfg = ExperimentConfig::from_run_folder(first)?;
    let text = cfg.to_toml();
    let exp = cfg.check()?;
    for dir in &inputs[1..] {
        if fingerprint(&ExperimentConfig::from_run_folder(dir)?) != fingerprint(&cfg) {
            return Err(ExperimentError::Usage(format!(
                "{} was run with another configuration than {} (shards of one run share config.toml)",
                dir.display(),
                first.display()
            )));
        }
    }
    let mut found = vec![];
    for job in Job::all(&exp) {
        let mut hit = None;
        for dir in inputs {
            if let Some(r) = load_job(dir, &job, exp.config())? {
                hit = Some((dir, r));
                break;
            }
        }
        let name = job.name();
        found.push((
            job,
            hit.ok_or_else(|| {
                ExperimentError::Usage(format!("job {name} is in none of the folders (is a shard missing?)"))
            })?,
        ));
    }
    let _lock = lock_folder(out)?;
    let mut timing = Timing::default();
    let mut results = vec![];
    for (job, (dir, (result, seconds, detector))) in found {
        for entry in std::fs::read_dir(dir.join("jobs").join(job.name())).into_iter().flatten().flatten() {
            let to = out.join("jobs").join(job.name()).join(entry.file_name());
            if to != entry.path() {
                let bytes =
                    std::fs::read(entry.path()).map_err(|source| ExperimentError::Io { path: entry.path(), source })?;
                write_atomic(&to, &bytes)?;
            }
        }
        let src = job_path(dir, &job);
        let dst = job_path(out, &job);
        if src != dst {
            let bytes = std::fs::read(&src).map_err(|source| ExperimentError::Io { path: src.clone(), source })?;
            write_atomic(&dst, &bytes)?;
        }
        timing.jobs.push((job.name(), seconds));
        timing.detectors.extend(detector.map(|d| (job.name(), d)));
        results.push(result);
    }
    timing.total_seconds = timing.jobs.iter().map(|j| j.1).sum();
    write_atomic(&out.join("config.toml"), text.as_bytes())?;
    assemble(&exp, out, &results, &timing)
}
