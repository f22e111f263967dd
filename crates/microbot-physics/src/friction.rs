//! Dry substrate: quasi-static Coulomb friction (paper, eq. 2).
//!
//! Each sphere either sticks (`ẋ_i = 0`, `|f_i| ≤ Fc_i`) or slides against a force of fixed
//! magnitude, `F_i = −Fc_i sign(ẋ_i)`. Without inertia the forces balance, `Σ F_i = 0`, and the
//! motion minimises the dissipation potential over the one free velocity `v`:
//!
//! ```text
//!     ẋ_i = v + b_i,      v = argmin_v Σ_i Fc_i |v + b_i|,
//! ```
//!
//! whose minimiser is a **weighted median** of the points `c_i = −b_i` with weights `Fc_i`
//! (the subgradient `Σ Fc_i sign(v − c_i)` changes sign there). No iteration and no
//! regularisation: the solution is exact. When the weights on both sides balance exactly the
//! minimiser is an interval (a statically indeterminate chain); we then take its midpoint,
//! which keeps the mirror symmetry of the problem.
//!
//! Consequences (tested): the velocities depend on the rates only through `b`, linearly —
//! the motion is rate-independent and a reciprocal stroke gives no net motion; with shared
//! coefficients the magnitude of `Fc` plays no role.

/// The weighted median `v` of the points `c_i = −b_i` with weights `w_i`, and the forces of the
/// substrate on each sphere (`F_i = −w_i sign(ẋ_i)` when sliding; the sticking spheres share the
/// balancing force in proportion to their `w_i`).
///
/// `order` is scratch space of length `b.len()` (so the call allocates nothing).
///
/// ```
/// use microbot_physics::friction::solve;
/// // Arm 1 contracts at rate 1, arm 2 is still: b = (0, -1, -1).
/// let (mut f, mut order) = ([0.0; 3], [0usize; 3]);
/// let v = solve(&[0.0, -1.0, -1.0], &[1.0; 3], &mut f, &mut order);
/// // Two spheres against one: the pair (2, 3) sticks, sphere 1 slides forward.
/// assert_eq!(v, 1.0);
/// assert_eq!(f, [-1.0, 0.5, 0.5]);
/// ```
pub fn solve(b: &[f64], w: &[f64], forces: &mut [f64], order: &mut [usize]) -> f64 {
    let n = b.len();
    debug_assert!(w.len() == n && forces.len() == n && order.len() == n);
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    // Insertion sort of c_i = −b_i ascending (n is small; no allocation).
    for i in 1..n {
        let mut j = i;
        while j > 0 && -b[order[j - 1]] > -b[order[j]] {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
    let total: f64 = w.iter().sum();
    // Weights that balance up to round-off are a tie (the sums depend on the order of addition,
    // and a tie must be recognised whichever way the chain is numbered).
    let tol = 1e-12 * total;
    let mut cum = 0.0;
    let mut v = -b[order[n - 1]];
    for k in 0..n {
        cum += w[order[k]];
        let excess = 2.0 * cum - total;
        if excess.abs() <= tol && k + 1 < n {
            v = 0.5 * (-b[order[k]] - b[order[k + 1]]);
            break;
        }
        if excess > 0.0 {
            v = -b[order[k]];
            break;
        }
    }
    coulomb_forces(v, b, w, forces, |_| 0.0);
    v
}

/// Substrate forces for given velocities `ẋ_i = v + b_i`: sliding spheres `−w_i sign(ẋ_i)`,
/// sticking spheres (`ẋ_i = 0`) share, in proportion to `w_i`, the force that balances the sum of
/// the sliding ones and of the extra forces `other(i)` acting on every sphere.
pub(crate) fn coulomb_forces(v: f64, b: &[f64], w: &[f64], forces: &mut [f64], other: impl Fn(usize) -> f64) {
    let mut unbalanced = 0.0;
    let mut stick_weight = 0.0;
    for i in 0..b.len() {
        let xdot = v + b[i];
        forces[i] = if xdot > 0.0 {
            -w[i]
        } else if xdot < 0.0 {
            w[i]
        } else {
            stick_weight += w[i];
            0.0
        };
        unbalanced += forces[i] + other(i);
    }
    if stick_weight > 0.0 {
        for i in 0..b.len() {
            if v + b[i] == 0.0 {
                forces[i] = -unbalanced * w[i] / stick_weight;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// With equal weights and three spheres, the sphere whose velocity would be the median
    /// stays at rest (the weighted median of docs/physics.md, dry friction).
    #[test]
    fn equal_weights_median_sphere_sticks() {
        let (mut f, mut o) = ([0.0; 3], [0; 3]);
        let b = [0.0, 0.4, -0.3];
        let v = solve(&b, &[2.0; 3], &mut f, &mut o);
        assert_eq!(v, 0.0); // the median of (0, -0.4, 0.3) is 0: sphere 1 sticks
        assert_abs_diff_eq!(f.iter().sum::<f64>(), 0.0, epsilon = 1e-15);
        assert!(f[0].abs() <= 2.0);
    }

    /// Balanced weights make the minimiser an interval; its midpoint is chosen and the chain
    /// slides with all forces at their Coulomb magnitude.
    #[test]
    fn balanced_weights_take_the_midpoint() {
        let (mut f, mut o) = ([0.0; 4], [0; 4]);
        let b = [0.0, 1.0, 2.0, 3.0];
        let v = solve(&b, &[1.0; 4], &mut f, &mut o);
        assert_eq!(v, -1.5);
        assert_eq!(f, [1.0, 1.0, -1.0, -1.0]);
    }

    /// A heavy sphere anchors the chain: it never moves.
    #[test]
    fn heavy_sphere_anchors() {
        let (mut f, mut o) = ([0.0; 3], [0; 3]);
        let b = [0.0, 0.7, 0.2];
        let v = solve(&b, &[1.0, 5.0, 1.0], &mut f, &mut o);
        assert_eq!(v + b[1], 0.0);
        assert_abs_diff_eq!(f[1], -(f[0] + f[2]), epsilon = 1e-15);
    }
}
