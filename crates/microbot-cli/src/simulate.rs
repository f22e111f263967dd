//! `microbot simulate`: run a chain through a table of arm rates and report every step.
//!
//! Input: a CSV with header `a1,…,a(N−1)`, one row per action step. Output: a CSV with header
//! `step,x1,…,xN,L1,…,L(N−1),reward`, the initial state as step 0 (reward 0), then one row per
//! action; floats in Rust's shortest round-trip form, so the output re-reads bit-exactly. In a
//! flow a column `advection` follows (what the flow carried the centroid in the step:
//! `reward − advection` is the displacement relative to the flow), and in the viscoelastic medium
//! the polymer stresses `sigma1,…,sigmaN` after the step.

use std::fmt::Write as _;

use anyhow::Context as _;
use experiments::movie::Film;
use experiments::text::abbreviated;
use microbot_physics::{Chain, Contact, Flow, Medium, PhysicsError, RobotParams, Simulator};
use thiserror::Error;

use crate::csvio::{self, Table};

pub mod planar;

/// The arguments of `microbot simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The medium: viscous fluid (1D Oseen), dry Coulomb friction, or mixed per-sphere contacts.
    #[arg(long, value_enum)]
    medium: MediumChoice,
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
    /// A linkage in the plane instead of a chain on a line (viscous or friction): the actions'
    /// columns are a1,…,a(N−1) then the joint rates w2,…,w(N−1); the output has each sphere's x
    /// and y, the heading, the shape and the step's dx, dy and turn (docs/physics.md §11).
    #[arg(long)]
    planar: bool,
    /// With --planar: the initial joint angles b2,…,b(N−1) in radians, within ±2π/3 (default 0).
    #[arg(long, requires = "planar", allow_hyphen_values = true)]
    joints: Option<String>,
    /// With --planar in the fluid: the pair interaction.
    #[arg(long, requires = "planar", value_enum, default_value_t = PairwiseChoice::Oseen)]
    pairwise: PairwiseChoice,
}

/// The pair interaction of the planar fluid (`--pairwise`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PairwiseChoice {
    /// The Oseen tensor (the paper's, on a line).
    Oseen,
    /// The Rotne–Prager–Yamakawa tensor.
    Rpy,
}

/// `microbot simulate`: bad options are reported before the input is read.
pub fn run(args: Args) -> anyhow::Result<()> {
    let Args { medium, chain, init, actions, kt, noise_seed, planar, joints, pairwise } = args;
    if planar {
        if kt.is_some() {
            anyhow::bail!("--planar: --kt (Brownian noise) is not planar yet");
        }
        let spec = chain.planar_spec(medium, pairwise, &init, joints.as_deref())?;
        planar::build(&spec)?;
        let table = csvio::read_table(&actions)?;
        return crate::print_stdout(&planar::planar_csv(&spec, &table)?);
    }
    let mut spec = chain.spec(medium, &init)?;
    spec.noise = kt.map(|kt| Noise { kt, seed: noise_seed });
    build(&spec)?;
    let table = csvio::read_table(&actions)?;
    crate::print_stdout(&steps_csv(&spec, &table)?)
}

/// The chain and medium options shared by `simulate` and `animate --actions`.
#[derive(clap::Args, Debug)]
pub struct ChainArgs {
    /// Mixed medium only: one contact per sphere, `f` fluid, `s` substrate, `b` both (e.g. f,s,b).
    #[arg(long)]
    contacts: Option<String>,
    /// Sphere radius in units of the full arm length (default 0.1).
    #[arg(long, allow_hyphen_values = true)]
    radius: Option<f64>,
    /// Friction coefficient per sphere, in units of μ L V_c (default 1 each), e.g. 1,1,2.
    #[arg(long, allow_hyphen_values = true)]
    friction: Option<String>,
    /// Viscoelastic medium only: the solvent's share of the viscosity, β = η_s/η_0 in (0, 1].
    #[arg(long, allow_hyphen_values = true)]
    beta: Option<f64>,
    /// Viscoelastic medium only: the polymer relaxation time λ ≥ 0 (units L/V_c).
    #[arg(long, allow_hyphen_values = true)]
    relaxation_time: Option<f64>,
    /// Viscoelastic medium only: exponential-midpoint pieces per step (default 4).
    #[arg(long, allow_hyphen_values = true)]
    substeps: Option<usize>,
    /// A background flow in a fluid medium, as the fields of a TOML inline table, e.g.
    /// 'kind = "oscillatory", amplitude = 0.05, period = 4' (kinds: constant { speed },
    /// oscillatory { mean, amplitude, period, phase }, telegraph { speed, rate, seed },
    /// extensional { strain_rate }; docs/physics.md §10).
    #[arg(long, allow_hyphen_values = true)]
    flow: Option<String>,
}

/// The fluid options of a simulation: the viscoelastic medium's parameters and a flow.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FluidOptions {
    /// `β = η_s/η_0` (viscoelastic).
    pub beta: Option<f64>,
    /// `λ` (viscoelastic).
    pub relaxation_time: Option<f64>,
    /// Pieces per step (viscoelastic; default 4).
    pub substeps: Option<usize>,
    /// A background flow.
    pub flow: Option<Flow>,
}

/// Parse `--flow`: the fields of a TOML inline table.
///
/// ```
/// use microbot_cli::simulate::parse_flow;
/// use microbot_physics::Flow;
/// assert_eq!(parse_flow("kind = \"constant\", speed = 0.1").unwrap(), Flow::Constant { speed: 0.1 });
/// assert!(parse_flow("kind = \"whirlpool\"").unwrap_err().to_string().contains("--flow"));
/// ```
pub fn parse_flow(text: &str) -> anyhow::Result<Flow> {
    #[derive(serde::Deserialize)]
    struct Wrapper {
        flow: Flow,
    }
    let w: Wrapper = toml::from_str(&format!("flow = {{ {text} }}")).map_err(|e| {
        let msg = e.message().lines().next().unwrap_or("").to_string();
        anyhow::anyhow!("--flow {:?}: {msg}", abbreviated(text))
    })?;
    Ok(w.flow)
}

impl ChainArgs {
    /// The planar linkage these options describe (`--planar`), from `--init` and `--joints`;
    /// the options the plane does not have yet are refused by name.
    pub fn planar_spec(
        &self,
        medium: MediumChoice,
        pairwise: PairwiseChoice,
        init: &str,
        joints: Option<&str>,
    ) -> anyhow::Result<planar::PlanarSpec> {
        let ChainArgs { contacts, radius, friction, beta, relaxation_time, substeps, flow } = self;
        if contacts.is_some() || beta.is_some() || relaxation_time.is_some() || substeps.is_some() || flow.is_some() {
            anyhow::bail!("--planar: --contacts, --beta, --relaxation-time, --substeps and --flow are not planar yet");
        }
        let list = |flag: &str, text: &str| csvio::parse_list(flag, text).map_err(anyhow::Error::msg);
        Ok(planar::PlanarSpec {
            medium,
            pairwise: match pairwise {
                PairwiseChoice::Oseen => microbot_physics::planar::Pairwise::Oseen,
                PairwiseChoice::Rpy => microbot_physics::planar::Pairwise::Rpy,
            },
            radius: *radius,
            friction: friction.as_deref().map(|f| list("--friction", f)).transpose()?,
            init: list("--init", init)?,
            joints: joints.map(|j| list("--joints", j)).transpose()?,
        })
    }

    /// Whether any chain option was given.
    pub fn given(&self) -> bool {
        self.contacts.is_some()
            || self.radius.is_some()
            || self.friction.is_some()
            || self.beta.is_some()
            || self.relaxation_time.is_some()
            || self.substeps.is_some()
            || self.flow.is_some()
    }

    /// The simulation of a chain in `medium` from the arm lengths `init` (a list `L1,L2,…`).
    pub fn spec(self, medium: MediumChoice, init: &str) -> anyhow::Result<SimulateSpec> {
        let ChainArgs { contacts, radius, friction, beta, relaxation_time, substeps, flow } = self;
        let flow = flow.map(|f| parse_flow(&f)).transpose()?;
        let fluid = FluidOptions { beta, relaxation_time, substeps, flow };
        let init = csvio::parse_list("--init", init).map_err(anyhow::Error::msg)?;
        let friction = friction.map(|f| csvio::parse_list("--friction", &f)).transpose().map_err(anyhow::Error::msg)?;
        let contacts = contacts
            .map(|c| {
                c.split(',')
                    .map(|s| {
                        Contact::from_code(s)
                            .with_context(|| format!("--contacts: `{}` is not f, s or b", abbreviated(s.trim())))
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .transpose()?;
        Ok(SimulateSpec { medium, contacts, radius, friction, init, noise: None, fluid })
    }
}

/// Which medium to simulate, as named on the command line (`--medium`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MediumChoice {
    /// `viscous`: viscous fluid (1D Oseen, force-free).
    Viscous,
    /// `friction`: dry Coulomb friction.
    Friction,
    /// `mixed`: a contact per sphere (`--contacts`).
    Mixed,
    /// `viscoelastic`: a Jeffreys fluid (`--beta`, `--relaxation-time`).
    Viscoelastic,
}

impl MediumChoice {
    /// What a title calls it.
    pub fn description(self) -> &'static str {
        match self {
            MediumChoice::Viscous => "viscous fluid",
            MediumChoice::Friction => "dry friction",
            MediumChoice::Mixed => "mixed contacts",
            MediumChoice::Viscoelastic => "viscoelastic fluid",
        }
    }
}

/// Everything `microbot simulate` needs besides the action table.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateSpec {
    /// The medium.
    pub medium: MediumChoice,
    /// Per-sphere contacts (mixed only).
    pub contacts: Option<Vec<Contact>>,
    /// Sphere radius (default: the paper's 0.1).
    pub radius: Option<f64>,
    /// Per-sphere friction coefficients (default 1 each).
    pub friction: Option<Vec<f64>>,
    /// Initial arm lengths; sphere 1 starts at `x = 0`.
    pub init: Vec<f64>,
    /// Brownian noise (thermal forces on the fluid spheres; the dry contact is athermal), or none.
    pub noise: Option<Noise>,
    /// The viscoelastic medium's parameters and a background flow.
    pub fluid: FluidOptions,
}

/// Thermal noise of a simulation (`microbot_physics::Simulator::with_thermal_noise`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// `k_BT` in units of `μ L² V_c`.
    pub kt: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

/// Why a simulation could not run; every message is one line naming the problem.
#[derive(Debug, Error)]
pub enum SimulateError {
    /// A physics parameter or the medium is invalid.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// An option does not fit the medium.
    #[error("{0}")]
    Usage(String),
    /// The action table's header does not match the chain.
    #[error("actions header: expected columns {expected}, found {found}")]
    Header {
        /// The expected header.
        expected: String,
        /// The header given.
        found: String,
    },
    /// The film refused a step.
    #[error(transparent)]
    Film(#[from] experiments::movie::MovieError),
    /// A step failed (the line of the action table is named).
    #[error("actions line {line}: {error}")]
    Step {
        /// 1-based line of the action table.
        line: u64,
        /// The physics error.
        error: PhysicsError,
    },
}

/// Build the simulator and initial chain described by `spec`.
pub fn build(spec: &SimulateSpec) -> Result<(Simulator, Chain), SimulateError> {
    let n = spec.init.len() + 1;
    let mut raw = RobotParams::default();
    if let Some(r) = spec.radius {
        raw.radius = r;
    }
    let params = raw.check()?;
    let coefficients = spec.friction.clone().unwrap_or_else(|| vec![1.0; n]);
    if spec.contacts.is_some() && spec.medium != MediumChoice::Mixed {
        return Err(SimulateError::Usage("--contacts is only meaningful with --medium mixed".into()));
    }
    if spec.friction.is_some() && spec.medium == MediumChoice::Viscous {
        return Err(SimulateError::Usage("--friction is not meaningful with --medium viscous".into()));
    }
    let f = &spec.fluid;
    if spec.medium != MediumChoice::Viscoelastic
        && (f.beta.is_some() || f.relaxation_time.is_some() || f.substeps.is_some())
    {
        return Err(SimulateError::Usage(
            "--beta, --relaxation-time and --substeps are only meaningful with --medium viscoelastic".into(),
        ));
    }
    if spec.friction.is_some() && spec.medium == MediumChoice::Viscoelastic {
        return Err(SimulateError::Usage("--friction is not meaningful with --medium viscoelastic".into()));
    }
    let medium = match spec.medium {
        MediumChoice::Viscous => Medium::Viscous,
        MediumChoice::Viscoelastic => {
            let (Some(beta), Some(relaxation_time)) = (f.beta, f.relaxation_time) else {
                return Err(SimulateError::Usage("--medium viscoelastic needs --beta and --relaxation-time".into()));
            };
            let substeps = f.substeps.unwrap_or(microbot_physics::viscoelastic::DEFAULT_SUBSTEPS);
            Medium::Viscoelastic { beta, relaxation_time, substeps }
        }
        MediumChoice::Friction => Medium::Friction { coefficients },
        MediumChoice::Mixed => Medium::Mixed {
            contacts: spec
                .contacts
                .clone()
                .ok_or_else(|| SimulateError::Usage("--medium mixed needs --contacts (f, s or b per sphere)".into()))?,
            coefficients,
        },
    };
    let chain = Chain::from_arms(0.0, &spec.init, &params)?;
    let mut sim = Simulator::new(params, medium, n)?;
    if let Some(Noise { kt, seed }) = spec.noise {
        sim = sim.with_thermal_noise(kt, seed)?;
    }
    if let Some(flow) = &f.flow {
        sim = sim.with_flow(flow.clone())?;
    }
    Ok((sim, chain))
}

/// The extra columns of a simulation: `advection` in a flow, the stresses in the viscoelastic
/// medium.
#[derive(Debug, Clone, Copy)]
struct Extra {
    advection: bool,
    stress: bool,
}

fn push_row(out: &mut String, step: usize, chain: &Chain, reward: f64, advection: f64, extra: Extra) {
    let _ = write!(out, "{step}");
    for x in chain.positions() {
        let _ = write!(out, ",{x}");
    }
    for l in chain.arms() {
        let _ = write!(out, ",{l}");
    }
    let _ = write!(out, ",{reward}");
    if extra.advection {
        let _ = write!(out, ",{advection}");
    }
    if extra.stress {
        for i in 0..chain.n_spheres() {
            let _ = write!(out, ",{}", chain.stress().get(i).copied().unwrap_or(0.0));
        }
    }
    out.push('\n');
}

/// The action table of a chain of `n` spheres has the columns `a1,…,a(n−1)`.
fn check_header(n: usize, actions: &Table) -> Result<(), SimulateError> {
    let expected: Vec<String> = (1..n).map(|i| format!("a{i}")).collect();
    if actions.header != expected {
        return Err(SimulateError::Header {
            expected: expected.join(","),
            found: abbreviated(&actions.header.join(",")),
        });
    }
    Ok(())
}

/// Run the whole simulation and return the output CSV (nothing is printed until every step has
/// succeeded, so an error never leaves partial output).
///
/// ```
/// use microbot_cli::simulate::{steps_csv, MediumChoice, SimulateSpec};
/// let spec = SimulateSpec { medium: MediumChoice::Friction, contacts: None, radius: None, friction: None, init: vec![1.0, 1.0], noise: None, fluid: Default::default() };
/// let actions = microbot_cli::csvio::parse_table("a1,a2\n-1,0\n", "actions").unwrap();
/// let out = steps_csv(&spec, &actions).unwrap();
/// assert_eq!(out, "step,x1,x2,x3,L1,L2,reward\n0,0,1,2,1,1,0\n1,0.1,1,2,0.9,1,0.03333333333333324\n");
/// ```
pub fn steps_csv(spec: &SimulateSpec, actions: &Table) -> Result<String, SimulateError> {
    let (mut sim, mut chain) = build(spec)?;
    let n = chain.n_spheres();
    check_header(n, actions)?;
    let mut out = String::with_capacity(64 * (actions.rows.len() + 1));
    out.push_str("step");
    for i in 1..=n {
        let _ = write!(out, ",x{i}");
    }
    for i in 1..n {
        let _ = write!(out, ",L{i}");
    }
    out.push_str(",reward");
    let extra = Extra { advection: sim.flow().is_some(), stress: spec.medium == MediumChoice::Viscoelastic };
    if extra.advection {
        out.push_str(",advection");
    }
    if extra.stress {
        for i in 1..=n {
            let _ = write!(out, ",sigma{i}");
        }
    }
    out.push('\n');
    push_row(&mut out, 0, &chain, 0.0, 0.0, extra);
    for (k, (row, &line)) in actions.rows.iter().zip(&actions.lines).enumerate() {
        let rep = sim.step(&mut chain, row).map_err(|error| SimulateError::Step { line, error })?;
        let (reward, advection) = (rep.reward, rep.advection);
        push_row(&mut out, k + 1, &chain, reward, advection, extra);
    }
    Ok(out)
}

/// The simulation of [`steps_csv`] as a [`Film`] (`microbot animate --actions`).
///
/// ```
/// use microbot_cli::simulate::{film, MediumChoice, SimulateSpec};
/// let spec = SimulateSpec { medium: MediumChoice::Friction, contacts: None, radius: None, friction: None, init: vec![1.0, 1.0], noise: None, fluid: Default::default() };
/// let actions = microbot_cli::csvio::parse_table("a1,a2\n-1,0\n1,-1\n", "actions").unwrap();
/// assert_eq!(film(&spec, &actions, "crawl").unwrap().steps(), 2);
/// ```
pub fn film(spec: &SimulateSpec, actions: &Table, title: &str) -> Result<Film, SimulateError> {
    let (mut sim, mut chain) = build(spec)?;
    let n = chain.n_spheres();
    check_header(n, actions)?;
    let mut film = Film::new(*sim.params(), chain.clone(), title);
    for (row, &line) in actions.rows.iter().zip(&actions.lines) {
        let rates = sim.step(&mut chain, row).map_err(|error| SimulateError::Step { line, error })?.rates.to_vec();
        film.push_in_flow(sim.medium().clone(), sim.flow().cloned(), rates, chain.clone(), None, None)
            .map_err(SimulateError::Film)?;
    }
    Ok(film)
}
