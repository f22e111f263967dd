//! `microbot compare-noise`: the noise sweeps of runs whose agents trained at different `k_BT`,
//! in one figure.

use std::path::PathBuf;

use anyhow::Context as _;
use experiments::config::ExperimentConfig;
use experiments::studies::StudyOutcome;

/// The arguments of `microbot compare-noise`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A run folder of a noise study (`--profile study-noise`, `study-noise-trained-…`); repeat it
    /// for each training noise.
    #[arg(long = "run", required = true)]
    runs: Vec<PathBuf>,
    /// Folder to write `noise-trained.svg` and `noise-trained.csv` into.
    #[arg(long)]
    out: PathBuf,
}

/// Read each run's training `k_BT` (the largest of its training media's) and its noise rows, in
/// order of training noise, and draw them together.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut runs = vec![];
    for dir in &args.runs {
        let cfg = ExperimentConfig::from_run_folder(dir)?;
        let exp = cfg.check().with_context(|| format!("{}: config.toml", dir.display()))?;
        let train = exp.training_media().iter().map(|&m| exp.media()[m].kt).fold(0.0, f64::max);
        match StudyOutcome::from_run_folder(dir)? {
            StudyOutcome::Noise(rows) => runs.push((train, rows)),
            other => anyhow::bail!("{}: a {} study, not a noise study", dir.display(), other.kind()),
        }
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    std::fs::create_dir_all(&args.out).with_context(|| args.out.display().to_string())?;
    experiments::studies::compare_noise(&args.out, &runs)?;
    eprintln!("noise-trained.svg and noise-trained.csv written in {}", args.out.display());
    Ok(())
}
