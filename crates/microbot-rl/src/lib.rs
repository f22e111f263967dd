//! # microbot-rl — a generic PPO learner on burn
//!
//! Proximal Policy Optimisation (Schulman et al. 2017) for continuous actions, generic over a
//! batched environment ([`VecEnv`]); nothing in it knows about micro-robots. Defaults follow
//! CleanRL's `ppo_continuous_action.py`.
//!
//! ## The objective
//! Policy `π_θ(a|s) = N(μ_θ(s), diag e^{2 log σ})` with a state-independent, learned `log σ`;
//! value `V_φ(s)`; separate MLPs (64-64 tanh by default, orthogonal init: gain √2, actor head
//! 0.01, critic head 1). With GAE advantages `Â_t` (see [`buffer`]), normalised per minibatch,
//! and `r_t(θ) = π_θ(a_t|s_t)/π_old(a_t|s_t)`, one minibatch minimises
//!
//! ```text
//!  L = E[max(−Â r, −Â clip(r, 1−ε, 1+ε))] − c_ent E[H(π_θ)]
//!      + c_vf ½ E[max((V − R)², (V_old + clip(V − V_old, −ε, ε) − R)²)]
//! ```
//!
//! (the value clipping optional), with `H = Σ_j (log σ_j + ½ log(2πe))`. The gradient of the
//! whole parameter vector is clipped to global L2 norm `max_grad_norm` (burn's built-in clipping
//! works per tensor, so it is done here on the flat vector) and applied by Adam (`ε = 1e-5`),
//! with an optional linear learning-rate anneal and an optional KL early stop
//! (`approx_kl = E[(r − 1) − log r]`).
//!
//! ## Where the work happens
//! Parameters live in one flat host vector `θ` (actor, critic, log-std): global clipping, Adam
//! and checkpoints are loops over it. Each minibatch uploads the network weights to burn, runs
//! both networks forward on a burn CPU device (ndarray by default; flex with the `flex`
//! feature and `backend = "flex"`), evaluates the objective's head — everything after `μ` and
//! `V` — and its gradient on the host ([`ppo`]'s `loss` module states the formulas), and
//! back-propagates that gradient through the networks with burn's operations, the backward pass
//! written out ([`mlp`] states it; bit-identical to burn's autodiff, tested, and without its
//! graph bookkeeping). Rollout inference, sampling, GAE and
//! normalisation run on the host, where a batch of 20 observations costs microseconds.
//! [`ops`] holds the one burn operation of the crate (a `tanh` that keeps its output).
//!
//! ## With memory
//! [`recurrent`] is the same learner with a GRU torso under the heads — for tasks where the
//! current observation does not say what to do — trained by truncated back-propagation through
//! time on the host ([`host`]'s products).
//!
//! ## Determinism
//! One seeded PCG stream drives initialisation, sampling and minibatch shuffling; a learner
//! saved with [`Ppo::save`] and restored with [`Ppo::load`] continues bit-identically.
//!
//! ```
//! use microbot_rl::{Ppo, PpoParams, RolloutBuffer, StepBatch, VecEnv};
//! /// Reward −(a − s)², one-step episodes: the optimum is a = s.
//! struct Match { s: Vec<f32>, t: u32 }
//! impl VecEnv for Match {
//!     fn num_envs(&self) -> usize { self.s.len() }
//!     fn obs_dim(&self) -> usize { 1 }
//!     fn act_dim(&self) -> usize { 1 }
//!     fn reset(&mut self, obs: &mut [f32]) { obs.copy_from_slice(&self.s) }
//!     fn step(&mut self, a: &[f32], out: &mut StepBatch) {
//!         for e in 0..self.s.len() {
//!             out.rewards[e] = -(a[e] - self.s[e]).powi(2);
//!             out.terminated[e] = true;
//!             self.t += 1;
//!             self.s[e] = ((self.t * 7919 % 200) as f32) / 100.0 - 1.0;
//!             out.obs[e] = self.s[e];
//!         }
//!     }
//! }
//! let mut env = Match { s: vec![0.0; 8], t: 0 };
//! let mut ppo = Ppo::new(PpoParams { total_updates: 2, ..PpoParams::default() }.check().unwrap(), 1, 1).unwrap();
//! let mut buf = RolloutBuffer::new(8, 1, 1);
//! let rollout = ppo.collect(&mut env, 16, &mut buf).unwrap();
//! assert_eq!(rollout.steps, 128);
//! let stats = ppo.update(&buf).unwrap();
//! assert!(stats.grad_norm > 0.0);
//! ```

pub mod buffer;
pub mod env;
pub mod error;
pub mod history;
pub mod host;
pub mod mlp;
pub mod norm;
pub mod ops;
pub mod params;
pub mod ppo;
pub mod recurrent;

pub use buffer::RolloutBuffer;
pub use env::{StepBatch, VecEnv};
pub use error::{PpoParam, RlError};
pub use history::History;
pub use norm::RunningNorm;
pub use params::{Activation, Backend, PpoParams, PpoValidParams};
pub use ppo::{Acted, Ppo, RolloutStats, UpdateStats};
pub use recurrent::{RecurrentParams, RecurrentPpo, RecurrentRollout};
