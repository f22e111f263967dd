//! `adaptive` (with `[detection.adaptive]`, docs/context-detection.md): the project's own
//! detecting agent — the detecting agent with three rules beyond MBCD: at a new context it
//! probes the policies it knows and copies the one that earns most; a context it opened hands
//! back to a trusted one as soon as the stream is that one's again; at deployment only the
//! contexts it opened learn. It shares the detecting agent's seeds, so the two are paired and
//! differ by these rules alone.

use plotters::style::RGBColor;

use super::{Kind, Recipe, Role, Rules};
use super::Roster;

/// The `adaptive` kind.
pub struct Adaptive;

impl Kind for Adaptive {
    fn name(&self) -> &'static str {
        "adaptive"
    }
    fn legend(&self) -> &'static str {
        "adaptive detection"
    }
    fn words(&self) -> &'static str {
        "adaptive"
    }
    /// Sky blue: the detecting agent's family, lighter.
    fn colour(&self) -> RGBColor {
        RGBColor(0, 170, 230)
    }
    fn role(&self) -> Role {
        Role::Detecting
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        exp.has_adaptive_rules()
    }
    /// The detecting agent's slot: the same learners, models and episodes, other rules.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
    fn recipe(&self) -> Recipe {
        Recipe { detector: true, rules: Rules::Adaptive, learns_opened_only: true, ..Recipe::PLAIN }
    }
}
