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
//! * this module — [`Agent`]: acting and observing; `persist.rs` its saving and loading,
//!   `tests.rs` its unit tests;
//! * [`train`](mod@train) — a job's training run and the whole job ([`train_and_evaluate`]: train, score,
//!   record the gaits, run the tests);
//! * [`memory`] — the window of past steps `history` (and `recurrent`, one step) reads;
//! * [`scale`] — the memory kinds' running reward scale;
//! * [`evaluate`] — a trained agent's deterministic score, gaits and test traces, and the step
//!   loop ([`drive`]) the studies and movies share.

pub mod evaluate;
pub mod memory;
mod persist;
pub mod scale;
pub mod train;

use context_detect::{Detector, Event};
use context_ppo::ContextualPpo;
use microbot_rl::recurrent::{Online, RecurrentPpo};
use microbot_rl::{Acted, Ppo};

pub use context_ppo::{StepOutcome, Transition};
pub use evaluate::{
    Driven, Start, StartAt, deploy, deploy_from, drive, drive_from, gait, score, test_start, trace, trace_with,
};
pub use memory::Memory;
pub use scale::RewardScale;

/// The file of a saved recurrent learner in an agent's folder.
const RECURRENT_FILE: &str = "recurrent.json";
pub use train::{evaluate_trained, train, train_and_evaluate};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::jobs::{AgentKind, DetectorCost};
use crate::kinds::{OracleStart, Rules};
use crate::seeds::{self, Stream};
use crate::world::{AnyModel, MediumIx};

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
            let obs_dim = Self::obs_dim_of(&kind, exp);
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
        let obs_dim = Self::obs_dim_of(&kind, exp);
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
        Ok(Self::assemble(kind, exp, Brain::Contextual(inner)))
    }

    /// A `recurrent` agent of `kind` with learner `ppo`.
    fn recurrent(kind: AgentKind, exp: &Experiment, ppo: RecurrentPpo) -> Self {
        let brain = RecurrentBrain { online: Online::new(ppo), switching: exp.switching() };
        Self::assemble(kind, exp, Brain::Recurrent(brain))
    }

    /// An agent of `kind` thinking with `brain`, with what its kind remembers, is told and
    /// scales in `exp`.
    fn assemble(kind: AgentKind, exp: &Experiment, brain: Brain) -> Self {
        Self {
            contexts_of_media: Self::contexts_of_media(&kind, exp),
            memory: Self::memory_of(&kind, exp, 1),
            reward_scale: Self::reward_scale_of(&kind, exp),
            inputs: Default::default(),
            brain,
            kind,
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

    /// The running reward scale of `kind`: `history`'s with `training.reward_scale_horizon`, the
    /// recurrent kind's with its own horizon or that one.
    fn reward_scale_of(kind: &AgentKind, exp: &Experiment) -> Option<RewardScale> {
        let recipe = kind.recipe();
        let horizon = if recipe.recurrent {
            exp.recurrent_reward_scale_horizon()
        } else {
            exp.reward_scale_horizon().filter(|_| recipe.memory)
        };
        horizon.map(RewardScale::new)
    }

    /// What the policy of `kind` reads: the arm lengths, and its window of past steps if any.
    fn obs_dim_of(kind: &AgentKind, exp: &Experiment) -> usize {
        Self::memory_of(kind, exp, 1).map_or(exp.arms(), |m| m.obs_dim())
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
mod tests;
