//! Multi-layer perceptrons whose parameters live in one flat host vector.
//!
//! Layer `l` maps `h_l → h_{l+1}`: `y = act(x W_l + b_l)` (no activation after the last
//! layer). Keeping `θ` flat on the host makes the global gradient norm, Adam and checkpoints
//! plain loops over one slice; the forward/backward pass of training runs on burn from `θ` for
//! every minibatch, and rollout inference runs on the host.
//!
//! Training writes the backward pass out ([`Layout::forward_keep`], [`Layout::backward`])
//! with burn's operations on a plain (non-autodiff) device. With `h_0 = x`,
//! `z_l = h_l W_l + b_l`, `h_{l+1} = act(z_l)` and `δ_l = ∂L/∂z_l`:
//!
//! ```text
//! ∂L/∂W_l = h_lᵀ δ_l,    ∂L/∂b_l = Σ_rows δ_l,
//! δ_{l−1} = (δ_l W_lᵀ) ⊙ act′,   act′ = [h_l > 0] (ReLU) or 1 − h_l² (tanh),
//! ```
//!
//! which are the operations burn's autodiff runs for the same graph (matmul with a transposed
//! operand, a sum over the broadcast rows, `relu_backward`, `grad · (−y² + 1)`), in the same
//! order: the gradients are bit-identical to autodiff's (tested), without the graph's
//! bookkeeping (node maps, per-node allocations), which was about half of a training step.

use burn::tensor::{Device, Tensor};
use rand::RngExt;
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use crate::Activation;

/// Shapes and offsets of an MLP's parameters inside a flat vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    sizes: Vec<usize>,
    /// `(offset of W, offset of b)` per layer.
    offsets: Vec<(usize, usize)>,
    start: usize,
    len: usize,
    activation: Activation,
}

impl Layout {
    /// An MLP `sizes[0] → … → sizes[last]` whose parameters start at `start` in `θ`.
    pub fn new(sizes: &[usize], activation: Activation, start: usize) -> Self {
        let mut offsets = vec![];
        let mut at = start;
        for w in sizes.windows(2) {
            offsets.push((at, at + w[0] * w[1]));
            at += w[0] * w[1] + w[1];
        }
        Self { sizes: sizes.to_vec(), offsets, start, len: at - start, activation }
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the network has no parameters (never, for a valid MLP).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// First index after this network's parameters.
    pub fn end(&self) -> usize {
        self.start + self.len
    }

    /// Output dimension.
    pub fn out_dim(&self) -> usize {
        *self.sizes.last().expect("an MLP has layers")
    }

    /// CleanRL initialisation: orthogonal weights with gain √2 on hidden layers and `head_gain`
    /// on the output layer, zero biases.
    pub fn init(&self, theta: &mut [f32], head_gain: f64, rng: &mut Pcg64) {
        let last = self.offsets.len() - 1;
        for (l, w) in self.sizes.windows(2).enumerate() {
            let gain = if l == last { head_gain } else { 2f64.sqrt() };
            let (wo, bo) = self.offsets[l];
            let q = orthogonal(w[0], w[1], rng);
            for (dst, v) in theta[wo..wo + w[0] * w[1]].iter_mut().zip(q) {
                *dst = (gain * v) as f32;
            }
            theta[bo..bo + w[1]].iter_mut().for_each(|b| *b = 0.0);
        }
    }

    /// Host forward pass for a batch (`input` row-major `n × in`); returns `n × out`.
    ///
    /// Each output is `b_j + x_0 w_0j + x_1 w_1j + …`, summed in that order in `f32`
    /// ([`burn_flat::affine_row`], which keeps a block of partial sums in registers: a rollout
    /// acts on one robot at a time, so this is a matrix–vector product per layer, 2·10⁶ of them
    /// per job).
    pub fn forward_host(&self, theta: &[f32], input: &[f32], n: usize, out: &mut Vec<f32>) {
        let mut x = input.to_vec();
        let last = self.offsets.len() - 1;
        for (l, w) in self.sizes.windows(2).enumerate() {
            let (fan_in, fan_out) = (w[0], w[1]);
            let (wo, bo) = self.offsets[l];
            let wm = &theta[wo..wo + fan_in * fan_out];
            let b = &theta[bo..bo + fan_out];
            out.clear();
            out.resize(n * fan_out, 0.0);
            for (xr, yr) in x.chunks_exact(fan_in).zip(out.chunks_exact_mut(fan_out)) {
                burn_flat::affine_row(xr, wm, b, yr);
                if l != last {
                    yr.iter_mut().for_each(|v| *v = self.activation.apply(*v));
                }
            }
            std::mem::swap(&mut x, out);
        }
        std::mem::swap(&mut x, out);
    }

    /// Host forward pass keeping what [`Layout::backward_host`] needs: `[h_0 = x, h_1, …,
    /// output]`, each `n × width` (the same arithmetic as [`Layout::forward_host`], to the bit).
    pub fn forward_host_keep(&self, theta: &[f32], input: &[f32], n: usize) -> Vec<Vec<f32>> {
        let last = self.offsets.len() - 1;
        let mut acts = Vec::with_capacity(self.offsets.len() + 1);
        acts.push(input[..n * self.sizes[0]].to_vec());
        for (l, w) in self.sizes.windows(2).enumerate() {
            let (fan_in, fan_out) = (w[0], w[1]);
            let (wo, bo) = self.offsets[l];
            let mut y = vec![0.0f32; n * fan_out];
            let x = acts.last().expect("the input is kept first");
            for (xr, yr) in x.chunks_exact(fan_in).zip(y.chunks_exact_mut(fan_out)) {
                burn_flat::affine_row(xr, &theta[wo..wo + fan_in * fan_out], &theta[bo..bo + fan_out], yr);
                if l != last {
                    yr.iter_mut().for_each(|v| *v = self.activation.apply(*v));
                }
            }
            acts.push(y);
        }
        acts
    }

    /// Host back-propagation of `d_out = ∂L/∂output` (`n × out`) through the network whose
    /// forward pass kept `acts` ([`Layout::forward_host_keep`]): *adds* `∂L/∂θ` of this network
    /// into `grad` and returns `∂L/∂x` (`n × in`), what a torso below the network needs. The
    /// equations are the module docs'.
    ///
    /// ```
    /// use microbot_rl::{Activation, mlp::Layout};
    /// use rand::SeedableRng;
    /// let net = Layout::new(&[2, 3, 1], Activation::Tanh, 0);
    /// let mut theta = vec![0.0f32; net.len()];
    /// net.init(&mut theta, 1.0, &mut rand_pcg::Pcg64::seed_from_u64(0));
    /// let acts = net.forward_host_keep(&theta, &[0.5, -1.0], 1);
    /// let mut grad = vec![0.0f32; net.len()];
    /// let d_x = net.backward_host(&theta, &acts, &[1.0], 1, &mut grad);
    /// assert_eq!((d_x.len(), grad[net.len() - 1]), (2, 1.0), "L = output: ∂L/∂b of the last layer is 1");
    /// ```
    pub fn backward_host(
        &self,
        theta: &[f32],
        acts: &[Vec<f32>],
        d_out: &[f32],
        n: usize,
        grad: &mut [f32],
    ) -> Vec<f32> {
        let mut delta = d_out.to_vec();
        for (l, (w, &(wo, bo))) in self.sizes.windows(2).zip(&self.offsets).enumerate().rev() {
            let (fan_in, fan_out) = (w[0], w[1]);
            let h = &acts[l];
            crate::host::gemm_tn(h, &delta, &mut grad[wo..wo + fan_in * fan_out], n, fan_in, fan_out);
            crate::host::add_row_sums(&delta, &mut grad[bo..bo + fan_out], n, fan_out);
            let mut back = vec![0.0f32; n * fan_in];
            crate::host::gemm_nt(&delta, &theta[wo..wo + fan_in * fan_out], &mut back, n, fan_in, fan_out);
            if l > 0 {
                for (b, y) in back.iter_mut().zip(h) {
                    *b *= self.activation.derivative_at_output(*y);
                }
            }
            delta = back;
        }
        delta
    }

    /// The parameters as burn tensors requiring gradients: `[(W, b)]` per layer, each bias as a
    /// `1 × out` row (broadcast over the batch without a reshape in the graph).
    pub fn upload(&self, theta: &[f32], device: &Device) -> Vec<(Tensor<2>, Tensor<2>)> {
        self.tensors(theta, device, burn_flat::upload)
    }

    /// The parameters as constant burn tensors (no gradient recorded), for
    /// [`Layout::forward_keep`] and [`Layout::backward`] on a plain device.
    pub fn upload_plain(&self, theta: &[f32], device: &Device) -> Vec<(Tensor<2>, Tensor<2>)> {
        self.tensors(theta, device, burn_flat::constant)
    }

    /// `[(W, b)]` per layer made by `make` (`burn_flat::upload` or `burn_flat::constant`).
    fn tensors(
        &self,
        theta: &[f32],
        device: &Device,
        make: fn(&[f32], [usize; 2], &Device) -> Tensor<2>,
    ) -> Vec<(Tensor<2>, Tensor<2>)> {
        self.sizes
            .windows(2)
            .zip(&self.offsets)
            .map(|(w, &(wo, bo))| {
                (
                    make(&theta[wo..wo + w[0] * w[1]], [w[0], w[1]], device),
                    make(&theta[bo..bo + w[1]], [1, w[1]], device),
                )
            })
            .collect()
    }

    /// Forward pass keeping what the backward pass needs: `[h_0 = x, h_1, …, h_{L−1}, output]`
    /// (the input of every layer, then the network's output).
    pub fn forward_keep(&self, params: &[(Tensor<2>, Tensor<2>)], x: Tensor<2>) -> Vec<Tensor<2>> {
        let last = params.len() - 1;
        let mut acts = Vec::with_capacity(params.len() + 1);
        let mut h = x;
        for (l, (w, b)) in params.iter().enumerate() {
            let z = h.clone().matmul(w.clone()) + b.clone();
            acts.push(h);
            h = if l == last {
                z
            } else {
                match self.activation {
                    Activation::Tanh => z.tanh(),
                    Activation::Relu => burn::tensor::activation::relu(z),
                }
            };
        }
        acts.push(h);
        acts
    }

    /// Back-propagate `d_out = ∂L/∂output` through the network whose forward pass kept `acts`
    /// ([`Layout::forward_keep`]); writes `∂L/∂θ` of this network into `grad` (laid out as `θ`).
    /// The equations are in the module docs.
    ///
    /// ```
    /// use microbot_rl::{Activation, mlp::Layout};
    /// use rand::SeedableRng;
    /// let net = Layout::new(&[2, 3, 1], Activation::Relu, 0);
    /// let mut theta = vec![0.0f32; net.len()];
    /// net.init(&mut theta, 1.0, &mut rand_pcg::Pcg64::seed_from_u64(0));
    /// let dev = burn_flat::plain_device(burn_flat::Backend::Ndarray).unwrap();
    /// let params = net.upload_plain(&theta, &dev);
    /// let x = burn_flat::constant::<2>(&[0.5, -1.0], [1, 2], &dev);
    /// let acts = net.forward_keep(&params, x);
    /// // L = output: ∂L/∂b of the last layer is 1.
    /// let mut grad = vec![0.0f32; net.len()];
    /// net.backward(&params, acts, burn_flat::constant::<2>(&[1.0], [1, 1], &dev), &mut grad);
    /// assert_eq!(grad[net.len() - 1], 1.0);
    /// ```
    pub fn backward(
        &self,
        params: &[(Tensor<2>, Tensor<2>)],
        mut acts: Vec<Tensor<2>>,
        d_out: Tensor<2>,
        grad: &mut [f32],
    ) {
        let mut delta = d_out;
        acts.pop(); // the output itself is not needed
        for (l, ((w, _), &(wo, bo))) in params.iter().zip(&self.offsets).enumerate().rev() {
            let h = acts.pop().expect("forward_keep kept one input per layer");
            burn_flat::write_into(h.clone().transpose().matmul(delta.clone()), &mut grad[wo..]);
            burn_flat::write_into(delta.clone().sum_dim(0), &mut grad[bo..]);
            if l > 0 {
                let back = delta.matmul(w.clone().transpose());
                delta = match self.activation {
                    // burn's relu_backward: zero where the unit was off.
                    Activation::Relu => crate::ops::relu_backward(h, back),
                    // burn's tanh backward: grad · (−y² + 1).
                    Activation::Tanh => back * h.powi_scalar(2).neg().add_scalar(1.0),
                };
            }
        }
    }

    /// burn forward pass with uploaded parameters.
    pub fn forward(&self, params: &[(Tensor<2>, Tensor<2>)], x: Tensor<2>) -> Tensor<2> {
        let last = params.len() - 1;
        let mut h = x;
        for (l, (w, b)) in params.iter().enumerate() {
            h = h.matmul(w.clone()) + b.clone();
            if l != last {
                h = match self.activation {
                    Activation::Tanh => crate::ops::tanh(h),
                    Activation::Relu => burn::tensor::activation::relu(h),
                };
            }
        }
        h
    }

    /// Move the gradients of uploaded parameters out of `grads` into `grad` (same layout as `θ`).
    ///
    /// Taking each gradient out of the map (rather than reading a shared copy) lets the backend
    /// hand over its buffer without an element-by-element copy.
    pub fn download_grads(
        &self,
        params: &[(Tensor<2>, Tensor<2>)],
        grads: &mut burn::tensor::Gradients,
        grad: &mut [f32],
    ) {
        for ((w, b), &(wo, bo)) in params.iter().zip(&self.offsets) {
            burn_flat::download(w, grads, &mut grad[wo..]);
            burn_flat::download(b, grads, &mut grad[bo..]);
        }
    }
}

/// A `rows × cols` matrix with orthonormal rows or columns (Gram–Schmidt on a Gaussian matrix),
/// row-major.
fn orthogonal(rows: usize, cols: usize, rng: &mut Pcg64) -> Vec<f64> {
    let (n, m) = if rows >= cols { (rows, cols) } else { (cols, rows) }; // n ≥ m: m orthonormal n-vectors
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(m);
    while q.len() < m {
        let mut v: Vec<f64> = (0..n).map(|_| rng.sample(StandardNormal)).collect();
        for u in &q {
            let d: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(u).for_each(|(a, b)| *a -= d * b);
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-8 {
            v.iter_mut().for_each(|a| *a /= norm);
            q.push(v);
        }
    }
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            out[r * cols + c] = if rows >= cols { q[c][r] } else { q[r][c] };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::TensorData;
    use rand::SeedableRng;

    /// Orthogonal initialisation: WᵀW = I (tall) or WWᵀ = I (wide).
    #[test]
    fn orthogonal_matrices_are_orthonormal() {
        let mut rng = Pcg64::seed_from_u64(1);
        for (r, c) in [(5, 3), (3, 5), (4, 4)] {
            let q = orthogonal(r, c, &mut rng);
            let k = r.min(c);
            for i in 0..k {
                for j in 0..k {
                    let d: f64 = if r >= c {
                        (0..r).map(|t| q[t * c + i] * q[t * c + j]).sum()
                    } else {
                        (0..c).map(|t| q[i * c + t] * q[j * c + t]).sum()
                    };
                    approx::assert_abs_diff_eq!(d, if i == j { 1.0 } else { 0.0 }, epsilon = 1e-12);
                }
            }
        }
    }

    /// The blocked host forward pass sums every output in the textbook order
    /// `((b_j + x_0 w_0j) + x_1 w_1j) + …`: bit for bit the plain triple loop, for layer widths
    /// that use every block size (37 = 16 + 16 + 4 + 1, 23 = 16 + 4 + 2 + 1) and both activations.
    #[test]
    fn blocked_host_forward_is_the_plain_loop_to_the_bit() {
        let mut rng = Pcg64::seed_from_u64(5);
        for activation in [Activation::Relu, Activation::Tanh] {
            let sizes = [3, 37, 23, 2];
            let layout = Layout::new(&sizes, activation, 0);
            let mut theta = vec![0.0f32; layout.len()];
            layout.init(&mut theta, 0.5, &mut rng);
            theta.iter_mut().enumerate().for_each(|(i, t)| *t += 0.01 * (i as f32 * 0.3).sin());
            let n = 4;
            let input: Vec<f32> = (0..n * 3).map(|i| (i as f32 * 0.7).cos()).collect();
            let mut got = vec![];
            layout.forward_host(&theta, &input, n, &mut got);
            let mut x = input.clone();
            for (l, w) in sizes.windows(2).enumerate() {
                let (wo, bo) = layout.offsets[l];
                let mut y = vec![0.0f32; n * w[1]];
                for r in 0..n {
                    for j in 0..w[1] {
                        let mut s = theta[bo + j];
                        for k in 0..w[0] {
                            s += x[r * w[0] + k] * theta[wo + k * w[1] + j];
                        }
                        y[r * w[1] + j] = match (l + 1 < sizes.len() - 1, activation) {
                            (false, _) => s,
                            (true, Activation::Relu) => s.max(0.0),
                            (true, Activation::Tanh) => s.tanh(),
                        };
                    }
                }
                x = y;
            }
            let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            assert_eq!(got.len(), n * 2);
            assert_eq!(bits(&got), bits(&x), "{activation:?}");
        }
    }

    /// The host backward pass is burn's written-out backward pass to float rounding (the sums
    /// run in another order), for both activations; its `∂L/∂x` is what a finite difference of
    /// the input gives (checked for tanh, which has no kink for the difference to straddle).
    #[test]
    fn host_backward_is_the_burn_backward() {
        let mut rng = Pcg64::seed_from_u64(4);
        for activation in [Activation::Relu, Activation::Tanh] {
            let layout = Layout::new(&[3, 9, 7, 2], activation, 0);
            let mut theta = vec![0.0; layout.len()];
            layout.init(&mut theta, 1.0, &mut rng);
            let n = 5;
            let x: Vec<f32> = (0..n * 3).map(|i| (i as f32 * 0.9).sin()).collect();
            let d_out: Vec<f32> = (0..n * 2).map(|i| (i as f32 * 1.3).cos()).collect();
            let acts = layout.forward_host_keep(&theta, &x, n);
            let mut host = vec![0.0f32; layout.len()];
            let d_x = layout.backward_host(&theta, &acts, &d_out, n, &mut host);
            let dev = burn_flat::plain_device(burn_flat::Backend::Ndarray).unwrap();
            let params = layout.upload_plain(&theta, &dev);
            let kept = layout.forward_keep(&params, burn_flat::constant(&x, [n, 3], &dev));
            let mut reference = vec![0.0f32; layout.len()];
            layout.backward(&params, kept, burn_flat::constant(&d_out, [n, 2], &dev), &mut reference);
            for (a, b) in host.iter().zip(&reference) {
                approx::assert_abs_diff_eq!(a, b, epsilon = 1e-5 + 1e-5 * b.abs());
            }
            let objective = |x: &[f32]| -> f64 {
                let mut y = vec![];
                layout.forward_host(&theta, x, n, &mut y);
                y.iter().zip(&d_out).map(|(a, b)| *a as f64 * *b as f64).sum()
            };
            for i in (0..n * 3).filter(|_| activation == Activation::Tanh) {
                let (mut up, mut down) = (x.clone(), x.clone());
                up[i] += 1e-2;
                down[i] -= 1e-2;
                let fd = (objective(&up) - objective(&down)) / 2e-2;
                approx::assert_abs_diff_eq!(d_x[i] as f64, fd, epsilon = 2e-3);
            }
        }
    }

    /// The host forward pass and the burn forward pass compute the same function.
    #[test]
    fn host_and_burn_forward_agree() {
        let mut rng = Pcg64::seed_from_u64(2);
        let layout = Layout::new(&[3, 8, 8, 2], Activation::Tanh, 0);
        let mut theta = vec![0.0; layout.len()];
        layout.init(&mut theta, 1.0, &mut rng);
        theta.iter_mut().enumerate().for_each(|(i, t)| *t += 0.01 * (i as f32).sin());
        let x = vec![0.1f32, -0.4, 0.7, 1.0, 0.0, -1.0];
        let mut host = vec![];
        layout.forward_host(&theta, &x, 2, &mut host);
        #[allow(deprecated)]
        let dev = Device::ndarray().autodiff();
        let params = layout.upload(&theta, &dev);
        let out = layout.forward(&params, Tensor::<2>::from_data(TensorData::new(x, [2, 3]), &dev));
        let burn_out = out.into_data().try_to_vec::<f32>().unwrap();
        for (a, b) in host.iter().zip(&burn_out) {
            approx::assert_abs_diff_eq!(a, b, epsilon = 1e-6);
        }
    }
}
