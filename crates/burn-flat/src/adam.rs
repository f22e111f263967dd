//! Adam (Kingma & Ba 2015, bias-corrected as PyTorch's `torch.optim.Adam`) on a flat parameter
//! vector, and global-norm gradient clipping (PyTorch's `clip_grad_norm_`):
//!
//! ```text
//! m ← β₁ m + (1 − β₁) g,   v ← β₂ v + (1 − β₂) g²,
//! θ ← θ − (η / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)
//! ```
//!
//! The constants `1 − β₁`, `1 − β₂` and the bias corrections are computed in `f64` and rounded
//! once to `f32`; the per-element arithmetic is `f32`.
//!
//! A moment that underflows to a subnormal number is set to zero. Under a gradient that stays
//! zero (a dead ReLU unit, an unused input) `m` decays by 0.9 and `v` by 0.999 per step and
//! pass through the subnormal range for hundreds (`m`) to thousands (`v`) of steps, and x86
//! processors compute on subnormals in microcode: an Adam step over 8,900 parameters whose
//! moments are subnormal took 467 µs instead of 6 µs (measured on the PPO learner). A subnormal
//! moment moves no parameter: its step, at most `η · 1.2·10⁻³⁸ / ε`, is below half an ulp of any
//! parameter larger than about 10⁻³⁰ in magnitude.

/// Adam's constants.
///
/// ```
/// use burn_flat::{Adam, AdamSlots};
/// let (mut theta, grad) = (vec![1.0f32, -1.0], vec![0.5f32, -0.5]);
/// let (mut m, mut v, mut t) = (vec![0.0f32; 2], vec![0.0f32; 2], 0u64);
/// Adam::PYTORCH.step(&mut theta, &grad, AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 0.1);
/// // Adam's first step moves every parameter by about the learning rate, against its gradient.
/// assert!((theta[0] - 0.9).abs() < 1e-4 && (theta[1] + 0.9).abs() < 1e-4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adam {
    /// Decay of the first moment `β₁`.
    pub beta1: f64,
    /// Decay of the second moment `β₂`.
    pub beta2: f64,
    /// Added to the denominator, `ε`.
    pub eps: f64,
}

/// The optimiser's state, borrowed from the learner that stores it (its checkpoint keeps the
/// three fields): the moments and the step count.
///
/// ```
/// use burn_flat::{Adam, AdamSlots};
/// let (mut theta, grad) = (vec![1.0f32, -1.0], vec![0.5f32, -0.5]);
/// let (mut m, mut v, mut t) = (vec![0.0f32; 2], vec![0.0f32; 2], 0u64);
/// Adam::PYTORCH.step(&mut theta, &grad, AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 0.1);
/// assert_eq!(t, 1);
/// assert!((m[0] - 0.05).abs() < 1e-7, "m = (1 − β₁) g");
/// ```
#[derive(Debug)]
pub struct AdamSlots<'a> {
    /// First moments, one per parameter.
    pub m: &'a mut [f32],
    /// Second moments, one per parameter.
    pub v: &'a mut [f32],
    /// Steps taken.
    pub t: &'a mut u64,
}

impl Adam {
    /// PyTorch's defaults: `β = (0.9, 0.999)`, `ε = 10⁻⁸` (PPO sets `ε = 10⁻⁵`).
    pub const PYTORCH: Adam = Adam { beta1: 0.9, beta2: 0.999, eps: 1e-8 };

    /// One Adam step of `theta` along `grad` with learning rate `lr` (the module documentation
    /// gives the update).
    ///
    /// ```
    /// use burn_flat::{Adam, AdamSlots};
    /// let (mut theta, mut m, mut v, mut t) = ([1.0f32], [0.0f32], [0.0f32], 0u64);
    /// Adam::PYTORCH.step(&mut theta, &[4.0], AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 0.01);
    /// // The first bias-corrected step has length lr whatever the gradient's scale.
    /// approx::assert_relative_eq!(theta[0], 0.99, max_relative = 1e-6);
    /// assert_eq!(t, 1);
    /// ```
    ///
    /// # Panics
    /// If `grad` or a moment is shorter than `theta`.
    pub fn step(&self, theta: &mut [f32], grad: &[f32], s: AdamSlots<'_>, lr: f64) {
        *s.t += 1;
        let t = *s.t as i32;
        let (c1, c2) = (1.0 - self.beta1.powi(t), 1.0 - self.beta2.powi(t));
        let step = (lr / c1) as f32;
        let c2s = c2.sqrt() as f32;
        let eps = self.eps as f32;
        let (b1, b2) = (self.beta1 as f32, self.beta2 as f32);
        let (a1, a2) = ((1.0 - self.beta1) as f32, (1.0 - self.beta2) as f32);
        let n = theta.len();
        let (m, v, grad) = (&mut s.m[..n], &mut s.v[..n], &grad[..n]);
        // One pass, element by element (the same arithmetic per element as the formula above;
        // equal lengths let the compiler vectorise the loop).
        let normal_or_zero = |x: f32| if x.abs() < f32::MIN_POSITIVE { 0.0 } else { x };
        for (((t, m), v), &g) in theta.iter_mut().zip(m.iter_mut()).zip(v.iter_mut()).zip(grad) {
            *m = normal_or_zero(b1 * *m + a1 * g);
            *v = normal_or_zero(b2 * *v + a2 * g * g);
            *t -= step * *m / (v.sqrt() / c2s + eps);
        }
    }
}

/// Scale `grad` so that its global L2 norm (`norm`, precomputed) is at most `max_norm`
/// (PyTorch's `clip_grad_norm_`: factor `max_norm / (norm + 10⁻⁶)` when it is below 1).
///
/// ```
/// let mut g = [3.0f32, 4.0];
/// burn_flat::clip_global_norm(&mut g, 5.0, 1.0);
/// assert!((g[0] - 0.6).abs() < 1e-6 && (g[1] - 0.8).abs() < 1e-6);
/// ```
pub fn clip_global_norm(grad: &mut [f32], norm: f64, max_norm: f64) {
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        grad.iter_mut().for_each(|g| *g = (*g as f64 * coef) as f32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Under a zero gradient the moments decay to exactly zero without ever holding a
    /// subnormal number, and the parameters stop where the unflushed update would leave them
    /// (a subnormal moment's step is below half an ulp of the parameter).
    #[test]
    fn moments_never_hold_subnormals_and_flushing_moves_no_parameter() {
        let adam = Adam { eps: 1e-5, ..Adam::PYTORCH };
        let mut theta = vec![0.37f32, -1.5e-3, 2.0];
        let (mut m, mut v, mut t) = (vec![0.0f32; 3], vec![0.0f32; 3], 0u64);
        adam.step(&mut theta, &[1e-3, -2e-4, 5e-2], AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 3e-4);
        let mut reference = theta.clone(); // the same steps without flushing, in f64 moments
        let (mut rm, mut rv): (Vec<f64>, Vec<f64>) =
            (m.iter().map(|&x| x as f64).collect(), v.iter().map(|&x| x as f64).collect());
        for k in 2..=100_000u64 {
            adam.step(&mut theta, &[0.0; 3], AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 3e-4);
            let c1 = 1.0 - 0.9f64.powi(k as i32);
            let c2 = (1.0 - 0.999f64.powi(k as i32)).sqrt();
            for i in 0..3 {
                rm[i] *= 0.9;
                rv[i] *= 0.999;
                reference[i] -= (3e-4 / c1 * rm[i] / (rv[i].sqrt() / c2 + 1e-5)) as f32;
            }
            assert!(m.iter().chain(v.iter()).all(|x| !x.is_subnormal()), "step {k}");
        }
        assert!(m.iter().chain(v.iter()).all(|&x| x == 0.0));
        for (a, b) in theta.iter().zip(&reference) {
            approx::assert_relative_eq!(a, b, max_relative = 1e-5);
        }
    }

    /// Adam minimises a convex quadratic: from θ = (3, −2) on f = ½|θ|², 2000 steps of lr 0.05
    /// end within 0.05 of the minimum at 0.
    #[test]
    fn adam_minimises_a_quadratic() {
        let mut theta = vec![3.0f32, -2.0];
        let (mut m, mut v, mut t) = (vec![0.0f32; 2], vec![0.0f32; 2], 0u64);
        for _ in 0..2000 {
            let g = theta.clone();
            Adam::PYTORCH.step(&mut theta, &g, AdamSlots { m: &mut m, v: &mut v, t: &mut t }, 0.05);
        }
        assert!(theta.iter().all(|x| x.abs() < 0.05), "{theta:?}");
    }
}
