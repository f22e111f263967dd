//! [`Robot`]: `num_envs` robots of an experiment for Python, stepped in one call.
//!
//! The robots are a *fleet*: one batched [`RobotEnv`] whose streams all derive from one seed
//! (`reset(seed)`, what a single Gymnasium environment and an integer seed of the vector env
//! give), or one single-robot [`RobotEnv`] per robot with a seed each (`reset_each(seeds)`,
//! what Gymnasium's `reset(seed=[s_0, …])` asks for). Robot `i` of a fleet seeded `s_0, …` is
//! then the very robot a one-robot core reset with `s_i` steps: its initial arm lengths and its
//! Brownian noise are its own.

use experiments::Experiment;
use experiments::movie::Picture;
use experiments::world::{RobotEnv, Schedule};
use microbot_rl::{StepBatch, VecEnv};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::setup::{experiment, medium_index};
use crate::{f32_bytes, f32s, f64_bytes, value_error};

/// `num_envs` robots stepped in lockstep (see the crate documentation).
#[pyclass(module = "microbot_locomotion._core", unsendable)]
pub struct Robot {
    exp: Experiment,
    schedule: Schedule,
    /// Steps per episode (`u64::MAX` for a test: it never ends).
    episode_steps: u64,
    /// Where the first sphere starts (a test's `evaluation.start_x`; else 0).
    start_x: f64,
    /// The seed of a test's initial state and noise (what `microbot evaluate` uses).
    test_seed: Option<u64>,
    num_envs: usize,
    /// One batched environment (one seed), or one environment per robot (a seed each).
    fleet: Vec<RobotEnv>,
    batch: StepBatch,
    /// A one-robot step's outputs, for a fleet of one environment per robot.
    one: StepBatch,
    obs: Vec<f32>,
    rewards: Vec<f64>,
}

impl Robot {
    fn build_env(&self, num_envs: usize, seed: u64) -> PyResult<RobotEnv> {
        let exp = &self.exp;
        Ok(RobotEnv::new(
            exp.params(),
            exp.media(),
            exp.arms(),
            num_envs,
            self.episode_steps,
            self.schedule.clone(),
            seed,
        )
        .map_err(value_error)?
        .starting_at(self.start_x))
    }

    /// Robot `i`'s environment and its index there.
    fn robot(&self, i: usize) -> (&RobotEnv, usize) {
        if self.fleet.len() == 1 { (&self.fleet[0], i) } else { (&self.fleet[i], 0) }
    }

    /// Every robot's environment and index, in order.
    fn robots(&self) -> impl Iterator<Item = (&RobotEnv, usize)> + '_ {
        (0..self.num_envs).map(|i| self.robot(i))
    }

    /// Every environment's first observations, into `self.obs`.
    fn reset_fleet(&mut self) {
        let k = self.exp.arms();
        if let [env] = self.fleet.as_mut_slice() {
            env.reset(&mut self.obs);
        } else {
            for (env, obs) in self.fleet.iter_mut().zip(self.obs.chunks_mut(k)) {
                env.reset(obs);
            }
        }
    }
}

#[pymethods]
impl Robot {
    /// `Robot(num_envs, config=None, medium=None, schedule=None, spheres=None, kt=None, seed=0,
    /// test=None)`.
    ///
    /// `config` is the path of a profile TOML (default: the paper's); `medium` the name of one of
    /// its media (default: the first of its training cycle); `schedule` a list of
    /// `(medium, steps)` segments repeated (instead of `medium`); `spheres` and `kt` override the
    /// configuration's. `test` names one of the configuration's `[[evaluation.tests]]` (instead of
    /// `medium` and `schedule`): its schedule, its start (`evaluation.start_x`) and episodes that
    /// never end, as `microbot evaluate` runs it; `test_seed` is then the seed of its initial state.
    #[new]
    #[pyo3(signature = (num_envs, config=None, medium=None, schedule=None, spheres=None, kt=None, seed=0, test=None, medium_spec=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        config: Option<String>,
        medium: Option<String>,
        schedule: Option<Vec<(String, u64)>>,
        spheres: Option<usize>,
        kt: Option<f64>,
        seed: u64,
        test: Option<String>,
        medium_spec: Option<String>,
    ) -> PyResult<Self> {
        if num_envs == 0 || num_envs > 1 << 20 {
            return Err(value_error(format!("num_envs: must be in 1..=1048576, got {num_envs}")));
        }
        let exp = experiment(config.as_deref(), spheres, kt, medium_spec.as_deref())?;
        let segments = |segments: Vec<(String, u64)>| -> PyResult<Schedule> {
            if segments.is_empty() {
                return Err(value_error("schedule: at least one (medium, steps) segment"));
            }
            let mut out = Vec::with_capacity(segments.len());
            for (name, steps) in segments {
                if steps == 0 {
                    return Err(value_error(format!("schedule: segment {name:?} has 0 steps")));
                }
                out.push((medium_index(&exp, &name, "schedule")?, steps));
            }
            Ok(Schedule::Segments { segments: out })
        };
        // A test brings its schedule, its start, an episode that never ends and its own seed.
        let (schedule, episode_steps, start_x, test_seed) = match (test, medium, schedule) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(value_error("test: give a test, a medium or a schedule, not two of them"));
            }
            (Some(name), None, None) => {
                let t = exp.test(&name).ok_or_else(|| {
                    let known: Vec<&str> = exp.tests().iter().map(|t| t.name.as_str()).collect();
                    value_error(format!(
                        "test: unknown test {name:?}; the configuration's tests are {}",
                        known.join(", ")
                    ))
                })?;
                let seed = experiments::agent::test_start(&exp);
                (t.schedule.clone(), u64::MAX, exp.start_x(), Some(seed))
            }
            (None, Some(_), Some(_)) => return Err(value_error("medium, schedule: give one of them, not both")),
            (None, None, Some(s)) => (segments(s)?, exp.episode_steps(), 0.0, None),
            (None, m, None) => {
                let medium = match m {
                    Some(name) => medium_index(&exp, &name, "medium")?,
                    None => exp.cycle()[0],
                };
                (Schedule::Fixed { medium }, exp.episode_steps(), 0.0, None)
            }
        };
        let arms = exp.arms();
        let mut robot = Self {
            exp,
            schedule,
            episode_steps,
            start_x,
            test_seed,
            num_envs,
            fleet: vec![],
            batch: StepBatch::new(num_envs, arms),
            one: StepBatch::new(1, arms),
            obs: vec![0.0; num_envs * arms],
            rewards: vec![0.0; num_envs],
        };
        robot.fleet = vec![robot.build_env(num_envs, seed)?];
        robot.reset_fleet();
        Ok(robot)
    }

    /// Start anew from `seed`: every random stream (initial arm lengths, Brownian noise) is
    /// derived from it, so the same seed gives the same episodes bit for bit. Returns the first
    /// observations (`num_envs × arms` float32, as bytes).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyBytes>> {
        self.fleet = vec![self.build_env(self.num_envs, seed)?];
        self.reset_fleet();
        Ok(PyBytes::new(py, &f32_bytes(&self.obs)))
    }

    /// Start anew with a seed per robot: robot `i`'s streams (initial arm lengths, Brownian
    /// noise) derive from `seeds[i]` alone, as a one-robot core's from `reset(seeds[i])`.
    fn reset_each<'py>(&mut self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyBytes>> {
        if seeds.len() != self.num_envs {
            return Err(value_error(format!("seed: {} seeds for {} robots", seeds.len(), self.num_envs)));
        }
        self.fleet = seeds.iter().map(|&s| self.build_env(1, s)).collect::<PyResult<_>>()?;
        self.reset_fleet();
        Ok(PyBytes::new(py, &f32_bytes(&self.obs)))
    }

    /// One step of every robot with `actions` (`num_envs × arms` float32 bytes; the physics clips
    /// rates to `±rate_max` and lengths to their bounds; the Python classes refuse non-finite
    /// actions before they get here, and a non-finite value that does holds its arm still).
    /// Returns `(obs, rewards, truncated, final_obs)`: the next observations (after an
    /// episode's end, the next episode's first: same-step autoreset), the rewards (float64 bytes),
    /// whether each episode ended at this step (bytes of 0/1), and the last observation of each
    /// episode that ended (rows of the others are undefined).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &[u8],
    ) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>, Bound<'py, PyBytes>, Bound<'py, PyBytes>)> {
        let k = self.exp.arms();
        let a = f32s(actions, self.num_envs * k, "actions")?;
        if let [env] = self.fleet.as_mut_slice() {
            env.step(&a, &mut self.batch);
        } else {
            let (batch, one) = (&mut self.batch, &mut self.one);
            for (i, env) in self.fleet.iter_mut().enumerate() {
                env.step(&a[i * k..(i + 1) * k], one);
                batch.obs[i * k..(i + 1) * k].copy_from_slice(&one.obs);
                batch.final_obs[i * k..(i + 1) * k].copy_from_slice(&one.final_obs);
                batch.rewards[i] = one.rewards[0];
                batch.terminated[i] = one.terminated[0];
                batch.truncated[i] = one.truncated[0];
            }
        }
        for i in 0..self.num_envs {
            let (env, e) = self.robot(i);
            self.rewards[i] = env.model_transition(e).1;
        }
        let truncated: Vec<u8> = self.batch.truncated.iter().map(|&t| u8::from(t)).collect();
        Ok((
            PyBytes::new(py, &f32_bytes(&self.batch.obs)),
            PyBytes::new(py, &f64_bytes(&self.rewards)),
            PyBytes::new(py, &truncated),
            PyBytes::new(py, &f32_bytes(&self.batch.final_obs)),
        ))
    }

    /// Number of robots.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }
    /// Arms per robot (observation and action size).
    #[getter]
    fn arms(&self) -> usize {
        self.exp.arms()
    }
    /// Steps per episode (`None` for a test: its episode never ends).
    #[getter]
    fn episode_steps(&self) -> Option<u64> {
        (self.episode_steps != u64::MAX).then_some(self.episode_steps)
    }
    /// The seed of the test's initial state and noise streams (`None` without a test).
    #[getter]
    fn test_seed(&self) -> Option<u64> {
        self.test_seed
    }
    /// What the partial models of a trained agent see of each robot's last step, exactly as in
    /// training (`f64`, `num_envs` rows of `2 × arms`): the arm lengths before the step, then the
    /// rates the physics applied after its clipping (to `±rate_max` and to the arm bounds).
    fn model_inputs(&self) -> Vec<f64> {
        self.robots().flat_map(|(env, e)| env.model_transition(e).0.to_vec()).collect()
    }
    /// Largest arm rate `|dL/dt|`.
    #[getter]
    fn rate_max(&self) -> f64 {
        self.exp.params().rate_max()
    }
    /// Shortest arm.
    #[getter]
    fn arm_min(&self) -> f64 {
        self.exp.params().arm_min()
    }
    /// Longest arm.
    #[getter]
    fn arm_max(&self) -> f64 {
        self.exp.params().arm_max()
    }
    /// The configuration's media, by name.
    #[getter]
    fn media(&self) -> Vec<String> {
        self.exp.media().iter().map(|m| m.name.clone()).collect()
    }
    /// The medium each robot took its last step in.
    fn last_media(&self) -> Vec<String> {
        self.robots().map(|(env, e)| self.exp.media()[env.last_media()[e]].name.clone()).collect()
    }
    /// Robot `i` drawn as an RGB image, `height × width × 3` bytes row by row
    /// (`experiments::movie::picture`): what `render()` of `render_mode="rgb_array"` returns.
    fn render<'py>(&self, py: Python<'py>, i: usize, width: usize, height: usize) -> PyResult<Bound<'py, PyBytes>> {
        if i >= self.num_envs {
            return Err(value_error(format!("robot {i}: there are {} robots", self.num_envs)));
        }
        let mut picture = Picture::new(width, height).map_err(value_error)?;
        let (env, e) = self.robot(i);
        env.draw(e, &mut picture);
        Ok(PyBytes::new(py, picture.rgb()))
    }
    /// Each robot's centroid `x̄`.
    fn centroids(&self) -> Vec<f64> {
        self.robots().map(|(env, e)| env.chains()[e].centroid()).collect()
    }
    /// Each robot's arm lengths, in `f64` (the observations are their `f32` roundings).
    fn arm_lengths(&self) -> Vec<Vec<f64>> {
        self.robots().map(|(env, e)| env.chains()[e].arms().to_vec()).collect()
    }
    /// Each robot's polymer stresses `σ_i` in a viscoelastic medium (empty: none). Hidden from
    /// the policy, like the medium.
    fn stresses(&self) -> Vec<Vec<f64>> {
        self.robots().map(|(env, e)| env.chains()[e].stress().to_vec()).collect()
    }
    /// What a background flow carried each robot's centroid in its last step (0 without a flow):
    /// the reward minus it is the displacement relative to the flow.
    fn advections(&self) -> Vec<f64> {
        self.robots().map(|(env, e)| env.last_advection(e)).collect()
    }
}
