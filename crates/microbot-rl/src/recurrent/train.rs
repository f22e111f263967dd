//! The update: minibatches of chunks, replayed through the GRU and the heads, back-propagated
//! through time (the module docs of [`super`] describe it; [`super::gru`] states the equations).

use rand::RngExt;

use super::rollout::Chunk;
use super::{GruTrace, RecurrentPpo, RecurrentRollout, Sequences};
use crate::ppo::loss::{Minibatch, MinibatchLoss, head};
use crate::ppo::{UpdateStats, descend, learning_rate};
use burn_flat::AdamSlots;

use crate::RlError;

/// How [`RecurrentPpo::gradient`] differentiates the networks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backprop {
    /// The backward pass written out, on the host (what training uses).
    Host,
    /// burn's autodiff of the same forward pass (the reference; slower, `benches/recurrent.rs`).
    Autodiff,
}

/// A rollout made ready for minibatches: advantages, returns and the flat transitions.
pub(super) struct Prepared {
    pub adv: Vec<f32>,
    pub ret: Vec<f32>,
    pub obs: Vec<f32>,
    pub act: Vec<f32>,
    pub logp: Vec<f32>,
    pub old_v: Vec<f32>,
    pub chunks: Vec<Chunk>,
}

/// One minibatch of chunks laid out time-major for the networks: step `t` of chunk `b` is row
/// `t · B + b`; rows past a chunk's end are padding (zero input, no loss).
pub(super) struct Batch {
    pub steps: usize,
    pub rows: usize,
    pub x: Vec<f32>,
    pub starts: Vec<bool>,
    /// The actor's starting states `B × H`, then the critic's (empty when shared).
    pub h0_actor: Vec<f32>,
    pub h0_critic: Vec<f32>,
    /// Rows that hold a step, in time-major order, and the transitions they are.
    pub valid: Vec<usize>,
    /// The samples of the valid rows, in the same order (advantages normalised).
    pub mb: Minibatch,
}

impl Batch {
    pub(super) fn sequences(&self) -> Sequences<'_> {
        Sequences { x: &self.x, starts: &self.starts, steps: self.steps, rows: self.rows }
    }
}

impl RecurrentPpo {
    pub(super) fn prepare(&self, rollout: &RecurrentRollout) -> Result<Prepared, RlError> {
        if rollout.bptt_len() != self.cfg.bptt_len || rollout.width() != self.memory_width() {
            return Err(RlError::Buffer("the rollout was not collected by this learner's configuration".into()));
        }
        let p = &self.cfg.ppo;
        let (adv, ret) = rollout.transitions().advantages(p.gamma, p.gae_lambda)?;
        if adv.is_empty() {
            return Err(RlError::Buffer("no transitions to learn from".into()));
        }
        let (obs, act, logp, old_v) = rollout.transitions().flat();
        Ok(Prepared { adv, ret, obs, act, logp, old_v, chunks: rollout.chunk_list() })
    }

    /// Lay out the chunks `which` of `data` as one minibatch.
    pub(super) fn batch(&self, rollout: &RecurrentRollout, data: &Prepared, which: &[usize]) -> Batch {
        let (od, ad, h) = (self.obs_dim, self.act_dim, self.cfg.gru_hidden);
        let rows = which.len();
        let steps = which.iter().map(|&c| data.chunks[c].len).max().unwrap_or(0);
        let mut x = vec![0.0f32; steps * rows * od];
        let mut starts = vec![false; steps * rows];
        let (mut h0_actor, mut h0_critic) = (Vec::with_capacity(rows * h), vec![]);
        let mut valid = vec![];
        let mut flat_of = vec![];
        for (b, &c) in which.iter().enumerate() {
            let chunk = &data.chunks[c];
            let m = rollout.start_memory(chunk);
            h0_actor.extend_from_slice(&m[..h]);
            h0_critic.extend_from_slice(&m[h..]);
            for t in 0..chunk.len {
                let (row, i) = (t * rows + b, chunk.flat + t);
                x[row * od..(row + 1) * od].copy_from_slice(&data.obs[i * od..(i + 1) * od]);
                starts[row] = rollout.is_start(chunk.stream, chunk.begin + t);
            }
        }
        for t in 0..steps {
            for (b, &c) in which.iter().enumerate() {
                if t < data.chunks[c].len {
                    valid.push(t * rows + b);
                    flat_of.push(data.chunks[c].flat + t);
                }
            }
        }
        let gather = |src: &[f32], w: usize| -> Vec<f32> {
            flat_of.iter().flat_map(|&i| src[i * w..(i + 1) * w].iter().copied()).collect()
        };
        let mut adv = gather(&data.adv, 1);
        if self.cfg.ppo.norm_adv && adv.len() > 1 {
            let k = adv.len() as f64;
            let m = adv.iter().map(|&a| a as f64).sum::<f64>() / k;
            let s = (adv.iter().map(|&a| (a as f64 - m).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
            adv.iter_mut().for_each(|a| *a = ((*a as f64 - m) / (s + 1e-8)) as f32);
        }
        let mb = Minibatch {
            obs: vec![],
            act: gather(&data.act, ad),
            old_logp: gather(&data.logp, 1),
            adv,
            ret: gather(&data.ret, 1),
            old_v: gather(&data.old_v, 1),
        };
        Batch { steps, rows, x, starts, h0_actor, h0_critic, valid, mb }
    }

    /// Forward and backward of one minibatch on the host; writes `∂L/∂θ` into `grad`.
    pub(super) fn minibatch_host(&self, batch: &Batch, grad: &mut [f32]) -> MinibatchLoss {
        let theta = &self.state.theta;
        let (h, nv) = (self.cfg.gru_hidden, batch.valid.len());
        grad.fill(0.0);
        let run = |gru: &super::Gru, h0: &[f32]| {
            let mut trace = GruTrace::default();
            gru.forward_seq(theta, batch.sequences(), h0, &mut trace);
            let feats: Vec<f32> =
                batch.valid.iter().flat_map(|&r| trace.out[r * h..(r + 1) * h].iter().copied()).collect();
            (trace, feats)
        };
        let (actor_trace, actor_feats) = run(&self.actor_gru, &batch.h0_actor);
        let critic_run = self.critic_gru.as_ref().map(|g| run(g, &batch.h0_critic));
        let critic_feats = critic_run.as_ref().map_or(&actor_feats, |(_, f)| f);
        let actor_acts = self.actor.forward_host_keep(theta, &actor_feats, nv);
        let critic_acts = self.critic.forward_host_keep(theta, critic_feats, nv);
        let out = |acts: &[Vec<f32>]| acts.last().expect("a network has an output").clone();
        let hd = head(&self.cfg.ppo, &batch.mb, &out(&actor_acts), &out(&critic_acts), &theta[self.log_std_at..]);
        let d_actor = self.actor.backward_host(theta, &actor_acts, &hd.d_mean, nv, grad);
        let d_critic = self.critic.backward_host(theta, &critic_acts, &hd.d_value, nv, grad);
        let scatter = |d: &[f32], into: &mut Vec<f32>| {
            into.resize(batch.steps * batch.rows * h, 0.0);
            for (k, &r) in batch.valid.iter().enumerate() {
                for j in 0..h {
                    into[r * h + j] += d[k * h + j];
                }
            }
        };
        let mut d_out = vec![];
        scatter(&d_actor, &mut d_out);
        match (&self.critic_gru, &critic_run) {
            (Some(g), Some((trace, _))) => {
                let mut d_critic_out = vec![];
                scatter(&d_critic, &mut d_critic_out);
                g.backward_seq(theta, batch.sequences(), trace, &d_critic_out, grad);
            }
            _ => scatter(&d_critic, &mut d_out),
        }
        self.actor_gru.backward_seq(theta, batch.sequences(), &actor_trace, &d_out, grad);
        grad[self.log_std_at..].copy_from_slice(&hd.d_log_std);
        hd.loss
    }

    /// The gradient of the PPO objective (and its parts) on the minibatch made of the rollout's
    /// chunks `chunks` (stream by stream, `bptt_len` steps each), differentiated by `how`:
    /// what one step of [`RecurrentPpo::update`] computes, exposed for checks and benches.
    ///
    /// ```
    /// use microbot_rl::recurrent::{Backprop, RecurrentParams, RecurrentPpo, RecurrentRollout};
    /// use microbot_rl::{StepBatch, VecEnv};
    /// struct Still;
    /// impl VecEnv for Still {
    ///     fn num_envs(&self) -> usize { 1 }
    ///     fn obs_dim(&self) -> usize { 1 }
    ///     fn act_dim(&self) -> usize { 1 }
    ///     fn reset(&mut self, obs: &mut [f32]) { obs.fill(0.5) }
    ///     fn step(&mut self, a: &[f32], out: &mut StepBatch) { out.rewards[0] = -a[0] * a[0]; out.obs[0] = a[0].tanh() }
    /// }
    /// let cfg = RecurrentParams { gru_hidden: 4, bptt_len: 3, ..RecurrentParams::default() };
    /// let mut ppo = RecurrentPpo::new(cfg.check().unwrap(), 1, 1).unwrap();
    /// let mut rollout = RecurrentRollout::new(1, 1, 1);
    /// ppo.collect(&mut Still, 7, &mut rollout).unwrap();
    /// let n = ppo.parameters().len();
    /// let (mut host, mut reference) = (vec![0.0; n], vec![0.0; n]);
    /// ppo.gradient(&rollout, 0..3, Backprop::Host, &mut host).unwrap();
    /// ppo.gradient(&rollout, 0..3, Backprop::Autodiff, &mut reference).unwrap();
    /// for (a, b) in host.iter().zip(&reference) {
    ///     assert!((a - b).abs() <= 1e-5 + 1e-3 * b.abs());
    /// }
    /// ```
    pub fn gradient(
        &self,
        rollout: &RecurrentRollout,
        chunks: std::ops::Range<usize>,
        how: Backprop,
        grad: &mut [f32],
    ) -> Result<f64, RlError> {
        let data = self.prepare(rollout)?;
        if chunks.is_empty() || chunks.end > data.chunks.len() || grad.len() != self.state.theta.len() {
            return Err(RlError::Dimension(format!(
                "chunks {chunks:?} of {} and a gradient of {} values for {} parameters",
                data.chunks.len(),
                grad.len(),
                self.state.theta.len()
            )));
        }
        let which: Vec<usize> = chunks.collect();
        let batch = self.batch(rollout, &data, &which);
        let loss = match how {
            Backprop::Host => self.minibatch_host(&batch, grad),
            Backprop::Autodiff => self.minibatch_autodiff(&batch, grad),
        };
        Ok(loss.policy_loss)
    }

    /// One PPO update on `rollout` (collected by this learner): `epochs` passes over its chunks
    /// in shuffled minibatches of `max(1, minibatch_size / bptt_len)` chunks.
    pub fn update(&mut self, rollout: &RecurrentRollout) -> Result<UpdateStats, RlError> {
        let data = self.prepare(rollout)?;
        let cfg = self.cfg.ppo.clone();
        let lr = learning_rate(&cfg, self.state.updates);
        let per_batch = (cfg.minibatch_size / self.cfg.bptt_len).max(1);
        let mut idx: Vec<usize> = (0..data.chunks.len()).collect();
        let mut sums = UpdateStats { learning_rate: lr, ..UpdateStats::default() };
        let mut batches = 0usize;
        let mut grad = vec![0.0f32; self.state.theta.len()];
        for epoch in 0..cfg.epochs {
            for i in (1..idx.len()).rev() {
                let j = self.state.rng.random_range(0..=i);
                idx.swap(i, j);
            }
            let (mut kl_sum, mut kl_n) = (0.0, 0usize);
            for which in idx.chunks(per_batch) {
                let batch = self.batch(rollout, &data, which);
                let out = self.minibatch_host(&batch, &mut grad);
                let st = &mut self.state;
                let slots = AdamSlots { m: &mut st.adam_m, v: &mut st.adam_v, t: &mut st.adam_t };
                let norm = descend(&cfg, &mut st.theta, &mut grad, slots, lr);
                sums.add_minibatch(&out, norm);
                kl_sum += out.approx_kl * batch.valid.len() as f64;
                kl_n += batch.valid.len();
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
        sums.finish(batches, &data.ret, &data.old_v);
        self.state.updates += 1;
        tracing::debug!(
            update = self.state.updates,
            policy_loss = sums.policy_loss,
            value_loss = sums.value_loss,
            entropy = sums.entropy,
            approx_kl = sums.approx_kl,
            explained_variance = sums.explained_variance,
            grad_norm = sums.grad_norm,
            "recurrent ppo update"
        );
        Ok(sums)
    }
}
