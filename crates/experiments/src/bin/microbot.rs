//! `microbot`: the command-line program of the micro-robot project.
//!
//! Errors are printed as one line on standard error with a non-zero exit status.

use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use context_detect::DetectorParams;
use experiments::csvio;
use experiments::detect::{self, DetectSpec};
use experiments::simulate::{self, MediumKind, SimulateSpec};
use microbot_physics::Contact;

#[derive(Parser, Debug)]
#[command(name = "microbot", version, about = "Adaptive micro-locomotion: simulate, detect, train")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MediumArg {
    Viscous,
    Friction,
    Mixed,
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
    Simulate {
        /// The medium: viscous fluid (1D Oseen), dry Coulomb friction, or mixed per-sphere contacts.
        #[arg(long, value_enum)]
        medium: MediumArg,
        /// Mixed medium only: one contact per sphere, `f` fluid, `s` substrate, `b` both (e.g. f,s,b).
        #[arg(long)]
        contacts: Option<String>,
        /// Sphere radius in units of the full arm length (default 0.1).
        #[arg(long)]
        radius: Option<f64>,
        /// Friction coefficient per sphere, in units of μ L V_c (default 1 each), e.g. 1,1,2.
        #[arg(long)]
        friction: Option<String>,
        /// Initial arm lengths L1,L2[,…] in [0.6, 1]; the chain has one more sphere than arms.
        #[arg(long)]
        init: String,
        /// CSV file of arm rates, or `-` for standard input.
        #[arg(long)]
        actions: String,
    },
    /// Detect changes of context in the rows of a CSV file (high-confidence MCUSUM).
    ///
    /// Each row is a transition; the --x columns are the inputs and the --y columns the targets of
    /// one Bayesian linear-Gaussian partial model (polynomial features up to --degree) per context.
    /// Standard output is CSV `step,context,event,w_max`: one row per input row (step counts from
    /// 1), event is none, switch (back to a known context) or new (a new context was created),
    /// context is the active context after the row (the first is 0), and w_max the largest CUSUM
    /// statistic. Statistics move only once the current model has more than --min-samples samples
    /// and epistemic uncertainty below --sigma-max.
    #[command(verbatim_doc_comment)]
    Detect {
        /// CSV file with a header, or `-` for standard input.
        #[arg(long)]
        input: String,
        /// Input columns, comma-separated (e.g. L1,L2,a1,a2).
        #[arg(long)]
        x: String,
        /// Target columns, comma-separated (e.g. reward).
        #[arg(long)]
        y: String,
        /// Target columns that enter the likelihood (default: all of --y).
        #[arg(long)]
        likelihood_on: Option<String>,
        /// Threshold h on the CUSUM statistics.
        #[arg(long, default_value_t = 100.0)]
        threshold: f64,
        /// Sensitivity of the new-context hypothesis, in standard deviations.
        #[arg(long, default_value_t = 2.0)]
        kappa: f64,
        /// Samples a context's model needs before its statistics move.
        #[arg(long, default_value_t = 5000)]
        min_samples: u64,
        /// Largest epistemic uncertainty of a trusted model.
        #[arg(long, default_value_t = 0.5)]
        sigma_max: f64,
        /// Degree of the polynomial features.
        #[arg(long, default_value_t = 2)]
        degree: usize,
    },
}

fn names(list: &str) -> Vec<String> {
    list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate { medium, contacts, radius, friction, init, actions } => {
            let init = csvio::parse_list("--init", &init).map_err(anyhow::Error::msg)?;
            let friction =
                friction.map(|f| csvio::parse_list("--friction", &f)).transpose().map_err(anyhow::Error::msg)?;
            let contacts = contacts
                .map(|c| {
                    c.split(',')
                        .map(|s| {
                            Contact::from_code(s)
                                .with_context(|| format!("--contacts: `{}` is not f, s or b", s.trim()))
                        })
                        .collect::<anyhow::Result<Vec<_>>>()
                })
                .transpose()?;
            let spec = SimulateSpec {
                medium: match medium {
                    MediumArg::Viscous => MediumKind::Viscous,
                    MediumArg::Friction => MediumKind::Friction,
                    MediumArg::Mixed => MediumKind::Mixed,
                },
                contacts,
                radius,
                friction,
                init,
            };
            simulate::build(&spec)?; // report bad options before reading the input
            let table = csvio::read_table(&actions)?;
            let out = simulate::run(&spec, &table)?;
            use std::io::Write;
            std::io::stdout().lock().write_all(out.as_bytes()).context("writing standard output")?;
            Ok(())
        }
        Command::Detect { input, x, y, likelihood_on, threshold, kappa, min_samples, sigma_max, degree } => {
            let params = DetectorParams { threshold, kappa, min_samples, sigma_max, ..DetectorParams::default() };
            params.check()?; // report bad options before reading the input
            if degree > 8 {
                anyhow::bail!("--degree must be at most 8, got {degree}");
            }
            let spec = DetectSpec {
                x: names(&x),
                y: names(&y),
                likelihood_on: likelihood_on.map(|l| names(&l)),
                degree,
                params,
            };
            let table = csvio::read_table(&input)?;
            let out = detect::run(&spec, &table)?;
            use std::io::Write;
            std::io::stdout().lock().write_all(out.as_bytes()).context("writing standard output")?;
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("{first}");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
