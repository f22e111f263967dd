//! The media of an experiment and the schedules that say which one a robot is in.
//!
//! The media are the experiment's named list ([`MediumDef`]); a [`Schedule`] is a function of an
//! environment's episode and step counters to an index into that list ([`MediumIx`]): a fixed
//! medium, a cycle of media by episodes (training), or explicit segments of steps, repeated
//! (the test schedules; Fig 5's lengths are seeded random).

use microbot_physics::Medium;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// A medium of the experiment, checked: its name (how configurations, schedules and CSV files
/// refer to it), a description for figures, the physics and its temperature.
#[derive(Debug, Clone, PartialEq)]
pub struct MediumDef {
    /// Name, e.g. `viscous` (unique within an experiment).
    pub name: String,
    /// What figures call it, e.g. `viscous fluid`.
    pub description: String,
    /// The physics (validated against the robot's number of spheres).
    pub medium: Medium,
    /// `k_BT` of its Brownian noise (0: none; docs/physics.md §6).
    pub kt: f64,
    /// A background flow along the axis (fluid media only; docs/physics.md §10). A telegraph
    /// flow's `seed` is combined with each environment's seed, so every run sees its own flips.
    pub flow: Option<microbot_physics::Flow>,
}

impl MediumDef {
    /// The paper's two media, `viscous` and `friction` (uniform coefficients), for `n` spheres.
    pub fn paper(n: usize) -> Vec<MediumDef> {
        vec![
            MediumDef {
                name: "viscous".into(),
                description: "viscous fluid".into(),
                medium: Medium::Viscous,
                kt: 0.0,
                flow: None,
            },
            MediumDef {
                name: "friction".into(),
                description: "dry friction".into(),
                medium: Medium::uniform_friction(n),
                kt: 0.0,
                flow: None,
            },
        ]
    }
}

/// A medium of the experiment, by its index in the experiment's list of media.
pub type MediumIx = usize;

/// Which medium an environment is in, as a function of its episode and step counters (media are
/// indices into the experiment's list).
#[derive(Debug, Clone, PartialEq)]
pub enum Schedule {
    /// Always the same medium.
    Fixed {
        /// The medium.
        medium: MediumIx,
    },
    /// The media of `cycle` in turn, `episodes` episodes each, repeated (training: the paper's
    /// 100 episodes of fluid, then of friction).
    CycleEpisodes {
        /// Episodes per segment.
        episodes: u64,
        /// The media, in order.
        cycle: Vec<MediumIx>,
    },
    /// Explicit segments `(medium, steps)`, repeated (Figs 4a, 4b: one period; Fig 5: seeded
    /// random lengths).
    Segments {
        /// The segments, in order.
        segments: Vec<(MediumIx, u64)>,
    },
}

impl Schedule {
    /// The medium at global step `step` of episode `episode`.
    pub fn medium_at(&self, episode: u64, step: u64) -> MediumIx {
        match self {
            Schedule::Fixed { medium } => *medium,
            Schedule::CycleEpisodes { episodes, cycle } => {
                cycle[((episode / (*episodes).max(1)) % cycle.len().max(1) as u64) as usize]
            }
            Schedule::Segments { segments } => {
                let total: u64 = segments.iter().map(|s| s.1).sum();
                if total == 0 {
                    return segments.first().map_or(0, |s| s.0);
                }
                let mut t = step % total;
                for &(m, len) in segments {
                    if t < len {
                        return m;
                    }
                    t -= len;
                }
                unreachable!("t < total")
            }
        }
    }

    /// Seeded random segments cycling through `media` in order, lengths uniform in `[min, max]`,
    /// until `total` steps are covered (Fig 5: fluid, friction, fluid, …).
    pub fn random_segments(seed: u64, total: u64, min: u64, max: u64, media: &[MediumIx]) -> Self {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut segments = vec![];
        let mut covered = 0;
        for k in 0.. {
            if covered >= total || media.is_empty() {
                break;
            }
            let len = rng.random_range(min..=max.max(min));
            segments.push((media[k % media.len()], len));
            covered += len;
        }
        Schedule::Segments { segments }
    }

    /// Every medium the schedule visits.
    pub fn media(&self) -> Vec<MediumIx> {
        let mut out: Vec<MediumIx> = match self {
            Schedule::Fixed { medium } => vec![*medium],
            Schedule::CycleEpisodes { cycle, .. } => cycle.clone(),
            Schedule::Segments { segments } => segments.iter().map(|s| s.0).collect(),
        };
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const VISCOUS: MediumIx = 0;
    const FRICTION: MediumIx = 1;

    /// Training schedule: 100 episodes of each medium in turn, repeated; three media cycle.
    #[test]
    fn episode_cycles_visit_the_media_in_turn() {
        let s = Schedule::CycleEpisodes { episodes: 100, cycle: vec![VISCOUS, FRICTION] };
        assert_eq!(
            (s.medium_at(0, 0), s.medium_at(99, 0), s.medium_at(100, 0), s.medium_at(200, 0)),
            (VISCOUS, VISCOUS, FRICTION, VISCOUS)
        );
        let three = Schedule::CycleEpisodes { episodes: 10, cycle: vec![2, 0, 1] };
        assert_eq!((0..4).map(|k| three.medium_at(10 * k, 0)).collect::<Vec<_>>(), vec![2, 0, 1, 2]);
    }

    /// Fig 4a: 10 % of every period on friction, the period repeated.
    #[test]
    fn periodic_step_schedule_has_the_friction_fraction() {
        let s = Schedule::Segments { segments: vec![(VISCOUS, 180), (FRICTION, 20)] };
        let friction = (0..2000).filter(|&t| s.medium_at(0, t) == FRICTION).count();
        assert_eq!(friction, 200);
        assert_eq!(s.medium_at(0, 179), VISCOUS);
        assert_eq!(s.medium_at(0, 180), FRICTION);
        assert_eq!(s.media(), vec![VISCOUS, FRICTION]);
    }

    /// Fig 5: seeded random segments, reproducible, cycling through the media, covering the horizon.
    #[test]
    fn random_segments_are_seeded_and_cycle() {
        let a = Schedule::random_segments(7, 5000, 100, 900, &[VISCOUS, FRICTION]);
        assert_eq!(a, Schedule::random_segments(7, 5000, 100, 900, &[VISCOUS, FRICTION]));
        let Schedule::Segments { segments } = &a else { unreachable!() };
        assert!(segments.iter().map(|s| s.1).sum::<u64>() >= 5000);
        assert!(segments.windows(2).all(|w| w[0].0 != w[1].0));
        assert!(segments.iter().all(|s| (100..=900).contains(&s.1)));
        let Schedule::Segments { segments } = Schedule::random_segments(7, 5000, 100, 900, &[2, 0, 1]) else {
            unreachable!()
        };
        assert!(segments.iter().enumerate().all(|(k, s)| s.0 == [2, 0, 1][k % 3]));
    }
}
