//! `adaptive_no_recognise` (with `[detection.adaptive] leave_one_out = true`): the `adaptive` kind
//! without the hand-back — an untrusted context keeps acting until it is trusted or another opens.
//! Its other rules, detector, learners and seeds are `adaptive`'s, so that the two are paired and
//! differ by this rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Roster};

/// The `adaptive_no_recognise` kind.
pub struct AdaptiveNoRecognise;

impl Kind for AdaptiveNoRecognise {
    fn about(&self) -> About {
        let words = ["adaptive_no_recognise", "adaptive detection without the hand-back", "adaptive − recognise"];
        super::adaptive::without(AdaptiveRule::Recognise, words, RGBColor(90, 200, 255))
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::adaptive::leaves_one_out(exp)
    }
    /// The detecting agent's slot, as `adaptive`'s: the same learners, models and episodes.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}
