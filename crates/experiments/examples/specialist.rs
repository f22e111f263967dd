//! Train one specialist (fixed medium) with the paper's PPO settings and print its learning curve:
//! `cargo run --release -p experiments --example specialist -- friction 100 [SEED]`.
//!
//! The robot, the media and the PPO settings are `configs/paper.toml`'s (ReLU, no annealing, 64-64
//! networks, 10 epochs of minibatch 64). An update takes 20 robots × 100 steps = 2000 transitions,
//! the paper's `training.update_every`, collected from 20 robots at once instead of one after
//! another. A medium not in the paper's configuration, or an argument that is not a number, is
//! refused with a one-line message and exit code 2.

use experiments::ExperimentConfig;
use experiments::world::{RobotEnv, Schedule};
use microbot_rl::{Ppo, RolloutBuffer};

/// The paper's configuration, the one `cargo xtask reproduce` runs.
const PAPER: &str = include_str!("../../../configs/paper.toml");
/// Robots stepped together; with 100-step episodes an update gets the paper's 2000 transitions.
const ROBOTS: usize = 20;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let exp = ExperimentConfig::from_toml(PAPER).and_then(|c| c.check()).map_err(|e| e.to_string())?;
    let name = args.first().map_or("friction", String::as_str);
    let medium = exp.medium_index(name).ok_or_else(|| {
        let known: Vec<&str> = exp.media().iter().map(|m| m.name.as_str()).collect();
        format!("medium `{name}` is not one of the paper's media ({})", known.join(", "))
    })?;
    let number = |i: usize, what: &str, default: u64| -> Result<u64, String> {
        args.get(i).map_or(Ok(default), |s| s.parse().map_err(|_| format!("{what} must be a whole number, got `{s}`")))
    };
    let (updates, seed) = (number(1, "updates", 100)?, number(2, "seed", 0)?);
    let steps = exp.episode_steps();
    let arms = exp.arms();
    let mut env = RobotEnv::new(exp.params(), exp.media(), arms, ROBOTS, steps, Schedule::Fixed { medium }, seed)
        .map_err(|e| e.to_string())?;
    let mut ppo = Ppo::new(exp.ppo().clone().with_seed(seed), arms, arms).map_err(|e| e.to_string())?;
    let mut buf = RolloutBuffer::new(ROBOTS, arms, arms);
    let t0 = std::time::Instant::now();
    for u in 1..=updates {
        let r = ppo.collect(&mut env, steps as usize, &mut buf).map_err(|e| e.to_string())?;
        ppo.update(&buf).map_err(|e| e.to_string())?;
        let mean = r.episode_returns.iter().sum::<f64>() / r.episode_returns.len().max(1) as f64;
        if u % 10 == 0 || u == 1 {
            println!("update {u:>4} ({:>6} episodes): mean episode reward {mean:.4}", u * ROBOTS as u64);
        }
    }
    println!("{:?} for {} env steps", t0.elapsed(), updates * ROBOTS as u64 * steps);
    Ok(())
}
