//! # experiments — the paper's experiments
//!
//! The only crate that wires the others together: the robot's world, the agents, the jobs of a
//! reproduction, the studies, the outputs and the movies. The `microbot` program that drives it
//! is the crate `microbot-cli`.
//!
//! The modules are rooms stacked in layers; each uses only the rooms below it:
//!
//! | layer | rooms | what they hold |
//! |---|---|---|
//! | 0 | [`fsio`], [`text`], [`seeds`], [`stats`] | atomic writes and folder locks; bounded echoes of user input; the named random streams; paired comparisons over seeds |
//! | 1 | [`plot`] | SVG drawing shared by the figures and the studies (→ `fsio`) |
//! | 1 | [`world`] | media, schedules, the robot as a PPO environment, partial models (→ `seeds`) |
//! | 2 | [`kinds`] | the kinds of agent, one file each: [`kinds::AgentKind`], their roles and recipes (→ `world`) |
//! | 2 | [`planar`] | the planar studies: a specialist per seed trained to steer, tested on fixed courses, the seeds' table and verdicts (→ `world`, `stats`, `fsio`) |
//! | 3 | [`config`] | the TOML schema, checked into an [`config::Experiment`], limits, study settings (→ `kinds`, `world`, `text`) |
//! | 4 | [`jobs`] | [`jobs::Job`] and the records a job produces (plain data) |
//! | 5 | [`agent`] | the agents: training, scoring, gaits, test traces, the step loop [`agent::drive`] |
//! | 6 | [`studies`] | the studies on trained agents, one folder each: typed rows, their figure and report section (each study's `schema.rs` is compiled into [`config::study`]) |
//! | 6 | [`movie`] | films of chains and agents, the animated SVG, the report's movies |
//! | 7 | [`outputs`] | the CSV contract, `summary.json`, the figures and `REPORT.md` |
//! | 8 | [`reproduce`] | every job of a configuration, in parallel, cached, sharded, then the outputs |
//!
//! No room imports one in its own layer or above it (the test `module_layers` of `xtask` checks
//! the `use crate::…` paths of every file against this table's order).
//!
//! Parameters follow the workspace's one convention: a configuration is checked once
//! ([`ExperimentConfig::check`] → [`Experiment`], as `XxxParams::check` → `XxxValidParams` in the
//! other crates) and then trusted.

pub mod agent;
pub mod config;
pub mod fsio;
pub mod jobs;
pub mod kinds;
pub mod movie;
pub mod outputs;
pub mod planar;
pub mod plot;
pub mod reproduce;
pub mod seeds;
pub mod stats;
pub mod studies;
pub mod text;
pub mod world;

pub use config::{Experiment, ExperimentConfig};

use std::path::PathBuf;

/// Errors of the experiment drivers.
///
/// ```
/// use experiments::{ExperimentConfig, ExperimentError};
/// let err = ExperimentConfig::from_toml("[run]\nseeds = 0\n").unwrap().check().unwrap_err();
/// assert!(matches!(&err, ExperimentError::Config { key, .. } if key == "run.seeds"));
/// assert_eq!(err.to_string(), "configuration: run.seeds: must be at least 1");
/// ```
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A configuration value is out of range or inconsistent: `key` names it (`training.episodes`,
    /// `media[1].coefficients`, …).
    #[error("configuration: {key}: {reason}")]
    Config {
        /// The offending key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A configuration text does not parse (unknown key, wrong type; the line is named).
    #[error("configuration: {0}")]
    Toml(String),
    /// `extends` (or `--profile`) names no shipped profile (nor, in a file, a `.toml` file
    /// beside it).
    #[error(
        "configuration: extends: no profile `{name}`{} (`microbot profiles` lists them)",
        closest.as_ref().map_or(String::new(), |c| format!("; the closest is `{c}`"))
    )]
    UnknownProfile {
        /// The name given (abbreviated).
        name: String,
        /// The shipped profile closest to it, if any is close.
        closest: Option<String>,
    },
    /// A chain of `extends` comes back to a configuration it started from.
    #[error("configuration: extends: a cycle, {}", chain.join(" → "))]
    ExtendsCycle {
        /// The configurations on the chain, the repeated one last.
        chain: Vec<String>,
    },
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
    /// Another run holds the output folder (wait for it, or write elsewhere).
    #[error(
        "{}: another microbot run is writing into this folder (it holds {}); wait for it or write into another folder",
        dir.display(),
        lock.display()
    )]
    FolderBusy {
        /// The folder.
        dir: PathBuf,
        /// Its lock file.
        lock: PathBuf,
    },
    /// A job needed for assembling the outputs is in none of the folders.
    #[error("job {job} is in none of the folders (is a shard missing?)")]
    MissingJob {
        /// The job's name.
        job: String,
    },
    /// A specialist of a medium the configuration does not have.
    #[error("{kind}: no such medium in the configuration")]
    NoSuchSpecialist {
        /// The agent kind's name (`<medium>_specialist`).
        kind: String,
    },
    /// A worker process of `reproduce` failed.
    #[error("job {job}: its worker process failed ({status})")]
    WorkerFailed {
        /// The job's name.
        job: String,
        /// How it ended.
        status: String,
    },
    /// A worker process ended well but left no job file of this configuration.
    #[error("job {job}: its worker process wrote no job file for this configuration")]
    WorkerWroteNothing {
        /// The job's name.
        job: String,
    },
    /// The pool of worker threads could not start.
    #[error("cannot start {threads} threads: {reason}")]
    Threads {
        /// The threads asked for.
        threads: usize,
        /// The system's reason.
        reason: String,
    },
    /// A shard is not `I/N` with `1 ≤ I ≤ N`.
    #[error("shard {given}: expected I/N with 1 ≤ I ≤ N")]
    BadShard {
        /// What was given (abbreviated).
        given: String,
    },
    /// A merge was given no folder.
    #[error("merge needs at least one folder")]
    NothingToMerge,
    /// A shard folder was run with another configuration than the first.
    #[error("{} was run with another configuration than {} (shards of one run share config.toml)", dir.display(), first.display())]
    ShardMismatch {
        /// The shard folder.
        dir: PathBuf,
        /// The first folder.
        first: PathBuf,
    },
    /// `compare_noise` was given no run.
    #[error("no run to compare")]
    NoRunToCompare,
    /// A noise sweep to compare swept other test `k_BT` values than the first.
    #[error("the run trained at k_BT = {kt} swept other test k_BT values than the first run")]
    NoiseSweepsDiffer {
        /// The training `k_BT` of the run that differs.
        kt: f64,
    },
}

impl ExperimentError {
    /// A [`ExperimentError::Config`] error of `key`.
    pub fn config(key: impl Into<String>, reason: impl Into<String>) -> Self {
        ExperimentError::Config { key: key.into(), reason: reason.into() }
    }
}
