//! A policy that remembers: the observation of each environment extended with its last `k`
//! steps.
//!
//! A memoryless policy `π(a | s_t)` cannot tell apart two worlds that give the same observation
//! but answer an action differently. The cheapest memory, and what a practitioner reaches for
//! before a recurrent network, is a window of the recent past in the input (frame stacking, as
//! DQN stacks frames; with actions and rewards, as RL² and meta-RL baselines feed them):
//!
//! ```text
//!   õ_t = (o_t, f_{t−1}, f_{t−2}, …, f_{t−k})
//! ```
//!
//! where `f_s` is what the caller records of step `s` (for a robot: the shape before it, the
//! rates applied and the reward). [`History`] holds that window for each of `n` environments,
//! newest first, with zeros where there is no past yet — at the first step of an episode the
//! window is empty and reads as zeros, and it fills one step at a time; [`History::clear`]
//! empties it again, [`History::push`] records a step. It knows nothing of what the features
//! mean: scaling them is the caller's choice (a window of tiny rewards next to unit-size
//! observations is as hard for a network to read as any badly scaled input).
//!
//! Pushing is a copy inside a fixed buffer, and [`History::extend`] writes into a slice the
//! caller owns: nothing allocates after [`History::new`].

/// The last `steps` feature vectors of each of `rows` environments (see the module
/// documentation).
///
/// ```
/// use microbot_rl::History;
/// let mut h = History::new(1, 2, 2); // one environment, 2 steps of 2 features
/// assert_eq!(h.obs_dim(3), 3 + 4);
/// let mut out = vec![0.0f32; 7];
/// h.extend(&[1.0, 2.0, 3.0], &mut out);
/// assert_eq!(out, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0], "no past: zeros");
/// h.push(0, &[0.1, 0.2]);
/// h.push(0, &[0.3, 0.4]);
/// h.extend(&[1.0, 2.0, 3.0], &mut out);
/// assert_eq!(out, [1.0, 2.0, 3.0, 0.3, 0.4, 0.1, 0.2], "newest first");
/// h.clear(0);
/// h.extend(&[1.0, 2.0, 3.0], &mut out);
/// assert_eq!(&out[3..], [0.0; 4]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    rows: usize,
    steps: usize,
    width: usize,
    /// `rows × steps × width`, each row's steps newest first.
    data: Vec<f32>,
}

impl History {
    /// An empty window of `steps` steps of `width` features for each of `rows` environments.
    pub fn new(rows: usize, steps: usize, width: usize) -> Self {
        Self { rows, steps, width, data: vec![0.0; rows * steps * width] }
    }

    /// Environments.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Steps remembered (`k`).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Features of one step.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The extended observation's length for an observation of `obs_dim` values:
    /// `obs_dim + steps · width`.
    pub fn obs_dim(&self, obs_dim: usize) -> usize {
        obs_dim + self.steps * self.width
    }

    /// Record step features `f` of environment `row` as its newest; the oldest is forgotten.
    ///
    /// # Panics
    /// If `f` does not hold `width` values or `row` is out of range.
    pub fn push(&mut self, row: usize, f: &[f32]) {
        assert_eq!(f.len(), self.width, "a step's features");
        if self.steps == 0 {
            return;
        }
        let len = self.steps * self.width;
        let r = &mut self.data[row * len..(row + 1) * len];
        r.copy_within(..len - self.width, self.width);
        r[..self.width].copy_from_slice(f);
    }

    /// Forget environment `row`'s past (an episode starts).
    pub fn clear(&mut self, row: usize) {
        let len = self.steps * self.width;
        self.data[row * len..(row + 1) * len].fill(0.0);
    }

    /// Forget every environment's past.
    pub fn clear_all(&mut self) {
        self.data.fill(0.0);
    }

    /// Write the extended observations of all rows into `out` (`rows × obs_dim(d)` values),
    /// from `obs` (`rows × d`): each row's observation, then its window, newest first.
    ///
    /// # Panics
    /// If `obs` is not `rows × d` for some `d` or `out` is not `rows × obs_dim(d)`.
    pub fn extend(&self, obs: &[f32], out: &mut [f32]) {
        assert_eq!(obs.len() % self.rows.max(1), 0, "rows of observations");
        let d = obs.len() / self.rows.max(1);
        let len = self.steps * self.width;
        assert_eq!(out.len(), self.rows * (d + len), "rows of extended observations");
        for row in 0..self.rows {
            let o = &mut out[row * (d + len)..(row + 1) * (d + len)];
            o[..d].copy_from_slice(&obs[row * d..(row + 1) * d]);
            o[d..].copy_from_slice(&self.data[row * len..(row + 1) * len]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// After any sequence of pushes, the window holds the last `steps` of them, newest
        /// first, and zeros for steps never pushed; rows do not see each other's pushes.
        #[test]
        fn the_window_is_the_last_pushes_newest_first(
            steps in 0usize..5, width in 1usize..4, pushes in proptest::collection::vec(-10.0f32..10.0, 0..12)
        ) {
            let mut h = History::new(2, steps, width);
            for (i, &v) in pushes.iter().enumerate() {
                h.push(0, &vec![v + i as f32; width]);
            }
            let obs = [7.0f32, 8.0];
            let mut out = vec![f32::NAN; 2 * h.obs_dim(1)];
            h.extend(&obs, &mut out);
            let d = h.obs_dim(1);
            prop_assert_eq!(out[0], 7.0);
            prop_assert_eq!(out[d], 8.0);
            for s in 0..steps {
                let want = pushes.len().checked_sub(s + 1).map_or(0.0, |i| pushes[i] + i as f32);
                for w in 0..width {
                    prop_assert_eq!(out[1 + s * width + w], want);
                    prop_assert_eq!(out[d + 1 + s * width + w], 0.0, "row 1 was never pushed");
                }
            }
        }
    }
}
