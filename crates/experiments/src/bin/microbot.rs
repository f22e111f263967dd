//! `microbot`: the command-line program of the micro-robot project.
//!
//! Errors are printed as one line on standard error with a non-zero exit status.

// mimalloc instead of the system allocator: burn allocates a tensor per operation, and with
// glibc's malloc a training step at minibatch 64 took 25 % longer (flex, ReLU: 201–224 µs
// against 157 µs, `cargo bench -p microbot-rl`); allocation changes no result.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use context_detect::DetectorParams;
use experiments::agent::{Agent, AgentKind};
use experiments::config::{Experiment, ExperimentConfig, TestDef};
use experiments::csvio;
use experiments::detect::{self, DetectSpec};
use experiments::env::Schedule;
use experiments::models::PartialModelKind;
use experiments::records::Job;
use experiments::reproduce::{self, Shard};
use experiments::run;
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

/// The chain and medium options shared by `simulate` and `animate --actions`.
#[derive(clap::Args, Debug)]
struct ChainArgs {
    /// Mixed medium only: one contact per sphere, `f` fluid, `s` substrate, `b` both (e.g. f,s,b).
    #[arg(long)]
    contacts: Option<String>,
    /// Sphere radius in units of the full arm length (default 0.1).
    #[arg(long, allow_hyphen_values = true)]
    radius: Option<f64>,
    /// Friction coefficient per sphere, in units of μ L V_c (default 1 each), e.g. 1,1,2.
    #[arg(long, allow_hyphen_values = true)]
    friction: Option<String>,
}

impl ChainArgs {
    fn given(&self) -> bool {
        self.contacts.is_some() || self.radius.is_some() || self.friction.is_some()
    }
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
        #[command(flatten)]
        chain: ChainArgs,
        /// Initial arm lengths L1,L2[,…] in [0.6, 1]; the chain has one more sphere than arms.
        #[arg(long, allow_hyphen_values = true)]
        init: String,
        /// CSV file of arm rates, or `-` for standard input.
        #[arg(long)]
        actions: String,
        /// Brownian noise of strength k_BT (units μ L² V_c): thermal forces on the spheres in the
        /// fluid (in the viscous medium the chain diffuses as a whole with the Stokes–Einstein
        /// diffusivity k_BT / (1ᵀK1)); the dry contact is athermal (docs/physics.md §6).
        #[arg(long, allow_hyphen_values = true)]
        kt: Option<f64>,
        /// Seed of the noise stream (with --kt; the same seed gives the same output).
        #[arg(long, requires = "kt", default_value_t = 0)]
        noise_seed: u64,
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
        #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
        threshold: f64,
        /// Sensitivity of the new-context hypothesis, in standard deviations.
        #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
        kappa: f64,
        /// Samples a context's model needs before its statistics move.
        #[arg(long, default_value_t = 5000, allow_hyphen_values = true)]
        min_samples: u64,
        /// Largest epistemic uncertainty of a trusted model.
        #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
        sigma_max: f64,
        /// Degree of the polynomial features.
        #[arg(long, default_value_t = 2, allow_hyphen_values = true)]
        degree: usize,
    },
    /// Reproduce the paper: train every agent, evaluate it, write CSVs, SVGs and REPORT.md.
    ///
    /// Runs the paper-scale profile unless --profile quick or --config FILE is given. Finished
    /// jobs are kept under OUT/jobs and not run again when the command is repeated.
    Reproduce {
        /// A shipped profile: paper (default), quick (a smoke run of a few minutes), or one of the
        /// studies of docs/studies.md (2–4 minutes each).
        #[arg(long, conflicts_with = "config")]
        profile: Option<Profile>,
        /// An experiment configuration (TOML; see configs/paper.toml for every knob).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Run only slice I of N of the (kind, seed) jobs, e.g. 2/5; assemble with `merge`.
        #[arg(long)]
        shard: Option<String>,
        /// Worker threads (overrides run.threads; results do not depend on it).
        #[arg(long, allow_hyphen_values = true)]
        threads: Option<usize>,
    },
    /// Train one agent (a kind and a seed index of a configuration), score it and run it through
    /// the test schedules; the result and the agent are saved under OUT/jobs.
    Train {
        /// A shipped profile: paper (default), quick, or a study.
        #[arg(long, conflicts_with = "config")]
        profile: Option<Profile>,
        /// An experiment configuration (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Agent kind: cd, or MEDIUM_specialist for a medium of the configuration's training
        /// cycle (the paper: viscous_specialist, friction_specialist).
        #[arg(long)]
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
    },
    /// Run a trained agent (deterministic policy, detector live, no learning) through a test
    /// schedule; standard output is CSV `step,medium,displacement,context,event`.
    Evaluate {
        /// The output folder of `train` or `reproduce`.
        #[arg(long, default_value = "results")]
        run: PathBuf,
        /// The job, e.g. cd-s0, viscous_specialist-s2.
        #[arg(long)]
        job: String,
        /// The test schedule, by name (`[[evaluation.tests]]`; the paper: fig4a, fig4b, fig5).
        #[arg(long, default_value = "fig4a")]
        test: String,
        /// Number of steps (default: evaluation.steps of the run's configuration).
        #[arg(long, allow_hyphen_values = true)]
        steps: Option<u64>,
    },
    /// Animate the robot as an SVG movie that plays in any browser (no JavaScript).
    ///
    /// Either a prescribed gait (--actions FILE with --medium, --init, … as for `simulate`), or a
    /// trained agent (--run DIR --job ID) driven deterministically through a test schedule (--test)
    /// or one medium (--medium viscous|friction), its detector live. Frames are interpolated within
    /// each step by the physics itself; displacements are true to scale (--zoom magnifies).
    ///
    /// Example: printf 'a1,a2\n-1,0\n1,-1\n0,1\n' | microbot animate --medium friction --init 1,1 --actions - --out crawl.svg
    #[command(verbatim_doc_comment)]
    Animate {
        /// CSV file of arm rates (as `simulate`), or `-` for standard input.
        #[arg(long, conflicts_with_all = ["run", "job", "test"], requires = "init")]
        actions: Option<String>,
        /// The medium: of the prescribed gait (viscous, friction, mixed), or the one medium the
        /// agent moves in.
        #[arg(long, value_enum)]
        medium: Option<MediumArg>,
        #[command(flatten)]
        chain: ChainArgs,
        /// Initial arm lengths of the prescribed gait.
        #[arg(long, allow_hyphen_values = true)]
        init: Option<String>,
        /// The output folder of `train` or `reproduce` holding the agent.
        #[arg(long, requires = "job")]
        run: Option<PathBuf>,
        /// The job, e.g. cd-s0.
        #[arg(long, requires = "run")]
        job: Option<String>,
        /// The test schedule the agent follows, by name (instead of --medium).
        #[arg(long, conflicts_with = "medium")]
        test: Option<String>,
        /// Steps the agent takes (default: evaluation.steps for --test, 200 in one medium).
        #[arg(long, allow_hyphen_values = true)]
        steps: Option<u64>,
        /// Output SVG file, or `-` for standard output.
        #[arg(long, default_value = "-")]
        out: String,
        /// Frames per action step.
        #[arg(long, default_value_t = 4, allow_hyphen_values = true)]
        frames_per_step: usize,
        /// Playing time of one action step, in seconds.
        #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
        seconds_per_step: f64,
        /// Magnification over the default scale (twice the chain fits the width).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        zoom: f64,
        /// Picture width in pixels.
        #[arg(long, default_value_t = 960, allow_hyphen_values = true)]
        width: u32,
        /// Title shown in the picture.
        #[arg(long)]
        title: Option<String>,
        /// Write only frame K as a still picture (frame 0 is the start; FRAMES_PER_STEP per step).
        #[arg(long, allow_hyphen_values = true)]
        frame: Option<usize>,
    },
    /// Redraw the SVG figures and REPORT.md of an output folder from its CSV and JSON files.
    Figures {
        /// Output folder of a reproduction.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// Assemble the outputs from the folders of shard runs (same configuration).
    Merge {
        /// Folder to write the assembled outputs to.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// The shard output folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

/// The configuration of --config FILE or --profile.
fn load_config(profile: Option<Profile>, config: Option<&PathBuf>) -> anyhow::Result<ExperimentConfig> {
    match config {
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
            ExperimentConfig::from_toml(&text).with_context(|| format!("{}", path.display()))
        }
        None => Ok(ExperimentConfig::from_toml(profile_text(profile.unwrap_or(Profile::Paper)))?),
    }
}

/// The configuration's name in a message: its file, or the shipped profile.
fn config_name(profile: Option<Profile>, config: Option<&PathBuf>) -> String {
    match config {
        Some(p) => p.display().to_string(),
        None => format!("profile {:?}", profile.unwrap_or(Profile::Paper)).to_lowercase(),
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Profile {
    Paper,
    Quick,
    /// Study: fluid, dry friction and a lubricated substrate.
    StudyThreeMedia,
    /// Study: crossing fluid↔substrate interfaces.
    StudyCrossing,
    /// Study: a sweep of Brownian noise.
    StudyNoise,
    /// Study: a medium approaching the fluid.
    StudySimilar,
}

/// The shipped profiles, embedded so the program runs from any folder.
fn profile_text(p: Profile) -> &'static str {
    match p {
        Profile::Paper => include_str!("../../../../configs/paper.toml"),
        Profile::Quick => include_str!("../../../../configs/quick.toml"),
        Profile::StudyThreeMedia => include_str!("../../../../configs/study-three-media.toml"),
        Profile::StudyCrossing => include_str!("../../../../configs/study-crossing.toml"),
        Profile::StudyNoise => include_str!("../../../../configs/study-noise.toml"),
        Profile::StudySimilar => include_str!("../../../../configs/study-similar.toml"),
    }
}

fn init_tracing(quiet_on_terminal: bool) {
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

/// The simulation described by the `simulate` (and `animate --actions`) options.
fn simulate_spec(medium: MediumArg, chain: ChainArgs, init: &str) -> anyhow::Result<SimulateSpec> {
    let ChainArgs { contacts, radius, friction } = chain;
    let init = csvio::parse_list("--init", init).map_err(anyhow::Error::msg)?;
    let friction = friction.map(|f| csvio::parse_list("--friction", &f)).transpose().map_err(anyhow::Error::msg)?;
    let contacts = contacts
        .map(|c| {
            c.split(',')
                .map(|s| {
                    Contact::from_code(s)
                        .with_context(|| format!("--contacts: `{}` is not f, s or b", csvio::shown(s.trim())))
                })
                .collect::<anyhow::Result<Vec<_>>>()
        })
        .transpose()?;
    Ok(SimulateSpec {
        medium: match medium {
            MediumArg::Viscous => MediumKind::Viscous,
            MediumArg::Friction => MediumKind::Friction,
            MediumArg::Mixed => MediumKind::Mixed,
        },
        contacts,
        radius,
        friction,
        init,
        noise: None,
    })
}

fn medium_name(m: MediumArg) -> &'static str {
    match m {
        MediumArg::Viscous => "viscous fluid",
        MediumArg::Friction => "dry friction",
        MediumArg::Mixed => "mixed contacts",
    }
}

/// The test named `name` in `exp` (an error listing the tests otherwise).
fn find_test<'a>(exp: &'a Experiment, name: &str) -> anyhow::Result<&'a TestDef> {
    exp.tests().iter().find(|t| t.name == name).with_context(|| {
        let known: Vec<&str> = exp.tests().iter().map(|t| t.name.as_str()).collect();
        format!("--test {}: the configuration's tests are {}", csvio::shown(name), known.join(", "))
    })
}

/// The agent kind named `name` in `exp` (an error listing the kinds otherwise).
fn find_kind(exp: &Experiment, name: &str) -> anyhow::Result<AgentKind> {
    let kinds = AgentKind::all(exp);
    AgentKind::from_name(name).filter(|k| kinds.contains(k)).with_context(|| {
        let known: Vec<String> = kinds.iter().map(AgentKind::name).collect();
        format!("--kind {}: expected one of {}", csvio::shown(name), known.join(", "))
    })
}

fn names(list: &str) -> Vec<String> {
    list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate { medium, chain, init, actions, kt, noise_seed } => {
            let mut spec = simulate_spec(medium, chain, &init)?;
            spec.noise = kt.map(|kt| simulate::Noise { kt, seed: noise_seed });
            simulate::build(&spec)?; // report bad options before reading the input
            let table = csvio::read_table(&actions)?;
            let out = simulate::run(&spec, &table)?;
            print_stdout(&out)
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
            spec.detector()?; // report bad options and sizes before reading the input
            let table = csvio::read_table(&input)?;
            let out = detect::run(&spec, &table)?;
            print_stdout(&out)
        }
        Command::Reproduce { profile, config, out, shard, threads } => {
            init_tracing(true);
            let mut cfg = load_config(profile, config.as_ref())?;
            if let Some(t) = threads {
                cfg.run.threads = t;
            }
            let exp = cfg.check().with_context(|| config_name(profile, config.as_ref()))?;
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
        Command::Train { profile, config, kind, model, seed, out } => {
            init_tracing(true);
            let exp = load_config(profile, config.as_ref())?
                .check()
                .with_context(|| config_name(profile, config.as_ref()))?;
            if seed >= exp.config().run.seeds {
                anyhow::bail!("--seed {seed}: the configuration has run.seeds = {}", exp.config().run.seeds);
            }
            let kind = find_kind(&exp, &kind)?;
            let model = match model {
                None => None,
                Some(_) if kind != AgentKind::ContextDetecting => {
                    anyhow::bail!("--model: only the detecting agent (--kind cd) has a partial model")
                }
                Some(label) => Some(PartialModelKind::from_label(&label).with_context(|| {
                    format!(
                        "--model {}: expected ensemble, polynomialN or kinematicN (N the degree)",
                        csvio::shown(&label)
                    )
                })?),
            };
            let job = Job { kind: kind.clone(), seed_index: seed, model };
            if let Some(label) = model.map(|m| m.label()) {
                job.experiment(&exp).config().check().with_context(|| format!("--model {label}"))?;
            }
            let (results, timing) = reproduce::run_selected(&exp, &out, std::slice::from_ref(&job))?;
            let r = &results[0];
            use std::fmt::Write as _;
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
            let delays: Vec<String> =
                r.training.detection.delays().iter().map(|d| d.map_or("missed".into(), |d| d.to_string())).collect();
            if kind == AgentKind::ContextDetecting {
                let _ = writeln!(report, "training detection delays (steps): {}", delays.join(" "));
            }
            for (id, tr) in &r.tests {
                let _ = writeln!(
                    report,
                    "{}: final displacement {:.3}",
                    id,
                    tr.displacement.last().copied().unwrap_or(0.0)
                );
            }
            let _ = writeln!(report, "saved under {}", out.join("jobs").display());
            print_stdout(&report)
        }
        Command::Evaluate { run, job, test, steps } => {
            let mut cfg = ExperimentConfig::from_run_folder(&run)?;
            if let Some(n) = steps {
                cfg.evaluation.steps = n;
            }
            let exp = cfg.check()?;
            let kinds: Vec<String> = AgentKind::all(&exp).iter().map(AgentKind::name).collect();
            let parsed =
                Job::from_name(&job).filter(|j| AgentKind::all(&exp).contains(&j.kind)).with_context(|| {
                    format!(
                        "--job {}: expected KIND-sSEED with KIND one of {}, or cd+MODEL-sSEED for an ablation",
                        csvio::shown(&job),
                        kinds.join(", ")
                    )
                })?;
            let exp = parsed.experiment(&exp);
            let test = find_test(&exp, &test)?;
            let agent = Agent::load(parsed.kind, &exp, &run.join("jobs").join(&job))?;
            let tr = run::trace(&agent, exp.cycle()[0], test, &exp)?;
            print_stdout(&experiments::outputs::trace_csv(&tr, &exp))
        }
        Command::Animate {
            actions,
            medium,
            chain,
            init,
            run,
            job,
            test,
            steps,
            out,
            frames_per_step,
            seconds_per_step,
            zoom,
            width,
            title,
            frame,
        } => {
            use experiments::movie::{Movie, MovieOptions};
            let opts = MovieOptions { frames_per_step, seconds_per_step, zoom, width };
            let out = (out != "-").then(|| PathBuf::from(&out));
            if let Some(dir) = out.as_ref().and_then(|p| p.parent()).filter(|d| !d.as_os_str().is_empty())
                && !dir.is_dir()
            {
                anyhow::bail!("--out {}: the folder {} does not exist", out.as_ref().unwrap().display(), dir.display());
            }
            let film = match (actions, run, job) {
                (Some(actions), _, _) => {
                    let medium = medium.context("--actions needs --medium (viscous, friction or mixed)")?;
                    let spec = simulate_spec(medium, chain, init.as_deref().unwrap_or(""))?;
                    simulate::build(&spec)?; // report bad options before reading the input
                    let table = csvio::read_table(&actions)?;
                    let title = title.unwrap_or_else(|| format!("prescribed gait, {}", medium_name(medium)));
                    simulate::film(&spec, &table, &title)?
                }
                (None, Some(run), Some(job)) => {
                    if chain.given() || init.is_some() {
                        anyhow::bail!(
                            "--contacts, --radius, --friction and --init describe a prescribed gait (--actions), not an agent"
                        );
                    }
                    let cfg = ExperimentConfig::from_run_folder(&run)?;
                    let exp = cfg.check()?;
                    let parsed = Job::from_name(&job)
                        .with_context(|| format!("--job {}: not a job name", csvio::shown(&job)))?;
                    let exp = parsed.experiment(&exp);
                    let (schedule, default_steps, what) = match (test, medium) {
                        (Some(t), _) => {
                            let t = find_test(&exp, &t)?;
                            (t.schedule.clone(), exp.config().evaluation.steps, t.name.clone())
                        }
                        (None, Some(m @ (MediumArg::Viscous | MediumArg::Friction))) => {
                            let name = if matches!(m, MediumArg::Viscous) { "viscous" } else { "friction" };
                            let i = exp.medium_index(name).with_context(|| {
                                format!("--medium {name}: the run's configuration has no medium named `{name}`")
                            })?;
                            (Schedule::Fixed { medium: i }, 200, exp.media()[i].description.clone())
                        }
                        (None, Some(MediumArg::Mixed)) => {
                            anyhow::bail!(
                                "--medium mixed: a trained agent moves in viscous or friction (or use --test)"
                            )
                        }
                        (None, None) => anyhow::bail!("--run needs --test or --medium"),
                    };
                    let steps = steps.unwrap_or(default_steps);
                    if steps == 0 || steps > experiments::movie::MAX_STEPS as u64 {
                        anyhow::bail!("--steps: must be in 1..={}, got {steps}", experiments::movie::MAX_STEPS);
                    }
                    let agent = Agent::load(parsed.kind, &exp, &run.join("jobs").join(&job))?;
                    let title = title.unwrap_or_else(|| format!("{job} in {what}"));
                    run::film(&agent, schedule, steps, &exp, &title)?
                }
                _ => anyhow::bail!("animate needs --actions FILE, or --run DIR with --job ID"),
            };
            let movie = Movie::new(film, opts)?;
            let svg = match frame {
                None => movie.svg(),
                Some(k) => movie
                    .still(k)
                    .with_context(|| format!("--frame {k}: the movie has frames 0 to {}", movie.frames().len() - 1))?,
            };
            match out {
                None => print_stdout(&svg),
                Some(path) => Ok(experiments::fsio::write_atomic(&path, svg.as_bytes())?),
            }
        }
        Command::Figures { out } => {
            init_tracing(false);
            // A folder without a run's configuration is not an output folder: refused before
            // anything (the lock file included) is written into it.
            ExperimentConfig::from_run_folder(&out)?;
            let _lock = experiments::fsio::lock_folder(&out)?;
            experiments::figures::draw_all(&out)?;
            eprintln!("figures and REPORT.md redrawn in {}", out.display());
            Ok(())
        }
        Command::Merge { out, shards } => {
            init_tracing(false);
            reproduce::merge(&shards, &out)?;
            eprintln!("merged {} shard folders into {}", shards.len(), out.display());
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
            eprintln!("{}", bounded(&one_line_usage_error(&e.render().to_string())));
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", bounded(&one_line_error(&e)));
            ExitCode::FAILURE
        }
    }
}

/// Write a command's output to standard output. A reader that stops early (`microbot evaluate … |
/// head`) closes the pipe: that is the reader's choice, not an error, so the rest is dropped
/// quietly and the exit status is 0.
fn print_stdout(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("writing standard output"),
        _ => Ok(()),
    }
}

/// Longest error line printed, in bytes; a longer one keeps its head and tail (what the message
/// says, and the value that ends it) around a note of how much was left out.
const MAX_MESSAGE: usize = 2000;

/// Every word longer than [`csvio::SHOWN_CHARS`]·4 characters (an echoed value; paths are shorter)
/// shortened with [`csvio::shown`], then the whole line bounded by [`MAX_MESSAGE`]: the error of a
/// 50 MB argument or cell is a line of at most a few kB that still names the argument.
fn bounded(line: &str) -> String {
    let long = 4 * csvio::SHOWN_CHARS;
    let words: Vec<String> =
        line.split(' ').map(|w| if w.chars().count() > long { csvio::shown(w) } else { w.to_string() }).collect();
    let line = words.join(" ");
    if line.len() <= MAX_MESSAGE {
        return line;
    }
    let head = line.floor_char_boundary(MAX_MESSAGE / 2);
    let tail = line.ceil_char_boundary(line.len() - MAX_MESSAGE / 4);
    format!("{} … ({} bytes left out) … {}", &line[..head], tail - head, &line[tail..])
}

/// clap's message up to its usage block, on one line: "the following required arguments were
/// not provided:" keeps the arguments' names that clap puts on the next lines.
fn one_line_usage_error(text: &str) -> String {
    let lines: Vec<&str> =
        text.lines().map(str::trim).take_while(|l| !l.starts_with("Usage:")).filter(|l| !l.is_empty()).collect();
    if lines.is_empty() { "error: invalid arguments".into() } else { lines.join(" ") }
}

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already holds (an error that prints its source) is not repeated.
fn one_line_error(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg = format!("{msg}: {c}");
        }
    }
    msg
}
