//! A gated recurrent unit (Cho et al. 2014, in PyTorch's form) whose parameters live in the flat
//! vector `θ`, with its forward pass and its backward pass through time written out.
//!
//! For an input `x` (`d` values) and the previous hidden state `h` (`H` values), with
//! `a = x W_x + b_x` and `c = h W_h + b_h` (each `3H` wide, in the blocks `r | z | n`):
//!
//! ```text
//! r  = σ(a_r + c_r),      z = σ(a_z + c_z),      n = tanh(a_n + r ⊙ c_n),
//! h′ = (1 − z) ⊙ n + z ⊙ h.
//! ```
//!
//! At an episode's first step the previous state is forgotten: `h ← m h` with the mask `m = 0`
//! there and 1 elsewhere. Back through time, with `g = ∂L/∂h′` (the loss's own gradient at this
//! step plus what flows back from the next step):
//!
//! ```text
//! ∂n = g ⊙ (1 − z),          ∂z = g ⊙ (h − n),
//! ∂â_n = ∂n ⊙ (1 − n²),      ∂â_r = ∂n ⊙ (1 − n²) ⊙ c_n ⊙ r (1 − r),     ∂â_z = ∂z ⊙ z (1 − z),
//! ∂a = (∂â_r, ∂â_z, ∂â_n),   ∂c = (∂â_r, ∂â_z, ∂â_n ⊙ r),
//! ∂W_x += xᵀ ∂a,  ∂b_x += Σ ∂a,  ∂W_h += hᵀ ∂c,  ∂b_h += Σ ∂c,
//! ∂L/∂h (the previous step's g, before its mask) = m (g ⊙ z + ∂c W_hᵀ).
//! ```
//!
//! The input products `x W_x` of a whole sequence are one matrix product, and so are their
//! gradients; only `h W_h` runs step by step. The hidden state a sequence starts from is a
//! constant (truncated back-propagation through time: no gradient flows into it).

use rand::RngExt;
use rand_pcg::Pcg64;

use crate::host::{add_row_sums, gemm, gemm_nt, gemm_tn};

/// Where one GRU's parameters sit in `θ`: `W_x` (`d × 3H`), `W_h` (`H × 3H`), `b_x`, `b_h`
/// (`3H` each), in that order from `start`.
///
/// ```
/// use microbot_rl::recurrent::Gru;
/// let gru = Gru::new(3, 4, 10);
/// assert_eq!(gru.len(), 3 * 12 + 4 * 12 + 12 + 12);
/// assert_eq!(gru.end(), 10 + gru.len());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gru {
    input: usize,
    hidden: usize,
    start: usize,
}

/// What a forward pass over a sequence keeps for its backward pass (time-major: step `t`, row
/// `b`). [`Gru::forward_seq`] fills it; its buffers are reused from call to call.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GruTrace {
    steps: usize,
    rows: usize,
    /// The masked previous state `m h` of every step, `T × B × H`.
    h_in: Vec<f32>,
    r: Vec<f32>,
    z: Vec<f32>,
    n: Vec<f32>,
    /// `c_n = h W_hn + b_hn` (before the reset gate).
    c_n: Vec<f32>,
    /// The new states `h′`, `T × B × H`: the sequence's output.
    pub out: Vec<f32>,
}

/// A batch of sequences, time-major: `x` is `T × B × d` (step `t` of sequence `b` is row
/// `t · B + b`) and `starts` `T × B` (an episode's first step: the state is forgotten there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sequences<'a> {
    /// Inputs, `steps × rows × d`.
    pub x: &'a [f32],
    /// Episode starts, `steps × rows`.
    pub starts: &'a [bool],
    /// `T`.
    pub steps: usize,
    /// `B`.
    pub rows: usize,
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

impl Gru {
    /// A GRU from `input` values to `hidden` units whose parameters start at `start` in `θ`.
    pub fn new(input: usize, hidden: usize, start: usize) -> Self {
        Self { input, hidden, start }
    }

    /// Number of parameters: `3H (d + H + 2)`.
    pub fn len(&self) -> usize {
        3 * self.hidden * (self.input + self.hidden + 2)
    }

    /// Whether the unit has no parameters (never, for `H ≥ 1`).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// First index after this unit's parameters.
    pub fn end(&self) -> usize {
        self.start + self.len()
    }

    /// Hidden units `H`.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// Input dimension `d`.
    pub fn input(&self) -> usize {
        self.input
    }

    /// Offsets of `W_x`, `W_h`, `b_x`, `b_h` in `θ`.
    pub(crate) fn offsets(&self) -> [usize; 4] {
        let g = 3 * self.hidden;
        let wx = self.start;
        let wh = wx + self.input * g;
        let bx = wh + self.hidden * g;
        [wx, wh, bx, bx + g]
    }

    /// PyTorch's initialisation: every weight and bias uniform in `[−1/√H, 1/√H]`.
    pub fn init(&self, theta: &mut [f32], rng: &mut Pcg64) {
        let k = 1.0 / (self.hidden as f32).sqrt();
        for v in &mut theta[self.start..self.end()] {
            *v = rng.random_range(-k..k);
        }
    }

    /// One step for `rows` rows: `h ← GRU(x, m h)` in place (`x` `rows × d`, `h` `rows × H`),
    /// with `m = 0` on the rows where `starts` is true. `scratch` is reused.
    ///
    /// ```
    /// use microbot_rl::recurrent::Gru;
    /// use rand::SeedableRng;
    /// let gru = Gru::new(2, 3, 0);
    /// let mut theta = vec![0.0f32; gru.len()];
    /// gru.init(&mut theta, &mut rand_pcg::Pcg64::seed_from_u64(0));
    /// let (mut h, mut scratch) = (vec![0.0f32; 3], vec![]);
    /// gru.step(&theta, &[1.0, -1.0], &mut h, &[true], 1, &mut scratch);
    /// let once = h.clone();
    /// gru.step(&theta, &[1.0, -1.0], &mut h, &[true], 1, &mut scratch);
    /// assert_eq!(h, once, "an episode's first step forgets the state");
    /// ```
    pub fn step(&self, theta: &[f32], x: &[f32], h: &mut [f32], starts: &[bool], rows: usize, scratch: &mut Vec<f32>) {
        let (d, hd, g) = (self.input, self.hidden, 3 * self.hidden);
        let [wx, wh, bx, bh] = self.offsets();
        for (row, &s) in h.chunks_exact_mut(hd).zip(starts) {
            if s {
                row.fill(0.0);
            }
        }
        scratch.clear();
        scratch.resize(2 * rows * g, 0.0);
        let (a, c) = scratch.split_at_mut(rows * g);
        for i in 0..rows {
            a[i * g..(i + 1) * g].copy_from_slice(&theta[bx..bx + g]);
            c[i * g..(i + 1) * g].copy_from_slice(&theta[bh..bh + g]);
        }
        gemm(x, &theta[wx..wx + d * g], a, rows, d, g);
        gemm(h, &theta[wh..wh + hd * g], c, rows, hd, g);
        for i in 0..rows {
            let (ai, ci) = (&a[i * g..(i + 1) * g], &c[i * g..(i + 1) * g]);
            for j in 0..hd {
                let r = sigmoid(ai[j] + ci[j]);
                let z = sigmoid(ai[hd + j] + ci[hd + j]);
                let n = (ai[2 * hd + j] + r * ci[2 * hd + j]).tanh();
                let hij = &mut h[i * hd + j];
                *hij = (1.0 - z) * n + z * *hij;
            }
        }
    }

    /// Forward over sequences `seq` from the states `h0` (`rows × H`); the outputs are
    /// `trace.out`.
    pub fn forward_seq(&self, theta: &[f32], seq: Sequences<'_>, h0: &[f32], trace: &mut GruTrace) {
        let Sequences { x, starts, steps, rows } = seq;
        let (d, hd, g) = (self.input, self.hidden, 3 * self.hidden);
        let [wx, wh, bx, bh] = self.offsets();
        let (tb, tbh) = (steps * rows, steps * rows * hd);
        trace.steps = steps;
        trace.rows = rows;
        for v in [&mut trace.h_in, &mut trace.r, &mut trace.z, &mut trace.n, &mut trace.c_n, &mut trace.out] {
            v.clear();
            v.resize(tbh, 0.0);
        }
        // a = x W_x + b_x for every step at once.
        let mut a = vec![0.0f32; tb * g];
        for row in a.chunks_exact_mut(g) {
            row.copy_from_slice(&theta[bx..bx + g]);
        }
        gemm(x, &theta[wx..wx + d * g], &mut a, tb, d, g);
        let mut c = vec![0.0f32; rows * g];
        let mut prev = h0.to_vec();
        for t in 0..steps {
            let span = t * rows * hd..(t + 1) * rows * hd;
            let h_in = &mut trace.h_in[span.clone()];
            h_in.copy_from_slice(&prev);
            for (row, &s) in h_in.chunks_exact_mut(hd).zip(&starts[t * rows..(t + 1) * rows]) {
                if s {
                    row.fill(0.0);
                }
            }
            for row in c.chunks_exact_mut(g) {
                row.copy_from_slice(&theta[bh..bh + g]);
            }
            gemm(h_in, &theta[wh..wh + hd * g], &mut c, rows, hd, g);
            for i in 0..rows {
                let ai = &a[(t * rows + i) * g..(t * rows + i + 1) * g];
                let ci = &c[i * g..(i + 1) * g];
                for j in 0..hd {
                    let k = (t * rows + i) * hd + j;
                    let r = sigmoid(ai[j] + ci[j]);
                    let z = sigmoid(ai[hd + j] + ci[hd + j]);
                    let n = (ai[2 * hd + j] + r * ci[2 * hd + j]).tanh();
                    trace.r[k] = r;
                    trace.z[k] = z;
                    trace.n[k] = n;
                    trace.c_n[k] = ci[2 * hd + j];
                    trace.out[k] = (1.0 - z) * n + z * trace.h_in[k];
                }
            }
            prev.copy_from_slice(&trace.out[span]);
        }
    }

    /// Back through time: `d_out` (`T × B × H`) is `∂L/∂h′` of every step from the loss alone;
    /// adds `∂L/∂θ` of this unit into `grad` (laid out as `θ`). The equations are in the module
    /// docs; `seq` is the forward pass's.
    pub fn backward_seq(&self, theta: &[f32], seq: Sequences<'_>, trace: &GruTrace, d_out: &[f32], grad: &mut [f32]) {
        let Sequences { x, starts, .. } = seq;
        let (d, hd, g) = (self.input, self.hidden, 3 * self.hidden);
        let [wx, wh, bx, bh] = self.offsets();
        let (steps, rows) = (trace.steps, trace.rows);
        let tb = steps * rows;
        let mut da = vec![0.0f32; tb * g];
        let mut dc = vec![0.0f32; rows * g];
        let mut carry = vec![0.0f32; rows * hd]; // ∂L/∂h′ flowing back from step t + 1
        let mut dh = vec![0.0f32; rows * hd];
        for t in (0..steps).rev() {
            for i in 0..rows {
                for j in 0..hd {
                    let k = (t * rows + i) * hd + j;
                    let gk = d_out[k] + carry[i * hd + j];
                    let (r, z, n, cn, h) = (trace.r[k], trace.z[k], trace.n[k], trace.c_n[k], trace.h_in[k]);
                    let dan = gk * (1.0 - z) * (1.0 - n * n);
                    let dar = dan * cn * r * (1.0 - r);
                    let daz = gk * (h - n) * z * (1.0 - z);
                    let at = (t * rows + i) * g;
                    da[at + j] = dar;
                    da[at + hd + j] = daz;
                    da[at + 2 * hd + j] = dan;
                    dc[i * g + j] = dar;
                    dc[i * g + hd + j] = daz;
                    dc[i * g + 2 * hd + j] = dan * r;
                    dh[i * hd + j] = gk * z;
                }
            }
            let h_in = &trace.h_in[t * rows * hd..(t + 1) * rows * hd];
            gemm_tn(h_in, &dc, &mut grad[wh..wh + hd * g], rows, hd, g);
            add_row_sums(&dc, &mut grad[bh..bh + g], rows, g);
            gemm_nt(&dc, &theta[wh..wh + hd * g], &mut dh, rows, hd, g);
            for (i, &s) in starts[t * rows..(t + 1) * rows].iter().enumerate() {
                if s {
                    dh[i * hd..(i + 1) * hd].fill(0.0);
                }
            }
            std::mem::swap(&mut carry, &mut dh);
        }
        gemm_tn(x, &da, &mut grad[wx..wx + d * g], tb, d, g);
        add_row_sums(&da, &mut grad[bx..bx + g], tb, g);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;

    /// `L = Σ_t Σ_i Σ_j w_tij h′_tij` with fixed weights `w`.
    fn loss(gru: &Gru, theta: &[f32], seq: Sequences<'_>, h0: &[f32], w: &[f32]) -> f64 {
        let mut trace = GruTrace::default();
        gru.forward_seq(theta, seq, h0, &mut trace);
        trace.out.iter().zip(w).map(|(h, w)| *h as f64 * *w as f64).sum()
    }

    fn wave(n: usize, s: f32) -> Vec<f32> {
        (0..n).map(|i| ((i as f32 + 1.0) * s).sin()).collect()
    }

    /// The written-out backward pass through time is the derivative: every parameter's
    /// gradient of a weighted sum of the outputs of a 3-row, 5-step sequence with episode starts
    /// inside it agrees with central finite differences.
    #[test]
    fn the_backward_pass_through_time_is_the_finite_difference_gradient() {
        let (d, hd, t, b) = (2, 3, 5, 3);
        let gru = Gru::new(d, hd, 0);
        let mut theta = vec![0.0f32; gru.len()];
        gru.init(&mut theta, &mut Pcg64::seed_from_u64(3));
        theta.iter_mut().for_each(|v| *v *= 2.0); // gates away from ½: a harder check
        let x = wave(t * b * d, 0.7);
        let h0 = wave(b * hd, 1.3);
        let starts: Vec<bool> = (0..t * b).map(|k| k == 4 || k == 9).collect();
        let w = wave(t * b * hd, 2.1);
        let seq = Sequences { x: &x, starts: &starts, steps: t, rows: b };
        let mut trace = GruTrace::default();
        gru.forward_seq(&theta, seq, &h0, &mut trace);
        let mut grad = vec![0.0f32; gru.len()];
        gru.backward_seq(&theta, seq, &trace, &w, &mut grad);
        let eps = 1e-2f32;
        for p in 0..gru.len() {
            let mut tp = theta.clone();
            tp[p] += eps;
            let up = loss(&gru, &tp, seq, &h0, &w);
            tp[p] -= 2.0 * eps;
            let down = loss(&gru, &tp, seq, &h0, &w);
            let fd = (up - down) / (2.0 * eps as f64);
            approx::assert_abs_diff_eq!(grad[p] as f64, fd, epsilon = 2e-3 + 2e-3 * fd.abs());
        }
        assert!(grad.iter().filter(|g| g.abs() > 1e-3).count() > gru.len() / 2);
    }

    /// Stepping one step at a time is the sequence's forward pass, to the bit.
    #[test]
    fn steps_one_at_a_time_are_the_sequence_forward_pass() {
        let (d, hd, t, b) = (3, 5, 6, 2);
        let gru = Gru::new(d, hd, 4);
        let mut theta = vec![0.0f32; gru.end()];
        gru.init(&mut theta, &mut Pcg64::seed_from_u64(8));
        let x = wave(t * b * d, 0.3);
        let h0 = wave(b * hd, 0.9);
        let starts: Vec<bool> = (0..t * b).map(|k| k == 7).collect();
        let mut trace = GruTrace::default();
        gru.forward_seq(&theta, Sequences { x: &x, starts: &starts, steps: t, rows: b }, &h0, &mut trace);
        let (mut h, mut scratch) = (h0.clone(), vec![]);
        for s in 0..t {
            gru.step(&theta, &x[s * b * d..(s + 1) * b * d], &mut h, &starts[s * b..(s + 1) * b], b, &mut scratch);
            assert_eq!(h, trace.out[s * b * hd..(s + 1) * b * hd]);
        }
    }

    proptest! {
        /// An episode start erases the past: after a start, the states are those of a
        /// sequence that begins there from zero, whatever came before.
        #[test]
        fn an_episode_start_erases_the_past(cut in 1usize..6, scale in 0.1f32..3.0) {
            let (d, hd, t, b) = (2, 4, 6, 1);
            let gru = Gru::new(d, hd, 0);
            let mut theta = vec![0.0f32; gru.len()];
            gru.init(&mut theta, &mut Pcg64::seed_from_u64(1));
            let x: Vec<f32> = wave(t * d, 0.5).iter().map(|v| v * scale).collect();
            let starts: Vec<bool> = (0..t).map(|k| k == cut).collect();
            let mut full = GruTrace::default();
            gru.forward_seq(&theta, Sequences { x: &x, starts: &starts, steps: t, rows: b }, &wave(hd, scale), &mut full);
            let mut tail = GruTrace::default();
            let rest = vec![false; t - cut];
            gru.forward_seq(&theta, Sequences { x: &x[cut * d..], starts: &rest, steps: t - cut, rows: b }, &vec![0.0; hd], &mut tail);
            prop_assert_eq!(&full.out[cut * hd..], &tail.out[..]);
        }
    }
}
