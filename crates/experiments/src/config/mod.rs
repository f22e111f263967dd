//! The experiment configuration: one TOML file describes a whole reproduction.
//!
//! Every key has the paper's value as its default (`configs/paper.toml` writes them all out, with
//! a comment per knob; [`ExperimentConfig::default`] equals it, and a key left out of `[ppo]`,
//! `[detection.detector]` or `[detection.ensemble]` takes the paper's value, not the library's); unknown keys are rejected by serde with the key named, and
//! [`ExperimentConfig::check`] rejects out-of-range values naming the key (`training.episodes`,
//! `ppo.gamma`, …). A checked [`Experiment`] is what the drivers take.
//!
//! * this module — the schema: [`ExperimentConfig`] and its sections, TOML in and out;
//! * [`media`] — `[[media]]`, each checked into a [`MediumDef`](crate::world::MediumDef);
//! * [`schedules`] — the test schedules `[[evaluation.tests]]`;
//! * [`study`] — `[study]`, the studies run on the trained agents;
//! * [`profiles`] — the shipped profiles, and `extends`: a profile that says only what differs;
//! * [`limits`] — the largest sizes a configuration may ask for;
//! * [`experiment`] — [`ExperimentConfig::check`] and the checked [`Experiment`];
//! * [`adaptive`] — the checked rules of the `adaptive` kind, [`AdaptiveRules`].

pub mod adaptive;
pub mod experiment;
pub mod limits;
pub mod media;
pub mod profiles;
pub mod schedules;
pub mod study;

use context_detect::{DetectorParams, LinearParams};
use context_ensemble::EnsembleParams;
use context_ppo::NewContext;
use microbot_physics::RobotParams;
use microbot_rl::PpoParams;
use serde::{Deserialize, Serialize};

pub use adaptive::{AdaptiveFamily, AdaptiveRules};
pub use experiment::Experiment;
pub use media::{MediumConfig, MediumPhysics};
pub use schedules::{LearnContexts, ScheduleConfig, TestConfig, TestDef};
pub use study::{DetectorOverrides, StudyConfig, StudyPlan};

use crate::ExperimentError;
use crate::world::PartialModelKind;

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
    /// PPO hyper-parameters shared by every learner (`microbot_rl::PpoParams`; its `seed` is
    /// ignored: each learner's seed derives from `run.base_seed`). Keys a configuration leaves
    /// out take the paper's values ([`paper_ppo`]), not the library's CleanRL defaults.
    #[serde(deserialize_with = "ppo_over_paper")]
    pub ppo: PpoParams,
    /// The context-detecting agent: detector and partial models.
    pub detection: DetectionConfig,
    /// Scores, gaits and the test schedules.
    pub evaluation: EvaluationConfig,
    /// A study run on the trained agents after the reproduction ([`study`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<StudyConfig>,
}

/// The paper's configuration, `configs/paper.toml` (a test holds the two equal).
impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            spheres: 3,
            run: RunConfig::default(),
            robot: RobotParams::default(),
            media: MediumConfig::paper(),
            training: TrainingConfig::default(),
            ppo: paper_ppo(),
            detection: DetectionConfig::default(),
            evaluation: EvaluationConfig::default(),
            study: None,
        }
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
    /// Seeds per agent kind (the paper: 5; the paper profile: 10).
    pub seeds: usize,
    /// Every random stream derives from this.
    pub base_seed: u64,
    /// Worker threads for the (kind, seed) jobs; 0 = one per core. Results do not depend on it.
    pub threads: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self { label: "paper".into(), smoke: false, seeds: 10, base_seed: 2023, threads: 0 }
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
    /// Media outside the cycle that get a specialist too (by name; default none): the reference
    /// for a medium the cycling agents never train in (the never-seen-medium study).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub specialists: Vec<String>,
    /// Steps the baseline `history` remembers (its observation: the arm lengths and, of each of
    /// the last this many steps, the lengths, the applied rates and the reward; paper: 1, the
    /// best of a sweep over 1, 4 and 16). 0: no `history` agent.
    pub history_steps: usize,
    /// Train `oracle_fresh` too: the oracle with every learner initialised apart from the start
    /// (paper: true).
    pub fresh_oracle: bool,
    /// Train `oracle_contact` too: the oracle told, at deployment, the training medium most of
    /// its spheres stand in rather than the schedule's medium (default: false).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub contact_oracle: bool,
    /// The memory kinds (`history`, `recurrent`) learn from rewards divided by their running
    /// root mean square over about this many steps (default: none, raw rewards). No medium label
    /// enters it; with a horizon shorter than a medium's stay it follows each medium's scale.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reward_scale_horizon: Option<u64>,
    /// `[training.recurrent]`: train the `recurrent` kind, one GRU policy through the switches
    /// (default: none; its PPO settings are `[ppo]`'s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recurrent: Option<RecurrentConfig>,
}

/// `[training.recurrent]`: the `recurrent` kind's torso (`microbot_rl::recurrent`); `[ppo]`'s
/// `minibatch_size` counts steps, `minibatch_size / bptt_len` sequences per minibatch.
///
/// ```
/// use experiments::config::ExperimentConfig;
/// let cfg = ExperimentConfig::from_toml("[training.recurrent]\ngru_hidden = 32").unwrap();
/// let r = cfg.training.recurrent.unwrap();
/// assert_eq!((r.gru_hidden, r.bptt_len, r.shared_torso, r.reward_scale_horizon), (32, 32, false, None));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecurrentConfig {
    /// Hidden units of the GRU (default 64).
    pub gru_hidden: usize,
    /// Steps of a training sequence (default 32).
    pub bptt_len: usize,
    /// One GRU for both heads (default: one each).
    pub shared_torso: bool,
    /// The recurrent kind's own running reward scale horizon, in place of
    /// `training.reward_scale_horizon` (default: none, training's), so that one run holds each
    /// memory kind at its own tuned setting.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reward_scale_horizon: Option<u64>,
}

impl Default for RecurrentConfig {
    fn default() -> Self {
        Self { gru_hidden: 64, bptt_len: 32, shared_torso: false, reward_scale_horizon: None }
    }
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self {
            episodes: 20_000,
            episode_steps: 100,
            switch_every_episodes: 100,
            cycle: vec!["viscous".into(), "friction".into()],
            update_every: 2000,
            specialists: vec![],
            history_steps: 1,
            fresh_oracle: true,
            contact_oracle: false,
            reward_scale_horizon: None,
            recurrent: None,
        }
    }
}

/// `[detection]`: the detector and its partial models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectionConfig {
    /// The MCUSUM detector (`context_detect::DetectorParams`). Fields a configuration leaves out
    /// take Alegre et al.'s values (`DetectorParams::mbcd()`, in the robot's units), not the
    /// library's defaults for unknown streams.
    #[serde(deserialize_with = "detector_over_mbcd")]
    pub detector: DetectorParams,
    /// Which partial model each context has.
    pub partial_model: PartialModelKind,
    /// The ensemble's hyper-parameters (`context_ensemble::EnsembleParams`; its `seed` is
    /// ignored: it derives from the job's seed). Keys left out take the paper's values
    /// ([`paper_ensemble`]).
    #[serde(deserialize_with = "ensemble_over_paper")]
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
    /// Seeds of each ablation: the first this many seed indices, at most `run.seeds` (paper: 5).
    pub ablation_seeds: usize,
    /// `[detection.adaptive]`: the project's own detecting kind, `adaptive`, trained and tested
    /// beside `cd` when the table is present (absent, the default: no such kind; written out
    /// only when present, so that the runs before it existed keep their job files).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<AdaptiveConfig>,
}

/// `[detection.adaptive]`: the rules the `adaptive` kind adds to the detecting agent's
/// (docs/context-detection.md, *The adaptive agent*). Every rule is on by default; the kind's
/// detector, partial models, learners and seeds are the detecting agent's.
///
/// ```
/// use experiments::config::{AdaptiveConfig, ExperimentConfig};
/// let cfg = ExperimentConfig::from_toml("[detection.adaptive]\nprobe_steps = 100\n").unwrap();
/// assert_eq!(cfg.detection.adaptive, Some(AdaptiveConfig { probe_steps: 100, ..AdaptiveConfig::default() }));
/// let exp = cfg.check().unwrap();
/// let detector = exp.adaptive().unwrap().detector().params();
/// assert!(detector.recognise_while_untrusted && detector.reuse_untrusted);
/// assert!(ExperimentConfig::from_toml("[detection.adaptive]\nprobe = 1\n").is_err(), "unknown key");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaptiveConfig {
    /// At a new context while two or more are known, each known policy acts this many steps
    /// with its mean action and the new context copies the one that earned most
    /// (`context_ppo`'s rule 6; default 200; 0 copies the acting one, as MBCD).
    pub probe_steps: usize,
    /// While the current context is untrusted, a trusted one that explains the stream again
    /// takes over (`context_detect`'s `recognise_while_untrusted`; default true).
    pub recognise_while_untrusted: bool,
    /// While a context is untrusted, a new-context alarm re-selects it instead of opening
    /// another (`context_detect`'s `reuse_untrusted`), and the re-selected context is probed as
    /// a new one is, its own policy among the candidates (`context_ppo`'s `probe_untrusted`;
    /// default true).
    pub reuse_untrusted: bool,
    /// At deployment, learn in the contexts opened there and never in the trained ones, in
    /// every test, frozen or learning (default true; false: as the test says, as `cd`).
    pub learn_opened: bool,
    /// Also train the kind with each of these rules left out in turn (`adaptive_no_probe`,
    /// `adaptive_no_recognise`, `adaptive_no_reuse`, `adaptive_no_learn_opened`; default
    /// false). It changes no other kind's training: it is no part of a job's key.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub leave_one_out: bool,
}

impl Default for AdaptiveConfig {
    fn default() -> Self {
        Self {
            probe_steps: 200,
            recognise_while_untrusted: true,
            reuse_untrusted: true,
            learn_opened: true,
            leave_one_out: false,
        }
    }
}

/// The paper's PPO settings: CleanRL's defaults (`PpoParams::default()`) but for ReLU, a constant
/// learning rate and burn's flex device, as `configs/paper.toml` writes them (and says why).
///
/// ```
/// use microbot_rl::{Activation, PpoParams};
/// let ppo = experiments::config::paper_ppo();
/// assert_eq!((ppo.activation, ppo.anneal_lr), (Activation::Relu, false));
/// assert_eq!(ppo.gamma, PpoParams::default().gamma);
/// ```
pub fn paper_ppo() -> PpoParams {
    PpoParams {
        activation: microbot_rl::Activation::Relu,
        anneal_lr: false,
        total_updates: 1000,
        backend: microbot_rl::Backend::Flex,
        ..PpoParams::default()
    }
}

/// The paper's ensemble: `EnsembleParams::default()` (MBCD's, smaller members) on burn's flex
/// device.
///
/// ```
/// assert_eq!(experiments::config::paper_ensemble().backend, context_ensemble::Backend::Flex);
/// ```
pub fn paper_ensemble() -> EnsembleParams {
    EnsembleParams { backend: context_ensemble::Backend::Flex, ..EnsembleParams::default() }
}

/// A section's table laid over the defaults `base` by the one merge rule of configurations
/// (the profiles' [`profiles::lay_over`]): the keys given replace the base's, the others keep
/// them (unknown keys are still refused by the section's type).
fn over_defaults<'de, D, T>(d: D, base: T) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Serialize + serde::de::DeserializeOwned,
{
    use serde::de::Error;
    let given = toml::Table::deserialize(d)?;
    let mut table = toml::Table::try_from(base).map_err(D::Error::custom)?;
    profiles::lay_over(&mut table, given);
    toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| D::Error::custom(e.message()))
}

/// `[detection.detector]` laid over `DetectorParams::mbcd()`.
fn detector_over_mbcd<'de, D: serde::Deserializer<'de>>(d: D) -> Result<DetectorParams, D::Error> {
    over_defaults(d, DetectorParams::mbcd())
}

/// `[ppo]` laid over [`paper_ppo`].
fn ppo_over_paper<'de, D: serde::Deserializer<'de>>(d: D) -> Result<PpoParams, D::Error> {
    over_defaults(d, paper_ppo())
}

/// `[detection.ensemble]` laid over [`paper_ensemble`].
fn ensemble_over_paper<'de, D: serde::Deserializer<'de>>(d: D) -> Result<EnsembleParams, D::Error> {
    over_defaults(d, paper_ensemble())
}

impl Default for DetectionConfig {
    fn default() -> Self {
        Self {
            detector: DetectorParams::mbcd(),
            partial_model: PartialModelKind::Ensemble,
            ensemble: paper_ensemble(),
            linear: LinearParams::default(),
            new_context_policy: NewContext::Copy,
            drop_after_change: true,
            ablation: vec![PartialModelKind::Polynomial { degree: 3 }, PartialModelKind::Kinematic { degree: 2 }],
            ablation_seeds: 5,
            adaptive: None,
        }
    }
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
    /// Keep learning during the tests (default false: the paper's tests are frozen — the mean
    /// action acts and no learner changes). With learning the agents act with their sampled
    /// actions, store every transition and update every `training.update_every`, as in training.
    /// A test's own `learn` overrides it. (Written out only when true, so that the runs before
    /// the setting existed keep their job files.)
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub learn: bool,
    /// Which contexts learn in a learning test (`all` or `opened`; a test's own
    /// `learn_contexts` overrides it; written out only when not `all`).
    #[serde(skip_serializing_if = "LearnContexts::is_all")]
    pub learn_contexts: LearnContexts,
    /// At deployment — the tests and the studies, never training — a detecting agent that opens
    /// a context while it knows two or more probes its known policies for this many steps each
    /// and starts the new context as a copy of the one that earned most (`context_ppo`'s rule 6,
    /// `SwitchingParams::probe_steps`); 0, the default, is MBCD's rule: a copy of the acting one.
    /// Written out only when not 0, so that the runs before the setting existed keep their job
    /// files; a study that sets it runs on another run's agents (it is not part of training).
    #[serde(skip_serializing_if = "is_zero")]
    pub probe_steps: usize,
    /// Record, beside each test's displacement over the ground, the displacement relative to the
    /// background flow (the traces' column `relative`: the displacement minus what the flow
    /// carried the centroid). The reward stays the displacement over the ground. Written out only
    /// when true.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub relative_displacement: bool,
    /// The test schedules (default: the paper's Figs 4a, 4b and 5).
    pub tests: Vec<TestConfig>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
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
            learn: false,
            learn_contexts: LearnContexts::All,
            probe_steps: 0,
            relative_displacement: false,
            tests: vec![
                TestConfig {
                    name: "fig4a".into(),
                    title: "Fig 4a: periodic switching, 10% friction".into(),
                    schedule: cycle(900, 100),
                    steps: None,
                    learn: None,
                    learn_contexts: None,
                },
                TestConfig {
                    name: "fig4b".into(),
                    title: "Fig 4b: periodic switching, 50% friction".into(),
                    schedule: cycle(500, 500),
                    steps: None,
                    learn: None,
                    learn_contexts: None,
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
                    steps: None,
                    learn: None,
                    learn_contexts: None,
                },
            ],
        }
    }
}

impl ExperimentConfig {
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
}

/// ` (line L)` for a TOML error with a span.
fn span_hint(text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => format!(" (line {})", text[..span.start.min(text.len())].matches('\n').count() + 1),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `[detection.detector]` section that names one key keeps MBCD's values for the others
    /// (the robot's units), not the library's defaults for unknown streams; unknown keys are
    /// still refused.
    #[test]
    fn detector_section_is_laid_over_mbcd() {
        let cfg = ExperimentConfig::from_toml("[detection.detector]\nthreshold = 50.0\n").unwrap();
        assert_eq!(cfg.detection.detector, DetectorParams { threshold: 50.0, ..DetectorParams::mbcd() });
        let cfg = ExperimentConfig::from_toml("[run]\nseeds = 2\n").unwrap();
        assert_eq!(cfg.detection.detector, DetectorParams::mbcd());
        assert!(ExperimentConfig::from_toml("[detection.detector]\nthreshhold = 50.0\n").is_err());
        let back = ExperimentConfig::from_toml(&cfg.to_toml()).unwrap();
        assert_eq!(back, cfg);
    }
}
