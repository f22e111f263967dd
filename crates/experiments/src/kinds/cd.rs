//! `cd`: the paper's context-detecting agent (Zou et al. 2023, after Alegre et al.'s MBCD) —
//! trained through the training cycle, running the MCUSUM detector of `context-detect` with the
//! configuration's partial models and switching rules, one learner per detected context.

use plotters::style::RGBColor;

use super::{About, Kind, Place, Recipe, Role, Roster, Rules};

/// The name of the paper's detecting agent: the kind the figures' gaits and detections, the
/// summary's `cd` keys and the files written before other detecting kinds existed refer to.
pub const NAME: &str = "cd";

/// The detecting agent's colour (the paper's blue), in every figure.
pub const COLOUR: RGBColor = RGBColor(31, 90, 200);

/// The `cd` kind.
pub struct ContextDetecting;

impl Kind for ContextDetecting {
    fn about(&self) -> About {
        About {
            name: NAME,
            legend: "context detection",
            words: "detecting",
            colour: COLOUR,
            role: Role::Detecting,
            place: Place::First,
            recipe: Recipe { detector: true, rules: Rules::Configured, ..Recipe::PLAIN },
        }
    }
    fn present(&self, _: &dyn Roster) -> bool {
        true
    }
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}
