//! Crawling in the plane: quasi-static isotropic Coulomb friction on every sphere.
//!
//! A sphere that slides at `v_i ≠ 0` feels `F_i = −c_i v_i / |v_i|` (its friction coefficient
//! `c_i > 0`); one that sticks (`v_i = 0`) holds any force inside its cone, `|F_i| ≤ c_i`. With
//! the body velocities `v_i(ξ) = U + Ω ẑ × s_i + ṡ_i` of [`super`], no inertia means
//! `Σ F_i = 0` and `Σ s_i × F_i = 0`. These are the optimality conditions of the convex
//! dissipation
//!
//! ```text
//!   D(ξ) = Σ_i c_i |v_i(ξ)|,      ξ = (U_x, U_y, Ω),
//! ```
//!
//! whose subgradient at a sticking sphere is the cone, so the motion is the minimiser of `D`
//! (the 1D law, a weighted median, is the collinear case). `D` is smooth where no sphere sticks,
//! and a kink where one does: the minimiser is found on each face — every sphere `j` stuck in
//! turn (`U = −ṡ_j − Ω ẑ × s_j`, a convex function of `Ω` alone, whose monotone derivative is
//! bracketed and bisected to round-off) and none stuck (Newton's method on the smooth `D`, from the
//! weighted least-squares motion) — and the face of least dissipation wins. A stuck face whose
//! holding force lies inside its sphere's cone meets every optimality condition, so the smooth
//! face is searched only when none does. Two spheres stick at
//! once only where the stroke keeps their distance (a still arm between them); how they share the
//! holding force is then statically indeterminate, and the least `Σ |F_i|²/c_i` is taken.

/// The rigid motion and the forces a dry substrate gives a shape change.
#[derive(Debug, Clone, PartialEq)]
pub struct Crawl {
    /// Sphere 1's velocity `U` and the spin `Ω` (body frame).
    pub motion: super::RigidMotion,
    /// The spheres that stick (at rest): none, one, or more where still arms keep them together.
    pub stuck: Vec<usize>,
    /// The substrate's forces on the spheres (body frame), sphere by sphere.
    pub forces: Vec<[f64; 2]>,
    /// The dissipation `D` at the motion.
    pub dissipation: f64,
}

fn cross_z(s: [f64; 2]) -> [f64; 2] {
    [-s[1], s[0]]
}

fn norm(v: [f64; 2]) -> f64 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

/// The minimiser of `D` (module documentation) for body positions `s`, shape velocities `sdot`
/// and friction coefficients `c`.
///
/// ```
/// use microbot_physics::planar::friction::crawl;
/// // A straight robot pushing its front sphere forward: the two back spheres (twice the friction)
/// // hold, the front one slides, and nothing turns: the 1D law.
/// let s = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
/// let sdot = [[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]];
/// let c = crawl(&s, &sdot, &[1.0; 3]);
/// assert!(c.motion.velocity[0].abs() < 1e-15 && c.motion.spin.abs() < 1e-15);
/// assert_eq!(c.stuck, [0, 1]);
/// ```
pub fn crawl(s: &[[f64; 2]], sdot: &[[f64; 2]], c: &[f64]) -> Crawl {
    let n = s.len();
    let velocity = |xi: [f64; 3], i: usize| -> [f64; 2] {
        let r = cross_z(s[i]);
        [xi[0] + xi[2] * r[0] + sdot[i][0], xi[1] + xi[2] * r[1] + sdot[i][1]]
    };
    let dissipation = |xi: [f64; 3]| -> f64 { (0..n).map(|i| c[i] * norm(velocity(xi, i))).sum() };
    let mut best: Option<(f64, [f64; 3], Option<usize>)> = None;
    let mut consider = |d: f64, xi: [f64; 3], stuck: Option<usize>| {
        if best.is_none_or(|(b, _, _)| d < b) {
            best = Some((d, xi, stuck));
        }
    };
    // A stuck face whose holding force lies inside the sphere's cone satisfies every optimality
    // condition (the face's own spin balances the torque), so it is the minimiser and the smooth
    // face need not be searched.
    let mut certain = false;
    for j in 0..n {
        let omega = stuck_spin(s, sdot, c, j);
        let r = cross_z(s[j]);
        let xi = [-sdot[j][0] - omega * r[0], -sdot[j][1] - omega * r[1], omega];
        consider(dissipation(xi), xi, Some(j));
        let (mut fx, mut fy) = (0.0, 0.0);
        for i in (0..n).filter(|&i| i != j) {
            let v = velocity(xi, i);
            let m = norm(v);
            if m > 0.0 {
                fx -= c[i] * v[0] / m;
                fy -= c[i] * v[1] / m;
            }
        }
        certain |= (fx * fx + fy * fy).sqrt() <= c[j];
    }
    if !certain && let Some(xi) = sliding(s, sdot, c) {
        consider(dissipation(xi), xi, None);
    }
    let (d, xi, stuck) = best.expect("at least one face");
    // Every sphere at rest holds (the face's own, and any other a still arm keeps beside it).
    let speeds: Vec<f64> = (0..n).map(|i| norm(velocity(xi, i))).collect();
    let scale = speeds.iter().fold(0.0, |m: f64, v| m.max(*v)).max(f64::MIN_POSITIVE);
    let held: Vec<bool> = (0..n).map(|i| Some(i) == stuck || speeds[i] <= 1e-12 * scale).collect();
    let mut forces: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let v = velocity(xi, i);
            if held[i] { [0.0, 0.0] } else { [-c[i] * v[0] / speeds[i], -c[i] * v[1] / speeds[i]] }
        })
        .collect();
    hold(s, c, &held, &mut forces);
    let stuck = (0..n).filter(|&i| held[i]).collect();
    Crawl { motion: super::RigidMotion { velocity: [xi[0], xi[1]], spin: xi[2] }, stuck, forces, dissipation: d }
}

/// The forces of the spheres at rest that balance the sliding ones' force and torque: the least
/// `Σ |F_i|² / c_i` among all that do (`F = W Aᵀ (A W Aᵀ)⁻¹ r`, `A` the force and torque rows of
/// the held spheres, `W = diag(c)`). With one sphere held this is the balancing force itself; with
/// two (a still arm between them) the share is statically indeterminate and this picks one.
fn hold(s: &[[f64; 2]], c: &[f64], held: &[bool], forces: &mut [[f64; 2]]) {
    let (mut fx, mut fy, mut tz) = (0.0, 0.0, 0.0);
    for (si, f) in s.iter().zip(forces.iter()) {
        fx += f[0];
        fy += f[1];
        tz += si[0] * f[1] - si[1] * f[0];
    }
    let r = [-fx, -fy, -tz];
    // Columns of A for held sphere i: F_ix → (1, 0, −s_iy), F_iy → (0, 1, s_ix).
    let mut m = [0.0; 9];
    for i in (0..s.len()).filter(|&i| held[i]) {
        for col in [[1.0, 0.0, -s[i][1]], [0.0, 1.0, s[i][0]]] {
            for p in 0..3 {
                for q in 0..3 {
                    m[3 * p + q] += c[i] * col[p] * col[q];
                }
            }
        }
    }
    let only = (0..s.len()).filter(|&i| held[i]).count() == 1;
    let mut lambda = r;
    if only || !super::mobility::cholesky(&mut m, 3) {
        // One sphere: A W Aᵀ is singular in the torque row (the torque is balanced by the face's
        // spin already); the force alone balances.
        for i in (0..s.len()).filter(|&i| held[i]) {
            forces[i] = [r[0], r[1]];
        }
        return;
    }
    super::mobility::cholesky_solve(&m, 3, &mut lambda);
    for i in (0..s.len()).filter(|&i| held[i]) {
        forces[i] = [c[i] * (lambda[0] - s[i][1] * lambda[2]), c[i] * (lambda[1] + s[i][0] * lambda[2])];
    }
}

/// With sphere `j` stuck, the spin that minimises `D_j(Ω) = Σ_{i≠j} c_i |a_i + Ω b_i|`
/// (`a_i = ṡ_i − ṡ_j`, `b_i = ẑ × (s_i − s_j)`): the root of its monotone derivative.
fn stuck_spin(s: &[[f64; 2]], sdot: &[[f64; 2]], c: &[f64], j: usize) -> f64 {
    let terms: Vec<([f64; 2], [f64; 2], f64)> = (0..s.len())
        .filter(|&i| i != j)
        .map(|i| {
            let a = [sdot[i][0] - sdot[j][0], sdot[i][1] - sdot[j][1]];
            let b = cross_z([s[i][0] - s[j][0], s[i][1] - s[j][1]]);
            (a, b, c[i])
        })
        .collect();
    // D_j'(Ω) = Σ c_i (a_i + Ω b_i)·b_i / |a_i + Ω b_i| (a subgradient's midpoint at a kink), and
    // D_j''(Ω) = Σ c_i (|a_i|²|b_i|² − (a_i·b_i)²) / |a_i + Ω b_i|³ ≥ 0.
    let slope_and_curvature = |w: f64| -> (f64, f64) {
        terms.iter().fold((0.0, 0.0), |(s, k), (a, b, ci)| {
            let v = [a[0] + w * b[0], a[1] + w * b[1]];
            let m = norm(v);
            if m == 0.0 {
                return (s, k);
            }
            let cross = a[0] * b[1] - a[1] * b[0];
            (s + ci * (v[0] * b[0] + v[1] * b[1]) / m, k + ci * cross * cross / (m * m * m))
        })
    };
    let slope = |w: f64| slope_and_curvature(w).0;
    let (mut lo, mut hi) = (-1.0, 1.0);
    while slope(lo) > 0.0 && lo > -1e12 {
        lo *= 2.0;
    }
    while slope(hi) < 0.0 && hi < 1e12 {
        hi *= 2.0;
    }
    // Newton's method kept inside the bracket [lo, hi] (bisection where a Newton step would leave
    // it), to a few units in the last place.
    let mut w = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (s, k) = slope_and_curvature(w);
        if s == 0.0 {
            return w;
        }
        if s < 0.0 {
            lo = w
        } else {
            hi = w
        }
        let newton = if k > 0.0 { w - s / k } else { f64::NAN };
        let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        let tol = 4.0 * f64::EPSILON * (1.0 + w.abs());
        if (next - w).abs() <= tol || hi - lo <= tol {
            return next;
        }
        w = next;
    }
    w
}

/// The minimiser of `D` where no sphere sticks, by Newton's method with backtracking from the
/// weighted least-squares motion; `None` if it runs into a kink (a sphere's speed to round-off:
/// the minimiser is then a stuck face's).
fn sliding(s: &[[f64; 2]], sdot: &[[f64; 2]], c: &[f64]) -> Option<[f64; 3]> {
    let n = s.len();
    let jac = |i: usize| -> [[f64; 3]; 2] {
        let r = cross_z(s[i]);
        [[1.0, 0.0, r[0]], [0.0, 1.0, r[1]]]
    };
    let velocity = |xi: [f64; 3], i: usize| -> [f64; 2] {
        let r = cross_z(s[i]);
        [xi[0] + xi[2] * r[0] + sdot[i][0], xi[1] + xi[2] * r[1] + sdot[i][1]]
    };
    let d = |xi: [f64; 3]| -> f64 { (0..n).map(|i| c[i] * norm(velocity(xi, i))).sum() };
    // Start: minimise Σ c_i |v_i|² (normal equations of a 3 × 3 system).
    let mut a = [0.0; 9];
    let mut rhs = [0.0; 3];
    for i in 0..n {
        let jm = jac(i);
        for p in 0..3 {
            for q in 0..3 {
                a[3 * p + q] += c[i] * (jm[0][p] * jm[0][q] + jm[1][p] * jm[1][q]);
            }
            rhs[p] -= c[i] * (jm[0][p] * sdot[i][0] + jm[1][p] * sdot[i][1]);
        }
    }
    if !super::mobility::cholesky(&mut a, 3) {
        return None;
    }
    super::mobility::cholesky_solve(&a, 3, &mut rhs);
    let mut xi = rhs;
    let scale: f64 = (0..n).map(|i| c[i] * norm(sdot[i])).sum::<f64>().max(f64::MIN_POSITIVE);
    for _ in 0..100 {
        let mut g = [0.0; 3];
        let mut h = [0.0; 9];
        for i in 0..n {
            let v = velocity(xi, i);
            let m = norm(v);
            if m <= 1e-12 * scale {
                return None;
            }
            let u = [v[0] / m, v[1] / m];
            let jm = jac(i);
            // ∇ = c Jᵀ û, ∇² = c Jᵀ (I − ûûᵀ) J / |v|.
            let proj = [[1.0 - u[0] * u[0], -u[0] * u[1]], [-u[0] * u[1], 1.0 - u[1] * u[1]]];
            for p in 0..3 {
                g[p] += c[i] * (jm[0][p] * u[0] + jm[1][p] * u[1]);
                for q in 0..3 {
                    let mut hpq = 0.0;
                    for (r, row) in proj.iter().enumerate() {
                        for (k, pk) in row.iter().enumerate() {
                            hpq += jm[r][p] * pk * jm[k][q];
                        }
                    }
                    h[3 * p + q] += c[i] * hpq / m;
                }
            }
        }
        if g.iter().map(|x| x.abs()).fold(0.0, f64::max) <= 1e-14 * c.iter().sum::<f64>() {
            return Some(xi);
        }
        if !super::mobility::cholesky(&mut h, 3) {
            return None;
        }
        let mut step = [-g[0], -g[1], -g[2]];
        super::mobility::cholesky_solve(&h, 3, &mut step);
        let size = xi.iter().map(|x| x.abs()).fold(1.0, f64::max);
        if step.iter().map(|x| x.abs()).fold(0.0, f64::max) <= 1e-15 * size {
            return Some(xi); // converged to round-off
        }
        let (d0, mut t) = (d(xi), 1.0);
        loop {
            let trial = [xi[0] + t * step[0], xi[1] + t * step[1], xi[2] + t * step[2]];
            if d(trial) <= d0 {
                xi = trial;
                break;
            }
            if t < 1e-12 {
                return Some(xi); // no descent left: a kink or round-off
            }
            t *= 0.5;
        }
    }
    // Not converged to the tolerance: the last iterate still competes with the stuck faces by its
    // dissipation (a stall near a kink loses to the face of the sphere that sticks there).
    Some(xi)
}
