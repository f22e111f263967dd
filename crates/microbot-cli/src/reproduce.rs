//! `microbot reproduce`: every job of a configuration (or one shard of them), then the outputs.

use std::path::PathBuf;

use anyhow::Context as _;
use experiments::reproduce::{self, Shard};

use crate::ExperimentArgs;

/// The arguments of `microbot reproduce`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    experiment: ExperimentArgs,
    /// Output folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Run only slice I of N of the (kind, seed) jobs, e.g. 2/5; assemble with `merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Jobs at a time (overrides run.threads; results do not depend on it).
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// Where the jobs run: each in a worker process of its own (the default: burn's autodiff
    /// serialises threads of one process on a lock) or on threads of this process. Results are
    /// the same bits either way.
    #[arg(long, value_enum, default_value_t = WorkerChoice::Processes)]
    workers: WorkerChoice,
    /// Take over the finished jobs of another run folder, e.g. the paper's, without training
    /// them again: a job of the same configuration but for the study is copied (its job file and
    /// saved agent), a job whose training was the same (other media, tests or evaluation) has its
    /// saved agent evaluated here in this configuration's media and tests.
    #[arg(long, value_name = "DIR")]
    agents_from: Option<PathBuf>,
}

/// `--workers`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkerChoice {
    /// One process per job.
    Processes,
    /// Threads of this process.
    Threads,
}

/// `microbot reproduce`: trains (or resumes) the jobs, writes every output, reports the time.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::init_tracing(true);
    let Args { experiment, out, shard, threads, workers, agents_from } = args;
    if let Some(mut planar) = experiment.planar()? {
        if shard.is_some() || agents_from.is_some() || workers != WorkerChoice::Processes {
            anyhow::bail!("{}: a planar study takes --out and --threads only", experiment.name());
        }
        if let Some(t) = threads {
            planar.run.threads = t;
        }
        let study = planar.check().with_context(|| experiment.name())?;
        return run_planar(&study, &out);
    }
    let mut cfg = experiment.load()?;
    if let Some(t) = threads {
        cfg.run.threads = t;
    }
    let exp = cfg.check().with_context(|| experiment.name())?;
    let shard = shard.map(|s| s.parse::<Shard>()).transpose()?;
    let workers = match workers {
        WorkerChoice::Threads => reproduce::Workers::Threads,
        WorkerChoice::Processes => reproduce::Workers::Processes {
            program: std::env::current_exe().context("the path of this program (for its worker processes)")?,
            args: vec!["job".into()],
        },
    };
    if let Some(from) = &agents_from
        && !from.join("jobs").is_dir()
    {
        anyhow::bail!("--agents-from {}: not a run folder (no jobs/ in it)", from.display());
    }
    let timing = reproduce::reproduce_with(&exp, &out, shard, &workers, agents_from.as_deref())?;
    if let Some(a) = &timing.adopted {
        eprintln!(
            "from {}: {} jobs copied, {} trained agents evaluated here in {:.1} s",
            a.from, a.copied, a.evaluated, a.seconds
        );
    }
    let what = if shard.is_some() { "shard finished; assemble with `microbot merge`" } else { "done" };
    eprintln!(
        "{what}: {} jobs ({} resumed) in {:.1} s on {} threads; outputs in {}",
        timing.jobs.len(),
        timing.resumed.len(),
        timing.total_seconds,
        timing.threads,
        out.display()
    );
    Ok(())
}

/// A planar study ([`experiments::planar`]): every seed, then the table and the verdicts.
fn run_planar(study: &experiments::planar::PlanarStudy, out: &std::path::Path) -> anyhow::Result<()> {
    let start = std::time::Instant::now();
    let outcomes = experiments::planar::run(study, out)?;
    let rows: Vec<_> = outcomes.iter().map(experiments::planar::SeedRow::of).collect();
    let v = experiments::planar::verdicts(&rows);
    let (m, lo, hi) = v.success;
    eprintln!(
        "P1 mean success {m:.3} [{lo:.3}, {hi:.3}]: {}; P2 time within 2x: {}",
        v.p1,
        v.p2.unwrap_or("no course reached")
    );
    eprintln!(
        "done: {} seeds in {:.1} s on {} threads; outputs in {}",
        outcomes.len(),
        start.elapsed().as_secs_f64(),
        study.config().run.threads,
        out.display()
    );
    Ok(())
}
