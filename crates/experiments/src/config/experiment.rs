//! The checked configuration: [`ExperimentConfig::check`] validates every value, naming the
//! offending key, and resolves every medium and test name into the [`Experiment`] the drivers
//! take.

use context_detect::{DetectorValidParams, LinearValidParams};
use context_ensemble::EnsembleValidParams;
use context_ppo::SwitchingValidParams;
use microbot_physics::RobotValidParams;
use microbot_rl::PpoValidParams;

use super::{
    AdaptiveRules, DetectionConfig, EvaluationConfig, ExperimentConfig, RunConfig, StudyPlan, TestDef, TrainingConfig,
    limits,
};
use crate::ExperimentError;
use crate::text::abbreviated;
use crate::world::{AnyModel, MediumDef, MediumIx, PartialModelKind, Schedule};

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
    ensemble: EnsembleValidParams,
    linear: LinearValidParams,
    study: Option<StudyPlan>,
    adaptive: Option<AdaptiveRules>,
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
    /// `training.fresh_oracle` (which kinds exist, not how one trains), the media after `last`.
    /// Each field is named below, so a new key does not compile until it is classified. The job
    /// and its seed complete it ([`crate::jobs::Job::training_key`]).
    pub(crate) fn training_key(&self, last: MediumIx, reads_adaptive: bool) -> String {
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
                history_steps: *history_steps,
                fresh_oracle: false,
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
                adaptive: if reads_adaptive { *adaptive } else { None },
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
    /// The rules of the `adaptive` kind, if the configuration has it (`[detection.adaptive]`).
    pub fn adaptive(&self) -> Option<&AdaptiveRules> {
        self.adaptive.as_ref()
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

impl ExperimentConfig {
    /// Validate every value, naming the offending key.
    pub fn check(&self) -> Result<Experiment, ExperimentError> {
        let (r, t, e, d) = (&self.run, &self.training, &self.evaluation, &self.detection);
        self.check_sizes()?;
        self.check_partial_models()?;
        let params = self.robot.check().map_err(|err| ExperimentError::config("robot", err.to_string()))?;
        let (media, cycle, training_media, tests) = self.check_media(params)?;
        let other_specialists = self.check_other_specialists(&media, &training_media)?;
        let ppo = self.ppo.check().map_err(|err| ExperimentError::config("ppo", err.to_string()))?;
        let switching = context_ppo::SwitchingParams {
            update_every: t.update_every,
            drop_after_change: self.detection.drop_after_change,
            new_context: self.detection.new_context_policy,
            probe_steps: 0,
            probe_untrusted: false,
        }
        .check()
        .map_err(|err| ExperimentError::config("training/detection", err.to_string()))?;
        let deploy_switching = context_ppo::SwitchingParams { probe_steps: e.probe_steps, ..*switching.params() }
            .check()
            .map_err(|err| ExperimentError::config("evaluation.probe_steps", err.to_string()))?;
        let detector = self
            .detection
            .detector
            .check()
            .map_err(|err| ExperimentError::config("detection.detector", err.to_string()))?;
        let adaptive = self.check_adaptive(&switching)?;
        let ensemble =
            d.ensemble.check().map_err(|err| ExperimentError::config("detection.ensemble", err.to_string()))?;
        let linear = d.linear.check().map_err(|err| ExperimentError::config("detection.linear", err.to_string()))?;
        for m in std::iter::once(&d.partial_model).chain(&d.ablation) {
            m.build(self.spheres - 1, &ensemble, &linear, 0)
                .map_err(|err| ExperimentError::config(format!("detection.{}", m.name()), err.to_string()))?;
        }
        let exp = Experiment {
            written: self.clone(),
            spheres: self.spheres,
            label: r.label.clone(),
            smoke: r.smoke,
            seeds: r.seeds,
            base_seed: r.base_seed,
            threads: r.threads,
            episodes: t.episodes,
            episode_steps: t.episode_steps,
            switch_every_episodes: t.switch_every_episodes,
            score_states: e.score_states,
            state_seed: e.state_seed,
            gait_steps: e.gait_steps,
            start_x: e.start_x,
            partial_model: d.partial_model,
            ablation: d.ablation.clone(),
            ablation_seeds: d.ablation_seeds.min(r.seeds),
            history_steps: t.history_steps,
            fresh_oracle: t.fresh_oracle,
            params,
            media,
            cycle,
            training_media,
            other_specialists,
            tests,
            ppo,
            switching,
            deploy_switching,
            detector,
            ensemble,
            linear,
            study: None,
            adaptive,
        };
        let study = self.study.as_ref().map(|s| s.check(&exp)).transpose()?;
        Ok(Experiment { study, ..exp })
    }

    /// The run's, training's and evaluation's sizes: at least 1, at most their limits
    /// (docs/experiments.md, *Limits*).
    fn check_sizes(&self) -> Result<(), ExperimentError> {
        let bad = |key: &str, why: &str| Err(ExperimentError::config(key, why));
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
            ("training.history_steps", t.history_steps as u64, limits::HISTORY_STEPS),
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
        Ok(())
    }

    /// The partial models: degrees at most 6, the ablations distinct from each other and from
    /// the main model.
    fn check_partial_models(&self) -> Result<(), ExperimentError> {
        let bad = |key: &str, why: &str| Err(ExperimentError::config(key, why));
        let d = &self.detection;
        if d.ablation_seeds == 0 {
            return bad("detection.ablation_seeds", "must be at least 1");
        }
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
        Ok(())
    }

    /// `training.specialists`: media of the experiment, none of the cycle's, each once.
    fn check_other_specialists(
        &self,
        media: &[MediumDef],
        training_media: &[MediumIx],
    ) -> Result<Vec<MediumIx>, ExperimentError> {
        let t = &self.training;
        let mut other_specialists = vec![];
        for (i, name) in t.specialists.iter().enumerate() {
            let key = format!("training.specialists[{i}]");
            let Some(m) = media.iter().position(|m| m.name == *name) else {
                return Err(ExperimentError::config(key, format!("no medium named `{}`", abbreviated(name))));
            };
            if training_media.contains(&m) || other_specialists.contains(&m) {
                let why = format!("`{name}` has a specialist already (a medium of the cycle, or listed twice)");
                return Err(ExperimentError::config(key, why));
            }
            other_specialists.push(m);
        }
        Ok(other_specialists)
    }

    /// `[detection.adaptive]`, checked into its rules: the configured detector and switching
    /// with the adaptive kind's own settings.
    fn check_adaptive(&self, switching: &SwitchingValidParams) -> Result<Option<AdaptiveRules>, ExperimentError> {
        self.detection
            .adaptive
            .map(|a| -> Result<AdaptiveRules, ExperimentError> {
                let detector = context_detect::DetectorParams {
                    recognise_while_untrusted: a.recognise_while_untrusted,
                    reuse_untrusted: a.reuse_untrusted,
                    ..self.detection.detector.clone()
                }
                .check()
                .map_err(|err| ExperimentError::config("detection.adaptive", err.to_string()))?;
                let switching = context_ppo::SwitchingParams {
                    probe_steps: a.probe_steps,
                    probe_untrusted: a.reuse_untrusted,
                    ..*switching.params()
                }
                .check()
                .map_err(|err| ExperimentError::config("detection.adaptive.probe_steps", err.to_string()))?;
                Ok(AdaptiveRules::new(detector, switching, a.learn_opened))
            })
            .transpose()
    }

    /// The media, the training cycle, its distinct media and the tests, every name resolved.
    #[allow(clippy::type_complexity)]
    fn check_media(
        &self,
        params: RobotValidParams,
    ) -> Result<(Vec<MediumDef>, Vec<MediumIx>, Vec<MediumIx>, Vec<TestDef>), ExperimentError> {
        let bad = |key: &str, why: String| Err(ExperimentError::config(key, why));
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
                ExperimentError::config(
                    key,
                    format!("no medium named `{}` (the media are {known:?})", abbreviated(name)),
                )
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
            if !super::media::valid_name(&t.name) {
                return bad(&format!("{key}.name"), "1 to 64 letters, digits, `_` or `-`".into());
            }
            if tests.iter().any(|d| d.name == t.name) || ["fig3a", "fig3b", "fig3c"].contains(&t.name.as_str()) {
                return bad(&format!("{key}.name"), format!("`{}` is taken", t.name));
            }
            let steps = t.steps.unwrap_or(e.steps);
            if steps == 0 || steps > limits::TEST_STEPS {
                return bad(&format!("{key}.steps"), format!("must be in 1..={}, got {steps}", limits::TEST_STEPS));
            }
            let schedule = match &t.schedule {
                super::ScheduleConfig::Fixed { medium } => {
                    Schedule::Fixed { medium: find(format!("{key}.schedule.medium"), medium)? }
                }
                super::ScheduleConfig::Cycle { segments } => {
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
                super::ScheduleConfig::Random { media: names, seed, min_segment, max_segment } => {
                    if *min_segment == 0 || max_segment < min_segment {
                        return bad(&format!("{key}.schedule"), "need 1 ≤ min_segment ≤ max_segment".into());
                    }
                    if steps / min_segment > limits::SEGMENTS {
                        return bad(
                            &format!("{key}.schedule.min_segment"),
                            format!("the test's steps / min_segment must be at most {} segments", limits::SEGMENTS),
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
                    Schedule::random_segments(*seed, steps, *min_segment, *max_segment, &ix)
                }
            };
            let learning = t.learn.unwrap_or(e.learn).then(|| t.learn_contexts.unwrap_or(e.learn_contexts));
            tests.push(TestDef { name: t.name.clone(), title: t.title.clone(), schedule, steps, learning });
        }
        Ok((media, cycle, training_media, tests))
    }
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
    fn has_adaptive_rules(&self) -> bool {
        self.adaptive().is_some()
    }
}
