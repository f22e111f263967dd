//! `adaptive_no_learn_opened` (with `[detection.adaptive] leave_one_out = true`): the `adaptive` kind
//! without learning only where it opened — at deployment every context learns as the test says, as cd's do. Its other rules, detector, learners and seeds are `adaptive`'s, so
//! that the two are paired and differ by this rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Place, Recipe, Role, Roster, Rules};

/// The `adaptive_no_learn_opened` kind.
pub struct AdaptiveNoLearnOpened;

impl Kind for AdaptiveNoLearnOpened {
    fn about(&self) -> About {
        About {
            name: "adaptive_no_learn_opened",
            legend: "adaptive detection without learning only where it opened",
            words: "adaptive − learn_opened",
            colour: RGBColor(120, 150, 230),
            role: Role::Detecting,
            place: Place::Last,
            recipe: Recipe {
                detector: true,
                rules: Rules::Adaptive,
                learns_opened_only: true,
                without: Some(AdaptiveRule::LearnOpened),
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
