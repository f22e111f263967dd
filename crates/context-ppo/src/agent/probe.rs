//! Rule 6, beyond MBCD: a probe of the known policies at a new context
//! ([`SwitchingParams::probe_steps`](crate::SwitchingParams::probe_steps)). When the detector
//! creates context `c` while `c ≥ 2` contexts exist, the policies of contexts `0..c` act in turn
//! for `n` steps each with their mean actions; the reward each earns in its turn is summed, and
//! the new context's learner starts as a copy of the one that earned most (the first of equals),
//! reseeded with the new context's sampling stream. Probe steps train no learner.

use super::{ContextualPpo, context_learner_seed};

/// A probe in progress: at the created context `context`, the policies of contexts
/// `0..context` act in turn, `at` now, with `left` steps to go; `earned[k]` is the reward
/// context `k`'s policy earned in its turn.
#[derive(Debug, Clone)]
pub(super) struct Probe {
    pub(super) context: usize,
    pub(super) earned: Vec<f64>,
    pub(super) at: usize,
    pub(super) left: usize,
}

impl<M> ContextualPpo<M> {
    /// The context whose policy a probe is trying now, if one runs
    /// ([`SwitchingParams::probe_steps`](crate::SwitchingParams::probe_steps)).
    ///
    /// ```
    /// use context_detect::FixedGaussian;
    /// use context_ppo::{ContextualPpo, SwitchingParams};
    /// use microbot_rl::PpoParams;
    /// let ppo = PpoParams::default().check().unwrap();
    /// let probes = SwitchingParams { probe_steps: 50, ..SwitchingParams::default() }.check().unwrap();
    /// let agent: ContextualPpo<FixedGaussian> = ContextualPpo::new(ppo, 1, 1, None, probes, 7).unwrap();
    /// assert_eq!(agent.probing(), None, "a probe starts only when a detector creates a context");
    /// ```
    pub fn probing(&self) -> Option<usize> {
        self.probe.as_ref().map(|p| p.at)
    }

    /// Start the probe of the known policies at the created context `id`, if probes are on
    /// and there is more than one policy to try.
    pub(super) fn start_probe(&mut self, id: usize) {
        let steps = self.params.params().probe_steps;
        if steps > 0 && id >= 2 {
            self.probe = Some(Probe { context: id, earned: vec![0.0; id], at: 0, left: steps });
        }
    }

    /// Credit `reward` to the policy on trial; after the last turn, start the probed context's
    /// learner as a copy of the policy that earned most (the first of equals), with the
    /// context's own sampling stream.
    pub(super) fn advance_probe(&mut self, reward: f32) {
        let steps = self.params.params().probe_steps;
        let Some(p) = &mut self.probe else { return };
        p.earned[p.at] += reward as f64;
        p.left -= 1;
        if p.left > 0 {
            return;
        }
        p.at += 1;
        p.left = steps;
        if p.at < p.earned.len() {
            return;
        }
        let context = p.context;
        let best = (0..p.earned.len()).fold(0, |b, k| if p.earned[k] > p.earned[b] { k } else { b });
        self.probe = None;
        let mut learner = self.learners[best].clone();
        learner.reseed(context_learner_seed(self.seed, context));
        self.learners[context] = learner;
        self.buffers[context].clear();
        self.buffer_steps[context].clear();
    }
}
