//! `adaptive_no_reuse` (with `[detection.adaptive] leave_one_out = true`): the `adaptive` kind
//! without the reuse of an untrusted context — a new-context alarm while untrusted opens another context. Its other rules, detector, learners and seeds are `adaptive`'s, so
//! that the two are paired and differ by this rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Place, Recipe, Role, Roster, Rules};

/// The `adaptive_no_reuse` kind.
pub struct AdaptiveNoReuse;

impl Kind for AdaptiveNoReuse {
    fn about(&self) -> About {
        About {
            name: "adaptive_no_reuse",
            legend: "adaptive detection without the reuse of an untrusted context",
            words: "adaptive − reuse",
            colour: RGBColor(0, 200, 200),
            role: Role::Detecting,
            place: Place::Last,
            recipe: Recipe {
                detector: true,
                rules: Rules::Adaptive,
                learns_opened_only: true,
                without: Some(AdaptiveRule::Reuse),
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
