//! The same minibatch gradient by burn's autodiff: the GRU unrolled step by step as burn
//! operations, the heads as [`crate::mlp::Layout::forward`], the objective's head on the host
//! (its gradients `∂L/∂μ`, `∂L/∂V` enter as the surrogate `Σ μ ⊙ ∂L/∂μ + Σ V ⊙ ∂L/∂V`, as in
//! the feed-forward learner). The reference of the tests and the rival of the bench.

use burn::tensor::activation::sigmoid;
use burn::tensor::{Device, Int, Tensor, TensorData};

use super::train::Batch;
use super::{Gru, RecurrentPpo};
use crate::ppo::loss::{MinibatchLoss, head};

/// A GRU's parameters as burn tensors requiring gradients: `W_x`, `W_h`, `b_x`, `b_h`.
struct GruParams([Tensor<2>; 4]);

impl GruParams {
    fn upload(gru: &Gru, theta: &[f32], device: &Device) -> Self {
        let (d, h) = (gru.input(), gru.hidden());
        let [wx, wh, bx, bh] = gru.offsets();
        let up = |at: usize, shape: [usize; 2]| burn_flat::upload(&theta[at..at + shape[0] * shape[1]], shape, device);
        GruParams([up(wx, [d, 3 * h]), up(wh, [h, 3 * h]), up(bx, [1, 3 * h]), up(bh, [1, 3 * h])])
    }

    fn download(&self, gru: &Gru, grads: &mut burn::tensor::Gradients, grad: &mut [f32]) {
        for (t, at) in self.0.iter().zip(gru.offsets()) {
            burn_flat::download(t, grads, &mut grad[at..]);
        }
    }

    /// The unrolled forward pass: every step's new state, `T·B × H`, time-major.
    fn forward(&self, gru: &Gru, batch: &Batch, h0: &[f32], device: &Device) -> Tensor<2> {
        let (d, h, rows) = (gru.input(), gru.hidden(), batch.rows);
        let [wx, wh, bx, bh] = &self.0;
        let x = burn_flat::constant(&batch.x, [batch.steps * rows, d], device);
        let a_all = x.matmul(wx.clone()) + bx.clone();
        let mut state = burn_flat::constant(h0, [rows, h], device);
        let mut outs = Vec::with_capacity(batch.steps);
        for t in 0..batch.steps {
            let keep: Vec<f32> =
                batch.starts[t * rows..(t + 1) * rows].iter().map(|&s| f32::from(u8::from(!s))).collect();
            let h_in = state * burn_flat::constant(&keep, [rows, 1], device);
            let a = a_all.clone().narrow(0, t * rows, rows);
            let c = h_in.clone().matmul(wh.clone()) + bh.clone();
            let part = |m: &Tensor<2>, k: usize| m.clone().narrow(1, k * h, h);
            let r = sigmoid(part(&a, 0) + part(&c, 0));
            let z = sigmoid(part(&a, 1) + part(&c, 1));
            let n = (part(&a, 2) + r * part(&c, 2)).tanh();
            state = z.clone().neg().add_scalar(1.0) * n + z * h_in;
            outs.push(state.clone());
        }
        Tensor::cat(outs, 0)
    }
}

impl RecurrentPpo {
    /// [`RecurrentPpo::minibatch_host`]'s gradient, by burn's autodiff.
    pub(super) fn minibatch_autodiff(&self, batch: &Batch, grad: &mut [f32]) -> MinibatchLoss {
        let dev = &self.backend.device();
        let theta = &self.state.theta;
        let nv = batch.valid.len();
        grad.fill(0.0);
        let idx: Vec<i64> = batch.valid.iter().map(|&r| r as i64).collect();
        let valid = Tensor::<1, Int>::from_data(TensorData::new(idx, [nv]), dev);
        let actor_gru = GruParams::upload(&self.actor_gru, theta, dev);
        let actor_feats = actor_gru.forward(&self.actor_gru, batch, &batch.h0_actor, dev).select(0, valid.clone());
        let critic_gru = self.critic_gru.as_ref().map(|g| GruParams::upload(g, theta, dev));
        let critic_feats = match (&self.critic_gru, &critic_gru) {
            (Some(g), Some(p)) => p.forward(g, batch, &batch.h0_critic, dev).select(0, valid),
            _ => actor_feats.clone(),
        };
        let actor = self.actor.upload(theta, dev);
        let critic = self.critic.upload(theta, dev);
        let mean = self.actor.forward(&actor, actor_feats);
        let value = self.critic.forward(&critic, critic_feats);
        let host = |t: &Tensor<2>| t.clone().into_data().try_to_vec::<f32>().expect("f32 outputs");
        let hd = head(&self.cfg.ppo, &batch.mb, &host(&mean), &host(&value), &theta[self.log_std_at..]);
        let d_mean = burn_flat::constant(&hd.d_mean, [nv, self.act_dim], dev);
        let d_value = burn_flat::constant(&hd.d_value, [nv, 1], dev);
        let mut grads = ((mean * d_mean).sum() + (value * d_value).sum()).backward();
        self.actor.download_grads(&actor, &mut grads, grad);
        self.critic.download_grads(&critic, &mut grads, grad);
        actor_gru.download(&self.actor_gru, &mut grads, grad);
        if let (Some(g), Some(p)) = (&self.critic_gru, &critic_gru) {
            p.download(g, &mut grads, grad);
        }
        grad[self.log_std_at..].copy_from_slice(&hd.d_log_std);
        hd.loss
    }
}
