//! The rigid-motion solve of [`super`], for [`LANES`] shapes at once.
//!
//! A step needs the rigid motion at each of its quadrature nodes, and those solves are
//! independent: done one at a time, each is a chain of dependent square roots and divisions
//! that keeps the processor waiting. Here every number is a row of `LANES` values, one per shape,
//! and every operation runs along the row, which the compiler turns into vector instructions
//! with independent chains in flight. Nothing mixes the lanes, so a lane's result does not
//! depend on what the others hold: the same shape gives the same bits in any lane.
//!
//! Per lane, with the in-plane mobility `G` of the shape's spheres ([`super::mobility`]):
//!
//! ```text
//!   G = L D Lᵀ                       (L unit lower triangular, D diagonal > 0)
//!   Z = L⁻¹ [P | ṡ]                  (forward substitution, four columns)
//!   (Z_Pᵀ D⁻¹ Z_P) ξ = − Z_Pᵀ D⁻¹ z_ṡ (the 3 × 3 balance Pᵀ K P ξ = − Pᵀ K ṡ, K = G⁻¹)
//!   F = L⁻ᵀ D⁻¹ (Z_P ξ + z_ṡ)        (the forces, F = K (P ξ + ṡ), when asked for)
//! ```
//!
//! No square roots are taken (an `LDLᵀ`, not a Cholesky, factorisation); a pivot `D_jj ≤ 0`
//! means the mobility is not positive definite.

use super::mobility::Pairwise;

/// Shapes solved at once: the default six quadrature nodes, one batch per step, three two-wide
/// vectors in flight on a baseline x86-64. Measured on a 4-sphere Oseen step (`benches/step.rs`):
/// 3.1 µs one node at a time, 1.6 µs in batches of eight (two lanes idle), 1.3 µs of six.
pub(crate) const LANES: usize = 6;

/// One value per lane.
type Lanes = [f64; LANES];

/// The work space of batched solves for robots of `N` spheres (`M = 2N` unknowns per lane).
#[derive(Debug, Clone)]
pub(crate) struct Batch {
    m: usize,
    /// Body-frame positions, component `2i` the `x` and `2i + 1` the `y` of sphere `i`.
    s: Vec<Lanes>,
    /// Shape velocities, laid out as `s`.
    sdot: Vec<Lanes>,
    /// The mobility, row-major `M × M`; its strict lower triangle becomes `L`.
    g: Vec<Lanes>,
    d: Vec<Lanes>,
    inv_d: Vec<Lanes>,
    /// `L_jk D_kk` of the current column.
    v: Vec<Lanes>,
    /// `Z`, four columns of `M`.
    z: Vec<Lanes>,
    /// `ξ = (U_x, U_y, Ω)` per lane, after a solve.
    xi: [Lanes; 3],
    /// The rigid resistance `Pᵀ K P` per lane after a solve: `(00, 01, 02, 11, 12, 22)`.
    rigid: [Lanes; 6],
}

impl Batch {
    pub(crate) fn new(n_spheres: usize) -> Self {
        let m = 2 * n_spheres;
        let rows = |k: usize| vec![[0.0; LANES]; k];
        Self {
            m,
            s: rows(m),
            sdot: rows(m),
            g: rows(m * m),
            d: rows(m),
            inv_d: rows(m),
            v: rows(m),
            z: rows(4 * m),
            xi: [[0.0; LANES]; 3],
            rigid: [[0.0; LANES]; 6],
        }
    }

    /// The spheres per lane.
    pub(crate) fn spheres(&self) -> usize {
        self.m / 2
    }

    /// Puts the shape `s` moving at `sdot` (body frame, `N` spheres) in `lane`.
    pub(crate) fn load(&mut self, lane: usize, s: &[[f64; 2]], sdot: &[[f64; 2]]) {
        for (i, (p, v)) in s.iter().zip(sdot).enumerate() {
            self.s[2 * i][lane] = p[0];
            self.s[2 * i + 1][lane] = p[1];
            self.sdot[2 * i][lane] = v[0];
            self.sdot[2 * i + 1][lane] = v[1];
        }
    }

    /// Copies lane 0 into the lanes from `used` on, so that a part-filled batch solves nothing
    /// that could fail.
    pub(crate) fn pad(&mut self, used: usize) {
        for row in self.s.iter_mut().chain(self.sdot.iter_mut()) {
            let first = row[0];
            row[used..].fill(first);
        }
    }

    /// The rigid motion of `lane` after [`Self::solve`]: `(U_x, U_y, Ω)`.
    pub(crate) fn motion(&self, lane: usize) -> [f64; 3] {
        [self.xi[0][lane], self.xi[1][lane], self.xi[2][lane]]
    }

    /// The rigid mobility `M = (Pᵀ K P)⁻¹` of `lane` after [`Self::solve`] (body frame, about
    /// sphere 1; `(00, 01, 02, 11, 12, 22)` of the symmetric `3 × 3` in `(U_x, U_y, Ω)`): how the
    /// robot, its shape held, moves under an external force and torque. By the adjugate.
    pub(crate) fn rigid_mobility(&self, lane: usize) -> [f64; 6] {
        let [a00, a01, a02, a11, a12, a22] = self.rigid.map(|r| r[lane]);
        let (c00, c01, c02) = (a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11);
        let (c11, c12, c22) = (a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01);
        let det = a00 * c00 + a01 * c01 + a02 * c02;
        [c00, c01, c02, c11, c12, c22].map(|c| c / det)
    }

    /// Solves every lane (module documentation); `false` if a lane's mobility is not positive
    /// definite.
    pub(crate) fn solve(&mut self, radius: f64, pairwise: Pairwise) -> bool {
        self.fill_mobility(radius, pairwise);
        self.factorise() && {
            self.substitute();
            self.balance()
        }
    }

    /// The lower triangle (diagonal included) of the mobility `G`.
    fn fill_mobility(&mut self, radius: f64, pairwise: Pairwise) {
        let (m, g, s) = (self.m, &mut self.g, &self.s);
        let self_mobility = 1.0 / (6.0 * std::f64::consts::PI * radius);
        for i in 0..m / 2 {
            let (x, y) = (2 * i, 2 * i + 1);
            g[x * m + x] = [self_mobility; LANES];
            g[y * m + x] = [0.0; LANES];
            g[y * m + y] = [self_mobility; LANES];
            for j in 0..i {
                let (xj, yj) = (2 * j, 2 * j + 1);
                let rx: Lanes = std::array::from_fn(|l| s[x][l] - s[xj][l]);
                let ry: Lanes = std::array::from_fn(|l| s[y][l] - s[yj][l]);
                let (iso, dyad) = pair_coefficients(&rx, &ry, radius, pairwise);
                // M_ij = iso I + dyad r̂r̂ᵀ, with r̂r̂ᵀ = r rᵀ / |r|² folded into `dyad`.
                for l in 0..LANES {
                    g[x * m + xj][l] = iso[l] + dyad[l] * rx[l] * rx[l];
                    g[x * m + yj][l] = dyad[l] * rx[l] * ry[l];
                    g[y * m + xj][l] = dyad[l] * rx[l] * ry[l];
                    g[y * m + yj][l] = iso[l] + dyad[l] * ry[l] * ry[l];
                }
            }
        }
    }

    /// `G = L D Lᵀ` in place, by columns.
    fn factorise(&mut self) -> bool {
        let m = self.m;
        let mut positive = true;
        for j in 0..m {
            let mut dj = self.g[j * m + j];
            for k in 0..j {
                let (ljk, dk) = (self.g[j * m + k], self.d[k]);
                for l in 0..LANES {
                    self.v[k][l] = ljk[l] * dk[l];
                    dj[l] -= ljk[l] * self.v[k][l];
                }
            }
            let mut inv = [0.0; LANES];
            for l in 0..LANES {
                // Not positive (or NaN): not positive definite. Branch-free, for the vectors.
                positive &= dj[l] > 0.0;
                inv[l] = 1.0 / dj[l];
            }
            self.d[j] = dj;
            self.inv_d[j] = inv;
            for i in j + 1..m {
                let mut x = self.g[i * m + j];
                for k in 0..j {
                    let (lik, vk) = (self.g[i * m + k], self.v[k]);
                    for l in 0..LANES {
                        x[l] -= lik[l] * vk[l];
                    }
                }
                let inv = self.inv_d[j];
                for l in 0..LANES {
                    x[l] *= inv[l];
                }
                self.g[i * m + j] = x;
            }
        }
        positive
    }

    /// `Z = L⁻¹ [P | ṡ]`: columns `U_x`, `U_y`, `Ω` of the rigid motions, then `ṡ`.
    fn substitute(&mut self) {
        let m = self.m;
        for i in 0..m / 2 {
            let (x, y) = (2 * i, 2 * i + 1);
            self.z[x] = [1.0; LANES];
            self.z[y] = [0.0; LANES];
            self.z[m + x] = [0.0; LANES];
            self.z[m + y] = [1.0; LANES];
            self.z[2 * m + x] = self.s[y].map(|v| -v);
            self.z[2 * m + y] = self.s[x];
            self.z[3 * m + x] = self.sdot[x];
            self.z[3 * m + y] = self.sdot[y];
        }
        for c in 0..4 {
            for i in 1..m {
                let mut x = self.z[c * m + i];
                for k in 0..i {
                    let (lik, zk) = (self.g[i * m + k], self.z[c * m + k]);
                    for l in 0..LANES {
                        x[l] -= lik[l] * zk[l];
                    }
                }
                self.z[c * m + i] = x;
            }
        }
    }

    /// The `3 × 3` balance per lane, solved by its own `LDLᵀ`.
    fn balance(&mut self) -> bool {
        let m = self.m;
        // a[r][c] = Σ_k z_r,k z_c,k / D_k  (r ≤ 3 counts the ṡ column as the fourth).
        let mut a = [[[0.0; LANES]; 4]; 3];
        for k in 0..m {
            let inv = self.inv_d[k];
            for r in 0..3 {
                let zr = self.z[r * m + k];
                let zr: Lanes = std::array::from_fn(|l| zr[l] * inv[l]);
                for c in r..4 {
                    let zc = self.z[c * m + k];
                    for l in 0..LANES {
                        a[r][c][l] += zr[l] * zc[l];
                    }
                }
            }
        }
        let mut ok = true;
        for l in 0..LANES {
            let (a00, a01, a02, a11, a12, a22) =
                (a[0][0][l], a[0][1][l], a[0][2][l], a[1][1][l], a[1][2][l], a[2][2][l]);
            for (r, v) in self.rigid.iter_mut().zip([a00, a01, a02, a11, a12, a22]) {
                r[l] = v;
            }
            let d0 = a00;
            let (l10, l20) = (a01 / d0, a02 / d0);
            let d1 = a11 - l10 * a01;
            let l21 = (a12 - l20 * a01) / d1;
            let d2 = a22 - l20 * a02 - l21 * l21 * d1;
            let y0 = -a[0][3][l];
            let y1 = -a[1][3][l] - l10 * y0;
            let y2 = -a[2][3][l] - l20 * y0 - l21 * y1;
            let x2 = y2 / d2;
            let x1 = y1 / d1 - l21 * x2;
            self.xi[0][l] = y0 / d0 - l10 * x1 - l20 * x2;
            self.xi[1][l] = x1;
            self.xi[2][l] = x2;
            // Branch-free, so that the loop runs on vectors.
            ok &= (d0 > 0.0) & (d1 > 0.0) & (d2 > 0.0);
        }
        ok
    }

    /// The viscous part of a mixed medium's potential for the shape in `lane`
    /// ([`super::friction::Viscous`]): `A`, `b` and `k` are the Gram products `Z_rᵀ D⁻¹ Z_c`
    /// of the columns `P | ṡ`. `None` if a lane's mobility is not positive definite. (No `3 × 3`
    /// solve: with fewer than two spheres in the fluid `A` is singular, and the substrate's terms
    /// make the potential strictly convex.)
    pub(crate) fn viscous(&mut self, radius: f64, pairwise: Pairwise, lane: usize) -> Option<super::friction::Viscous> {
        self.fill_mobility(radius, pairwise);
        if !self.factorise() {
            return None;
        }
        self.substitute();
        let m = self.m;
        let gram = |r: usize, c: usize| -> f64 {
            (0..m).map(|k| self.z[r * m + k][lane] * self.z[c * m + k][lane] * self.inv_d[k][lane]).sum()
        };
        let mut a = [0.0; 9];
        for r in 0..3 {
            for c in 0..3 {
                a[3 * r + c] = gram(r, c);
            }
        }
        Some(super::friction::Viscous { a, b: [gram(0, 3), gram(1, 3), gram(2, 3)], k: gram(3, 3) })
    }

    /// The forces on the fluid of `lane`'s solve, `F = L⁻ᵀ D⁻¹ (Z_P ξ + z_ṡ)` (`2N`, sphere by
    /// sphere, body frame).
    pub(crate) fn forces(&self, lane: usize, out: &mut [f64]) {
        let m = self.m;
        let [u, w, o] = self.motion(lane);
        for k in 0..m {
            let z = |c: usize| self.z[c * m + k][lane];
            out[k] = (u * z(0) + w * z(1) + o * z(2) + z(3)) * self.inv_d[k][lane];
        }
        for i in (0..m).rev() {
            let mut x = out[i];
            for k in i + 1..m {
                x -= self.g[k * m + i][lane] * out[k];
            }
            out[i] = x;
        }
    }
}

/// The pair mobility `M_ij = a I + b r̂r̂ᵀ` of [`super::mobility`] for the separations `r = (rx, ry)`,
/// lane by lane, as `(a, b / |r|²)`: branch-free, so that it runs on vectors (both RPY forms are
/// computed and one selected).
fn pair_coefficients(rx: &Lanes, ry: &Lanes, radius: f64, pairwise: Pairwise) -> (Lanes, Lanes) {
    const EIGHT_PI: f64 = 8.0 * std::f64::consts::PI;
    let (mut iso, mut dyad) = ([0.0; LANES], [0.0; LANES]);
    match pairwise {
        Pairwise::Oseen => {
            for l in 0..LANES {
                let d2 = rx[l] * rx[l] + ry[l] * ry[l];
                iso[l] = 1.0 / (EIGHT_PI * d2.sqrt());
                dyad[l] = iso[l] / d2;
            }
        }
        Pairwise::Rpy => {
            let self_mobility = 1.0 / (6.0 * std::f64::consts::PI * radius);
            for l in 0..LANES {
                let d2 = rx[l] * rx[l] + ry[l] * ry[l];
                let d = d2.sqrt();
                let far = 1.0 / (EIGHT_PI * d);
                let s = radius * radius / d2;
                let q = d / (32.0 * radius);
                // Both forms, then a select: branch-free.
                let (far_iso, far_dyad) = ((1.0 + 2.0 * s / 3.0) * far, (1.0 - 2.0 * s) * far);
                let (near_iso, near_dyad) = ((1.0 - 9.0 * q) * self_mobility, 3.0 * q * self_mobility);
                let apart = d >= 2.0 * radius;
                iso[l] = if apart { far_iso } else { near_iso };
                dyad[l] = if apart { far_dyad } else { near_dyad } / d2;
            }
        }
    }
    (iso, dyad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planar::mobility::mobility;
    use faer::Mat;
    use faer::linalg::solvers::Solve;

    /// The rigid motion and forces by the textbook route: `K = G⁻¹` applied through faer's
    /// partially pivoted LU, then `(Pᵀ K P) ξ = − Pᵀ K ṡ` and `F = K (P ξ + ṡ)`.
    fn dense(s: &[[f64; 2]], sdot: &[[f64; 2]], radius: f64, pairwise: Pairwise) -> ([f64; 3], Vec<f64>) {
        let m = 2 * s.len();
        let mut g = vec![0.0; m * m];
        mobility(s, radius, pairwise, &mut g);
        let g = Mat::from_fn(m, m, |i, j| g[i * m + j]);
        let p = Mat::from_fn(m, 4, |r, c| match (c, r % 2) {
            (0, 0) | (1, 1) => 1.0,
            (2, 0) => -s[r / 2][1],
            (2, _) => s[r / 2][0],
            (3, k) => sdot[r / 2][k],
            _ => 0.0,
        });
        let kp = g.partial_piv_lu().solve(&p);
        let a = Mat::from_fn(3, 3, |r, c| (0..m).map(|k| p[(k, r)] * kp[(k, c)]).sum::<f64>());
        let b = Mat::from_fn(3, 1, |r, _| -(0..m).map(|k| p[(k, r)] * kp[(k, 3)]).sum::<f64>());
        let xi = a.partial_piv_lu().solve(&b);
        let xi = [xi[(0, 0)], xi[(1, 0)], xi[(2, 0)]];
        let f = (0..m).map(|k| xi[0] * kp[(k, 0)] + xi[1] * kp[(k, 1)] + xi[2] * kp[(k, 2)] + kp[(k, 3)]).collect();
        (xi, f)
    }

    fn shape(n: usize, seed: u64) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let v = |k: u64| ((seed * 31 + k) as f64 * 0.7548776662).fract() - 0.5;
        let (mut s, mut sd) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
        let lengths: Vec<f64> = (0..n - 1).map(|k| 0.8 + 0.4 * v(k as u64)).collect();
        let joints: Vec<f64> = (0..n - 2).map(|k| 2.0 * v(10 + k as u64)).collect();
        let lr: Vec<f64> = (0..n - 1).map(|k| 2.0 * v(20 + k as u64)).collect();
        let jr: Vec<f64> = (0..n - 2).map(|k| 2.0 * v(30 + k as u64)).collect();
        super::super::body_shape(&lengths, &joints, &lr, &jr, &mut s, &mut sd);
        (s, sd)
    }

    proptest::proptest! {
        /// Every lane's motion and forces are the dense textbook solve's, to 1e-12 of their
        /// size, for 3 to 7 spheres, either pair interaction.
        #[test]
        fn each_lane_is_the_dense_solve(n in 3usize..8, seed in 0u64..1000, rpy in proptest::bool::ANY) {
            let pairwise = if rpy { Pairwise::Rpy } else { Pairwise::Oseen };
            let mut batch = Batch::new(n);
            let shapes: Vec<_> = (0..LANES).map(|l| shape(n, seed + l as u64)).collect();
            for (l, (s, sd)) in shapes.iter().enumerate() {
                batch.load(l, s, sd);
            }
            proptest::prop_assert!(batch.solve(0.1, pairwise));
            let mut f = vec![0.0; 2 * n];
            for (l, (s, sd)) in shapes.iter().enumerate() {
                let (xi, fd) = dense(s, sd, 0.1, pairwise);
                let scale = xi.iter().map(|v| v.abs()).fold(1e-3, f64::max);
                for (a, b) in batch.motion(l).iter().zip(xi) {
                    proptest::prop_assert!((a - b).abs() <= 1e-12 * scale, "lane {l}: {a} against {b}");
                }
                batch.forces(l, &mut f);
                let fscale = fd.iter().map(|v| v.abs()).fold(1e-3, f64::max);
                for (a, b) in f.iter().zip(&fd) {
                    proptest::prop_assert!((a - b).abs() <= 1e-11 * fscale, "lane {l} force: {a} against {b}");
                }
            }
        }

        /// A lane's result does not depend on the other lanes: the same shape gives the same
        /// bits in lane 0 of a padded batch and in any lane of a full one.
        #[test]
        fn a_lane_is_independent_of_its_neighbours(n in 3usize..6, seed in 0u64..1000, lane in 0usize..LANES) {
            let (s, sd) = shape(n, seed);
            let mut alone = Batch::new(n);
            alone.load(0, &s, &sd);
            alone.pad(1);
            proptest::prop_assert!(alone.solve(0.1, Pairwise::Oseen));
            let mut crowd = Batch::new(n);
            for l in 0..LANES {
                let (o, od) = shape(n, seed + 100 + l as u64);
                crowd.load(l, &o, &od);
            }
            crowd.load(lane, &s, &sd);
            proptest::prop_assert!(crowd.solve(0.1, Pairwise::Oseen));
            let bits = |m: [f64; 3]| m.map(f64::to_bits);
            proptest::prop_assert_eq!(bits(alone.motion(0)), bits(crowd.motion(lane)));
        }
    }

    /// A mobility that is not positive definite in one lane fails the whole batch: the Oseen
    /// tensor of overlapping spheres.
    #[test]
    fn an_indefinite_lane_fails_the_batch() {
        let (s, sd) = shape(3, 1);
        let close = [[0.0, 0.0], [0.05, 0.0], [0.1, 0.0]];
        let mut batch = Batch::new(3);
        for l in 0..LANES {
            batch.load(l, &s, &sd);
        }
        assert!(batch.solve(0.1, Pairwise::Oseen));
        batch.load(3, &close, &sd);
        assert!(!batch.solve(0.1, Pairwise::Oseen));
        assert!(batch.solve(0.1, Pairwise::Rpy), "RPY holds where Oseen fails");
    }
}
