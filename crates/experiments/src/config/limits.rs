//! The largest sizes a configuration may ask for (checked by
//! [`ExperimentConfig::check`](super::ExperimentConfig::check) before any work starts; a
//! user-typed size beyond them is an error naming the key and the limit, never an allocation
//! failure hours into a run).

/// `run.seeds`.
pub const SEEDS: u64 = 1000;
/// `run.threads` (and `--threads`).
pub const THREADS: u64 = 256;
/// `training.episodes`.
pub const EPISODES: u64 = 10_000_000;
/// `training.episode_steps`.
pub const EPISODE_STEPS: u64 = 1_000_000;
/// `training.update_every` (a rollout is held in memory).
pub const UPDATE_EVERY: u64 = 10_000_000;
/// `evaluation.score_states`.
pub const SCORE_STATES: u64 = 100_000;
/// `evaluation.steps` and `evaluation.gait_steps`.
pub const TEST_STEPS: u64 = 100_000_000;
/// `[[media]]` entries.
pub const MEDIA: u64 = 64;
/// `training.cycle` entries, test schedule segments and media.
pub const SEGMENTS: u64 = 100_000;
/// `[[evaluation.tests]]` entries.
pub const TESTS: u64 = 64;
/// `training.history_steps` (the `history` policy's input grows with it).
pub const HISTORY_STEPS: u64 = 256;
/// Longest horizon of the memory kinds' running reward scale (`training.reward_scale_horizon`).
pub const REWARD_SCALE_HORIZON: u64 = 100_000_000;
