//! `adaptive_no_learn_opened` (with `[detection.adaptive] leave_one_out = true`): the `adaptive`
//! kind without learning only where it opened — at deployment every context learns as the test
//! says, as `cd`'s do. Its other rules, detector, learners and seeds are `adaptive`'s, so that the
//! two are paired and differ by this rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Roster};

/// The `adaptive_no_learn_opened` kind.
pub struct AdaptiveNoLearnOpened;

impl Kind for AdaptiveNoLearnOpened {
    fn about(&self) -> About {
        let words = ["adaptive_no_learn_opened", "adaptive detection without learning only where it opened", "adaptive − learn_opened"];
        super::adaptive::without(AdaptiveRule::LearnOpened, words, RGBColor(120, 150, 230))
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::adaptive::leaves_one_out(exp)
    }
    /// The detecting agent's slot, as `adaptive`'s: the same learners, models and episodes.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}
