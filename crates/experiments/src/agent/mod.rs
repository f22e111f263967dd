//! The agents of the paper: a specialist per medium and the context-detecting agent.
//!
//! Every agent is a [`context_ppo::ContextualPpo`]: one PPO learner per context, the rules of
//! routing, cutting at the change point, dropping the trigger and copying or resuming learners
//! stated and tested there. A specialist has a single context and no detector. The
//! context-detecting agent (Zou et al. 2023, after Alegre et al.'s MBCD) runs the MCUSUM
//! detector of `context-detect` on every transition with the partial models of
//! [`crate::world::models`], fed `x = (L_1, …, L_k, L̇_1, …, L̇_k) → r`: the shape before the step,
//! the rates the physics applied (the policy's action after clipping) and the reward, all exact
//! (`f64`, [`RobotEnv::model_transition`](crate::world::RobotEnv::model_transition)). The
//! baseline `single` is one learner trained through the same switches; `history` is the same
//! with a memory of its last steps in its input ([`memory`]); the `oracle` has one learner per
//! training medium (context `p` = the `p`-th training medium) and is told, before every action,
//! the medium the step will be taken in ([`Agent::tell`]); its learners start as the detecting
//! agent's contexts do (a copy at the first switch, in the paper), `oracle_fresh`'s apart.
//!
//! * this module — [`Agent`]: acting, observing, saving and loading;
//! * [`train`](mod@train) — a job's training run and the whole job ([`train_and_evaluate`]: train, score,
//!   record the gaits, run the tests);
//! * [`memory`] — the window of past steps `history` reads;
//! * [`evaluate`] — a trained agent's deterministic score, gaits and test traces, and the step
//!   loop ([`drive`]) the studies and movies share.

pub mod evaluate;
pub mod memory;
pub mod scale;
pub mod train;

use std::path::Path;

use context_detect::{Detector, DetectorState, Event};
use context_ppo::ContextualPpo;
use microbot_rl::recurrent::{Online, RecurrentPpo};
use microbot_rl::{Acted, Ppo};

pub use context_ppo::{StepOutcome, Transition};
pub use evaluate::{Driven, deploy, drive, gait, score, test_start, trace, trace_with};
pub use memory::Memory;
pub use scale::RewardScale;

/// The file of a saved recurrent learner in an agent's folder.
const RECURRENT_FILE: &str = "recurrent.json";
pub use train::{evaluate_trained, train, train_and_evaluate};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::jobs::{AgentKind, DetectorCost, Job};
use crate::kinds::{OracleStart, Rules};
use crate::seeds::{self, Stream};
use crate::world::{AnyModel, AnyModelState, MediumIx};

/// What acts and learns: one PPO learner per context, with a detector or without (every kind
/// but `recurrent`), or one recurrent learner with its stream.
#[derive(Debug, Clone)]
enum Brain {
    Contextual(ContextualPpo<AnyModel>),
    Recurrent(RecurrentBrain),
}

/// The `recurrent` kind's learner and stream, and the switching rules it is given (it reads
/// only `update_every`: it never switches).
#[derive(Debug, Clone)]
struct RecurrentBrain {
    online: Online,
    switching: context_ppo::SwitchingValidParams,
}

/// What a policy remembers while it is evaluated on many robots at once ([`Agent::memory`]):
/// `history`'s window of past steps, or the `recurrent` kind's hidden states.
#[derive(Debug, Clone)]
pub enum Recall {
    /// The window of past steps ([`Memory`]).
    Window(Memory),
    /// The `recurrent` kind's: the last step of every robot (its input beside the arm
    /// lengths) and the GRU states.
    Hidden {
        /// A window of one step.
        window: Memory,
        /// The GRU states of every robot.
        states: microbot_rl::recurrent::Memory,
    },
}

impl Recall {
    /// Remember what robot `row`'s last step did, `(x, y)` as the partial models see it (the
    /// window keeps it; hidden states moved on when the policy acted).
    pub fn remember(&mut self, row: usize, x: &[f64], y: f64) {
        match self {
            Recall::Window(m) | Recall::Hidden { window: m, .. } => m.remember(row, x, y),
        }
    }
}

/// A multi-context PPO agent of one of the paper's kinds (see the module documentation).
#[derive(Debug, Clone)]
pub struct Agent {
    kind: AgentKind,
    brain: Brain,
    /// The oracle's context of each medium of the experiment (`None`: a medium it did not train
    /// in); empty for the other kinds.
    contexts_of_media: Vec<Option<usize>>,
    /// `history`'s window of past steps (`None` for the other kinds).
    memory: Option<Memory>,
    /// The memory kinds' running reward scale (`training.reward_scale_horizon`; `None`: raw).
    reward_scale: Option<RewardScale>,
    /// The policy's inputs of the last step (with a memory): before it, after it, and where the
    /// next step starts.
    inputs: [Vec<f32>; 3],
}

impl Agent {
    /// A fresh agent of `kind` whose random streams derive from `seed`.
    ///
    /// ```
    /// use experiments::agent::Agent;
    /// use experiments::jobs::AgentKind;
    /// use experiments::config::ExperimentConfig;
    /// let exp = ExperimentConfig::default().check().unwrap();
    /// let mut agent = Agent::new(AgentKind::ContextDetecting, &exp, 7).unwrap();
    /// let acted = agent.act(&[0.8, 0.9], false); // sampled, with log-probability and value
    /// assert_eq!((acted.actions.len(), acted.logp.len()), (2, 1));
    /// assert_eq!((agent.n_contexts(), agent.current()), (1, 0));
    /// assert!(agent.detector().is_some());
    /// ```
    pub fn new(kind: AgentKind, exp: &Experiment, seed: u64) -> Result<Self, ExperimentError> {
        if kind.recipe().recurrent {
            let params = Self::recurrent_params(exp)?.clone().with_seed(seeds::derive(seed, Stream::FirstLearner));
            let obs_dim = Self::memory_of(&kind, exp, 1).map_or(exp.arms(), |m| m.obs_dim());
            let ppo = RecurrentPpo::new(params, obs_dim, exp.arms())?;
            return Ok(Self::recurrent(kind, exp, ppo));
        }
        let ppo = exp.ppo().clone().with_seed(seeds::derive(seed, Stream::FirstLearner));
        let detector = match Self::detector_params(&kind, exp)? {
            Some(params) => {
                let model = exp.partial_model(seeds::derive(seed, Stream::PartialModel))?;
                Some(Detector::new(params.clone(), model)?)
            }
            None => None,
        };
        let memory = Self::memory_of(&kind, exp, 1);
        let obs_dim = memory.as_ref().map_or(exp.arms(), Memory::obs_dim);
        let media = exp.training_media().len();
        let inner = match kind.recipe().oracle {
            Some(OracleStart::AsDetecting) => {
                ContextualPpo::announced(ppo, obs_dim, exp.arms(), media, exp.switching(), seed)?
            }
            Some(OracleStart::Fresh) => {
                let fresh = context_ppo::SwitchingParams {
                    new_context: context_ppo::NewContext::Fresh,
                    ..*exp.switching().params()
                }
                .check()?;
                ContextualPpo::announced(ppo, obs_dim, exp.arms(), media, fresh, seed)?
            }
            None => ContextualPpo::new(ppo, obs_dim, exp.arms(), detector, Self::switching_of(&kind, exp), seed)?,
        };
        let contexts_of_media = Self::contexts_of_media(&kind, exp);
        let reward_scale = Self::reward_scale_of(&kind, exp);
        Ok(Self {
            kind,
            brain: Brain::Contextual(inner),
            contexts_of_media,
            memory,
            reward_scale,
            inputs: Default::default(),
        })
    }

    /// A `recurrent` agent of `kind` with learner `ppo`.
    fn recurrent(kind: AgentKind, exp: &Experiment, ppo: RecurrentPpo) -> Self {
        let brain = RecurrentBrain { online: Online::new(ppo), switching: exp.switching() };
        let memory = Self::memory_of(&kind, exp, 1);
        let reward_scale = Self::reward_scale_of(&kind, exp);
        Self {
            kind,
            brain: Brain::Recurrent(brain),
            contexts_of_media: vec![],
            memory,
            reward_scale,
            inputs: Default::default(),
        }
    }

    /// The recurrent learner's settings, or an error naming the missing table.
    fn recurrent_params(exp: &Experiment) -> Result<&microbot_rl::recurrent::RecurrentValidParams, ExperimentError> {
        exp.recurrent().ok_or_else(|| {
            ExperimentError::config("training.recurrent", "the recurrent kind needs a [training.recurrent] table")
        })
    }

    /// The detector parameters of `kind` (`None`: a kind without a detector): by its recipe's
    /// rules, the configuration's or the adaptive kind's own (`[detection.adaptive]`, an error
    /// if the configuration lacks it).
    fn detector_params<'a>(
        kind: &AgentKind,
        exp: &'a Experiment,
    ) -> Result<Option<&'a context_detect::DetectorValidParams>, ExperimentError> {
        let recipe = kind.recipe();
        if !recipe.detector {
            return Ok(None);
        }
        Ok(Some(match recipe.rules {
            Rules::Configured => exp.detector(),
            Rules::Adaptive => Self::adaptive_rules(exp, recipe.without)?.detector(),
        }))
    }

    /// The adaptive rules with `without` left out, or an error naming the missing table.
    fn adaptive_rules(
        exp: &Experiment,
        without: Option<crate::kinds::AdaptiveRule>,
    ) -> Result<&crate::config::AdaptiveRules, ExperimentError> {
        exp.adaptive_without(without).ok_or_else(|| {
            ExperimentError::config("detection.adaptive", "the adaptive kind needs a [detection.adaptive] table")
        })
    }

    /// The adaptive rules `kind` follows (`None`: the configuration's).
    fn adaptive_rules_of<'a>(kind: &AgentKind, exp: &'a Experiment) -> Option<&'a crate::config::AdaptiveRules> {
        let recipe = kind.recipe();
        (recipe.rules == Rules::Adaptive).then(|| exp.adaptive_without(recipe.without)).flatten()
    }

    /// The switching rules `kind` trains with: the configuration's; the adaptive rules' own,
    /// with the probe (checked present by [`Agent::detector_params`] first).
    fn switching_of(kind: &AgentKind, exp: &Experiment) -> context_ppo::SwitchingValidParams {
        Self::adaptive_rules_of(kind, exp).map_or_else(|| exp.switching(), |rules| rules.switching())
    }

    /// The switching rules `kind` is deployed with (the tests, the studies): the adaptive
    /// rules' own; for the others training's with `evaluation.probe_steps`.
    pub fn deploy_switching_of(kind: &AgentKind, exp: &Experiment) -> context_ppo::SwitchingValidParams {
        Self::adaptive_rules_of(kind, exp).map_or_else(|| exp.deploy_switching(), |rules| rules.switching())
    }

    /// Whether at deployment only the contexts `kind` opens learn, whatever the test says (its
    /// recipe asks for it and its adaptive rules say so).
    pub fn learns_opened_only(kind: &AgentKind, exp: &Experiment) -> bool {
        kind.recipe().learns_opened_only && Self::adaptive_rules_of(kind, exp).is_some_and(|r| r.learn_opened())
    }

    /// The running reward scale of `kind`: the memory kinds' with `training.reward_scale_horizon`.
    fn reward_scale_of(kind: &AgentKind, exp: &Experiment) -> Option<RewardScale> {
        let recipe = kind.recipe();
        exp.reward_scale_horizon().filter(|_| recipe.memory || recipe.recurrent).map(RewardScale::new)
    }

    /// The window of past steps of `kind` for `rows` robots (`None`: a kind without one):
    /// `training.history_steps` steps for `history`, the last step for `recurrent`.
    fn memory_of(kind: &AgentKind, exp: &Experiment, rows: usize) -> Option<Memory> {
        let recipe = kind.recipe();
        if recipe.recurrent {
            return Some(Memory::new(exp, rows, 1));
        }
        recipe.memory.then(|| Memory::new(exp, rows, exp.history_steps()))
    }

    /// An empty memory for `rows` robots acting with this agent's policies (`None` for kinds
    /// that remember nothing): what [`Agent::mean_actions`] reads and moves on, fed with
    /// [`Recall::remember`] after each step.
    pub fn memory(&self, rows: usize) -> Option<Recall> {
        match &self.brain {
            Brain::Recurrent(r) => self
                .memory
                .as_ref()
                .map(|m| Recall::Hidden { window: Memory::new_like(m, rows), states: r.online.learner().memory(rows) }),
            Brain::Contextual(_) => self.memory.as_ref().map(|m| Recall::Window(Memory::new_like(m, rows))),
        }
    }

    /// The mean actions of context `k`'s policy for `n` robots at arm lengths `obs`, reading
    /// `memory` (from [`Agent::memory`]; `None` for kinds without one) — the deterministic
    /// score and gaits run many robots at once this way; `input` is scratch space. Each robot's
    /// first call is its episode's first step (its memory empty).
    ///
    /// # Panics
    /// If `memory` is not what [`Agent::memory`] gives this agent (a caller's error).
    pub fn mean_actions(
        &self,
        k: usize,
        obs: &[f32],
        n: usize,
        memory: Option<&mut Recall>,
        input: &mut Vec<f32>,
    ) -> Vec<f32> {
        match (&self.brain, memory) {
            (Brain::Recurrent(r), Some(Recall::Hidden { window, states })) => {
                window.extend(obs, input);
                r.online.learner().mean_action(input, states, &vec![false; n])
            }
            (Brain::Contextual(c), Some(Recall::Window(m))) => {
                m.extend(obs, input);
                c.learner(k).mean_action(input, n)
            }
            (Brain::Contextual(c), None) => c.learner(k).mean_action(obs, n),
            _ => panic!("mean_actions: the memory must come from this agent's Agent::memory"),
        }
    }

    fn contexts_of_media(kind: &AgentKind, exp: &Experiment) -> Vec<Option<usize>> {
        match kind.recipe().oracle {
            Some(_) => (0..exp.media().len()).map(|m| exp.training_media().iter().position(|&t| t == m)).collect(),
            None => vec![],
        }
    }

    /// Tell the agent the medium of the next step, taken at observation `obs` (with `learn`, a
    /// change of context closes the old context's segment there). Only the oracle listens: it
    /// acts with the learner of that medium (of the last medium it knows, for a medium it did not
    /// train in); the other kinds ignore what they are told.
    ///
    /// ```
    /// use experiments::agent::Agent;
    /// use experiments::config::ExperimentConfig;
    /// use experiments::jobs::AgentKind;
    /// let exp = ExperimentConfig::default().check().unwrap();
    /// let friction = exp.medium_index("friction").unwrap();
    /// let mut oracle = Agent::new(AgentKind::Oracle, &exp, 7).unwrap();
    /// oracle.tell(friction, &[0.8, 0.9], true).unwrap();
    /// assert_eq!((oracle.n_contexts(), oracle.current()), (2, 1));
    /// let mut single = Agent::new(AgentKind::Single, &exp, 7).unwrap();
    /// single.tell(friction, &[0.8, 0.9], true).unwrap();
    /// assert_eq!((single.n_contexts(), single.current()), (1, 0));
    /// ```
    pub fn tell(&mut self, medium: MediumIx, obs: &[f32], learn: bool) -> Result<(), ExperimentError> {
        if let (Some(&Some(k)), Brain::Contextual(c)) = (self.contexts_of_media.get(medium), &mut self.brain) {
            c.announce(k, obs, learn)?;
        }
        Ok(())
    }

    /// Empty the window of past steps (an agent with a memory starts a deployment so; the
    /// other kinds have nothing to forget).
    pub fn forget_past(&mut self) {
        if let Some(m) = &mut self.memory {
            m.clear_all();
        }
        if let Brain::Recurrent(r) = &mut self.brain {
            r.online.forget();
        }
    }

    /// Drop the learners' rollouts in progress (a deployment starts so:
    /// [`ContextualPpo::clear_rollouts`]).
    pub fn clear_rollouts(&mut self) {
        match &mut self.brain {
            Brain::Contextual(c) => c.clear_rollouts(),
            Brain::Recurrent(r) => r.online.clear_rollout(),
        }
    }

    /// The agent's kind.
    pub fn kind(&self) -> &AgentKind {
        &self.kind
    }

    /// The context whose policy acts now.
    pub fn current(&self) -> usize {
        match &self.brain {
            Brain::Contextual(c) => c.current(),
            Brain::Recurrent(_) => 0,
        }
    }

    /// Number of contexts (learners).
    pub fn n_contexts(&self) -> usize {
        match &self.brain {
            Brain::Contextual(c) => c.n_contexts(),
            Brain::Recurrent(_) => 1,
        }
    }

    /// The PPO learner of context `k`.
    ///
    /// # Panics
    /// For the `recurrent` kind, whose one learner is [`Agent::recurrent_learner`].
    pub fn learner(&self, k: usize) -> &Ppo {
        match &self.brain {
            Brain::Contextual(c) => c.learner(k),
            Brain::Recurrent(_) => panic!("the recurrent kind has no PPO learner: see Agent::recurrent_learner"),
        }
    }

    /// The recurrent learner (`None` for every kind but `recurrent`).
    pub fn recurrent_learner(&self) -> Option<&RecurrentPpo> {
        match &self.brain {
            Brain::Recurrent(r) => Some(r.online.learner()),
            Brain::Contextual(_) => None,
        }
    }

    /// Updates done by context `k`'s learner (the recurrent learner's for `k = 0`).
    pub fn updates(&self, k: usize) -> u64 {
        match &self.brain {
            Brain::Contextual(c) => c.learner(k).updates(),
            Brain::Recurrent(r) => r.online.learner().updates(),
        }
    }

    /// The detector, if the agent has one.
    pub fn detector(&self) -> Option<&Detector<AnyModel>> {
        match &self.brain {
            Brain::Contextual(c) => c.detector(),
            Brain::Recurrent(_) => None,
        }
    }

    /// The multi-context learner (`None` for the recurrent kind).
    fn contextual(&self) -> Option<&ContextualPpo<AnyModel>> {
        match &self.brain {
            Brain::Contextual(c) => Some(c),
            Brain::Recurrent(_) => None,
        }
    }

    /// What the detector cost so far: observations, wall time inside it and, of that, fitting
    /// (not saved: a loaded agent starts from zero).
    pub fn detector_cost(&self) -> DetectorCost {
        let Some(c) = self.contextual() else { return DetectorCost::default() };
        let Some(d) = c.detector() else { return DetectorCost::default() };
        let fit: std::time::Duration = (0..d.n_contexts()).map(|k| d.model(k).fit_time()).sum();
        DetectorCost {
            observations: d.steps(),
            seconds: c.detector_time().as_secs_f64(),
            fit_seconds: fit.as_secs_f64(),
        }
    }

    /// Save what acting needs — every context's learner (`ctx<k>.json`, microbot-rl checkpoints)
    /// and the detector (`detector.json`), or the recurrent learner (`recurrent.json`) — into
    /// `dir`. Rollouts in progress are not saved.
    pub fn save(&self, dir: &Path) -> Result<(), ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io { path: dir.to_path_buf(), source })?;
        if let Some(r) = self.recurrent_learner() {
            return Ok(r.save(&dir.join(RECURRENT_FILE))?);
        }
        for k in 0..self.n_contexts() {
            self.learner(k).save(&dir.join(format!("ctx{k}.json")))?;
        }
        if let Some(det) = self.detector() {
            let json = serde_json::to_string(&det.state(AnyModel::state)).expect("detector state serialises");
            crate::fsio::write_atomic(&dir.join("detector.json"), json.as_bytes())?;
        }
        Ok(())
    }

    /// The agent of `job` restored from [`Agent::save`]: it acts and detects exactly as the
    /// saved one, and learns on as it would have (its learners' weights, Adam moments and random
    /// streams are saved, and a context it opens gets the learner seed of the job's root seed);
    /// only the rollouts in progress are not saved — learning restarts from empty ones.
    pub fn load(job: &Job, exp: &Experiment, dir: &Path) -> Result<Self, ExperimentError> {
        let kind = job.kind.clone();
        if kind.recipe().recurrent {
            return Self::load_recurrent(kind, exp, dir);
        }
        let mut learners = vec![];
        while dir.join(format!("ctx{}.json", learners.len())).exists() {
            learners.push(Ppo::load(&dir.join(format!("ctx{}.json", learners.len())))?);
        }
        if learners.is_empty() {
            return Err(ExperimentError::Corrupt {
                path: dir.to_path_buf(),
                reason: "no saved learner (ctx0.json)".into(),
            });
        }
        let detector = match Self::detector_params(&kind, exp)? {
            Some(_) => {
                let path = dir.join("detector.json");
                let text = std::fs::read_to_string(&path)
                    .map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
                let corrupt = |reason: String| ExperimentError::Corrupt { path: path.clone(), reason };
                let state: DetectorState<AnyModelState> =
                    serde_json::from_str(&text).map_err(|e| corrupt(e.to_string()))?;
                let det = Detector::from_state(state, |s| AnyModel::from_state(s, exp.partial_model_kind()))
                    .map_err(|e| corrupt(e.to_string()))?;
                if det.n_contexts() != learners.len() {
                    return Err(corrupt(format!("{} contexts but {} learners", det.n_contexts(), learners.len())));
                }
                Some(det)
            }
            None => None,
        };
        let memory = Self::memory_of(&kind, exp, 1);
        let obs_dim = memory.as_ref().map_or(exp.arms(), Memory::obs_dim);
        if learners[0].obs_dim() != obs_dim {
            return Err(ExperimentError::Corrupt {
                path: dir.to_path_buf(),
                reason: format!(
                    "its learner reads {} inputs; a {} agent of this configuration reads {obs_dim}",
                    learners[0].obs_dim(),
                    kind.name()
                ),
            });
        }
        if kind.recipe().oracle.is_some() && learners.len() != exp.training_media().len() {
            return Err(ExperimentError::Corrupt {
                path: dir.to_path_buf(),
                reason: format!(
                    "an oracle needs one learner per training medium ({}), found {}",
                    exp.training_media().len(),
                    learners.len()
                ),
            });
        }
        let inner = ContextualPpo::from_parts(learners, detector, Self::switching_of(&kind, exp), job.seed(exp))?;
        let contexts_of_media = Self::contexts_of_media(&kind, exp);
        let reward_scale = Self::reward_scale_of(&kind, exp);
        Ok(Self {
            kind,
            brain: Brain::Contextual(inner),
            contexts_of_media,
            memory,
            reward_scale,
            inputs: Default::default(),
        })
    }

    /// A `recurrent` agent restored from [`Agent::save`], checked against the configuration.
    fn load_recurrent(kind: AgentKind, exp: &Experiment, dir: &Path) -> Result<Self, ExperimentError> {
        let ppo = RecurrentPpo::load(&dir.join(RECURRENT_FILE))?;
        let want = Self::recurrent_params(exp)?.params();
        let obs_dim = Self::memory_of(&kind, exp, 1).map_or(exp.arms(), |m| m.obs_dim());
        if ppo.obs_dim() != obs_dim || ppo.config().gru_hidden != want.gru_hidden {
            return Err(ExperimentError::Corrupt {
                path: dir.join(RECURRENT_FILE),
                reason: format!(
                    "a recurrent learner of {} inputs and {} units; this configuration's has {} and {}",
                    ppo.obs_dim(),
                    ppo.config().gru_hidden,
                    obs_dim,
                    want.gru_hidden
                ),
            });
        }
        Ok(Self::recurrent(kind, exp, ppo))
    }

    /// A copy of the agent whose detector runs with `params` instead (its models, statistics
    /// and learners as they are): a constant swept on a trained agent. An agent without a
    /// detector is returned as it is.
    ///
    /// ```
    /// use context_detect::DetectorParams;
    /// use experiments::agent::Agent;
    /// use experiments::config::ExperimentConfig;
    /// use experiments::jobs::AgentKind;
    /// let exp = ExperimentConfig::default().check().unwrap();
    /// let agent = Agent::new(AgentKind::ContextDetecting, &exp, 7).unwrap();
    /// let strict = DetectorParams { threshold: 20.0, ..DetectorParams::mbcd() }.check().unwrap();
    /// let strict = agent.with_detector_params(&strict).unwrap();
    /// assert_eq!(strict.detector().unwrap().params().threshold, 20.0);
    /// ```
    pub fn with_detector_params(&self, params: &context_detect::DetectorValidParams) -> Result<Agent, ExperimentError> {
        let mut agent = self.clone();
        if let Brain::Contextual(c) = &mut agent.brain
            && c.detector().is_some()
        {
            c.set_detector_params(params.clone())?;
        }
        Ok(agent)
    }

    /// A copy of the agent that goes on with the switching rules `params`
    /// ([`ContextualPpo::set_switching_params`]: e.g. a probe of its known policies at new
    /// contexts), its learners, rollouts and detector as they are.
    pub fn with_switching(&self, params: context_ppo::SwitchingValidParams) -> Agent {
        let mut agent = self.clone();
        agent.set_switching(params);
        agent
    }

    /// Go on with the switching rules `params` ([`Agent::with_switching`], in place).
    pub fn set_switching(&mut self, params: context_ppo::SwitchingValidParams) {
        match &mut self.brain {
            Brain::Contextual(c) => c.set_switching_params(params),
            Brain::Recurrent(r) => r.switching = params,
        }
    }

    /// The switching rules the agent follows (the recurrent kind reads only `update_every`).
    pub fn switching(&self) -> &context_ppo::SwitchingValidParams {
        match &self.brain {
            Brain::Contextual(c) => c.switching_params(),
            Brain::Recurrent(r) => &r.switching,
        }
    }

    /// The action of the current context's policy at observation `obs`: sampled (with its log-probability
    /// and value, for learning) or the mean.
    /// An agent with a memory reads its window of past steps beside `obs`.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Acted {
        let input: &[f32] = match &self.memory {
            Some(m) => {
                m.extend(obs, &mut self.inputs[0]);
                &self.inputs[0]
            }
            None => obs,
        };
        match &mut self.brain {
            Brain::Recurrent(r) => r.online.act(input, deterministic),
            Brain::Contextual(c) => c.act(input, deterministic),
        }
    }

    /// Feed one transition (the robot's episodes end by time limit only: `terminated` is
    /// false), with what the partial models see of it: `(x, y)` from
    /// [`RobotEnv::model_transition`](crate::world::RobotEnv::model_transition) — the arm lengths,
    /// the applied rates and the reward, exact. With `learn`, the transition is stored and
    /// learners update when their rollout is full; without, only the detector follows it.
    /// An agent with a memory remembers the step (and forgets its past when the episode ends
    /// here), and stores its inputs before and after the step.
    pub fn observe(
        &mut self,
        tr: Transition<'_>,
        (x, y): (&[f64], f64),
        learn: bool,
    ) -> Result<StepOutcome, ExperimentError> {
        let seen = match &mut self.memory {
            None => tr,
            Some(m) => {
                let [before, after, next] = &mut self.inputs;
                m.extend(tr.obs, before);
                m.remember(0, x, y);
                m.extend(tr.next_obs, after);
                if tr.terminated || tr.truncated {
                    m.clear(0);
                }
                m.extend(tr.reset_obs, next);
                Transition { obs: before, next_obs: after, reset_obs: next, ..tr }
            }
        };
        let seen = match &mut self.reward_scale {
            Some(s) if learn => Transition { reward: s.scale(seen.reward), ..seen },
            _ => seen,
        };
        match &mut self.brain {
            Brain::Contextual(c) => Ok(c.observe(seen, x, &[y], learn)?),
            Brain::Recurrent(r) => {
                let every = if learn { r.switching.params().update_every } else { 0 };
                let Transition { acted, reward, terminated, truncated, next_obs, reset_obs, .. } = seen;
                let update = r.online.observe(acted, reward, terminated, truncated, next_obs, reset_obs, every)?;
                Ok(StepOutcome { context: 0, event: Event::Stay, dropped: 0, update })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;

    fn exp() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap().check().unwrap()
    }

    /// A kind that leaves an adaptive rule out follows the rules without it: no probe, or every
    /// context learning at deployment as the test says; the others keep `adaptive`'s.
    #[test]
    fn a_left_out_rule_is_off_in_the_agent() {
        let tiny = include_str!("../../tests/data/tiny.toml");
        let text = format!("{tiny}\n[detection.adaptive]\nleave_one_out = true\n");
        let exp = ExperimentConfig::from_toml(&text).unwrap().check().unwrap();
        let probe = |k: AgentKind| Agent::deploy_switching_of(&k, &exp).params().probe_steps;
        assert_eq!((probe(AgentKind::Adaptive), probe(AgentKind::AdaptiveNoProbe)), (200, 0));
        assert_eq!(probe(AgentKind::AdaptiveNoLearnOpened), 200);
        let learns = |k: AgentKind| Agent::learns_opened_only(&k, &exp);
        assert!(learns(AgentKind::Adaptive) && learns(AgentKind::AdaptiveNoProbe));
        assert!(!learns(AgentKind::AdaptiveNoLearnOpened) && !learns(AgentKind::ContextDetecting));
        let recognises =
            |k: AgentKind| Agent::detector_params(&k, &exp).unwrap().map(|d| d.params().recognise_while_untrusted);
        assert_eq!(recognises(AgentKind::AdaptiveNoRecognise), Some(false));
        assert_eq!(recognises(AgentKind::AdaptiveNoReuse), Some(true));
        assert_eq!(recognises(AgentKind::Single), None);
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
        let mut b = Agent::load(&Job::main(AgentKind::ContextDetecting, 0), &exp, &dir).unwrap();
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
        let err = Agent::load(&Job::main(AgentKind::ContextDetecting, 0), &exp, &empty).unwrap_err().to_string();
        assert!(err.contains("ctx0.json"), "{err}");
        let _ = std::fs::remove_dir_all(dir);
    }

    /// `history` reads its arm lengths and a window of its last steps: a step it observes is
    /// the newest entry of the window, scaled (rates by `rate_max`, the reward by
    /// `rate_max · dt`); an episode's end empties the window, so the next episode's first input
    /// is the lengths and zeros. Saved, it loads back only into a configuration with its window.
    #[test]
    fn history_remembers_its_last_steps_within_an_episode() {
        let exp = exp();
        let mut h = Agent::new(AgentKind::History, &exp, 3).unwrap();
        let k = exp.history_steps();
        assert_eq!(h.learner(0).obs_dim(), 2 + k * 5);
        let obs = [0.8f32, 0.9];
        let acted = h.act(&obs, true);
        assert_eq!(&h.inputs[0][2..], vec![0.0; k * 5].as_slice(), "no past yet");
        let next = [0.81f32, 0.89];
        let tr = |truncated| Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &next,
            reward: 0.004,
            terminated: false,
            truncated,
            reset_obs: &next,
        };
        let x = [0.8, 0.9, 0.1, -0.1];
        h.observe(tr(false), (&x, 0.004), true).unwrap();
        h.act(&next, true);
        let p = exp.params();
        let (rate, reward) = ((0.1 / p.rate_max()) as f32, (0.004 * (1.0 / (p.rate_max() * p.dt()))) as f32);
        assert_eq!(&h.inputs[0][..7], &[0.81, 0.89, 0.8, 0.9, rate, -rate, reward]);
        assert!(h.inputs[0][7..].iter().all(|&v| v == 0.0), "one step remembered");
        h.observe(tr(true), (&x, 0.004), true).unwrap();
        assert_eq!(&h.inputs[1][7..12], &h.inputs[1][2..7], "after the step: two steps remembered");
        h.act(&next, true);
        assert!(h.inputs[0][2..].iter().all(|&v| v == 0.0), "a new episode starts with an empty window");
        let dir = std::env::temp_dir().join(format!("microbot-history-unit-{}", std::process::id()));
        h.save(&dir).unwrap();
        let job = Job::main(AgentKind::History, 0);
        assert_eq!(Agent::load(&job, &exp, &dir).unwrap().learner(0).parameters(), h.learner(0).parameters());
        let mut shorter = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
        shorter.training.history_steps = 2;
        let err = Agent::load(&job, &shorter.check().unwrap(), &dir).unwrap_err().to_string();
        assert!(err.contains("reads 22 inputs") && err.contains("reads 12"), "{err}");
        let _ = std::fs::remove_dir_all(dir);
    }

    /// `recurrent` exists only with `[training.recurrent]`: one GRU learner, no detector, one
    /// context; the same arm lengths twice in an episode get different actions (it remembers)
    /// and the first step of the next episode the first one's again (it forgot); it updates
    /// every `update_every` transitions; saved, it loads back acting the same; its many-robot
    /// mean action is its own deterministic action.
    #[test]
    fn recurrent_is_one_gru_policy_that_remembers_within_an_episode() {
        let plain = exp();
        assert!(!AgentKind::all(&plain).contains(&AgentKind::Recurrent));
        let err = Agent::new(AgentKind::Recurrent, &plain, 3).unwrap_err().to_string();
        assert!(err.contains("training.recurrent"), "{err}");
        let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
        cfg.training.recurrent =
            Some(crate::config::RecurrentConfig { gru_hidden: 8, bptt_len: 5, shared_torso: false });
        let exp = cfg.check().unwrap();
        assert_eq!(AgentKind::all(&exp).last(), Some(&AgentKind::Recurrent));
        let mut a = Agent::new(AgentKind::Recurrent, &exp, 3).unwrap();
        assert!(a.detector().is_none() && a.n_contexts() == 1);
        assert_eq!(a.recurrent_learner().unwrap().obs_dim(), 2 + 5, "the arm lengths and the last step");
        let obs = [0.8f32, 0.9];
        let x = [0.8, 0.9, 0.1, -0.1];
        let step = |a: &mut Agent, truncated: bool, learn: bool| {
            let acted = a.act(&obs, true);
            let tr = Transition {
                acted: &acted,
                obs: &obs,
                next_obs: &obs,
                reward: 0.01,
                terminated: false,
                truncated,
                reset_obs: &obs,
            };
            let out = a.observe(tr, (&x, 0.01), learn).unwrap();
            (acted.actions, out.update.is_some())
        };
        let (first, _) = step(&mut a, false, false);
        let (second, _) = step(&mut a, true, false);
        let (third, _) = step(&mut a, false, false);
        assert_ne!(first, second, "the same arm lengths, another memory");
        assert_eq!(first, third, "a new episode starts from an empty memory");
        let mut memory = a.memory(1);
        assert_eq!(a.mean_actions(0, &obs, 1, memory.as_mut(), &mut vec![]), first);
        a.forget_past();
        let updates: usize = (0..200).map(|k| usize::from(step(&mut a, k % 20 == 19, true).1)).sum();
        assert_eq!((updates, a.updates(0)), (1, 1), "one update per 200 transitions");
        let dir = std::env::temp_dir().join(format!("microbot-recurrent-unit-{}", std::process::id()));
        a.save(&dir).unwrap();
        let mut b = Agent::load(&Job::main(AgentKind::Recurrent, 0), &exp, &dir).unwrap();
        a.forget_past();
        assert_eq!(step(&mut a, false, false).0, step(&mut b, false, false).0);
        let _ = std::fs::remove_dir_all(dir);
    }

    /// `training.reward_scale_horizon` gives the memory kinds, and only them, a running reward
    /// scale; without it none has one.
    #[test]
    fn only_the_memory_kinds_scale_their_rewards() {
        let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
        cfg.training.recurrent = Some(crate::config::RecurrentConfig::default());
        let plain = cfg.check().unwrap();
        cfg.training.reward_scale_horizon = Some(500);
        let exp = cfg.check().unwrap();
        for kind in AgentKind::all(&exp) {
            let memory = kind.recipe().memory || kind.recipe().recurrent;
            assert_eq!(Agent::reward_scale_of(&kind, &exp).is_some(), memory, "{}", kind.name());
            assert!(Agent::reward_scale_of(&kind, &plain).is_none());
        }
        cfg.training.reward_scale_horizon = Some(0);
        assert!(cfg.check().unwrap_err().to_string().contains("training.reward_scale_horizon"));
    }

    /// The oracle's second learner is made when its medium first comes, as a copy of the
    /// acting one; `oracle_fresh` has both from the start, and its first is the oracle's.
    #[test]
    fn the_oracle_copies_where_oracle_fresh_starts_apart() {
        let exp = exp();
        let friction = exp.medium_index("friction").unwrap();
        let mut copy = Agent::new(AgentKind::Oracle, &exp, 5).unwrap();
        let fresh = Agent::new(AgentKind::OracleFresh, &exp, 5).unwrap();
        assert_eq!((copy.n_contexts(), fresh.n_contexts()), (1, 2));
        assert_eq!(copy.learner(0).parameters(), fresh.learner(0).parameters());
        copy.tell(friction, &[0.8, 0.9], true).unwrap();
        assert_eq!(copy.learner(1).parameters(), copy.learner(0).parameters());
        assert_ne!(fresh.learner(1).parameters(), fresh.learner(0).parameters());
        let job = |kind| Job::main(kind, 1);
        assert_eq!(job(AgentKind::OracleFresh).seed(&exp), job(AgentKind::Oracle).seed(&exp), "paired");
    }
    /// `adaptive` exists only with `[detection.adaptive]`; it starts as the detecting agent of
    /// the same seed (the same learner, the same partial model), its detector recognising known
    /// contexts while untrusted and its switching rules probing; the table does not move the
    /// other kinds' training keys, only its own.
    #[test]
    fn adaptive_is_the_detecting_agent_with_its_own_rules() {
        let plain = exp();
        assert!(!AgentKind::all(&plain).contains(&AgentKind::Adaptive));
        assert!(Agent::new(AgentKind::Adaptive, &plain, 3).unwrap_err().to_string().contains("detection.adaptive"));
        let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
        cfg.detection.adaptive = Some(crate::config::AdaptiveConfig::default());
        let exp = cfg.check().unwrap();
        assert_eq!(AgentKind::all(&exp).last(), Some(&AgentKind::Adaptive));
        let (cd, adaptive) = (
            Agent::new(AgentKind::ContextDetecting, &exp, 3).unwrap(),
            Agent::new(AgentKind::Adaptive, &exp, 3).unwrap(),
        );
        assert_eq!(cd.learner(0).parameters(), adaptive.learner(0).parameters());
        let (dc, da) = (cd.detector().unwrap(), adaptive.detector().unwrap());
        assert!(!dc.params().recognise_while_untrusted && da.params().recognise_while_untrusted);
        assert_eq!(adaptive.switching().params().probe_steps, 200);
        assert_eq!(cd.switching().params().probe_steps, 0);
        let job = |kind| Job::main(kind, 1);
        assert_eq!(job(AgentKind::Adaptive).seed(&exp), job(AgentKind::ContextDetecting).seed(&exp), "paired");
        for kind in [AgentKind::ContextDetecting, AgentKind::Single] {
            assert_eq!(job(kind.clone()).training_key(&exp).unwrap(), job(kind).training_key(&plain).unwrap());
        }
        let mut other = cfg.clone();
        other.detection.adaptive = Some(crate::config::AdaptiveConfig { probe_steps: 50, ..Default::default() });
        let other = other.check().unwrap();
        assert_ne!(
            job(AgentKind::Adaptive).training_key(&exp).unwrap(),
            job(AgentKind::Adaptive).training_key(&other).unwrap()
        );
        let dir = std::env::temp_dir().join(format!("microbot-adaptive-unit-{}", std::process::id()));
        adaptive.save(&dir).unwrap();
        let back = Agent::load(&job(AgentKind::Adaptive), &exp, &dir).unwrap();
        assert!(back.detector().unwrap().params().recognise_while_untrusted);
        assert_eq!(back.switching().params().probe_steps, 200);
        let _ = std::fs::remove_dir_all(dir);
    }
}
