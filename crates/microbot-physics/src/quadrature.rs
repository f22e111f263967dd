//! Gauss–Legendre quadrature on `[0, T]`.
//!
//! With `n` nodes the rule integrates polynomials of degree `2n − 1` exactly; for a function
//! analytic in a Bernstein ellipse of parameter `ρ` around the interval the error decays like
//! `ρ^{-2n}`. The sphere velocities of one step are rational functions of time whose poles
//! lie far outside the step (arm lengths stay ≥ 0.6 while one step changes them by ≤ 0.1), so
//! a handful of nodes reaches round-off (see the tests of [`crate::Simulator`]).

/// Nodes `ξ_k ∈ (−1, 1)` and weights `w_k` of the `n`-point Gauss–Legendre rule,
/// computed by Newton's method on the Legendre polynomial `P_n` (three-term recurrence).
///
/// ```
/// let (x, w) = microbot_physics::quadrature::gauss_legendre(3);
/// // ∫_{-1}^{1} t^4 dt = 2/5, exact for 3 nodes (degree ≤ 5).
/// let integral: f64 = x.iter().zip(&w).map(|(t, w)| w * t.powi(4)).sum();
/// assert!((integral - 0.4).abs() < 1e-15);
/// ```
///
/// # Panics
/// If `n` is 0: a rule needs a node. ([`crate::RobotParams::check`] bounds the simulator's
/// `quadrature_nodes` to `1..=32`.)
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n >= 1, "a quadrature rule needs at least one node");
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Tricomi's initial guess for the i-th largest root.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, x);
        if d != 0.0 {
            dp = d;
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        nodes[i] = -x;
        nodes[n - 1 - i] = x;
        weights[i] = w;
        weights[n - 1 - i] = w;
    }
    if n % 2 == 1 {
        nodes[n / 2] = 0.0;
    }
    (nodes, weights)
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// A rule mapped to `[0, T]`: `∫_0^T f ≈ Σ_k W_k f(τ_k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Fractions `τ_k / T ∈ (0, 1)`.
    pub fractions: Vec<f64>,
    /// Weights normalised to sum to 1 (multiply by `T`).
    pub weights: Vec<f64>,
}

impl Rule {
    /// The `n`-point Gauss–Legendre rule on `[0, 1]`.
    pub fn new(n: usize) -> Self {
        let (x, w) = gauss_legendre(n);
        Self { fractions: x.iter().map(|x| 0.5 * (1.0 + x)).collect(), weights: w.iter().map(|w| 0.5 * w).collect() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// An n-point rule integrates every monomial up to degree 2n − 1 exactly.
    #[test]
    fn exact_for_polynomials_of_degree_2n_minus_1() {
        for n in 1..=12 {
            let (x, w) = gauss_legendre(n);
            for deg in 0..(2 * n) {
                let exact = if deg % 2 == 1 { 0.0 } else { 2.0 / (deg as f64 + 1.0) };
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                assert_abs_diff_eq!(q, exact, epsilon = 1e-13);
            }
        }
    }

    /// Weights of the rule on [0, 1] add up to the interval length.
    #[test]
    fn unit_rule_weights_sum_to_one() {
        for n in 1..=20 {
            let r = Rule::new(n);
            assert_abs_diff_eq!(r.weights.iter().sum::<f64>(), 1.0, epsilon = 1e-14);
            assert!(r.fractions.iter().all(|&f| f > 0.0 && f < 1.0));
        }
    }
}
