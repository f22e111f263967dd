//! The agents of the paper: a specialist per medium and the context-detecting agent.
//!
//! Every agent is a [`context_ppo::ContextualPpo`]: one PPO learner per context, the rules of
//! routing, cutting at the change point, dropping the trigger and copying or resuming learners
//! stated and tested there. A specialist has a single context and no detector. The
//! context-detecting agent (Zou et al. 2023, after Alegre et al.'s MBCD) runs the MCUSUM
//! detector of `context-detect` on every transition with the partial models of
//! [`crate::models`], fed `x = (L_1, …, L_k, L̇_1, …, L̇_k) → r`: the shape before the step, the rates
//! the physics applied (the policy's action after clipping) and the reward, all exact (`f64`,
//! [`RobotEnv::model_transition`](crate::env::RobotEnv::model_transition)).

use std::path::Path;

use context_detect::{Detector, DetectorState};
use context_ppo::ContextualPpo;
use microbot_rl::{Acted, Ppo};
use serde::{Deserialize, Serialize};

pub use context_ppo::{StepOutcome, Transition, derive_seed};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::env::{MediumIx, Schedule};
use crate::models::{AnyModel, AnyModelState};

/// The kinds of agent: the context-detecting agent, and one specialist per training medium.
///
/// Serialised (and in files) by name: `cd`, `<medium>_specialist`.
///
/// ```
/// use experiments::agent::AgentKind;
/// let k = AgentKind::from_name("friction_specialist").unwrap();
/// assert_eq!(k, AgentKind::Specialist("friction".into()));
/// assert_eq!(k.name(), "friction_specialist");
/// assert_eq!(AgentKind::from_name("cd"), Some(AgentKind::ContextDetecting));
/// assert_eq!(AgentKind::from_name("robot"), None);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum AgentKind {
    /// Trained in the training cycle with context detection (blue in the paper).
    ContextDetecting,
    /// Trained only in the named medium, no detection (the paper's green fluid and red
    /// friction specialists).
    Specialist(String),
}

impl From<AgentKind> for String {
    fn from(k: AgentKind) -> String {
        k.name()
    }
}

impl TryFrom<String> for AgentKind {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        AgentKind::from_name(&s).ok_or_else(|| format!("unknown agent kind {s:?}"))
    }
}

impl AgentKind {
    /// Every kind of an experiment, in report order: the detecting agent, then the specialist of
    /// each training medium.
    pub fn all(exp: &Experiment) -> Vec<AgentKind> {
        std::iter::once(AgentKind::ContextDetecting)
            .chain(exp.training_media().iter().map(|&m| AgentKind::Specialist(exp.media()[m].name.clone())))
            .collect()
    }

    /// Name used in files (`cd`, `viscous_specialist`, …).
    pub fn name(&self) -> String {
        match self {
            AgentKind::ContextDetecting => "cd".into(),
            AgentKind::Specialist(m) => format!("{m}_specialist"),
        }
    }

    /// Parse [`AgentKind::name`] (the medium is checked against an experiment elsewhere).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cd" => Some(AgentKind::ContextDetecting),
            _ => name.strip_suffix("_specialist").filter(|m| !m.is_empty()).map(|m| AgentKind::Specialist(m.into())),
        }
    }

    /// The specialist's medium (`None` for the detecting agent or a medium `exp` lacks).
    pub fn medium(&self, exp: &Experiment) -> Option<MediumIx> {
        match self {
            AgentKind::ContextDetecting => None,
            AgentKind::Specialist(m) => exp.medium_index(m),
        }
    }

    /// The medium schedule the agent trains in.
    pub fn training_schedule(&self, exp: &Experiment) -> Result<Schedule, ExperimentError> {
        let every = exp.config().training.switch_every_episodes;
        match self {
            AgentKind::ContextDetecting => Ok(Schedule::CycleEpisodes { episodes: every, cycle: exp.cycle().to_vec() }),
            AgentKind::Specialist(_) => self
                .medium(exp)
                .map(|medium| Schedule::Fixed { medium })
                .ok_or_else(|| ExperimentError::Usage(format!("{}: no such medium in the configuration", self.name()))),
        }
    }
}

/// A multi-context PPO agent of one of the paper's kinds (see the module documentation).
#[derive(Debug, Clone)]
pub struct Agent {
    kind: AgentKind,
    inner: ContextualPpo<AnyModel>,
}

/// What an agent's detector cost (wall time; see [`Agent::detector_cost`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DetectorCost {
    /// Transitions observed.
    pub observations: u64,
    /// Seconds inside the detector, fits included.
    pub seconds: f64,
    /// Of which fitting partial models.
    pub fit_seconds: f64,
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
        let ppo = exp.ppo().clone().with_seed(derive_seed(seed, 1));
        let detector = match kind {
            AgentKind::ContextDetecting => {
                let model = exp.partial_model(derive_seed(seed, 3))?;
                Some(Detector::new(exp.detector().clone(), model)?)
            }
            _ => None,
        };
        let inner = ContextualPpo::new(ppo, exp.arms(), exp.arms(), detector, exp.switching(), seed)?;
        Ok(Self { kind, inner })
    }

    /// The agent's kind.
    pub fn kind(&self) -> &AgentKind {
        &self.kind
    }

    /// The context whose policy acts now.
    pub fn current(&self) -> usize {
        self.inner.current()
    }

    /// Number of contexts (learners).
    pub fn n_contexts(&self) -> usize {
        self.inner.n_contexts()
    }

    /// The learner of context `k`.
    pub fn learner(&self, k: usize) -> &Ppo {
        self.inner.learner(k)
    }

    /// The detector, if the agent has one.
    pub fn detector(&self) -> Option<&Detector<AnyModel>> {
        self.inner.detector()
    }

    /// What the detector cost so far: observations, wall time inside it and, of that, fitting
    /// (not saved: a loaded agent starts from zero).
    pub fn detector_cost(&self) -> DetectorCost {
        let Some(d) = self.inner.detector() else { return DetectorCost::default() };
        let fit: std::time::Duration = (0..d.n_contexts()).map(|k| d.model(k).fit_time()).sum();
        DetectorCost {
            observations: d.steps(),
            seconds: self.inner.detector_time().as_secs_f64(),
            fit_seconds: fit.as_secs_f64(),
        }
    }

    /// Save what acting needs — every context's learner (`ctx<k>.json`, microbot-rl checkpoints)
    /// and the detector (`detector.json`) — into `dir`. Rollouts in progress are not saved.
    pub fn save(&self, dir: &Path) -> Result<(), ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io { path: dir.to_path_buf(), source })?;
        for k in 0..self.n_contexts() {
            self.learner(k).save(&dir.join(format!("ctx{k}.json")))?;
        }
        if let Some(det) = self.detector() {
            let json = serde_json::to_string(&det.state(AnyModel::state)).expect("detector state serialises");
            crate::fsio::write_atomic(&dir.join("detector.json"), json.as_bytes())?;
        }
        Ok(())
    }

    /// An agent of `kind` restored from [`Agent::save`] (for evaluation: it acts and detects
    /// exactly as the saved one; learning restarts from empty rollouts).
    pub fn load(kind: AgentKind, exp: &Experiment, dir: &Path) -> Result<Self, ExperimentError> {
        let mut learners = vec![];
        while dir.join(format!("ctx{}.json", learners.len())).exists() {
            learners.push(Ppo::load(&dir.join(format!("ctx{}.json", learners.len())))?);
        }
        if learners.is_empty() {
            return Err(ExperimentError::Usage(format!("{}: no saved learner (ctx0.json)", dir.display())));
        }
        let detector = match kind {
            AgentKind::ContextDetecting => {
                let path = dir.join("detector.json");
                let text = std::fs::read_to_string(&path)
                    .map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
                let corrupt = |reason: String| ExperimentError::Corrupt { path: path.clone(), reason };
                let state: DetectorState<AnyModelState> =
                    serde_json::from_str(&text).map_err(|e| corrupt(e.to_string()))?;
                let det =
                    Detector::from_state(state, |s| AnyModel::from_state(s, exp.config().detection.partial_model))
                        .map_err(|e| corrupt(e.to_string()))?;
                if det.n_contexts() != learners.len() {
                    return Err(corrupt(format!("{} contexts but {} learners", det.n_contexts(), learners.len())));
                }
                Some(det)
            }
            _ => None,
        };
        let inner = ContextualPpo::from_parts(learners, detector, exp.switching(), 0)?;
        Ok(Self { kind, inner })
    }

    /// The action of the current context's policy at observation `obs`: sampled (with its log-probability
    /// and value, for learning) or the mean.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Acted {
        self.inner.act(obs, deterministic)
    }

    /// Feed one transition (the robot's episodes end by time limit only: `terminated` is
    /// false), with what the partial models see of it: `(x, y)` from
    /// [`RobotEnv::model_transition`](crate::env::RobotEnv::model_transition) — the arm lengths,
    /// the applied rates and the reward, exact. With `learn`, the transition is stored and
    /// learners update when their rollout is full; without, only the detector follows it.
    pub fn observe(
        &mut self,
        tr: Transition<'_>,
        (x, y): (&[f64], f64),
        learn: bool,
    ) -> Result<StepOutcome, ExperimentError> {
        Ok(self.inner.observe(tr, x, &[y], learn)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;

    fn exp() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../tests/data/tiny.toml")).unwrap().check().unwrap()
    }

    /// Names round-trip; the specialists train in one medium, the detecting agent goes through
    /// `training.cycle`, `switch_every_episodes` episodes each.
    #[test]
    fn kinds_have_names_and_training_schedules() {
        let exp = exp();
        let kinds = AgentKind::all(&exp);
        assert_eq!(
            kinds.iter().map(AgentKind::name).collect::<Vec<_>>(),
            ["cd", "viscous_specialist", "friction_specialist"]
        );
        for k in &kinds {
            assert_eq!(AgentKind::from_name(&k.name()).as_ref(), Some(k));
        }
        assert_eq!(AgentKind::from_name("robot"), None);
        assert_eq!(AgentKind::from_name("_specialist"), None);
        let (viscous, friction) = (exp.medium_index("viscous").unwrap(), exp.medium_index("friction").unwrap());
        let s = AgentKind::ContextDetecting.training_schedule(&exp).unwrap();
        let every = exp.config().training.switch_every_episodes;
        assert_eq!(s.medium_at(0, 0), viscous);
        assert_eq!(s.medium_at(every - 1, 0), viscous);
        assert_eq!(s.medium_at(every, 0), friction);
        assert_eq!(s.medium_at(2 * every, 0), viscous);
        let f = kinds[2].training_schedule(&exp).unwrap();
        assert!((0..5 * every).all(|e| f.medium_at(e, 0) == friction));
        assert!(AgentKind::Specialist("honey".into()).training_schedule(&exp).is_err());
    }

    /// Only the detecting agent has a detector; a saved agent loads back acting and detecting as
    /// before (a deterministic action is the same bits; the detector's verdicts on the same
    /// transitions are the same); a folder without a learner is named.
    #[test]
    fn an_agent_saves_and_loads_exactly() {
        let exp = exp();
        assert!(Agent::new(AgentKind::Specialist("viscous".into()), &exp, 3).unwrap().detector().is_none());
        let mut a = Agent::new(AgentKind::ContextDetecting, &exp, 3).unwrap();
        let dir = std::env::temp_dir().join(format!("microbot-agent-unit-{}", std::process::id()));
        a.save(&dir).unwrap();
        let mut b = Agent::load(AgentKind::ContextDetecting, &exp, &dir).unwrap();
        for k in 0..40 {
            let obs = [0.6 + 0.01 * k as f32, 0.9 - 0.005 * k as f32];
            let (x, y) = (a.act(&obs, true), b.act(&obs, true));
            assert_eq!(x.actions, y.actions);
            let acted = x;
            let tr = Transition {
                acted: &acted,
                obs: &obs,
                next_obs: &obs,
                reward: 0.01,
                terminated: false,
                truncated: false,
                reset_obs: &obs,
            };
            let model_x = [obs[0] as f64, obs[1] as f64, 0.1, -0.1];
            let (oa, ob) =
                (a.observe(tr, (&model_x, 0.01), false).unwrap(), b.observe(tr, (&model_x, 0.01), false).unwrap());
            assert_eq!((oa.context, oa.event), (ob.context, ob.event));
        }
        let empty = dir.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        let err = Agent::load(AgentKind::ContextDetecting, &exp, &empty).unwrap_err().to_string();
        assert!(err.contains("ctx0.json"), "{err}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
