//! `adaptive_no_probe` (with `[detection.adaptive] leave_one_out = true`): the `adaptive` kind
//! without the probe — new contexts copy the acting policy, as MBCD's do. Its other rules,
//! detector, learners and seeds are `adaptive`'s, so that the two are paired and differ by this
//! rule alone (what the rule is worth).

use plotters::style::RGBColor;

use super::{About, AdaptiveRule, Kind, Roster};

/// The `adaptive_no_probe` kind.
pub struct AdaptiveNoProbe;

impl Kind for AdaptiveNoProbe {
    fn about(&self) -> About {
        let words = ["adaptive_no_probe", "adaptive detection without the probe", "adaptive − probe"];
        super::adaptive::without(AdaptiveRule::Probe, words, RGBColor(0, 120, 200))
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::adaptive::leaves_one_out(exp)
    }
    /// The detecting agent's slot, as `adaptive`'s: the same learners, models and episodes.
    fn seed_slot(&self, _: u64) -> u64 {
        0
    }
}
