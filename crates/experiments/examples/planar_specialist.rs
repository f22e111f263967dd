//! Train one PPO specialist to steer a planar robot to targets in one medium, and print its
//! learning curve and, at the end, how each test course went by the target's initial bearing:
//!
//! ```text
//! cargo run --release -p microbot-experiments --example planar_specialist -- \
//!     MEDIUM DISTANCE MAX_STEPS UPDATES [SEED] [GAMMA] [JOINT_MAX] [TRAIN_STEPS] [MINIBATCH] [SAVE] [OBSTACLES] [OBSTACLE_RADIUS] [FLOW] [OBS]
//! ```
//!
//! `MEDIUM` is `viscous` (Oseen) or `friction` (coefficients 1); the robot is the planar linkage
//! of three spheres with the paper's parameters (`RobotValidParams::default()`), on
//! `experiments::world::target::TargetEnv` with the target `DISTANCE` away, success within
//! 0.5, test episodes cut at `MAX_STEPS` and training ones at `TRAIN_STEPS` (default `MAX_STEPS`;
//! a cut episode is bootstrapped, so shorter ones train the same task), joints within
//! `±JOINT_MAX` (default `microbot_physics::planar::DEFAULT_JOINT_MAX`, 2π/3; a small one keeps
//! the robot straight). PPO is the crate's default (tanh, 64-64 networks, learning rate 3·10⁻⁴
//! annealed, 10 epochs) with minibatches of `MINIBATCH` (default 256), `GAMMA` (default 0.99),
//! and an update every 8 robots × 256 steps. Every 20 updates it tests the deterministic policy
//! on 32 fresh courses (seed 999) and prints the share reached, their mean steps, the mean
//! distance left (0 for a course reached) and the share of action entries beyond ±1 (rates
//! clipped at their bound); at the end it prints
//! 48 more courses (seed 4242) one by one: the target's initial bearing in the robot's frame, the
//! step it was reached (or `-`), and the distance left. Then it traces two curves from the origin
//! heading along `+x` with the same policy, waypoints one unit apart
//! (`experiments::world::target::path`): a circle of radius 3 and a figure eight of half-width 3,
//! each within 100 steps per unit of length, and prints the waypoints reached, the steps and the
//! centroid's mean and largest distance from the curve (not with obstacles, which a path does not
//! have). With `SAVE` (`-`: none), the learner is saved there (a `microbot-rl` checkpoint that
//! `microbot animate --planar --policy` films). `OBSTACLES` disks of radius `OBSTACLE_RADIUS`
//! (default 0.5) lie on every course's way (`TargetTask`; default none). `FLOW` (default 0) puts
//! every course, training and tests, in the fluid in a constant flow of that speed along `+x`
//! (`TargetEnv::with_flow`). `OBS` is `raw` (the default: the policy and the critic see the
//! observation as the env gives it) or `normalized` (PPO's running observation normalisation,
//! `PpoParams::normalize_obs`, kept in the saved learner). A first probe, not a study: one seed,
//! one scale. Bad arguments are refused in one line, exit code 2.

use experiments::world::target::{SpecialistSpec, TargetTask, train_specialist};
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium};

const SUCCESS_RADIUS: f64 = 0.5;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        return Err("usage: planar_specialist MEDIUM DISTANCE MAX_STEPS UPDATES [SEED] [GAMMA] [JOINT_MAX] [TRAIN_STEPS] [MINIBATCH] [SAVE] [OBSTACLES] [OBSTACLE_RADIUS] [FLOW] [OBS]".into());
    }
    let medium = match args[0].as_str() {
        "viscous" => PlanarMedium::Viscous(Pairwise::Oseen),
        "friction" => PlanarMedium::Friction { coefficients: vec![1.0; 3] },
        other => return Err(format!("medium must be `viscous` or `friction`, got `{other}`")),
    };
    let real = |i: usize, what: &str| -> Result<f64, String> {
        args[i].parse().map_err(|_| format!("{what} must be a number, got `{}`", args[i]))
    };
    let whole = |i: usize, what: &str, default: u64| -> Result<u64, String> {
        args.get(i).map_or(Ok(default), |s| s.parse().map_err(|_| format!("{what} must be a whole number, got `{s}`")))
    };
    let (distance, max_steps, updates) = (real(1, "DISTANCE")?, whole(2, "MAX_STEPS", 0)?, whole(3, "UPDATES", 0)?);
    let seed = whole(4, "SEED", 0)?;
    let gamma = if args.len() > 5 { real(5, "GAMMA")? } else { 0.99 };
    let joint_max = if args.len() > 6 { real(6, "JOINT_MAX")? } else { DEFAULT_JOINT_MAX };
    let train_steps = whole(7, "TRAIN_STEPS", max_steps)?;
    let minibatch = whole(8, "MINIBATCH", 256)? as usize;
    let save = args.get(9).filter(|s| *s != "-").map(std::path::PathBuf::from);
    let obstacles = whole(10, "OBSTACLES", 0)? as usize;
    let obstacle_radius = if args.len() > 11 { real(11, "OBSTACLE_RADIUS")? } else { 0.5 };
    let flow = if args.len() > 12 { real(12, "FLOW")? } else { 0.0 };
    let flow = (flow != 0.0).then_some(flow);
    let normalize_obs = match args.get(13).map_or("raw", String::as_str) {
        "raw" => false,
        "normalized" => true,
        other => return Err(format!("OBS must be `raw` or `normalized`, got `{other}`")),
    };
    let task =
        TargetTask { distance, success_radius: SUCCESS_RADIUS, max_steps, joint_max, obstacles, obstacle_radius };
    let spec = SpecialistSpec { medium, task, train_steps, updates, seed, gamma, minibatch, flow, normalize_obs };
    let header = format!("planar_specialist {}", args.join(" "));
    let ppo = train_specialist(&spec, &header, &mut |l| println!("{l}")).map_err(|e| e.to_string())?;
    if let Some(path) = save {
        ppo.save(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("# learner saved to {} (microbot animate --planar --policy)", path.display());
    }
    Ok(())
}
