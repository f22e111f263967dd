//! The memory kinds' running reward scale (`training.reward_scale_horizon`): they learn from
//!
//! ```text
//! r̃_t = r_t / √(m_t + ε),    m_t = m_{t−1} + (r_t² − m_{t−1}) / min(t, H),    ε = 10⁻²⁰,
//! ```
//!
//! the reward over its running root mean square: the plain mean over the first `H` steps, then an
//! exponential average over about `H` steps. No medium label enters it. The media's rewards
//! differ 26-fold (a swim's ≈ 10⁻³ per step against a crawl's ≈ 0.03), so one value head fits the
//! crawl's returns and hardly sees the swim's; with `H` shorter than a medium's stay the scale
//! follows each medium, and the learner sees both at order one. Only what the learner learns from
//! is scaled: the policy's window of past steps keeps the raw reward, which is how it tells the
//! media apart. The scale is not saved with an agent: a loaded agent that learns starts a new one.

/// The running scale of one stream of rewards (module docs).
///
/// ```
/// use experiments::agent::RewardScale;
/// let mut s = RewardScale::new(100);
/// for _ in 0..200 {
///     s.scale(0.001);
/// }
/// assert!((s.scale(0.001) - 1.0).abs() < 1e-5, "a steady reward is scaled to 1");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardScale {
    horizon: u64,
    seen: u64,
    mean_square: f64,
}

impl RewardScale {
    /// A scale averaging over about `horizon` steps (at least 1).
    pub fn new(horizon: u64) -> Self {
        Self { horizon: horizon.max(1), seen: 0, mean_square: 0.0 }
    }

    /// Take reward `r` into the running mean square and return it scaled.
    pub fn scale(&mut self, r: f32) -> f32 {
        self.seen += 1;
        let r = r as f64;
        self.mean_square += (r * r - self.mean_square) / self.seen.min(self.horizon) as f64;
        (r / (self.mean_square + 1e-20).sqrt()) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// After a medium's rewards jump 26-fold, the scaled rewards come back to order one within a
    /// few horizons; a scale with a horizon longer than the stay does not.
    #[test]
    fn the_scale_follows_a_change_of_medium_within_a_few_horizons() {
        let mut short = RewardScale::new(1000);
        let mut long = RewardScale::new(1_000_000);
        for _ in 0..10_000 {
            short.scale(0.001);
            long.scale(0.001);
        }
        let (mut s, mut l) = (0.0, 0.0);
        for _ in 0..5000 {
            s = short.scale(0.026);
            l = long.scale(0.026);
        }
        assert!((s - 1.0).abs() < 0.01, "{s}");
        assert!(l > 1.5, "the long horizon still scales the crawl by the swim's mean: {l}");
    }

    proptest! {
        /// The scaled stream does not depend on the rewards' unit: rewards multiplied by `c` give
        /// the same scaled rewards (to float rounding).
        #[test]
        fn the_scale_is_unit_free(c in 1e-3f32..1e3, seed in 0u32..100) {
            let (mut a, mut b) = (RewardScale::new(50), RewardScale::new(50));
            for k in 0..300 {
                let r = ((k as f32 + seed as f32) * 0.37).sin() * 0.01;
                let (x, y) = (a.scale(r), b.scale(c * r));
                prop_assert!((x - y).abs() <= 1e-3 * (1.0 + x.abs()));
            }
        }
    }
}
