//! Rule 6, beyond MBCD: a probe of the known policies at a new context
//! ([`SwitchingParams::probe_steps`](crate::SwitchingParams::probe_steps)). When the detector
//! creates context `c` while `c ≥ 2` contexts exist, the policies of contexts `0..c` act in turn
//! for `n` steps each with their mean actions; the reward each earns in its turn is summed, and
//! the new context's learner starts as a copy of the one that earned most (the first of equals),
//! reseeded with the new context's sampling stream. Probe steps train no learner, and a probe
//! runs to its end: the detector's events during it move the detector, which decides the acting
//! context after it, not the turns. With
//! [`SwitchingParams::probe_untrusted`](crate::SwitchingParams::probe_untrusted), a switch to a
//! known context whose model is untrusted is probed too — once — every context a candidate (its
//! own policy included: it stays if it earns most).

use super::{ContextualPpo, context_learner_seed};

/// A probe in progress: at the context `context`, the policies of `candidates` act in turn,
/// `at` (an index into them) now, with `left` steps to go; `earned[i]` is the reward candidate
/// `i`'s policy earned in its turn.
#[derive(Debug, Clone)]
pub(super) struct Probe {
    pub(super) context: usize,
    pub(super) candidates: Vec<usize>,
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
        self.probe.as_ref().map(|p| p.candidates[p.at])
    }

    /// Start a probe at `context` of the policies of `candidates`, if probes are on and there is
    /// more than one policy to try.
    pub(super) fn start_probe(&mut self, context: usize, candidates: Vec<usize>) {
        let steps = self.params.params().probe_steps;
        if steps > 0 && candidates.len() >= 2 {
            self.probed[context] = true;
            let earned = vec![0.0; candidates.len()];
            self.probe = Some(Probe { context, candidates, earned, at: 0, left: steps });
        }
    }

    /// Credit `reward` to the policy on trial; after the last turn, make the probed context's
    /// learner a copy of the policy that earned most (the first of equals), with the context's
    /// own sampling stream (unchanged if it is the context's own).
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
        let best = p.candidates[best];
        self.probe = None;
        if best != context {
            let mut learner = self.learners[best].clone();
            learner.reseed(context_learner_seed(self.seed, context));
            self.learners[context] = learner;
            // What the context stored was taken by the policy it no longer has.
            self.buffers[context].clear();
            self.buffer_steps[context].clear();
        }
    }
}
