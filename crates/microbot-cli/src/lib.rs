//! # microbot-cli — the `microbot` program
//!
//! One module per subcommand, each with its clap arguments (`Args`) and its `run`:
//!
//! * [`simulate`] — a sphere chain driven by a CSV of arm rates (the physicist's entry point);
//! * [`detect`] — the change-point detector of `context-detect` over the rows of any CSV;
//! * [`reproduce`] — every job of a configuration, then the figures and the report;
//! * [`train`] — one agent (a kind and a seed) of a configuration;
//! * [`evaluate`] — a trained agent through a test schedule, as CSV;
//! * [`animate`] — an SVG movie of a prescribed gait or of a trained agent;
//! * [`figures`] — redraw the figures and the report of an output folder;
//! * [`merge`] — assemble the outputs of shard runs.
//!
//! Shared argument groups are flattened once: [`ExperimentArgs`] (`--profile` / `--config`) and
//! [`simulate::ChainArgs`] (the chain options of `simulate` and `animate --actions`). [`csvio`]
//! reads user CSV with errors that name the line and column. Errors reach `main` as
//! `anyhow::Error` and are printed on one line.

pub mod animate;
pub mod compare;
pub mod config;
pub mod csvio;
pub mod detect;
pub mod evaluate;
pub mod figures;
pub mod job;
pub mod merge;
pub mod reproduce;
pub mod simulate;
pub mod train;

use std::path::PathBuf;

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use experiments::config::{Experiment, ExperimentConfig, TestDef};
use experiments::jobs::AgentKind;
use experiments::text::abbreviated;

/// The program's arguments.
#[derive(Parser, Debug)]
#[command(name = "microbot", version, about = "Adaptive micro-locomotion: simulate, detect, train")]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate a sphere chain driven by a table of arm rates.
    ///
    /// ACTIONS is CSV with a header `a1,a2,…` (one column per arm) and one row per action step of
    /// duration 0.1; each rate is clipped to [-1, 1] and so that its arm stays in [0.6, 1].
    /// Standard output is CSV `step,x1,…,xN,L1,…,L(N-1),reward`: step 0 is the initial state (sphere 1
    /// at x = 0, reward 0), then one row per action; the reward is the centroid displacement. Floats
    /// are printed in their shortest round-trip form. Nothing is printed if any input is invalid.
    ///
    /// Example: printf 'a1,a2\n-1,0\n1,-1\n0,1\n' | microbot simulate --medium friction --init 1,1 --actions -
    #[command(verbatim_doc_comment)]
    Simulate(simulate::Args),
    /// Detect changes of context in the rows of a CSV file (high-confidence MCUSUM).
    ///
    /// Each row is a transition; the --x columns are the inputs and the --y columns the targets of
    /// one Bayesian linear-Gaussian partial model (polynomial features up to --degree) per context.
    /// Without --x each context's model is a Gaussian of the --y columns.
    /// Standard output is CSV `step,context,event,w_max,change_at`: one row per input row (step
    /// counts from 1), event is none, switch (back to a known context) or new (a new context was
    /// created), context is the active context after the row (the first is 0), w_max the largest
    /// CUSUM statistic, and change_at (on events) the row where the new segment is estimated to
    /// begin. Only the named columns are read; --time COL carries a text column (a date) through
    /// after step; --skip-bad leaves out rows with a blank or non-numeric used cell (counted on
    /// standard error) instead of refusing the file. Statistics move only once the current model
    /// has more than --min-samples samples and epistemic uncertainty below --sigma-max. Unset
    /// values come from --preset: `any` (default: scale-free, for any stream) or `mbcd` (Alegre
    /// et al.'s, in the robot's units).
    #[command(verbatim_doc_comment)]
    Detect(detect::Args),
    /// Reproduce the paper: train every agent, evaluate it, write CSVs, SVGs and REPORT.md.
    ///
    /// Runs the paper-scale profile unless another --profile (quick, or one of the studies) or
    /// --config FILE is given. Finished jobs are kept under OUT/jobs and not run again when the
    /// command is repeated.
    Reproduce(reproduce::Args),
    /// Train one agent (a kind and a seed index of a configuration), score it and run it through
    /// the test schedules; the result and the agent are saved under OUT/jobs.
    Train(train::Args),
    /// Run a trained agent (deterministic policy, detector live, no learning but the adaptive
    /// kind's in the contexts it opens, as in its tests) through a test schedule; standard output is CSV `step,medium,displacement,context,event` (with
    /// --transitions also `L1,…,a1,…,reward`: what the detector saw, for `microbot detect`).
    Evaluate(evaluate::Args),
    /// Animate the robot as an SVG movie that plays in any browser (no JavaScript).
    ///
    /// Either a prescribed gait (--actions FILE with --medium, --init, … as for `simulate`), or a
    /// trained agent (--run DIR --job ID) driven deterministically through a test schedule (--test)
    /// or one medium (--medium viscous|friction), its detector live. Frames are interpolated within
    /// each step by the physics itself; displacements are true to scale (--zoom magnifies).
    ///
    /// Example: printf 'a1,a2\n-1,0\n1,-1\n0,1\n' | microbot animate --medium friction --init 1,1 --actions - --out crawl.svg
    #[command(verbatim_doc_comment)]
    Animate(Box<animate::Args>),
    /// Print the configuration a command would run, resolved (a profile's `extends` laid out,
    /// every key written) and checked: the text a run writes to its folder's config.toml.
    Config(config::Args),
    /// Redraw the SVG figures and REPORT.md of an output folder from its CSV and JSON files.
    Figures(figures::Args),
    /// Draw the noise sweeps of runs trained at different k_BT in one figure (noise-trained.svg).
    CompareNoise(compare::Args),
    /// Assemble the outputs from the folders of shard runs (same configuration).
    Merge(merge::Args),
    /// List the shipped profiles (`--profile NAME`), one a line with its title.
    Profiles,
    /// One job of a run folder, in a worker process of `reproduce` (internal).
    #[command(hide = true)]
    Job(job::Args),
}

/// Run the subcommand `cli` names.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Detect(a) => detect::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Train(a) => train::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Animate(a) => animate::run(*a),
        Command::Config(a) => config::run(a),
        Command::Figures(a) => figures::run(a),
        Command::CompareNoise(a) => compare::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Profiles => print_stdout(&profiles_list()),
        Command::Job(a) => job::run(a),
    }
}

/// A shipped configuration profile (`--profile NAME`): a file of `configs/` without `.toml`,
/// checked against the profiles `experiments` ships ([`experiments::config::profiles::SHIPPED`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Profile(&'static str);

impl Profile {
    /// The paper's experiment at its scale (the default).
    pub const PAPER: Profile = Profile("paper");

    /// The profile's name: its file in `configs/` without `.toml`, as `--profile` spells it.
    pub fn name(&self) -> &'static str {
        self.0
    }

    /// `--profile`'s parser: a shipped name, or an error naming the closest one and how to list
    /// them all.
    pub fn parse(name: &str) -> Result<Profile, String> {
        use experiments::config::profiles::{all, closest};
        if let Some((n, _)) = all().find(|(n, _)| *n == name) {
            return Ok(Profile(n));
        }
        let hint = closest(name).map_or(String::new(), |c| format!("the closest is `{c}`; "));
        Err(format!("no such profile ({hint}`microbot profiles` lists them)"))
    }
}

/// `microbot profiles`: every shipped profile, one a line, with its title.
pub fn profiles_list() -> String {
    use experiments::config::profiles::{all, title};
    let width = all().map(|(n, _)| n.len()).max().unwrap_or(0);
    all().map(|(n, _)| format!("{n:width$}  {}\n", title(n).unwrap_or_default())).collect()
}

/// `--profile` / `--config`: which experiment a command runs.
#[derive(clap::Args, Debug)]
pub struct ExperimentArgs {
    /// A shipped profile: paper (default), quick (a smoke run: one seed, 3000 episodes), or one of
    /// the studies of docs/studies.md (`microbot profiles` lists them with their titles; their
    /// wall times are in each study's REPORT.md).
    #[arg(long, conflicts_with = "config", value_parser = Profile::parse)]
    profile: Option<Profile>,
    /// An experiment configuration (TOML; see configs/paper.toml for every knob).
    #[arg(long)]
    config: Option<PathBuf>,
}

impl ExperimentArgs {
    /// The configuration of `--config FILE` or `--profile` (the paper's by default).
    pub fn load(&self) -> anyhow::Result<ExperimentConfig> {
        match &self.config {
            // An unreadable file names itself; any other error gets the file's name in front.
            Some(path) => ExperimentConfig::from_file(path).map_err(|e| match e {
                e @ experiments::ExperimentError::Io { .. } => anyhow::Error::from(e),
                e => anyhow::Error::from(e).context(path.display().to_string()),
            }),
            None => Ok(ExperimentConfig::profile(self.profile.as_ref().unwrap_or(&Profile::PAPER).name())?),
        }
    }

    /// The planar study `--profile` or `--config` names, if it is one (a profile of
    /// `configs/planar/`, or a file with a `[planar]` table).
    pub fn planar(&self) -> anyhow::Result<Option<experiments::planar::PlanarStudyConfig>> {
        use experiments::planar::{PlanarStudyConfig, is_planar};
        let text = match (&self.config, &self.profile) {
            (Some(path), _) => {
                let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
                if !is_planar(&text) {
                    return Ok(None);
                }
                text
            }
            (None, Some(p)) => match experiments::config::profiles::planar(p.name()) {
                Some(text) => text.to_string(),
                None => return Ok(None),
            },
            (None, None) => return Ok(None),
        };
        Ok(Some(PlanarStudyConfig::from_toml(&text).with_context(|| self.name())?))
    }

    /// The configuration's name in a message: its file, or the shipped profile.
    pub fn name(&self) -> String {
        match &self.config {
            Some(p) => p.display().to_string(),
            None => format!("profile {}", self.profile.as_ref().unwrap_or(&Profile::PAPER).name()),
        }
    }
}

/// Log to standard error with `tracing` (`RUST_LOG` overrides); on a terminal, with
/// `quiet_on_terminal`, only warnings (the progress bars say the rest).
pub fn init_tracing(quiet_on_terminal: bool) {
    use std::io::IsTerminal;
    let default = if quiet_on_terminal && std::io::stderr().is_terminal() { "warn" } else { "info" };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .try_init();
}

/// The test named `name` in `exp` (an error listing the tests otherwise).
pub fn find_test<'a>(exp: &'a Experiment, name: &str) -> anyhow::Result<&'a TestDef> {
    exp.test(name).with_context(|| {
        let known: Vec<&str> = exp.tests().iter().map(|t| t.name.as_str()).collect();
        format!("--test {}: the configuration's tests are {}", abbreviated(name), known.join(", "))
    })
}

/// The agent kind named `name` in `exp` (an error listing the kinds otherwise).
pub fn find_kind(exp: &Experiment, name: &str) -> anyhow::Result<AgentKind> {
    let kinds = AgentKind::all(exp);
    AgentKind::from_name(name).filter(|k| kinds.contains(k)).with_context(|| {
        let known: Vec<String> = kinds.iter().map(AgentKind::name).collect();
        format!("--kind {}: expected one of {}", abbreviated(name), known.join(", "))
    })
}

/// Write a command's output to standard output. A reader that stops early (`microbot evaluate … |
/// head`) closes the pipe: that is the reader's choice, not an error, so the rest is dropped
/// quietly and the exit status is 0.
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("writing standard output"),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--profile` takes exactly the profiles `experiments` ships, under their file names, and
    /// refuses another name in one short line naming the closest.
    #[test]
    fn the_profile_choices_are_the_shipped_profiles() {
        for (name, _) in experiments::config::profiles::all() {
            assert_eq!(Profile::parse(name).unwrap().name(), name);
        }
        let err = Profile::parse("study-nosie").unwrap_err();
        assert_eq!(err, "no such profile (the closest is `study-noise`; `microbot profiles` lists them)");
        assert!(Profile::parse("nosuch").unwrap_err().len() < 100);
    }
}
