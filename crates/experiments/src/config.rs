//! The experiment configuration: one TOML file describes a whole reproduction.
//!
//! Every section has the paper's values as defaults (`configs/paper.toml` writes them all out,
//! with a comment per knob); unknown keys are rejected by serde with the key named, and
//! [`ExperimentConfig::check`] rejects out-of-range values naming the key (`training.episodes`,
//! `ppo.gamma`, …). A checked [`Experiment`] is what the drivers take.

use context_detect::{DetectorParams, LinearParams};
use context_ensemble::EnsembleParams;
use context_ppo::NewContext;
use microbot_physics::{Params, RobotParams};
use microbot_rl::PpoConfig;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::env::MediumId;
use crate::models::PartialModelKind;

/// The whole experiment (serde; defaults = the paper's scale).
///
/// ```
/// use experiments::config::ExperimentConfig;
/// let cfg = ExperimentConfig::from_toml("[run]\nseeds = 2\n").unwrap();
/// assert_eq!(cfg.run.seeds, 2);
/// assert_eq!(cfg.training.episodes, 20_000);
/// let err = ExperimentConfig::from_toml("[training]\nepisodez = 3\n").unwrap_err();
/// assert!(err.to_string().contains("episodez"));
/// let err = ExperimentConfig::from_toml("[training]\nepisodes = 0\n").unwrap().check().unwrap_err();
/// assert!(err.to_string().contains("training.episodes"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Seeds, labels, threads.
    pub run: RunConfig,
    /// The robot (`microbot_physics::RobotParams`).
    pub robot: RobotParams,
    /// Training schedule of every agent.
    pub training: TrainingConfig,
    /// PPO hyper-parameters shared by every learner (`microbot_rl::PpoConfig`; its `seed` is
    /// ignored: each learner's seed derives from `run.base_seed`).
    pub ppo: PpoConfig,
    /// The context-detecting agent: detector and partial models.
    pub detection: DetectionConfig,
    /// Scores, gaits and the three test schedules.
    pub evaluation: EvaluationConfig,
}

/// `[run]`: what is run and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Name printed in the report (e.g. "paper", "quick").
    pub label: String,
    /// A smoke run: the report says so prominently.
    pub smoke: bool,
    /// Seeds per agent kind (paper: 5).
    pub seeds: usize,
    /// Every random stream derives from this.
    pub base_seed: u64,
    /// Worker threads for the (kind, seed) jobs; 0 = one per core. Results do not depend on it.
    pub threads: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self { label: "paper".into(), smoke: false, seeds: 5, base_seed: 2023, threads: 0 }
    }
}

/// `[training]`: episodes, schedule and update cadence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainingConfig {
    /// Training episodes per agent (paper: 2·10⁴).
    pub episodes: u64,
    /// Steps per episode (paper: 100).
    pub episode_steps: u64,
    /// The detecting agent's medium alternates every this many episodes (paper: 100).
    pub switch_every_episodes: u64,
    /// Medium of the first training segment.
    pub first_medium: MediumId,
    /// A learner updates once it holds this many transitions (paper: 20 episodes = 2000).
    pub update_every: usize,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self {
            episodes: 20_000,
            episode_steps: 100,
            switch_every_episodes: 100,
            first_medium: MediumId::Viscous,
            update_every: 2000,
        }
    }
}

/// `[detection]`: the detector and its partial models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectionConfig {
    /// The MCUSUM detector (`context_detect::DetectorParams`).
    pub detector: DetectorParams,
    /// Which partial model each context has.
    pub partial_model: PartialModelKind,
    /// The ensemble's hyper-parameters (`context_ensemble::EnsembleParams`; its `seed` is
    /// ignored: it derives from the job's seed).
    pub ensemble: EnsembleParams,
    /// The linear-Gaussian models' priors (`context_detect::LinearParams`).
    pub linear: LinearParams,
    /// How a new context's learner starts.
    pub new_context_policy: NewContext,
    /// On a switch, drop from the old context's rollout the transitions after the estimated
    /// change point (the last time the winning CUSUM statistic was zero).
    pub drop_after_change: bool,
    /// Other partial models to run the detecting agent with, for comparison (each adds one
    /// detecting job per seed, `cd+<label>-s<i>`, with the same seeds as the main ones; they
    /// enter the report's ablation table, not the figures).
    pub ablation: Vec<PartialModelKind>,
}

impl Default for DetectionConfig {
    fn default() -> Self {
        Self {
            detector: DetectorParams::default(),
            partial_model: PartialModelKind::Ensemble,
            ensemble: EnsembleParams::default(),
            linear: LinearParams::default(),
            new_context_policy: NewContext::Copy,
            drop_after_change: true,
            ablation: vec![],
        }
    }
}

/// A test schedule alternating by steps (Figs 4a, 4b).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicTest {
    /// Steps per viscous + friction period.
    pub period: u64,
    /// Fraction of each period on friction.
    pub friction_fraction: f64,
}

/// The non-periodic test schedule (Fig 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomTest {
    /// Seed of the segment lengths.
    pub seed: u64,
    /// Shortest segment.
    pub min_segment: u64,
    /// Longest segment.
    pub max_segment: u64,
}

/// `[evaluation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvaluationConfig {
    /// Fixed random initial states per medium for the deterministic score.
    pub score_states: usize,
    /// Seed of those states (the same for every agent).
    pub state_seed: u64,
    /// Steps of each gait record (Figs 3b, 3c).
    pub gait_steps: u64,
    /// Steps of each test schedule (Figs 4a, 4b, 5).
    pub steps: u64,
    /// Fig 4a.
    pub fig4a: PeriodicTest,
    /// Fig 4b.
    pub fig4b: PeriodicTest,
    /// Fig 5.
    pub fig5: RandomTest,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        Self {
            score_states: 100,
            state_seed: 7,
            gait_steps: 60,
            steps: 5000,
            fig4a: PeriodicTest { period: 1000, friction_fraction: 0.1 },
            fig4b: PeriodicTest { period: 1000, friction_fraction: 0.5 },
            fig5: RandomTest { seed: 5, min_segment: 200, max_segment: 1200 },
        }
    }
}

/// The largest sizes a configuration may ask for (checked by [`ExperimentConfig::check`]
/// before any work starts; a user-typed size beyond them is an error naming the key and the
/// limit, never an allocation failure hours into a run).
pub mod limits {
    /// `run.seeds`.
    pub const SEEDS: u64 = 1000;
    /// `run.threads` (and `--threads`).
    pub const THREADS: u64 = 256;
    /// `training.episodes`.
    pub const EPISODES: u64 = 10_000_000;
    /// `training.episode_steps`.
    pub const EPISODE_STEPS: u64 = 1_000_000;
    /// `training.update_every` (a rollout is held in memory).
    pub const UPDATE_EVERY: u64 = 10_000_000;
    /// `evaluation.score_states`.
    pub const SCORE_STATES: u64 = 100_000;
    /// `evaluation.steps` and `evaluation.gait_steps`.
    pub const TEST_STEPS: u64 = 100_000_000;
}

/// A checked configuration: what every driver takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    cfg: ExperimentConfig,
    params: Params,
    ppo: microbot_rl::config::Checked,
    switching: context_ppo::params::Checked,
    detector: context_detect::params::Checked,
    ensemble: context_ensemble::params::Checked,
    linear: LinearParams,
}

impl Experiment {
    /// The configuration as written.
    pub fn config(&self) -> &ExperimentConfig {
        &self.cfg
    }
    /// The checked robot parameters.
    pub fn params(&self) -> Params {
        self.params
    }
    /// The checked PPO configuration of every learner (each gets its own seed).
    pub fn ppo(&self) -> &microbot_rl::config::Checked {
        &self.ppo
    }
    /// The checked rules of the detecting agent's learners (`training.update_every`,
    /// `detection.drop_after_change`, `detection.new_context_policy`).
    pub fn switching(&self) -> context_ppo::params::Checked {
        self.switching
    }
    /// The checked detector parameters of the detecting agents.
    pub fn detector(&self) -> &context_detect::params::Checked {
        &self.detector
    }
    /// A fresh partial model of the configured kind (`detection.partial_model`), from the checked
    /// `[detection.ensemble]` or `[detection.linear]` parameters, its streams seeded by `seed`.
    pub fn partial_model(&self, seed: u64) -> Result<crate::models::AnyModel, context_detect::DetectError> {
        self.cfg.detection.partial_model.build(&self.ensemble, self.linear, seed)
    }
    /// The same experiment with another partial model (for the ablation jobs).
    pub fn with_partial_model(&self, model: PartialModelKind) -> Experiment {
        let mut cfg = self.cfg.clone();
        cfg.detection.partial_model = model;
        Experiment { cfg, ..self.clone() }
    }

    /// Number of worker threads to use.
    pub fn threads(&self) -> usize {
        match self.cfg.run.threads {
            0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            n => n,
        }
    }
}

impl ExperimentConfig {
    /// Parse TOML (unknown keys are errors naming the key).
    pub fn from_toml(text: &str) -> Result<Self, ExperimentError> {
        toml::from_str(text).map_err(|e| ExperimentError::Config(e.message().to_string() + &span_hint(text, &e)))
    }

    /// Read the `config.toml` of a run folder: a file that is missing, empty (a run always writes
    /// every key) or invalid is an error naming the file.
    pub fn from_run_folder(dir: &std::path::Path) -> Result<Self, ExperimentError> {
        let path = dir.join("config.toml");
        let text =
            std::fs::read_to_string(&path).map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
        let corrupt = |reason: String| ExperimentError::Corrupt { path: path.clone(), reason };
        if text.trim().is_empty() {
            return Err(corrupt("the file is empty (a run writes its whole configuration here)".into()));
        }
        Self::from_toml(&text).map_err(|e| corrupt(e.to_string()))
    }

    /// The configuration as TOML (what `config.toml` of an output folder holds).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("every field is representable in TOML")
    }

    /// Validate every value, naming the offending key.
    pub fn check(&self) -> Result<Experiment, ExperimentError> {
        let bad = |key: &str, why: &str| Err(ExperimentError::Config(format!("{key}: {why}")));
        let (r, t, e) = (&self.run, &self.training, &self.evaluation);
        if r.seeds == 0 {
            return bad("run.seeds", "must be at least 1");
        }
        // Sizes are bounded before any work starts (docs/experiments.md, *Limits*).
        for (key, value, max) in [
            ("run.seeds", r.seeds as u64, limits::SEEDS),
            ("run.threads", r.threads as u64, limits::THREADS),
            ("training.episodes", t.episodes, limits::EPISODES),
            ("training.episode_steps", t.episode_steps, limits::EPISODE_STEPS),
            ("training.update_every", t.update_every as u64, limits::UPDATE_EVERY),
            ("evaluation.score_states", e.score_states as u64, limits::SCORE_STATES),
            ("evaluation.steps", e.steps, limits::TEST_STEPS),
            ("evaluation.gait_steps", e.gait_steps, limits::TEST_STEPS),
        ] {
            if value > max {
                return bad(key, &format!("at most {max}, got {value}"));
            }
        }
        if t.episodes == 0 {
            return bad("training.episodes", "must be at least 1");
        }
        if t.episode_steps == 0 {
            return bad("training.episode_steps", "must be at least 1");
        }
        if t.switch_every_episodes == 0 {
            return bad("training.switch_every_episodes", "must be at least 1");
        }
        if t.update_every < 2 {
            return bad("training.update_every", "must be at least 2 transitions");
        }
        if self.ppo.minibatch_size > t.update_every {
            return bad("ppo.minibatch_size", "must not exceed training.update_every");
        }
        if e.score_states == 0 {
            return bad("evaluation.score_states", "must be at least 1");
        }
        if e.steps == 0 || e.gait_steps == 0 {
            return bad("evaluation.steps", "evaluation.steps and evaluation.gait_steps must be at least 1");
        }
        for (key, p) in [("evaluation.fig4a", &e.fig4a), ("evaluation.fig4b", &e.fig4b)] {
            if p.period < 2 {
                return bad(&format!("{key}.period"), "must be at least 2 steps");
            }
            if !(0.0..=1.0).contains(&p.friction_fraction) {
                return bad(&format!("{key}.friction_fraction"), "must lie in [0, 1]");
            }
        }
        if e.fig5.min_segment == 0 || e.fig5.max_segment < e.fig5.min_segment {
            return bad("evaluation.fig5", "need 1 ≤ min_segment ≤ max_segment");
        }
        let d = &self.detection;
        for (i, m) in std::iter::once(&d.partial_model).chain(&d.ablation).enumerate() {
            let key =
                if i == 0 { "detection.partial_model".to_string() } else { format!("detection.ablation[{}]", i - 1) };
            if let PartialModelKind::Polynomial { degree } | PartialModelKind::Kinematic { degree } = m
                && *degree > 6
            {
                return bad(&format!("{key}.degree"), "at most 6");
            }
            if d.ablation[..i.saturating_sub(1)].contains(m) || (i > 0 && *m == d.partial_model) {
                return bad(&key, &format!("`{}` is listed twice (main model and ablations must differ)", m.label()));
            }
        }
        let params = self.robot.check().map_err(|err| ExperimentError::Config(format!("robot: {err}")))?;
        let ppo = self.ppo.check().map_err(|err| ExperimentError::Config(format!("ppo: {err}")))?;
        let switching = context_ppo::SwitchingParams {
            update_every: t.update_every,
            drop_after_change: self.detection.drop_after_change,
            new_context: self.detection.new_context_policy,
        }
        .check()
        .map_err(|err| ExperimentError::Config(format!("training/detection: {err}")))?;
        let detector = self
            .detection
            .detector
            .check()
            .map_err(|err| ExperimentError::Config(format!("detection.detector: {err}")))?;
        let ensemble =
            d.ensemble.check().map_err(|err| ExperimentError::Config(format!("detection.ensemble: {err}")))?;
        let linear = d.linear.check().map_err(|err| ExperimentError::Config(format!("detection.linear: {err}")))?;
        for m in std::iter::once(&d.partial_model).chain(&d.ablation) {
            m.build(&ensemble, linear, 0)
                .map_err(|err| ExperimentError::Config(format!("detection.{}: {err}", m.name())))?;
        }
        Ok(Experiment { cfg: self.clone(), params, ppo, switching, detector, ensemble, linear })
    }
}

/// ` (line L)` for a TOML error with a span.
fn span_hint(text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => format!(" (line {})", text[..span.start.min(text.len())].matches('\n').count() + 1),
        None => String::new(),
    }
}
