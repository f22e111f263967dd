//! `oracle_contact` (with `training.contact_oracle`): the interface oracle — the oracle told,
//! before every action, not the schedule's medium but the training medium its spheres stand in:
//! the first one of the class, on the substrate or in the fluid, that most of its spheres are in
//! (a sphere in both, as on a lubricated substrate, counts as on the substrate). Across a shore
//! it swaps gaits when the second of its three spheres crosses; in a medium it never trained in
//! it acts with the learner of that medium's class (the fluid's in a current or in mucus, the
//! substrate's on a lubricated one), where the `oracle` keeps its last learner. It trains as the
//! oracle (training media are uniform: the two are told the same there) with the oracle's seeds,
//! so its learners are the oracle's, bit for bit.

use plotters::style::RGBColor;

use super::{About, Kind, OracleStart, Place, Recipe, Role, Roster};

/// The `oracle_contact` kind.
pub struct OracleContact;

impl Kind for OracleContact {
    fn about(&self) -> About {
        About {
            name: "oracle_contact",
            legend: "interface oracle (told its contacts)",
            words: "oracle (contacts)",
            colour: RGBColor(80, 20, 110), // Dark purple: the oracle's family.
            role: Role::Oracle,
            place: Place::Last,
            recipe: Recipe { oracle: Some(OracleStart::AsDetecting), told_contacts: true, ..Recipe::PLAIN },
        }
    }
    fn present(&self, exp: &dyn Roster) -> bool {
        super::has_switching_cycle(exp) && exp.contact_oracle()
    }
    /// The oracle's slot: the same learners and training episodes.
    fn seed_slot(&self, n: u64) -> u64 {
        n + 2
    }
}
