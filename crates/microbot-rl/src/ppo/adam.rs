//! Adam (Kingma & Ba 2015, bias-corrected as PyTorch's `torch.optim.Adam`) on the flat
//! parameter vector, and global-norm gradient clipping (PyTorch's `clip_grad_norm_`):
//!
//! ```text
//! m ← β₁ m + (1 − β₁) g,   v ← β₂ v + (1 − β₂) g²,
//! θ ← θ − (η / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)
//! ```
//!
//! A moment that underflows to a subnormal number is set to zero. Under a gradient that stays
//! zero (a dead ReLU unit, an unused input) `m` decays by 0.9 and `v` by 0.999 per step and
//! pass through the subnormal range for hundreds (`m`) to thousands (`v`) of steps, and x86
//! processors compute on subnormals in microcode: an Adam step over 8,900 parameters whose
//! moments are subnormal took 467 µs instead of 6 µs here. A subnormal moment moves no
//! parameter: its step, at most `η · 1.2·10⁻³⁸ / ε`, is below half an ulp of any parameter
//! larger than about 10⁻³⁰ in magnitude.

/// Adam's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamParams {
    /// Decay of the first moment.
    pub beta1: f64,
    /// Decay of the second moment.
    pub beta2: f64,
    /// Added to the denominator.
    pub eps: f64,
}

impl AdamParams {
    /// PyTorch's defaults (`β = (0.9, 0.999)`, `ε = 1e-8`; PPO sets `ε = 1e-5`).
    pub const PYTORCH: AdamParams = AdamParams { beta1: 0.9, beta2: 0.999, eps: 1e-8 };
}

/// The optimiser's state: the moments and the step count.
pub(super) struct AdamSlots<'a> {
    /// First moments.
    pub m: &'a mut [f32],
    /// Second moments.
    pub v: &'a mut [f32],
    /// Steps taken.
    pub t: &'a mut u64,
}

impl AdamParams {
    /// One Adam step of `theta` along `grad` with learning rate `lr`.
    pub(super) fn step(&self, theta: &mut [f32], grad: &[f32], s: &mut AdamSlots<'_>, lr: f64) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Under a zero gradient the moments decay to exactly zero without ever holding a
    /// subnormal number, and the parameters stop where the unflushed update would leave them
    /// (a subnormal moment's step is below half an ulp of the parameter).
    #[test]
    fn moments_never_hold_subnormals_and_flushing_moves_no_parameter() {
        let adam = AdamParams { eps: 1e-5, ..AdamParams::PYTORCH };
        let mut theta = vec![0.37f32, -1.5e-3, 2.0];
        let (mut m, mut v, mut t) = (vec![0.0f32; 3], vec![0.0f32; 3], 0u64);
        let mut slots = AdamSlots { m: &mut m, v: &mut v, t: &mut t };
        adam.step(&mut theta, &[1e-3, -2e-4, 5e-2], &mut slots, 3e-4);
        let mut reference = theta.clone(); // the same steps without flushing, in f64 moments
        let (mut rm, mut rv): (Vec<f64>, Vec<f64>) =
            (slots.m.iter().map(|&x| x as f64).collect(), slots.v.iter().map(|&x| x as f64).collect());
        for k in 2..=100_000u64 {
            adam.step(&mut theta, &[0.0; 3], &mut slots, 3e-4);
            let c1 = 1.0 - 0.9f64.powi(k as i32);
            let c2 = (1.0 - 0.999f64.powi(k as i32)).sqrt();
            for i in 0..3 {
                rm[i] *= 0.9;
                rv[i] *= 0.999;
                reference[i] -= (3e-4 / c1 * rm[i] / (rv[i].sqrt() / c2 + 1e-5)) as f32;
            }
            assert!(slots.m.iter().chain(slots.v.iter()).all(|x| !x.is_subnormal()), "step {k}");
        }
        assert!(slots.m.iter().chain(slots.v.iter()).all(|&x| x == 0.0));
        for (a, b) in theta.iter().zip(&reference) {
            approx::assert_relative_eq!(a, b, max_relative = 1e-5);
        }
    }
}
