//! `microbot figures`: redraw the figures and `REPORT.md` of an output folder from its files.

use std::path::PathBuf;

use experiments::config::ExperimentConfig;

/// The arguments of `microbot figures`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folder of a reproduction.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Write REPORT.md only, from summary.json, config.toml and timing.json (for a folder without
    /// the figures' CSV files, such as the committed ones in docs/results).
    #[arg(long, conflicts_with = "movies")]
    report_only: bool,
    /// Redraw the study's outputs only (`study.csv` and its figures) from summary.json (for a
    /// committed folder, after a change of how its study is drawn).
    #[arg(long, conflicts_with_all = ["movies", "report_only"])]
    study_only: bool,
    /// Also film the supplementary movies again from the saved agent `jobs/cd-s0` (they are made
    /// from the agent, not from the CSV/JSON: after a change of how movies are drawn).
    #[arg(long)]
    movies: bool,
}

/// `microbot figures`: a folder without a run's configuration is refused before anything (the
/// lock file included) is written into it.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::init_tracing(false);
    let out = args.out.clone();
    ExperimentConfig::from_run_folder(&out)?;
    let _lock = experiments::fsio::lock_folder(&out)?;
    if args.study_only {
        experiments::outputs::study_folder(&out)?;
        eprintln!("the study's outputs redrawn in {}", out.display());
        return Ok(());
    }
    if args.report_only {
        experiments::outputs::report_folder(&out)?;
        eprintln!("REPORT.md rewritten in {}", out.display());
        return Ok(());
    }
    experiments::outputs::render_folder(&out)?;
    if args.movies {
        let exp = ExperimentConfig::from_run_folder(&out)?.check()?;
        experiments::movie::write_movies(&exp, &out)?;
        eprintln!("movies filmed again from jobs/cd-s0 in {}", out.display());
    }
    eprintln!("figures and REPORT.md redrawn in {}", out.display());
    Ok(())
}
