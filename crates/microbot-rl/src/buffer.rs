//! Rollout storage and generalised advantage estimation.
//!
//! Transitions are stored per *stream* (one per environment). Each stream is a sequence of
//! segments; a segment ends with a bootstrap value `V_end`: 0 after a termination, `V(s_final)`
//! after a time-limit truncation, `V(s_next)` where the rollout (or a context switch) cuts it.
//! Within a segment
//!
//! ```text
//!     δ_t = r_t + γ V_{t+1} − V_t,       Â_t = δ_t + γ λ Â_{t+1},       R_t = Â_t + V_t,
//! ```
//!
//! with `V_{t+1} = V_end` and `Â_{t+1} = 0` at the segment's last transition.

use serde::{Deserialize, Serialize};

use crate::RlError;

/// Transitions of one stream, flat.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Stream {
    obs: Vec<f32>,
    act: Vec<f32>,
    logp: Vec<f32>,
    value: Vec<f32>,
    reward: Vec<f32>,
    /// `Some(V_end)` where a segment ends after this transition.
    end: Vec<Option<f32>>,
}

/// A PPO rollout: the data of one update.
///
/// ```
/// use microbot_rl::RolloutBuffer;
/// use microbot_rl::buffer::Sample;
/// let mut buf = RolloutBuffer::new(1, 1, 1);
/// buf.push(0, Sample { obs: &[0.0], act: &[0.5], logp: -1.0, value: 0.2, reward: 1.0 });
/// buf.push(0, Sample { obs: &[1.0], act: &[0.1], logp: -1.0, value: 0.4, reward: 1.0 });
/// buf.end_segment(0, 0.0); // terminated
/// let (adv, ret) = buf.advantages(0.5, 1.0).unwrap();
/// // δ_1 = 1 + 0 − 0.4 = 0.6; δ_0 = 1 + 0.5·0.4 − 0.2 = 1.0; Â_0 = 1.0 + 0.5·0.6.
/// assert!((adv[1] - 0.6).abs() < 1e-6 && (adv[0] - 1.3).abs() < 1e-6);
/// assert!((ret[0] - 1.5).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutBuffer {
    obs_dim: usize,
    act_dim: usize,
    streams: Vec<Stream>,
}

/// One transition as the buffer stores it: the (normalised) observation the policy saw, the
/// sampled action, its log-probability, the value estimate and the reward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<'a> {
    /// Observation (what the networks saw).
    pub obs: &'a [f32],
    /// Action.
    pub act: &'a [f32],
    /// Log-probability of the action.
    pub logp: f32,
    /// Value estimate of the observation.
    pub value: f32,
    /// Reward.
    pub reward: f32,
}

impl RolloutBuffer {
    /// An empty buffer with `streams` streams.
    pub fn new(streams: usize, obs_dim: usize, act_dim: usize) -> Self {
        Self { obs_dim, act_dim, streams: vec![Stream::default(); streams] }
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action dimension.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Number of stored transitions.
    pub fn len(&self) -> usize {
        self.streams.iter().map(|s| s.reward.len()).sum()
    }

    /// Whether no transition is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Remove every transition (keeping the allocations).
    pub fn clear(&mut self) {
        for s in &mut self.streams {
            s.obs.clear();
            s.act.clear();
            s.logp.clear();
            s.value.clear();
            s.reward.clear();
            s.end.clear();
        }
    }

    /// Append a transition to `stream`.
    pub fn push(&mut self, stream: usize, sample: Sample<'_>) {
        let Sample { obs, act, logp, value, reward } = sample;
        let s = &mut self.streams[stream];
        s.obs.extend_from_slice(obs);
        s.act.extend_from_slice(act);
        s.logp.push(logp);
        s.value.push(value);
        s.reward.push(reward);
        s.end.push(None);
    }

    /// End the current segment of `stream` with bootstrap value `v_end` (no-op on an empty
    /// stream).
    pub fn end_segment(&mut self, stream: usize, v_end: f32) {
        if let Some(e) = self.streams[stream].end.last_mut() {
            *e = Some(v_end);
        }
    }

    /// Number of transitions stored in `stream`.
    pub fn stream_len(&self, stream: usize) -> usize {
        self.streams[stream].reward.len()
    }

    /// Keep only the first `keep` transitions of `stream` (a no-op if it holds no more). The
    /// kept part ends a segment at the cut, bootstrapped with the stored value estimate of the
    /// first removed transition: that is `V(s_next)` of the last kept one. Used to discard data
    /// that came after a detected change of the environment.
    ///
    /// ```
    /// use microbot_rl::RolloutBuffer;
    /// use microbot_rl::buffer::Sample;
    /// let mut buf = RolloutBuffer::new(1, 1, 1);
    /// for k in 0..4 {
    ///     buf.push(0, Sample { obs: &[k as f32], act: &[0.0], logp: 0.0, value: 10.0 + k as f32, reward: 1.0 });
    /// }
    /// buf.truncate(0, 2);
    /// assert_eq!(buf.stream_len(0), 2);
    /// assert!(buf.is_closed());
    /// let (adv, _) = buf.advantages(1.0, 1.0).unwrap();
    /// // Â_1 = r_1 + V(s_2) − V(s_1) = 1 + 12 − 11, with V(s_2) the stored value of transition 2.
    /// assert!((adv[1] - 2.0).abs() < 1e-6);
    /// ```
    pub fn truncate(&mut self, stream: usize, keep: usize) {
        let (od, ad) = (self.obs_dim, self.act_dim);
        let s = &mut self.streams[stream];
        if keep >= s.reward.len() {
            return;
        }
        let v_cut = s.value[keep];
        s.obs.truncate(keep * od);
        s.act.truncate(keep * ad);
        s.logp.truncate(keep);
        s.value.truncate(keep);
        s.reward.truncate(keep);
        s.end.truncate(keep);
        if let Some(e) = s.end.last_mut() {
            *e = Some(v_cut);
        }
    }

    /// Number of streams.
    pub fn streams(&self) -> usize {
        self.streams.len()
    }

    /// Whether `stream`'s last transition ends a segment (an empty stream counts as closed).
    pub fn is_stream_closed(&self, stream: usize) -> bool {
        self.streams[stream].end.last().is_none_or(|e| e.is_some())
    }

    /// Whether every stream's last transition ends a segment (required before an update).
    pub fn is_closed(&self) -> bool {
        self.streams.iter().all(|s| s.end.last().is_none_or(|e| e.is_some()))
    }

    /// Advantages and returns of every transition, streams concatenated in order.
    pub fn advantages(&self, gamma: f64, lambda: f64) -> Result<(Vec<f32>, Vec<f32>), RlError> {
        if !self.is_closed() {
            return Err(RlError::Buffer("a stream's last segment has no bootstrap value".into()));
        }
        let (g, l) = (gamma as f32, lambda as f32);
        let mut adv = Vec::with_capacity(self.len());
        let mut ret = Vec::with_capacity(self.len());
        for s in &self.streams {
            let n = s.reward.len();
            let mut a = vec![0.0f32; n];
            let (mut next_adv, mut next_v) = (0.0f32, 0.0f32);
            for t in (0..n).rev() {
                if let Some(v_end) = s.end[t] {
                    next_adv = 0.0;
                    next_v = v_end;
                }
                let delta = s.reward[t] + g * next_v - s.value[t];
                next_adv = delta + g * l * next_adv;
                a[t] = next_adv;
                next_v = s.value[t];
            }
            ret.extend(a.iter().zip(&s.value).map(|(a, v)| a + v));
            adv.extend(a);
        }
        Ok((adv, ret))
    }

    /// Observations, actions, log-probabilities and values, streams concatenated.
    pub fn flat(&self) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>) {
        let mut o = vec![];
        let mut a = vec![];
        let mut lp = vec![];
        let mut v = vec![];
        for s in &self.streams {
            o.extend_from_slice(&s.obs);
            a.extend_from_slice(&s.act);
            lp.extend_from_slice(&s.logp);
            v.extend_from_slice(&s.value);
        }
        (o, a, lp, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// GAE against a hand computation over two segments (a truncation bootstrapped with
    /// V(s_final) = 2, then a termination), γ = 0.9, λ = 0.8.
    #[test]
    fn gae_matches_hand_computation() {
        let mut b = RolloutBuffer::new(1, 1, 1);
        let (r, v) = ([1.0f32, 0.0, 2.0, -1.0], [0.5f32, 1.0, 0.2, 0.3]);
        for t in 0..4 {
            b.push(0, Sample { obs: &[0.0], act: &[0.0], logp: 0.0, value: v[t], reward: r[t] });
            if t == 1 {
                b.end_segment(0, 2.0);
            }
        }
        b.end_segment(0, 0.0);
        let (adv, ret) = b.advantages(0.9, 0.8).unwrap();
        let d1 = 0.0 + 0.9 * 2.0 - 1.0; // 0.8
        let d0 = 1.0 + 0.9 * 1.0 - 0.5; // 1.4
        let d3 = -1.0 + 0.0 - 0.3; // -1.3
        let d2 = 2.0 + 0.9 * 0.3 - 0.2; // 2.07
        let want = [d0 + 0.72 * d1, d1, d2 + 0.72 * d3, d3];
        for t in 0..4 {
            approx::assert_abs_diff_eq!(adv[t], want[t], epsilon = 1e-6);
            approx::assert_abs_diff_eq!(ret[t], want[t] + v[t], epsilon = 1e-6);
        }
    }

    /// An open segment is an error, not a silent zero bootstrap.
    #[test]
    fn open_segment_is_rejected() {
        let mut b = RolloutBuffer::new(2, 1, 1);
        b.push(1, Sample { obs: &[0.0], act: &[0.0], logp: 0.0, value: 0.0, reward: 1.0 });
        assert!(b.advantages(0.99, 0.95).is_err());
    }

    /// A random rollout of one stream: segments of (reward, value) pairs, each closed with its
    /// bootstrap value.
    type Segments = Vec<(Vec<(f32, f32)>, f32)>;

    fn segments() -> impl Strategy<Value = Segments> {
        let step = (-10.0f32..10.0, -10.0f32..10.0);
        prop::collection::vec((prop::collection::vec(step, 1..12), -10.0f32..10.0), 1..5)
    }

    fn filled(segs: &Segments) -> RolloutBuffer {
        let mut b = RolloutBuffer::new(1, 1, 1);
        for (steps, v_end) in segs {
            for &(reward, value) in steps {
                b.push(0, Sample { obs: &[0.0], act: &[0.0], logp: 0.0, value, reward });
            }
            b.end_segment(0, *v_end);
        }
        b
    }

    use proptest::prelude::*;

    proptest! {
        /// λ = 1: the return of every transition is the discounted sum of its segment's rewards
        /// from it on plus γⁿ V_end — Monte Carlo, whatever the value estimates.
        #[test]
        fn with_lambda_one_returns_are_monte_carlo(segs in segments(), gamma in 0.0f64..1.0) {
            let (_, ret) = filled(&segs).advantages(gamma, 1.0).unwrap();
            let mut t = 0;
            for (steps, v_end) in &segs {
                for i in 0..steps.len() {
                    let tail = steps[i..].iter().enumerate().map(|(k, (r, _))| gamma.powi(k as i32) * *r as f64);
                    let mc = tail.sum::<f64>() + gamma.powi((steps.len() - i) as i32) * *v_end as f64;
                    prop_assert!((ret[t] as f64 - mc).abs() <= 1e-3 * (1.0 + mc.abs()), "t {t}: {} vs {mc}", ret[t]);
                    t += 1;
                }
            }
        }

        /// λ = 0: every advantage is the one-step TD error δ_t = r_t + γ V_{t+1} − V_t, with
        /// V_{t+1} the segment's bootstrap value at its last transition.
        #[test]
        fn with_lambda_zero_advantages_are_td_errors(segs in segments(), gamma in 0.0f64..1.0) {
            let (adv, _) = filled(&segs).advantages(gamma, 0.0).unwrap();
            let mut t = 0;
            for (steps, v_end) in &segs {
                for i in 0..steps.len() {
                    let next = steps.get(i + 1).map_or(*v_end, |s| s.1) as f64;
                    let delta = steps[i].0 as f64 + gamma * next - steps[i].1 as f64;
                    prop_assert!((adv[t] as f64 - delta).abs() <= 1e-4 * (1.0 + delta.abs()));
                    t += 1;
                }
            }
        }

        /// Segments do not leak: changing one segment's rewards and bootstrap changes no other
        /// segment's advantages, and returns are always advantages plus values.
        #[test]
        fn segments_are_independent(
            segs in segments(),
            gamma in 0.0f64..1.0,
            lambda in 0.0f64..1.0,
            which in any::<prop::sample::Index>(),
            shift in -5.0f32..5.0,
        ) {
            let (adv, ret) = filled(&segs).advantages(gamma, lambda).unwrap();
            let k = which.index(segs.len());
            let mut other = segs.clone();
            other[k].0.iter_mut().for_each(|s| s.0 += shift);
            other[k].1 += shift;
            let (adv2, _) = filled(&other).advantages(gamma, lambda).unwrap();
            let mut t = 0;
            for (j, (steps, _)) in segs.iter().enumerate() {
                for _ in steps {
                    if j != k {
                        prop_assert_eq!(adv[t], adv2[t], "segment {} moved with segment {}", j, k);
                    }
                    t += 1;
                }
            }
            let values = segs.iter().flat_map(|(s, _)| s.iter().map(|p| p.1));
            for ((a, r), v) in adv.iter().zip(&ret).zip(values) {
                prop_assert_eq!(*r, a + v);
            }
        }
    }
}
