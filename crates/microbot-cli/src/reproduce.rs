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
    /// Worker threads (overrides run.threads; results do not depend on it).
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
}

/// `microbot reproduce`: trains (or resumes) the jobs, writes every output, reports the time.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::init_tracing(true);
    let Args { experiment, out, shard, threads } = args;
    let mut cfg = experiment.load()?;
    if let Some(t) = threads {
        cfg.run.threads = t;
    }
    let exp = cfg.check().with_context(|| experiment.name())?;
    let shard = shard.map(|s| s.parse::<Shard>()).transpose()?;
    let timing = reproduce::reproduce(&exp, &out, shard)?;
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
