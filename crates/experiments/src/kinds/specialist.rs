//! The specialists, one kind per medium (`<medium>_specialist`): trained only in that medium,
//! one learner, no detection — the paper's green fluid and red friction specialists, and those
//! of `training.specialists` (media outside the cycle).

use plotters::style::RGBColor;

use super::Roster;
use super::{Recipe, Role};

/// Colours of the specialists, in training-medium order (the paper's green fluid and red friction
/// specialists first, then olive and teal: no brown, which would read as the substrate's sand).
pub const COLOURS: [RGBColor; 4] =
    [RGBColor(40, 150, 60), RGBColor(210, 50, 40), RGBColor(110, 130, 30), RGBColor(0, 150, 150)];

/// What a specialist is made of: one learner, the configuration's rules.
pub const RECIPE: Recipe = Recipe::PLAIN;

/// The role of every specialist.
pub const ROLE: Role = Role::Specialist;

/// `<medium>_specialist`.
pub fn name(medium: &str) -> String {
    format!("{medium}_specialist")
}

/// The medium of a specialist's name (`None`: not a specialist's name).
///
/// ```
/// use experiments::kinds::specialist::medium_of;
/// assert_eq!(medium_of("friction_specialist"), Some("friction"));
/// assert_eq!(medium_of("_specialist"), None);
/// ```
pub fn medium_of(name: &str) -> Option<&str> {
    name.strip_suffix("_specialist").filter(|m| !m.is_empty())
}

/// `fluid specialist` for the viscous medium (as the text calls it), `<medium> specialist`
/// for the others.
pub fn legend(medium: &str) -> String {
    if medium == "viscous" { "fluid specialist".into() } else { format!("{medium} specialist") }
}

/// The colour of the specialist of `medium` (a name or a specialist's name) by the medium's
/// place among the training media (cycling through [`COLOURS`]; one not among them takes the
/// colour after the last).
pub fn colour(medium: &str, training_media: &[&str]) -> RGBColor {
    let m = medium_of(medium).unwrap_or(medium);
    let p = training_media.iter().position(|t| *t == m).unwrap_or(training_media.len());
    COLOURS[p % COLOURS.len()]
}

/// The seed slot of the specialist of `medium`: `1 + i` for the `i`-th training medium,
/// `n + 4 + j` for the `j`-th of `training.specialists` (0 for a medium the experiment lacks).
pub fn seed_slot(medium: &str, exp: &dyn Roster) -> u64 {
    let n = exp.training_media().len() as u64;
    let m = exp.medium_index(medium);
    let trained = exp.training_media().iter().position(|&t| Some(t) == m);
    let other = exp.other_specialists().iter().position(|&t| Some(t) == m);
    match (trained, other) {
        (Some(i), _) => 1 + i as u64,
        (None, Some(j)) => n + 4 + j as u64,
        (None, None) => 0,
    }
}
