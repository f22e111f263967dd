//! [`ExperimentConfig::check`]: every value validated, naming the offending key, in one fixed
//! order (sizes, partial models, robot, media and tests, specialists, PPO, switching, detector,
//! adaptive rules, partial-model builds, study), so that a configuration always meets the same
//! first error; every medium and test name resolved into the [`Experiment`].

use context_ppo::SwitchingValidParams;
use microbot_physics::RobotValidParams;

use super::Experiment;
use crate::ExperimentError;
use crate::config::{AdaptiveFamily, AdaptiveRules, ExperimentConfig, RecurrentConfig, TestDef, limits};
use crate::kinds::AdaptiveRule;
use crate::text::abbreviated;
use crate::world::{MediumDef, MediumIx, PartialModelKind, Schedule};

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
        let recurrent = t
            .recurrent
            .map(|r| {
                let RecurrentConfig { gru_hidden, bptt_len, shared_torso, reward_scale_horizon: _ } = r;
                microbot_rl::recurrent::RecurrentParams { ppo: self.ppo.clone(), gru_hidden, bptt_len, shared_torso }
                    .check()
                    .map_err(|err| ExperimentError::config("training.recurrent", err.to_string()))
            })
            .transpose()?;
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
            contact_oracle: t.contact_oracle,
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
            recurrent,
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
        let horizons = [
            ("training.reward_scale_horizon", t.reward_scale_horizon),
            ("training.recurrent.reward_scale_horizon", t.recurrent.and_then(|r| r.reward_scale_horizon)),
        ];
        for (key, horizon) in horizons {
            if let Some(h) = horizon
                && !(1..=limits::REWARD_SCALE_HORIZON).contains(&h)
            {
                return bad(key, &format!("must be in 1..={}, got {h}", limits::REWARD_SCALE_HORIZON));
            }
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

    /// `[detection.adaptive]`, checked into its rules with every rule and with each left out:
    /// the configured detector and switching with the adaptive kind's own settings.
    fn check_adaptive(&self, switching: &SwitchingValidParams) -> Result<Option<AdaptiveFamily>, ExperimentError> {
        let Some(a) = self.detection.adaptive else { return Ok(None) };
        let left_out = AdaptiveRule::ALL.map(|rule| self.adaptive_rules(a.without(rule), switching));
        let [probe, recognise, reuse, learn_opened] = left_out;
        Ok(Some(AdaptiveFamily::new(self.adaptive_rules(a, switching)?, [probe?, recognise?, reuse?, learn_opened?])))
    }

    /// The rules `a` checked: the configured detector and switching with `a`'s settings.
    fn adaptive_rules(
        &self,
        a: crate::config::AdaptiveConfig,
        switching: &SwitchingValidParams,
    ) -> Result<AdaptiveRules, ExperimentError> {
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
            if !crate::config::media::valid_name(&t.name) {
                return bad(&format!("{key}.name"), "1 to 64 letters, digits, `_` or `-`".into());
            }
            if tests.iter().any(|d| d.name == t.name) || ["fig3a", "fig3b", "fig3c"].contains(&t.name.as_str()) {
                return bad(&format!("{key}.name"), format!("`{}` is taken", t.name));
            }
            let steps = t.steps.unwrap_or(e.steps);
            if steps == 0 || steps > limits::TEST_STEPS {
                return bad(&format!("{key}.steps"), format!("must be in 1..={}, got {steps}", limits::TEST_STEPS));
            }
            let schedule = schedule_of(&key, &t.schedule, steps, &find)?;
            let learning = t.learn.unwrap_or(e.learn).then(|| t.learn_contexts.unwrap_or(e.learn_contexts));
            tests.push(TestDef { name: t.name.clone(), title: t.title.clone(), schedule, steps, learning });
        }
        Ok((media, cycle, training_media, tests))
    }
}

/// The schedule of test `key` (of `steps` steps), its media found by `find`.
fn schedule_of(
    key: &str,
    schedule: &crate::config::ScheduleConfig,
    steps: u64,
    find: &dyn Fn(String, &str) -> Result<MediumIx, ExperimentError>,
) -> Result<Schedule, ExperimentError> {
    let bad = |key: String, why: String| Err(ExperimentError::config(key, why));
    Ok(match schedule {
        crate::config::ScheduleConfig::Fixed { medium } => {
            Schedule::Fixed { medium: find(format!("{key}.schedule.medium"), medium)? }
        }
        crate::config::ScheduleConfig::Cycle { segments } => {
            if segments.is_empty() || segments.len() as u64 > limits::SEGMENTS {
                return bad(format!("{key}.schedule.segments"), format!("1 to {} segments", limits::SEGMENTS));
            }
            if segments.iter().all(|s| s.1 == 0) {
                return bad(format!("{key}.schedule.segments"), "at least one segment of ≥ 1 step".into());
            }
            let segments = segments
                .iter()
                .enumerate()
                .map(|(k, (m, len))| Ok((find(format!("{key}.schedule.segments[{k}]"), m)?, *len)))
                .collect::<Result<Vec<_>, ExperimentError>>()?;
            Schedule::Segments { segments }
        }
        crate::config::ScheduleConfig::Random { media: names, seed, min_segment, max_segment } => {
            if *min_segment == 0 || max_segment < min_segment {
                return bad(format!("{key}.schedule"), "need 1 ≤ min_segment ≤ max_segment".into());
            }
            if steps / min_segment > limits::SEGMENTS {
                return bad(
                    format!("{key}.schedule.min_segment"),
                    format!("the test's steps / min_segment must be at most {} segments", limits::SEGMENTS),
                );
            }
            if names.is_empty() || names.len() as u64 > limits::SEGMENTS {
                return bad(format!("{key}.schedule.media"), format!("1 to {} media", limits::SEGMENTS));
            }
            let ix = names
                .iter()
                .enumerate()
                .map(|(k, m)| find(format!("{key}.schedule.media[{k}]"), m))
                .collect::<Result<Vec<_>, _>>()?;
            Schedule::random_segments(*seed, steps, *min_segment, *max_segment, &ix)
        }
    })
}
