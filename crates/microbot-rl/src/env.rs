//! The batched environment interface.

/// What one lockstep step of all environments returned (buffers owned by the caller, reused).
///
/// ```
/// let out = microbot_rl::StepBatch::new(4, 3);
/// assert_eq!((out.obs.len(), out.rewards.len(), out.final_obs.len()), (12, 4, 12));
/// ```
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
///
/// ```
/// use microbot_rl::{StepBatch, VecEnv};
/// /// Two one-step episodes of reward `−a²` in lockstep.
/// struct Still;
/// impl VecEnv for Still {
///     fn num_envs(&self) -> usize { 2 }
///     fn obs_dim(&self) -> usize { 1 }
///     fn act_dim(&self) -> usize { 1 }
///     fn reset(&mut self, obs: &mut [f32]) { obs.fill(0.0) }
///     fn step(&mut self, a: &[f32], out: &mut StepBatch) {
///         for e in 0..2 {
///             out.rewards[e] = -a[e] * a[e];
///             out.terminated[e] = true;
///         }
///     }
/// }
/// let mut env = Still;
/// let mut out = StepBatch::new(env.num_envs(), env.obs_dim());
/// env.step(&[0.5, -1.0], &mut out);
/// assert_eq!(out.rewards, [-0.25, -1.0]);
/// ```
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
