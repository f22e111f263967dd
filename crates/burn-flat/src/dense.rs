//! A dense layer applied to one row on the host: `y = b + x W`, with `W` row-major
//! `fan_in × fan_out` inside the flat parameter vector, and every output summed in the textbook
//! order
//!
//! ```text
//! y_j = ((b_j + x_0 W_0j) + x_1 W_1j) + … + x_{n−1} W_{n−1,j}     (in f32, no fused multiply-add)
//! ```
//!
//! Host inference (a rollout acting on one robot, a partial model predicting one transition) is
//! a matrix–vector product per layer. Written as a pass over the output row per input, the row
//! goes through memory at every input; here the outputs are taken a block at a time (16, then 8,
//! 4, 2, 1) and each block's partial sums stay in locals — registers — over the whole sum. The
//! order of the additions of each output is the same either way, so the bits are.

/// `y = b + x W` for one input row `x` (`W`: `x.len() × b.len()`, row-major; `y.len() == b.len()`),
/// summed in the order of the module documentation.
///
/// ```
/// // W = [[1, 2], [3, 4]], b = (0.5, -1), x = (1, 10): y = (0.5 + 1 + 30, -1 + 2 + 40).
/// let mut y = [0.0f32; 2];
/// burn_flat::affine_row(&[1.0, 10.0], &[1.0, 2.0, 3.0, 4.0], &[0.5, -1.0], &mut y);
/// assert_eq!(y, [31.5, 41.0]);
/// ```
///
/// # Panics
/// If `w` is shorter than `x.len() · b.len()` or `y` is not as long as `b`.
pub fn affine_row(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let fan_out = b.len();
    assert_eq!(y.len(), fan_out, "y has one value per output");
    assert!(w.len() >= x.len() * fan_out, "W holds fan_in × fan_out weights");
    let mut j0 = 0;
    while fan_out - j0 >= 16 {
        block::<16>(x, w, b, j0, y);
        j0 += 16;
    }
    for width in [8, 4, 2, 1] {
        if fan_out - j0 >= width {
            match width {
                8 => block::<8>(x, w, b, j0, y),
                4 => block::<4>(x, w, b, j0, y),
                2 => block::<2>(x, w, b, j0, y),
                _ => block::<1>(x, w, b, j0, y),
            }
            j0 += width;
        }
    }
}

/// Outputs `j0 .. j0 + W` of [`affine_row`], the `W` partial sums in locals.
fn block<const W: usize>(x: &[f32], w: &[f32], b: &[f32], j0: usize, y: &mut [f32]) {
    let fan_out = b.len();
    let mut acc = [0.0f32; W];
    acc.copy_from_slice(&b[j0..j0 + W]);
    for (k, &xk) in x.iter().enumerate() {
        for (a, &wkj) in acc.iter_mut().zip(&w[k * fan_out + j0..k * fan_out + j0 + W]) {
            *a += xk * wkj;
        }
    }
    y[j0..j0 + W].copy_from_slice(&acc);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked sum is the plain loop `y_j = b_j; y_j += x_k W_kj for k = 0, 1, …` to the bit,
    /// for every output width from 1 to 40 (every combination of block sizes) and inputs whose
    /// products span many binades (so that another order of the additions would round
    /// differently).
    #[test]
    fn blocked_sum_is_the_plain_loop_to_the_bit() {
        let fan_in = 13;
        let x: Vec<f32> = (0..fan_in).map(|k| (k as f32 * 1.7).sin() * 10f32.powi(k as i32 % 5 - 2)).collect();
        for fan_out in 1..=40 {
            let w: Vec<f32> = (0..fan_in * fan_out).map(|i| (i as f32 * 0.37).cos()).collect();
            let b: Vec<f32> = (0..fan_out).map(|j| (j as f32 * 2.1).sin() * 1e-3).collect();
            let mut got = vec![0.0f32; fan_out];
            affine_row(&x, &w, &b, &mut got);
            for j in 0..fan_out {
                let mut want = b[j];
                for k in 0..fan_in {
                    want += x[k] * w[k * fan_out + j];
                }
                assert_eq!(got[j].to_bits(), want.to_bits(), "fan_out {fan_out}, output {j}");
            }
        }
    }
}
