//! The `kinematic` feature map: an ablation of the partial models ([`super::models`]) that is
//! handed the physics of both media — it is not learned, and the detector's paper profile does not
//! use it. It follows the structure of the two rewards, for `x = (L_1, L_2, L̇_1, L̇_2)`:
//!
//! * viscous (Stokes): the centroid velocity is linear in the rates with coefficients smooth in
//!   the shape, `ẋ_c = Σ_i c_i(L) L̇_i`, so over a step `r ≈ Σ_i c_i(L) L̇_i Δt + O(L̇² Δt²)`;
//! * dry friction with equal coefficients: the sphere whose velocity is the median does not
//!   slide, so with the sphere velocities relative to sphere 1, `s = (0, L̇_1, L̇_1 + L̇_2)`,
//!   `r = Δt (mean(s) − median(s))`: piecewise linear in the rates, independent of the shape.
//!
//! Features: every monomial `m(L)` of the arm lengths up to `degree`, times each of
//! `1, L̇_1, L̇_2, L̇_1², L̇_1 L̇_2, L̇_2², median(s), max(s)` (`min(s)` is linear in the others).
//! The report measures it beside the learned ensemble and the generic `polynomial` map.

use std::sync::Arc;

use context_detect::Features;

/// Rate features per shape monomial.
const RATE_FEATURES: usize = 8;

/// The monomials of `(L_1, L_2)` of total degree ≤ `degree`, graded order.
fn shape_monomials(l1: f64, l2: f64, degree: usize, out: &mut Vec<f64>) {
    out.clear();
    for total in 0..=degree {
        for i in (0..=total).rev() {
            out.push(l1.powi(i as i32) * l2.powi((total - i) as i32));
        }
    }
}

/// Write the kinematic features of `x = (L_1, L_2, L̇_1, L̇_2)` (see the module documentation).
///
/// ```
/// use experiments::world::features::kinematic_features;
/// let mut phi = vec![0.0; 8];
/// kinematic_features(0, &[0.8, 0.9, 1.0, -1.0], &mut phi);
/// // s = (0, 1, 0): median 0, max 1.
/// assert_eq!(phi, [1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 0.0, 1.0]);
/// ```
pub fn kinematic_features(degree: usize, x: &[f64], out: &mut [f64]) {
    let (r1, r2) = (x[2], x[3]);
    let (a, b, c) = (0.0f64, r1, r1 + r2);
    let max = a.max(b).max(c);
    let min = a.min(b).min(c);
    let median = a + b + c - max - min;
    let g = [1.0, r1, r2, r1 * r1, r1 * r2, r2 * r2, median, max];
    let mut m = Vec::with_capacity(28);
    shape_monomials(x[0], x[1], degree, &mut m);
    for (i, mi) in m.iter().enumerate() {
        for (j, gj) in g.iter().enumerate() {
            out[i * RATE_FEATURES + j] = mi * gj;
        }
    }
}

/// Number of kinematic features for a shape degree.
pub fn kinematic_dim(degree: usize) -> usize {
    (degree + 1) * (degree + 2) / 2 * RATE_FEATURES
}

/// The kinematic feature map of shape degree `degree`, as a `context_detect` feature closure.
pub fn kinematic(degree: usize) -> Features {
    Features::Custom {
        dim: kinematic_dim(degree),
        map: Arc::new(move |x: &[f64], out: &mut [f64]| kinematic_features(degree, x, out)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};

    /// The Coulomb reward with equal coefficients is exactly `Δt (mean(s) − median(s))`, which the
    /// kinematic features represent: a fit on random rates has (numerically) zero residual.
    #[test]
    fn friction_reward_is_in_the_kinematic_span() {
        let p = RobotValidParams::default();
        let mut sim = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
        let mut phi = vec![0.0; kinematic_dim(2)];
        let mut max_err: f64 = 0.0;
        for k in 0..200 {
            let (r1, r2) = (((k * 37) % 21) as f64 / 10.0 - 1.0, ((k * 53) % 17) as f64 / 8.0 - 1.0);
            let mut chain = Chain::from_arms(0.0, &[0.8, 0.8], &p).unwrap();
            let reward = sim.step(&mut chain, &[r1, r2]).unwrap().reward;
            kinematic_features(2, &[0.8, 0.8, r1, r2], &mut phi);
            // mean(s) − median(s) from the features: (2 r1 + r2 + 0)/3 − median.
            let predicted = p.dt() * ((2.0 * r1 + r2) / 3.0 - phi[6]);
            max_err = max_err.max((predicted - reward).abs());
        }
        assert!(max_err < 1e-12, "max error {max_err}");
    }
}
