//! `oracle_fresh` (with `training.fresh_oracle`): the oracle with every learner fresh from the
//! start (independently initialised) — the variant that shows what the oracle's start costs. It
//! shares the oracle's seeds, so the two are paired.

use plotters::style::RGBColor;

use super::{Kind, OracleStart, Recipe, Role};
use super::Roster;

/// The `oracle_fresh` kind.
pub struct OracleFresh;

impl Kind for OracleFresh {
    fn name(&self) -> &'static str {
        "oracle_fresh"
    }
    fn legend(&self) -> &'static str {
        "oracle, fresh learners"
    }
    fn words(&self) -> &'static str {
        "oracle (fresh)"
    }
    /// Pink.
    fn colour(&self) -> RGBColor {
        RGBColor(210, 110, 190)
    }
    fn role(&self) -> Role {
        Role::Oracle
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::cycles(exp) && exp.fresh_oracle()
    }
    /// The oracle's slot: the same first learner and training episodes, the start of the other
    /// learners apart.
    fn seed_slot(&self, n: u64) -> u64 {
        n + 2
    }
    fn recipe(&self) -> Recipe {
        Recipe { oracle: Some(OracleStart::Fresh), ..Recipe::PLAIN }
    }
}
