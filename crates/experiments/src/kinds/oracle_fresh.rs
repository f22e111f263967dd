//! `oracle_fresh` (with `training.fresh_oracle`): the oracle with every learner fresh from the
//! start (independently initialised) — the variant that shows what the oracle's start costs. It
//! shares the oracle's seeds, so the two are paired.

use plotters::style::RGBColor;

use super::{About, Kind, OracleStart, Place, Recipe, Role, Roster};

/// The `oracle_fresh` kind.
pub struct OracleFresh;

impl Kind for OracleFresh {
    fn about(&self) -> About {
        About {
            name: "oracle_fresh",
            legend: "oracle, fresh learners",
            words: "oracle (fresh)",
            colour: RGBColor(210, 110, 190), // Pink.
            role: Role::Oracle,
            place: Place::Last,
            recipe: Recipe { oracle: Some(OracleStart::Fresh), ..Recipe::PLAIN },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::has_switching_cycle(exp) && exp.fresh_oracle()
    }
    /// The oracle's slot: the same first learner and training episodes, the start of the other
    /// learners apart.
    fn seed_slot(&self, n: u64) -> u64 {
        n + 2
    }
}
