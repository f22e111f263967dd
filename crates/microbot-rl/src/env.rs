//! The batched environment interface.

/// What one lockstep step of all environments returned (buffers owned by the caller, reused).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepBatch {
    /// Next observations, `num_envs × obs_dim`; for an environment whose episode ended this is
    /// already the first observation of its next episode.
    pub obs: Vec<f32>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// Episode ended in a terminal state (no bootstrap).
    pub terminated: Vec<bool>,
    /// Episode cut by a time limit (bootstrap from `final_obs`).
    pub truncated: Vec<bool>,
    /// Last observation of the episodes that ended (`num_envs × obs_dim`; meaningful where
    /// `terminated` or `truncated`).
    pub final_obs: Vec<f32>,
}

impl StepBatch {
    /// Buffers sized for `num_envs` environments.
    pub fn new(num_envs: usize, obs_dim: usize) -> Self {
        Self {
            obs: vec![0.0; num_envs * obs_dim],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            final_obs: vec![0.0; num_envs * obs_dim],
        }
    }
}

/// Many episodes of one continuous-control task stepped in lockstep, with automatic reset.
///
/// Observations and actions are flat `f32` batches (`num_envs × dim`, row-major). The learner
/// passes raw policy samples; clipping them to the action bounds is the environment's business.
pub trait VecEnv {
    /// Number of environments.
    fn num_envs(&self) -> usize;
    /// Observation dimension.
    fn obs_dim(&self) -> usize;
    /// Action dimension.
    fn act_dim(&self) -> usize;
    /// Start new episodes everywhere; write the observations into `obs`.
    fn reset(&mut self, obs: &mut [f32]);
    /// Apply `actions` and fill `out`.
    fn step(&mut self, actions: &[f32], out: &mut StepBatch);
}
