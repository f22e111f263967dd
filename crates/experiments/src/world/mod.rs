//! The robot's world: the media and their schedules, the robot as a PPO environment, and what
//! the detector's partial models see of it. Nothing here knows of configuration files, agents
//! or outputs.
//!
//! * [`schedule`] — the experiment's named media ([`MediumDef`]) and which one a robot is in
//!   ([`Schedule`]);
//! * [`env`](mod@env) — `num_envs` robots stepped in lockstep ([`RobotEnv`], a `microbot_rl::VecEnv`);
//! * [`models`] — the partial models of the reward, `r ~ (L, L̇)` ([`AnyModel`]: the learned
//!   ensemble or a linear-Gaussian ablation);
//! * [`features`] — the `kinematic` ablation's feature map, which is handed the friction law;
//! * [`target`] — planar robots steering to a target ([`target::TargetEnv`], a `VecEnv`).

pub mod env;
pub mod features;
pub mod models;
pub mod schedule;
pub mod target;

pub use env::RobotEnv;
pub use models::{AnyModel, AnyModelState, PartialModelKind};
pub use schedule::{MediumDef, MediumIx, Schedule};
