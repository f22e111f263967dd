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
//! fig*.svg, REPORT.md    drawn from the summary and the CSVs (crate::outputs::render)
//! movie1.svg …          the paper's supplementary movies, from the saved agent cd-s0 (crate::movie::specs)
//! timing.json            wall-clock seconds (the only file that differs between runs)
//! ```
//!
//! Each job is a pure function of the configuration and its (kind, seed): jobs run `run.threads`
//! at a time — on threads of this process or each in a worker process of its own ([`Workers`])
//! — and the outputs are bit-identical whatever the thread count, the workers or the order in
//! which jobs finish. Worker processes exist because burn's autodiff keeps one process-wide graph
//! registry behind a mutex that every recorded operation and every backward pass takes: two jobs
//! training in one process contend on it (measured in docs/reproduction.md, *Wall time*). A job whose file exists with the same configuration is not
//! run again, so an interrupted reproduction resumes where it stopped. `--shard I/N` runs only
//! the jobs with index `≡ I−1 (mod N)`; [`merge`] assembles the shards' `jobs/` folders.
//!
//! * this module — [`reproduce`], [`execute`] and [`assemble`];
//! * [`cache`] — the job files: a finished job is loaded, not run again;
//! * [`shard`] — [`Shard`] and [`merge`].

pub mod cache;
pub mod shard;
#[cfg(test)]
mod twin_tests;

use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

pub use cache::{Adopted, adopt_jobs};
pub use shard::{Shard, merge};

use crate::ExperimentError;
use crate::agent::train_and_evaluate;
use crate::config::Experiment;
use crate::fsio::{lock_folder, write_atomic};
use crate::jobs::{Job, JobResult, Timing};
use crate::movie::write_movies;
use crate::outputs::{self, summarize};
use cache::load_job;

fn progress_style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:>24} [{bar:30}] {pos}/{len} episodes  {elapsed_precise} ETA {eta_precise}")
        .expect("valid template")
        .progress_chars("=> ")
}

/// Where the jobs of a run execute (the results are the same bits either way).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Workers {
    /// On `run.threads` threads of this process.
    #[default]
    Threads,
    /// Each job in a child process, `run.threads` at a time: `program` with `args`, then
    /// `--run <dir> --job <name>` — a program that calls [`run_job_in`] for that folder and job
    /// (the `microbot` program's hidden `job` subcommand). The child writes the job's files; this
    /// process reads them back.
    Processes {
        /// The program to start (e.g. `std::env::current_exe()`).
        program: std::path::PathBuf,
        /// Its leading arguments (e.g. `["job"]`).
        args: Vec<std::ffi::OsString>,
    },
}

/// Run (or load) the given jobs, in parallel, writing each finished job under `dir/jobs/`;
/// returns the results in job order and the timing. The folder is locked for the call
/// ([`crate::fsio::lock_folder`]): a second run into it is refused.
pub fn execute(exp: &Experiment, dir: &Path, jobs: &[Job]) -> Result<(Vec<JobResult>, Timing), ExperimentError> {
    let _lock = lock_folder(dir)?;
    execute_locked(exp, dir, jobs, &Workers::Threads)
}

/// Train, evaluate and save one job into the run folder `dir` (whose `config.toml` the caller
/// has checked into `exp`), without taking the folder's lock: the worker-process side of
/// [`Workers::Processes`], whose parent holds the lock. Progress is logged with `tracing` every
/// 10 % of the episodes.
pub fn run_job_in(exp: &Experiment, dir: &Path, job: &Job) -> Result<(), ExperimentError> {
    let episodes = exp.episodes();
    let start = Instant::now();
    let tick = (episodes / 10).max(1);
    let report = |done: u64| {
        if done.is_multiple_of(tick) {
            let secs = start.elapsed().as_secs_f64();
            let eta = secs / done as f64 * (episodes - done) as f64;
            tracing::info!(job = %job.name(), done, of = episodes, elapsed_s = secs.round(), eta_s = eta.round(), "training");
        }
    };
    train_save(exp, dir, job, &report, start).map(|_| ())
}

/// Train and evaluate `job`, save its agent and its job file under `dir/jobs/`; returns the
/// result, the seconds it took from `start` and the detector's cost.
fn train_save(
    exp: &Experiment,
    dir: &Path,
    job: &Job,
    report: &dyn Fn(u64),
    start: Instant,
) -> Result<(JobResult, f64, Option<crate::jobs::DetectorCost>), ExperimentError> {
    if let Some(finished) = cache::finish_from_twin(exp, dir, job, start)? {
        return Ok(finished);
    }
    let (agent, result) = train_and_evaluate(job.clone(), exp, report)?;
    let seconds = start.elapsed().as_secs_f64();
    agent.save(&dir.join("jobs").join(job.name()))?;
    let detector = agent.detector().map(|_| agent.detector_cost());
    cache::write_job_file(dir, job, exp, &result, seconds, detector)?;
    tracing::info!(job = %job.name(), seconds = seconds.round(), contexts = agent.n_contexts(), "finished");
    Ok((result, seconds, detector))
}

/// Run job `job` in a worker process and read back what it wrote.
fn run_in_process(
    program: &Path,
    args: &[std::ffi::OsString],
    exp: &Experiment,
    dir: &Path,
    job: &Job,
) -> Result<(JobResult, f64, Option<crate::jobs::DetectorCost>), ExperimentError> {
    let status = std::process::Command::new(program)
        .args(args)
        .arg("--run")
        .arg(dir)
        .arg("--job")
        .arg(job.name())
        .stdin(std::process::Stdio::null())
        .status()
        .map_err(|source| ExperimentError::Io { path: program.to_path_buf(), source })?;
    if !status.success() {
        return Err(ExperimentError::WorkerFailed { job: job.name(), status: status.to_string() });
    }
    load_job(dir, job, exp)?.ok_or_else(|| ExperimentError::WorkerWroteNothing { job: job.name() })
}

/// The pool the jobs of a run execute on: `threads` workers.
pub(crate) fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, ExperimentError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Threads { threads, reason: e.to_string() })
}

/// [`execute`] with the folder's lock already held.
fn execute_locked(
    exp: &Experiment,
    dir: &Path,
    jobs: &[Job],
    workers: &Workers,
) -> Result<(Vec<JobResult>, Timing), ExperimentError> {
    let start = Instant::now();
    write_atomic(&dir.join("config.toml"), exp.to_toml().as_bytes())?;
    let threads = exp.threads();
    let pool = thread_pool(threads)?;
    let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
    let on_terminal = !multi.is_hidden();
    let episodes = exp.episodes();
    let timing = Mutex::new(Timing { threads, ..Timing::default() });
    tracing::info!(jobs = jobs.len(), threads, episodes, "starting");
    // A job whose kind trains as another kind's job of this list waits for it, then takes its
    // agent (`cache::finish_from_twin`): two phases, each in parallel.
    let mut waits = vec![false; jobs.len()];
    for (w, job) in waits.iter_mut().zip(jobs) {
        *w = cache::twin_of(exp, job)?.is_some_and(|twin| jobs.contains(&twin));
    }
    let run_one = |job: &Job| -> Result<JobResult, ExperimentError> {
        if let Some((result, seconds, detector)) = load_job(dir, job, exp)? {
            tracing::info!(job = %job.name(), "already finished: loaded");
            let mut t = timing.lock().expect("no panics while locked");
            t.resumed.push(job.name());
            t.jobs.push((job.name(), seconds));
            t.detectors.extend(detector.map(|d| (job.name(), d)));
            return Ok(result);
        }
        if let Workers::Processes { program, args } = workers {
            let (result, seconds, detector) = run_in_process(program, args, exp, dir, job)?;
            let mut t = timing.lock().expect("no panics while locked");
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
        let (result, seconds, detector) = train_save(exp, dir, job, &report, job_start)?;
        bar.finish_and_clear();
        let mut t = timing.lock().expect("no panics while locked");
        t.jobs.push((job.name(), seconds));
        t.detectors.extend(detector.map(|d| (job.name(), d)));
        Ok(result)
    };
    let mut results: Vec<Option<JobResult>> = vec![None; jobs.len()];
    for phase in [false, true] {
        let mine: Vec<usize> = (0..jobs.len()).filter(|&i| waits[i] == phase).collect();
        let done: Vec<Result<JobResult, ExperimentError>> =
            pool.install(|| mine.par_iter().map(|&i| run_one(&jobs[i])).collect());
        for (i, r) in mine.into_iter().zip(done) {
            results[i] = Some(r?);
        }
    }
    let results: Vec<JobResult> = results.into_iter().map(|r| r.expect("every job run in one phase")).collect();
    let mut timing = timing.into_inner().expect("no panics while locked");
    timing.jobs.sort_by(|a, b| a.0.cmp(&b.0));
    timing.detectors.sort_by(|a, b| a.0.cmp(&b.0));
    timing.resumed.sort();
    timing.total_seconds = start.elapsed().as_secs_f64();
    Ok((results, timing))
}

/// Write the CSVs, `summary.json` and `timing.json` of a complete set of results, then draw the
/// figures and the report.
/// The study's time is measured here and added to the timing written.
pub fn assemble(exp: &Experiment, dir: &Path, results: &[JobResult], timing: &Timing) -> Result<(), ExperimentError> {
    let mut summary = summarize(results, exp);
    let started = Instant::now();
    summary.study = crate::studies::conduct(exp, dir, results)?;
    let mut timing = timing.clone();
    if summary.study.is_some() {
        timing.study_seconds = Some(started.elapsed().as_secs_f64());
    }
    outputs::write(dir, results, &summary, exp)?;
    let json = serde_json::to_string_pretty(&timing).expect("timing serialises");
    write_atomic(&dir.join("timing.json"), json.as_bytes())?;
    write_movies(exp, dir)?;
    outputs::render(dir, &summary, exp, Some(&timing))
}

/// The whole reproduction: every job, then the outputs. With a shard, only that shard's jobs
/// (assemble them with [`merge`]).
pub fn reproduce(exp: &Experiment, dir: &Path, shard: Option<Shard>) -> Result<Timing, ExperimentError> {
    reproduce_with(exp, dir, shard, &Workers::Threads, None)
}

/// [`reproduce`] with the jobs on the given [`Workers`], first taking over what the run folder
/// `agents_from` holds of them ([`adopt_jobs`]: jobs copied whole, trained agents evaluated
/// here); the timing and REPORT.md say what was taken.
pub fn reproduce_with(
    exp: &Experiment,
    dir: &Path,
    shard: Option<Shard>,
    workers: &Workers,
    agents_from: Option<&Path>,
) -> Result<Timing, ExperimentError> {
    let adopted = agents_from.map(|from| adopt_jobs(exp, from, dir).map(|a| (from, a))).transpose()?;
    let _lock = lock_folder(dir)?;
    let (results, mut timing) = execute_locked(exp, dir, &shard::jobs(exp, shard), workers)?;
    if let Some((from, a)) = adopted {
        timing.total_seconds += a.seconds;
        timing.adopted = Some(crate::jobs::AdoptedTiming {
            from: from.display().to_string(),
            copied: a.copied.len(),
            evaluated: a.evaluated.len(),
            seconds: a.seconds,
        });
    }
    if shard.is_none() {
        assemble(exp, dir, &results, &timing)?;
    } else {
        let json = serde_json::to_string_pretty(&timing).expect("timing serialises");
        write_atomic(&dir.join("timing.json"), json.as_bytes())?;
    }
    Ok(timing)
}
