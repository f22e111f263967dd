//! What a job is — an agent kind, a seed index and, for an ablation, a partial model — and what
//! it produced.
//!
//! * this module — [`Job`]: its name, its root seed, the experiment it runs, every job of an
//!   experiment;
//! * [`records`] — plain data saved in the job files: the training record, scores, gaits, test
//!   traces, detections, and what the run cost.

pub mod records;

use serde::{Deserialize, Serialize};

pub use crate::kinds::AgentKind;
pub use records::{
    AdoptedTiming, Detection, DetectionLog, DetectorCost, Gait, JobResult, Opened, Timing, Trace, TrainingRecord,
};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::seeds::{self, Stream};
use crate::world::PartialModelKind;

/// A job: which agent, which seed, and (for an ablation) which partial model.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Job {
    /// Agent kind.
    pub kind: AgentKind,
    /// Seed index.
    pub seed_index: usize,
    /// An ablation job: the detecting agent with this partial model instead of the configured
    /// one (`None` for the main jobs).
    pub model: Option<PartialModelKind>,
}

impl Job {
    /// A main job (the configured partial model).
    pub fn main(kind: AgentKind, seed_index: usize) -> Job {
        Job { kind, seed_index, model: None }
    }

    /// `cd-s0`, `viscous_specialist-s3`, `cd+polynomial3-s1` (an ablation), …
    pub fn name(&self) -> String {
        match self.model {
            None => format!("{}-s{}", self.kind.name(), self.seed_index),
            Some(m) => format!("{}+{}-s{}", self.kind.name(), m.label(), self.seed_index),
        }
    }

    /// The experiment this job runs (the configuration, with the ablation's partial model).
    pub fn experiment(&self, exp: &Experiment) -> Result<Experiment, ExperimentError> {
        match self.model {
            None => Ok(exp.clone()),
            Some(m) => exp.with_partial_model(m),
        }
    }
    /// Parse [`Job::name`].
    ///
    /// ```
    /// use experiments::jobs::{AgentKind, Job};
    /// let job = Job::from_name("cd-s3").unwrap();
    /// assert_eq!((job.kind.clone(), job.seed_index), (AgentKind::ContextDetecting, 3));
    /// assert_eq!(job.name(), "cd-s3");
    /// assert!(Job::from_name("cd").is_none());
    /// let ablation = Job::from_name("cd+kinematic2-s1").unwrap();
    /// assert_eq!(ablation.name(), "cd+kinematic2-s1");
    /// assert!(Job::from_name("viscous_specialist+kinematic2-s1").is_none(), "only detecting agents have models");
    /// ```
    pub fn from_name(name: &str) -> Option<Job> {
        let (kind, seed) = name.rsplit_once("-s")?;
        let seed_index = seed.parse().ok()?;
        match kind.split_once('+') {
            None => Some(Job::main(AgentKind::from_name(kind)?, seed_index)),
            Some((crate::kinds::CD_NAME, label)) => Some(Job {
                kind: AgentKind::ContextDetecting,
                seed_index,
                model: Some(PartialModelKind::from_label(label)?),
            }),
            Some(_) => None,
        }
    }

    /// The job's root seed (an ablation job shares it with the main job of its seed index:
    /// the comparison is paired). The kind enters by its fixed slot, [`AgentKind::seed_slot`]
    /// (`oracle_fresh` shares the oracle's, to be paired with it).
    pub fn seed(&self, exp: &Experiment) -> u64 {
        let kind = self.kind.seed_slot(exp);
        seeds::derive(seeds::derive(exp.base_seed(), Stream::Kind(kind)), Stream::SeedIndex(self.seed_index as u64))
    }

    /// What the job's training depends on, as text: the configuration the training reads
    /// (`Experiment::training_key`: no evaluation, no study, no medium after the last one it
    /// trains in), the job's name and its root seed. Two runs whose keys for a job are equal
    /// train that job's agent to the same bits, so one run can take over the other's agent and
    /// evaluate it in its own media and tests ([`crate::reproduce::adopt_jobs`]).
    ///
    /// ```
    /// use experiments::config::ExperimentConfig;
    /// use experiments::jobs::{AgentKind, Job};
    /// let paper = ExperimentConfig::default();
    /// let mut study = paper.clone();
    /// study.evaluation.tests.truncate(1); // other tests: the same training
    /// let (paper, study) = (paper.check().unwrap(), study.check().unwrap());
    /// let cd = Job::main(AgentKind::ContextDetecting, 3);
    /// assert_eq!(cd.training_key(&paper).unwrap(), cd.training_key(&study).unwrap());
    /// let mut longer = ExperimentConfig::default();
    /// longer.training.episodes += 1;
    /// assert_ne!(cd.training_key(&paper).unwrap(), cd.training_key(&longer.check().unwrap()).unwrap());
    /// ```
    pub fn training_key(&self, exp: &Experiment) -> Result<String, ExperimentError> {
        let exp = self.experiment(exp)?;
        let last = self.kind.training_schedule(&exp)?.media().into_iter().max().unwrap_or(0);
        Ok(format!(
            "{}
# job {}, root seed {}
",
            exp.training_key(last, &self.kind.recipe()),
            self.name(),
            self.seed(&exp)
        ))
    }
    /// Every job of the experiment, in output order (kinds, then seeds; then the ablations, with
    /// `detection.ablation_seeds` seeds each).
    pub fn all(exp: &Experiment) -> Vec<Job> {
        let seeds = exp.seeds();
        let main = AgentKind::all(exp).into_iter().flat_map(|kind| (0..seeds).map(move |i| Job::main(kind.clone(), i)));
        let ablation_seeds = exp.ablation_seeds();
        let ablation = exp.ablation().iter().flat_map(move |&m| {
            (0..ablation_seeds).map(move |i| Job { kind: AgentKind::ContextDetecting, seed_index: i, model: Some(m) })
        });
        main.chain(ablation).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{AdaptiveConfig, ExperimentConfig};

    /// The training key is a whitelist: a key that only evaluates, drives a study or says which
    /// kinds exist moves no job's training key; a key the training reads moves it.
    #[test]
    fn training_keys_move_with_what_training_reads_only() {
        let mut base = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
        base.detection.adaptive = Some(AdaptiveConfig::default());
        let jobs = [
            Job::main(AgentKind::ContextDetecting, 0),
            Job::main(AgentKind::Single, 0),
            Job::main(AgentKind::Adaptive, 0),
            Job::main(AgentKind::Specialist("viscous".into()), 0),
        ];
        let keys = |c: &ExperimentConfig| -> Vec<String> {
            let exp = c.check().unwrap();
            jobs.iter().map(|j| j.training_key(&exp).unwrap()).collect()
        };
        let before = keys(&base);
        type Change = (&'static str, fn(&mut ExperimentConfig));
        let evaluation_only: [Change; 11] = [
            ("run.label", |c| c.run.label = "other".into()),
            ("run.smoke", |c| c.run.smoke = !c.run.smoke),
            ("run.seeds", |c| c.run.seeds += 1),
            ("run.threads", |c| c.run.threads += 1),
            ("evaluation.score_states", |c| c.evaluation.score_states += 1),
            ("evaluation.state_seed", |c| c.evaluation.state_seed += 1),
            ("evaluation.steps", |c| c.evaluation.steps += 1),
            ("evaluation.tests", |c| c.evaluation.tests.truncate(1)),
            ("detection.ablation", |c| c.detection.ablation.clear()),
            ("detection.ablation_seeds", |c| c.detection.ablation_seeds += 1),
            ("training.fresh_oracle", |c| c.training.fresh_oracle = !c.training.fresh_oracle),
        ];
        for (name, change) in evaluation_only {
            let mut c = base.clone();
            change(&mut c);
            assert_eq!(keys(&c), before, "{name} moved a training key");
        }
        let read: [Change; 8] = [
            ("run.base_seed", |c| c.run.base_seed += 1),
            ("training.episodes", |c| c.training.episodes += 10),
            ("training.episode_steps", |c| c.training.episode_steps += 1),
            ("training.update_every", |c| c.training.update_every += 20),
            ("ppo.gamma", |c| c.ppo.gamma = 0.9),
            ("spheres", |c| {
                c.spheres = 4;
                c.detection.ablation.clear();
            }),
            ("robot.radius", |c| c.robot.radius *= 1.1),
            ("detection.drop_after_change", |c| c.detection.drop_after_change = !c.detection.drop_after_change),
        ];
        for (name, change) in read {
            let mut c = base.clone();
            change(&mut c);
            let after = keys(&c);
            for (j, (a, b)) in jobs.iter().zip(after.iter().zip(&before)) {
                assert_ne!(a, b, "{name} left {}'s training key", j.name());
            }
        }
        // The adaptive rules are read by the adaptive kind's training only.
        let mut c = base.clone();
        c.detection.adaptive.as_mut().unwrap().probe_steps += 1;
        let after = keys(&c);
        assert_eq!((&after[0], &after[1], &after[3]), (&before[0], &before[1], &before[3]));
        assert_ne!(after[2], before[2]);
        // `[training.recurrent]` is read by the recurrent kind's training only.
        let recurrent = Job::main(AgentKind::Recurrent, 0);
        let mut with = base.clone();
        with.training.recurrent = Some(crate::config::RecurrentConfig::default());
        assert_eq!(keys(&with), before, "the other kinds' keys stay");
        let mut wider = with.clone();
        wider.training.recurrent.as_mut().unwrap().gru_hidden += 1;
        let key = |c: &ExperimentConfig| recurrent.training_key(&c.check().unwrap()).unwrap();
        assert_eq!(keys(&wider), before);
        assert_ne!(key(&wider), key(&with));
        // The running reward scale is read by the memory kinds' training only.
        let mut scaled = base.clone();
        scaled.training.reward_scale_horizon = Some(1000);
        assert_eq!(keys(&scaled), before, "the other kinds' keys stay");
        let history = Job::main(AgentKind::History, 0);
        let hkey = |c: &ExperimentConfig| history.training_key(&c.check().unwrap()).unwrap();
        assert_ne!(hkey(&scaled), hkey(&base));
        // The window's length is read by `history` alone.
        let mut longer = base.clone();
        longer.training.history_steps += 3;
        assert_eq!(keys(&longer), before, "the other kinds' keys stay");
        assert_eq!(
            key(&{
                let mut c = with.clone();
                c.training.history_steps += 3;
                c
            }),
            key(&with),
            "the recurrent kind's window is its own"
        );
        assert_ne!(hkey(&longer), hkey(&base));
        // The recurrent kind's own horizon: read by it alone, and training's is then not.
        let mut own = with.clone();
        own.training.recurrent.as_mut().unwrap().reward_scale_horizon = Some(1000);
        assert_eq!(keys(&own), before, "the other kinds' keys stay");
        assert_ne!(key(&own), key(&with));
        let mut both = own.clone();
        both.training.reward_scale_horizon = Some(3000);
        assert_eq!(key(&both), key(&own), "training's horizon is not the recurrent kind's then");
        assert_ne!(hkey(&both), hkey(&own), "but it is still history's");
    }
}
