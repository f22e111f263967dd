//! `history` (with `training.history_steps > 0`): one PPO learner through the same switches as
//! `single`, no detector, whose observation is the arm lengths and the last
//! `training.history_steps` steps (lengths, applied rates, reward) — a policy that can infer the
//! medium from what it just felt ([`crate::agent::memory`] states the window and its scaling).

use plotters::style::RGBColor;

use super::{Kind, Recipe, Role};
use super::Roster;

/// The `history` kind.
pub struct History;

impl Kind for History {
    fn name(&self) -> &'static str {
        "history"
    }
    fn legend(&self) -> &'static str {
        "one policy with memory"
    }
    fn words(&self) -> &'static str {
        "history"
    }
    /// Black.
    fn colour(&self) -> RGBColor {
        RGBColor(30, 30, 30)
    }
    fn role(&self) -> Role {
        Role::Baseline
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::cycles(exp) && exp.history_steps() > 0
    }
    fn seed_slot(&self, n: u64) -> u64 {
        n + 3
    }
    fn recipe(&self) -> Recipe {
        Recipe { memory: true, ..Recipe::PLAIN }
    }
}
