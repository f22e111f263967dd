//! `[[evaluation.tests]]`: the test schedules every trained agent runs through, media by name,
//! and their checked form ([`TestDef`], media as indices), with each test's length and whether the
//! agents keep learning during it ([`LearnContexts`]).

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
    /// Its length in steps (default `evaluation.steps`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Whether the agents keep learning during it (default `evaluation.learn`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learn: Option<bool>,
    /// Which contexts learn when it learns (default `evaluation.learn_contexts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learn_contexts: Option<LearnContexts>,
}

/// Which of the detecting agent's contexts keep learning during a learning test.
///
/// An agent without a detector (a specialist, `single`, the oracle) opens no context: with
/// learning on, all its contexts learn whichever is chosen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearnContexts {
    /// Every context learns from the transitions it acts in (a trained policy goes on adapting).
    #[default]
    All,
    /// Only the contexts the detector opens during the test learn; the trained ones stay as
    /// they were trained (nothing learned in training can be overwritten by a test).
    Opened,
}

impl LearnContexts {
    /// The default, `all` (configurations leave it out).
    pub fn is_all(&self) -> bool {
        *self == LearnContexts::All
    }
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
    /// Its length in steps.
    pub steps: u64,
    /// `Some(which contexts learn)` for a test during which the agents keep learning; `None`
    /// for a frozen test (the paper's).
    pub learning: Option<LearnContexts>,
}
