//! `single`: one PPO learner trained through the detecting agent's switching schedule without
//! detection — plain RL in a changing world, the baseline the paper argues against (its policy
//! must serve every medium, and what it learns in one it may forget in the next).

use plotters::style::RGBColor;

use super::{Kind, Place, Recipe, Role};
use super::Roster;

/// The `single` kind.
pub struct Single;

impl Kind for Single {
    fn name(&self) -> &'static str {
        "single"
    }
    fn legend(&self) -> &'static str {
        "one policy, no detection"
    }
    fn words(&self) -> &'static str {
        "single"
    }
    /// Orange.
    fn colour(&self) -> RGBColor {
        RGBColor(230, 140, 20)
    }
    fn role(&self) -> Role {
        Role::Baseline
    }
    fn place(&self) -> Place {
        Place::AfterTrainingSpecialists
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::cycles(exp)
    }
    fn seed_slot(&self, n: u64) -> u64 {
        n + 1
    }
    fn recipe(&self) -> Recipe {
        Recipe::PLAIN
    }
}
