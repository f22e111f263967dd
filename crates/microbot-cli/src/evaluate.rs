//! `microbot evaluate`: a trained agent through a test schedule, every step as CSV.
//!
//! The columns are `step,medium,displacement,context,event`; with `--transitions` the step's
//! transition as the agent's partial models saw it follows: the arm lengths before the step
//! `L1,…`, the rates the physics applied `a1,…` and the reward, in `f64` shortest round-trip form
//! — a stream `microbot detect --x L1,L2,a1,a2 --y reward` reads as it is.

use std::fmt::Write as _;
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
    /// Also print each step's transition: the arm lengths before it (L1,…), the applied rates
    /// (a1,…) and the reward, exactly as the detector saw them.
    #[arg(long)]
    transitions: bool,
}

/// `microbot evaluate`: prints `step,medium,displacement,context,event` (and with
/// `--transitions` `L1,…,a1,…,reward`).
pub fn run(args: Args) -> anyhow::Result<()> {
    let Args { run, job, test, steps, transitions } = args;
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
    let exp = parsed.experiment(&exp)?;
    let mut test = crate::find_test(&exp, &test)?.clone();
    if let Some(n) = steps {
        test.steps = n; // checked above as evaluation.steps
    }
    let agent = Agent::load(&parsed, &exp, &run.join("jobs").join(&job))?;
    if !transitions {
        let tr = experiments::agent::trace(&agent, exp.cycle()[0], &test, &exp)?;
        return crate::print_stdout(&experiments::outputs::trace_csv(&tr, &exp));
    }
    let mut rows = Vec::with_capacity(test.steps as usize);
    let tr = experiments::agent::trace_with(&agent, exp.cycle()[0], &test, &exp, |_, d| {
        let mut row: String = d.input.iter().map(|v| format!(",{v}")).collect();
        let _ = write!(row, ",{}", d.reward);
        rows.push(row);
    })?;
    let arms = exp.arms();
    let mut out = String::from(experiments::outputs::TRACE_COLUMNS);
    for prefix in ["L", "a"] {
        for i in 1..=arms {
            let _ = write!(out, ",{prefix}{i}");
        }
    }
    out.push_str(",reward\n");
    for (line, row) in experiments::outputs::trace_csv(&tr, &exp).lines().skip(1).zip(&rows) {
        let _ = writeln!(out, "{line}{row}");
    }
    crate::print_stdout(&out)
}
