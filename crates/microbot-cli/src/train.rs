//! `microbot train`: one agent of a configuration — a kind and a seed index, optionally the
//! detecting agent with another partial model — trained, scored and run through the tests.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use experiments::jobs::{AgentKind, Job};
use experiments::text::abbreviated;
use experiments::world::PartialModelKind;

use crate::ExperimentArgs;

/// The arguments of `microbot train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    experiment: ExperimentArgs,
    /// Agent kind, one of the configuration's (an unknown one is refused with their list).
    #[arg(long, long_help = format!(
        "Agent kind, one of the configuration's (an unknown one is refused with their list): {}. \
         The baselines and oracles come with two or more media in the cycle, `history` with \
         training.history_steps > 0, `oracle_fresh` with training.fresh_oracle, `adaptive` with \
         [detection.adaptive], `recurrent` with [training.recurrent].",
        experiments::kinds::names_help()
    ))]
    kind: String,
    /// Partial model of a detecting agent instead of the configured one: ensemble,
    /// polynomialN or kinematicN (an ablation job, `cd+MODEL-sSEED`).
    #[arg(long)]
    model: Option<String>,
    /// Seed index (0 ≤ SEED < run.seeds).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    seed: usize,
    /// Output folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

/// `microbot train`: runs the job into `--out` and prints what it measured.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::init_tracing(true);
    let Args { experiment, kind, model, seed, out } = args;
    let exp = experiment.load()?.check().with_context(|| experiment.name())?;
    if seed >= exp.seeds() {
        anyhow::bail!("--seed {seed}: the configuration has run.seeds = {}", exp.seeds());
    }
    let kind = crate::find_kind(&exp, &kind)?;
    let model = match model {
        None => None,
        Some(_) if kind != AgentKind::ContextDetecting => {
            anyhow::bail!("--model: only the detecting agent (--kind cd) has a partial model")
        }
        Some(label) => Some(PartialModelKind::from_label(&label).with_context(|| {
            format!("--model {}: expected ensemble, polynomialN or kinematicN (N the degree)", abbreviated(&label))
        })?),
    };
    let job = Job { kind: kind.clone(), seed_index: seed, model };
    if let Some(label) = model.map(|m| m.label()) {
        job.experiment(&exp).with_context(|| format!("--model {label}"))?;
    }
    let (results, timing) = experiments::reproduce::execute(&exp, &out, std::slice::from_ref(&job))?;
    let r = &results[0];
    let mut report = String::new();
    let mean = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64;
    let _ = writeln!(report, "job {} ({:.1} s)", job.name(), timing.total_seconds);
    let rewards: Vec<String> = exp
        .training_media()
        .iter()
        .zip(&r.scores)
        .map(|(&m, sc)| format!("{} {:.4}", exp.media()[m].name, mean(sc)))
        .collect();
    let _ = writeln!(report, "deterministic episode reward: {}", rewards.join(", "));
    let _ = writeln!(report, "contexts: {}", r.training.context_media.len());
    if kind.detects() {
        let delays: Vec<String> =
            r.training.detection.delays().iter().map(|d| d.map_or("missed".into(), |d| d.to_string())).collect();
        let _ = writeln!(report, "training detection delays (steps): {}", delays.join(" "));
    }
    for (id, tr) in &r.tests {
        let _ = writeln!(report, "{}: final displacement {:.3}", id, tr.displacement.last().copied().unwrap_or(0.0));
    }
    let _ = writeln!(report, "saved under {}", out.join("jobs").display());
    crate::print_stdout(&report)
}
