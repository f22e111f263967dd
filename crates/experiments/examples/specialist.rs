//! Train one specialist (fixed medium) with the paper's schedule and print its learning curve:
//! `cargo run --release -p experiments --example specialist -- friction 100`.

use experiments::world::{MediumDef, RobotEnv, Schedule};
use microbot_physics::RobotValidParams;
use microbot_rl::{Ppo, PpoParams, RolloutBuffer};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let media = MediumDef::paper(3);
    let medium = media.iter().position(|m| Some(m.name.as_str()) == args.get(1).map(String::as_str)).unwrap_or(1);
    let updates: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0);
    let mut env =
        RobotEnv::new(RobotValidParams::default(), &media, 2, 20, 100, Schedule::Fixed { medium }, seed).unwrap();
    let cfg = PpoParams { seed, total_updates: updates, ..PpoParams::default() };
    let mut ppo = Ppo::new(cfg.check().unwrap(), 2, 2).unwrap();
    let mut buf = RolloutBuffer::new(20, 2, 2);
    let t0 = std::time::Instant::now();
    for u in 1..=updates {
        let r = ppo.collect(&mut env, 100, &mut buf).unwrap();
        ppo.update(&buf).unwrap();
        let mean = r.episode_returns.iter().sum::<f64>() / r.episode_returns.len().max(1) as f64;
        if u % 10 == 0 || u == 1 {
            println!("update {u:>4} ({:>6} episodes): mean episode reward {mean:.4}", u * 20);
        }
    }
    println!("{:?} for {} env steps", t0.elapsed(), updates * 2000);
}
