//! `adaptive_no_reuse` (with `[detection.adaptive] leave_one_out = true`): the `adaptive` kind
//! without the reuse of an untrusted context — a new-context alarm while untrusted opens another
//! context. Its other rules, detector, learners and seeds are `adaptive`'s, so that the two are
//! paired and differ by this rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Roster};

/// The `adaptive_no_reuse` kind.
pub struct AdaptiveNoReuse;

impl Kind for AdaptiveNoReuse {
    fn about(&self) -> About {
        let words = ["adaptive_no_reuse", "adaptive detection without the reuse of an untrusted context", "adaptive − reuse"];
        super::adaptive::without(AdaptiveRule::Reuse, words, RGBColor(0, 200, 200))
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::adaptive::leaves_one_out(exp)
    }
    /// The detecting agent's slot, as `adaptive`'s: the same learners, models and episodes.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}
