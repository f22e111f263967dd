//! [`Planar`]: planar robots steering to a target ([`experiments::world::target::TargetEnv`]) for
//! Python, stepped in one call (`microbot_locomotion.PlanarTargetEnv` wraps one robot).

use experiments::movie::Picture;
use experiments::world::target::{TargetEnv, TargetTask};
use microbot_physics::RobotValidParams;
use microbot_physics::planar::{Pairwise, PlanarMedium, Region};
use microbot_rl::{StepBatch, VecEnv};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::{f32_bytes, f32s, value_error};

/// `num_envs` planar robots steering to their targets.
#[pyclass(module = "microbot_locomotion._core", unsendable)]
pub struct Planar {
    medium: PlanarMedium,
    spheres: usize,
    num_envs: usize,
    task: TargetTask,
    /// Where the shore crosses each course (a `"shore"` medium).
    shore_at: Option<f64>,
    /// The surroundings of every course: a constant flow and thermal noise.
    surroundings: Surroundings,
    env: TargetEnv,
    batch: StepBatch,
    obs: Vec<f32>,
}

impl Planar {
    fn build(&self, seed: u64) -> PyResult<TargetEnv> {
        build(&self.medium, self.spheres, self.num_envs, self.task, self.shore_at, self.surroundings, seed)
    }
}

/// A constant background flow `(speed, direction)` and thermal noise `k_BT` (0: none).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Surroundings {
    flow: Option<(f64, f64)>,
    kt: f64,
}

#[pymethods]
impl Planar {
    /// `Planar(num_envs, medium, spheres, distance, success_radius, max_steps, obstacles,
    /// obstacle_radius, joint_max, pairwise, friction, shore_at)`: `medium` is `"viscous"`,
    /// `"friction"` or `"shore"` (the start in the fluid, the target on a substrate beyond a shore
    /// `shore_at` of the way along, default 0.5), `pairwise` `"oseen"` or `"rpy"`, `friction` the
    /// coefficients (default 1 each); `flow_speed` a constant background flow blowing along the
    /// lab direction `flow_direction` (radians; the viscous fluid only), `kt` thermal noise
    /// (`k_BT`, 0 for none; its kicks are seeded by `reset`'s seed).
    #[new]
    #[pyo3(signature = (num_envs, medium, spheres, distance, success_radius, max_steps, obstacles, obstacle_radius, joint_max, pairwise, friction=None, shore_at=None, flow_speed=None, flow_direction=0.0, kt=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        medium: &str,
        spheres: usize,
        distance: f64,
        success_radius: f64,
        max_steps: u64,
        obstacles: usize,
        obstacle_radius: f64,
        joint_max: f64,
        pairwise: &str,
        friction: Option<Vec<f64>>,
        shore_at: Option<f64>,
        flow_speed: Option<f64>,
        flow_direction: f64,
        kt: f64,
    ) -> PyResult<Self> {
        if num_envs == 0 || num_envs > 1 << 20 {
            return Err(value_error(format!("num_envs: must be in 1..=1048576, got {num_envs}")));
        }
        let pairwise = match pairwise {
            "oseen" => Pairwise::Oseen,
            "rpy" => Pairwise::Rpy,
            other => return Err(value_error(format!("pairwise: expected 'oseen' or 'rpy', got {other:?}"))),
        };
        let medium = match (medium, friction) {
            ("viscous", None) => PlanarMedium::Viscous(pairwise),
            ("viscous", Some(_)) => return Err(value_error("friction: only for medium='friction'")),
            ("friction", c) => PlanarMedium::Friction { coefficients: c.unwrap_or_else(|| vec![1.0; spheres]) },
            ("shore", c) => TargetEnv::shore_medium(c.unwrap_or_else(|| vec![1.0; spheres]), pairwise),
            (other, _) => {
                return Err(value_error(format!("medium: expected 'viscous', 'friction' or 'shore', got {other:?}")));
            }
        };
        let shore_at = match (&medium, shore_at) {
            (PlanarMedium::Interface { .. }, at) => Some(at.unwrap_or(0.5)),
            (_, None) => None,
            (_, Some(_)) => return Err(value_error("shore_at: only for medium='shore'")),
        };
        let task = TargetTask { distance, success_radius, max_steps, joint_max, obstacles, obstacle_radius };
        let surroundings = Surroundings { flow: flow_speed.map(|v| (v, flow_direction)), kt };
        let env = build(&medium, spheres, num_envs, task, shore_at, surroundings, 0)?;
        let (od, n) = (env.obs_dim(), num_envs);
        let batch = StepBatch::new(n, od);
        Ok(Self { medium, spheres, num_envs, task, shore_at, surroundings, env, batch, obs: vec![0.0; n * od] })
    }

    /// Start anew from `seed` (every start, target and obstacle derives from it); the first
    /// observations as float32 bytes.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyBytes>> {
        self.env = self.build(seed)?;
        self.env.reset(&mut self.obs);
        Ok(PyBytes::new(py, &f32_bytes(&self.obs)))
    }

    /// One step with `actions` (float32 bytes, rates in [−1, 1] scaled by `rate_max`): `(obs,
    /// rewards, terminated, truncated, final_obs)` as float32, float32, uint8, uint8, float32
    /// bytes, with same-step autoreset.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &[u8],
    ) -> PyResult<(
        Bound<'py, PyBytes>,
        Bound<'py, PyBytes>,
        Bound<'py, PyBytes>,
        Bound<'py, PyBytes>,
        Bound<'py, PyBytes>,
    )> {
        let a = f32s(actions, self.num_envs * self.env.act_dim(), "actions")?;
        self.env.step(&a, &mut self.batch);
        let flags = |v: &[bool]| v.iter().map(|&b| u8::from(b)).collect::<Vec<u8>>();
        Ok((
            PyBytes::new(py, &f32_bytes(&self.batch.obs)),
            PyBytes::new(py, &f32_bytes(&self.batch.rewards)),
            PyBytes::new(py, &flags(&self.batch.terminated)),
            PyBytes::new(py, &flags(&self.batch.truncated)),
            PyBytes::new(py, &f32_bytes(&self.batch.final_obs)),
        ))
    }

    /// Observation size.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }
    /// The observation's bounds, entry by entry: the arm bounds, the joint bound, `[0, FAR]` for
    /// the distances over `d`, `[−1, 1]` for the cosines and sines.
    fn obs_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let p = RobotValidParams::default();
        let (na, nj) = (self.spheres - 1, self.spheres - 2);
        let far = experiments::world::target::FAR;
        let mut lo: Vec<f64> = [vec![p.arm_min(); na], vec![-self.task.joint_max; nj], vec![0.0, -1.0, -1.0]].concat();
        let mut hi: Vec<f64> = [vec![p.arm_max(); na], vec![self.task.joint_max; nj], vec![far, 1.0, 1.0]].concat();
        if self.task.obstacles > 0 {
            lo.extend([0.0, -1.0, -1.0]);
            hi.extend([far, 1.0, 1.0]);
        }
        (lo, hi)
    }
    /// Action size (length rates, then joint rates).
    #[getter]
    fn act_dim(&self) -> usize {
        self.env.act_dim()
    }
    /// Robot `i`'s sphere positions in the lab.
    fn positions(&self, i: usize) -> PyResult<Vec<[f64; 2]>> {
        self.check(i)?;
        Ok(self.env.robot(i).positions())
    }
    /// Robot `i`'s heading (arm 1's direction).
    fn heading(&self, i: usize) -> PyResult<f64> {
        self.check(i)?;
        Ok(self.env.robot(i).heading)
    }
    /// Robot `i`'s target.
    fn target(&self, i: usize) -> PyResult<[f64; 2]> {
        self.check(i)?;
        Ok(self.env.target(i))
    }
    /// Robot `i`'s obstacles' centres.
    fn obstacles(&self, i: usize) -> PyResult<Vec<[f64; 2]>> {
        self.check(i)?;
        Ok(self.env.obstacles(i).to_vec())
    }
    /// Robot `i`'s shore as `(normal, offset)`: the substrate is where `normal · x ≥ offset`
    /// (None without a shore).
    fn shore(&self, i: usize) -> PyResult<Option<([f64; 2], f64)>> {
        self.check(i)?;
        Ok(self.env.shore(i).and_then(half_plane))
    }
    /// Where robot `i`'s last episode ended, if one has since the last reset: `(positions,
    /// heading, target, obstacles, shore)`.
    #[allow(clippy::type_complexity)]
    fn finished(
        &self,
        i: usize,
    ) -> PyResult<Option<(Vec<[f64; 2]>, f64, [f64; 2], Vec<[f64; 2]>, Option<([f64; 2], f64)>)>> {
        self.check(i)?;
        Ok(self.env.finished(i).map(|c| {
            (c.robot.positions(), c.robot.heading, c.target, c.obstacles.clone(), c.shore.and_then(half_plane))
        }))
    }
    /// Robot `i` on its course seen from above, an RGB image of `height × width × 3` bytes row by
    /// row (`experiments::movie::plane`); with `finished`, where its last episode ended, if one
    /// has since the last reset (the robot has begun its next course).
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: usize,
        height: usize,
        finished: bool,
    ) -> PyResult<Bound<'py, PyBytes>> {
        self.check(i)?;
        let mut picture = Picture::new(width, height).map_err(value_error)?;
        if !(finished && self.env.draw_finished(i, &mut picture)) {
            self.env.draw(i, &mut picture);
        }
        Ok(PyBytes::new(py, picture.rgb()))
    }
}

impl Planar {
    fn check(&self, i: usize) -> PyResult<()> {
        if i >= self.num_envs {
            return Err(value_error(format!("robot {i}: there are {} robots", self.num_envs)));
        }
        Ok(())
    }
}

/// The planar robots' environment, with a shore `shore_at` of the way along if given, in its
/// surroundings (the noise's stream seeded from `seed` too).
fn build(
    medium: &PlanarMedium,
    spheres: usize,
    num_envs: usize,
    task: TargetTask,
    shore_at: Option<f64>,
    surroundings: Surroundings,
    seed: u64,
) -> PyResult<TargetEnv> {
    let mut env = TargetEnv::new(RobotValidParams::default(), medium.clone(), spheres, num_envs, task, seed)
        .map_err(value_error)?;
    if let Some(at) = shore_at {
        env = env.with_shore(at).map_err(value_error)?;
    }
    if let Some((speed, direction)) = surroundings.flow {
        env = env.with_flow(microbot_physics::Flow::Constant { speed }, direction).map_err(value_error)?;
    }
    if surroundings.kt != 0.0 {
        env = env.with_thermal_noise(surroundings.kt, seed ^ 0x6b1d_7e52_c3a9_0f84).map_err(value_error)?;
    }
    Ok(env)
}

/// A half-plane's `(normal, offset)`.
fn half_plane(region: Region) -> Option<([f64; 2], f64)> {
    match region {
        Region::HalfPlane { normal, offset } => Some((normal, offset)),
        Region::Disk { .. } => None,
    }
}
