//! `adaptive` (with `[detection.adaptive]`, docs/context-detection.md): the project's own
//! detecting agent — the detecting agent with three rules beyond MBCD: at a new context it
//! probes the policies it knows and copies the one that earns most; a context it opened hands
//! back to a trusted one as soon as the stream is that one's again; at deployment only the
//! contexts it opened learn. It shares the detecting agent's seeds, so the two are paired and
//! differ by these rules alone.

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Place, Recipe, Role, Roster, Rules};

/// The `adaptive` kind.
pub struct Adaptive;

impl Kind for Adaptive {
    fn about(&self) -> About {
        About {
            name: "adaptive",
            legend: "adaptive detection",
            words: "adaptive",
            colour: RGBColor(0, 170, 230), // Sky blue: the detecting agent's family, lighter.
            role: Role::Detecting,
            place: Place::Last,
            recipe: Recipe { detector: true, rules: Rules::Adaptive, learns_opened_only: true, ..Recipe::PLAIN },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        exp.has_adaptive_rules()
    }
    /// The detecting agent's slot: the same learners, models and episodes, other rules.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}

/// The card of the kind that is `adaptive` with `rule` left out (the `adaptive_no_*` kinds):
/// `adaptive`'s role, place and recipe but for that rule; `words` are its name, legend and
/// report words.
pub(super) fn without(rule: AdaptiveRule, words: [&'static str; 3], colour: RGBColor) -> About {
    let [name, legend, words] = words;
    let mut about = Adaptive.about();
    about.recipe.without = Some(rule);
    About { name, legend, words, colour, ..about }
}

/// Whether `exp` trains the kinds that leave an adaptive rule out (`leave_one_out`).
pub(super) fn leaves_one_out(exp: &dyn Roster) -> bool {
    exp.has_adaptive_rules() && exp.leaves_adaptive_rules_out()
}
