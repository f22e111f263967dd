//! The members' networks: `E` MLPs of one shape whose parameters live in one flat host vector,
//! laid out layer by layer so that each layer of all members is one `[E, in, out]` block.
//!
//! Member `m` maps a standardised input `x̃` to `(μ̃_m, s_m) ∈ ℝᵈ × ℝᵈ` through ReLU hidden layers
//! and a linear output layer; the log-variance is `s_m` softly bounded as in PETS (Chua et al.
//! 2018):
//!
//! ```text
//!     log σ̃²_m = lo + softplus(hi − softplus(hi − s_m) − lo),
//! ```
//!
//! with `hi`, `lo` (one per output dimension, shared by the members) learned with the rest.
//! Training evaluates all members at once on burn (batched matmuls `[E, B, in] × [E, in, out]`);
//! prediction runs on the host, one member at a time, with stack-allocated activations.

use burn::tensor::{Device, Gradients, Tensor, TensorData};
use rand::RngExt;
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use crate::params::MAX_WIDTH;

/// Shapes and offsets of the ensemble's parameters inside a flat vector.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    members: usize,
    sizes: Vec<usize>,
    /// `(offset of W, offset of b)` per layer.
    offsets: Vec<(usize, usize)>,
    /// Offsets of the log-variance bounds `hi` and `lo`.
    hi: usize,
    lo: usize,
    len: usize,
}

/// `ln(1 + e^z)`, stable, as burn computes it (identity above 20).
fn softplus(z: f32) -> f32 {
    if z > 20.0 { z } else { z.exp().ln_1p() }
}

impl Layout {
    /// `members` networks `input → hidden… → 2·output`.
    pub(crate) fn new(members: usize, input: usize, hidden: &[usize], output: usize) -> Self {
        let mut sizes = vec![input];
        sizes.extend_from_slice(hidden);
        sizes.push(2 * output);
        let mut offsets = vec![];
        let mut at = 0;
        for w in sizes.windows(2) {
            offsets.push((at, at + members * w[0] * w[1]));
            at += members * (w[0] * w[1] + w[1]);
        }
        Self { members, sizes, offsets, hi: at, lo: at + output, len: at + 2 * output }
    }

    pub(crate) fn len(&self) -> usize {
        self.len
    }

    fn output(&self) -> usize {
        self.sizes[self.sizes.len() - 1] / 2
    }

    /// Indices of the weight matrices (decayed), per layer: `(range, layer)`.
    pub(crate) fn weight_ranges(&self) -> impl Iterator<Item = (std::ops::Range<usize>, usize)> + '_ {
        self.offsets.iter().enumerate().map(|(l, &(wo, bo))| (wo..bo, l))
    }

    /// He-normal weights (`N(0, 2 / fan_in)`, the ReLU variance-preserving scale), zero biases,
    /// and the PETS bounds.
    pub(crate) fn init(&self, theta: &mut [f32], hi: f64, lo: f64, rng: &mut Pcg64) {
        for (w, &(wo, bo)) in self.sizes.windows(2).zip(&self.offsets) {
            let scale = (2.0 / w[0] as f64).sqrt();
            for v in &mut theta[wo..bo] {
                let z: f64 = rng.sample(StandardNormal);
                *v = (scale * z) as f32;
            }
            theta[bo..bo + self.members * w[1]].iter_mut().for_each(|b| *b = 0.0);
        }
        let d = self.output();
        theta[self.hi..self.hi + d].iter_mut().for_each(|v| *v = hi as f32);
        theta[self.lo..self.lo + d].iter_mut().for_each(|v| *v = lo as f32);
    }

    /// Copy member `m`'s parameters from `src` into `dst` (same layout).
    pub(crate) fn copy_member(&self, m: usize, src: &[f32], dst: &mut [f32]) {
        for (w, &(wo, bo)) in self.sizes.windows(2).zip(&self.offsets) {
            let (nw, nb) = (w[0] * w[1], w[1]);
            dst[wo + m * nw..wo + (m + 1) * nw].copy_from_slice(&src[wo + m * nw..wo + (m + 1) * nw]);
            dst[bo + m * nb..bo + (m + 1) * nb].copy_from_slice(&src[bo + m * nb..bo + (m + 1) * nb]);
        }
    }

    /// Member `m` at one standardised input: writes `μ̃` and, if given, `log σ̃²` (length `d`
    /// each), using `scratch` (at least `2 ·` [`MAX_WIDTH`] values) for the activations. Allocation-free.
    pub(crate) fn forward_member(
        &self,
        theta: &[f32],
        m: usize,
        x: &[f32],
        scratch: &mut [f32],
        mean: &mut [f32],
        logvar: Option<&mut [f32]>,
    ) {
        let (mut a, mut b) = scratch.split_at_mut(MAX_WIDTH);
        a[..x.len()].copy_from_slice(x);
        let last = self.offsets.len() - 1;
        for (l, (w, &(wo, bo))) in self.sizes.windows(2).zip(&self.offsets).enumerate() {
            let (fi, fo) = (w[0], w[1]);
            let wm = &theta[wo + m * fi * fo..wo + (m + 1) * fi * fo];
            let y = &mut b[..fo];
            burn_flat::affine_row(&a[..fi], wm, &theta[bo + m * fo..bo + (m + 1) * fo], y);
            if l != last {
                y.iter_mut().for_each(|v| *v = v.max(0.0));
            }
            std::mem::swap(&mut a, &mut b);
        }
        let d = self.output();
        mean[..d].copy_from_slice(&a[..d]);
        // The bounded log-variance (two softplus, `exp` and `ln_1p`, per output) only when asked
        // for: the holdout's early stopping looks at the mean alone.
        if let Some(logvar) = logvar {
            for j in 0..d {
                let (hi, lo) = (theta[self.hi + j], theta[self.lo + j]);
                let s = hi - softplus(hi - a[d + j]);
                logvar[j] = lo + softplus(s - lo);
            }
        }
    }

    /// One training step of all members on burn: `x` is `[E, B, in]`, `y` `[E, B, d]`
    /// (standardised, row-major). Writes `∂loss/∂θ` into `grad` and returns the loss
    ///
    /// ```text
    ///     Σ_m mean_{b,j} [ (μ̃_m − ỹ)² e^{−log σ̃²_m} + log σ̃²_m ]  +  0.01 Σ_j (hi_j − lo_j)
    /// ```
    ///
    /// (the Gaussian negative log-likelihood up to constants, and the PETS penalty that keeps the
    /// bounds tight). Weight decay is added on the host.
    pub(crate) fn train_step(
        &self,
        theta: &[f32],
        x: Vec<f32>,
        y: Vec<f32>,
        batch: usize,
        device: &Device,
        grad: &mut [f32],
    ) -> f64 {
        let e = self.members;
        let d = self.output();
        let input = self.sizes[0];
        let params: Vec<(Tensor<3>, Tensor<3>)> = self
            .sizes
            .windows(2)
            .zip(&self.offsets)
            .map(|(w, &(wo, bo))| {
                let wt = burn_flat::upload(&theta[wo..wo + e * w[0] * w[1]], [e, w[0], w[1]], device);
                let bt = burn_flat::upload(&theta[bo..bo + e * w[1]], [e, 1, w[1]], device);
                (wt, bt)
            })
            .collect();
        let bound = |at: usize| burn_flat::upload(&theta[at..at + d], [1, 1, d], device);
        let (hi, lo) = (bound(self.hi), bound(self.lo));
        let mut h = Tensor::<3>::from_data(TensorData::new(x, [e, batch, input]), device);
        let last = params.len() - 1;
        for (l, (w, b)) in params.iter().enumerate() {
            h = h.matmul(w.clone()) + b.clone();
            if l != last {
                h = burn::tensor::activation::relu(h);
            }
        }
        let target = Tensor::<3>::from_data(TensorData::new(y, [e, batch, d]), device);
        let mean = h.clone().narrow(2, 0, d);
        let raw = h.narrow(2, d, d);
        let sp = |t: Tensor<3>| burn::tensor::activation::softplus(t, 1.0);
        let s = hi.clone() - sp(hi.clone() - raw);
        let logvar = lo.clone() + sp(s - lo.clone());
        let nll = ((mean - target).square() * logvar.clone().neg().exp() + logvar).mean_dim(2).mean_dim(1).sum();
        let loss = nll + (hi.clone().sum() - lo.clone().sum()).mul_scalar(0.01);
        let mut grads = loss.clone().backward();
        self.download(&params, &hi, &lo, &mut grads, grad);
        loss.into_scalar::<f32>() as f64
    }

    fn download(
        &self,
        params: &[(Tensor<3>, Tensor<3>)],
        hi: &Tensor<3>,
        lo: &Tensor<3>,
        grads: &mut Gradients,
        grad: &mut [f32],
    ) {
        for ((w, b), &(wo, bo)) in params.iter().zip(&self.offsets) {
            burn_flat::download(w, grads, &mut grad[wo..]);
            burn_flat::download(b, grads, &mut grad[bo..]);
        }
        burn_flat::download(hi, grads, &mut grad[self.hi..]);
        burn_flat::download(lo, grads, &mut grad[self.lo..]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The host forward pass of each member is the function burn trains: the loss computed from
    /// host predictions equals burn's loss.
    #[test]
    fn host_forward_matches_the_burn_loss() {
        let layout = Layout::new(3, 2, &[8, 8], 1);
        let mut theta = vec![0.0; layout.len()];
        layout.init(&mut theta, 0.5, -10.0, &mut Pcg64::seed_from_u64(3));
        let b = 4;
        let x: Vec<f32> = (0..3 * b * 2).map(|i| ((i * 7) % 11) as f32 / 5.0 - 1.0).collect();
        let y: Vec<f32> = (0..3 * b).map(|i| ((i * 5) % 7) as f32 / 3.0 - 1.0).collect();
        let mut host = 0.0f64;
        for m in 0..3 {
            let mut acc = 0.0f64;
            for r in 0..b {
                let (mut mu, mut lv) = ([0.0f32], [0.0f32]);
                let i = m * b + r;
                let mut scratch = [0.0f32; 2 * MAX_WIDTH];
                layout.forward_member(&theta, m, &x[2 * i..2 * i + 2], &mut scratch, &mut mu, Some(&mut lv));
                acc += ((mu[0] - y[i]).powi(2) * (-lv[0]).exp() + lv[0]) as f64;
            }
            host += acc / b as f64;
        }
        host += 0.01 * (0.5 + 10.0);
        #[allow(deprecated)]
        let dev = Device::ndarray().autodiff();
        let mut grad = vec![0.0; layout.len()];
        let loss = layout.train_step(&theta, x, y, b, &dev, &mut grad);
        approx::assert_relative_eq!(loss, host, max_relative = 1e-5);
        assert!(grad.iter().any(|g| *g != 0.0));
    }
}
