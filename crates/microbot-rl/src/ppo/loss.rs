//! One minibatch of the PPO objective on burn (the crate documentation writes it out): the
//! networks uploaded from `θ`, the clipped surrogate, the (optionally clipped) value loss and the
//! entropy bonus, one backward pass, the gradient downloaded into the flat `∂L/∂θ`.

use burn::tensor::{Tensor, TensorData};

use super::{LN_2PI, Ppo};

/// The samples of one minibatch, gathered from the rollout (advantages already normalised).
pub(super) struct Minibatch {
    /// Observations, `b × obs_dim`.
    pub obs: Vec<f32>,
    /// Actions, `b × act_dim`.
    pub act: Vec<f32>,
    /// Log-probabilities under the rollout's policy.
    pub old_logp: Vec<f32>,
    /// Advantages.
    pub adv: Vec<f32>,
    /// Returns (value targets).
    pub ret: Vec<f32>,
    /// Values under the rollout's critic.
    pub old_v: Vec<f32>,
}

/// What one minibatch step measured.
pub(super) struct MinibatchLoss {
    /// Clipped surrogate loss.
    pub policy_loss: f64,
    /// Value loss.
    pub value_loss: f64,
    /// Policy entropy.
    pub entropy: f64,
    /// `E[(r − 1) − log r]`.
    pub approx_kl: f64,
    /// Fraction of ratios outside `[1 − ε, 1 + ε]`.
    pub clip_fraction: f64,
}

impl Ppo {
    /// Forward + backward of one minibatch on burn; writes `∂loss/∂θ` into `grad`.
    pub(super) fn minibatch_step(&self, mb: Minibatch, grad: &mut [f32]) -> MinibatchLoss {
        let Minibatch { obs, act, old_logp, adv, ret, old_v } = mb;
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
        // log σ as a 1 × d row, broadcast over the batch without a reshape in the graph.
        let log_std = Tensor::<2>::from_data(TensorData::new(self.s.theta[self.log_std_at..].to_vec(), [1, ad]), dev)
            .require_grad();
        let actor = self.actor.upload(&self.s.theta, dev);
        let critic = self.critic.upload(&self.s.theta, dev);
        let mean = self.actor.forward(&actor, obs_t.clone());
        let v = self.critic.forward(&critic, obs_t).reshape([b]);
        let z = (act_t - mean) * log_std.clone().neg().exp();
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
        let mut grads = loss.backward();
        self.actor.download_grads(&actor, &mut grads, grad);
        self.critic.download_grads(&critic, &mut grads, grad);
        if let Some(g) = log_std.grad_remove(&mut grads) {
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
        MinibatchLoss {
            policy_loss: scalar(pg_loss),
            value_loss: scalar(v_loss),
            entropy: scalar(entropy),
            approx_kl: kl / b as f64,
            clip_fraction: clipped as f64 / b as f64,
        }
    }
}
