//! The detector's buffers of transitions: those held back from the current model while the
//! evidence against it grows (`hold_while_suspect`), and the recent ones an old model forgets on
//! a switch.

use super::Detector;
use crate::PartialModel;

impl<M: PartialModel + Clone> Detector<M> {
    /// Hold a transition back from the current model while the evidence against it grows; a
    /// full buffer commits its oldest.
    pub(super) fn hold(&mut self, x: &[f64], y: &[f64]) {
        let cap = self.params.params().forget_on_switch;
        if cap == 0 {
            self.models[self.cusum.current].observe(x, y);
            return;
        }
        if self.cusum.held_len == cap {
            self.commit_held(1, true);
        }
        self.cusum.held.extend_from_slice(x);
        self.cusum.held.extend_from_slice(y);
        self.cusum.held_len += 1;
    }

    /// Give the oldest `n` held transitions to the current model, in order (and to the buffer
    /// of recent transitions, with `remember`).
    pub(super) fn commit_held(&mut self, n: usize, remember: bool) {
        let stride = self.prototype.input_dim() + self.prototype.output_dim();
        let dx = self.prototype.input_dim();
        let n = n.min(self.cusum.held_len);
        if n == 0 {
            return;
        }
        let held = std::mem::take(&mut self.cusum.held);
        for rec in held[..n * stride].chunks(stride) {
            self.models[self.cusum.current].observe(&rec[..dx], &rec[dx..]);
            if remember {
                self.remember(&rec[..dx], &rec[dx..]);
            }
        }
        self.cusum.held = held;
        self.cusum.held.drain(..n * stride);
        self.cusum.held_len -= n;
    }

    pub(super) fn remember(&mut self, x: &[f64], y: &[f64]) {
        let cap = self.params.params().forget_on_switch;
        if cap == 0 {
            return;
        }
        let dx = x.len();
        let stride = dx + y.len();
        let slot = self.cusum.recent_head;
        self.cusum.recent[slot * stride..slot * stride + dx].copy_from_slice(x);
        self.cusum.recent[slot * stride + dx..(slot + 1) * stride].copy_from_slice(y);
        self.cusum.recent_head = (self.cusum.recent_head + 1) % cap;
        self.cusum.recent_len = (self.cusum.recent_len + 1).min(cap);
    }
}
