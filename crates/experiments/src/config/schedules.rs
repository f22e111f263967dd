//! `[[evaluation.tests]]`: the test schedules every trained agent runs through, media by name,
//! and their checked form ([`TestDef`], media as indices).

use serde::{Deserialize, Serialize};

use crate::world::Schedule;

/// A test schedule, media by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ScheduleConfig {
    /// One medium throughout (e.g. an interface: the robot crosses it).
    Fixed {
        /// The medium.
        medium: String,
    },
    /// Segments `[medium, steps]`, repeated (Figs 4a, 4b: one period).
    Cycle {
        /// The segments of one period.
        segments: Vec<(String, u64)>,
    },
    /// Seeded random segment lengths in `[min_segment, max_segment]`, cycling through `media`
    /// (Fig 5).
    Random {
        /// The media, in order.
        media: Vec<String>,
        /// Seed of the lengths.
        seed: u64,
        /// Shortest segment.
        min_segment: u64,
        /// Longest segment.
        max_segment: u64,
    },
}

/// `[[evaluation.tests]]`: a test schedule every trained agent runs through.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestConfig {
    /// File name of its CSV and SVG (`fig4a` writes `fig4a.csv`, `fig4a.svg`).
    pub name: String,
    /// Title of its figure.
    pub title: String,
    /// The media it goes through.
    pub schedule: ScheduleConfig,
}

/// A checked test: its name, title and schedule (media as indices).
#[derive(Debug, Clone, PartialEq)]
pub struct TestDef {
    /// File name.
    pub name: String,
    /// Figure title.
    pub title: String,
    /// The schedule.
    pub schedule: Schedule,
}
