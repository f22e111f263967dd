//! Adam (Kingma & Ba 2015, bias-corrected as PyTorch's `torch.optim.Adam`) on the flat
//! parameter vector, and global-norm gradient clipping (PyTorch's `clip_grad_norm_`):
//!
//! ```text
//! m ← β₁ m + (1 − β₁) g,   v ← β₂ v + (1 − β₂) g²,
//! θ ← θ − (η / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)
//! ```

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
        for (((t, m), v), &g) in theta.iter_mut().zip(m.iter_mut()).zip(v.iter_mut()).zip(grad) {
            *m = b1 * *m + a1 * g;
            *v = b2 * *v + a2 * g * g;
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
