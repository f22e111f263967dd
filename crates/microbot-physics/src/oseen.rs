//! Viscous medium: the 1D Oseen mobility and the force-free condition.
//!
//! Sphere velocities and the forces they exert on the fluid are linked by the mobility
//! matrix (paper, eq. 1, scaled units)
//!
//! ```text
//!     ẋ = G F,     G_ii = 1 / (6π R),     G_ij = 1 / (4π |x_i − x_j|)  (i ≠ j).
//! ```
//!
//! Kinematics fix all velocities but one: `ẋ = v 1 + b` with `b_1 = 0`, `b_{i+1} = b_i + a_i`
//! (`a_i` the arm rates). With the resistance `K = G⁻¹`, the forces are `F = K ẋ`, and the
//! force-free condition `1ᵀ F = 0` (no inertia) gives
//!
//! ```text
//!     v = − (1ᵀ K b) / (1ᵀ K 1) = − Σ z / Σ y,     y = K 1,  z = K b,     F = v y + z.
//! ```
//!
//! `G` is symmetric positive definite while the spheres are far apart compared with `R`; it is
//! factorised by Cholesky with faer ([`OseenSolver`], any number of spheres) or inverted by its
//! adjugate ([`resistance3`], the three-sphere hot path — proven equal to the faer path to
//! 1e-12 in the tests).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Mat, Par};

use crate::PhysicsError;

const SIX_PI: f64 = 6.0 * std::f64::consts::PI;
const FOUR_PI: f64 = 4.0 * std::f64::consts::PI;

/// Fill `g` (at least `m × m`, `m = positions.len()`) with the 1D Oseen mobility.
///
/// ```
/// let mut g = faer::Mat::<f64>::zeros(3, 3);
/// microbot_physics::oseen::mobility(&[0.0, 1.0, 3.0], 0.1, g.as_mut());
/// assert!((g[(0, 2)] - 1.0 / (4.0 * std::f64::consts::PI * 3.0)).abs() < 1e-15);
/// ```
pub fn mobility(positions: &[f64], radius: f64, mut g: faer::MatMut<'_, f64>) {
    let d = 1.0 / (SIX_PI * radius);
    for (i, &xi) in positions.iter().enumerate() {
        g[(i, i)] = d;
        for (j, &xj) in positions.iter().enumerate().skip(i + 1) {
            let gij = 1.0 / (FOUR_PI * (xi - xj).abs());
            g[(i, j)] = gij;
            g[(j, i)] = gij;
        }
    }
}

/// Resistance products `y = K 1` and `z = K b` for three spheres at `x = (0, l1, l1 + l2)`
/// (translation invariance lets sphere 1 sit at the origin), by the adjugate of `G`.
///
/// ```
/// use microbot_physics::oseen::resistance3;
/// // A rigid chain (b = 0) feels no internal force: z = 0.
/// let (y, z) = resistance3(0.8, 0.7, [0.0, 0.0, 0.0], 0.1);
/// assert!(y.iter().all(|v| *v > 0.0));
/// assert_eq!(z, [0.0; 3]);
/// ```
#[inline]
pub fn resistance3(l1: f64, l2: f64, b: [f64; 3], radius: f64) -> ([f64; 3], [f64; 3]) {
    let ([c11, c22, c33, c12, c13, c23], inv_det) = cofactors3(l1, l2, radius);
    let y = [(c11 + c12 + c13) * inv_det, (c12 + c22 + c23) * inv_det, (c13 + c23 + c33) * inv_det];
    let z = [
        (c11 * b[0] + c12 * b[1] + c13 * b[2]) * inv_det,
        (c12 * b[0] + c22 * b[1] + c23 * b[2]) * inv_det,
        (c13 * b[0] + c23 * b[1] + c33 * b[2]) * inv_det,
    ];
    (y, z)
}

/// The resistance matrix `K = G⁻¹` of three spheres at `x = (0, l1, l1 + l2)`, by the adjugate
/// (what [`resistance3`] applies to `1` and `b`; the viscoelastic and flow steps apply it to
/// the stresses and to the flow too).
///
/// ```
/// use microbot_physics::oseen::{resistance3, resistance3_matrix};
/// let k = resistance3_matrix(0.8, 0.7, 0.1);
/// let (y, _) = resistance3(0.8, 0.7, [0.0; 3], 0.1);
/// for i in 0..3 {
///     assert!((k[i][0] + k[i][1] + k[i][2] - y[i]).abs() < 1e-12);
/// }
/// ```
#[inline]
pub fn resistance3_matrix(l1: f64, l2: f64, radius: f64) -> [[f64; 3]; 3] {
    let ([c11, c22, c33, c12, c13, c23], inv_det) = cofactors3(l1, l2, radius);
    [
        [c11 * inv_det, c12 * inv_det, c13 * inv_det],
        [c12 * inv_det, c22 * inv_det, c23 * inv_det],
        [c13 * inv_det, c23 * inv_det, c33 * inv_det],
    ]
}

/// The adjugate of the symmetric three-sphere `G` — `(c11, c22, c33, c12, c13, c23)` — and
/// `1 / det G`: `K = adj(G) / det G`.
#[inline]
fn cofactors3(l1: f64, l2: f64, radius: f64) -> ([f64; 6], f64) {
    let d = 1.0 / (SIX_PI * radius);
    let g12 = 1.0 / (FOUR_PI * l1);
    let g23 = 1.0 / (FOUR_PI * l2);
    let g13 = 1.0 / (FOUR_PI * (l1 + l2));
    let c11 = d * d - g23 * g23;
    let c22 = d * d - g13 * g13;
    let c33 = d * d - g12 * g12;
    let c12 = g13 * g23 - g12 * d;
    let c13 = g12 * g23 - g13 * d;
    let c23 = g12 * g13 - d * g23;
    let inv_det = 1.0 / (d * c11 + g12 * c12 + g13 * c13);
    ([c11, c22, c33, c12, c13, c23], inv_det)
}

/// Most right-hand sides [`OseenSolver::apply_resistance`] takes at once.
pub const MAX_COLUMNS: usize = 4;

/// Allocation-free Cholesky solver for `y = K 1`, `z = K b` with any number of spheres
/// (buffers sized once, at construction, for up to `capacity` spheres).
///
/// ```
/// use microbot_physics::oseen::{OseenSolver, resistance3};
/// let mut s = OseenSolver::new(3);
/// let (mut y, mut z) = ([0.0; 3], [0.0; 3]);
/// s.resistance(&[0.0, 0.8, 1.5], &[0.0, 1.0, 0.5], 0.1, &mut y, &mut z).unwrap();
/// let (y3, z3) = resistance3(0.8, 0.7, [0.0, 1.0, 0.5], 0.1);
/// for i in 0..3 { assert!((y[i] - y3[i]).abs() < 1e-12 && (z[i] - z3[i]).abs() < 1e-12); }
/// ```
pub struct OseenSolver {
    g: Mat<f64>,
    rhs: Mat<f64>,
    mem: MemBuffer,
}

impl std::fmt::Debug for OseenSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OseenSolver").field("capacity", &self.capacity()).finish_non_exhaustive()
    }
}

impl OseenSolver {
    /// A solver for chains of up to `capacity` spheres.
    pub fn new(capacity: usize) -> Self {
        let req = llt::factor::cholesky_in_place_scratch::<f64>(capacity, Par::Seq, Default::default());
        Self { g: Mat::zeros(capacity, capacity), rhs: Mat::zeros(capacity, MAX_COLUMNS), mem: MemBuffer::new(req) }
    }

    /// Largest number of spheres this solver accepts.
    pub fn capacity(&self) -> usize {
        self.g.nrows()
    }

    /// Write `y = K 1` and `z = K b` for spheres at `positions` (any order).
    ///
    /// # Panics
    /// If `positions.len()` exceeds the capacity or the slices differ in length
    /// (a programming error, not a user input).
    pub fn resistance(
        &mut self,
        positions: &[f64],
        b: &[f64],
        radius: f64,
        y: &mut [f64],
        z: &mut [f64],
    ) -> Result<(), PhysicsError> {
        let m = positions.len();
        assert!(m <= self.capacity() && b.len() == m && y.len() == m && z.len() == m);
        let mut g = self.g.as_mut().submatrix_mut(0, 0, m, m);
        mobility(positions, radius, g.as_mut());
        let stack = MemStack::new(&mut self.mem);
        llt::factor::cholesky_in_place(g.as_mut(), Default::default(), Par::Seq, stack, Default::default())
            .map_err(|_| PhysicsError::MobilityNotPositive)?;
        let mut rhs = self.rhs.as_mut().submatrix_mut(0, 0, m, 2);
        for i in 0..m {
            rhs[(i, 0)] = 1.0;
            rhs[(i, 1)] = b[i];
        }
        let stack = MemStack::new(&mut self.mem);
        llt::solve::solve_in_place(g.as_ref(), rhs.as_mut(), Par::Seq, stack);
        for i in 0..m {
            y[i] = rhs[(i, 0)];
            z[i] = rhs[(i, 1)];
        }
        Ok(())
    }

    /// Overwrite each of the `cols.len() / m` columns of `cols` (column-major, `m =
    /// positions.len()` rows, at most [`MAX_COLUMNS`] columns) with `K` times it.
    ///
    /// ```
    /// use microbot_physics::oseen::{OseenSolver, resistance3_matrix};
    /// let mut s = OseenSolver::new(3);
    /// let mut cols = [1.0, 0.0, 0.0, 0.0, 2.0, -1.0]; // e_1 and (0, 2, −1)
    /// s.apply_resistance(&[0.0, 0.8, 1.5], 0.1, &mut cols).unwrap();
    /// let k = resistance3_matrix(0.8, 0.7, 0.1);
    /// assert!((cols[0] - k[0][0]).abs() < 1e-9 && (cols[4] - (2.0 * k[1][1] - k[1][2])).abs() < 1e-9);
    /// ```
    ///
    /// # Panics
    /// If the sizes do not fit the capacity (a programming error, not a user input).
    pub fn apply_resistance(&mut self, positions: &[f64], radius: f64, cols: &mut [f64]) -> Result<(), PhysicsError> {
        let m = positions.len();
        let nc = cols.len() / m.max(1);
        assert!(m <= self.capacity() && nc * m == cols.len() && nc <= MAX_COLUMNS);
        let mut g = self.g.as_mut().submatrix_mut(0, 0, m, m);
        mobility(positions, radius, g.as_mut());
        let stack = MemStack::new(&mut self.mem);
        llt::factor::cholesky_in_place(g.as_mut(), Default::default(), Par::Seq, stack, Default::default())
            .map_err(|_| PhysicsError::MobilityNotPositive)?;
        let mut rhs = self.rhs.as_mut().submatrix_mut(0, 0, m, nc);
        for c in 0..nc {
            for i in 0..m {
                rhs[(i, c)] = cols[c * m + i];
            }
        }
        let stack = MemStack::new(&mut self.mem);
        llt::solve::solve_in_place(g.as_ref(), rhs.as_mut(), Par::Seq, stack);
        for c in 0..nc {
            for i in 0..m {
                cols[c * m + i] = rhs[(i, c)];
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// The adjugate closed form and the faer Cholesky path give the same resistance
    /// products to 1e-12 over the whole admissible arm range.
    #[test]
    fn closed_form_equals_faer_path() {
        let mut s = OseenSolver::new(3);
        for &l1 in &[0.6, 0.7, 0.85, 1.0] {
            for &l2 in &[0.6, 0.75, 0.9, 1.0] {
                for &r in &[0.01, 0.1, 0.25] {
                    let b = [0.0, -0.7, 0.3];
                    let (y3, z3) = resistance3(l1, l2, b, r);
                    let (mut y, mut z) = ([0.0; 3], [0.0; 3]);
                    s.resistance(&[0.0, l1, l1 + l2], &b, r, &mut y, &mut z).unwrap();
                    for i in 0..3 {
                        assert_abs_diff_eq!(y[i], y3[i], epsilon = 1e-12);
                        assert_abs_diff_eq!(z[i], z3[i], epsilon = 1e-12);
                    }
                }
            }
        }
    }

    /// K = G⁻¹: G (K b) reproduces b.
    #[test]
    fn resistance_inverts_mobility() {
        let pos = [0.0, 0.7, 1.6, 2.2, 3.1];
        let b = [0.0, 0.3, -0.2, 0.9, 0.1];
        let mut s = OseenSolver::new(5);
        let (mut y, mut z) = ([0.0; 5], [0.0; 5]);
        s.resistance(&pos, &b, 0.1, &mut y, &mut z).unwrap();
        let mut g = Mat::<f64>::zeros(5, 5);
        mobility(&pos, 0.1, g.as_mut());
        for i in 0..5 {
            let gz: f64 = (0..5).map(|j| g[(i, j)] * z[j]).sum();
            let gy: f64 = (0..5).map(|j| g[(i, j)] * y[j]).sum();
            assert_abs_diff_eq!(gz, b[i], epsilon = 1e-12);
            assert_abs_diff_eq!(gy, 1.0, epsilon = 1e-12);
        }
    }

    /// Spheres far too large for their spacing make G indefinite: an error, not garbage.
    #[test]
    fn indefinite_mobility_is_an_error() {
        let mut s = OseenSolver::new(3);
        let (mut y, mut z) = ([0.0; 3], [0.0; 3]);
        let r = s.resistance(&[0.0, 0.6, 1.2], &[0.0; 3], 2.0, &mut y, &mut z);
        assert_eq!(r, Err(PhysicsError::MobilityNotPositive));
    }
}
