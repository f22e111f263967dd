//! [`Contextual`]: `context-ppo`'s learner with `context-detect`'s detector, for an environment
//! that lives in Python (`microbot_locomotion.ContextualPPO` drives it from a Gymnasium loop).
//!
//! The Python side steps the environment; this side does everything else, one transition at a
//! time: [`Contextual::act`] samples (or takes the mean of) the current context's policy and
//! keeps what the learner needs of the step, [`Contextual::observe`] feeds the transition and
//! what the detector sees of it, `(x, y)`, to [`context_ppo::ContextualPpo::observe`] — MBCD's
//! rules as that crate implements them (routing by context, the cut at the change point, a new
//! context starting as a copy, recurring contexts resuming). Without a detector the caller
//! announces the context ([`Contextual::announce`]): the oracle.
//!
//! The partial model of each context is a Bayesian linear regression on polynomial features of
//! `x` (`context_detect::LinearGaussian`) or MBCD's learned ensemble
//! (`context_ensemble::Ensemble`), behind `experiments`' [`AnyModel`]. Everything — learners,
//! detector, the spec it was built from — saves to one JSON text and restores bit for bit (the
//! open rollouts excepted: a restored agent starts new ones).

use context_detect::{Detector, DetectorParams, DetectorState, Features, LinearGaussian, LinearParams};
use context_ensemble::{Ensemble, EnsembleParams};
use context_ppo::{ContextualPpo, SwitchingParams, Transition};
use experiments::world::{AnyModel, AnyModelState, PartialModelKind};
use microbot_rl::{Acted, Ppo, PpoParams};
use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{event_tuple, f32s, f64s, value_error};

/// How the detector is built: what it sees (`inputs` → `outputs`), its model and parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Detection {
    inputs: usize,
    outputs: usize,
    /// Each context's partial model: `polynomial` (any `degree`) or `ensemble`; `kinematic`
    /// encodes the robot's friction law and is refused here.
    model: PartialModelKind,
    #[serde(default)]
    detector: DetectorParams,
    #[serde(default)]
    linear: LinearParams,
    #[serde(default)]
    ensemble: EnsembleParams,
}

/// Everything an agent is built from (the Python class writes it; saved with the agent).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec {
    obs_dim: usize,
    act_dim: usize,
    #[serde(default)]
    ppo: PpoParams,
    #[serde(default)]
    switching: SwitchingParams,
    /// The detector; without one the caller announces the context (`contexts` of them).
    detection: Option<Detection>,
    /// Contexts an announced (oracle) agent has; ignored with a detector.
    #[serde(default = "one")]
    contexts: usize,
    seed: u64,
}

fn one() -> usize {
    1
}

/// The saved form of a [`Contextual`].
#[derive(Serialize, Deserialize)]
struct Saved {
    format: String,
    spec: Spec,
    /// Each context's learner ([`Ppo::to_json`]).
    learners: Vec<String>,
    detector: Option<DetectorState<AnyModelState>>,
    context: usize,
}

const FORMAT: &str = "microbot contextual-ppo v1";

fn build(spec: &Spec) -> PyResult<ContextualPpo<AnyModel>> {
    let field = |what: &str, e: &dyn std::fmt::Display| value_error(format!("{what}: {e}"));
    let ppo = PpoParams { seed: spec.seed, ..spec.ppo.clone() }.check().map_err(|e| field("ppo", &e))?;
    let switching = spec.switching.check().map_err(|e| field("switching", &e))?;
    match &spec.detection {
        None => ContextualPpo::announced(ppo, spec.obs_dim, spec.act_dim, spec.contexts, switching, spec.seed)
            .map_err(value_error),
        Some(d) => {
            let params = d.detector.check().map_err(|e| field("detector", &e))?;
            let model = match d.model {
                PartialModelKind::Polynomial { degree } => {
                    let linear = d.linear.check().map_err(|e| field("linear", &e))?;
                    let m = LinearGaussian::new(d.inputs, d.outputs, Features::Polynomial { degree }, linear)
                        .map_err(|e| field("model", &e))?;
                    AnyModel::Linear(Box::new(m))
                }
                PartialModelKind::Ensemble => {
                    // Every stream derives from the agent's seed, the ensemble's too.
                    let ens = d.ensemble.check().map_err(|e| field("ensemble", &e))?;
                    let m = Ensemble::new(d.inputs, d.outputs, &ens.with_seed(context_ppo::derive_seed(spec.seed, 7)))
                        .map_err(|e| field("ensemble", &e))?;
                    AnyModel::Ensemble(Box::new(m))
                }
                PartialModelKind::Kinematic { .. } => {
                    return Err(value_error("model: 'kinematic' is the robot's; expected 'polynomial' or 'ensemble'"));
                }
            };
            let det = Detector::new(params, model).map_err(|e| field("detector", &e))?;
            ContextualPpo::new(ppo, spec.obs_dim, spec.act_dim, Some(det), switching, spec.seed).map_err(value_error)
        }
    }
}

/// What [`Contextual::observe`] returns: the event, the context it names, the change-point
/// estimate, whether a learner updated, the context that acted.
type Observed = (&'static str, Option<usize>, Option<u64>, bool, usize);

/// PPO with context detection on a stream of transitions the caller provides (see the module
/// documentation). (`unsendable`: the linear models keep a scratch buffer in a `RefCell`.)
#[pyclass(module = "microbot_locomotion._core", unsendable)]
pub struct Contextual {
    spec: Spec,
    agent: ContextualPpo<AnyModel>,
    /// The last action taken and the observation it was taken at, until it is observed.
    acted: Option<(Acted, Vec<f32>)>,
}

#[pymethods]
impl Contextual {
    /// `Contextual(spec_json)`: a fresh agent from its spec (observation and action sizes, PPO's
    /// and the switching rule's parameters, the detector or the number of announced contexts,
    /// the seed). A bad value is refused naming its group and field.
    #[new]
    fn new(spec_json: &str) -> PyResult<Self> {
        let spec: Spec = serde_json::from_str(spec_json).map_err(|e| value_error(format!("spec: {e}")))?;
        if spec.obs_dim == 0 || spec.act_dim == 0 {
            return Err(value_error("env: observations and actions need at least one dimension each"));
        }
        if let Some(d) = &spec.detection
            && (d.inputs == 0 || d.outputs == 0)
        {
            return Err(value_error("sees: the detector needs at least one input and one target"));
        }
        let agent = build(&spec)?;
        Ok(Self { spec, agent, acted: None })
    }

    /// The current context's action at `obs` (float32 bytes): sampled, or the policy's mean
    /// with `deterministic`. Kept until [`Contextual::observe`] feeds the step it began.
    fn act(&mut self, obs: &[u8], deterministic: bool) -> PyResult<Vec<f32>> {
        let obs = f32s(obs, self.spec.obs_dim, "obs")?;
        let acted = self.agent.act(&obs, deterministic);
        let actions = acted.actions.clone();
        self.acted = Some((acted, obs));
        Ok(actions)
    }

    /// Every learner's step size from now on (a learning-rate schedule's value): the learners,
    /// those still to be made and the saved spec follow it; a bad rate is a `ValueError`
    /// naming `learning_rate`, and changes nothing.
    fn set_learning_rate(&mut self, lr: f64) -> PyResult<()> {
        self.agent.set_learning_rate(lr).map_err(value_error)?;
        self.spec.ppo.learning_rate = lr;
        Ok(())
    }

    /// The mean action at each of `n` observations (float32 bytes, rows of `obs_dim`) with the
    /// current context's policy, nothing kept: `predict` on a batch.
    fn mean_actions(&self, obs: &[u8], n: usize) -> PyResult<Vec<f32>> {
        let obs = f32s(obs, n * self.spec.obs_dim, "observation")?;
        Ok(self.agent.learner(self.agent.current()).mean_action(&obs, n))
    }

    /// The current context's policy's log standard deviation per action dimension (the
    /// Gaussian actor's, independent of the state).
    fn log_std(&self) -> Vec<f32> {
        self.agent.learner(self.agent.current()).log_std().to_vec()
    }

    /// Feed the step begun by the last [`Contextual::act`]: the observation after it
    /// (`next_obs`, the final one if the episode ended), the reward, how the episode ended,
    /// where the next step starts (`reset_obs`), and what the detector sees, `x` and `y`
    /// (float64 bytes; empty without a detector). With `learn` the transition is stored and the
    /// context's learner updates when its rollout is full. Returns `(event, context,
    /// change_at, updated, acted)`: the detector's verdict, the context it names (if any), its
    /// change-point estimate, whether a learner updated, and the context whose policy acted.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (next_obs, reward, terminated, truncated, reset_obs, x, y, learn))]
    fn observe(
        &mut self,
        next_obs: &[u8],
        reward: f64,
        terminated: bool,
        truncated: bool,
        reset_obs: &[u8],
        x: &[u8],
        y: &[u8],
        learn: bool,
    ) -> PyResult<Observed> {
        let (acted, obs) =
            self.acted.take().ok_or_else(|| value_error("observe: no action to observe (call act first)"))?;
        let next = f32s(next_obs, self.spec.obs_dim, "next_obs")?;
        let reset = f32s(reset_obs, self.spec.obs_dim, "reset_obs")?;
        let (dx, dy) = self.spec.detection.as_ref().map_or((0, 0), |d| (d.inputs, d.outputs));
        let x = f64s(x, dx, "sees: x")?;
        let y = f64s(y, dy, "sees: y")?;
        if !reward.is_finite() {
            return Err(value_error(format!("reward: must be finite, got {reward}")));
        }
        let tr = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &next,
            reward: reward as f32,
            terminated,
            truncated,
            reset_obs: &reset,
        };
        let out = self.agent.observe(tr, &x, &y, learn).map_err(value_error)?;
        let (event, to, change_at) = event_tuple(out.event);
        Ok((event, to, change_at, out.update.is_some(), out.context))
    }

    /// Tell an agent without a detector (the oracle) that the next steps are in context `k`,
    /// observed at `obs` (float32 bytes).
    fn announce(&mut self, k: usize, obs: &[u8], learn: bool) -> PyResult<()> {
        let obs = f32s(obs, self.spec.obs_dim, "obs")?;
        self.agent.announce(k, &obs, learn).map_err(value_error)
    }

    /// The context whose policy acts.
    #[getter]
    fn context(&self) -> usize {
        self.agent.current()
    }
    /// Contexts known (learners).
    #[getter]
    fn n_contexts(&self) -> usize {
        self.agent.n_contexts()
    }
    /// Contexts the caller may announce (an oracle's, created as copies at their first
    /// announcement); the detector's contexts otherwise.
    #[getter]
    fn announceable(&self) -> usize {
        self.agent.announceable()
    }
    /// Whether a detector decides the context (else the caller announces it).
    #[getter]
    fn detects(&self) -> bool {
        self.spec.detection.is_some()
    }
    /// Learner updates done, per context.
    fn updates(&self) -> Vec<u64> {
        (0..self.agent.n_contexts()).map(|k| self.agent.learner(k).updates()).collect()
    }
    /// The detector's parameters in force, as JSON (`null` without a detector).
    fn detector_params_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.agent.detector().map(|d| d.params())).map_err(value_error)
    }
    /// Seconds spent inside the detector so far.
    fn detector_seconds(&self) -> f64 {
        self.agent.detector_time().as_secs_f64()
    }

    /// The whole agent as JSON: its spec, every learner, the detector (models and statistics).
    fn state_json(&self) -> PyResult<String> {
        let saved = Saved {
            format: FORMAT.into(),
            spec: self.spec.clone(),
            learners: (0..self.agent.n_contexts()).map(|k| self.agent.learner(k).to_json()).collect(),
            detector: self.agent.detector().map(|d| d.state(AnyModel::state)),
            context: self.agent.current(),
        };
        serde_json::to_string(&saved).map_err(value_error)
    }

    /// An agent restored from [`Contextual::state_json`], acting and detecting exactly as the
    /// saved one would have (its open rollouts start anew).
    #[staticmethod]
    fn from_state(json: &str) -> PyResult<Self> {
        let bad = |e: String| value_error(format!("path: not a saved ContextualPPO ({e})"));
        let saved: Saved = serde_json::from_str(json).map_err(|e| bad(e.to_string()))?;
        if saved.format != FORMAT {
            return Err(bad(format!("format {:?}, expected {FORMAT:?}", saved.format)));
        }
        let learners = saved
            .learners
            .iter()
            .map(|t| Ppo::from_json(t))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| bad(e.to_string()))?;
        let detector = match (&saved.spec.detection, saved.detector) {
            (Some(d), Some(state)) => {
                let kind = d.model;
                Some(Detector::from_state(state, |s| AnyModel::from_state(s, kind)).map_err(|e| bad(e.to_string()))?)
            }
            (None, None) => None,
            _ => return Err(bad("the detector does not match the spec".into())),
        };
        let switching = saved.spec.switching.check().map_err(|e| bad(e.to_string()))?;
        let mut agent = ContextualPpo::from_parts(learners, detector, switching, saved.spec.seed)
            .map_err(|e| bad(e.to_string()))?;
        if agent.detector().is_none() {
            agent = agent.announcing(saved.spec.contexts);
            agent.announce(saved.context, &vec![0.0; saved.spec.obs_dim], false).map_err(|e| bad(e.to_string()))?;
        }
        Ok(Self { spec: saved.spec, agent, acted: None })
    }
}
