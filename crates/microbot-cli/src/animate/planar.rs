//! `microbot animate --planar`: a linkage in the plane seen from above, as a movie
//! ([`experiments::movie::PlaneFilm`]): a prescribed gait (`--actions`, the table of
//! `simulate --planar`), or a trained planar policy (`--policy`, a `microbot-rl` PPO checkpoint
//! such as the `planar_specialist` example saves) driven deterministically on one seeded course
//! of `experiments::world::target` — to a target, past obstacles, across a shore.

use std::path::Path;

use anyhow::Context as _;
use experiments::movie::{MAX_STEPS, PlaneFilm};
use experiments::world::target::{TargetEnv, TargetTask};
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium};
use microbot_physics::{RobotParams, RobotValidParams};
use microbot_rl::{Ppo, StepBatch, VecEnv};

use super::Args;
use crate::csvio;
use crate::simulate::{MediumChoice, PairwiseChoice};

/// The success radius of a policy's course (the `planar_specialist` example's).
pub const SUCCESS_RADIUS: f64 = 0.5;
/// Steps a policy's course runs at most, unless `--steps` says otherwise.
pub const DEFAULT_STEPS: u64 = 2000;

/// The planar options of `microbot animate`.
#[derive(clap::Args, Debug)]
pub struct PlanarArgs {
    /// A linkage in the plane, seen from above (docs/physics.md §11): a prescribed gait
    /// (--actions with columns a1,…,a(N−1),w2,…,w(N−1), as `simulate --planar`) or a trained
    /// planar policy steering to a target (--policy).
    #[arg(long)]
    pub(super) planar: bool,
    /// With --planar --actions: the initial joint angles b2,…,b(N−1) in radians (default 0).
    #[arg(long, requires = "planar", allow_hyphen_values = true)]
    joints: Option<String>,
    /// With --planar in the fluid: the pair interaction.
    #[arg(long, requires = "planar", value_enum, default_value_t = PairwiseChoice::Oseen)]
    pairwise: PairwiseChoice,
    /// With --planar: a trained planar policy of three spheres (a microbot-rl PPO checkpoint;
    /// the planar_specialist example saves one), driven deterministically on one course.
    #[arg(long, requires = "planar", conflicts_with_all = ["actions", "run"])]
    policy: Option<std::path::PathBuf>,
    /// With --policy: the target's distance from the start, in arm lengths.
    #[arg(long, requires = "policy", default_value_t = 3.0, allow_hyphen_values = true)]
    distance: f64,
    /// With --policy: the course's seed (the start's heading and shape, the target's bearing,
    /// the obstacles).
    #[arg(long, requires = "policy", default_value_t = 0)]
    course_seed: u64,
    /// With --policy: disks on the way, which the spheres cannot enter.
    #[arg(long, requires = "policy", default_value_t = 0)]
    obstacles: usize,
    /// With --obstacles: their radius, in arm lengths (at most 0.3 of the distance less the
    /// robot's reach, so that the start and the target stay clear).
    #[arg(long, requires = "obstacles", default_value_t = 0.5, allow_hyphen_values = true)]
    obstacle_radius: f64,
    /// With --policy: a straight shore across the way, this fraction along it — the start in
    /// the fluid, the target on the substrate beyond (instead of --medium).
    #[arg(long, requires = "policy", conflicts_with = "medium", allow_hyphen_values = true)]
    shore_at: Option<f64>,
}

impl PlanarArgs {
    fn pairwise(&self) -> Pairwise {
        match self.pairwise {
            PairwiseChoice::Oseen => Pairwise::Oseen,
            PairwiseChoice::Rpy => Pairwise::Rpy,
        }
    }
}

/// The film `animate --planar` draws.
pub(super) fn film(args: &Args) -> anyhow::Result<PlaneFilm> {
    if args.run.is_some() || args.test.is_some() {
        anyhow::bail!("--planar films --actions or --policy; --run and --test are the robot on a line");
    }
    if let Some(policy) = &args.planar.policy {
        return policy_film(args, policy);
    }
    let Some(actions) = &args.actions else { anyhow::bail!("--planar needs --actions FILE or --policy FILE") };
    let medium = args.medium.context("--planar --actions needs --medium (viscous or friction)")?;
    let init = args.init.as_deref().context("--planar --actions needs --init L1,…,L(N−1)")?;
    let spec = args.chain.planar_spec(medium, args.planar.pairwise, init, args.planar.joints.as_deref())?;
    let (swimmer, _) = crate::simulate::planar::build(&spec)?;
    let table = csvio::read_table(actions)?;
    if table.rows.len() > MAX_STEPS {
        anyhow::bail!("--actions: at most {MAX_STEPS} steps in a movie, got {}", table.rows.len());
    }
    let mut positions = vec![];
    crate::simulate::planar::walk(&spec, &table, |_, link, _, _| positions.push(link.positions()))?;
    let title = args.title.clone().unwrap_or_else(|| format!("prescribed planar gait, {}", medium.description()));
    Ok(PlaneFilm {
        positions,
        radius: spec.radius.unwrap_or(RobotParams::default().radius),
        medium: swimmer.medium().clone(),
        target: None,
        obstacles: (vec![], 0.0),
        title,
    })
}

/// The course of the policy saved at `path`: the course of `--course-seed`, until the target is
/// reached or `--steps` (default [`DEFAULT_STEPS`]) have passed.
fn policy_film(args: &Args, path: &Path) -> anyhow::Result<PlaneFilm> {
    let p = &args.planar;
    if args.chain.given() || args.init.is_some() || p.joints.is_some() {
        anyhow::bail!(
            "--radius, --friction, --init, --joints and the other gait options describe --actions, not a policy's course"
        );
    }
    let friction = || vec![1.0; 3];
    let (medium, words) = match (args.medium, p.shore_at) {
        (_, Some(_)) => (TargetEnv::shore_medium(friction(), p.pairwise()), "across a shore"),
        (Some(MediumChoice::Viscous), None) => (PlanarMedium::Viscous(p.pairwise()), "in the fluid"),
        (Some(MediumChoice::Friction), None) => {
            (PlanarMedium::Friction { coefficients: friction() }, "on the substrate")
        }
        (Some(_), None) => anyhow::bail!("--policy: --medium viscous or friction, or --shore-at"),
        (None, None) => anyhow::bail!("--policy needs --medium (viscous or friction) or --shore-at"),
    };
    let steps = args.steps.unwrap_or(DEFAULT_STEPS);
    if steps == 0 || steps > MAX_STEPS as u64 {
        anyhow::bail!("--steps: must be in 1..={MAX_STEPS}, got {steps}");
    }
    let task = TargetTask {
        distance: p.distance,
        success_radius: SUCCESS_RADIUS,
        max_steps: steps,
        joint_max: DEFAULT_JOINT_MAX,
        obstacles: p.obstacles,
        obstacle_radius: p.obstacle_radius,
    };
    let params = RobotValidParams::default();
    let mut env = TargetEnv::new(params, medium, 3, 1, task, p.course_seed)?;
    if let Some(at) = p.shore_at {
        env = env.with_shore(at)?;
    }
    let ppo = Ppo::load(path).with_context(|| format!("--policy {}", path.display()))?;
    let od = env.obs_dim();
    if (ppo.obs_dim(), ppo.act_dim()) != (od, env.act_dim()) {
        anyhow::bail!(
            "--policy {}: the policy reads {} numbers and sets {}; this course gives {od} and takes {}{}",
            path.display(),
            ppo.obs_dim(),
            ppo.act_dim(),
            env.act_dim(),
            if p.obstacles == 0 { "" } else { " (obstacles add 3 to what it reads)" }
        );
    }
    let mut obs = vec![0.0; od];
    env.reset(&mut obs);
    let (target, obstacles) = (env.target(0), env.obstacles(0).to_vec());
    let mut medium = env.medium().clone();
    if let (Some(r), PlanarMedium::Interface { region, .. }) = (env.shore(0), &mut medium) {
        *region = r;
    }
    let mut positions = vec![env.robot(0).positions()];
    let mut batch = StepBatch::new(1, od);
    let mut reached = None;
    for k in 1..=steps {
        let action = ppo.mean_action(&obs, 1);
        env.step(&action, &mut batch);
        if batch.terminated[0] || batch.truncated[0] {
            // The robot has begun its next course; the picture ends where this one did.
            positions.push(env.finished(0).context("an ended course is kept")?.robot.positions());
            reached = batch.terminated[0].then_some(k);
            break;
        }
        positions.push(env.robot(0).positions());
        obs.copy_from_slice(&batch.obs);
    }
    let outcome = reached.map_or(format!("not reached in {steps} steps"), |k| format!("reached in {k} steps"));
    let title = args.title.clone().unwrap_or_else(|| format!("to a target {} away {words}: {outcome}", p.distance));
    Ok(PlaneFilm {
        positions,
        radius: params.radius(),
        medium,
        target: Some((target, SUCCESS_RADIUS)),
        obstacles: (obstacles, p.obstacle_radius),
        title,
    })
}
