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

use experiments::world::target::{Curve, PathTrace, TargetEnv, TargetTask};
use microbot_physics::RobotValidParams;
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium};
use microbot_rl::{Ppo, PpoParams, RolloutBuffer, StepBatch, VecEnv};

const ROBOTS: usize = 8;
const ROLLOUT: usize = 256;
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
    let p = RobotValidParams::default();
    let training = TargetTask { max_steps: train_steps, ..task };
    let mut env = courses(TargetEnv::new(p, medium.clone(), 3, ROBOTS, training, seed), flow)?;
    let params = PpoParams {
        total_updates: updates,
        gamma,
        minibatch_size: minibatch,
        normalize_obs,
        seed,
        ..PpoParams::default()
    }
    .check();
    let mut ppo =
        Ppo::new(params.map_err(|e| e.to_string())?, env.obs_dim(), env.act_dim()).map_err(|e| e.to_string())?;
    let mut buffer = RolloutBuffer::new(ROBOTS, env.obs_dim(), env.act_dim());
    println!("# planar_specialist {}", args.join(" "));
    println!("# update  env_steps  train_return  test_reached  test_mean_steps  test_mean_left  test_clipped");
    for u in 1..=updates {
        let stats = ppo.collect(&mut env, ROLLOUT, &mut buffer).map_err(|e| e.to_string())?;
        ppo.update(&buffer).map_err(|e| e.to_string())?;
        if u % 20 == 0 || u == updates {
            let returns = &stats.episode_returns;
            let mean = if returns.is_empty() { f64::NAN } else { returns.iter().sum::<f64>() / returns.len() as f64 };
            let (courses, clipped) = test_actions(&mut ppo, &medium, flow, task, 32, 999)?;
            let reached: Vec<u64> = courses.iter().filter_map(|c| c.1).collect();
            let steps = reached.iter().sum::<u64>() as f64 / reached.len().max(1) as f64;
            let left = courses.iter().map(|c| if c.1.is_some() { 0.0 } else { c.2 }).sum::<f64>() / 32.0;
            println!(
                "{u} {} {mean:.3} {:.3} {steps:.0} {left:.3} {clipped:.3}",
                ppo.env_steps(),
                reached.len() as f64 / 32.0
            );
        }
    }
    println!("# test courses (seed 4242): bearing_deg  reached_at_step  distance_left");
    let mut courses = test_actions(&mut ppo, &medium, flow, task, 48, 4242)?.0;
    courses.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (bearing, reached, left) in courses {
        let at = reached.map_or("-".to_string(), |s| s.to_string());
        println!("{bearing:.1} {at} {left:.3}");
    }
    println!("# paths from the origin along +x, waypoints 1 apart: curve  reached/of  steps  mean_gap  max_gap");
    let curves = [("circle-3", Curve::Circle { radius: 3.0 }), ("eight-3", Curve::FigureEight { half_width: 3.0 })];
    // A path has no obstacles, which a policy trained with them reads: it is not traced.
    for (name, curve) in curves.into_iter().filter(|_| obstacles == 0) {
        let (reached, of, steps, trace) = trace_path(&mut ppo, &medium, flow, task, curve)?;
        println!("{name} {reached}/{of} {steps} {:.3} {:.3}", trace.mean, trace.max);
    }
    if let Some(path) = save {
        ppo.save(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("# learner saved to {} (microbot animate --planar --policy)", path.display());
    }
    Ok(())
}

/// Traces `curve` with the deterministic policy, from a straight robot of arms 0.8 centred at
/// the origin heading along `+x`, within 100 steps per unit of the curve's length: the waypoints
/// reached, how many there were, the steps taken and the centroid's distance from the curve.
fn trace_path(
    ppo: &mut Ppo,
    medium: &PlanarMedium,
    flow: Option<f64>,
    task: TargetTask,
    curve: Curve,
) -> Result<(usize, usize, u64, PathTrace), String> {
    let p = RobotValidParams::default();
    let budget = (100.0 * curve.length()).ceil() as u64;
    let task = TargetTask { max_steps: budget, ..task };
    let mut env = courses(TargetEnv::new(p, medium.clone(), 3, 1, task, 0), flow)?;
    let od = env.obs_dim();
    let mut obs = vec![0.0; od];
    let start = Linkage::new([-0.8, 0.0], 0.0, &[0.8, 0.8], &[0.0], &p, task.joint_max).map_err(|e| e.to_string())?;
    let waypoints = curve.waypoints(1.0);
    env.set_path(0, start, &waypoints);
    env.observe(0, &mut obs);
    let mut batch = StepBatch::new(1, od);
    let mut centroids = vec![env.robot(0).centroid()];
    let (mut steps, mut left) = (0, waypoints.len());
    while steps < budget {
        let actions = ppo.mean_action(&obs, 1);
        left = env.waypoints_left(0);
        env.step(&actions, &mut batch);
        steps += 1;
        if batch.terminated[0] || batch.truncated[0] {
            // The robot has begun a new course; where this one ended is kept.
            centroids.extend(env.finished(0).map(|c| c.robot.centroid()));
            if batch.terminated[0] {
                left = 0;
            }
            break;
        }
        centroids.push(env.robot(0).centroid());
        obs.copy_from_slice(&batch.obs);
    }
    let reached = waypoints.len() - left;
    Ok((reached, waypoints.len(), steps, PathTrace::of(&curve, &centroids)))
}

/// How one test course went: the target's initial bearing in the robot's frame (degrees), the
/// step it was reached, the distance left.
type Course = (f64, Option<u64>, f64);

/// The courses of `env`, in a constant flow of speed `flow` along `+x` if given.
fn courses(env: Result<TargetEnv, experiments::ExperimentError>, flow: Option<f64>) -> Result<TargetEnv, String> {
    let env = env.map_err(|e| e.to_string())?;
    match flow {
        Some(speed) => env.with_flow(microbot_physics::Flow::Constant { speed }, 0.0).map_err(|e| e.to_string()),
        None => Ok(env),
    }
}

/// Runs `n` fresh courses (from `seed`) with the deterministic policy: per course, the target's
/// initial bearing in the robot's frame (degrees), the step it was reached, the distance left;
/// and the share of the policy's action entries beyond ±1 while the courses ran (where the rates
/// clip at their bound).
fn test_actions(
    ppo: &mut Ppo,
    medium: &PlanarMedium,
    flow: Option<f64>,
    task: TargetTask,
    n: usize,
    seed: u64,
) -> Result<(Vec<Course>, f64), String> {
    let mut env = courses(TargetEnv::new(RobotValidParams::default(), medium.clone(), 3, n, task, seed), flow)?;
    let od = env.obs_dim();
    let mut obs = vec![0.0; n * od];
    env.reset(&mut obs);
    // Observation: L1, L2, β2, ρ/d, cos ψ, sin ψ.
    let mut out: Vec<(f64, Option<u64>, f64)> =
        (0..n).map(|i| (f64::from(obs[i * od + 5].atan2(obs[i * od + 4])).to_degrees(), None, f64::NAN)).collect();
    let mut done = vec![false; n];
    let mut batch = StepBatch::new(n, od);
    let (mut clipped, mut entries) = (0u64, 0u64);
    for t in 1..=task.max_steps {
        let actions = ppo.mean_action(&obs, n);
        for (i, a) in actions.chunks(actions.len() / n).enumerate() {
            if !done[i] {
                clipped += a.iter().filter(|v| v.abs() > 1.0).count() as u64;
                entries += a.len() as u64;
            }
        }
        env.step(&actions, &mut batch);
        for (i, course) in out.iter_mut().enumerate() {
            if !done[i] && (batch.terminated[i] || batch.truncated[i]) {
                done[i] = true;
                course.1 = batch.terminated[i].then_some(t);
                course.2 = f64::from(batch.final_obs[i * od + 3]) * task.distance;
            }
        }
        obs.copy_from_slice(&batch.obs);
        if done.iter().all(|d| *d) {
            break;
        }
    }
    Ok((out, clipped as f64 / entries.max(1) as f64))
}
