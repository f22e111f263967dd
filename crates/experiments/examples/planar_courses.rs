//! Test a saved planar learner on fresh courses: how many it reaches, its learned speed, and its
//! time over a straight-line path at that speed.
//!
//! ```text
//! cargo run --release -p microbot-experiments --example planar_courses -- POLICY MEDIUM DISTANCE MAX_STEPS COURSES SEED
//! ```
//!
//! `POLICY` is a microbot-rl checkpoint of a learner trained on
//! `experiments::world::target::TargetEnv` (as `planar_specialist` saves), `MEDIUM` `viscous`
//! (Oseen) or `friction` (coefficients 1). It drives `COURSES` courses drawn from `SEED` (three
//! spheres with the paper's parameters, target `DISTANCE` away at a random bearing, success
//! within 0.5, cut at `MAX_STEPS`, no obstacles, flow or noise) with its deterministic policy,
//! all at once, and prints one line per course (the target's initial bearing in the robot's and
//! the lab's frame, the step it was reached or `-`, the distance left, the closing speed over
//! the second half), then one `summary` line: the courses reached and their share, the learned
//! speed `v` and the mean time over the straight-line time `(DISTANCE − 0.5) / v`
//! (`experiments::world::target::drive`'s definitions). Bad arguments are refused in one line,
//! exit code 2.

use experiments::world::target::{TargetTask, test_report};
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium};
use microbot_rl::Ppo;

const SUCCESS_RADIUS: f64 = 0.5;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 6 {
        return Err("usage: planar_courses POLICY MEDIUM DISTANCE MAX_STEPS COURSES SEED".into());
    }
    let medium = match args[1].as_str() {
        "viscous" => PlanarMedium::Viscous(Pairwise::Oseen),
        "friction" => PlanarMedium::Friction { coefficients: vec![1.0; 3] },
        other => return Err(format!("MEDIUM must be `viscous` or `friction`, got `{other}`")),
    };
    let distance: f64 = args[2].parse().map_err(|_| format!("DISTANCE must be a number, got `{}`", args[2]))?;
    let whole = |i: usize, what: &str| -> Result<u64, String> {
        args[i].parse().map_err(|_| format!("{what} must be a whole number, got `{}`", args[i]))
    };
    let (max_steps, courses, seed) = (whole(3, "MAX_STEPS")?, whole(4, "COURSES")? as usize, whole(5, "SEED")?);
    let path = std::path::Path::new(&args[0]);
    let ppo = Ppo::load(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let task = TargetTask {
        distance,
        success_radius: SUCCESS_RADIUS,
        max_steps,
        joint_max: DEFAULT_JOINT_MAX,
        obstacles: 0,
        obstacle_radius: 1.0,
    };
    let header = format!("planar_courses {}", args.join(" "));
    test_report(&ppo, &medium, task, courses, seed, &header, &mut |l| println!("{l}")).map_err(|e| e.to_string())?;
    Ok(())
}
