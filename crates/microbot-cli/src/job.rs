//! `microbot job` (hidden): one job of a run folder, trained into it by a worker process that
//! `microbot reproduce` started (`experiments::reproduce::Workers::Processes`). The parent holds
//! the folder's lock and has written its `config.toml`; the worker reads that configuration,
//! trains, evaluates and saves the job's files, and exits.

use std::path::PathBuf;

use anyhow::Context as _;
use experiments::ExperimentConfig;
use experiments::jobs::Job;
use experiments::text::abbreviated;

/// The arguments of `microbot job`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run folder (its `config.toml` is the configuration).
    #[arg(long)]
    run: PathBuf,
    /// The job, e.g. cd-s0, oracle-s3, cd+kinematic2-s1.
    #[arg(long)]
    job: String,
}

/// `microbot job`: trains the job into the folder.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::init_tracing(true);
    let Args { run, job } = args;
    let exp = ExperimentConfig::from_run_folder(&run)?.check()?;
    let parsed = Job::from_name(&job)
        .filter(|j| experiments::jobs::Job::all(&exp).contains(j))
        .with_context(|| format!("--job {}: not a job of {}", abbreviated(&job), run.join("config.toml").display()))?;
    experiments::reproduce::run_job_in(&exp, &run, &parsed)?;
    Ok(())
}
