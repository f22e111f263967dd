//! `recognise_while_untrusted`: while the current context is untrusted, a trusted context that
//! explains the stream again takes over (the module documentation of [`super`] states the
//! statistic).

use super::{Detector, Event};
use crate::PartialModel;

impl<M: PartialModel + Clone> Detector<M> {
    /// Recognition while the current context is untrusted (`recognise_while_untrusted`): every
    /// other context whose model is trusted weighs its own likelihood against its `κ`-outlier
    /// density, and the first statistic over `h` (the largest) switches to its context.
    pub(super) fn recognise(&mut self, x: &[f64], y: &[f64], t: u64) -> Event {
        let raw = self.params.params();
        let (kappa, h) = (raw.kappa, self.params.threshold());
        let d = self.dims.len() as f64;
        let c = self.cusum.current;
        let (mut best, mut best_w) = (None, h);
        for k in 0..self.models.len() {
            if k == c || !self.has_samples_to_trust(k) {
                continue;
            }
            let (lk, base_k) = self.log_lik(k, x, y);
            let outlier = self.floor(k, -0.5 * (base_k + d * kappa * kappa));
            self.cusum.ll[k] = lk;
            self.cusum.w[k] = (self.cusum.w[k] + lk - outlier).max(0.0);
            if self.cusum.w[k] > best_w {
                best = Some(k);
                best_w = self.cusum.w[k];
            }
        }
        match best {
            None => Event::Stay,
            Some(k) => {
                let change_at = self.cusum.since_zero[k];
                self.switch_to(k, t, change_at);
                Event::Switched { from: c, to: k, change_at }
            }
        }
    }
}
