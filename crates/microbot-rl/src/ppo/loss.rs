//! One minibatch of the PPO objective (the crate documentation writes it out).
//!
//! The networks run forward and backward on burn; the objective's *head* — everything after
//! the actor's mean `μ` and the critic's value `V` — is computed on the host ([`head`]), in
//! `f64`, together with its gradients `∂L/∂μ`, `∂L/∂V` and `∂L/∂log σ`. With `z = (a − μ)/σ`,
//! `log r = −½ Σ_j z_j² − Σ_j log σ_j − (log π_old + ½ d log 2π)` and `g_i = ∂L/∂log r_i`:
//!
//! ```text
//! g_i        = −Â_i r_i / b  where the unclipped surrogate is the larger term, else 0
//! ∂L/∂μ_ij   = g_i z_ij / σ_j
//! ∂L/∂log σ_j = Σ_i g_i (z_ij² − 1) − c_ent
//! ∂L/∂V_i    = c_vf (V_i − R_i) / b                       (unclipped value loss larger)
//!            = c_vf (V_old,i + clip(V_i − V_old,i, ±ε) − R_i) / b · [|V_i − V_old,i| < ε]
//! ```
//!
//! `∂L/∂μ` and `∂L/∂V` are then back-propagated through the two networks with burn's operations
//! (`mlp::Layout::backward`), which gives exactly `∂L/∂θ` for the network weights — bit for bit
//! what burn's autodiff gives for the surrogate `Σ μ ⊙ ∂L/∂μ + Σ V ⊙ ∂L/∂V` (tested below).
//! The head is about 40 small element-wise operations on `b`-long vectors: as burn operations
//! each costs a graph node and an allocation (they were a third of a training step); on the host
//! they cost about a microsecond. The test below checks the head against the same objective
//! differentiated by burn's autodiff.

use burn::tensor::{Tensor, TensorData};

use super::{LN_2PI, Ppo};
use crate::PpoParams;

/// The samples of one minibatch, gathered from the rollout (advantages already normalised).
pub(crate) struct Minibatch {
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MinibatchLoss {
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

/// The objective's head at `(μ, V, log σ)` and its gradients.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Head {
    /// The loss and its parts.
    pub loss: MinibatchLoss,
    /// `∂L/∂μ`, `b × act_dim`.
    pub d_mean: Vec<f32>,
    /// `∂L/∂V`, `b`.
    pub d_value: Vec<f32>,
    /// `∂L/∂log σ`, `act_dim`.
    pub d_log_std: Vec<f32>,
}

/// The PPO objective after the networks: loss, statistics and gradients (module docs).
pub(crate) fn head(cfg: &PpoParams, mb: &Minibatch, mean: &[f32], value: &[f32], log_std: &[f32]) -> Head {
    let (b, ad) = (mb.adv.len(), log_std.len());
    let (bf, c) = (b as f64, cfg.clip_coef);
    let inv_sigma: Vec<f64> = log_std.iter().map(|&s| (-(s as f64)).exp()).collect();
    let sum_log_std: f64 = log_std.iter().map(|&s| s as f64).sum();
    let half_d_ln2pi = 0.5 * ad as f64 * LN_2PI as f64;
    let mut d_mean = vec![0.0f32; b * ad];
    let mut d_value = vec![0.0f32; b];
    let mut d_log_std = vec![-cfg.ent_coef; ad];
    let (mut pg, mut vl, mut kl, mut clipped) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    let mut z = vec![0.0f64; ad];
    for i in 0..b {
        let mut quad = 0.0;
        for j in 0..ad {
            z[j] = (mb.act[i * ad + j] as f64 - mean[i * ad + j] as f64) * inv_sigma[j];
            quad += z[j] * z[j];
        }
        let log_r = -0.5 * quad - sum_log_std - (mb.old_logp[i] as f64 + half_d_ln2pi);
        let r = log_r.exp();
        let a = mb.adv[i] as f64;
        let (unclipped, clipped_term) = (-a * r, -a * r.clamp(1.0 - c, 1.0 + c));
        pg += unclipped.max(clipped_term);
        // ∂L/∂log r: the clipped term is constant in r where it is the larger one.
        let g = if unclipped >= clipped_term { -a * r / bf } else { 0.0 };
        for j in 0..ad {
            d_mean[i * ad + j] = (g * z[j] * inv_sigma[j]) as f32;
            d_log_std[j] += g * (z[j] * z[j] - 1.0);
        }
        kl += (r - 1.0) - log_r;
        clipped += usize::from((r - 1.0).abs() > c);

        let (v, ret, old_v) = (value[i] as f64, mb.ret[i] as f64, mb.old_v[i] as f64);
        let (loss_i, dv) = {
            let unclipped = (v - ret) * (v - ret);
            if cfg.clip_value_loss {
                let vc = old_v + (v - old_v).clamp(-c, c) - ret;
                if unclipped >= vc * vc {
                    (unclipped, v - ret)
                } else {
                    (vc * vc, if (v - old_v).abs() < c { vc } else { 0.0 })
                }
            } else {
                (unclipped, v - ret)
            }
        };
        vl += 0.5 * loss_i;
        d_value[i] = (cfg.vf_coef * dv / bf) as f32;
    }
    Head {
        loss: MinibatchLoss {
            policy_loss: pg / bf,
            value_loss: vl / bf,
            entropy: sum_log_std + ad as f64 * 0.5 * (1.0 + LN_2PI as f64),
            approx_kl: kl / bf,
            clip_fraction: clipped as f64 / bf,
        },
        d_mean,
        d_value,
        d_log_std: d_log_std.into_iter().map(|g| g as f32).collect(),
    }
}

impl Ppo {
    /// Forward + backward of one minibatch; writes `∂loss/∂θ` into `grad`.
    pub(super) fn minibatch_step(&self, mut mb: Minibatch, grad: &mut [f32]) -> MinibatchLoss {
        let dev = &self.device;
        let (b, od, ad) = (mb.adv.len(), self.obs_dim, self.act_dim);
        let obs = Tensor::<2>::from_data(TensorData::new(std::mem::take(&mut mb.obs), [b, od]), dev);
        let actor = self.actor.upload_plain(&self.state.theta, dev);
        let critic = self.critic.upload_plain(&self.state.theta, dev);
        let actor_acts = self.actor.forward_keep(&actor, obs.clone());
        let critic_acts = self.critic.forward_keep(&critic, obs);
        let host = |t: &Tensor<2>| t.clone().into_data().try_to_vec::<f32>().expect("f32 outputs");
        let (mean, value) = (host(&actor_acts[actor_acts.len() - 1]), host(&critic_acts[critic_acts.len() - 1]));
        let h = head(&self.cfg, &mb, &mean, &value, &self.state.theta[self.log_std_at..]);
        let d_mean = Tensor::<2>::from_data(TensorData::new(h.d_mean, [b, ad]), dev);
        let d_value = Tensor::<2>::from_data(TensorData::new(h.d_value, [b, 1]), dev);
        self.actor.backward(&actor, actor_acts, d_mean, grad);
        self.critic.backward(&critic, critic_acts, d_value, grad);
        grad[self.log_std_at..].copy_from_slice(&h.d_log_std);
        h.loss
    }

    /// The same step with burn's autodiff differentiating the networks (the learner's
    /// implementation before the backward pass was written out): the reference of the tests.
    #[cfg(test)]
    pub(super) fn minibatch_step_autodiff(&self, mut mb: Minibatch, grad: &mut [f32]) -> MinibatchLoss {
        let dev = &self.backend.device();
        let (b, od, ad) = (mb.adv.len(), self.obs_dim, self.act_dim);
        let obs = Tensor::<2>::from_data(TensorData::new(std::mem::take(&mut mb.obs), [b, od]), dev);
        let actor = self.actor.upload(&self.state.theta, dev);
        let critic = self.critic.upload(&self.state.theta, dev);
        let mean = self.actor.forward(&actor, obs.clone());
        let value = self.critic.forward(&critic, obs);
        let host = |t: &Tensor<2>| t.clone().into_data().try_to_vec::<f32>().expect("f32 outputs");
        let h = head(&self.cfg, &mb, &host(&mean), &host(&value), &self.state.theta[self.log_std_at..]);
        let d_mean = Tensor::<2>::from_data(TensorData::new(h.d_mean, [b, ad]), dev);
        let d_value = Tensor::<2>::from_data(TensorData::new(h.d_value, [b, 1]), dev);
        let surrogate = (mean * d_mean).sum() + (value * d_value).sum();
        let mut grads = surrogate.backward();
        self.actor.download_grads(&actor, &mut grads, grad);
        self.critic.download_grads(&critic, &mut grads, grad);
        grad[self.log_std_at..].copy_from_slice(&h.d_log_std);
        h.loss
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Device;

    /// The objective written with burn operations and differentiated by burn's autodiff (the
    /// learner's implementation before the head moved to the host): loss parts and gradients
    /// with respect to `μ`, `V` and `log σ`.
    #[allow(clippy::type_complexity)]
    fn autodiff_reference(
        cfg: &PpoParams,
        mb: &Minibatch,
        mean: &[f32],
        value: &[f32],
        log_std: &[f32],
    ) -> ((f64, f64, f64), Vec<f32>, Vec<f32>, Vec<f32>) {
        #[allow(deprecated)]
        let dev = Device::ndarray().autodiff();
        let (b, ad) = (mb.adv.len(), log_std.len());
        let t2 = |v: &[f32], c: usize| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [b, c]), &dev);
        let t1 = |v: Vec<f32>| Tensor::<1>::from_data(TensorData::new(v, [b]), &dev);
        let c = cfg.clip_coef as f32;
        let half_d_ln2pi = 0.5 * ad as f32 * LN_2PI;
        let old_shift: Vec<f32> = mb.old_logp.iter().map(|l| l + half_d_ln2pi).collect();
        let old_minus_ret: Vec<f32> = mb.old_v.iter().zip(&mb.ret).map(|(v, r)| v - r).collect();
        let mean_t = t2(mean, ad).require_grad();
        let v_t = t1(value.to_vec()).require_grad();
        let ls = Tensor::<1>::from_data(TensorData::new(log_std.to_vec(), [ad]), &dev).require_grad();
        let z = (t2(&mb.act, ad) - mean_t.clone()) * ls.clone().neg().exp().unsqueeze_dim::<2>(0);
        let ls_sum = ls.clone().sum();
        let logratio = z.square().sum_dim(1).reshape([b]).mul_scalar(-0.5) - ls_sum.clone() - t1(old_shift);
        let entropy = ls_sum + ad as f32 * 0.5 * (1.0 + LN_2PI);
        let ratio = logratio.exp();
        let neg_adv = t1(mb.adv.clone()).neg();
        let pg = (neg_adv.clone() * ratio.clone()).max_pair(neg_adv * ratio.clamp(1.0 - c, 1.0 + c)).mean();
        let (ret, old_v) = (t1(mb.ret.clone()), t1(mb.old_v.clone()));
        let unclipped = (v_t.clone() - ret).square();
        let vl = if cfg.clip_value_loss {
            let v_clipped = t1(old_minus_ret) + (v_t.clone() - old_v).clamp(-c, c);
            unclipped.max_pair(v_clipped.square()).mean().mul_scalar(0.5)
        } else {
            unclipped.mean().mul_scalar(0.5)
        };
        let loss =
            pg.clone() - entropy.clone().mul_scalar(cfg.ent_coef as f32) + vl.clone().mul_scalar(cfg.vf_coef as f32);
        let grads = loss.backward();
        let v = |d: TensorData| d.try_to_vec::<f32>().unwrap();
        let s = |t: Tensor<1>| t.into_scalar::<f32>() as f64;
        (
            (s(pg), s(vl), s(entropy)),
            v(mean_t.grad(&grads).unwrap().into_data()),
            v(v_t.grad(&grads).unwrap().into_data()),
            v(ls.grad(&grads).unwrap().into_data()),
        )
    }

    /// The host head is the PPO objective: its loss parts and its gradients agree with burn's
    /// autodiff of the same objective, with and without value clipping and an entropy bonus,
    /// for minibatches where many ratios and values are clipped.
    #[test]
    fn the_host_head_is_the_autodiff_objective() {
        let (b, ad) = (37, 3);
        let wave = |k: usize, s: f32| -> Vec<f32> { (0..k).map(|i| (i as f32 * s).sin() * 1.3).collect() };
        let mean = wave(b * ad, 0.7);
        let act = wave(b * ad, 1.9);
        let log_std = vec![-0.3f32, 0.1, 0.4];
        // Old log-probabilities near the new ones, so that ratios fall on both sides of the clip.
        let old_logp: Vec<f32> = (0..b)
            .map(|i| {
                let q: f32 =
                    (0..ad).map(|j| ((act[i * ad + j] - mean[i * ad + j]) * (-log_std[j]).exp()).powi(2)).sum();
                -0.5 * q - log_std.iter().sum::<f32>() - 0.5 * ad as f32 * LN_2PI + 0.4 * (i as f32 * 2.3).sin()
            })
            .collect();
        let value = wave(b, 0.9);
        let mb = Minibatch {
            obs: vec![],
            act,
            old_logp,
            adv: wave(b, 1.1),
            ret: wave(b, 0.4),
            old_v: value.iter().enumerate().map(|(i, v)| v + 0.3 * (i as f32 * 1.7).cos()).collect(),
        };
        for (clip_value_loss, ent_coef) in [(true, 0.0), (false, 0.01), (true, 0.05)] {
            let cfg = PpoParams { clip_value_loss, ent_coef, ..PpoParams::default() };
            let h = head(&cfg, &mb, &mean, &value, &log_std);
            assert!(h.loss.clip_fraction > 0.1 && h.loss.clip_fraction < 0.9, "{}", h.loss.clip_fraction);
            let ((pg, vl, ent), d_mean, d_value, d_ls) = autodiff_reference(&cfg, &mb, &mean, &value, &log_std);
            approx::assert_relative_eq!(h.loss.policy_loss, pg, max_relative = 1e-5, epsilon = 1e-7);
            approx::assert_relative_eq!(h.loss.value_loss, vl, max_relative = 1e-5, epsilon = 1e-7);
            approx::assert_relative_eq!(h.loss.entropy, ent, max_relative = 1e-6);
            for (got, want) in [(&h.d_mean, &d_mean), (&h.d_value, &d_value), (&h.d_log_std, &d_ls)] {
                assert_eq!(got.len(), want.len());
                for (g, w) in got.iter().zip(want.iter()) {
                    approx::assert_abs_diff_eq!(g, w, epsilon = 2e-6 + 1e-4 * w.abs());
                }
            }
        }
    }

    /// The written-out backward pass is burn's autodiff to the bit: one minibatch step of a
    /// learner with two hidden layers gives identical gradients (every parameter of actor,
    /// critic and log σ) and loss parts, for both activations and every built backend, with
    /// ReLU units that are off for some samples.
    #[test]
    fn the_written_out_backward_is_autodiff_to_the_bit() {
        use crate::{Activation, PpoParams};
        let backends = [burn_flat::Backend::Ndarray, burn_flat::Backend::Flex];
        for backend in backends.into_iter().filter(|b| b.is_available()) {
            for activation in [Activation::Relu, Activation::Tanh] {
                let cfg = PpoParams {
                    actor_hidden: vec![16, 8],
                    critic_hidden: vec![12, 8],
                    activation,
                    backend,
                    seed: 7,
                    ..PpoParams::default()
                };
                let (od, ad, b) = (3, 2, 29);
                let ppo = Ppo::new(cfg.check().unwrap(), od, ad).unwrap();
                let wave = |k: usize, s: f32| -> Vec<f32> { (0..k).map(|i| (i as f32 * s).sin() * 1.7).collect() };
                let mb = || Minibatch {
                    obs: wave(b * od, 0.37),
                    act: wave(b * ad, 1.3),
                    old_logp: wave(b, 0.5).iter().map(|v| v - 2.0).collect(),
                    adv: wave(b, 0.8),
                    ret: wave(b, 0.45),
                    old_v: wave(b, 0.2),
                };
                let n = ppo.state.theta.len();
                let (mut g1, mut g2) = (vec![0.0f32; n], vec![0.0f32; n]);
                let l1 = ppo.minibatch_step(mb(), &mut g1);
                let l2 = ppo.minibatch_step_autodiff(mb(), &mut g2);
                assert_eq!(l1, l2, "{backend:?} {activation:?}");
                assert!(g1.iter().filter(|g| **g != 0.0).count() > n / 2, "most parameters get a gradient");
                let bits = |g: &[f32]| g.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&g1), bits(&g2), "{backend:?} {activation:?}");
            }
        }
    }
}
