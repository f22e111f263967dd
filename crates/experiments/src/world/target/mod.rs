//! Steering to a target in the plane: planar linkages ([`microbot_physics::planar`]) as a batched
//! PPO environment.
//!
//! Each episode starts a robot at the origin with a random heading `θ ~ U[0, 2π)`, arm lengths
//! `L_k ~ U[L_min, L_max]` and joints `β_k ~ U[−β_max/2, β_max/2]`, and puts a target at distance
//! `d` from its centroid `c`, at a random bearing. The observation is what the robot can sense in
//! its own frame, every entry bounded:
//!
//! ```text
//!   (L_1, …, L_{N−1}, β_2, …, β_{N−1}, ρ/d, cos ψ, sin ψ),    ρ = |g − c|,  ψ = ∠(g − c) − θ,
//! ```
//!
//! (`ρ/d` saturated at [`FAR`], where a robot is lost), the action the length rates and then the
//! joint rates (clipped by the physics), and the reward
//! the step's progress `ρ_before − ρ_after`. An episode ends (terminated) when `ρ ≤ r_success`, or
//! is cut (truncated) after `max_steps`. The medium is never observed. On a path
//! ([`TargetEnv::set_path`], [`path`]) the targets are waypoints along a curve, each handed over
//! when the one before is reached, and only the last ends the episode.
//!
//! **Obstacles** (`obstacles > 0`): disks of radius `r_o` centred at `c + u (g − c) + v n`
//! (`u ~ U[0.3, 0.7]` along the way, `v ~ U[−r_o, r_o]` across it, `n` the unit normal), which
//! the spheres may not enter. The contact rule: a step that would end with a sphere's centre
//! closer than `r_o + R` to an obstacle's is cut at the last fraction of it that keeps every
//! sphere out (bisection to 2⁻⁴⁰ of the step; [`PlanarSwimmer::step_part`]), so that no sphere
//! ever ends a step inside one; the robot then stands at the contact for the rest of the step
//! (no sliding along the wall). The rule looks at the step's end only: a step that moved a sphere
//! further than an obstacle's diameter could cross it, which the robot's steps (a few hundredths
//! of an arm length) cannot. The observation gains the nearest obstacle's surface distance over
//! `d` and the cosine and sine of its bearing in the robot's frame.

use microbot_physics::RobotValidParams;
use microbot_physics::planar::{Linkage, PlanarMedium, PlanarSwimmer, Region};
use microbot_rl::{StepBatch, VecEnv};
use rand::RngExt;
use rand_pcg::Pcg64;

use crate::ExperimentError;

/// Where the observed distances (over `d`) saturate.
pub const FAR: f64 = 10.0;

/// The task: how far the target is, how close counts, how long an episode may last.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetTask {
    /// The target's initial distance `d` from the centroid (arm lengths; e.g. 10).
    pub distance: f64,
    /// The success radius `r_success < d`.
    pub success_radius: f64,
    /// Steps before an episode is cut.
    pub max_steps: u64,
    /// The joints' bound `β_max ∈ (0, π)`.
    pub joint_max: f64,
    /// Obstacles per episode (0: none).
    pub obstacles: usize,
    /// Their radius `r_o`.
    pub obstacle_radius: f64,
}

impl TargetTask {
    /// Checks the task for robots of `n` spheres with `params`: obstacles must leave the start
    /// (the robot reaches at most `(N − 1) L_max` from its centroid) and the success circle clear,
    /// `0.3 d ≥ r_o + R + (N − 1) L_max` and `0.3 d ≥ r_o + r_success`.
    fn check(&self, params: &RobotValidParams, n: usize) -> Result<(), ExperimentError> {
        let bad = |key: &str, reason: String| Err(ExperimentError::Config { key: format!("target.{key}"), reason });
        if !(self.distance.is_finite() && self.distance > 0.0) {
            return bad("distance", format!("must be finite and > 0, got {}", self.distance));
        }
        if !(self.success_radius > 0.0 && self.success_radius < self.distance) {
            return bad("success_radius", format!("must lie in (0, distance), got {}", self.success_radius));
        }
        if self.max_steps == 0 {
            return bad("max_steps", "must be at least 1".into());
        }
        let robot = params.radius() + (n as f64 - 1.0) * params.arm_max();
        let room = 0.3 * self.distance - (robot.max(self.success_radius));
        if self.obstacles > 0 && !(self.obstacle_radius > 0.0 && self.obstacle_radius <= room) {
            return bad(
                "obstacle_radius",
                format!(
                    "must lie in (0, {room}] so that the start and the target stay clear (0.3 distance minus the robot's reach), got {}",
                    self.obstacle_radius
                ),
            );
        }
        Ok(())
    }
}

/// Where a robot stood on its course: the robot, its target, its obstacles.
#[derive(Debug, Clone, PartialEq)]
pub struct Course {
    /// The robot.
    pub robot: Linkage,
    /// Its target.
    pub target: [f64; 2],
    /// Its obstacles' centres.
    pub obstacles: Vec<[f64; 2]>,
    /// Its shore's region, on a course with a shore ([`TargetEnv::with_shore`]).
    pub shore: Option<Region>,
}

/// `num_envs` planar robots steering to their targets in lockstep (module documentation).
#[derive(Debug)]
pub struct TargetEnv {
    task: TargetTask,
    params: RobotValidParams,
    swimmer: PlanarSwimmer,
    robots: Vec<Linkage>,
    targets: Vec<[f64; 2]>,
    /// Per robot: its obstacles' centres.
    obstacles: Vec<Vec<[f64; 2]>>,
    steps: Vec<u64>,
    /// Where a shore crosses every course, as a fraction of the way ([`TargetEnv::with_shore`]).
    shore_at: Option<f64>,
    /// Per robot: its course's shore, the half-plane beyond it (with `shore_at`).
    shores: Vec<Option<Region>>,
    /// Per robot: the waypoints still ahead of its target on a path ([`TargetEnv::set_path`]),
    /// the next one last; empty on a course with one target.
    waypoints: Vec<Vec<[f64; 2]>>,
    /// Per robot: where its last episode ended, kept until the next reset (what a picture of the
    /// episode's last step shows; the robot itself has begun its next course).
    finished: Vec<Option<Course>>,
    rng: Pcg64,
    n: usize,
}

impl TargetEnv {
    /// `num_envs` robots of `n_spheres` spheres in `medium`, on `task`; every random draw (starts,
    /// targets) comes from `seed`.
    ///
    /// ```
    /// use experiments::world::target::{TargetEnv, TargetTask};
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium};
    /// use microbot_rl::{StepBatch, VecEnv};
    /// let task = TargetTask { distance: 10.0, success_radius: 1.0, max_steps: 500, joint_max: DEFAULT_JOINT_MAX, obstacles: 0, obstacle_radius: 1.0 };
    /// let mut env = TargetEnv::new(RobotValidParams::default(), PlanarMedium::Viscous(Pairwise::Oseen), 3, 2, task, 7).unwrap();
    /// let mut obs = vec![0.0; 2 * env.obs_dim()];
    /// env.reset(&mut obs);
    /// assert_eq!(env.obs_dim(), 6); // L1, L2, β2, ρ/d, cos ψ, sin ψ
    /// assert!((obs[3] - 1.0).abs() < 1e-6); // the target starts at distance d
    /// let mut out = StepBatch::new(2, 6);
    /// env.step(&[0.5, -0.5, 1.0, -1.0, 0.0, 0.3], &mut out);
    /// ```
    pub fn new(
        params: RobotValidParams,
        medium: PlanarMedium,
        n_spheres: usize,
        num_envs: usize,
        task: TargetTask,
        seed: u64,
    ) -> Result<Self, ExperimentError> {
        task.check(&params, n_spheres)?;
        if num_envs == 0 {
            return Err(ExperimentError::Config { key: "target.num_envs".into(), reason: "must be at least 1".into() });
        }
        let swimmer = PlanarSwimmer::new(params, medium, n_spheres, task.joint_max)?;
        let start = Linkage::new(
            [0.0, 0.0],
            0.0,
            &vec![params.arm_max(); n_spheres - 1],
            &vec![0.0; n_spheres - 2],
            &params,
            task.joint_max,
        )?;
        let mut env = Self {
            task,
            params,
            swimmer,
            robots: vec![start; num_envs],
            targets: vec![[0.0; 2]; num_envs],
            obstacles: vec![vec![]; num_envs],
            steps: vec![0; num_envs],
            shore_at: None,
            shores: vec![None; num_envs],
            waypoints: vec![vec![]; num_envs],
            finished: vec![None; num_envs],
            rng: Pcg64::new(seed as u128, 0x7a3c_91e5_0b2d_44f1),
            n: n_spheres,
        };
        for e in 0..num_envs {
            env.new_episode(e);
        }
        Ok(env)
    }

    /// The medium of courses with a shore ([`TargetEnv::with_shore`]): the fluid before it, the
    /// substrate of friction coefficients `coefficients` beyond, `pairwise` among the spheres in
    /// the fluid. Its region is a placeholder that each course replaces with its own.
    ///
    /// ```
    /// use experiments::world::target::TargetEnv;
    /// use microbot_physics::Contact;
    /// use microbot_physics::planar::{Pairwise, PlanarMedium};
    /// let m = TargetEnv::shore_medium(vec![1.0; 3], Pairwise::Oseen);
    /// assert!(matches!(m, PlanarMedium::Interface { inside: Contact::Substrate, outside: Contact::Fluid, .. }));
    /// ```
    pub fn shore_medium(coefficients: Vec<f64>, pairwise: microbot_physics::planar::Pairwise) -> PlanarMedium {
        PlanarMedium::Interface {
            region: Region::HalfPlane { normal: [1.0, 0.0], offset: 0.0 },
            inside: microbot_physics::Contact::Substrate,
            outside: microbot_physics::Contact::Fluid,
            coefficients,
            pairwise,
        }
    }

    /// Puts a shore across every course: the line perpendicular to the way from the start
    /// centroid `c` to the target `g`, a fraction `at ∈ (0, 1)` of the way along, the target's
    /// side the region of the medium's interface. The medium must be a
    /// [`PlanarMedium::Interface`]; its region is replaced by each course's
    /// (`n · x ≥ n · c + at d`, `n` towards the target). The robot is not told where the shore is.
    ///
    /// ```
    /// use experiments::world::target::{TargetEnv, TargetTask};
    /// use microbot_physics::{Contact, RobotValidParams};
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise};
    /// let task = TargetTask { distance: 6.0, success_radius: 0.5, max_steps: 500, joint_max: DEFAULT_JOINT_MAX, obstacles: 0, obstacle_radius: 1.0 };
    /// let shore = TargetEnv::shore_medium(vec![1.0; 3], Pairwise::Oseen);
    /// let env = TargetEnv::new(RobotValidParams::default(), shore, 3, 2, task, 5).unwrap().with_shore(0.5).unwrap();
    /// let (c, g) = (env.robot(0).centroid(), env.target(0));
    /// let mid = [0.5 * (c[0] + g[0]), 0.5 * (c[1] + g[1])];
    /// let region = env.shore(0).unwrap();
    /// assert!(region.contains([mid[0] + 0.3 * (g[0] - c[0]), mid[1] + 0.3 * (g[1] - c[1])]));
    /// assert!(!region.contains(c));
    /// ```
    pub fn with_shore(mut self, at: f64) -> Result<Self, ExperimentError> {
        if !matches!(self.swimmer.medium(), PlanarMedium::Interface { .. }) {
            return Err(ExperimentError::Config {
                key: "target.shore".into(),
                reason: "a shore needs an interface medium (PlanarMedium::Interface)".into(),
            });
        }
        if !(at > 0.0 && at < 1.0) {
            return Err(ExperimentError::Config {
                key: "target.shore".into(),
                reason: format!("the shore lies a fraction of the way in (0, 1), got {at}"),
            });
        }
        self.shore_at = Some(at);
        for e in 0..self.robots.len() {
            self.shores[e] = Some(self.shore_region(e, at));
        }
        Ok(self)
    }

    /// Every course in a uniform background `flow` blowing along the lab direction `direction`
    /// (radians; [`PlanarSwimmer::with_flow`]): the viscous fluid only. The robot is not told of
    /// it; it feels it through the bearing and distance of its target. Each episode's clock
    /// starts at 0.
    ///
    /// ```
    /// use experiments::world::target::{TargetEnv, TargetTask};
    /// use microbot_physics::{Flow, RobotValidParams};
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium};
    /// let task = TargetTask { distance: 10.0, success_radius: 0.5, max_steps: 500, joint_max: DEFAULT_JOINT_MAX, obstacles: 0, obstacle_radius: 1.0 };
    /// let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    /// let env = TargetEnv::new(RobotValidParams::default(), fluid, 3, 2, task, 5).unwrap();
    /// let env = env.with_flow(Flow::Constant { speed: 0.07 }, 0.0).unwrap();
    /// assert_eq!(env.flow().unwrap().1, 0.0);
    /// ```
    pub fn with_flow(mut self, flow: microbot_physics::Flow, direction: f64) -> Result<Self, ExperimentError> {
        self.swimmer = self.swimmer.clone().with_flow(flow, direction)?;
        Ok(self)
    }

    /// The courses' background flow and its direction, if any.
    pub fn flow(&self) -> Option<(&microbot_physics::Flow, f64)> {
        self.swimmer.flow()
    }

    /// Thermal noise at `k_BT = kt` on every robot ([`PlanarSwimmer::with_thermal_noise`]), the
    /// kicks from one stream seeded by `seed` and drawn robot after robot, so that a run is
    /// the same whatever else runs beside it.
    pub fn with_thermal_noise(mut self, kt: f64, seed: u64) -> Result<Self, ExperimentError> {
        self.swimmer = self.swimmer.clone().with_thermal_noise(kt, seed)?;
        Ok(self)
    }

    /// Robot `e`'s shore, on a course with one.
    pub fn shore(&self, e: usize) -> Option<Region> {
        self.shores[e]
    }

    /// The half-plane beyond robot `e`'s shore, `at` of the way along its course as it starts.
    fn shore_region(&self, e: usize, at: f64) -> Region {
        let (c, g) = (self.robots[e].centroid(), self.targets[e]);
        let d = (g[0] - c[0]).hypot(g[1] - c[1]);
        let n = [(g[0] - c[0]) / d, (g[1] - c[1]) / d];
        Region::HalfPlane { normal: n, offset: n[0] * c[0] + n[1] * c[1] + at * d }
    }

    /// The task.
    pub fn task(&self) -> &TargetTask {
        &self.task
    }

    /// The robots' parameters.
    pub fn params(&self) -> &RobotValidParams {
        &self.params
    }

    /// The medium the robots move in.
    pub fn medium(&self) -> &PlanarMedium {
        self.swimmer.medium()
    }

    /// Robot `e` as it stands.
    pub fn robot(&self, e: usize) -> &Linkage {
        &self.robots[e]
    }

    /// Robot `e`'s target.
    pub fn target(&self, e: usize) -> [f64; 2] {
        self.targets[e]
    }

    /// Robot `e`'s obstacles' centres.
    pub fn obstacles(&self, e: usize) -> &[[f64; 2]] {
        &self.obstacles[e]
    }

    /// Where robot `e`'s last episode ended, if one has since the last reset: the step that
    /// ended it began the next course at once.
    pub fn finished(&self, e: usize) -> Option<&Course> {
        self.finished[e].as_ref()
    }

    /// Sets robot `e`'s course by hand (a test's, a figure's): the robot, its target and its
    /// obstacles (as many as the task has), the episode's clock restarted.
    pub fn set_course(&mut self, e: usize, robot: Linkage, target: [f64; 2], obstacles: Vec<[f64; 2]>) {
        assert_eq!(obstacles.len(), self.task.obstacles, "the task's number of obstacles");
        self.robots[e] = robot;
        self.targets[e] = target;
        self.obstacles[e] = obstacles;
        self.waypoints[e].clear();
        self.steps[e] = 0;
    }

    /// The smallest gap between a sphere's surface and an obstacle's of robot `e` (∞ without
    /// obstacles); negative inside one.
    pub fn clearance(&self, e: usize) -> f64 {
        let reach = self.task.obstacle_radius + self.params.radius();
        let mut gap = f64::INFINITY;
        for p in self.robots[e].positions() {
            for o in &self.obstacles[e] {
                gap = gap.min(((p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2)).sqrt() - reach);
            }
        }
        gap
    }

    fn new_episode(&mut self, e: usize) {
        let (lo, hi) = (self.params.arm_min(), self.params.arm_max());
        let lengths: Vec<f64> = (0..self.n - 1).map(|_| self.rng.random_range(lo..=hi)).collect();
        let half = 0.5 * self.task.joint_max;
        let joints: Vec<f64> = (0..self.n - 2).map(|_| self.rng.random_range(-half..=half)).collect();
        let heading = self.rng.random_range(0.0..std::f64::consts::TAU);
        self.robots[e] = Linkage::new([0.0, 0.0], heading, &lengths, &joints, &self.params, self.task.joint_max)
            .expect("drawn inside the bounds");
        let bearing = self.rng.random_range(0.0..std::f64::consts::TAU);
        let c = self.robots[e].centroid();
        let d = self.task.distance;
        self.targets[e] = [c[0] + d * bearing.cos(), c[1] + d * bearing.sin()];
        let (along, across) = ([bearing.cos(), bearing.sin()], [-bearing.sin(), bearing.cos()]);
        let r_o = self.task.obstacle_radius;
        self.obstacles[e] = (0..self.task.obstacles)
            .map(|_| {
                let u = self.rng.random_range(0.3..=0.7) * d;
                let v = self.rng.random_range(-r_o..=r_o);
                [c[0] + u * along[0] + v * across[0], c[1] + u * along[1] + v * across[1]]
            })
            .collect();
        self.waypoints[e].clear();
        self.steps[e] = 0;
        if let Some(at) = self.shore_at {
            self.shores[e] = Some(self.shore_region(e, at));
        }
    }

    fn distance(&self, e: usize) -> f64 {
        let (c, g) = (self.robots[e].centroid(), self.targets[e]);
        ((g[0] - c[0]).powi(2) + (g[1] - c[1]).powi(2)).sqrt()
    }

    /// Writes robot `e`'s observation into its slot of `obs` (`num_envs × obs_dim`): what the
    /// next step's policy sees, after [`TargetEnv::set_course`] or [`TargetEnv::set_path`].
    pub fn observe(&self, e: usize, obs: &mut [f32]) {
        self.write_obs(e, obs);
    }

    fn write_obs(&self, e: usize, obs: &mut [f32]) {
        let k = self.obs_dim();
        let o = &mut obs[e * k..(e + 1) * k];
        let r = &self.robots[e];
        for (slot, v) in o.iter_mut().zip(r.lengths().iter().chain(r.joints())) {
            *slot = *v as f32;
        }
        let (c, g) = (r.centroid(), self.targets[e]);
        let psi = (g[1] - c[1]).atan2(g[0] - c[0]) - r.heading;
        let at = 2 * self.n - 3;
        o[at] = (self.distance(e) / self.task.distance).min(FAR) as f32;
        o[at + 1] = psi.cos() as f32;
        o[at + 2] = psi.sin() as f32;
        if self.task.obstacles > 0 {
            let nearest = self.obstacles[e]
                .iter()
                .min_by(|a, b| {
                    let da = (a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2);
                    let db = (b[0] - c[0]).powi(2) + (b[1] - c[1]).powi(2);
                    da.total_cmp(&db)
                })
                .expect("at least one obstacle");
            let gap = ((nearest[0] - c[0]).powi(2) + (nearest[1] - c[1]).powi(2)).sqrt() - self.task.obstacle_radius;
            let phi = (nearest[1] - c[1]).atan2(nearest[0] - c[0]) - r.heading;
            o[at + 3] = (gap / self.task.distance).min(FAR) as f32;
            o[at + 4] = phi.cos() as f32;
            o[at + 5] = phi.sin() as f32;
        }
    }
}

impl VecEnv for TargetEnv {
    fn num_envs(&self) -> usize {
        self.robots.len()
    }
    fn obs_dim(&self) -> usize {
        2 * self.n - 3 + 3 + if self.task.obstacles > 0 { 3 } else { 0 }
    }
    fn act_dim(&self) -> usize {
        2 * self.n - 3
    }
    fn reset(&mut self, obs: &mut [f32]) {
        for e in 0..self.num_envs() {
            self.finished[e] = None;
            self.new_episode(e);
            self.write_obs(e, obs);
        }
    }
    fn step(&mut self, actions: &[f32], out: &mut StepBatch) {
        let (k, na) = (self.act_dim(), self.n - 1);
        let mut rates = [0.0f64; 2 * microbot_physics::MAX_SPHERES];
        for e in 0..self.num_envs() {
            for (r, a) in rates.iter_mut().zip(&actions[e * k..(e + 1) * k]) {
                *r = if a.is_finite() { f64::from(*a) * self.params.rate_max() } else { 0.0 };
            }
            let before = self.distance(e);
            if let Some(region) = self.shores[e] {
                self.swimmer.set_region(region).expect("a checked shore on an interface");
            }
            // The start is kept only where an obstacle may cut the step.
            let start = (self.task.obstacles > 0).then(|| self.robots[e].clone());
            self.swimmer.step(&mut self.robots[e], &rates[..na], &rates[na..k]).expect("well-sized, finite rates");
            if let Some(start) = start.filter(|_| self.clearance(e) < 0.0) {
                // The contact rule: the last fraction of the step that keeps every sphere out.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    self.robots[e] = start.clone();
                    self.swimmer.step_part(&mut self.robots[e], &rates[..na], &rates[na..k], mid).expect("as above");
                    if self.clearance(e) < 0.0 { hi = mid } else { lo = mid }
                }
                self.robots[e] = start;
                self.swimmer.step_part(&mut self.robots[e], &rates[..na], &rates[na..k], lo).expect("as above");
            }
            let after = self.distance(e);
            out.rewards[e] = (before - after) as f32;
            self.steps[e] += 1;
            let mut reached = after <= self.task.success_radius;
            // On a path, a waypoint reached hands over to the next; the last ends the episode.
            if reached && let Some(next) = self.waypoints[e].pop() {
                self.targets[e] = next;
                reached = false;
            }
            out.terminated[e] = reached;
            out.truncated[e] = !reached && self.steps[e] >= self.task.max_steps;
            if reached || out.truncated[e] {
                self.write_obs(e, &mut out.final_obs);
                self.finished[e] = Some(Course {
                    robot: self.robots[e].clone(),
                    target: self.targets[e],
                    obstacles: self.obstacles[e].clone(),
                    shore: self.shores[e],
                });
                self.new_episode(e);
            }
            self.write_obs(e, &mut out.obs);
        }
    }
}

pub mod drive;
pub mod path;
pub mod specialist;
pub use drive::{CourseRun, drive_courses, learned_speed, time_ratio};
pub use path::{Curve, PathTrace};
pub use specialist::{SpecialistSpec, TestSummary, test_report, train_specialist};

#[cfg(test)]
mod tests;
