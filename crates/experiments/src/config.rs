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
use crate::env::{MediumDef, MediumIx, Schedule};
use crate::models::PartialModelKind;
use microbot_physics::{Contact, Medium};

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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Spheres of the robot (the paper: 3); the policy drives `spheres − 1` arms.
    pub spheres: usize,
    /// Seeds, labels, threads.
    pub run: RunConfig,
    /// The robot (`microbot_physics::RobotParams`).
    pub robot: RobotParams,
    /// `[[media]]`: the named media the schedules refer to (default: the paper's `viscous` and
    /// `friction`).
    pub media: Vec<MediumConfig>,
    /// Training schedule of every agent.
    pub training: TrainingConfig,
    /// PPO hyper-parameters shared by every learner (`microbot_rl::PpoConfig`; its `seed` is
    /// ignored: each learner's seed derives from `run.base_seed`).
    pub ppo: PpoConfig,
    /// The context-detecting agent: detector and partial models.
    pub detection: DetectionConfig,
    /// Scores, gaits and the test schedules.
    pub evaluation: EvaluationConfig,
    /// A study run on the trained agents after the reproduction (`crate::study`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<crate::study::StudyConfig>,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            spheres: 3,
            run: RunConfig::default(),
            robot: RobotParams::default(),
            media: MediumConfig::paper(),
            training: TrainingConfig::default(),
            ppo: PpoConfig::default(),
            detection: DetectionConfig::default(),
            evaluation: EvaluationConfig::default(),
            study: None,
        }
    }
}

/// The physics of a `[[media]]` entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MediumKind {
    /// Viscous fluid (1D Oseen, force-free).
    Viscous,
    /// Dry Coulomb friction (`coefficients`, default 1 on every sphere).
    Friction,
    /// Per-sphere `contacts` (`fluid`, `substrate`, `both`: a lubricated substrate is `both`) and
    /// `coefficients`.
    Mixed,
    /// Regions along x: `boundaries` and one contact per region (`regions`), `coefficients`.
    Interface,
}

/// `[[media]]`: one named medium.
///
/// ```
/// use experiments::config::ExperimentConfig;
/// let cfg = ExperimentConfig::from_toml(
///     "[[media]]\nname = \"fluid\"\nkind = \"viscous\"\n\
///      [[media]]\nname = \"shore\"\nkind = \"interface\"\nboundaries = [0.0]\nregions = [\"fluid\", \"substrate\"]\n\
///      [training]\ncycle = [\"fluid\"]\n\
///      [[evaluation.tests]]\nname = \"crossing\"\ntitle = \"crossing\"\nschedule = { kind = \"fixed\", medium = \"shore\" }\n",
/// )
/// .unwrap();
/// let exp = cfg.check().unwrap();
/// assert_eq!(exp.media()[1].medium.name(), "interface");
/// // A medium the schedules do not know is named with its key:
/// let err = ExperimentConfig::from_toml("[training]\ncycle = [\"honey\"]\n").unwrap().check().unwrap_err();
/// assert!(err.to_string().contains("training.cycle[0]") && err.to_string().contains("honey"), "{err}");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediumConfig {
    /// How schedules refer to it (letters, digits, `_`, `-`).
    pub name: String,
    /// Its physics.
    pub kind: MediumKind,
    /// What figures call it (default: from the kind).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Per-sphere friction coefficients `Fc_i > 0` (friction, mixed, interface; default 1 each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<Vec<f64>>,
    /// Per-sphere contacts (mixed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<Contact>>,
    /// Region boundaries along x, strictly increasing (interface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundaries: Option<Vec<f64>>,
    /// One contact per region (interface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regions: Option<Vec<Contact>>,
    /// `k_BT` of the Brownian noise in this medium, scaled units (default 0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kt: f64,
}

/// A medium's or test's name: 1 to 64 letters, digits, `_` or `-` (it names files and columns).
fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.len() <= 64 && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl MediumConfig {
    /// A medium of `kind` named `name` with every option at its default.
    pub fn new(name: &str, kind: MediumKind) -> Self {
        Self {
            name: name.into(),
            kind,
            description: None,
            coefficients: None,
            contacts: None,
            boundaries: None,
            regions: None,
            kt: 0.0,
        }
    }

    /// The paper's media: `viscous` and `friction`.
    pub fn paper() -> Vec<MediumConfig> {
        vec![MediumConfig::new("viscous", MediumKind::Viscous), MediumConfig::new("friction", MediumKind::Friction)]
    }

    /// The checked medium for a robot of `n` spheres; errors name `key` (`media[i]`).
    fn check(&self, key: &str, n: usize, params: Params) -> Result<MediumDef, ExperimentError> {
        let bad = |field: &str, why: String| Err(ExperimentError::Config(format!("{key}.{field}: {why}")));
        if !valid_name(&self.name) {
            return bad("name", format!("{:?}: 1 to 64 letters, digits, `_` or `-`", crate::csvio::shown(&self.name)));
        }
        let unused = |field: &str, set: bool| -> Result<(), ExperimentError> {
            if set {
                return Err(ExperimentError::Config(format!(
                    "{key}.{field}: not used by a `{}` medium",
                    serde_json::to_value(self.kind)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default()
                )));
            }
            Ok(())
        };
        let coefficients = self.coefficients.clone().unwrap_or_else(|| vec![1.0; n]);
        let (medium, description) = match self.kind {
            MediumKind::Viscous => {
                unused("coefficients", self.coefficients.is_some())?;
                unused("contacts", self.contacts.is_some())?;
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                (Medium::Viscous, "viscous fluid")
            }
            MediumKind::Friction => {
                unused("contacts", self.contacts.is_some())?;
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                (Medium::Friction { coefficients }, "dry friction")
            }
            MediumKind::Mixed => {
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                let Some(contacts) = self.contacts.clone() else {
                    return bad("contacts", "a mixed medium needs one contact per sphere".into());
                };
                (Medium::Mixed { contacts, coefficients }, "mixed contacts")
            }
            MediumKind::Interface => {
                unused("contacts", self.contacts.is_some())?;
                let (Some(boundaries), Some(regions)) = (self.boundaries.clone(), self.regions.clone()) else {
                    return bad("boundaries", "an interface needs `boundaries` and `regions`".into());
                };
                (Medium::Interface { boundaries, regions, coefficients }, "interface")
            }
        };
        if !(self.kt.is_finite() && self.kt >= 0.0) {
            return bad("kt", format!("must be finite and ≥ 0, got {}", self.kt));
        }
        microbot_physics::Simulator::new(params, medium.clone(), n)
            .and_then(|s| s.with_thermal_noise(self.kt, 0))
            .map_err(|e| ExperimentError::Config(format!("{key} ({}): {e}", self.name)))?;
        let description = self.description.clone().unwrap_or_else(|| description.into());
        Ok(MediumDef { name: self.name.clone(), description, medium, kt: self.kt })
    }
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainingConfig {
    /// Training episodes per agent (paper: 2·10⁴).
    pub episodes: u64,
    /// Steps per episode (paper: 100).
    pub episode_steps: u64,
    /// The detecting agent's medium changes every this many episodes (paper: 100).
    pub switch_every_episodes: u64,
    /// The media the detecting agent trains in, in turn (by name; paper: `["viscous",
    /// "friction"]`). Each distinct one also has its specialist, trained in it alone.
    pub cycle: Vec<String>,
    /// A learner updates once it holds this many transitions (paper: 20 episodes = 2000).
    pub update_every: usize,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self {
            episodes: 20_000,
            episode_steps: 100,
            switch_every_episodes: 100,
            cycle: vec!["viscous".into(), "friction".into()],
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
    /// Where the tests' robot starts: `x` of its first sphere (an interface is crossed from it).
    pub start_x: f64,
    /// The test schedules (default: the paper's Figs 4a, 4b and 5).
    pub tests: Vec<TestConfig>,
}

impl Default for EvaluationConfig {
    fn default() -> Self {
        let cycle =
            |v: u64, f: u64| ScheduleConfig::Cycle { segments: vec![("viscous".into(), v), ("friction".into(), f)] };
        Self {
            score_states: 100,
            state_seed: 7,
            gait_steps: 60,
            steps: 5000,
            start_x: 0.0,
            tests: vec![
                TestConfig {
                    name: "fig4a".into(),
                    title: "Fig 4a: periodic switching, 10% friction".into(),
                    schedule: cycle(900, 100),
                },
                TestConfig {
                    name: "fig4b".into(),
                    title: "Fig 4b: periodic switching, 50% friction".into(),
                    schedule: cycle(500, 500),
                },
                TestConfig {
                    name: "fig5".into(),
                    title: "Fig 5: non-periodic switching".into(),
                    schedule: ScheduleConfig::Random {
                        media: vec!["viscous".into(), "friction".into()],
                        seed: 5,
                        min_segment: 200,
                        max_segment: 1200,
                    },
                },
            ],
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
    /// `[[media]]` entries.
    pub const MEDIA: u64 = 64;
    /// `training.cycle` entries, test schedule segments and media.
    pub const SEGMENTS: u64 = 100_000;
    /// `[[evaluation.tests]]` entries.
    pub const TESTS: u64 = 64;
}

/// A checked configuration: what every driver takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    cfg: ExperimentConfig,
    params: Params,
    media: Vec<MediumDef>,
    cycle: Vec<MediumIx>,
    training_media: Vec<MediumIx>,
    tests: Vec<TestDef>,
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
    /// Spheres of the robot.
    pub fn spheres(&self) -> usize {
        self.cfg.spheres
    }
    /// Arms of the robot (`spheres − 1`): the policy's observation and action dimension.
    pub fn arms(&self) -> usize {
        self.cfg.spheres - 1
    }
    /// The media, in `[[media]]` order (schedules index them).
    pub fn media(&self) -> &[MediumDef] {
        &self.media
    }
    /// The medium named `name`.
    pub fn medium_index(&self, name: &str) -> Option<MediumIx> {
        self.media.iter().position(|m| m.name == name)
    }
    /// The detecting agent's training cycle (`training.cycle`).
    pub fn cycle(&self) -> &[MediumIx] {
        &self.cycle
    }
    /// The distinct media of the training cycle, in order of first appearance: each has a
    /// specialist, a score and a gait.
    pub fn training_media(&self) -> &[MediumIx] {
        &self.training_media
    }
    /// The test schedules.
    pub fn tests(&self) -> &[TestDef] {
        &self.tests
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
        self.cfg.detection.partial_model.build(self.arms(), &self.ensemble, self.linear, seed)
    }
    /// The same experiment with Brownian noise of strength `kt` in every medium (the noise study;
    /// docs/physics.md §6).
    pub fn with_kt(&self, kt: f64) -> Experiment {
        let mut exp = self.clone();
        for (m, c) in exp.media.iter_mut().zip(&mut exp.cfg.media) {
            m.kt = kt;
            c.kt = kt;
        }
        exp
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
        let (media, cycle, training_media, tests) = self.check_media(params)?;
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
            m.build(self.spheres - 1, &ensemble, linear, 0)
                .map_err(|err| ExperimentError::Config(format!("detection.{}: {err}", m.name())))?;
        }
        let exp = Experiment {
            cfg: self.clone(),
            params,
            media,
            cycle,
            training_media,
            tests,
            ppo,
            switching,
            detector,
            ensemble,
            linear,
        };
        if let Some(study) = &self.study {
            study.check(&exp)?;
        }
        Ok(exp)
    }

    /// The media, the training cycle, its distinct media and the tests, every name resolved.
    #[allow(clippy::type_complexity)]
    fn check_media(
        &self,
        params: Params,
    ) -> Result<(Vec<MediumDef>, Vec<MediumIx>, Vec<MediumIx>, Vec<TestDef>), ExperimentError> {
        let bad = |key: &str, why: String| Err(ExperimentError::Config(format!("{key}: {why}")));
        let n = self.spheres;
        if !(3..=microbot_physics::MAX_SPHERES).contains(&n) {
            return bad("spheres", format!("must be in 3..={}, got {n}", microbot_physics::MAX_SPHERES));
        }
        for (key, len, max) in [
            ("media", self.media.len() as u64, limits::MEDIA),
            ("training.cycle", self.training.cycle.len() as u64, limits::SEGMENTS),
            ("evaluation.tests", self.evaluation.tests.len() as u64, limits::TESTS),
        ] {
            if len > max {
                return bad(key, format!("at most {max} entries, got {len}"));
            }
        }
        if self.media.is_empty() {
            return bad("media", "at least one medium".into());
        }
        let mut media = vec![];
        for (i, m) in self.media.iter().enumerate() {
            let def = m.check(&format!("media[{i}]"), n, params)?;
            if media.iter().any(|d: &MediumDef| d.name == def.name) {
                return bad(&format!("media[{i}].name"), format!("`{}` is defined twice", def.name));
            }
            media.push(def);
        }
        let find = |key: String, name: &str| -> Result<MediumIx, ExperimentError> {
            media.iter().position(|m| m.name == name).ok_or_else(|| {
                let known: Vec<&str> = media.iter().map(|m| m.name.as_str()).collect();
                ExperimentError::Config(format!(
                    "{key}: no medium named `{}` (the media are {known:?})",
                    crate::csvio::shown(name)
                ))
            })
        };
        if self.training.cycle.is_empty() {
            return bad("training.cycle", "at least one medium".into());
        }
        let cycle = self
            .training
            .cycle
            .iter()
            .enumerate()
            .map(|(i, name)| find(format!("training.cycle[{i}]"), name))
            .collect::<Result<Vec<_>, _>>()?;
        let mut training_media = vec![];
        for &m in &cycle {
            if !training_media.contains(&m) {
                training_media.push(m);
            }
        }
        let e = &self.evaluation;
        if !e.start_x.is_finite() || e.start_x.abs() > 1e6 {
            return bad("evaluation.start_x", format!("must be finite and within ±1e6, got {}", e.start_x));
        }
        let mut tests: Vec<TestDef> = vec![];
        for (i, t) in e.tests.iter().enumerate() {
            let key = format!("evaluation.tests[{i}]");
            if !valid_name(&t.name) {
                return bad(&format!("{key}.name"), "1 to 64 letters, digits, `_` or `-`".into());
            }
            if tests.iter().any(|d| d.name == t.name) || ["fig3a", "fig3b", "fig3c"].contains(&t.name.as_str()) {
                return bad(&format!("{key}.name"), format!("`{}` is taken", t.name));
            }
            let schedule = match &t.schedule {
                ScheduleConfig::Fixed { medium } => {
                    Schedule::Fixed { medium: find(format!("{key}.schedule.medium"), medium)? }
                }
                ScheduleConfig::Cycle { segments } => {
                    if segments.is_empty() || segments.len() as u64 > limits::SEGMENTS {
                        return bad(&format!("{key}.schedule.segments"), format!("1 to {} segments", limits::SEGMENTS));
                    }
                    if segments.iter().all(|s| s.1 == 0) {
                        return bad(&format!("{key}.schedule.segments"), "at least one segment of ≥ 1 step".into());
                    }
                    let segments = segments
                        .iter()
                        .enumerate()
                        .map(|(k, (m, len))| Ok((find(format!("{key}.schedule.segments[{k}]"), m)?, *len)))
                        .collect::<Result<Vec<_>, ExperimentError>>()?;
                    Schedule::Segments { segments }
                }
                ScheduleConfig::Random { media: names, seed, min_segment, max_segment } => {
                    if *min_segment == 0 || max_segment < min_segment {
                        return bad(&format!("{key}.schedule"), "need 1 ≤ min_segment ≤ max_segment".into());
                    }
                    if e.steps / min_segment > limits::SEGMENTS {
                        return bad(
                            &format!("{key}.schedule.min_segment"),
                            format!("evaluation.steps / min_segment must be at most {} segments", limits::SEGMENTS),
                        );
                    }
                    if names.is_empty() || names.len() as u64 > limits::SEGMENTS {
                        return bad(&format!("{key}.schedule.media"), format!("1 to {} media", limits::SEGMENTS));
                    }
                    let ix = names
                        .iter()
                        .enumerate()
                        .map(|(k, m)| find(format!("{key}.schedule.media[{k}]"), m))
                        .collect::<Result<Vec<_>, _>>()?;
                    Schedule::random_segments(*seed, e.steps, *min_segment, *max_segment, &ix)
                }
            };
            tests.push(TestDef { name: t.name.clone(), title: t.title.clone(), schedule });
        }
        Ok((media, cycle, training_media, tests))
    }
}

/// ` (line L)` for a TOML error with a span.
fn span_hint(text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => format!(" (line {})", text[..span.start.min(text.len())].matches('\n').count() + 1),
        None => String::new(),
    }
}
