//! `history` (with `training.history_steps > 0`): one PPO learner through the same switches as
//! `single`, no detector, whose observation is the arm lengths and the last
//! `training.history_steps` steps (lengths, applied rates, reward) — a policy that can infer the
//! medium from what it just felt ([`crate::agent::memory`] states the window and its scaling).

use plotters::style::RGBColor;

use super::{About, Kind, Place, Recipe, Role, Roster};

/// The `history` kind.
pub struct History;

impl Kind for History {
    fn about(&self) -> About {
        About {
            name: "history",
            legend: "one policy with memory",
            words: "history",
            colour: RGBColor(30, 30, 30), // Black.
            role: Role::Baseline,
            place: Place::Last,
            recipe: Recipe { memory: true, ..Recipe::PLAIN },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::has_switching_cycle(exp) && exp.history_steps() > 0
    }
    fn seed_slot(&self, n: u64) -> u64 {
        n + 3
    }
}
