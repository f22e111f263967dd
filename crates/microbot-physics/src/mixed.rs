//! Mixed medium: spheres in the fluid, on the substrate, or both.
//!
//! The quasi-static motion minimises the dissipation potential over the free velocity `v`
//! (`ẋ = v 1 + b`):
//!
//! ```text
//!     Ψ(v) = ½ ẋ_fᵀ K_ff ẋ_f + Σ_{i ∈ sub} Fc_i |ẋ_i|
//!          = ½ A v² + B v + Σ_{i ∈ sub} Fc_i |v − c_i| + const,
//!     A = 1ᵀ K_ff 1,   B = 1ᵀ K_ff b_f,   c_i = −b_i,
//! ```
//!
//! with `K_ff` the inverse of the Oseen block of the fluid spheres only. The ½ is essential:
//! `Ψ` is a dissipation *potential* (its derivative is the force balance), not the dissipation
//! rate. `Ψ` is convex and piecewise quadratic in the scalar `v`; its derivative
//! `g(v) = A v + B + Σ Fc_i sign(v − c_i)` is non-decreasing, so the exact minimiser is found by
//! walking the sorted breakpoints `c_(1) ≤ … ≤ c_(m)`: either `g` vanishes inside an open piece
//! (`v = −(B + S_j) / A`, a sliding regime) or its jump at a breakpoint straddles zero
//! (`v = c_(j)`, that sphere sticks). With no fluid sphere `A = 0` and this reduces to the
//! weighted median of [`crate::friction`]; with no substrate sphere, to [`crate::oseen`].
//!
//! Within one step `b` is fixed, so the breakpoints are fixed while `A(t)`, `B(t)` vary with the
//! arm lengths: the regime can change inside a step. [`crate::Simulator`] bisects the step at
//! regime changes and integrates each smooth piece by Gauss–Legendre quadrature.

/// Exact minimiser of `½ A v² + B v + Σ_k w_k |v − c_k|` and its regime.
///
/// `c` and `w` are the breakpoints and weights; `order` is scratch of the same length.
/// Regime `2j` means "inside the open piece below the `j`-th smallest breakpoint" (sliding),
/// `2j + 1` "at the `j`-th smallest breakpoint" (that sphere sticks). `A ≥ 0`; with `A = 0` and no
/// breakpoint the problem is unbounded and `v = 0` is returned.
///
/// ```
/// use microbot_physics::mixed::minimise;
/// let mut order = [0usize; 1];
/// // ½ v² + 0.5 |v − 2|: the viscous part pulls v to 0, the friction part to 2;
/// // the derivative v − 0.5 (for v < 2) vanishes at v = 0.5, a sliding regime.
/// let (v, regime) = minimise(1.0, 0.0, &[2.0], &[0.5], &mut order);
/// assert_eq!((v, regime), (0.5, 0));
/// // Strong friction: the sphere sticks at its breakpoint.
/// let (v, regime) = minimise(1.0, 0.0, &[2.0], &[5.0], &mut order);
/// assert_eq!((v, regime), (2.0, 1));
/// ```
pub fn minimise(a: f64, b: f64, c: &[f64], w: &[f64], order: &mut [usize]) -> (f64, usize) {
    let m = c.len();
    if m == 0 {
        return (if a > 0.0 { -b / a } else { 0.0 }, 0);
    }
    for (i, o) in order.iter_mut().enumerate().take(m) {
        *o = i;
    }
    for i in 1..m {
        let mut j = i;
        while j > 0 && c[order[j - 1]] > c[order[j]] {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
    let total: f64 = w.iter().sum();
    // Round-off guard: a solution within a few ulps of a breakpoint is taken as sticking there,
    // so that a degenerate chain (a sphere exactly at the edge of its friction cone, e.g. by
    // symmetry) is classified the same way at every instant instead of chattering.
    let cmax = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let tol = 1e-12 * (a * (1.0 + cmax) + b.abs() + total);
    // s = Σ w sign(v − c) on the open piece below breakpoint j: all breakpoints above → −total.
    let mut s = -total;
    for j in 0..=m {
        let lo = if j == 0 { f64::NEG_INFINITY } else { c[order[j - 1]] };
        let hi = if j == m { f64::INFINITY } else { c[order[j]] };
        if a > 0.0 {
            let v = -(b + s) / a;
            // Strictly inside the piece, by more than the round-off guard on g.
            if a * (v - lo) > tol && a * (hi - v) > tol {
                return (v, 2 * j);
            }
        }
        if j == m {
            break;
        }
        // At breakpoint j the subgradient spans [g(hi−), g(hi+)].
        let wj = w[order[j]];
        let left = a * hi + b + s;
        let right = left + 2.0 * wj;
        if left <= tol && right >= -tol {
            if a == 0.0 && right.abs() <= tol.max(1e-12 * total) && j + 1 < m {
                // Pure friction with balanced weights: the minimiser is an interval; midpoint.
                return (0.5 * (hi + c[order[j + 1]]), 2 * (j + 1));
            }
            return (hi, 2 * j + 1);
        }
        s += 2.0 * wj;
    }
    // Unreachable for a convex problem with total weight > 0 (g → ±∞ or jumps through 0);
    // a degenerate A = 0 with all weights zero lands here.
    (0.0, 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn psi(a: f64, b: f64, c: &[f64], w: &[f64], v: f64) -> f64 {
        0.5 * a * v * v + b * v + c.iter().zip(w).map(|(c, w)| w * (v - c).abs()).sum::<f64>()
    }

    /// The returned point is the global minimiser: no point of a fine grid does better.
    #[test]
    fn minimiser_beats_a_fine_grid() {
        let cases: [(f64, f64, &[f64], &[f64]); 5] = [
            (1.0, 0.3, &[0.0, -0.5, 0.8], &[0.2, 0.3, 0.1]),
            (2.5, -1.0, &[0.1, 0.1], &[0.4, 0.4]),
            (0.0, 0.0, &[0.0, 1.0, -1.0], &[1.0, 1.0, 1.0]),
            (0.7, 5.0, &[0.0, 0.2], &[10.0, 0.1]),
            (3.0, 0.0, &[], &[]),
        ];
        for (a, b, c, w) in cases {
            let mut order = vec![0; c.len()];
            let (v, _) = minimise(a, b, c, w, &mut order);
            let best = psi(a, b, c, w, v);
            for k in -4000..=4000 {
                let u = k as f64 * 1e-3;
                assert!(best <= psi(a, b, c, w, u) + 1e-12, "v = {v} worse than {u}");
            }
        }
    }

    /// With no fluid sphere the minimiser is the weighted median (friction module).
    #[test]
    fn reduces_to_weighted_median() {
        let b = [0.0, 0.4, -0.9];
        let c: Vec<f64> = b.iter().map(|x| -x).collect();
        let w = [1.0, 2.0, 1.5];
        let (mut f, mut o) = ([0.0; 3], [0; 3]);
        let v_med = crate::friction::solve(&b, &w, &mut f, &mut o);
        let (v, _) = minimise(0.0, 0.0, &c, &w, &mut o);
        assert_abs_diff_eq!(v, v_med, epsilon = 0.0);
    }
}
