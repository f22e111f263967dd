//! # Planar studies: specialists that steer, trained per seed and tested on fixed courses
//!
//! A planar study (a profile such as `configs/planar/study-planar.toml`, run by `microbot reproduce`)
//! trains one PPO specialist per seed to steer the planar linkage to targets in one medium
//! ([`crate::world::target::train_specialist`]), then drives each learner through the same fresh
//! test courses ([`crate::world::target::test_report`]), and tabulates the seeds against issue
//! 49's two targets, as docs/preregistration-planar.md registers them:
//!
//! - **P1** — the mean success over the seeds is at least 0.95 (with its 95 % t interval
//!   `x̄ ± t_{0.975, n−1} s/√n`; *firm* if the interval's lower end is too);
//! - **P2** — the time over the straight-line time at the learned speed is at most 2 in every
//!   seed that reached a course.
//!
//! Each seed is a pure function of the configuration and the seed: seeds train `run.threads` at a
//! time and the outputs are the same bytes whatever the thread count. A run folder holds
//!
//! ```text
//! config.toml        the configuration, resolved
//! train-s<S>.txt     seed S's training report (learning curve, 48 courses, two traced curves)
//! learners/s<S>.json seed S's learner (a microbot-rl checkpoint; microbot animate --planar --policy)
//! test-s<S>.txt      its test courses, one a line, and their summary line
//! summary.md         the seeds' table and the two verdicts
//! timing.json        wall-clock seconds, per seed and in all (the only file that differs between runs)
//! ```
//!
//! A seed whose three files exist in a folder of the same configuration is read back, not
//! trained again, so an interrupted run resumes; a folder of another configuration is refused.

mod summary;

use std::path::Path;

use microbot_physics::planar::{Pairwise, PlanarMedium};
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::fsio::{lock_folder, write_atomic};
use crate::world::target::{SpecialistSpec, TargetTask, TestSummary, test_report, train_specialist};
pub use summary::{SeedRow, Verdicts, summary_markdown, verdicts};

/// A planar study's configuration (TOML: a `[run]` and a `[planar]` table).
///
/// ```
/// use experiments::planar::PlanarStudyConfig;
/// let cfg = PlanarStudyConfig::from_toml("[run]\nlabel = \"x\"\n[planar]\nseeds = [1, 2]\n").unwrap();
/// assert_eq!(cfg.planar.distance, 10.0);
/// assert!(cfg.check().is_ok());
/// let err = PlanarStudyConfig::from_toml("[planar]\nseeds = []\n").unwrap().check().unwrap_err();
/// assert!(err.to_string().contains("planar.seeds"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarStudyConfig {
    /// The run's label and threads.
    #[serde(default)]
    pub run: PlanarRun,
    /// What is trained and how it is tested.
    pub planar: PlanarSettings,
}

/// `[run]` of a planar study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanarRun {
    /// The run's name.
    pub label: String,
    /// Seeds trained at a time (results do not depend on it).
    pub threads: usize,
}

impl Default for PlanarRun {
    fn default() -> Self {
        Self { label: "planar".into(), threads: 2 }
    }
}

/// The medium of a planar study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlanarMediumName {
    /// The fluid (Oseen pairs).
    Viscous,
    /// The dry substrate, coefficients 1.
    Friction,
}

/// What a planar study's observations are to PPO.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Observations {
    /// As the env gives them.
    Raw,
    /// PPO's running normalisation (`PpoParams::normalize_obs`).
    Normalized,
}

/// `[planar]`: the specialists' training and their test (defaults: the crawler of
/// docs/preregistration-planar.md's fourth registration).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanarSettings {
    /// The medium of every course.
    pub medium: PlanarMediumName,
    /// The target's distance from the start, arm lengths.
    pub distance: f64,
    /// A course is reached within this distance.
    pub success_radius: f64,
    /// Steps before a test course is cut.
    pub test_steps: u64,
    /// Steps before a training episode is cut.
    pub train_steps: u64,
    /// PPO updates per seed (8 robots × 256 steps each).
    pub updates: u64,
    /// The seeds, one specialist each.
    pub seeds: Vec<u64>,
    /// The discount γ.
    pub gamma: f64,
    /// The joints' bound.
    pub joint_max: f64,
    /// PPO's minibatch.
    pub minibatch: usize,
    /// Raw or normalised observations.
    pub observations: Observations,
    /// Test courses per seed (the same for every seed).
    pub test_courses: usize,
    /// Their seed.
    pub test_seed: u64,
}

impl Default for PlanarSettings {
    fn default() -> Self {
        Self {
            medium: PlanarMediumName::Friction,
            distance: 10.0,
            success_radius: 0.5,
            test_steps: 1000,
            train_steps: 400,
            updates: 1500,
            seeds: (11..=20).collect(),
            gamma: 0.99,
            joint_max: microbot_physics::planar::DEFAULT_JOINT_MAX,
            minibatch: 256,
            observations: Observations::Normalized,
            test_courses: 100,
            test_seed: 7171,
        }
    }
}

/// A checked planar study ([`PlanarStudyConfig::check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarStudy {
    cfg: PlanarStudyConfig,
    medium: PlanarMedium,
}

/// Whether a configuration text is a planar study's (it has a `[planar]` table).
///
/// ```
/// assert!(experiments::planar::is_planar("[planar]\nseeds = [1]\n"));
/// assert!(!experiments::planar::is_planar("[run]\nseeds = 2\n"));
/// ```
pub fn is_planar(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("planar"))
}

impl PlanarStudyConfig {
    /// Parses a planar study's text (unknown keys are refused and named).
    pub fn from_toml(text: &str) -> Result<Self, ExperimentError> {
        toml::from_str(text).map_err(|e| ExperimentError::Toml(e.message().to_string()))
    }

    /// The configuration as TOML, every key written (what a run folder's `config.toml` holds).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a planar study serialises")
    }

    /// Checks every value once; the result is trusted.
    pub fn check(&self) -> Result<PlanarStudy, ExperimentError> {
        let p = &self.planar;
        let bad = |key: &str, reason: String| Err(ExperimentError::config(format!("planar.{key}"), reason));
        if p.seeds.is_empty() {
            return bad("seeds", "must name at least one seed".into());
        }
        let mut sorted = p.seeds.clone();
        sorted.sort_unstable();
        if sorted.windows(2).any(|w| w[0] == w[1]) {
            return bad("seeds", "must not repeat a seed".into());
        }
        for (key, v) in [("updates", p.updates), ("train_steps", p.train_steps)] {
            if v == 0 {
                return bad(key, "must be at least 1".into());
            }
        }
        if p.minibatch == 0 {
            return bad("minibatch", "must be at least 1".into());
        }
        if p.test_courses == 0 {
            return bad("test_courses", "must be at least 1".into());
        }
        if !(p.joint_max > 0.0 && p.joint_max < std::f64::consts::PI) {
            return bad("joint_max", format!("must lie in (0, π), got {}", p.joint_max));
        }
        if self.run.threads == 0 {
            return Err(ExperimentError::config("run.threads", "must be at least 1"));
        }
        let medium = match p.medium {
            PlanarMediumName::Viscous => PlanarMedium::Viscous(Pairwise::Oseen),
            PlanarMediumName::Friction => PlanarMedium::Friction { coefficients: vec![1.0; 3] },
        };
        let study = PlanarStudy { cfg: self.clone(), medium };
        // The task and PPO check their own values (distance, radius, caps; γ).
        crate::world::target::TargetEnv::new(
            microbot_physics::RobotValidParams::default(),
            study.medium.clone(),
            3,
            1,
            study.task(),
            0,
        )?;
        study.spec(p.seeds[0]).ppo_params().check()?;
        Ok(study)
    }
}

impl PlanarStudy {
    /// The configuration it was checked from.
    pub fn config(&self) -> &PlanarStudyConfig {
        &self.cfg
    }

    /// The test task.
    pub fn task(&self) -> TargetTask {
        let p = &self.cfg.planar;
        TargetTask {
            distance: p.distance,
            success_radius: p.success_radius,
            max_steps: p.test_steps,
            joint_max: p.joint_max,
            // No obstacles, so their radius is never read; 1.0 is `planar_courses`' value.
            obstacles: 0,
            obstacle_radius: 1.0,
        }
    }

    /// Seed `seed`'s training.
    pub fn spec(&self, seed: u64) -> SpecialistSpec {
        let p = &self.cfg.planar;
        SpecialistSpec {
            medium: self.medium.clone(),
            // `planar_specialist`'s default radius: unread without obstacles, as in the example.
            task: TargetTask { obstacle_radius: 0.5, ..self.task() },
            train_steps: p.train_steps,
            updates: p.updates,
            seed,
            gamma: p.gamma,
            minibatch: p.minibatch,
            flow: None,
            normalize_obs: p.observations == Observations::Normalized,
        }
    }
}

/// What one seed gave: its training report's two counts and its test summary.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedOutcome {
    /// The seed.
    pub seed: u64,
    /// The report of its training.
    pub train: String,
    /// The report of its test.
    pub test: String,
    /// Its test's measures.
    pub summary: TestSummary,
}

/// Wall-clock seconds of a planar run (`timing.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanarTiming {
    /// The whole run.
    pub total_seconds: f64,
    /// Seeds at a time.
    pub threads: usize,
    /// Per seed trained here: its seconds (training, saving, testing).
    pub seeds: Vec<(u64, f64)>,
    /// The seeds read back from the folder.
    pub resumed: Vec<u64>,
}

/// Runs (or resumes) every seed of `study` into `out` and writes the outputs (module
/// documentation); returns the seeds' outcomes in the configuration's order.
pub fn run(study: &PlanarStudy, out: &Path) -> Result<Vec<SeedOutcome>, ExperimentError> {
    let start = std::time::Instant::now();
    let _lock = lock_folder(out)?;
    let text = study.cfg.to_toml();
    let cfg_path = out.join("config.toml");
    match std::fs::read_to_string(&cfg_path) {
        Ok(old) if old != text => {
            return Err(ExperimentError::config(
                "out",
                format!("{} holds a run of another configuration; choose another folder", out.display()),
            ));
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => write_atomic(&cfg_path, text.as_bytes())?,
        Err(source) => return Err(ExperimentError::Io { path: cfg_path, source }),
    }
    let seeds = &study.cfg.planar.seeds;
    let threads = study.cfg.run.threads.clamp(1, seeds.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Threads { threads, reason: e.to_string() })?;
    // Each seed is timed on its own; the results come back in the seeds' order.
    let timed: Vec<((SeedOutcome, bool), f64)> = pool.install(|| {
        use rayon::prelude::*;
        seeds
            .par_iter()
            .map(|&seed| {
                let started = std::time::Instant::now();
                one_seed(study, out, seed).map(|o| (o, started.elapsed().as_secs_f64()))
            })
            .collect::<Result<_, _>>()
    })?;
    let mut timing = PlanarTiming { total_seconds: 0.0, threads, seeds: vec![], resumed: vec![] };
    for ((o, resumed), seconds) in &timed {
        if *resumed {
            timing.resumed.push(o.seed);
        } else {
            timing.seeds.push((o.seed, *seconds));
        }
    }
    let outcomes: Vec<SeedOutcome> = timed.into_iter().map(|((o, _), _)| o).collect();
    let rows: Vec<SeedRow> = outcomes.iter().map(SeedRow::of).collect();
    write_atomic(&out.join("summary.md"), summary_markdown(&study.cfg.run.label, &rows).as_bytes())?;
    timing.total_seconds = start.elapsed().as_secs_f64();
    let json = serde_json::to_string_pretty(&timing).expect("timing serialises");
    write_atomic(&out.join("timing.json"), json.as_bytes())?;
    Ok(outcomes)
}

/// Seed `seed`: read back from `out` if its files are there (`true`), else trained, saved and
/// tested.
fn one_seed(study: &PlanarStudy, out: &Path, seed: u64) -> Result<(SeedOutcome, bool), ExperimentError> {
    let p = &study.cfg.planar;
    let (train_path, test_path) = (out.join(format!("train-s{seed}.txt")), out.join(format!("test-s{seed}.txt")));
    let learner = out.join("learners").join(format!("s{seed}.json"));
    let medium = &study.medium;
    let test_header =
        format!("{} seed {seed}: {} test courses of seed {}", study.cfg.run.label, p.test_courses, p.test_seed);
    let read =
        |path: &Path| std::fs::read_to_string(path).map_err(|source| ExperimentError::Io { path: path.into(), source });
    if train_path.is_file() && test_path.is_file() && learner.is_file() {
        let test = read(&test_path)?;
        let summary = summary::parse_summary_line(&test)
            .ok_or_else(|| ExperimentError::Corrupt { path: test_path.clone(), reason: "no summary line".into() })?;
        tracing::info!(seed, "already finished: read back");
        return Ok((SeedOutcome { seed, train: read(&train_path)?, test, summary }, true));
    }
    let header = format!("{} seed {seed}", study.cfg.run.label);
    let mut train = String::new();
    // About ten lines a seed: the curve prints every 20 updates.
    let tick = (p.updates / 200).max(1) * 20;
    let ppo = train_specialist(&study.spec(seed), &header, &mut |l| {
        if l.split(' ').next().and_then(|u| u.parse::<u64>().ok()).is_some_and(|u| u % tick == 0) {
            tracing::info!(seed, line = l, "training");
        }
        train.push_str(l);
        train.push('\n');
    })?;
    std::fs::create_dir_all(learner.parent().expect("in learners/"))
        .map_err(|source| ExperimentError::Io { path: learner.clone(), source })?;
    let tmp = learner.with_extension("json.partial");
    ppo.save(&tmp)?;
    std::fs::rename(&tmp, &learner).map_err(|source| ExperimentError::Io { path: learner.clone(), source })?;
    let mut test = String::new();
    let summary = test_report(&ppo, medium, study.task(), p.test_courses, p.test_seed, &test_header, &mut |l| {
        test.push_str(l);
        test.push('\n');
    })?;
    // The test before the training report: a seed is finished once its training report is there.
    write_atomic(&test_path, test.as_bytes())?;
    write_atomic(&train_path, train.as_bytes())?;
    tracing::info!(seed, reached = summary.reached, of = summary.of, "finished");
    Ok((SeedOutcome { seed, train, test, summary }, false))
}

#[cfg(test)]
mod tests;
