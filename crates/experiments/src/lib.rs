//! # experiments — the paper's experiments and the `microbot` program
//!
//! The only crate that wires the others together:
//!
//! * [`simulate`] — run a sphere chain through a CSV of arm rates (the physicist's entry point);
//! * [`detect`] — the change-point detector of `context-detect` on any CSV;
//! * [`mod@env`] — the robot as a batched PPO environment under schedules of named media;
//! * [`models`] — the detector's partial models of the reward (learned ensemble; linear-Gaussian
//!   ablations with [`features`]);
//! * [`agent`] — the specialists and the context-detecting agent (one PPO learner per context);
//! * [`run`] — one job: train an agent, score it, record its gaits, run the test schedules;
//!   a trained agent through any schedule, as a trace or a film;
//! * [`records`] — what a job is and what it produced (plain data, saved in the job files);
//! * [`config`] — the TOML experiment description, validated once into an [`config::Experiment`];
//! * [`reproduce`] — every job of a configuration, in parallel, cached, sharded; then
//!   [`outputs`] (the CSV contract, `summary.json`), [`figures`] (SVG), [`report`]
//!   (`REPORT.md`) and the movies ([`movie`]: `microbot animate`);
//! * [`study`] — the studies of the paper's conclusion on the trained agents (noise, similar
//!   environments, crossing interfaces);
//! * [`fsio`] — atomic writes, one run per folder; [`csvio`] — reading user CSV.
//!
//! Dependencies between these modules go one way: `fsio`, `csvio`, `env`, `features` and
//! `movie` stand alone; `models` → `features`; `config` → `env`, `models`; `agent` → `config`;
//! `records` → `agent`; `run` and `outputs` → `records`; `study` → `run`; `figures`, `report` →
//! `outputs`; and `reproduce` ties them together.

pub mod agent;
pub mod config;
pub mod csvio;
pub mod detect;
pub mod env;
pub mod features;
pub mod figures;
pub mod fsio;
pub mod models;
pub mod movie;
pub mod outputs;
pub mod records;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod simulate;
pub mod study;

use std::path::PathBuf;

/// Errors of the experiment drivers.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A configuration key is unknown or out of range (the message names it).
    #[error("configuration: {0}")]
    Config(String),
    /// The physics rejected a parameter.
    #[error(transparent)]
    Physics(#[from] microbot_physics::PhysicsError),
    /// The learner failed.
    #[error(transparent)]
    Rl(#[from] microbot_rl::RlError),
    /// The detector failed.
    #[error(transparent)]
    Detect(#[from] context_detect::DetectError),
    /// The context-switching learner failed.
    #[error(transparent)]
    Context(#[from] context_ppo::ContextError),
    /// A movie could not be made.
    #[error(transparent)]
    Movie(#[from] movie::MovieError),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A saved file does not parse or does not belong to this configuration.
    #[error("{path}: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Anything else the user asked for that cannot be done (message says why).
    #[error("{0}")]
    Usage(String),
}
