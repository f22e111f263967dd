//! The PPO learner: acting and the update loop here; rollout collection (`rollout.rs`), the
//! minibatch objective (`loss.rs`: the networks on burn, the objective's head and its gradient
//! on the host) and checkpoints (`checkpoint.rs`) in their own files; Adam and gradient clipping
//! are `burn-flat`'s, shared with the learned partial models.

mod checkpoint;
pub(crate) use checkpoint::{check_saved, read as read_checkpoint, write_atomically};
pub(crate) use rollout::check_dimensions;
pub(crate) mod loss;
mod rollout;

pub use burn_flat::{Adam, clip_global_norm};

use burn_flat::AdamSlots;
use loss::Minibatch;

use burn::tensor::Device;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::mlp::Layout;
use crate::params::PpoValidParams;
use crate::{PpoParams, RlError, RolloutBuffer, RunningNorm};

const LN_2PI: f32 = 1.837_877_1;

/// Statistics of one update (means over the minibatches of all epochs run).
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
/// use microbot_rl::{Ppo, PpoParams, RolloutBuffer};
/// let mut ppo = Ppo::new(PpoParams { epochs: 2, minibatch_size: 8, ..PpoParams::default() }.check().unwrap(), 1, 1).unwrap();
/// let mut buf = RolloutBuffer::new(2, 1, 1);
/// ppo.collect(&mut Still, 8, &mut buf).unwrap();
/// let stats = ppo.update(&buf).unwrap();
/// assert_eq!(stats.epochs, 2);
/// assert!(stats.grad_norm > 0.0 && stats.learning_rate > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss (½ squared error, clipped if configured).
    pub value_loss: f64,
    /// Policy entropy (nats).
    pub entropy: f64,
    /// Approximate KL `E[(r − 1) − log r]` of the last epoch.
    pub approx_kl: f64,
    /// Fraction of samples whose ratio left `[1 − ε, 1 + ε]`.
    pub clip_fraction: f64,
    /// `1 − Var[R − V] / Var[R]` of the rollout's values.
    pub explained_variance: f64,
    /// Global gradient norm before clipping.
    pub grad_norm: f64,
    /// Learning rate used.
    pub learning_rate: f64,
    /// Epochs run (fewer than configured after a KL early stop).
    pub epochs: usize,
}

/// Statistics of one rollout.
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
/// use microbot_rl::{Ppo, PpoParams, RolloutBuffer};
/// let mut ppo = Ppo::new(PpoParams::default().check().unwrap(), 1, 1).unwrap();
/// let mut buf = RolloutBuffer::new(2, 1, 1);
/// let rollout = ppo.collect(&mut Still, 5, &mut buf).unwrap();
/// assert_eq!((rollout.steps, rollout.episode_returns.len()), (10, 10), "every step ends an episode");
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RolloutStats {
    /// Undiscounted returns of the episodes that ended during the rollout.
    pub episode_returns: Vec<f64>,
    /// Environment steps collected.
    pub steps: usize,
}

/// What the policy did for a batch of observations.
///
/// ```
/// use microbot_rl::{Ppo, PpoParams};
/// let mut ppo = Ppo::new(PpoParams::default().check().unwrap(), 2, 1).unwrap();
/// let acted = ppo.act(&[0.1, 0.2, 0.3, 0.4], 2, true);
/// assert_eq!((acted.actions.len(), acted.logp.len(), acted.values.len()), (2, 2, 2));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Acted {
    /// Normalised observations (what the networks saw; store these in the buffer).
    pub obs: Vec<f32>,
    /// Sampled (or mean) actions, unclipped.
    pub actions: Vec<f32>,
    /// Log-probabilities of the actions.
    pub logp: Vec<f32>,
    /// Value estimates.
    pub values: Vec<f32>,
}

/// A PPO learner for continuous actions: Gaussian actor with state-independent log-std and a
/// separate critic, trained on burn (see the crate documentation for the objective).
///
/// ```
/// use microbot_rl::{Ppo, PpoParams};
/// let cfg = PpoParams { seed: 1, ..PpoParams::default() };
/// let mut ppo = Ppo::new(cfg.check().unwrap(), 2, 1).unwrap();
/// let acted = ppo.act(&[0.5, -0.5, 0.1, 0.2], 2, false);
/// assert_eq!(acted.actions.len(), 2);
/// assert_eq!(ppo.mean_action(&[0.5, -0.5], 1).len(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct Ppo {
    cfg: PpoParams,
    /// `cfg.backend`, checked to be built in.
    backend: burn_flat::AvailableBackend,
    obs_dim: usize,
    act_dim: usize,
    actor: Layout,
    critic: Layout,
    log_std_at: usize,
    /// Everything that changes while learning (and is checkpointed).
    state: LearnerState,
    /// The plain (non-autodiff) burn device the networks train on (`mlp`'s written-out backward).
    device: Device,
}

/// The mutable state of a learner: exactly what a checkpoint stores besides the configuration.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LearnerState {
    /// Parameters: actor, critic, log-std.
    theta: Vec<f32>,
    adam_m: Vec<f32>,
    adam_v: Vec<f32>,
    adam_t: u64,
    rng: Pcg64,
    norm: Option<RunningNorm>,
    updates: u64,
    env_steps: u64,
    /// Observations the next rollout continues from (raw) and per-env running returns.
    pending_obs: Option<Vec<f32>>,
    running_returns: Vec<f64>,
}

impl Ppo {
    /// A learner for `obs_dim`-dimensional observations and `act_dim`-dimensional actions.
    pub fn new(config: PpoValidParams, obs_dim: usize, act_dim: usize) -> Result<Self, RlError> {
        let (cfg, backend) = (config.params().clone(), config.backend());
        if obs_dim == 0 || act_dim == 0 {
            return Err(RlError::Dimension(format!("obs_dim = {obs_dim} and act_dim = {act_dim} must be ≥ 1")));
        }
        let sizes = |hidden: &[usize], out: usize| {
            let mut s = vec![obs_dim];
            s.extend_from_slice(hidden);
            s.push(out);
            s
        };
        let actor = Layout::new(&sizes(&cfg.actor_hidden, act_dim), cfg.activation, 0);
        let critic = Layout::new(&sizes(&cfg.critic_hidden, 1), cfg.activation, actor.end());
        let log_std_at = critic.end();
        let n = log_std_at + act_dim;
        let mut theta = vec![0.0f32; n];
        let mut rng = Pcg64::seed_from_u64(cfg.seed);
        actor.init(&mut theta, 0.01, &mut rng);
        critic.init(&mut theta, 1.0, &mut rng);
        theta[log_std_at..].iter_mut().for_each(|v| *v = cfg.init_log_std as f32);
        let norm = cfg.normalize_obs.then(|| RunningNorm::new(obs_dim));
        let device = backend.plain_device();
        Ok(Self {
            obs_dim,
            act_dim,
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
                pending_obs: None,
                running_returns: vec![],
            },
            device,
            cfg,
            backend,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PpoParams {
        &self.cfg
    }

    /// The configuration as the checked type (valid: the learner was built from it).
    pub fn valid_params(&self) -> PpoValidParams {
        PpoValidParams::checked(self.cfg.clone(), self.backend)
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action dimension.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// All parameters, flat: actor, critic, log-std.
    pub fn parameters(&self) -> &[f32] {
        &self.state.theta
    }

    /// Updates done so far.
    pub fn updates(&self) -> u64 {
        self.state.updates
    }

    /// Environment steps collected so far by [`Ppo::collect`].
    pub fn env_steps(&self) -> u64 {
        self.state.env_steps
    }

    /// The state-independent log standard deviations of the policy.
    pub fn log_std(&self) -> &[f32] {
        &self.state.theta[self.log_std_at..]
    }

    /// Set the step size of the updates from now on — a schedule's value, read before each
    /// update as Stable-Baselines3 reads one — checked as [`PpoParams::learning_rate`] is (with
    /// `anneal_lr`, the annealing scales the new rate).
    ///
    /// ```
    /// use microbot_rl::{Ppo, PpoParams};
    /// let mut ppo = Ppo::new(PpoParams::default().check().unwrap(), 3, 1).unwrap();
    /// ppo.set_learning_rate(1e-4).unwrap();
    /// assert_eq!(ppo.config().learning_rate, 1e-4);
    /// assert!(ppo.set_learning_rate(-1.0).is_err() && ppo.set_learning_rate(f64::NAN).is_err());
    /// assert_eq!(ppo.config().learning_rate, 1e-4, "a refused rate changes nothing");
    /// ```
    pub fn set_learning_rate(&mut self, lr: f64) -> Result<(), RlError> {
        PpoParams { learning_rate: lr, ..self.cfg.clone() }.check()?;
        self.cfg.learning_rate = lr;
        Ok(())
    }

    /// Restart the learner's sampling stream from `seed` (for example after cloning a learner,
    /// so that the copy explores independently of the original).
    pub fn reseed(&mut self, seed: u64) {
        self.state.rng = Pcg64::seed_from_u64(seed);
    }

    fn normalized(&self, obs: &[f32]) -> Vec<f32> {
        let mut x = obs.to_vec();
        if let Some(n) = &self.state.norm {
            n.normalize(&mut x);
        }
        x
    }

    /// Update the observation normaliser with raw observations (`n` rows); a no-op without
    /// normalisation. [`Ppo::collect`] does this itself.
    pub fn observe_raw(&mut self, obs: &[f32], n: usize) {
        if let Some(norm) = &mut self.state.norm {
            norm.update(obs, n);
        }
    }

    /// Mean action of the policy for `n` raw observations (deterministic policy).
    pub fn mean_action(&self, obs: &[f32], n: usize) -> Vec<f32> {
        let x = self.normalized(obs);
        let mut out = vec![];
        self.actor.forward_host(&self.state.theta, &x, n, &mut out);
        out
    }

    /// Value estimates for `n` raw observations.
    pub fn value(&self, obs: &[f32], n: usize) -> Vec<f32> {
        let x = self.normalized(obs);
        let mut out = vec![];
        self.critic.forward_host(&self.state.theta, &x, n, &mut out);
        out
    }

    /// Act on `n` raw observations: sample `a = μ + σ z` from the learner's seeded stream (or take
    /// `μ` when `deterministic`), with log-probabilities of the unclipped sample and values.
    pub fn act(&mut self, obs: &[f32], n: usize, deterministic: bool) -> Acted {
        let x = self.normalized(obs);
        let (mut mean, mut values) = (vec![], vec![]);
        self.actor.forward_host(&self.state.theta, &x, n, &mut mean);
        self.critic.forward_host(&self.state.theta, &x, n, &mut values);
        let log_std = &self.state.theta[self.log_std_at..];
        let mut actions = mean;
        let logp = sample_gaussian(&mut actions, log_std, &mut self.state.rng, deterministic);
        Acted { obs: x, actions, logp, values }
    }

    /// One PPO update on `buffer` (every segment must be closed).
    pub fn update(&mut self, buffer: &RolloutBuffer) -> Result<UpdateStats, RlError> {
        let cfg = self.cfg.clone();
        let (adv, ret) = buffer.advantages(cfg.gamma, cfg.gae_lambda)?;
        let (obs, act, old_logp, old_v) = buffer.flat();
        let total = adv.len();
        if total == 0 {
            return Err(RlError::Buffer("no transitions to learn from".into()));
        }
        let lr = learning_rate(&cfg, self.state.updates);
        let (od, ad) = (self.obs_dim, self.act_dim);
        let mut idx: Vec<usize> = (0..total).collect();
        let mut sums = UpdateStats { learning_rate: lr, ..UpdateStats::default() };
        let mut batches = 0usize;
        let mut grad = vec![0.0f32; self.state.theta.len()];
        for epoch in 0..cfg.epochs {
            // Fisher–Yates shuffle from the learner's stream.
            for i in (1..total).rev() {
                let j = self.state.rng.random_range(0..=i);
                idx.swap(i, j);
            }
            let (mut kl_sum, mut kl_n) = (0.0, 0usize);
            for chunk in idx.chunks(cfg.minibatch_size) {
                let b = chunk.len();
                let gather = |src: &[f32], w: usize| -> Vec<f32> {
                    let mut v = Vec::with_capacity(b * w);
                    for &i in chunk {
                        v.extend_from_slice(&src[i * w..(i + 1) * w]);
                    }
                    v
                };
                let mut mb_adv = gather(&adv, 1);
                if cfg.norm_adv && b > 1 {
                    let m = mb_adv.iter().map(|&a| a as f64).sum::<f64>() / b as f64;
                    let s = (mb_adv.iter().map(|&a| (a as f64 - m).powi(2)).sum::<f64>() / (b - 1) as f64).sqrt();
                    mb_adv.iter_mut().for_each(|a| *a = ((*a as f64 - m) / (s + 1e-8)) as f32);
                }
                let mb = Minibatch {
                    obs: gather(&obs, od),
                    act: gather(&act, ad),
                    old_logp: gather(&old_logp, 1),
                    adv: mb_adv,
                    ret: gather(&ret, 1),
                    old_v: gather(&old_v, 1),
                };
                let out = self.minibatch_step(mb, &mut grad);
                let slots =
                    AdamSlots { m: &mut self.state.adam_m, v: &mut self.state.adam_v, t: &mut self.state.adam_t };
                let norm = descend(&cfg, &mut self.state.theta, &mut grad, slots, lr);
                sums.add_minibatch(&out, norm);
                kl_sum += out.approx_kl * b as f64;
                kl_n += b;
                batches += 1;
            }
            sums.approx_kl = kl_sum / kl_n as f64;
            sums.epochs = epoch + 1;
            if let Some(target) = cfg.target_kl
                && sums.approx_kl > target
            {
                break;
            }
        }
        sums.finish(batches, &ret, &old_v);
        self.state.updates += 1;
        tracing::debug!(
            update = self.state.updates,
            policy_loss = sums.policy_loss,
            value_loss = sums.value_loss,
            entropy = sums.entropy,
            approx_kl = sums.approx_kl,
            clip_fraction = sums.clip_fraction,
            explained_variance = sums.explained_variance,
            grad_norm = sums.grad_norm,
            "ppo update"
        );
        Ok(sums)
    }
}

impl UpdateStats {
    /// Add one minibatch's loss parts and gradient norm (the KL is averaged by the caller).
    pub(crate) fn add_minibatch(&mut self, out: &loss::MinibatchLoss, grad_norm: f64) {
        self.policy_loss += out.policy_loss;
        self.value_loss += out.value_loss;
        self.entropy += out.entropy;
        self.clip_fraction += out.clip_fraction;
        self.grad_norm += grad_norm;
    }

    /// Turn the sums of `batches` minibatches into means, and add the explained variance of the
    /// rollout's values `old_v` for its returns `ret`.
    pub(crate) fn finish(&mut self, batches: usize, ret: &[f32], old_v: &[f32]) {
        let nb = batches as f64;
        self.policy_loss /= nb;
        self.value_loss /= nb;
        self.entropy /= nb;
        self.clip_fraction /= nb;
        self.grad_norm /= nb;
        let vm = variance(ret);
        let resid: Vec<f32> = ret.iter().zip(old_v).map(|(r, v)| r - v).collect();
        self.explained_variance = if vm == 0.0 { f64::NAN } else { 1.0 - variance(&resid) / vm };
    }
}

/// One optimiser step: clip `grad` to the global norm `max_grad_norm`, then Adam at rate `lr`.
/// Returns the norm before clipping.
pub(crate) fn descend(cfg: &PpoParams, theta: &mut [f32], grad: &mut [f32], slots: AdamSlots<'_>, lr: f64) -> f64 {
    let norm = grad.iter().map(|g| (*g as f64).powi(2)).sum::<f64>().sqrt();
    clip_global_norm(grad, norm, cfg.max_grad_norm);
    Adam { eps: cfg.adam_eps, ..Adam::PYTORCH }.step(theta, grad, slots, lr);
    norm
}

/// The learning rate of update number `updates` (0-based): `learning_rate`, annealed linearly
/// to 0 over `total_updates` when `anneal_lr`.
pub(crate) fn learning_rate(cfg: &PpoParams, updates: u64) -> f64 {
    if cfg.anneal_lr {
        cfg.learning_rate * (1.0 - updates as f64 / cfg.total_updates as f64).max(0.0)
    } else {
        cfg.learning_rate
    }
}

/// Sample `a = μ + σ z` in place on every row of `mean` (`rows × d`, `d = log_std.len()`)
/// from `rng`, or keep `μ` when `deterministic`; returns each row's log-probability of the
/// (unclipped) action, `−½ Σ z² − Σ log σ − ½ d log 2π`.
pub(crate) fn sample_gaussian(mean: &mut [f32], log_std: &[f32], rng: &mut Pcg64, deterministic: bool) -> Vec<f32> {
    let d = log_std.len();
    let log_std_sum: f32 = log_std.iter().sum();
    mean.chunks_exact_mut(d)
        .map(|row| {
            let mut quad = 0.0f32;
            if !deterministic {
                for (a, ls) in row.iter_mut().zip(log_std) {
                    let z: f64 = rng.sample(StandardNormal);
                    let z = z as f32;
                    *a += ls.exp() * z;
                    quad += z * z;
                }
            }
            -0.5 * quad - log_std_sum - 0.5 * d as f32 * LN_2PI
        })
        .collect()
}

fn mean(v: &[f32]) -> f64 {
    v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64
}

fn variance(v: &[f32]) -> f64 {
    let m = mean(v);
    v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / v.len().max(1) as f64
}
