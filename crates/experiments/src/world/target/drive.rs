//! Driving fresh courses with a deterministic policy, and the measures of how well it steers.
//!
//! [`drive_courses`] runs every robot of a [`TargetEnv`] through one course, from a reset, and
//! records per course the target's initial bearing, the step it was reached (if it was) and the
//! distance `ρ_t` to the target after each step `t = 1, …, T` (read off the observation, so in
//! its `f32` precision). From those:
//!
//! - the **closing speed** of a course reached in `T ≥ 2` steps is its speed over the second half,
//!   when it has turned to its target,
//!
//!   ```text
//!   v_course = (ρ_h − ρ_T) / ((T − h) Δt),    h = ⌊T/2⌋;
//!   ```
//!
//! - the **learned speed** `v` ([`learned_speed`]) is the median of the closing speeds (the upper
//!   one of an even count);
//! - the **time ratio** ([`time_ratio`]) is the mean, over the courses reached, of the time taken
//!   over the straight-line time at the learned speed, `T Δt / ((d − r_success) / v)`: 1 for a
//!   robot that sets off straight at its speed, more for the turns and detours.

use super::TargetEnv;
use microbot_rl::{StepBatch, VecEnv};

/// How one course went.
#[derive(Debug, Clone, PartialEq)]
pub struct CourseRun {
    /// The target's initial bearing in the robot's frame, degrees in `(−180, 180]` (0: ahead,
    /// positive: to its left).
    pub body_bearing: f64,
    /// The target's initial bearing in the lab frame from the start centroid, degrees from `+x`.
    pub lab_bearing: f64,
    /// The step at which the target was reached, if it was.
    pub reached_at: Option<u64>,
    /// The distance to the target after each step.
    pub rho: Vec<f64>,
}

impl CourseRun {
    /// The distance left when the course ended (NaN if it never stepped).
    pub fn left(&self) -> f64 {
        self.rho.last().copied().unwrap_or(f64::NAN)
    }

    /// The closing speed over the second half of a course reached in two steps or more (module
    /// documentation); `None` otherwise.
    ///
    /// ```
    /// use experiments::world::target::CourseRun;
    /// let run = CourseRun { body_bearing: 0.0, lab_bearing: 0.0, reached_at: Some(4), rho: vec![4.0, 3.0, 2.0, 1.0] };
    /// assert_eq!(run.closing_speed(0.1), Some(10.0)); // (ρ_2 − ρ_4) / (2 Δt)
    /// ```
    pub fn closing_speed(&self, dt: f64) -> Option<f64> {
        let t = self.rho.len();
        (self.reached_at.is_some() && t >= 2).then(|| {
            let h = t / 2;
            (self.rho[h - 1] - self.rho[t - 1]) / ((t - h) as f64 * dt)
        })
    }
}

/// Resets `env` and drives each of its robots through one course with `policy` (the actions of
/// `n` observations at once, e.g. `|obs, n| ppo.mean_action(obs, n)`), until every course has
/// ended; a robot whose course ended stands idle on its next one.
///
/// ```
/// use experiments::world::target::{TargetEnv, TargetTask, drive_courses};
/// use microbot_physics::RobotValidParams;
/// use microbot_physics::planar::{DEFAULT_JOINT_MAX, PlanarMedium};
/// let task = TargetTask { distance: 3.0, success_radius: 0.5, max_steps: 20, joint_max: DEFAULT_JOINT_MAX, obstacles: 0, obstacle_radius: 1.0 };
/// let substrate = PlanarMedium::Friction { coefficients: vec![1.0; 3] };
/// let mut env = TargetEnv::new(RobotValidParams::default(), substrate, 3, 4, task, 1).unwrap();
/// // A robot that holds its shape on the substrate never moves.
/// let runs = drive_courses(&mut env, |_, n| vec![0.0; 3 * n]);
/// assert!(runs.iter().all(|r| r.reached_at.is_none() && r.rho.len() == 20));
/// assert!(runs.iter().all(|r| (r.left() - 3.0).abs() < 1e-6));
/// ```
pub fn drive_courses<F: FnMut(&[f32], usize) -> Vec<f32>>(env: &mut TargetEnv, mut policy: F) -> Vec<CourseRun> {
    let (n, od) = (env.num_envs(), env.obs_dim());
    // The observation's ρ/d follows the shape's 2N − 3 entries, as many as the actions.
    let at = env.act_dim();
    let d = env.task().distance;
    let mut obs = vec![0.0; n * od];
    env.reset(&mut obs);
    let mut runs: Vec<CourseRun> = (0..n)
        .map(|i| {
            let (c, g) = (env.robot(i).centroid(), env.target(i));
            CourseRun {
                body_bearing: f64::from(obs[i * od + at + 2].atan2(obs[i * od + at + 1])).to_degrees(),
                lab_bearing: (g[1] - c[1]).atan2(g[0] - c[0]).to_degrees(),
                reached_at: None,
                rho: vec![],
            }
        })
        .collect();
    let mut done = vec![false; n];
    let mut batch = StepBatch::new(n, od);
    for t in 1..=env.task().max_steps {
        let actions = policy(&obs, n);
        env.step(&actions, &mut batch);
        for (i, run) in runs.iter_mut().enumerate() {
            if done[i] {
                continue;
            }
            let ended = batch.terminated[i] || batch.truncated[i];
            let o = if ended { &batch.final_obs } else { &batch.obs };
            run.rho.push(f64::from(o[i * od + at]) * d);
            if ended {
                done[i] = true;
                run.reached_at = batch.terminated[i].then_some(t);
            }
        }
        obs.copy_from_slice(&batch.obs);
        if done.iter().all(|d| *d) {
            break;
        }
    }
    runs
}

/// The learned speed: the median closing speed of the courses reached (module documentation);
/// `None` if no course was reached in two steps or more.
///
/// ```
/// use experiments::world::target::{CourseRun, learned_speed};
/// let run = |rho: Vec<f64>| CourseRun { body_bearing: 0.0, lab_bearing: 0.0, reached_at: Some(rho.len() as u64), rho };
/// let runs = [run(vec![3.0, 2.0, 1.0, 0.0]), run(vec![2.0, 1.5, 1.0, 0.5]), run(vec![9.0, 9.0])];
/// assert_eq!(learned_speed(&runs, 1.0), Some(0.5)); // speeds 1, 0.5 and 0: their median
/// assert_eq!(learned_speed(&runs[..2], 1.0), Some(1.0)); // of two, the upper one
/// ```
pub fn learned_speed(runs: &[CourseRun], dt: f64) -> Option<f64> {
    let mut speeds: Vec<f64> = runs.iter().filter_map(|r| r.closing_speed(dt)).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.get(speeds.len() / 2).copied()
}

/// The mean, over the courses reached, of the time taken over the straight-line time
/// `(distance − success_radius) / speed`; `None` if none was reached.
///
/// ```
/// use experiments::world::target::{CourseRun, time_ratio};
/// let run = |t: u64| CourseRun { body_bearing: 0.0, lab_bearing: 0.0, reached_at: Some(t), rho: vec![] };
/// // At speed 1 the straight line of 10 − 0.5 takes 9.5: courses of 95 and 190 steps of 0.1.
/// let ratio = time_ratio(&[run(95), run(190)], 0.1, 1.0, 10.0, 0.5).unwrap();
/// assert!((ratio - 1.5).abs() < 1e-12);
/// ```
pub fn time_ratio(runs: &[CourseRun], dt: f64, speed: f64, distance: f64, success_radius: f64) -> Option<f64> {
    let straight = (distance - success_radius) / speed;
    let done: Vec<f64> = runs.iter().filter_map(|r| r.reached_at).map(|s| s as f64 * dt / straight).collect();
    (!done.is_empty()).then(|| done.iter().sum::<f64>() / done.len() as f64)
}
