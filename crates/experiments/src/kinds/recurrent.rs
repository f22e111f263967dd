//! `recurrent` (with `[training.recurrent]`): one recurrent PPO learner
//! (`microbot_rl::recurrent`, a GRU under the heads) through the same switches as `single`, no
//! detector — a policy that can carry what it felt of the medium from step to step, the memory
//! rival the detecting agents are measured against.

use plotters::style::RGBColor;

use super::{About, Kind, NEW_KIND_SLOTS, Place, Recipe, Role, Roster};

/// The `recurrent` kind.
pub struct Recurrent;

impl Kind for Recurrent {
    fn about(&self) -> About {
        About {
            name: "recurrent",
            legend: "one recurrent policy",
            words: "recurrent",
            colour: RGBColor(120, 120, 0), // Olive.
            role: Role::Baseline,
            place: Place::Last,
            recipe: Recipe { recurrent: true, ..Recipe::PLAIN },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::has_switching_cycle(exp) && exp.has_recurrent()
    }
    fn seed_slot(&self, _n: u64) -> u64 {
        NEW_KIND_SLOTS
    }
}
