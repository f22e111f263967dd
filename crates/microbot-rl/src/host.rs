//! Dense products on the host, for the recurrent learner's training pass ([`crate::recurrent`]).
//!
//! Row-major matrices as flat slices; every product *accumulates* into its output:
//!
//! ```text
//! gemm:     C (m×n) += A (m×k) · B (k×n)
//! gemm_tn:  C (k×n) += Aᵀ · D,   A (m×k), D (m×n)      (a weight gradient: hᵀ δ)
//! gemm_nt:  C (m×k) += D · Bᵀ,   D (m×n), B (k×n)      (a back-propagated error: δ Wᵀ)
//! ```
//!
//! The loops keep the innermost index contiguous in memory (the compiler vectorises it) and
//! take the rows of `A` eight at a time, so that a row of `B` is read once per block; one
//! thread and a fixed summation order: the same inputs give the same bits on every run, whatever
//! the thread count of the caller. A recurrent step multiplies a few rows by a
//! 64 × 192 matrix; burn's operations cost more in dispatch than these loops in arithmetic
//! there (measured in `benches/recurrent.rs`).

/// Rows of `A` (and `C`) processed together: each row of `B` is loaded once per block.
const ROWS: usize = 8;

/// `C += A · B` with `A` `m × k`, `B` `k × n`, `C` `m × n`.
///
/// ```
/// let (a, b) = ([1.0f32, 2.0, 3.0, 4.0], [1.0f32, 0.0, 0.0, 1.0]);
/// let mut c = [1.0f32; 4];
/// microbot_rl::host::gemm(&a, &b, &mut c, 2, 2, 2);
/// assert_eq!(c, [2.0, 3.0, 4.0, 5.0]);
/// ```
pub fn gemm(a: &[f32], b: &[f32], c: &mut [f32], m: usize, k: usize, n: usize) {
    debug_assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    for i0 in (0..m).step_by(ROWS) {
        let rows = ROWS.min(m - i0);
        for p in 0..k {
            let bp = &b[p * n..(p + 1) * n];
            for i in i0..i0 + rows {
                let aip = a[i * k + p];
                for (cij, bpj) in c[i * n..(i + 1) * n].iter_mut().zip(bp) {
                    *cij += aip * bpj;
                }
            }
        }
    }
}

/// `C += Aᵀ · D` with `A` `m × k`, `D` `m × n`, `C` `k × n`.
///
/// ```
/// let (a, d) = ([1.0f32, 2.0], [3.0f32, 4.0]); // A: 2 × 1, D: 2 × 1
/// let mut c = [0.0f32];
/// microbot_rl::host::gemm_tn(&a, &d, &mut c, 2, 1, 1);
/// assert_eq!(c, [11.0]);
/// ```
pub fn gemm_tn(a: &[f32], d: &[f32], c: &mut [f32], m: usize, k: usize, n: usize) {
    debug_assert!(a.len() >= m * k && d.len() >= m * n && c.len() >= k * n);
    for i0 in (0..m).step_by(ROWS) {
        let rows = ROWS.min(m - i0);
        for p in 0..k {
            let cp = &mut c[p * n..(p + 1) * n];
            for i in i0..i0 + rows {
                let aip = a[i * k + p];
                for (cpj, dij) in cp.iter_mut().zip(&d[i * n..(i + 1) * n]) {
                    *cpj += aip * dij;
                }
            }
        }
    }
}

/// `C += D · Bᵀ` with `D` `m × n`, `B` `k × n`, `C` `m × k`.
///
/// ```
/// let (d, b) = ([1.0f32, 2.0], [3.0f32, 4.0, 5.0, 6.0]); // D: 1 × 2, B: 2 × 2
/// let mut c = [0.0f32; 2];
/// microbot_rl::host::gemm_nt(&d, &b, &mut c, 1, 2, 2);
/// assert_eq!(c, [11.0, 17.0]);
/// ```
pub fn gemm_nt(d: &[f32], b: &[f32], c: &mut [f32], m: usize, k: usize, n: usize) {
    debug_assert!(d.len() >= m * n && b.len() >= k * n && c.len() >= m * k);
    for p in 0..k {
        let bp = &b[p * n..(p + 1) * n];
        for i in 0..m {
            c[i * k + p] += dot(&d[i * n..(i + 1) * n], bp);
        }
    }
}

/// `Σ x_j y_j` in eight interleaved partial sums (lane `l` sums `j ≡ l mod 8`), added pairwise
/// at the end, then the tail: a fixed order the compiler can keep in one vector register.
///
/// ```
/// let x: Vec<f32> = (1..=10).map(|v| v as f32).collect();
/// assert_eq!(microbot_rl::host::dot(&x, &x), 385.0);
/// ```
pub fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for l in 0..8 {
            acc[l] += a[l] * b[l];
        }
    }
    let pairs = [acc[0] + acc[4], acc[1] + acc[5], acc[2] + acc[6], acc[3] + acc[7]];
    let mut s = (pairs[0] + pairs[2]) + (pairs[1] + pairs[3]);
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
}

/// `out += Σ_rows D` with `D` `m × n`: a bias gradient.
///
/// ```
/// let mut out = [0.0f32; 2];
/// microbot_rl::host::add_row_sums(&[1.0, 2.0, 3.0, 4.0], &mut out, 2, 2);
/// assert_eq!(out, [4.0, 6.0]);
/// ```
pub fn add_row_sums(d: &[f32], out: &mut [f32], m: usize, n: usize) {
    for row in d[..m * n].chunks_exact(n) {
        for (o, v) in out.iter_mut().zip(row) {
            *o += v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn naive(a: &[f32], b: &[f32], m: usize, k: usize, n: usize) -> Vec<f64> {
        let mut c = vec![0.0f64; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|p| a[i * k + p] as f64 * b[p * n + j] as f64).sum();
            }
        }
        c
    }

    fn transpose(a: &[f32], rows: usize, cols: usize) -> Vec<f32> {
        (0..cols * rows).map(|i| a[(i % rows) * cols + i / rows]).collect()
    }

    proptest! {
        /// The three products are the textbook sums (in f64, to f32 rounding), for any shape.
        #[test]
        fn the_three_products_are_matrix_products(
            m in 1usize..6, k in 1usize..7, n in 1usize..9,
            seed in 0u32..1000,
        ) {
            let val = |i: usize, s: u32| ((i as f32 + 1.0) * (0.37 + s as f32 * 0.001)).sin();
            let a: Vec<f32> = (0..m * k).map(|i| val(i, seed)).collect();
            let b: Vec<f32> = (0..k * n).map(|i| val(i + 100, seed)).collect();
            let want = naive(&a, &b, m, k, n);
            let mut c = vec![0.0f32; m * n];
            gemm(&a, &b, &mut c, m, k, n);
            let mut tn = vec![0.0f32; m * n];
            gemm_tn(&transpose(&a, m, k), &b, &mut tn, k, m, n);
            let mut nt = vec![0.0f32; m * n];
            gemm_nt(&a, &transpose(&b, k, n), &mut nt, m, n, k);
            for i in 0..m * n {
                prop_assert!((c[i] as f64 - want[i]).abs() < 1e-5);
                prop_assert!((tn[i] as f64 - want[i]).abs() < 1e-5);
                prop_assert!((nt[i] as f64 - want[i]).abs() < 1e-5);
            }
        }
    }
}
