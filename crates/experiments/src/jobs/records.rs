//! The records of a run: what a job produced ([`JobResult`]: the training record, scores,
//! gaits, test traces, detections) and what the run cost ([`Timing`], [`DetectorCost`]). Plain
//! data, serialised into the job files; the code that produces them is in [`crate::agent`], the
//! code that writes and plots them in [`crate::outputs`].
//!
//! Detection delays: a true switch at step `s` (the first step in the new medium) is detected by
//! the first detector switch at a step `t ∈ [s, s')`, `s'` the next true switch; its delay is
//! `t − s + 1`, the number of steps taken in the new medium up to and including the one that
//! triggered the detection. A switch with no detection before the next one is *missed*; a
//! detection that no true switch claims is a *false alarm*.

use context_detect::Event;
use serde::{Deserialize, Serialize};

use super::AgentKind;
use crate::world::{MediumIx, PartialModelKind};

/// A detector switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Detection {
    /// Step of the triggering transition.
    pub step: u64,
    /// Context before.
    pub from: usize,
    /// Context after.
    pub to: usize,
    /// Whether the context was created.
    pub created: bool,
}

/// True switches and detections of one run, and their matching (see the module documentation).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DetectionLog {
    /// First step of every new medium.
    pub true_switches: Vec<u64>,
    /// Every detector switch.
    pub detections: Vec<Detection>,
}

impl DetectionLog {
    /// Delay of each true switch (`None`: missed).
    pub fn delays(&self) -> Vec<Option<u64>> {
        let mut out = vec![];
        for (i, &s) in self.true_switches.iter().enumerate() {
            let end = self.true_switches.get(i + 1).copied().unwrap_or(u64::MAX);
            out.push(self.detections.iter().find(|d| d.step >= s && d.step < end).map(|d| d.step - s + 1));
        }
        out
    }
    /// Detections no true switch claims.
    pub fn false_alarms(&self) -> usize {
        let claimed = self.delays().iter().filter(|d| d.is_some()).count();
        self.detections.len() - claimed
    }
    /// Note step `step` in `medium` (a true switch when it differs from `previous`, which is
    /// updated) and the detector's `event` at it.
    pub fn record(&mut self, step: u64, medium: MediumIx, previous: &mut Option<MediumIx>, event: Event) {
        if previous.is_some_and(|p| p != medium) {
            self.true_switches.push(step);
        }
        *previous = Some(medium);
        match event {
            Event::Stay => {}
            Event::Switched { from, to, .. } => self.detections.push(Detection { step, from, to, created: false }),
            Event::Created { from, id, .. } => self.detections.push(Detection { step, from, to: id, created: true }),
        }
    }
}

/// Training record of one agent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingRecord {
    /// Undiscounted reward of every training episode (stochastic policy).
    pub episode_rewards: Vec<f32>,
    /// Medium of every episode (index into the experiment's media).
    pub episode_media: Vec<u16>,
    /// Context active at the end of every episode.
    pub episode_contexts: Vec<u16>,
    /// Steps each context was active in each medium (indexed by the experiment's media).
    pub context_media: Vec<Vec<u64>>,
    /// Switches and detections.
    pub detection: DetectionLog,
    /// Transitions dropped from rollouts at switches.
    pub dropped_transitions: u64,
    /// Updates of each context's learner.
    pub updates: Vec<u64>,
}

impl TrainingRecord {
    /// The context most active in `medium` during training (the agent's policy for it).
    pub fn context_for(&self, medium: MediumIx) -> usize {
        let steps = |k: usize| self.context_media[k].get(medium).copied().unwrap_or(0);
        (0..self.context_media.len()).max_by_key(|&k| (steps(k), std::cmp::Reverse(k))).unwrap_or(0)
    }

    /// The medium of the last training episode (what the agent's detector saw last).
    pub fn last_medium(&self) -> Option<MediumIx> {
        self.episode_media.last().map(|&m| m as MediumIx)
    }

    /// Training steps taken (by every context, in every medium).
    pub fn steps(&self) -> u64 {
        self.context_media.iter().flatten().sum()
    }
}

/// Arm lengths and displacement over a few cycles of a deterministic policy.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// `(L_1, …, L_k)` before each step, then after the last.
    pub arms: Vec<Vec<f32>>,
    /// Centroid displacement since the start, same indexing.
    pub displacement: Vec<f32>,
}

/// One agent in one test schedule (frozen — deterministic actions, no learning, detector live —
/// or learning, as the test says).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Medium of every step (index into the experiment's media).
    pub media: Vec<u16>,
    /// Centroid displacement after every step.
    pub displacement: Vec<f32>,
    /// Context acting at every step.
    pub contexts: Vec<u16>,
    /// Switches and detections (the last training medium counts as the one before step 0).
    pub detection: DetectionLog,
    /// Spheres on the substrate at every step (recorded when the test crosses an interface).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub on_substrate: Vec<u8>,
    /// Every context the detector opened during the test, when, and when it was first trusted.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub opened: Vec<Opened>,
    /// A learning test: the updates each context's learner made during the test (one entry per
    /// context the agent has at its end).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub updates: Vec<u64>,
    /// The centroid's displacement relative to a background flow after every step (recorded
    /// when `evaluation.relative_displacement` is set): `displacement` minus what the flow
    /// carried it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub relative: Vec<f32>,
}

/// A context the detector opened during a test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Opened {
    /// Its id.
    pub context: u16,
    /// The step that opened it.
    pub step: u64,
    /// The first step at which it acted with the detector's gate open — its model trusted
    /// (`n > min_samples` and epistemic uncertainty `< σ_max`), so that the detector can tell it
    /// from the others (`None`: never during the test).
    pub trusted_at: Option<u64>,
}

impl Trace {
    /// The detector's verdict at every step: `none`, `switch` or `new`.
    pub fn events(&self) -> Vec<&'static str> {
        let mut e = vec!["none"; self.media.len()];
        for d in &self.detection.detections {
            if let Some(slot) = e.get_mut(d.step as usize) {
                *slot = if d.created { "new" } else { "switch" };
            }
        }
        e
    }
}

/// Everything one job produces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobResult {
    /// Agent kind.
    pub kind: AgentKind,
    /// Seed index `0..run.seeds`.
    pub seed_index: usize,
    /// The job's root seed.
    pub seed: u64,
    /// Training record.
    pub training: TrainingRecord,
    /// Deterministic episode reward on the fixed initial states, per training medium
    /// ([`Experiment::training_media`](crate::config::Experiment::training_media) order).
    pub scores: Vec<Vec<f32>>,
    /// Gaits of the policy the agent uses in each training medium, same order.
    pub gaits: Vec<Gait>,
    /// Every test schedule (by name): Figs 4a, 4b, 5 in the paper's profile.
    pub tests: Vec<(String, Trace)>,
    /// The partial model of an ablation job (`None`: the configured one).
    #[serde(default)]
    pub model: Option<PartialModelKind>,
}

/// What an agent's detector cost (wall time; see [`Agent::detector_cost`](crate::agent::Agent::detector_cost)).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DetectorCost {
    /// Transitions observed.
    pub observations: u64,
    /// Seconds inside the detector, fits included.
    pub seconds: f64,
    /// Of which fitting partial models.
    pub fit_seconds: f64,
}

/// Wall-clock figures of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Whole command, seconds.
    pub total_seconds: f64,
    /// Worker threads.
    pub threads: usize,
    /// Per job: name, seconds (as measured when it ran).
    pub jobs: Vec<(String, f64)>,
    /// Jobs loaded from a previous run instead of trained.
    pub resumed: Vec<String>,
    /// Per detecting job: name, what its detector cost during training.
    #[serde(default)]
    pub detectors: Vec<(String, DetectorCost)>,
    /// The study's own time, seconds: driving the trained agents through it, after the jobs
    /// (`None` without a study, and in runs made before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study_seconds: Option<f64>,
    /// The jobs taken over from another run folder (`--agents-from`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adopted: Option<AdoptedTiming>,
}

/// What a run took from another run folder ([`crate::reproduce::adopt_jobs`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AdoptedTiming {
    /// The folder the jobs came from, as given.
    pub from: String,
    /// Jobs copied whole (the same configuration).
    pub copied: usize,
    /// Jobs whose trained agents were evaluated in this run's media and tests.
    pub evaluated: usize,
    /// Seconds spent evaluating them.
    pub seconds: f64,
}

impl Timing {
    /// REPORT.md's lines on the run's time: the jobs, the agents taken from another run, the
    /// study.
    ///
    /// ```
    /// use experiments::jobs::Timing;
    /// let t = Timing { total_seconds: 90.0, threads: 2, jobs: vec![("cd-s0".into(), 60.0)], ..Timing::default() };
    /// assert!(t.paragraphs().starts_with("**Wall time**: 1.5 min for everything with 2 jobs at a time (1 jobs, 60 s per job"));
    /// ```
    pub fn paragraphs(&self) -> String {
        let per_job: f64 = self.jobs.iter().map(|j| j.1).sum::<f64>() / self.jobs.len().max(1) as f64;
        let resumed = if self.resumed.is_empty() {
            String::new()
        } else {
            format!("; {} jobs loaded from an earlier run", self.resumed.len())
        };
        let mut out = format!(
            "**Wall time**: {:.1} min for everything with {} jobs at a time ({} jobs, {:.0} s per job on average{resumed}).\n",
            self.total_seconds / 60.0,
            self.threads,
            self.jobs.len(),
            per_job,
        );
        if let Some(a) = &self.adopted {
            out += &format!(
                "\n**Agents**: taken from `{}`, trained there: {} jobs copied whole, {} evaluated here in this \
                 configuration's media and tests ({:.1} min of the wall time); the per-job seconds are the training's.\n",
                a.from,
                a.copied,
                a.evaluated,
                a.seconds / 60.0
            );
        }
        if let Some(study) = self.study_seconds {
            out +=
                &format!("\n**Study time**: {:.1} min, after the jobs, on {} threads.\n", study / 60.0, self.threads);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Delays count the steps taken in the new medium up to the detection; a switch detected
    /// only after the next one is missed; unclaimed detections are false alarms.
    #[test]
    fn detection_log_matches_switches_and_detections() {
        let d = |step| Detection { step, from: 0, to: 1, created: false };
        let log = DetectionLog { true_switches: vec![100, 200, 300], detections: vec![d(50), d(104), d(110), d(305)] };
        assert_eq!(log.delays(), vec![Some(5), None, Some(6)]);
        assert_eq!(log.false_alarms(), 2); // steps 50 and 110
    }

    /// The context used for a medium is the one most active in it during training.
    #[test]
    fn context_for_a_medium_is_the_majority_context() {
        let rec = TrainingRecord {
            context_media: vec![vec![900, 10], vec![5, 1000], vec![95, 0]],
            ..TrainingRecord::default()
        };
        assert_eq!((rec.context_for(0), rec.context_for(1)), (0, 1));
        assert_eq!(rec.steps(), 2010);
    }
}
