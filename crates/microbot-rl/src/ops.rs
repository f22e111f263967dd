//! burn operations of this crate: a `tanh` whose backward pass reuses its forward output, and
//! the backend's ReLU backward for the written-out backward pass of `mlp`.
//!
//! burn 0.22's autodiff `tanh` keeps its *input* and, in the backward pass, computes `tanh`
//! again to form `∂tanh(x)/∂x = 1 − tanh²(x)`. On the CPU backends `tanh` is evaluated in
//! `f64` by libm, one element at a time, so for the 64-wide networks of PPO the two evaluations
//! were the largest single cost of a training step (≈ 36 % of it in a `perf` profile of
//! `cargo bench -p microbot-rl`). [`tanh`] is a backend extension (`#[backend_extension]`) with
//! the same forward computation and the same backward formula,
//!
//! ```text
//! y = tanh(x),    ∂L/∂x = ∂L/∂y · (1 − y²),
//! ```
//!
//! but it keeps `y` from the forward pass, so each `tanh` is evaluated once. The gradient is
//! formed with the same backend operations in the same order as burn's own (`y²` as
//! `powi(y, 2)`, negated, plus one, times the incoming gradient), so the results are
//! bit-identical to `Tensor::tanh` (tested below).
//!
//! The operation is registered as compute-bound: under a gradient-checkpointing strategy its
//! output is kept rather than recomputed (this crate uses no checkpointing).

// burn 0.22 marks the ndarray backend deprecated; it stays this crate's default device.
#![allow(deprecated)]

use burn::backend::autodiff::checkpoint::{base::Checkpointer, strategy::CheckpointStrategy};
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind, unary};
use burn::backend::tensor::FloatTensor;
use burn::backend::{Autodiff, Backend, Dispatch, NdArray, backend_extension};
use burn::tensor::Tensor;

/// The backend extension behind [`tanh`]: the plain backends compute `tanh` as usual, the
/// autodiff backend keeps the output for the backward pass.
#[backend_extension(NdArray, Flex: cfg(feature = "flex"), Autodiff)]
pub trait SavedTanhBackend: Backend {
    /// `tanh(x)` element-wise.
    fn saved_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        Self::float_tanh(x)
    }
}

impl SavedTanhBackend for NdArray {}

#[cfg(feature = "flex")]
impl SavedTanhBackend for burn::backend::Flex {}

impl<B: Backend + SavedTanhBackend, C: CheckpointStrategy> SavedTanhBackend for Autodiff<B, C> {
    fn saved_tanh(x: FloatTensor<Self>) -> FloatTensor<Self> {
        #[derive(Debug)]
        struct TanhBackward;

        impl<B: Backend> Backward<B, 1> for TanhBackward {
            /// The forward output `y`.
            type State = FloatTensor<B>;

            fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
                let y = ops.state;
                unary::<B, _>(ops.parents, ops.node, grads, |grad| {
                    // Exactly burn's formula: grad · (−y² + 1).
                    let one_minus_y2 =
                        B::float_add_scalar(B::float_neg(B::float_powi_scalar(y, 2.into())), 1f32.into());
                    B::float_mul(grad, one_minus_y2)
                });
            }
        }

        match TanhBackward.prepare::<C>([x.node()]).compute_bound().stateful() {
            OpsKind::Tracked(prep) => {
                let y = B::float_tanh(x.into_primitive());
                prep.finish(y.clone(), y)
            }
            OpsKind::UnTracked(prep) => prep.finish(B::float_tanh(x.into_primitive())),
        }
    }
}

/// `tanh(x)` element-wise, differentiable, evaluated once per element (see the module docs).
///
/// ```
/// use burn::tensor::{Device, Tensor};
/// # #[allow(deprecated)]
/// let dev = Device::ndarray().autodiff();
/// let x = Tensor::<1>::from_floats([0.0, 1.0], &dev).require_grad();
/// let y = microbot_rl::ops::tanh(x.clone());
/// let grads = y.sum().backward();
/// let g = x.grad(&grads).unwrap().into_data().try_to_vec::<f32>().unwrap();
/// assert!((g[0] - 1.0).abs() < 1e-6 && (g[1] - (1.0 - 1f32.tanh().powi(2))).abs() < 1e-6);
/// ```
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    Tensor::from_dispatch(<Dispatch as SavedTanhBackend>::saved_tanh(x.into_dispatch()))
}

/// burn's ReLU backward, `∂L/∂x = ∂L/∂y · [y > 0]`, for a written-out backward pass: the
/// backend's own `relu_backward`, the one operation its autodiff runs (one pass; a mask and a
/// fill as two tensor operations were 9 % of a paper-scale job on flex). `y` may be the ReLU's
/// input or output: the two are positive at the same elements.
///
/// ```
/// use burn::tensor::{Device, Tensor};
/// # #[allow(deprecated)]
/// let dev = Device::ndarray();
/// let y = Tensor::<1>::from_floats([0.0, 2.0], &dev);
/// let g = microbot_rl::ops::relu_backward(y, Tensor::<1>::from_floats([3.0, 4.0], &dev));
/// assert_eq!(g.into_data().try_to_vec::<f32>().unwrap(), [0.0, 4.0]);
/// ```
pub fn relu_backward<const D: usize>(y: Tensor<D>, grad: Tensor<D>) -> Tensor<D> {
    use burn::backend::ops::ActivationOps;
    Tensor::from_dispatch(<Dispatch as ActivationOps<Dispatch>>::relu_backward(y.into_dispatch(), grad.into_dispatch()))
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor, TensorData};

    #[allow(deprecated)]
    fn devices() -> Vec<Device> {
        vec![
            Device::ndarray().autodiff(),
            #[cfg(feature = "flex")]
            Device::flex().autodiff(),
        ]
    }

    /// The saved-output tanh is burn's tanh to the bit, forward and backward, inside a small
    /// network (a matmul before and after, so the gradient flows through it from both sides).
    #[test]
    fn saved_tanh_is_bit_identical_to_burns_tanh() {
        for dev in devices() {
            let xs: Vec<f32> = (0..24).map(|i| ((i * 37 % 23) as f32 - 11.0) / 4.0).collect();
            let ws: Vec<f32> = (0..12).map(|i| ((i * 5 % 7) as f32 - 3.0) / 3.0).collect();
            let run = |saved: bool| {
                let x = Tensor::<2>::from_data(TensorData::new(xs.clone(), [6, 4]), &dev).require_grad();
                let w = Tensor::<2>::from_data(TensorData::new(ws.clone(), [4, 3]), &dev).require_grad();
                let z = x.clone().matmul(w.clone());
                let h = if saved { super::tanh(z) } else { z.tanh() };
                let loss = h.clone().matmul(h.transpose()).square().sum();
                let grads = loss.clone().backward();
                let v = |t: Tensor<2>| t.into_data().try_to_vec::<f32>().unwrap();
                (v(x.grad(&grads).unwrap()), v(w.grad(&grads).unwrap()), loss.into_scalar::<f32>())
            };
            let (a, b) = (run(true), run(false));
            assert_eq!(
                a.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            assert_eq!(
                a.1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.1.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            assert_eq!(a.2.to_bits(), b.2.to_bits());
        }
    }
}
