//! `microbot animate`: an SVG movie of a prescribed gait or of a trained agent, on a line or in
//! the plane ([`planar`]).

pub mod planar;

use std::path::PathBuf;

use anyhow::Context as _;
use experiments::agent::Agent;
use experiments::config::ExperimentConfig;
use experiments::jobs::Job;
use experiments::movie::{MAX_STEPS, Movie, MovieOptions};
use experiments::text::abbreviated;
use experiments::world::Schedule;

use crate::csvio;
use crate::simulate::{self, ChainArgs, MediumChoice};

/// The arguments of `microbot animate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// CSV file of arm rates (as `simulate`), or `-` for standard input.
    #[arg(long, conflicts_with_all = ["run", "job", "test"], requires = "init")]
    actions: Option<String>,
    /// The medium: of the prescribed gait (viscous, friction, mixed, viscoelastic), or the one
    /// medium the agent moves in.
    #[arg(long, value_enum)]
    medium: Option<MediumChoice>,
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
    /// Steps the agent takes (default: the test's length for --test, 200 in one medium).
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
    #[command(flatten)]
    planar: planar::PlanarArgs,
}

/// `microbot animate`: writes the movie (or one still) to `--out`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let opts = MovieOptions {
        frames_per_step: args.frames_per_step,
        seconds_per_step: args.seconds_per_step,
        zoom: args.zoom,
        width: args.width,
    };
    let out = (args.out != "-").then(|| PathBuf::from(&args.out));
    if let Some(dir) = out.as_ref().and_then(|p| p.parent()).filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        anyhow::bail!("--out {}: the folder {} does not exist", args.out, dir.display());
    }
    if args.planar.planar {
        if args.frame.is_some() || args.frames_per_step != 4 || args.zoom != 1.0 {
            anyhow::bail!(
                "--planar draws one frame per step, the whole course in view: no --frame, --frames-per-step or --zoom"
            );
        }
        let svg = planar::film(&args)?.svg(args.seconds_per_step, args.width)?;
        return match out {
            None => crate::print_stdout(&svg),
            Some(path) => Ok(experiments::fsio::write_atomic(&path, svg.as_bytes())?),
        };
    }
    let frame = args.frame;
    let film = match (&args.actions, &args.run, &args.job) {
        (Some(_), _, _) => prescribed_film(args)?,
        (None, Some(_), Some(_)) => agent_film(args)?,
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
        None => crate::print_stdout(&svg),
        Some(path) => Ok(experiments::fsio::write_atomic(&path, svg.as_bytes())?),
    }
}

/// The film of `--actions` (bad options are reported before the input is read).
fn prescribed_film(args: Args) -> anyhow::Result<experiments::movie::Film> {
    let medium = args.medium.context("--actions needs --medium (viscous, friction, mixed or viscoelastic)")?;
    let spec = args.chain.spec(medium, args.init.as_deref().unwrap_or(""))?;
    simulate::build(&spec)?;
    let table = csvio::read_table(args.actions.as_deref().unwrap_or("-"))?;
    let title = args.title.unwrap_or_else(|| format!("prescribed gait, {}", medium.description()));
    Ok(simulate::film(&spec, &table, &title)?)
}

/// The film of the agent `--job` of the run `--run`, through `--test` or in one `--medium`.
fn agent_film(args: Args) -> anyhow::Result<experiments::movie::Film> {
    let (Some(run), Some(job)) = (args.run, args.job) else { unreachable!("matched by the caller") };
    if args.chain.given() || args.init.is_some() {
        anyhow::bail!(
            "--contacts, --radius, --friction, --beta, --relaxation-time, --substeps, --flow and --init describe a prescribed gait (--actions), not an agent"
        );
    }
    let exp = ExperimentConfig::from_run_folder(&run)?.check()?;
    let parsed = Job::from_name(&job).with_context(|| format!("--job {}: not a job name", abbreviated(&job)))?;
    let exp = parsed.experiment(&exp)?;
    let (schedule, default_steps, what) = match (args.test, args.medium) {
        (Some(t), _) => {
            let t = crate::find_test(&exp, &t)?;
            (t.schedule.clone(), t.steps, t.name.clone())
        }
        (None, Some(m @ (MediumChoice::Viscous | MediumChoice::Friction))) => {
            let name = if m == MediumChoice::Viscous { "viscous" } else { "friction" };
            let i = exp
                .medium_index(name)
                .with_context(|| format!("--medium {name}: the run's configuration has no medium named `{name}`"))?;
            (Schedule::Fixed { medium: i }, 200, exp.media()[i].description.clone())
        }
        (None, Some(m @ (MediumChoice::Mixed | MediumChoice::Viscoelastic))) => {
            anyhow::bail!(
                "--medium {}: --medium films an agent in viscous or friction; other media of its run by --test",
                if m == MediumChoice::Mixed { "mixed" } else { "viscoelastic" }
            )
        }
        (None, None) => anyhow::bail!("--run needs --test or --medium"),
    };
    let steps = args.steps.unwrap_or(default_steps);
    if steps == 0 || steps > MAX_STEPS as u64 {
        anyhow::bail!("--steps: must be in 1..={MAX_STEPS}, got {steps}");
    }
    let agent = Agent::load(&parsed, &exp, &run.join("jobs").join(&job))?;
    let title = args.title.unwrap_or_else(|| format!("{job} in {what}"));
    Ok(experiments::movie::agent_film(&agent, schedule, steps, &exp, &title)?)
}
