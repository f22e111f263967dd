//! Test a saved planar swimmer in a uniform background flow, and in thermal noise, without
//! training it there: how far its steering carries it when the fluid moves.
//!
//! ```text
//! cargo run --release -p microbot-experiments --example planar_flow -- POLICY DISTANCE MAX_STEPS [KT] [COURSES]
//! ```
//!
//! `POLICY` is a microbot-rl checkpoint of a swimmer trained on
//! `experiments::world::target::TargetEnv` in the viscous fluid (as `planar_specialist` saves;
//! docs/results/planar-probe/viscous-long.json is one). It first drives `COURSES` (default 48)
//! flow-free courses (seed 4242; target `DISTANCE` away, success within 0.5, cut at `MAX_STEPS`)
//! with its deterministic policy, and measures its *learned speed* `v`: the median, over the
//! courses it reached, of the speed at which it closed the distance in the second half of the
//! course (when it has turned to its target). Then the same courses in a constant
//! flow of `0.25 v`, `0.5 v` and `0.75 v` blowing along `+x` (so the targets' random bearings
//! meet it at every angle; `microbot_physics::planar`'s flows), with thermal noise at
//! `k_BT = KT` (default 0) in all of them. Per flow it prints the courses reached, their mean
//! time over the straight-line time at the learned speed `(d − 0.5)/v`, and the bearings of the
//! targets it missed, measured from the flow (0°: the target lies downstream). A probe, not a
//! study: one learner, one seed of courses. Bad arguments are refused in one line, exit code 2.

use experiments::world::target::{CourseRun, TargetEnv, TargetTask, drive_courses, learned_speed, time_ratio};
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium};
use microbot_physics::{Flow, RobotValidParams};
use microbot_rl::{Ppo, VecEnv};

const SUCCESS_RADIUS: f64 = 0.5;
const SEED: u64 = 4242;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        return Err("usage: planar_flow POLICY DISTANCE MAX_STEPS [KT] [COURSES]".into());
    }
    let real = |i: usize, what: &str| -> Result<f64, String> {
        args[i].parse().map_err(|_| format!("{what} must be a number, got `{}`", args[i]))
    };
    let distance = real(1, "DISTANCE")?;
    let max_steps: u64 = args[2].parse().map_err(|_| format!("MAX_STEPS must be a whole number, got `{}`", args[2]))?;
    let kt = if args.len() > 3 { real(3, "KT")? } else { 0.0 };
    let courses: usize = match args.get(4) {
        Some(s) => s.parse().map_err(|_| format!("COURSES must be a whole number, got `{s}`"))?,
        None => 48,
    };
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
    println!("# planar_flow {}", args.join(" "));
    let calm = drive(&ppo, task, courses, None, kt)?;
    let reached = calm.iter().filter(|c| c.reached_at.is_some()).count();
    if reached == 0 {
        return Err("the policy reached no flow-free course: it has no speed to measure".into());
    }
    let dt = RobotValidParams::default().dt();
    let Some(speed) = learned_speed(&calm, dt) else {
        return Err("every course was reached in one step: no speed to measure".into());
    };
    println!(
        "# learned speed v = {speed:.4}: the median closing speed over the second halves of the {reached} flow-free courses reached"
    );
    println!("# flow/v  flow_speed  reached  of  mean_time_over_straight  missed_bearings_from_flow_deg");
    for fraction in [0.0, 0.25, 0.5, 0.75] {
        let outcomes =
            if fraction == 0.0 { calm.clone() } else { drive(&ppo, task, courses, Some(fraction * speed), kt)? };
        let done = outcomes.iter().filter(|c| c.reached_at.is_some()).count();
        let ratio = time_ratio(&outcomes, dt, speed, distance, SUCCESS_RADIUS).unwrap_or(f64::NAN);
        let mut missed: Vec<f64> = outcomes.iter().filter(|c| c.reached_at.is_none()).map(|c| c.lab_bearing).collect();
        missed.sort_by(f64::total_cmp);
        let missed: Vec<String> = missed.iter().map(|b| format!("{b:.0}")).collect();
        println!(
            "{fraction} {:.4} {} {courses} {ratio:.2} {}",
            fraction * speed,
            done,
            if missed.is_empty() { "-".into() } else { missed.join(",") }
        );
    }
    Ok(())
}

/// Drives `n` courses (seed [`SEED`]) with the deterministic policy, in a constant flow of
/// `flow` along `+x` (none if `None`) and thermal noise `kt`.
fn drive(ppo: &Ppo, task: TargetTask, n: usize, flow: Option<f64>, kt: f64) -> Result<Vec<CourseRun>, String> {
    let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    let mut env = TargetEnv::new(RobotValidParams::default(), fluid, 3, n, task, SEED).map_err(|e| e.to_string())?;
    if let Some(speed) = flow {
        env = env.with_flow(Flow::Constant { speed }, 0.0).map_err(|e| e.to_string())?;
    }
    env = env.with_thermal_noise(kt, SEED).map_err(|e| e.to_string())?;
    let od = env.obs_dim();
    if (ppo.obs_dim(), ppo.act_dim()) != (od, env.act_dim()) {
        return Err(format!(
            "the policy reads {} numbers and sets {}; a flow course gives {od} and takes {}",
            ppo.obs_dim(),
            ppo.act_dim(),
            env.act_dim()
        ));
    }
    Ok(drive_courses(&mut env, |obs, n| ppo.mean_action(obs, n)))
}
