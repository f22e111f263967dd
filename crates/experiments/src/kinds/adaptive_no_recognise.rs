//! `adaptive_no_recognise` (with `[detection.adaptive] leave_one_out = true`): the `adaptive` kind
//! without the hand-back — an untrusted context keeps acting until it is trusted or another opens. Its other rules, detector, learners and seeds are `adaptive`'s, so
//! that the two are paired and differ by this rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Place, Recipe, Role, Roster, Rules};

/// The `adaptive_no_recognise` kind.
pub struct AdaptiveNoRecognise;

impl Kind for AdaptiveNoRecognise {
    fn about(&self) -> About {
        About {
            name: "adaptive_no_recognise",
            legend: "adaptive detection without the hand-back",
            words: "adaptive − recognise",
            colour: RGBColor(90, 200, 255),
            role: Role::Detecting,
            place: Place::Last,
            recipe: Recipe {
                detector: true,
                rules: Rules::Adaptive,
                learns_opened_only: true,
                without: Some(AdaptiveRule::Recognise),
                ..Recipe::PLAIN
            },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        exp.has_adaptive_rules() && exp.leaves_adaptive_rules_out()
    }
    /// The detecting agent's slot, as `adaptive`'s: the same learners, models and episodes.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}
