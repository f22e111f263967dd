//! `microbot merge`: assemble the outputs of shard runs of one configuration.

use std::path::PathBuf;

/// The arguments of `microbot merge`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder to write the assembled outputs to.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// The shard output folders.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
}

/// `microbot merge`: every job must be in one of the shard folders.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::init_tracing(false);
    experiments::reproduce::merge(&args.shards, &args.out)?;
    eprintln!("merged {} shard folders into {}", args.shards.len(), args.out.display());
    Ok(())
}
