//! `single`: one PPO learner trained through the detecting agent's switching schedule without
//! detection — plain RL in a changing world, the baseline the paper argues against (its policy
//! must serve every medium, and what it learns in one it may forget in the next).

use plotters::style::RGBColor;

use super::{About, Kind, Place, Recipe, Role, Roster};

/// The `single` kind.
pub struct Single;

impl Kind for Single {
    fn about(&self) -> About {
        About {
            name: "single",
            legend: "one policy, no detection",
            words: "single",
            colour: RGBColor(230, 140, 20), // Orange.
            role: Role::Baseline,
            place: Place::AfterTrainingSpecialists,
            recipe: Recipe::PLAIN,
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::has_switching_cycle(exp)
    }
    fn seed_slot(&self, n: u64) -> u64 {
        n + 1
    }
}
