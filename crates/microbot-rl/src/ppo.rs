//! The PPO learner.

use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::config::Checked;
use crate::mlp::Layout;
use crate::{BackendKind, PpoConfig, RlError, RolloutBuffer, RunningNorm, StepBatch, VecEnv};

const LN_2PI: f32 = 1.837_877_1;

/// Statistics of one update (means over the minibatches of all epochs run).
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
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RolloutStats {
    /// Undiscounted returns of the episodes that ended during the rollout.
    pub episode_returns: Vec<f64>,
    /// Environment steps collected.
    pub steps: usize,
}

/// What the policy did for a batch of observations.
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
/// use microbot_rl::{Ppo, PpoConfig};
/// let cfg = PpoConfig { seed: 1, ..PpoConfig::default() };
/// let mut ppo = Ppo::new(cfg, 2, 1).unwrap();
/// let acted = ppo.act(&[0.5, -0.5, 0.1, 0.2], 2, false);
/// assert_eq!(acted.actions.len(), 2);
/// assert_eq!(ppo.mean_action(&[0.5, -0.5], 1).len(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct Ppo {
    cfg: PpoConfig,
    obs_dim: usize,
    act_dim: usize,
    actor: Layout,
    critic: Layout,
    log_std_at: usize,
    /// Everything that changes while learning (and is checkpointed).
    s: LearnerState,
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

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    config: PpoConfig,
    obs_dim: usize,
    act_dim: usize,
    state: LearnerState,
}

const FORMAT: &str = "microbot-rl ppo checkpoint v1";

// burn 0.22 marks ndarray deprecated in favour of flex; this crate keeps ndarray as the
// default (it is the measured, stable path) and flex one setting away.
#[allow(deprecated)]
fn device_for(kind: BackendKind) -> Device {
    match kind {
        BackendKind::Ndarray => Device::ndarray().autodiff(),
        #[cfg(feature = "flex")]
        BackendKind::Flex => Device::flex().autodiff(),
        #[cfg(not(feature = "flex"))]
        BackendKind::Flex => unreachable!("rejected by PpoConfig::check"),
    }
}

impl Ppo {
    /// A learner for `obs_dim`-dimensional observations and `act_dim`-dimensional actions.
    pub fn new(config: PpoConfig, obs_dim: usize, act_dim: usize) -> Result<Self, RlError> {
        let Checked(cfg) = config.check()?;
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
        let device = device_for(cfg.backend);
        Ok(Self {
            obs_dim,
            act_dim,
            actor,
            critic,
            log_std_at,
            s: LearnerState {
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
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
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

    /// All parameters, flat: actor, critic, log-std.
    pub fn parameters(&self) -> &[f32] {
        &self.s.theta
    }

    /// Updates done so far.
    pub fn updates(&self) -> u64 {
        self.s.updates
    }

    /// Environment steps collected so far by [`Ppo::collect`].
    pub fn env_steps(&self) -> u64 {
        self.s.env_steps
    }

    /// The state-independent log standard deviations of the policy.
    pub fn log_std(&self) -> &[f32] {
        &self.s.theta[self.log_std_at..]
    }

    /// Restart the learner's sampling stream from `seed` (for example after cloning a learner,
    /// so that the copy explores independently of the original).
    pub fn reseed(&mut self, seed: u64) {
        self.s.rng = Pcg64::seed_from_u64(seed);
    }

    fn normalized(&self, obs: &[f32]) -> Vec<f32> {
        let mut x = obs.to_vec();
        if let Some(n) = &self.s.norm {
            n.normalize(&mut x);
        }
        x
    }

    /// Update the observation normaliser with raw observations (`n` rows); a no-op without
    /// normalisation. [`Ppo::collect`] does this itself.
    pub fn observe_raw(&mut self, obs: &[f32], n: usize) {
        if let Some(norm) = &mut self.s.norm {
            norm.update(obs, n);
        }
    }

    /// Mean action of the policy for `n` raw observations (deterministic policy).
    pub fn mean_action(&self, obs: &[f32], n: usize) -> Vec<f32> {
        let x = self.normalized(obs);
        let mut out = vec![];
        self.actor.forward_host(&self.s.theta, &x, n, &mut out);
        out
    }

    /// Value estimates for `n` raw observations.
    pub fn value(&self, obs: &[f32], n: usize) -> Vec<f32> {
        let x = self.normalized(obs);
        let mut out = vec![];
        self.critic.forward_host(&self.s.theta, &x, n, &mut out);
        out
    }

    /// Act on `n` raw observations: sample `a = μ + σ z` from the learner's seeded stream (or take
    /// `μ` when `deterministic`), with log-probabilities of the unclipped sample and values.
    pub fn act(&mut self, obs: &[f32], n: usize, deterministic: bool) -> Acted {
        let x = self.normalized(obs);
        let (mut mean, mut values) = (vec![], vec![]);
        self.actor.forward_host(&self.s.theta, &x, n, &mut mean);
        self.critic.forward_host(&self.s.theta, &x, n, &mut values);
        let d = self.act_dim;
        let log_std: Vec<f32> = self.s.theta[self.log_std_at..].to_vec();
        let log_std_sum: f32 = log_std.iter().sum();
        let mut actions = mean;
        let mut logp = vec![0.0f32; n];
        for r in 0..n {
            let mut quad = 0.0f32;
            if !deterministic {
                for j in 0..d {
                    let z: f64 = self.s.rng.sample(StandardNormal);
                    let z = z as f32;
                    actions[r * d + j] += log_std[j].exp() * z;
                    quad += z * z;
                }
            }
            logp[r] = -0.5 * quad - log_std_sum - 0.5 * d as f32 * LN_2PI;
        }
        Acted { obs: x, actions, logp, values }
    }

    /// Collect `steps` lockstep steps from `env` into `buffer` (cleared first), continuing the
    /// episodes of the previous rollout. Every segment is closed with its bootstrap value.
    pub fn collect<E: VecEnv>(
        &mut self,
        env: &mut E,
        steps: usize,
        buffer: &mut RolloutBuffer,
    ) -> Result<RolloutStats, RlError> {
        let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.act_dim());
        if buffer.streams() != n {
            return Err(RlError::Dimension(format!(
                "the rollout buffer has {} streams but the environment {n} environments",
                buffer.streams()
            )));
        }
        if od != self.obs_dim || ad != self.act_dim || buffer.obs_dim() != od || buffer.act_dim() != ad {
            return Err(RlError::Dimension(format!(
                "environment ({od} obs, {ad} act), buffer ({}, {}) and learner ({}, {}) must agree",
                buffer.obs_dim(),
                buffer.act_dim(),
                self.obs_dim,
                self.act_dim
            )));
        }
        buffer.clear();
        let mut obs = match self.s.pending_obs.take() {
            Some(o) if o.len() == n * od => o,
            _ => {
                let mut o = vec![0.0; n * od];
                env.reset(&mut o);
                self.s.running_returns = vec![0.0; n];
                o
            }
        };
        if self.s.running_returns.len() != n {
            self.s.running_returns = vec![0.0; n];
        }
        let mut out = StepBatch::new(n, od);
        let mut stats = RolloutStats::default();
        for _ in 0..steps {
            self.observe_raw(&obs, n);
            let acted = self.act(&obs, n, false);
            env.step(&acted.actions, &mut out);
            if out.obs.iter().any(|v| !v.is_finite()) {
                return Err(RlError::NonFinite { what: "observation" });
            }
            for e in 0..n {
                let r = out.rewards[e];
                if !r.is_finite() {
                    return Err(RlError::NonFinite { what: "reward" });
                }
                buffer.push(
                    e,
                    &acted.obs[e * od..(e + 1) * od],
                    &acted.actions[e * ad..(e + 1) * ad],
                    acted.logp[e],
                    acted.values[e],
                    r,
                );
                self.s.running_returns[e] += r as f64;
                if out.terminated[e] || out.truncated[e] {
                    let final_obs = &out.final_obs[e * od..(e + 1) * od];
                    if out.truncated[e] && !out.terminated[e] && final_obs.iter().any(|v| !v.is_finite()) {
                        return Err(RlError::NonFinite { what: "final observation" });
                    }
                    let v_end = if out.terminated[e] { 0.0 } else { self.value(final_obs, 1)[0] };
                    buffer.end_segment(e, v_end);
                    stats.episode_returns.push(self.s.running_returns[e]);
                    self.s.running_returns[e] = 0.0;
                }
            }
            obs.copy_from_slice(&out.obs);
        }
        // Close the segments still open with V(s_next); one that ended on the last step keeps
        // its own bootstrap (0 after a termination, V(final_obs) after a truncation).
        let v_next = self.value(&obs, n);
        for (e, v) in v_next.iter().enumerate() {
            if !buffer.is_stream_closed(e) {
                buffer.end_segment(e, *v);
            }
        }
        self.s.pending_obs = Some(obs);
        stats.steps = steps * n;
        self.s.env_steps += (steps * n) as u64;
        Ok(stats)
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
        let lr = if cfg.anneal_lr {
            cfg.learning_rate * (1.0 - self.s.updates as f64 / cfg.total_updates as f64).max(0.0)
        } else {
            cfg.learning_rate
        };
        let (od, ad) = (self.obs_dim, self.act_dim);
        let mut idx: Vec<usize> = (0..total).collect();
        let mut sums = UpdateStats { learning_rate: lr, ..UpdateStats::default() };
        let mut batches = 0usize;
        let mut grad = vec![0.0f32; self.s.theta.len()];
        for epoch in 0..cfg.epochs {
            // Fisher–Yates shuffle from the learner's stream.
            for i in (1..total).rev() {
                let j = self.s.rng.random_range(0..=i);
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
                let out = self.minibatch_step(
                    gather(&obs, od),
                    gather(&act, ad),
                    gather(&old_logp, 1),
                    mb_adv,
                    gather(&ret, 1),
                    gather(&old_v, 1),
                    &mut grad,
                );
                self.adam(&mut grad, lr, &mut sums.grad_norm);
                sums.policy_loss += out.0;
                sums.value_loss += out.1;
                sums.entropy += out.2;
                kl_sum += out.3 * b as f64;
                sums.clip_fraction += out.4;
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
        let nb = batches as f64;
        sums.policy_loss /= nb;
        sums.value_loss /= nb;
        sums.entropy /= nb;
        sums.clip_fraction /= nb;
        sums.grad_norm /= nb;
        let vm = variance(&ret);
        let resid: Vec<f32> = ret.iter().zip(&old_v).map(|(r, v)| r - v).collect();
        sums.explained_variance = if vm == 0.0 { f64::NAN } else { 1.0 - variance(&resid) / vm };
        self.s.updates += 1;
        tracing::debug!(
            update = self.s.updates,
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

    /// Forward + backward of one minibatch on burn; writes `∂loss/∂θ` into `grad` and returns
    /// (policy loss, value loss, entropy, approx KL, clip fraction).
    #[allow(clippy::too_many_arguments)]
    fn minibatch_step(
        &self,
        obs: Vec<f32>,
        act: Vec<f32>,
        old_logp: Vec<f32>,
        adv: Vec<f32>,
        ret: Vec<f32>,
        old_v: Vec<f32>,
        grad: &mut [f32],
    ) -> (f64, f64, f64, f64, f64) {
        let cfg = &self.cfg;
        let dev = &self.device;
        let (b, od, ad) = (adv.len(), self.obs_dim, self.act_dim);

        let t2 = |v: Vec<f32>, c: usize| Tensor::<2>::from_data(TensorData::new(v, [b, c]), dev);
        let t1 = |v: Vec<f32>| Tensor::<1>::from_data(TensorData::new(v, [b]), dev);
        let c = cfg.clip_coef as f32;
        // Host-side constants: log π_old + ½ d log 2π, and V_old − R.
        let half_d_ln2pi = 0.5 * ad as f32 * LN_2PI;
        let old_shift: Vec<f32> = old_logp.iter().map(|l| l + half_d_ln2pi).collect();
        let old_minus_ret: Vec<f32> = old_v.iter().zip(&ret).map(|(v, r)| v - r).collect();
        let (obs_t, act_t) = (t2(obs, od), t2(act, ad));
        let (old_shift, adv, ret, old_v, old_minus_ret) =
            (t1(old_shift), t1(adv), t1(ret), t1(old_v), t1(old_minus_ret));
        let log_std =
            Tensor::<1>::from_data(TensorData::new(self.s.theta[self.log_std_at..].to_vec(), [ad]), dev).require_grad();
        let actor = self.actor.upload(&self.s.theta, dev);
        let critic = self.critic.upload(&self.s.theta, dev);
        let mean = self.actor.forward(&actor, obs_t.clone());
        let v = self.critic.forward(&critic, obs_t).reshape([b]);
        let z = (act_t - mean) * log_std.clone().neg().exp().unsqueeze_dim::<2>(0);
        let log_std_sum = log_std.clone().sum();
        // log r = log π_θ − log π_old = −½ Σ z² − Σ log σ − (log π_old + ½ d log 2π)
        let logratio = z.square().sum_dim(1).reshape([b]).mul_scalar(-0.5) - log_std_sum.clone() - old_shift;
        let entropy = log_std_sum + ad as f32 * 0.5 * (1.0 + LN_2PI);
        let ratio = logratio.clone().exp();
        let neg_adv = adv.neg();
        let pg_loss = (neg_adv.clone() * ratio.clone()).max_pair(neg_adv * ratio.clamp(1.0 - c, 1.0 + c)).mean();

        let v_unclipped = (v.clone() - ret).square();
        let v_loss = if cfg.clip_value_loss {
            // V_clipped − R = (V_old − R) + clip(V − V_old, −ε, ε)
            let v_clipped = old_minus_ret + (v - old_v).clamp(-c, c);
            v_unclipped.max_pair(v_clipped.square()).mean().mul_scalar(0.5)
        } else {
            v_unclipped.mean().mul_scalar(0.5)
        };
        let loss = pg_loss.clone() - entropy.clone().mul_scalar(cfg.ent_coef as f32)
            + v_loss.clone().mul_scalar(cfg.vf_coef as f32);
        let grads = loss.backward();
        self.actor.download_grads(&actor, &grads, grad);
        self.critic.download_grads(&critic, &grads, grad);
        if let Some(g) = log_std.grad(&grads) {
            let g = g.into_data().try_to_vec::<f32>().expect("f32 gradient");
            grad[self.log_std_at..].copy_from_slice(&g);
        }
        let lr_host = logratio.into_data().try_to_vec::<f32>().expect("f32");
        let (mut kl, mut clipped) = (0.0f64, 0usize);
        for &l in &lr_host {
            let r = (l as f64).exp();
            kl += (r - 1.0) - l as f64;
            clipped += usize::from((r - 1.0).abs() > cfg.clip_coef);
        }
        let scalar = |t: Tensor<1>| t.into_scalar::<f32>() as f64;
        (scalar(pg_loss), scalar(v_loss), scalar(entropy), kl / b as f64, clipped as f64 / b as f64)
    }

    /// Global-norm clipping then one Adam step (bias-corrected, as PyTorch).
    fn adam(&mut self, grad: &mut [f32], lr: f64, norm_acc: &mut f64) {
        let norm = grad.iter().map(|g| (*g as f64).powi(2)).sum::<f64>().sqrt();
        *norm_acc += norm;
        clip_global_norm(grad, norm, self.cfg.max_grad_norm);
        self.s.adam_t += 1;
        let (b1, b2) = (0.9f64, 0.999f64);
        let t = self.s.adam_t as i32;
        let (c1, c2) = (1.0 - b1.powi(t), 1.0 - b2.powi(t));
        let step = (lr / c1) as f32;
        let c2s = c2.sqrt() as f32;
        let eps = self.cfg.adam_eps as f32;
        for i in 0..self.s.theta.len() {
            let g = grad[i];
            self.s.adam_m[i] = 0.9 * self.s.adam_m[i] + 0.1 * g;
            self.s.adam_v[i] = 0.999 * self.s.adam_v[i] + 0.001 * g * g;
            self.s.theta[i] -= step * self.s.adam_m[i] / (self.s.adam_v[i].sqrt() / c2s + eps);
        }
    }

    /// Save the whole learner (weights, optimiser, RNG, normaliser, counters, the rollout it will
    /// continue from) to `path`, atomically (a temporary `<path>.tmp<pid>-<n>` unique to this
    /// writer, then a rename).
    pub fn save(&self, path: &Path) -> Result<(), RlError> {
        let ck = Checkpoint {
            format: FORMAT.into(),
            config: self.cfg.clone(),
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            state: self.s.clone(),
        };
        let err = |m: String| RlError::Checkpoint { path: path.display().to_string(), message: m };
        let text = serde_json::to_vec(&ck).map_err(|e| err(e.to_string()))?;
        // A temporary unique to this writer (process and call), in the same folder.
        static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(format!(".tmp{}-{n}", std::process::id()));
        let tmp = std::path::PathBuf::from(tmp);
        std::fs::write(&tmp, text).map_err(|e| err(e.to_string()))?;
        std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
    }

    /// Load a learner saved by [`Ppo::save`]; a corrupt or mismatched file is an error naming
    /// the problem.
    pub fn load(path: &Path) -> Result<Self, RlError> {
        let err = |m: String| RlError::Checkpoint { path: path.display().to_string(), message: m };
        let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
        let ck: Checkpoint = serde_json::from_slice(&bytes).map_err(|e| err(format!("corrupt file: {e}")))?;
        if ck.format != FORMAT {
            return Err(err(format!("unknown format `{}` (expected `{FORMAT}`)", ck.format)));
        }
        let mut ppo = Ppo::new(ck.config, ck.obs_dim, ck.act_dim).map_err(|e| err(e.to_string()))?;
        let n = ppo.s.theta.len();
        let st = &ck.state;
        for (what, len) in [("theta", st.theta.len()), ("adam_m", st.adam_m.len()), ("adam_v", st.adam_v.len())] {
            if len != n {
                return Err(err(format!("`{what}` has {len} values, the configured networks have {n}")));
            }
        }
        if st.norm.is_some() != ppo.s.norm.is_some() {
            return Err(err("observation normaliser does not match the configuration".into()));
        }
        if let Some(norm) = &st.norm
            && norm.dim() != ck.obs_dim
        {
            return Err(err(format!(
                "the observation normaliser has dimension {}, the observations {}",
                norm.dim(),
                ck.obs_dim
            )));
        }
        ppo.s = ck.state;
        Ok(ppo)
    }
}

/// Scale `grad` so that its global L2 norm (`norm`, precomputed) is at most `max_norm`
/// (PyTorch's `clip_grad_norm_`: factor `max_norm / (norm + 1e-6)` when it is below 1).
///
/// ```
/// let mut g = [3.0f32, 4.0];
/// microbot_rl::ppo::clip_global_norm(&mut g, 5.0, 1.0);
/// assert!((g[0] - 0.6).abs() < 1e-6 && (g[1] - 0.8).abs() < 1e-6);
/// ```
pub fn clip_global_norm(grad: &mut [f32], norm: f64, max_norm: f64) {
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        grad.iter_mut().for_each(|g| *g = (*g as f64 * coef) as f32);
    }
}

fn mean(v: &[f32]) -> f64 {
    v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64
}

fn variance(v: &[f32]) -> f64 {
    let m = mean(v);
    v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / v.len().max(1) as f64
}
