//! The checked configuration: [`ExperimentConfig::check`] (its own file, `experiment/check.rs`)
//! validates every value, naming the offending key, and resolves every medium and test name into
//! the [`Experiment`] the drivers take; this file holds the [`Experiment`] and its keys.

use context_detect::{DetectorValidParams, LinearValidParams};
use context_ensemble::EnsembleValidParams;
use context_ppo::SwitchingValidParams;
use microbot_physics::RobotValidParams;
use microbot_rl::PpoValidParams;

use super::{
    AdaptiveConfig, AdaptiveFamily, AdaptiveRules, DetectionConfig, EvaluationConfig, ExperimentConfig, RunConfig,
    StudyPlan, TestDef, TrainingConfig,
};
use crate::ExperimentError;
use crate::kinds::AdaptiveRule;
use crate::world::{AnyModel, MediumDef, MediumIx, PartialModelKind};

mod check;

/// A checked configuration: what every driver takes. It holds typed, resolved values only —
/// media and tests resolved to indices, every section checked, the study as its plan — and
/// hands out no raw configuration: [`Experiment::to_toml`] writes the configuration it was
/// checked from, and a variant (another noise level, another partial model) is made from that
/// text, changed and checked again.
///
/// ```
/// use experiments::ExperimentConfig;
/// let exp = ExperimentConfig::profile("quick").unwrap().check().unwrap();
/// assert_eq!((exp.seeds(), exp.episodes(), exp.arms()), (1, 3000, 2));
/// let names: Vec<&str> = exp.training_media().iter().map(|&m| exp.media()[m].name.as_str()).collect();
/// assert_eq!(names, ["viscous", "friction"]);
/// assert_eq!(exp.test("fig4a").unwrap().steps, 5000);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The configuration as checked (what `to_toml` writes and variants start from).
    written: ExperimentConfig,
    spheres: usize,
    label: String,
    smoke: bool,
    seeds: usize,
    base_seed: u64,
    threads: usize,
    episodes: u64,
    episode_steps: u64,
    switch_every_episodes: u64,
    score_states: usize,
    state_seed: u64,
    gait_steps: u64,
    start_x: f64,
    params: RobotValidParams,
    media: Vec<MediumDef>,
    cycle: Vec<MediumIx>,
    training_media: Vec<MediumIx>,
    other_specialists: Vec<MediumIx>,
    tests: Vec<TestDef>,
    ppo: PpoValidParams,
    switching: SwitchingValidParams,
    deploy_switching: SwitchingValidParams,
    detector: DetectorValidParams,
    partial_model: PartialModelKind,
    ablation: Vec<PartialModelKind>,
    ablation_seeds: usize,
    history_steps: usize,
    fresh_oracle: bool,
    contact_oracle: bool,
    ensemble: EnsembleValidParams,
    linear: LinearValidParams,
    study: Option<StudyPlan>,
    adaptive: Option<AdaptiveFamily>,
    /// The `recurrent` kind's learner settings (`[training.recurrent]` over `[ppo]`), if any.
    recurrent: Option<microbot_rl::recurrent::RecurrentValidParams>,
}

impl Experiment {
    /// The configuration this experiment was checked from, as TOML (what a run folder's
    /// `config.toml` holds: every key).
    ///
    /// ```
    /// let exp = experiments::ExperimentConfig::default().check().unwrap();
    /// let again = experiments::ExperimentConfig::from_toml(&exp.to_toml()).unwrap().check().unwrap();
    /// assert_eq!(again, exp);
    /// ```
    pub fn to_toml(&self) -> String {
        self.written.to_toml()
    }
    /// What a job's results depend on, as TOML: the configuration but for `run.threads`,
    /// `run.label`, `run.smoke` and the study (which only drives the trained agents).
    pub fn job_key(&self) -> String {
        job_key(&self.written)
    }
    /// Whether a job saved under the key `stored` ([`Experiment::job_key`]) is a job of this
    /// experiment: the same key, or the same but for `run.seeds` — a job (kind, seed index) never
    /// depends on how many seeds its run has, so a run with more seeds reuses those of one with
    /// fewer.
    pub fn is_job_key(&self, stored: &str) -> bool {
        let ours = self.job_key();
        stored == ours
            || ExperimentConfig::from_toml(stored).is_ok_and(|mut c| {
                c.run.seeds = self.seeds;
                job_key(&c) == ours
            })
    }
    /// What the training of an agent whose media are `0..=last` reads of the configuration, as
    /// TOML — a whitelist: the robot (`spheres`, `[robot]`), `run.base_seed`, the training
    /// schedule, PPO, the detection's detector, partial models and switching rules, and the
    /// media up to `last`; with `reads_adaptive` (the adaptive kind) `[detection.adaptive]` too.
    /// Every other key is written at a fixed value (the paper's default, the run's bookkeeping
    /// blank), so that the text is the one earlier versions wrote and every run folder resumes:
    /// `run.label`, `run.smoke`, `run.seeds`, `run.threads`, `[evaluation]`, `[study]`,
    /// `detection.ablation`, `detection.ablation_seeds`, `training.specialists`,
    /// `training.fresh_oracle` and `training.contact_oracle` (which kinds exist, not how one trains), the media after `last`,
    /// and `training.history_steps` but for `history` (written as 1, or 0 where there is none:
    /// the text of earlier keys).
    /// Each field is named below, so a new key does not compile until it is classified. The job
    /// and its seed complete it ([`crate::jobs::Job::training_key`]).
    pub(crate) fn training_key(&self, last: MediumIx, reads: &crate::kinds::Recipe) -> String {
        let reads_adaptive = reads.rules == crate::kinds::Rules::Adaptive;
        let ExperimentConfig { spheres, run, robot, media, training, ppo, detection, evaluation: _, study: _ } =
            &self.written;
        let RunConfig { label: _, smoke: _, seeds: _, base_seed, threads: _ } = run;
        let TrainingConfig {
            episodes,
            episode_steps,
            switch_every_episodes,
            cycle,
            update_every,
            specialists: _,
            history_steps,
            fresh_oracle: _,
            contact_oracle: _,
            reward_scale_horizon,
            recurrent,
        } = training;
        let DetectionConfig {
            detector,
            partial_model,
            ensemble,
            linear,
            new_context_policy,
            drop_after_change,
            ablation: _,
            ablation_seeds: _,
            adaptive,
        } = detection;
        let read = ExperimentConfig {
            spheres: *spheres,
            run: RunConfig { label: String::new(), smoke: false, seeds: 1, base_seed: *base_seed, threads: 0 },
            robot: *robot,
            media: media.iter().take(last + 1).cloned().collect(),
            training: TrainingConfig {
                episodes: *episodes,
                episode_steps: *episode_steps,
                switch_every_episodes: *switch_every_episodes,
                cycle: cycle.clone(),
                update_every: *update_every,
                specialists: vec![],
                // Only `history` reads its window's length; the others' keys hold 1 (0 where
                // there is no `history`), the text every earlier run folder's keys have.
                history_steps: if reads.memory { *history_steps } else { (*history_steps).min(1) },
                fresh_oracle: false,
                contact_oracle: false,
                // The recurrent kind reads training's horizon unless it has its own.
                reward_scale_horizon: reward_scale_horizon.filter(|_| {
                    reads.memory || (reads.recurrent && recurrent.is_none_or(|r| r.reward_scale_horizon.is_none()))
                }),
                recurrent: recurrent.filter(|_| reads.recurrent),
            },
            ppo: ppo.clone(),
            detection: DetectionConfig {
                detector: detector.clone(),
                partial_model: *partial_model,
                ensemble: ensemble.clone(),
                linear: *linear,
                new_context_policy: *new_context_policy,
                drop_after_change: *drop_after_change,
                ablation: vec![],
                ablation_seeds: 0,
                // Whether the variants that leave a rule out are trained is no part of a key.
                adaptive: adaptive.filter(|_| reads_adaptive).map(|a| AdaptiveConfig { leave_one_out: false, ..a }),
            },
            evaluation: EvaluationConfig::default(),
            study: None,
        };
        read.to_toml()
    }
    /// The same experiment with its configuration changed by `change`, checked again.
    fn variant(&self, change: impl FnOnce(&mut ExperimentConfig)) -> Result<Experiment, ExperimentError> {
        let mut cfg = self.written.clone();
        change(&mut cfg);
        cfg.check()
    }
    /// The checked robot parameters.
    pub fn params(&self) -> RobotValidParams {
        self.params
    }
    /// Spheres of the robot.
    pub fn spheres(&self) -> usize {
        self.spheres
    }
    /// Arms of the robot (`spheres − 1`): the policy's observation and action dimension.
    pub fn arms(&self) -> usize {
        self.spheres - 1
    }
    /// The run's name in the report (`run.label`).
    pub fn label(&self) -> &str {
        &self.label
    }
    /// Whether the run is a smoke run (`run.smoke`).
    pub fn smoke(&self) -> bool {
        self.smoke
    }
    /// Seeds per agent kind (`run.seeds`).
    pub fn seeds(&self) -> usize {
        self.seeds
    }
    /// The seed every random stream derives from (`run.base_seed`).
    pub fn base_seed(&self) -> u64 {
        self.base_seed
    }
    /// Training episodes per agent (`training.episodes`).
    pub fn episodes(&self) -> u64 {
        self.episodes
    }
    /// Steps per training episode (`training.episode_steps`).
    pub fn episode_steps(&self) -> u64 {
        self.episode_steps
    }
    /// The detecting agent's medium changes every this many episodes
    /// (`training.switch_every_episodes`).
    pub fn switch_every_episodes(&self) -> u64 {
        self.switch_every_episodes
    }
    /// Initial states per medium of the deterministic score (`evaluation.score_states`).
    pub fn score_states(&self) -> usize {
        self.score_states
    }
    /// Seed of the scoring states (`evaluation.state_seed`).
    pub fn state_seed(&self) -> u64 {
        self.state_seed
    }
    /// Steps of each gait record (`evaluation.gait_steps`).
    pub fn gait_steps(&self) -> u64 {
        self.gait_steps
    }
    /// Whether the tests record the displacement relative to the flow
    /// (`evaluation.relative_displacement`).
    pub fn relative_displacement(&self) -> bool {
        self.written.evaluation.relative_displacement
    }
    /// Where the tests' robot starts: `x` of its first sphere (`evaluation.start_x`).
    pub fn start_x(&self) -> f64 {
        self.start_x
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
    /// The media outside the cycle that have a specialist (`training.specialists`).
    pub fn other_specialists(&self) -> &[MediumIx] {
        &self.other_specialists
    }
    /// The test schedules.
    pub fn tests(&self) -> &[TestDef] {
        &self.tests
    }
    /// The test named `name` (`[[evaluation.tests]]`), if there is one.
    ///
    /// ```
    /// let exp = experiments::ExperimentConfig::default().check().unwrap();
    /// assert_eq!(exp.test("fig4b").map(|t| t.name.as_str()), Some("fig4b"));
    /// assert!(exp.test("fig9").is_none());
    /// ```
    pub fn test(&self, name: &str) -> Option<&TestDef> {
        self.tests.iter().find(|t| t.name == name)
    }
    /// The checked study of `[study]`, if there is one.
    pub fn study(&self) -> Option<&StudyPlan> {
        self.study.as_ref()
    }
    /// The checked PPO configuration of every learner (each gets its own seed).
    pub fn ppo(&self) -> &PpoValidParams {
        &self.ppo
    }
    /// The checked rules of the detecting agent's learners (`training.update_every`,
    /// `detection.drop_after_change`, `detection.new_context_policy`).
    pub fn switching(&self) -> SwitchingValidParams {
        self.switching
    }
    /// The switching rules of a deployment (tests, studies): training's, with
    /// `evaluation.probe_steps`.
    pub fn deploy_switching(&self) -> SwitchingValidParams {
        self.deploy_switching
    }
    /// `training.reward_scale_horizon`: the memory kinds' running reward scale, if any.
    pub fn reward_scale_horizon(&self) -> Option<u64> {
        self.written.training.reward_scale_horizon
    }

    /// The recurrent kind's running reward scale horizon: `[training.recurrent]`'s own, else
    /// `training.reward_scale_horizon`.
    pub fn recurrent_reward_scale_horizon(&self) -> Option<u64> {
        self.written.training.recurrent.and_then(|r| r.reward_scale_horizon).or(self.reward_scale_horizon())
    }

    /// The `recurrent` kind's learner settings, if the configuration has `[training.recurrent]`.
    pub fn recurrent(&self) -> Option<&microbot_rl::recurrent::RecurrentValidParams> {
        self.recurrent.as_ref()
    }

    /// The rules of the `adaptive` kind, if the configuration has it (`[detection.adaptive]`).
    pub fn adaptive(&self) -> Option<&AdaptiveRules> {
        self.adaptive_without(None)
    }
    /// The adaptive rules with `rule` left out (`None`: every rule), if the configuration has
    /// `[detection.adaptive]`.
    pub fn adaptive_without(&self, rule: Option<AdaptiveRule>) -> Option<&AdaptiveRules> {
        self.adaptive.as_ref().map(|family| family.rules(rule))
    }
    /// The checked detector parameters of the detecting agents.
    pub fn detector(&self) -> &DetectorValidParams {
        &self.detector
    }
    /// The detecting agent's partial model (`detection.partial_model`).
    pub fn partial_model_kind(&self) -> PartialModelKind {
        self.partial_model
    }
    /// Seeds of each ablation, the first seed indices (`detection.ablation_seeds`, at most
    /// `run.seeds`).
    pub fn ablation_seeds(&self) -> usize {
        self.ablation_seeds
    }
    /// Steps the baseline `history` remembers (`training.history_steps`; 0: no such agent).
    pub fn history_steps(&self) -> usize {
        self.history_steps
    }
    /// Whether `oracle_fresh` is trained (`training.fresh_oracle`).
    pub fn fresh_oracle(&self) -> bool {
        self.fresh_oracle
    }
    /// Whether `oracle_contact` is trained (`training.contact_oracle`).
    pub fn contact_oracle(&self) -> bool {
        self.contact_oracle
    }
    /// The other partial models the detecting agent also runs with (`detection.ablation`).
    pub fn ablation(&self) -> &[PartialModelKind] {
        &self.ablation
    }
    /// A fresh partial model of the configured kind (`detection.partial_model`), from the checked
    /// `[detection.ensemble]` or `[detection.linear]` parameters, its streams seeded by `seed`.
    pub fn partial_model(&self, seed: u64) -> Result<AnyModel, context_detect::DetectError> {
        self.partial_model.build(self.arms(), &self.ensemble, &self.linear, seed)
    }
    /// The same experiment with Brownian noise of strength `kt` in every medium (the noise study;
    /// docs/physics.md §6): the configuration with every medium's `kt` replaced, checked again.
    ///
    /// ```
    /// let exp = experiments::ExperimentConfig::default().check().unwrap();
    /// assert!(exp.with_kt(1e-5).unwrap().media().iter().all(|m| m.kt == 1e-5));
    /// assert!(exp.with_kt(-1.0).is_err());
    /// ```
    pub fn with_kt(&self, kt: f64) -> Result<Experiment, ExperimentError> {
        self.variant(|c| c.media.iter_mut().for_each(|m| m.kt = kt))
    }
    /// The same experiment with another partial model (an ablation job's): the configuration
    /// with `detection.partial_model` replaced (and taken out of `detection.ablation`), checked
    /// again.
    pub fn with_partial_model(&self, model: PartialModelKind) -> Result<Experiment, ExperimentError> {
        self.variant(|c| {
            c.detection.partial_model = model;
            c.detection.ablation.retain(|m| *m != model);
        })
    }

    /// Number of worker threads to use.
    pub fn threads(&self) -> usize {
        match self.threads {
            0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            n => n,
        }
    }
}

/// [`Experiment::job_key`] of a configuration.
fn job_key(cfg: &ExperimentConfig) -> String {
    let mut c = cfg.clone();
    c.run.threads = 0;
    c.run.label = String::new();
    c.run.smoke = false;
    c.study = None;
    c.to_toml()
}

impl crate::kinds::Roster for Experiment {
    fn training_media(&self) -> &[MediumIx] {
        Experiment::training_media(self)
    }
    fn other_specialists(&self) -> &[MediumIx] {
        Experiment::other_specialists(self)
    }
    fn cycle(&self) -> &[MediumIx] {
        Experiment::cycle(self)
    }
    fn switch_every_episodes(&self) -> u64 {
        Experiment::switch_every_episodes(self)
    }
    fn medium_name(&self, m: MediumIx) -> &str {
        &self.media()[m].name
    }
    fn medium_index(&self, name: &str) -> Option<MediumIx> {
        Experiment::medium_index(self, name)
    }
    fn history_steps(&self) -> usize {
        Experiment::history_steps(self)
    }
    fn fresh_oracle(&self) -> bool {
        Experiment::fresh_oracle(self)
    }
    fn contact_oracle(&self) -> bool {
        Experiment::contact_oracle(self)
    }
    fn has_recurrent(&self) -> bool {
        self.recurrent.is_some()
    }
    fn has_adaptive_rules(&self) -> bool {
        self.adaptive().is_some()
    }
    fn leaves_adaptive_rules_out(&self) -> bool {
        self.written.detection.adaptive.is_some_and(|a| a.leave_one_out)
    }
}
