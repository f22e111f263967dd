//! # microbot-py — the compiled core of the Python package `microbot-locomotion` (import `microbot_locomotion`)
//!
//! Five classes, each a thin door onto a Rust crate; the Python package
//! (`python/microbot_locomotion/`) wraps them in the classes Python users expect (`gymnasium.Env`,
//! `gymnasium.vector.VectorEnv`, Stable-Baselines3's `VecEnv`, a numpy-friendly detector):
//!
//! * [`Robot`] — `num_envs` robots of an experiment stepped in lockstep:
//!   [`experiments::world::RobotEnv`], the very environment the paper's agents train in
//!   (observation the arm lengths `L_1 … L_{N−1}`, action the arm rates, reward the centroid
//!   displacement `Δx̄`, episodes of `training.episode_steps` steps from arm lengths drawn
//!   uniformly in `[L_min, L_max]`, the medium fixed or following a schedule that is never
//!   announced). Arrays cross the boundary as bytes (`f32` observations and actions, `f64`
//!   rewards), which numpy reads without a copy of its own.
//! * [`Detector`] — the MCUSUM detector of `context-detect` with a linear-Gaussian partial model
//!   per context (polynomial features of the inputs, or a Gaussian of the targets when there
//!   are none), its state saved and restored as JSON (pickling).
//! * [`Agent`] — a trained agent of a `cargo xtask reproduce` run folder: its deterministic action,
//!   and its detector fed transitions.
//! * `Contextual` and `Recurrent` — `context-ppo`'s detecting learner and `microbot-rl`'s
//!   recurrent one, for environments that live in Python.
//!
//! Every error reaches Python as `ValueError` with the message the Rust crate gave (naming the
//! argument or the configuration key); nothing panics across the boundary on user input.

mod contextual;
mod planar;
mod recurrent;
mod robot;
mod setup;

pub use robot::Robot;

use std::path::PathBuf;

use context_detect::{
    Detector as McDetector, DetectorParams, DetectorState, Event, Features, GAUSSIAN_PRIOR_PRECISION, LinearGaussian,
    LinearParams, LinearState,
};
use context_ppo::Transition;
use experiments::ExperimentConfig;
use experiments::agent::Agent as TrainedAgent;
use experiments::jobs::{AgentKind, Job};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `f32` values from little-endian bytes (`numpy.ndarray.tobytes()` of a float32 array).
pub(crate) fn f32s(bytes: &[u8], expected: usize, what: &str) -> PyResult<Vec<f32>> {
    if bytes.len() != 4 * expected {
        return Err(value_error(format!("{what}: expected {expected} float32 values, got {} bytes", bytes.len())));
    }
    Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}

/// `f64` values from little-endian bytes (`numpy.ndarray.tobytes()` of a float64 array).
pub(crate) fn f64s(bytes: &[u8], expected: usize, what: &str) -> PyResult<Vec<f64>> {
    if bytes.len() != 8 * expected {
        return Err(value_error(format!("{what}: expected {expected} float64 values, got {} bytes", bytes.len())));
    }
    Ok(bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("chunks of 8"))).collect())
}

pub(crate) fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

pub(crate) fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The detector's model: inputs, targets and the polynomial degree (no inputs: a Gaussian of
/// the targets).
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
struct ModelSpec {
    inputs: usize,
    outputs: usize,
    degree: usize,
}

impl ModelSpec {
    fn prototype(&self) -> PyResult<LinearGaussian> {
        if self.outputs == 0 {
            return Err(value_error("outputs: at least one target"));
        }
        if self.inputs == 0 {
            let prior = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
            LinearGaussian::gaussian(self.outputs, prior.check().map_err(value_error)?).map_err(value_error)
        } else {
            if self.degree == 0 || self.degree > 8 {
                return Err(value_error(format!("degree: must be in 1..=8, got {}", self.degree)));
            }
            LinearGaussian::new(
                self.inputs,
                self.outputs,
                Features::Polynomial { degree: self.degree },
                LinearParams::default().check().map_err(value_error)?,
            )
            .map_err(value_error)
        }
    }
}

/// Saved form of a [`Detector`] (what pickling carries).
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedDetector {
    spec: ModelSpec,
    state: DetectorState<LinearState>,
}

/// The MCUSUM detector with linear-Gaussian partial models (see the crate documentation).
/// (`unsendable`: the models keep a scratch buffer in a `RefCell`; the object stays on the thread
/// that made it.)
#[pyclass(module = "microbot_locomotion._core", unsendable)]
pub struct Detector {
    spec: ModelSpec,
    det: McDetector<LinearGaussian>,
}

pub(crate) fn event_tuple(e: Event) -> (&'static str, Option<usize>, Option<u64>) {
    match e {
        Event::Stay => ("none", None, None),
        Event::Switched { to, change_at, .. } => ("switch", Some(to), Some(change_at)),
        Event::Created { id, change_at, .. } => ("new", Some(id), Some(change_at)),
    }
}

#[pymethods]
impl Detector {
    /// `Detector(inputs, outputs, degree, params_json)`: `params_json` is a JSON object of
    /// `context_detect::DetectorParams` fields (missing ones take the defaults for any stream).
    #[new]
    fn new(inputs: usize, outputs: usize, degree: usize, params_json: &str) -> PyResult<Self> {
        let params: DetectorParams = serde_json::from_str(params_json).map_err(value_error)?;
        let spec = ModelSpec { inputs, outputs, degree };
        let det = McDetector::new(params.check().map_err(value_error)?, spec.prototype()?).map_err(value_error)?;
        Ok(Self { spec, det })
    }

    /// One transition: `(event, context, change_at)` with event `none`, `switch` or `new`.
    fn observe(&mut self, x: Vec<f64>, y: Vec<f64>) -> PyResult<(&'static str, Option<usize>, Option<u64>)> {
        Ok(event_tuple(self.det.observe(&x, &y).map_err(value_error)?))
    }

    /// A whole stream (`x` rows of `inputs` values, flat; `y` rows of `outputs`): the context
    /// after each row, and the event codes (0 none, 1 switch, 2 new).
    fn run(&mut self, x: Vec<f64>, y: Vec<f64>) -> PyResult<(Vec<u64>, Vec<u8>)> {
        let (dx, dy) = (self.spec.inputs, self.spec.outputs);
        if !y.len().is_multiple_of(dy) {
            return Err(value_error(format!("Y: {} values are not rows of {dy}", y.len())));
        }
        let n = y.len() / dy;
        if x.len() != n * dx {
            return Err(value_error(format!("X: expected {n} rows of {dx} values, got {} values", x.len())));
        }
        let (mut contexts, mut events) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for t in 0..n {
            let e = self
                .det
                .observe(&x[t * dx..(t + 1) * dx], &y[t * dy..(t + 1) * dy])
                .map_err(|e| value_error(format!("row {t}: {e}")))?;
            contexts.push(self.det.current() as u64);
            events.push(match e {
                Event::Stay => 0,
                Event::Switched { .. } => 1,
                Event::Created { .. } => 2,
            });
        }
        Ok((contexts, events))
    }

    /// The active context.
    #[getter]
    fn context(&self) -> usize {
        self.det.current()
    }
    /// Contexts known.
    #[getter]
    fn n_contexts(&self) -> usize {
        self.det.n_contexts()
    }
    /// The largest CUSUM statistic after the last observation.
    #[getter]
    fn w_max(&self) -> f64 {
        self.det.statistics().w_max()
    }
    /// The parameters in force, as JSON.
    fn params_json(&self) -> PyResult<String> {
        serde_json::to_string(self.det.params()).map_err(value_error)
    }
    /// The whole state as JSON (restored by `Detector.from_state`; pickling uses it).
    fn state_json(&self) -> PyResult<String> {
        serde_json::to_string(&SavedDetector { spec: self.spec, state: self.det.state(LinearGaussian::state) })
            .map_err(value_error)
    }
    /// A detector restored from `state_json`, continuing bit-identically.
    #[staticmethod]
    fn from_state(json: &str) -> PyResult<Self> {
        let saved: SavedDetector = serde_json::from_str(json).map_err(value_error)?;
        let features =
            if saved.spec.inputs == 0 { Features::Raw } else { Features::Polynomial { degree: saved.spec.degree } };
        let det = McDetector::from_state(saved.state, |s| LinearGaussian::from_state(s, features.clone()))
            .map_err(value_error)?;
        Ok(Self { spec: saved.spec, det })
    }
}

/// A trained agent of a run folder (see the crate documentation).
#[pyclass(module = "microbot_locomotion._core", unsendable)]
pub struct Agent {
    agent: TrainedAgent,
    /// The last action taken and the observation it was taken at, until it is observed: a
    /// policy with a memory moves it when it acts, so the step is not acted again.
    acted: Option<(Vec<f32>, microbot_rl::Acted)>,
    arms: usize,
    rate_max: f64,
    job: String,
}

#[pymethods]
impl Agent {
    /// `Agent(run_dir, job)`: the job (`cd-s0`, `friction_specialist-s2`, …) of a run folder of
    /// `cargo xtask reproduce` or `microbot train`.
    #[new]
    fn new(run_dir: PathBuf, job: &str) -> PyResult<Self> {
        let cfg = ExperimentConfig::from_run_folder(&run_dir).map_err(|e| value_error(format!("run_dir: {e}")))?;
        let exp = cfg.check().map_err(|e| value_error(format!("run_dir: {e}")))?;
        let kinds = AgentKind::all(&exp);
        let parsed = Job::from_name(job).filter(|j| kinds.contains(&j.kind)).ok_or_else(|| {
            let names: Vec<String> = kinds.iter().map(AgentKind::name).collect();
            value_error(format!("job: {job:?} is not KIND-sSEED with KIND one of {}", names.join(", ")))
        })?;
        let exp = parsed.experiment(&exp).map_err(value_error)?;
        let dir = run_dir.join("jobs").join(job);
        let agent = TrainedAgent::load(&parsed, &exp, &dir).map_err(|e| value_error(format!("job: {e}")))?;
        Ok(Self { agent, acted: None, arms: exp.arms(), rate_max: exp.params().rate_max(), job: job.to_string() })
    }

    /// The deterministic action (the policy's mean) at the arm lengths `obs`, in the
    /// environment's action units (rates divided by `rate_max`, which the environment multiplies
    /// back; the paper's `rate_max` is 1, so these are the policy's own values bit for bit).
    fn act(&mut self, obs: Vec<f32>) -> PyResult<Vec<f32>> {
        if obs.len() != self.arms {
            return Err(value_error(format!("obs: expected {} arm lengths, got {}", self.arms, obs.len())));
        }
        let acted = self.agent.act(&obs, true);
        let mut a = acted.actions.clone();
        self.acted = Some((obs, acted));
        if self.rate_max != 1.0 {
            let r = self.rate_max as f32;
            a.iter_mut().for_each(|v| *v /= r);
        }
        Ok(a)
    }

    /// Feed the detector one transition: the observation before the step, the action taken, the
    /// reward, and `model_input` — the environment's record of the step (`info["model_input"]`:
    /// the arm lengths before it in `f64` and the rates the physics applied), which is exactly
    /// what the detector saw in training. Its lengths must round to `obs`. The step is the one
    /// the last [`Agent::act`] at `obs` began (acted now if there was none: a policy with a
    /// memory moves it once per step). Returns `(event, context, change_at)`; nothing learns.
    fn observe(
        &mut self,
        obs: Vec<f32>,
        action: Vec<f32>,
        reward: f64,
        model_input: Vec<f64>,
    ) -> PyResult<(&'static str, Option<usize>, Option<u64>)> {
        if obs.len() != self.arms || action.len() != self.arms {
            return Err(value_error(format!("obs, action: expected {} values each", self.arms)));
        }
        if model_input.len() != 2 * self.arms {
            return Err(value_error(format!(
                "info: model_input must hold {} values (lengths, then applied rates), got {}",
                2 * self.arms,
                model_input.len()
            )));
        }
        if !reward.is_finite() || obs.iter().chain(&action).any(|v| !v.is_finite()) {
            return Err(value_error("obs, action, reward: must be finite"));
        }
        if model_input.iter().any(|v| !v.is_finite()) {
            return Err(value_error("info: model_input must be finite"));
        }
        if model_input[..self.arms].iter().zip(&obs).any(|(&l, &o)| l as f32 != o) {
            return Err(value_error(
                "info: its model_input is of another step (its arm lengths are not obs): pass the info \
                 that env.step returned for this obs and action",
            ));
        }
        let acted = match self.acted.take() {
            Some((at, acted)) if at == obs => acted,
            _ => self.agent.act(&obs, true),
        };
        let tr = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &obs,
            reward: reward as f32,
            terminated: false,
            truncated: false,
            reset_obs: &obs,
        };
        let out = self.agent.observe(tr, (&model_input, reward), false).map_err(value_error)?;
        Ok(event_tuple(out.event))
    }

    /// The context the detector selects (0 for agents without one).
    #[getter]
    fn context(&self) -> usize {
        self.agent.current()
    }
    /// Contexts known.
    #[getter]
    fn n_contexts(&self) -> usize {
        self.agent.n_contexts()
    }
    /// The job's name.
    #[getter]
    fn job(&self) -> String {
        self.job.clone()
    }
}

/// The paired comparison of `a` against `b` (`experiments::stats::Paired`): the differences
/// `a − b`, their mean, the 95 % Student-t interval (`None` under two pairs) and the verdict
/// (`ahead`, `behind`, `tie`, `undetermined`).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn paired(a: Vec<f64>, b: Vec<f64>) -> PyResult<(Vec<f64>, f64, Option<(f64, f64)>, &'static str)> {
    if a.len() != b.len() {
        return Err(value_error(format!("a, b: expected as many values each, got {} and {}", a.len(), b.len())));
    }
    if a.iter().chain(&b).any(|v| !v.is_finite()) {
        return Err(value_error("a, b: must be finite"));
    }
    let p = experiments::stats::Paired::of(&a, &b);
    Ok((p.differences, p.mean, p.ci95, p.verdict.word()))
}

/// The compiled core of `microbot`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<Detector>()?;
    m.add_class::<Agent>()?;
    m.add_class::<contextual::Contextual>()?;
    m.add_class::<recurrent::Recurrent>()?;
    m.add_class::<planar::Planar>()?;
    m.add_function(wrap_pyfunction!(paired, m)?)?;
    // The package's version is the workspace's, in one place (pyproject.toml reads it too).
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
