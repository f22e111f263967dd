//! `microbot evaluate`: a trained agent through a test schedule, every step as CSV.

use std::path::PathBuf;

use anyhow::Context as _;
use experiments::agent::Agent;
use experiments::config::ExperimentConfig;
use experiments::jobs::{AgentKind, Job};
use experiments::text::abbreviated;

/// The arguments of `microbot evaluate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The output folder of `train` or `reproduce`.
    #[arg(long, default_value = "results")]
    run: PathBuf,
    /// The job, e.g. cd-s0, viscous_specialist-s2.
    #[arg(long)]
    job: String,
    /// The test schedule, by name (`[[evaluation.tests]]`; the paper: fig4a, fig4b, fig5).
    #[arg(long, default_value = "fig4a")]
    test: String,
    /// Number of steps (default: the test's own length, `evaluation.steps` unless it sets `steps`).
    #[arg(long, allow_hyphen_values = true)]
    steps: Option<u64>,
}

/// `microbot evaluate`: prints `step,medium,displacement,context,event`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let Args { run, job, test, steps } = args;
    let mut cfg = ExperimentConfig::from_run_folder(&run)?;
    if let Some(n) = steps {
        cfg.evaluation.steps = n;
    }
    let exp = cfg.check()?;
    let kinds: Vec<String> = AgentKind::all(&exp).iter().map(AgentKind::name).collect();
    let parsed = Job::from_name(&job).filter(|j| AgentKind::all(&exp).contains(&j.kind)).with_context(|| {
        format!(
            "--job {}: expected KIND-sSEED with KIND one of {}, or cd+MODEL-sSEED for an ablation",
            abbreviated(&job),
            kinds.join(", ")
        )
    })?;
    let exp = parsed.experiment(&exp);
    let mut test = crate::find_test(&exp, &test)?.clone();
    if let Some(n) = steps {
        test.steps = n; // checked above as evaluation.steps
    }
    let agent = Agent::load(&parsed, &exp, &run.join("jobs").join(&job))?;
    let tr = experiments::agent::trace(&agent, exp.cycle()[0], &test, &exp)?;
    crate::print_stdout(&experiments::outputs::trace_csv(&tr, &exp))
}
