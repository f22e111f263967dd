//! `cd`: the paper's context-detecting agent (Zou et al. 2023, after Alegre et al.'s MBCD) —
//! trained through the training cycle, running the MCUSUM detector of `context-detect` with the
//! configuration's partial models and switching rules, one learner per detected context.

use plotters::style::RGBColor;

use super::{Kind, Place, Recipe, Role, Rules};
use super::Roster;

/// The detecting agent's colour (the paper's blue), in every figure.
pub const COLOUR: RGBColor = RGBColor(31, 90, 200);

/// The `cd` kind.
pub struct ContextDetecting;

impl Kind for ContextDetecting {
    fn name(&self) -> &'static str {
        "cd"
    }
    fn legend(&self) -> &'static str {
        "context detection"
    }
    fn words(&self) -> &'static str {
        "detecting"
    }
    fn colour(&self) -> RGBColor {
        COLOUR
    }
    fn role(&self) -> Role {
        Role::Detecting
    }
    fn place(&self) -> Place {
        Place::First
    }
    fn present(&self, _: &dyn Roster) -> bool {
        true
    }
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
    fn recipe(&self) -> Recipe {
        Recipe { detector: true, rules: Rules::Configured, ..Recipe::PLAIN }
    }
}
