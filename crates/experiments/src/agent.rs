//! The agents of the paper: two specialists and the context-detecting agent.
//!
//! An [`Agent`] keeps one PPO learner per context. A specialist has a single context and no
//! detector. The context-detecting agent (Zou et al. 2023, after Alegre et al.'s MBCD) runs the
//! MCUSUM detector of `context-detect` on every transition, `x = (L_1, L_2, L̇_1, L̇_2) → r`
//! ([`crate::features`]), and acts with the learner of the context the detector currently
//! believes in:
//!
//! * each transition is stored in the rollout of the context that was active when it was taken;
//! * a context's learner updates once its rollout holds `update_every` transitions (the paper:
//!   2000 = 20 episodes), the open segment bootstrapped with `V(s_{t+1})`;
//! * when the detector switches (or creates a context), the transitions the old context's
//!   rollout received after the estimated change point — the last step at which the winning
//!   CUSUM statistic was zero — are dropped (they were taken in the other medium), the kept part
//!   is closed with the value of the first dropped state, and the triggering transition is
//!   discarded from both rollouts (it was taken by the old policy);
//! * a created context's learner starts as a copy of the current one (NOTES §2; weights and
//!   optimiser state, with its own sampling stream) or fresh, as configured; a recurring context
//!   resumes its own learner.

use std::path::Path;

use context_detect::{Detector, DetectorState, Event, LinearGaussian, LinearState};
use microbot_rl::{Ppo, PpoConfig, RlError, RolloutBuffer, UpdateStats};
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::{Experiment, NewContextPolicy};
use crate::env::{MediumId, Schedule};

/// The three kinds of agent of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AgentKind {
    /// Trained only in the viscous fluid, no detection (green in the paper).
    ViscousSpecialist,
    /// Trained only on the frictional substrate, no detection (red).
    FrictionSpecialist,
    /// Trained in the alternating schedule with context detection (blue).
    ContextDetecting,
}

impl AgentKind {
    /// Every kind, in report order.
    pub const ALL: [AgentKind; 3] =
        [AgentKind::ContextDetecting, AgentKind::ViscousSpecialist, AgentKind::FrictionSpecialist];

    /// Short name used in files (`cd`, `viscous_specialist`, `friction_specialist`).
    pub fn name(self) -> &'static str {
        match self {
            AgentKind::ViscousSpecialist => "viscous_specialist",
            AgentKind::FrictionSpecialist => "friction_specialist",
            AgentKind::ContextDetecting => "cd",
        }
    }

    /// Parse [`AgentKind::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The medium schedule the agent trains in.
    pub fn training_schedule(self, exp: &Experiment) -> Schedule {
        let t = exp.config().training;
        match self {
            AgentKind::ViscousSpecialist => Schedule::Fixed { medium: MediumId::Viscous },
            AgentKind::FrictionSpecialist => Schedule::Fixed { medium: MediumId::Friction },
            AgentKind::ContextDetecting => {
                Schedule::PeriodicEpisodes { episodes: t.switch_every_episodes, first: t.first_medium }
            }
        }
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// Context whose policy acted.
    pub context: usize,
    /// The detector's verdict on this transition (`Stay` without a detector).
    pub event: Event,
    /// Number of transitions dropped from the old context's rollout at a switch.
    pub dropped: usize,
    /// Statistics of the updates this step triggered.
    pub update: Option<UpdateStats>,
}

/// One step of the robot, as the agent saw and did it.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// What the policy did at `obs`.
    pub acted: &'a microbot_rl::Acted,
    /// Observation before the step.
    pub obs: &'a [f32],
    /// Observation after it (the final observation when the episode was truncated).
    pub next_obs: &'a [f32],
    /// Centroid displacement.
    pub reward: f32,
    /// The episode ended here (time limit).
    pub truncated: bool,
    /// Where the next step starts (the new episode's first observation after a truncation).
    pub reset_obs: &'a [f32],
}

/// A multi-context PPO agent (see the module documentation).
#[derive(Debug, Clone)]
pub struct Agent {
    kind: AgentKind,
    learners: Vec<Ppo>,
    buffers: Vec<RolloutBuffer>,
    /// Global step index of every transition in each rollout.
    buffer_steps: Vec<Vec<u64>>,
    detector: Option<Detector<LinearGaussian>>,
    /// Per context (and the new-context hypothesis): the last step its CUSUM statistic was 0.
    last_zero: Vec<u64>,
    last_zero_new: u64,
    seed: u64,
    update_every: usize,
    dt: f64,
    drop_after_change: bool,
    new_context_policy: NewContextPolicy,
    ppo: PpoConfig,
    steps: u64,
    x: [f64; 4],
}

/// A seed for stream `k` of job seed `seed` (SplitMix64 of both).
pub fn derive_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(0x6a09_e667_f3bc_c909);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Agent {
    /// A fresh agent of `kind` whose random streams derive from `seed`.
    ///
    /// ```
    /// use experiments::agent::{Agent, AgentKind};
    /// use experiments::config::ExperimentConfig;
    /// let exp = ExperimentConfig::default().check().unwrap();
    /// let mut agent = Agent::new(AgentKind::ContextDetecting, &exp, 7).unwrap();
    /// let acted = agent.act(&[0.8, 0.9], false); // sampled, with log-probability and value
    /// assert_eq!((acted.actions.len(), acted.logp.len()), (2, 1));
    /// assert_eq!((agent.n_contexts(), agent.current()), (1, 0));
    /// assert!(agent.detector().is_some());
    /// ```
    pub fn new(kind: AgentKind, exp: &Experiment, seed: u64) -> Result<Self, ExperimentError> {
        let cfg = exp.config();
        let ppo = PpoConfig { seed: derive_seed(seed, 1), ..cfg.ppo.clone() };
        let learner = Ppo::new(ppo.clone(), 2, 2)?;
        let detector = match kind {
            AgentKind::ContextDetecting => {
                let model = crate::features::partial_model(cfg)?;
                Some(Detector::new(cfg.detection.detector.clone(), model)?)
            }
            _ => None,
        };
        Ok(Self {
            kind,
            learners: vec![learner],
            buffers: vec![RolloutBuffer::new(1, 2, 2)],
            buffer_steps: vec![vec![]],
            detector,
            last_zero: vec![0],
            last_zero_new: 0,
            seed,
            update_every: cfg.training.update_every,
            dt: exp.params().dt(),
            drop_after_change: cfg.detection.drop_after_change,
            new_context_policy: cfg.detection.new_context_policy,
            ppo,
            steps: 0,
            x: [0.0; 4],
        })
    }

    /// The agent's kind.
    pub fn kind(&self) -> AgentKind {
        self.kind
    }

    /// The context whose policy acts now.
    pub fn current(&self) -> usize {
        self.detector.as_ref().map_or(0, |d| d.current())
    }

    /// Number of contexts (learners).
    pub fn n_contexts(&self) -> usize {
        self.learners.len()
    }

    /// The learner of context `k`.
    pub fn learner(&self, k: usize) -> &Ppo {
        &self.learners[k]
    }

    /// The detector, if the agent has one.
    pub fn detector(&self) -> Option<&Detector<LinearGaussian>> {
        self.detector.as_ref()
    }

    /// Save what acting needs — every context's learner (`ctx<k>.json`, microbot-rl checkpoints)
    /// and the detector (`detector.json`) — into `dir`. Rollouts in progress are not saved.
    pub fn save(&self, dir: &Path) -> Result<(), ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io { path: dir.to_path_buf(), source })?;
        for (k, l) in self.learners.iter().enumerate() {
            l.save(&dir.join(format!("ctx{k}.json")))?;
        }
        if let Some(det) = &self.detector {
            let json = serde_json::to_string(&det.state(LinearGaussian::state)).expect("detector state serialises");
            crate::outputs::write_atomic(&dir.join("detector.json"), json.as_bytes())?;
        }
        Ok(())
    }

    /// An agent of `kind` restored from [`Agent::save`] (for evaluation: it acts and detects
    /// exactly as the saved one; learning restarts from empty rollouts).
    pub fn load(kind: AgentKind, exp: &Experiment, dir: &Path) -> Result<Self, ExperimentError> {
        let mut agent = Self::new(kind, exp, 0)?;
        let mut learners = vec![];
        while dir.join(format!("ctx{}.json", learners.len())).exists() {
            learners.push(Ppo::load(&dir.join(format!("ctx{}.json", learners.len())))?);
        }
        if learners.is_empty() {
            return Err(ExperimentError::Usage(format!("{}: no saved learner (ctx0.json)", dir.display())));
        }
        if let Some(det) = &mut agent.detector {
            let path = dir.join("detector.json");
            let text =
                std::fs::read_to_string(&path).map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
            let corrupt = |reason: String| ExperimentError::Corrupt { path: path.clone(), reason };
            let state: DetectorState<LinearState> = serde_json::from_str(&text).map_err(|e| corrupt(e.to_string()))?;
            let features = crate::features::features(exp.config());
            *det = Detector::from_state(state, |s| LinearGaussian::from_state(s, features.clone()))
                .map_err(|e| corrupt(e.to_string()))?;
            if det.n_contexts() != learners.len() {
                return Err(corrupt(format!("{} contexts but {} learners", det.n_contexts(), learners.len())));
            }
        }
        let k = learners.len();
        agent.learners = learners;
        agent.buffers = vec![RolloutBuffer::new(1, 2, 2); k];
        agent.buffer_steps = vec![vec![]; k];
        agent.last_zero = vec![0; k];
        Ok(agent)
    }

    /// The action of the current context's policy at observation `obs`: sampled (with its log-probability
    /// and value, for learning) or the mean.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> microbot_rl::Acted {
        let k = self.current();
        let learner = &mut self.learners[k];
        if !deterministic {
            learner.observe_raw(obs, 1);
        }
        learner.act(obs, 1, deterministic)
    }

    /// Feed one transition (see [`Transition`]). With `learn`, the transition is stored and
    /// learners update when their rollout is full; without, only the detector follows it.
    pub fn observe(&mut self, tr: Transition<'_>, learn: bool) -> Result<StepOutcome, ExperimentError> {
        let Transition { acted, obs, next_obs, reward, truncated, reset_obs } = tr;
        let t = self.steps;
        self.steps += 1;
        let c = self.current();
        let mut event = Event::Stay;
        if let Some(det) = &mut self.detector {
            self.x = [
                obs[0] as f64,
                obs[1] as f64,
                (next_obs[0] as f64 - obs[0] as f64) / self.dt,
                (next_obs[1] as f64 - obs[1] as f64) / self.dt,
            ];
            event = det.observe(&self.x, &[reward as f64])?;
            // The change-point estimate: one step after the winner's statistic was last zero
            // (`last_zero` still holds the steps before this one).
            let change_at = match event {
                Event::Stay => None,
                Event::Switched { to, .. } => Some(self.last_zero[to] + 1),
                Event::Created { .. } => Some(self.last_zero_new + 1),
            };
            let st = det.statistics();
            self.last_zero.resize(st.w.len(), t);
            if change_at.is_none() {
                for (k, w) in st.w.iter().enumerate() {
                    if *w == 0.0 {
                        self.last_zero[k] = t;
                    }
                }
                if st.w_new == 0.0 {
                    self.last_zero_new = t;
                }
            }
            if let Some(change_at) = change_at {
                // The statistics were reset by the switch.
                self.last_zero.fill(t);
                self.last_zero_new = t;
                let mut dropped = 0;
                if learn && self.drop_after_change {
                    let steps = &mut self.buffer_steps[c];
                    let keep = steps.partition_point(|&s| s < change_at);
                    dropped = steps.len() - keep;
                    steps.truncate(keep);
                    self.buffers[c].truncate(0, keep);
                }
                if learn {
                    // Nothing dropped: the last kept transition led to `obs`.
                    self.close_open_segment(c, obs);
                }
                if let Event::Created { id, .. } = event {
                    self.create_context(id, c)?;
                }
                // The triggering transition was taken by the old policy: it trains neither.
                return Ok(StepOutcome { context: c, event, dropped: dropped + 1, update: None });
            }
        }
        let mut update = None;
        if learn {
            self.buffers[c].push(0, &acted.obs, &acted.actions, acted.logp[0], acted.values[0], reward);
            self.buffer_steps[c].push(t);
            if truncated {
                let v = self.learners[c].value(next_obs, 1)[0];
                self.buffers[c].end_segment(0, v);
            }
            if self.buffers[c].len() >= self.update_every {
                self.close_open_segment(c, if truncated { reset_obs } else { next_obs });
                let stats = self.learners[c].update(&self.buffers[c])?;
                self.buffers[c].clear();
                self.buffer_steps[c].clear();
                update = Some(stats);
            }
        }
        Ok(StepOutcome { context: c, event, dropped: 0, update })
    }

    /// Close context `k`'s open segment (if any) with `V_k(obs)`.
    fn close_open_segment(&mut self, k: usize, obs: &[f32]) {
        if !self.buffers[k].is_closed() {
            let v = self.learners[k].value(obs, 1)[0];
            self.buffers[k].end_segment(0, v);
        }
    }

    fn create_context(&mut self, id: usize, from: usize) -> Result<(), RlError> {
        debug_assert_eq!(id, self.learners.len());
        let seed = derive_seed(self.seed, 100 + id as u64);
        let learner = match self.new_context_policy {
            NewContextPolicy::Copy => {
                let mut l = self.learners[from].clone();
                l.reseed(seed);
                l
            }
            NewContextPolicy::Fresh => Ppo::new(PpoConfig { seed, ..self.ppo.clone() }, 2, 2)?,
        };
        self.learners.push(learner);
        self.buffers.push(RolloutBuffer::new(1, 2, 2));
        self.buffer_steps.push(vec![]);
        Ok(())
    }
}
