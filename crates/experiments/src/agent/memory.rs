//! What the baseline `history` remembers: a window of its last `k = training.history_steps`
//! steps ([`microbot_rl::History`]) beside the arm lengths it observes.
//!
//! The policy of `history` reads, at step `t`,
//!
//! ```text
//!   õ_t = (L(t),  f_{t−1}, …, f_{t−k}),   f_s = (L(s),  L̇(s) / L̇_max,  r_s / (L̇_max Δt))
//! ```
//!
//! — of each past step, what the detector's partial models see of it: the arm lengths before
//! the step, the rates the physics applied and the reward (the centroid's displacement), exactly
//! ([`RobotEnv::model_transition`](crate::world::RobotEnv::model_transition)), rounded to `f32`.
//! Rates are divided by the largest rate and rewards by the largest arm motion of a step,
//! `L̇_max Δt`, so every input is of order one (a crawling step moves the centroid ≈ 0.3 of
//! that, a swimming step ≈ 0.01). The window is newest first and reads as zeros where there is
//! no past: at an episode's first step in training (an episode starts from a random shape, so
//! its past would be of another robot), and at a test's first step; through a continuous test
//! it runs on across every switch of medium, as a robot's senses would. Zeros are not a shape
//! the robot can have (`L ≥ arm_min > 0`), so an empty window is not mistaken for a past.

use microbot_rl::History;

use crate::config::Experiment;

/// The window of past steps of `rows` robots (see the module documentation).
///
/// ```
/// use experiments::agent::Memory;
/// let exp = experiments::ExperimentConfig::default().check().unwrap();
/// let mut m = Memory::new(&exp, 1, 2); // remembers 2 steps
/// assert_eq!(m.obs_dim(), 2 + 2 * 5);
/// m.remember(0, &[0.8, 0.9, 1.0, -0.5], 0.01);
/// let mut input = vec![];
/// m.extend(&[0.9, 0.85], &mut input);
/// assert_eq!(&input[..7], &[0.9, 0.85, 0.8, 0.9, 1.0, -0.5, 0.1]); // r / (L̇_max Δt)
/// assert_eq!(&input[7..], &[0.0; 5], "no older step yet");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Memory {
    history: History,
    arms: usize,
    rate_scale: f64,
    reward_scale: f64,
    feature: Vec<f32>,
}

impl Memory {
    /// An empty window of `steps` steps for `rows` robots of experiment `exp`.
    pub fn new(exp: &Experiment, rows: usize, steps: usize) -> Self {
        let arms = exp.arms();
        let p = exp.params();
        Self {
            history: History::new(rows, steps, 2 * arms + 1),
            arms,
            rate_scale: 1.0 / p.rate_max(),
            reward_scale: 1.0 / (p.rate_max() * p.dt()),
            feature: vec![0.0; 2 * arms + 1],
        }
    }

    /// An empty window like `m` (same steps and scaling) for `rows` robots.
    pub fn new_like(m: &Memory, rows: usize) -> Self {
        Self {
            history: History::new(rows, m.history.steps(), m.history.width()),
            arms: m.arms,
            rate_scale: m.rate_scale,
            reward_scale: m.reward_scale,
            feature: m.feature.clone(),
        }
    }

    /// The policy's input length: the arm lengths and the window.
    pub fn obs_dim(&self) -> usize {
        self.history.obs_dim(self.arms)
    }

    /// Record robot `row`'s step: `x` = (lengths before it, applied rates), `y` = its reward.
    pub fn remember(&mut self, row: usize, x: &[f64], y: f64) {
        let a = self.arms;
        for i in 0..a {
            self.feature[i] = x[i] as f32;
            self.feature[a + i] = (x[a + i] * self.rate_scale) as f32;
        }
        self.feature[2 * a] = (y * self.reward_scale) as f32;
        self.history.push(row, &self.feature);
    }

    /// Forget robot `row`'s past (its episode starts again).
    pub fn clear(&mut self, row: usize) {
        self.history.clear(row);
    }

    /// Forget every robot's past.
    pub fn clear_all(&mut self) {
        self.history.clear_all();
    }

    /// The policy's inputs of every row at arm lengths `obs` (`rows × arms`), written into
    /// `out` (resized to `rows × obs_dim`; no allocation once it has that length).
    pub fn extend(&self, obs: &[f32], out: &mut Vec<f32>) {
        out.resize(self.history.rows() * self.obs_dim(), 0.0);
        self.history.extend(obs, out);
    }
}
