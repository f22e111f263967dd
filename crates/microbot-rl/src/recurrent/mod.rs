//! Recurrent PPO: the policy and the value remember, through a gated recurrent unit.
//!
//! A policy that sees only the current observation cannot act on what it saw before: in a
//! partially observed task (a pendulum without its velocity, a medium that is not announced)
//! the best memoryless policy can be far from the best one. Here a GRU torso ([`gru`]) reads the
//! observations one step at a time and the PPO heads read its state:
//!
//! ```text
//! h_t = GRU(x_t, m_t h_{t−1}),    μ_t = f_π(h_t),    V_t = f_V(h′_t),
//! ```
//!
//! with `m_t = 0` at an episode's first step (the memory of the last episode is dropped) and the
//! Gaussian policy `N(μ_t, diag σ²)` of [`crate::Ppo`] (state-independent, learned `log σ`). The
//! critic has its own GRU (`h′`, the default, as sb3-contrib's `RecurrentPPO`) or reads the
//! actor's (`shared_torso`); the heads are MLPs (`actor_hidden`, `critic_hidden`) on the `H`
//! hidden units.
//!
//! ## Training
//! Rollouts are stored as sequences: each stream (environment) of the rollout is cut into chunks
//! of `bptt_len` steps, and each chunk remembers the hidden state it started from. A minibatch is
//! a set of chunks (`minibatch_size / bptt_len` of them, shuffled each epoch); it is replayed
//! from the stored states through the current weights, episode starts inside a chunk reset the
//! state as in the rollout, and the PPO objective of [`crate::ppo`] (the same clipped surrogate,
//! value loss, entropy and advantage normalisation, over the minibatch's steps) is
//! back-propagated through the heads and then through time inside each chunk (truncated BPTT: no
//! gradient flows into the stored starting state). GAE, Adam, global gradient clipping and the
//! learning-rate anneal are the feed-forward learner's.
//!
//! The whole training pass runs on the host ([`crate::host`]'s products; the backward pass
//! written out, [`gru`] states its equations). The same gradient computed by burn's autodiff
//! ([`RecurrentPpo::gradient`] with [`Backprop::Autodiff`]) is the tests' reference and the
//! bench's rival (`benches/recurrent.rs`); the host pass is the one kept because it is faster
//! (docs/ppo.md gives the measured ratio).
//!
//! ## Memory outside training
//! Acting needs the state of every environment: a [`Memory`], created by
//! [`RecurrentPpo::memory`] and passed to [`RecurrentPpo::act`] with the episode starts. The
//! learner's own collection keeps its memory in its checkpoint, so that a restored learner
//! continues its episodes bit-identically.
//!
//! ```
//! use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo, RecurrentRollout};
//! use microbot_rl::{PpoParams, StepBatch, VecEnv};
//! /// The first observation of an episode is a cue ±1, then zeros; the reward at each of the
//! /// next steps is −(a − cue)²: only a policy that remembers can earn 0.
//! struct Cue { t: Vec<usize>, cue: Vec<f32>, k: u32 }
//! impl VecEnv for Cue {
//!     fn num_envs(&self) -> usize { self.t.len() }
//!     fn obs_dim(&self) -> usize { 1 }
//!     fn act_dim(&self) -> usize { 1 }
//!     fn reset(&mut self, obs: &mut [f32]) { obs.copy_from_slice(&self.cue) }
//!     fn step(&mut self, a: &[f32], out: &mut StepBatch) {
//!         for e in 0..self.t.len() {
//!             out.rewards[e] = if self.t[e] == 0 { 0.0 } else { -(a[e] - self.cue[e]).powi(2) };
//!             self.t[e] += 1;
//!             out.truncated[e] = self.t[e] == 4;
//!             out.obs[e] = 0.0;
//!             if out.truncated[e] {
//!                 self.k += 1;
//!                 (self.t[e], self.cue[e]) = (0, if self.k % 3 == 0 { 1.0 } else { -1.0 });
//!                 out.obs[e] = self.cue[e];
//!             }
//!         }
//!     }
//! }
//! let params = RecurrentParams { gru_hidden: 8, bptt_len: 4, ..RecurrentParams::default() };
//! let mut ppo = RecurrentPpo::new(params.check().unwrap(), 1, 1).unwrap();
//! let mut env = Cue { t: vec![0; 2], cue: vec![1.0, -1.0], k: 0 };
//! let mut rollout = RecurrentRollout::new(2, 1, 1);
//! let stats = ppo.collect(&mut env, 16, &mut rollout).unwrap();
//! assert_eq!((stats.steps, stats.episode_returns.len()), (32, 8));
//! assert!(ppo.update(&rollout).unwrap().grad_norm > 0.0);
//! ```

mod autodiff;
mod checkpoint;
pub mod gru;
mod online;
mod rollout;
mod train;

pub use gru::{Gru, GruTrace, Sequences};
pub use online::Online;
pub use rollout::RecurrentRollout;
pub use train::Backprop;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::error::PpoParam;
use crate::mlp::Layout;
use crate::ppo::{Acted, sample_gaussian};
use crate::{PpoParams, PpoValidParams, RlError, RunningNorm};

/// Recurrent PPO's settings: the PPO settings and the torso's.
///
/// `ppo.minibatch_size` counts environment steps, as in Stable-Baselines3: a minibatch holds
/// `max(1, minibatch_size / bptt_len)` chunks. `ppo.actor_hidden` and `ppo.critic_hidden` are
/// the heads above the GRU (`[]` for a linear head).
///
/// ```
/// use microbot_rl::recurrent::RecurrentParams;
/// let p = RecurrentParams::default();
/// assert_eq!((p.gru_hidden, p.bptt_len, p.shared_torso), (64, 32, false));
/// let err = RecurrentParams { bptt_len: 0, ..p }.check().unwrap_err();
/// assert!(err.to_string().contains("bptt_len"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecurrentParams {
    /// The PPO settings ([`PpoParams`]).
    pub ppo: PpoParams,
    /// Hidden units `H` of the GRU (default 64).
    pub gru_hidden: usize,
    /// Steps of a training sequence: back-propagation through time is truncated there (default 32).
    pub bptt_len: usize,
    /// One GRU read by both heads (`true`) or one per head (default `false`).
    pub shared_torso: bool,
}

impl Default for RecurrentParams {
    fn default() -> Self {
        Self { ppo: PpoParams::default(), gru_hidden: 64, bptt_len: 32, shared_torso: false }
    }
}

/// The longest training sequence ([`RecurrentParams::bptt_len`]).
pub const MAX_BPTT: usize = 1 << 16;

impl RecurrentParams {
    /// Validate every field (the PPO settings with [`PpoParams::check`]).
    pub fn check(&self) -> Result<RecurrentValidParams, RlError> {
        let ppo = self.ppo.check()?;
        let bad = |field, reason: String| Err(RlError::InvalidParam { field, reason });
        if !(1..=crate::params::MAX_WIDTH).contains(&self.gru_hidden) {
            return bad(
                PpoParam::GruHidden,
                format!("must be in 1..={}, got {}", crate::params::MAX_WIDTH, self.gru_hidden),
            );
        }
        if !(1..=MAX_BPTT).contains(&self.bptt_len) {
            return bad(PpoParam::BpttLen, format!("must be in 1..={MAX_BPTT}, got {}", self.bptt_len));
        }
        Ok(RecurrentValidParams { params: self.clone(), ppo })
    }
}

/// Validated [`RecurrentParams`] (from [`RecurrentParams::check`]).
///
/// ```
/// let valid = microbot_rl::recurrent::RecurrentParams::default().check().unwrap();
/// assert_eq!(valid.params().gru_hidden, 64);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RecurrentValidParams {
    params: RecurrentParams,
    ppo: PpoValidParams,
}

impl RecurrentValidParams {
    /// The settings as written (every field checked).
    pub fn params(&self) -> &RecurrentParams {
        &self.params
    }

    /// The same settings with another seed.
    pub fn with_seed(self, seed: u64) -> Self {
        let ppo = self.ppo.with_seed(seed);
        Self { params: RecurrentParams { ppo: ppo.params().clone(), ..self.params }, ppo }
    }
}

/// The hidden states of `rows` environments: the actor's GRU and, unless the torso is shared,
/// the critic's (`rows × H` each).
///
/// ```
/// use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo};
/// let ppo = RecurrentPpo::new(RecurrentParams::default().check().unwrap(), 3, 1).unwrap();
/// let memory = ppo.memory(4);
/// assert_eq!((memory.rows(), memory.actor().len(), memory.critic().len()), (4, 4 * 64, 4 * 64));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    rows: usize,
    actor: Vec<f32>,
    critic: Vec<f32>,
}

impl Memory {
    /// Environments held.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The actor's hidden states, `rows × H`.
    pub fn actor(&self) -> &[f32] {
        &self.actor
    }

    /// The critic's hidden states, `rows × H` (empty when the torso is shared).
    pub fn critic(&self) -> &[f32] {
        &self.critic
    }

    /// Every state as one vector: the actor's `rows × H`, then the critic's (what
    /// [`RecurrentPpo::memory_from`] reads back).
    pub fn values(&self) -> Vec<f32> {
        [&self.actor[..], &self.critic[..]].concat()
    }

    /// Forget everything (all states to 0).
    pub fn clear(&mut self) {
        self.actor.fill(0.0);
        self.critic.fill(0.0);
    }

    /// Row `e`'s states, actor's then critic's (what a training chunk starts from).
    fn row(&self, e: usize) -> impl Iterator<Item = f32> + '_ {
        let h = self.actor.len() / self.rows.max(1);
        let hc = self.critic.len() / self.rows.max(1);
        self.actor[e * h..(e + 1) * h].iter().chain(&self.critic[e * hc..(e + 1) * hc]).copied()
    }
}

/// A PPO learner whose actor and critic read a GRU's state (module docs).
///
/// ```
/// use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo};
/// let mut ppo = RecurrentPpo::new(RecurrentParams::default().check().unwrap(), 2, 1).unwrap();
/// let mut memory = ppo.memory(1);
/// let first = ppo.act(&[0.5, -0.5], &mut memory, &[true], true);
/// let second = ppo.act(&[0.5, -0.5], &mut memory, &[false], true);
/// assert_ne!(first.actions, second.actions, "the same observation, another memory");
/// ```
#[derive(Debug, Clone)]
pub struct RecurrentPpo {
    cfg: RecurrentParams,
    backend: burn_flat::AvailableBackend,
    obs_dim: usize,
    act_dim: usize,
    actor_gru: Gru,
    /// The critic's own GRU (`None` when the torso is shared).
    critic_gru: Option<Gru>,
    actor: Layout,
    critic: Layout,
    log_std_at: usize,
    state: LearnerState,
}

/// Everything that changes while learning (and is checkpointed).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LearnerState {
    /// Parameters: actor GRU, critic GRU (if any), actor head, critic head, log-std.
    theta: Vec<f32>,
    adam_m: Vec<f32>,
    adam_v: Vec<f32>,
    adam_t: u64,
    rng: Pcg64,
    norm: Option<RunningNorm>,
    updates: u64,
    env_steps: u64,
    /// Where the next rollout continues: raw observations, episode starts, the hidden states.
    pending: Option<Pending>,
    running_returns: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct Pending {
    obs: Vec<f32>,
    starts: Vec<bool>,
    memory: Memory,
}

impl RecurrentPpo {
    /// A learner for `obs_dim`-dimensional observations and `act_dim`-dimensional actions.
    pub fn new(config: RecurrentValidParams, obs_dim: usize, act_dim: usize) -> Result<Self, RlError> {
        let (cfg, backend) = (config.params, config.ppo.backend());
        if obs_dim == 0 || act_dim == 0 {
            return Err(RlError::Dimension(format!("obs_dim = {obs_dim} and act_dim = {act_dim} must be ≥ 1")));
        }
        let h = cfg.gru_hidden;
        let actor_gru = Gru::new(obs_dim, h, 0);
        let critic_gru = (!cfg.shared_torso).then(|| Gru::new(obs_dim, h, actor_gru.end()));
        let heads_at = critic_gru.map_or(actor_gru.end(), |g| g.end());
        let sizes = |hidden: &[usize], out: usize| [&[h][..], hidden, &[out]].concat();
        let p = &cfg.ppo;
        let actor = Layout::new(&sizes(&p.actor_hidden, act_dim), p.activation, heads_at);
        let critic = Layout::new(&sizes(&p.critic_hidden, 1), p.activation, actor.end());
        let log_std_at = critic.end();
        let n = log_std_at + act_dim;
        let mut theta = vec![0.0f32; n];
        let mut rng = Pcg64::seed_from_u64(p.seed);
        actor_gru.init(&mut theta, &mut rng);
        if let Some(g) = critic_gru {
            g.init(&mut theta, &mut rng);
        }
        actor.init(&mut theta, 0.01, &mut rng);
        critic.init(&mut theta, 1.0, &mut rng);
        theta[log_std_at..].iter_mut().for_each(|v| *v = p.init_log_std as f32);
        let norm = p.normalize_obs.then(|| RunningNorm::new(obs_dim));
        Ok(Self {
            obs_dim,
            act_dim,
            actor_gru,
            critic_gru,
            actor,
            critic,
            log_std_at,
            state: LearnerState {
                adam_m: vec![0.0; n],
                adam_v: vec![0.0; n],
                theta,
                adam_t: 0,
                rng,
                norm,
                updates: 0,
                env_steps: 0,
                pending: None,
                running_returns: vec![],
            },
            cfg,
            backend,
        })
    }

    /// The settings.
    pub fn config(&self) -> &RecurrentParams {
        &self.cfg
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action dimension.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// All parameters, flat: actor GRU, critic GRU (unless shared), actor head, critic head,
    /// log-std.
    pub fn parameters(&self) -> &[f32] {
        &self.state.theta
    }

    /// Updates done so far.
    pub fn updates(&self) -> u64 {
        self.state.updates
    }

    /// Environment steps collected so far by [`RecurrentPpo::collect`].
    pub fn env_steps(&self) -> u64 {
        self.state.env_steps
    }

    /// The state-independent log standard deviations of the policy.
    pub fn log_std(&self) -> &[f32] {
        &self.state.theta[self.log_std_at..]
    }

    /// Restart the learner's sampling stream from `seed`.
    pub fn reseed(&mut self, seed: u64) {
        self.state.rng = Pcg64::seed_from_u64(seed);
    }

    /// Zero hidden states for `rows` environments.
    pub fn memory(&self, rows: usize) -> Memory {
        let h = self.cfg.gru_hidden;
        let critic = if self.critic_gru.is_some() { rows * h } else { 0 };
        Memory { rows, actor: vec![0.0; rows * h], critic: vec![0.0; critic] }
    }

    /// The states of `rows` environments from [`Memory::values`]' layout; an error if their
    /// number does not fit this learner's torso.
    ///
    /// ```
    /// use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo};
    /// let ppo = RecurrentPpo::new(RecurrentParams { gru_hidden: 2, ..RecurrentParams::default() }.check().unwrap(), 1, 1).unwrap();
    /// let m = ppo.memory_from(1, vec![0.1, 0.2, 0.3, 0.4]).unwrap();
    /// assert_eq!((m.actor(), m.critic()), (&[0.1, 0.2][..], &[0.3, 0.4][..]));
    /// assert!(ppo.memory_from(1, vec![0.0; 3]).is_err());
    /// ```
    pub fn memory_from(&self, rows: usize, values: Vec<f32>) -> Result<Memory, RlError> {
        let (h, w) = (self.cfg.gru_hidden, self.memory_width());
        if values.len() != rows * w || values.iter().any(|v| !v.is_finite()) {
            return Err(RlError::Dimension(format!(
                "a memory of {rows} rows holds {} finite values, got {}",
                rows * w,
                values.len()
            )));
        }
        let mut actor = values;
        let critic = actor.split_off(rows * h);
        Ok(Memory { rows, actor, critic })
    }

    /// Values a training chunk starts from per environment: `H`, or `2H` with a critic GRU.
    fn memory_width(&self) -> usize {
        self.cfg.gru_hidden * if self.critic_gru.is_some() { 2 } else { 1 }
    }

    fn normalized(&self, obs: &[f32]) -> Vec<f32> {
        let mut x = obs.to_vec();
        if let Some(n) = &self.state.norm {
            n.normalize(&mut x);
        }
        x
    }

    /// Act on the raw observations of `memory.rows()` environments: forget the state where
    /// `starts` is true (an episode's first step), advance the hidden states, and sample
    /// `a = μ + σ z` from the learner's stream (or take `μ` when `deterministic`), with the
    /// log-probabilities of the unclipped actions and the values.
    ///
    /// # Panics
    /// If `obs` is not `rows × obs_dim` or `starts` not `rows` long (a caller's layout error).
    pub fn act(&mut self, obs: &[f32], memory: &mut Memory, starts: &[bool], deterministic: bool) -> Acted {
        let (x, mut mean, values) = self.forward(obs, memory, starts);
        let theta = &self.state.theta;
        let logp = sample_gaussian(&mut mean, &theta[self.log_std_at..], &mut self.state.rng, deterministic);
        Acted { obs: x, actions: mean, logp, values }
    }

    /// The policy's mean actions for `memory.rows()` raw observations, advancing the hidden
    /// states as [`RecurrentPpo::act`] does (no sampling: the learner's stream is untouched).
    ///
    /// ```
    /// use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo};
    /// let mut ppo = RecurrentPpo::new(RecurrentParams::default().check().unwrap(), 2, 1).unwrap();
    /// let (mut a, mut b) = (ppo.memory(1), ppo.memory(1));
    /// let mean = ppo.mean_action(&[0.5, -0.5], &mut a, &[true]);
    /// assert_eq!(mean, ppo.act(&[0.5, -0.5], &mut b, &[true], true).actions);
    /// assert_eq!(a, b);
    /// ```
    ///
    /// # Panics
    /// As [`RecurrentPpo::act`].
    pub fn mean_action(&self, obs: &[f32], memory: &mut Memory, starts: &[bool]) -> Vec<f32> {
        self.forward(obs, memory, starts).1
    }

    /// Normalised observations, means and values for `memory.rows()` raw observations, the
    /// states advanced.
    fn forward(&self, obs: &[f32], memory: &mut Memory, starts: &[bool]) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let n = memory.rows;
        assert!(obs.len() == n * self.obs_dim && starts.len() == n, "obs and starts must cover the memory's rows");
        let x = self.normalized(obs);
        let theta = &self.state.theta;
        let mut scratch = vec![];
        self.actor_gru.step(theta, &x, &mut memory.actor, starts, n, &mut scratch);
        if let Some(g) = &self.critic_gru {
            g.step(theta, &x, &mut memory.critic, starts, n, &mut scratch);
        }
        let critic_in = if self.critic_gru.is_some() { &memory.critic } else { &memory.actor };
        let (mut mean, mut values) = (vec![], vec![]);
        self.actor.forward_host(theta, &memory.actor, n, &mut mean);
        self.critic.forward_host(theta, critic_in, n, &mut values);
        (x, mean, values)
    }

    /// The value of raw observation `obs` for environment `e` continuing from `memory` (not
    /// changed): what a rollout bootstraps from where it is cut.
    fn value_after(&self, obs: &[f32], memory: &Memory, e: usize, start: bool) -> f32 {
        let x = self.normalized(obs);
        let h = self.cfg.gru_hidden;
        let (gru, states) = match &self.critic_gru {
            Some(g) => (g, &memory.critic),
            None => (&self.actor_gru, &memory.actor),
        };
        let mut row = states[e * h..(e + 1) * h].to_vec();
        gru.step(&self.state.theta, &x, &mut row, &[start], 1, &mut vec![]);
        let mut v = vec![];
        self.critic.forward_host(&self.state.theta, &row, 1, &mut v);
        v[0]
    }

    /// Update the observation normaliser with raw observations (`n` rows); a no-op without
    /// normalisation. [`RecurrentPpo::collect`] does this itself.
    pub fn observe_raw(&mut self, obs: &[f32], n: usize) {
        if let Some(norm) = &mut self.state.norm {
            norm.update(obs, n);
        }
    }
}
