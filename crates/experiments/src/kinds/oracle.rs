//! `oracle`: one learner per training medium (context `p` = the `p`-th training medium), told
//! before every action the medium the step will be taken in — zero delay, never wrong: the
//! bound on what a detector can add. A medium's learner starts as the detecting agent's
//! contexts do (`detection.new_context_policy`: in the paper a copy of the learner acting when
//! that medium first comes), so that the two differ by detection alone. In a medium it did not
//! train in it keeps the learner of the last medium it knows.

use plotters::style::RGBColor;

use super::{About, Kind, OracleStart, Place, Recipe, Role, Roster};

/// The `oracle` kind.
pub struct Oracle;

impl Kind for Oracle {
    fn about(&self) -> About {
        About {
            name: "oracle",
            legend: "oracle (told the medium)",
            words: "oracle",
            colour: RGBColor(120, 50, 170), // Purple.
            role: Role::Oracle,
            place: Place::AfterTrainingSpecialists,
            recipe: Recipe { oracle: Some(OracleStart::AsDetecting), ..Recipe::PLAIN },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::has_switching_cycle(exp)
    }
    fn seed_slot(&self, n: u64) -> u64 {
        n + 2
    }
}
