//! [`Recurrent`]: `microbot_rl::recurrent`'s learner for environments that live in Python
//! (`microbot_locomotion.RecurrentPPO` drives it).
//!
//! Training runs the Rust learner's own rollout loop ([`RecurrentPpo::collect`]) over a Python
//! vector environment seen as a [`VecEnv`] ([`PyVecEnv`]): every lockstep step is one call of
//! the Python object's `step(actions)`, which answers with bytes. A Python exception inside a
//! step stops the rollout at once (its observations read as NaN, which the learner refuses) and
//! is raised as itself. Acting outside training takes the hidden states from the caller and
//! hands the new ones back (sb3-contrib's `predict(obs, state, episode_start)`).

use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo, RecurrentRollout};
use microbot_rl::{RlError, StepBatch, VecEnv};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::{f32_bytes, f32s, value_error};

/// What a Python `step` answers: observations, rewards, terminated and truncated flags, final
/// observations, each as bytes.
type StepReply = (Vec<u8>, Vec<u8>, Vec<u8>, Vec<u8>, Vec<u8>);

/// A Python vector environment as the learner's [`VecEnv`]: `reset() -> bytes` (float32
/// observations, `n × obs_dim`) and `step(actions: bytes) -> (obs, rewards, terminated,
/// truncated, final_obs)` (float32, float32, uint8, uint8, float32 bytes; `obs` already the
/// first observation of a new episode where one ended, `final_obs` the ended episode's last).
struct PyVecEnv<'py> {
    env: Bound<'py, PyAny>,
    n: usize,
    obs_dim: usize,
    act_dim: usize,
    /// The first Python error; later steps are not taken.
    error: Option<PyErr>,
}

impl PyVecEnv<'_> {
    fn reset_into(&mut self, obs: &mut [f32]) -> PyResult<()> {
        let out = self.env.call_method0("reset")?;
        let bytes: Vec<u8> = out.extract()?;
        obs.copy_from_slice(&f32s(&bytes, self.n * self.obs_dim, "env.reset")?);
        Ok(())
    }

    fn step_into(&mut self, actions: &[f32], out: &mut StepBatch) -> PyResult<()> {
        let py = self.env.py();
        let reply = self.env.call_method1("step", (PyBytes::new(py, &f32_bytes(actions)),))?;
        let (obs, rewards, terminated, truncated, final_obs): StepReply = reply.extract()?;
        let (n, od) = (self.n, self.obs_dim);
        out.obs.copy_from_slice(&f32s(&obs, n * od, "env.step: obs")?);
        out.rewards.copy_from_slice(&f32s(&rewards, n, "env.step: rewards")?);
        out.final_obs.copy_from_slice(&f32s(&final_obs, n * od, "env.step: final_obs")?);
        for (what, flags, into) in
            [("terminated", &terminated, &mut out.terminated), ("truncated", &truncated, &mut out.truncated)]
        {
            if flags.len() != n {
                return Err(value_error(format!("env.step: {what}: expected {n} flags, got {}", flags.len())));
            }
            into.iter_mut().zip(flags.iter()).for_each(|(d, f)| *d = *f != 0);
        }
        Ok(())
    }
}

impl VecEnv for PyVecEnv<'_> {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    fn act_dim(&self) -> usize {
        self.act_dim
    }
    fn reset(&mut self, obs: &mut [f32]) {
        if let Err(e) = self.reset_into(obs) {
            self.error.get_or_insert(e);
            obs.fill(f32::NAN);
        }
    }
    fn step(&mut self, actions: &[f32], out: &mut StepBatch) {
        let failed = match &self.error {
            Some(_) => true,
            None => match self.step_into(actions, out) {
                Ok(()) => false,
                Err(e) => {
                    self.error = Some(e);
                    true
                }
            },
        };
        if failed {
            out.obs.fill(f32::NAN); // the learner stops at a non-finite observation
        }
    }
}

/// The recurrent learner with its rollout (see the module documentation).
#[pyclass(module = "microbot_locomotion._core", unsendable)]
pub struct Recurrent {
    ppo: RecurrentPpo,
    rollout: RecurrentRollout,
    n_envs: usize,
}

#[pymethods]
impl Recurrent {
    /// `Recurrent(params_json, obs_dim, act_dim, n_envs)`: a fresh learner from
    /// `RecurrentParams` as JSON (its PPO settings under `ppo`); a bad value is refused naming it.
    #[new]
    fn new(params_json: &str, obs_dim: usize, act_dim: usize, n_envs: usize) -> PyResult<Self> {
        let params: RecurrentParams =
            serde_json::from_str(params_json).map_err(|e| value_error(format!("params: {e}")))?;
        if n_envs == 0 {
            return Err(value_error("env: needs at least one environment"));
        }
        let ppo = RecurrentPpo::new(params.check().map_err(value_error)?, obs_dim, act_dim).map_err(value_error)?;
        Ok(Self { ppo, rollout: RecurrentRollout::new(n_envs, obs_dim, act_dim), n_envs })
    }

    /// Collect `n_steps` lockstep steps from `env` (the protocol of the module documentation)
    /// and update once. Returns the returns of the episodes that ended and the update's
    /// statistics as JSON.
    fn learn_rollout(&mut self, env: Bound<'_, PyAny>, n_steps: usize) -> PyResult<(Vec<f64>, String)> {
        let mut venv =
            PyVecEnv { env, n: self.n_envs, obs_dim: self.ppo.obs_dim(), act_dim: self.ppo.act_dim(), error: None };
        let collected = self.ppo.collect(&mut venv, n_steps, &mut self.rollout);
        if let Some(e) = venv.error {
            return Err(e);
        }
        let stats = collected.map_err(value_error)?;
        let update = self.ppo.update(&self.rollout).map_err(value_error)?;
        Ok((stats.episode_returns, serde_json::to_string(&update).map_err(value_error)?))
    }

    /// Act on `n` observations (float32 bytes) from the hidden states `state` (float32 bytes,
    /// [`Recurrent::zero_state`]'s layout), forgetting them where `episode_start` is true.
    /// Returns the actions (the policy's mean with `deterministic`) and the new states.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        obs: &[u8],
        state: &[u8],
        episode_start: Vec<bool>,
        deterministic: bool,
    ) -> PyResult<(Vec<f32>, Bound<'py, PyBytes>)> {
        let n = episode_start.len();
        let obs = f32s(obs, n * self.ppo.obs_dim(), "observation")?;
        let width = self.zero_state(py, 1).as_bytes().len() / 4;
        let values = f32s(state, n * width, "state")?;
        let mut memory = self.ppo.memory_from(n, values).map_err(value_error)?;
        let acted = self.ppo.act(&obs, &mut memory, &episode_start, deterministic);
        Ok((acted.actions, PyBytes::new(py, &f32_bytes(&memory.values()))))
    }

    /// Zero hidden states for `n` environments (float32 bytes).
    fn zero_state<'py>(&self, py: Python<'py>, n: usize) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &f32_bytes(&self.ppo.memory(n).values()))
    }

    /// The whole learner as JSON (weights, optimiser, stream, the open episodes' states).
    fn to_json(&self) -> String {
        self.ppo.to_json()
    }

    /// A learner from [`Recurrent::to_json`]'s text, for `n_envs` environments: its next
    /// rollout resets them (the episodes it was in belong to the environment it was saved with).
    #[staticmethod]
    fn from_json(text: &str, n_envs: usize) -> PyResult<Self> {
        let mut ppo = RecurrentPpo::from_json(text).map_err(|e: RlError| value_error(e))?;
        ppo.restart_episodes();
        let rollout = RecurrentRollout::new(n_envs, ppo.obs_dim(), ppo.act_dim());
        Ok(Self { ppo, rollout, n_envs })
    }

    /// Environment steps collected.
    #[getter]
    fn env_steps(&self) -> u64 {
        self.ppo.env_steps()
    }

    /// Updates done.
    #[getter]
    fn updates(&self) -> u64 {
        self.ppo.updates()
    }

    /// The policy's log standard deviation per action dimension.
    fn log_std(&self) -> Vec<f32> {
        self.ppo.log_std().to_vec()
    }
}
