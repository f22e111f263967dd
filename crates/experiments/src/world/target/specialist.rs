//! Training one PPO specialist to steer to targets in one medium, and testing it on fresh
//! courses: the procedures of docs/studies.md §12, which the `planar_specialist` and
//! `planar_courses` examples and the planar studies ([`crate::planar`]) share.
//!
//! **Training** ([`train_specialist`]): [`ROBOTS`] robots on a [`TargetEnv`] of the spec's
//! medium, training episodes cut at `train_steps` (a cut episode is bootstrapped, so shorter
//! ones train the same task), PPO as `microbot-rl`'s default but for γ, the minibatch, the
//! observation normalisation, the seed and the number of updates (the learning rate annealed to
//! 0 over them), one update per [`ROLLOUT`] steps of every robot. Every 20 updates (and after the
//! last) the deterministic policy is tested on 32 fresh courses (seed 999) of the test task:
//!
//! ```text
//! update  env_steps  train_return  test_reached  test_mean_steps  test_mean_left  test_clipped
//! ```
//!
//! the mean return of the training episodes that ended during the update's rollout (NaN if none
//! did), the share of the 32 courses reached, their mean steps, the mean distance left (0 for a
//! course reached) and the share of action entries beyond ±1 (rates clipped at their bound).
//! At the end 48 more courses (seed 4242) one by one: the target's initial bearing in the robot's
//! frame, the step it was reached (or `-`), the distance left; then, without obstacles, two
//! curves traced from the origin ([`super::path`]).
//!
//! **Testing** ([`test_report`]): a saved learner drives fresh courses all at once with its mean
//! actions ([`drive_courses`]); one line per course and a `summary` line with the share reached,
//! the learned speed and the time ratio ([`super::drive`]'s definitions).

use microbot_physics::RobotValidParams;
use microbot_physics::planar::{Linkage, PlanarMedium};
use microbot_rl::{Ppo, PpoParams, RolloutBuffer, StepBatch, VecEnv};

use super::{Curve, PathTrace, TargetEnv, TargetTask, drive_courses, learned_speed, time_ratio};
use crate::ExperimentError;

/// Robots stepping in lockstep during training.
pub const ROBOTS: usize = 8;
/// Steps per robot between two updates.
pub const ROLLOUT: usize = 256;

/// One specialist's training: the medium, the test task and the training's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialistSpec {
    /// The medium every course lies in.
    pub medium: PlanarMedium,
    /// The task of the tests (its `max_steps` caps a test course).
    pub task: TargetTask,
    /// Steps before a training episode is cut.
    pub train_steps: u64,
    /// PPO updates.
    pub updates: u64,
    /// The seed of the learner and of its training courses.
    pub seed: u64,
    /// The discount γ.
    pub gamma: f64,
    /// PPO's minibatch.
    pub minibatch: usize,
    /// A constant flow of this speed along `+x` on every course, training and tests (the fluid's
    /// only; `TargetEnv::with_flow`).
    pub flow: Option<f64>,
    /// PPO's running observation normalisation (`PpoParams::normalize_obs`).
    pub normalize_obs: bool,
}

impl SpecialistSpec {
    /// The learner's PPO parameters.
    pub fn ppo_params(&self) -> PpoParams {
        PpoParams {
            total_updates: self.updates,
            gamma: self.gamma,
            minibatch_size: self.minibatch,
            normalize_obs: self.normalize_obs,
            seed: self.seed,
            ..PpoParams::default()
        }
    }

    /// `n` courses of `task` from `seed`, in the spec's medium and flow.
    fn courses(&self, task: TargetTask, n: usize, seed: u64) -> Result<TargetEnv, ExperimentError> {
        let env = TargetEnv::new(RobotValidParams::default(), self.medium.clone(), 3, n, task, seed)?;
        match self.flow {
            Some(speed) => env.with_flow(microbot_physics::Flow::Constant { speed }, 0.0),
            None => Ok(env),
        }
    }
}

/// Trains the specialist of `spec` (module documentation), handing each line of its report to
/// `line` as it comes, the first `# {header}`; returns the learner.
///
/// ```
/// use experiments::world::target::{SpecialistSpec, TargetTask, train_specialist};
/// use microbot_physics::planar::{DEFAULT_JOINT_MAX, PlanarMedium};
/// let task = TargetTask { distance: 3.0, success_radius: 0.5, max_steps: 5, joint_max: DEFAULT_JOINT_MAX, obstacles: 0, obstacle_radius: 0.5 };
/// let spec = SpecialistSpec {
///     medium: PlanarMedium::Friction { coefficients: vec![1.0; 3] }, task, train_steps: 5, updates: 1,
///     seed: 0, gamma: 0.99, minibatch: 256, flow: None, normalize_obs: true,
/// };
/// let mut lines = vec![];
/// let ppo = train_specialist(&spec, "a test", &mut |l| lines.push(l.to_string())).unwrap();
/// assert_eq!(lines[0], "# a test");
/// assert!(lines[2].starts_with("1 2048 ")); // the one update: 8 robots × 256 steps
/// assert_eq!(ppo.env_steps(), 2048);
/// ```
pub fn train_specialist(
    spec: &SpecialistSpec,
    header: &str,
    line: &mut dyn FnMut(&str),
) -> Result<Ppo, ExperimentError> {
    let task = spec.task;
    let training = TargetTask { max_steps: spec.train_steps, ..task };
    let mut env = spec.courses(training, ROBOTS, spec.seed)?;
    let mut ppo = Ppo::new(spec.ppo_params().check()?, env.obs_dim(), env.act_dim())?;
    let mut buffer = RolloutBuffer::new(ROBOTS, env.obs_dim(), env.act_dim());
    line(&format!("# {header}"));
    line("# update  env_steps  train_return  test_reached  test_mean_steps  test_mean_left  test_clipped");
    for u in 1..=spec.updates {
        let stats = ppo.collect(&mut env, ROLLOUT, &mut buffer)?;
        ppo.update(&buffer)?;
        if u % 20 == 0 || u == spec.updates {
            let returns = &stats.episode_returns;
            let mean = if returns.is_empty() { f64::NAN } else { returns.iter().sum::<f64>() / returns.len() as f64 };
            let (courses, clipped) = test_actions(&ppo, spec, 32, 999)?;
            let reached: Vec<u64> = courses.iter().filter_map(|c| c.1).collect();
            let steps = reached.iter().sum::<u64>() as f64 / reached.len().max(1) as f64;
            let left = courses.iter().map(|c| if c.1.is_some() { 0.0 } else { c.2 }).sum::<f64>() / 32.0;
            line(&format!(
                "{u} {} {mean:.3} {:.3} {steps:.0} {left:.3} {clipped:.3}",
                ppo.env_steps(),
                reached.len() as f64 / 32.0
            ));
        }
    }
    line("# test courses (seed 4242): bearing_deg  reached_at_step  distance_left");
    let mut courses = test_actions(&ppo, spec, 48, 4242)?.0;
    courses.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (bearing, reached, left) in courses {
        let at = reached.map_or("-".to_string(), |s| s.to_string());
        line(&format!("{bearing:.1} {at} {left:.3}"));
    }
    line("# paths from the origin along +x, waypoints 1 apart: curve  reached/of  steps  mean_gap  max_gap");
    let curves = [("circle-3", Curve::Circle { radius: 3.0 }), ("eight-3", Curve::FigureEight { half_width: 3.0 })];
    // A path has no obstacles, which a policy trained with them reads: it is not traced.
    for (name, curve) in curves.into_iter().filter(|_| task.obstacles == 0) {
        let (reached, of, steps, trace) = trace_path(&ppo, spec, curve)?;
        line(&format!("{name} {reached}/{of} {steps} {:.3} {:.3}", trace.mean, trace.max));
    }
    Ok(ppo)
}

/// Traces `curve` with the deterministic policy, from a straight robot of arms 0.8 centred at
/// the origin heading along `+x`, within 100 steps per unit of the curve's length: the waypoints
/// reached, how many there were, the steps taken and the centroid's distance from the curve.
fn trace_path(
    ppo: &Ppo,
    spec: &SpecialistSpec,
    curve: Curve,
) -> Result<(usize, usize, u64, PathTrace), ExperimentError> {
    let p = RobotValidParams::default();
    let budget = (100.0 * curve.length()).ceil() as u64;
    let task = TargetTask { max_steps: budget, ..spec.task };
    let mut env = spec.courses(task, 1, 0)?;
    let od = env.obs_dim();
    let mut obs = vec![0.0; od];
    let start = Linkage::new([-0.8, 0.0], 0.0, &[0.8, 0.8], &[0.0], &p, task.joint_max)?;
    let waypoints = curve.waypoints(1.0);
    env.set_path(0, start, &waypoints);
    env.observe(0, &mut obs);
    let mut batch = StepBatch::new(1, od);
    let mut centroids = vec![env.robot(0).centroid()];
    let (mut steps, mut left) = (0, waypoints.len());
    while steps < budget {
        let actions = ppo.mean_action(&obs, 1);
        left = env.waypoints_left(0);
        env.step(&actions, &mut batch);
        steps += 1;
        if batch.terminated[0] || batch.truncated[0] {
            // The robot has begun a new course; where this one ended is kept.
            centroids.extend(env.finished(0).map(|c| c.robot.centroid()));
            if batch.terminated[0] {
                left = 0;
            }
            break;
        }
        centroids.push(env.robot(0).centroid());
        obs.copy_from_slice(&batch.obs);
    }
    let reached = waypoints.len() - left;
    Ok((reached, waypoints.len(), steps, PathTrace::of(&curve, &centroids)))
}

/// How one training-time test course went: the target's initial bearing in the robot's frame
/// (degrees), the step it was reached, the distance left.
type Course = (f64, Option<u64>, f64);

/// Runs `n` fresh courses (from `seed`) of the spec's test task with the deterministic policy:
/// per course, the target's initial bearing in the robot's frame (degrees), the step it was
/// reached, the distance left; and the share of the policy's action entries beyond ±1 while the
/// courses ran (where the rates clip at their bound).
fn test_actions(ppo: &Ppo, spec: &SpecialistSpec, n: usize, seed: u64) -> Result<(Vec<Course>, f64), ExperimentError> {
    let task = spec.task;
    let mut env = spec.courses(task, n, seed)?;
    let od = env.obs_dim();
    let mut obs = vec![0.0; n * od];
    env.reset(&mut obs);
    // Observation: L1, L2, β2, ρ/d, cos ψ, sin ψ.
    let mut out: Vec<Course> =
        (0..n).map(|i| (f64::from(obs[i * od + 5].atan2(obs[i * od + 4])).to_degrees(), None, f64::NAN)).collect();
    let mut done = vec![false; n];
    let mut batch = StepBatch::new(n, od);
    let (mut clipped, mut entries) = (0u64, 0u64);
    for t in 1..=task.max_steps {
        let actions = ppo.mean_action(&obs, n);
        for (i, a) in actions.chunks(actions.len() / n).enumerate() {
            if !done[i] {
                clipped += a.iter().filter(|v| v.abs() > 1.0).count() as u64;
                entries += a.len() as u64;
            }
        }
        env.step(&actions, &mut batch);
        for (i, course) in out.iter_mut().enumerate() {
            if !done[i] && (batch.terminated[i] || batch.truncated[i]) {
                done[i] = true;
                course.1 = batch.terminated[i].then_some(t);
                course.2 = f64::from(batch.final_obs[i * od + 3]) * task.distance;
            }
        }
        obs.copy_from_slice(&batch.obs);
        if done.iter().all(|d| *d) {
            break;
        }
    }
    Ok((out, clipped as f64 / entries.max(1) as f64))
}

/// What [`test_report`] measured: the courses reached, of how many, the learned speed and the
/// time ratio (`None` where no course was reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestSummary {
    /// Courses reached.
    pub reached: usize,
    /// Courses driven.
    pub of: usize,
    /// The learned speed `v` ([`learned_speed`]).
    pub speed: Option<f64>,
    /// The mean time over the straight-line time at `v` ([`time_ratio`]).
    pub time_ratio: Option<f64>,
}

impl TestSummary {
    /// The share of the courses reached.
    pub fn success(&self) -> f64 {
        self.reached as f64 / self.of as f64
    }
}

/// Drives `courses` courses of `task` from `seed` in `medium` with `ppo`'s mean actions, all at
/// once ([`drive_courses`]), handing `line` the report (module documentation): the header
/// `# {header}`, one line per course (the target's initial bearing in the robot's and the lab's
/// frame, the step it was reached or `-`, the distance left, the closing speed over the second
/// half), then the `summary` line. Refuses a learner whose observation or action size is not the
/// courses'.
///
/// ```
/// use experiments::world::target::{SpecialistSpec, TargetTask, test_report, train_specialist};
/// use microbot_physics::planar::{DEFAULT_JOINT_MAX, PlanarMedium};
/// let task = TargetTask { distance: 3.0, success_radius: 0.5, max_steps: 5, joint_max: DEFAULT_JOINT_MAX, obstacles: 0, obstacle_radius: 0.5 };
/// let substrate = PlanarMedium::Friction { coefficients: vec![1.0; 3] };
/// let spec = SpecialistSpec {
///     medium: substrate.clone(), task, train_steps: 5, updates: 1, seed: 0, gamma: 0.99, minibatch: 256,
///     flow: None, normalize_obs: false,
/// };
/// let ppo = train_specialist(&spec, "train", &mut |_| {}).unwrap();
/// let mut lines = vec![];
/// let s = test_report(&ppo, &substrate, task, 4, 7, "test", &mut |l| lines.push(l.to_string())).unwrap();
/// assert_eq!((s.reached, s.of, lines.len()), (0, 4, 2 + 4 + 1)); // 5 steps reach nothing 3 away
/// assert!(lines[6].starts_with("summary reached=0 of=4 success=0.000 speed=- time_ratio=-"));
/// ```
pub fn test_report(
    ppo: &Ppo,
    medium: &PlanarMedium,
    task: TargetTask,
    courses: usize,
    seed: u64,
    header: &str,
    line: &mut dyn FnMut(&str),
) -> Result<TestSummary, ExperimentError> {
    let p = RobotValidParams::default();
    let mut env = TargetEnv::new(p, medium.clone(), 3, courses, task, seed)?;
    if (ppo.obs_dim(), ppo.act_dim()) != (env.obs_dim(), env.act_dim()) {
        return Err(ExperimentError::Config {
            key: "policy".into(),
            reason: format!(
                "the policy reads {} numbers and sets {}; these courses give {} and take {}",
                ppo.obs_dim(),
                ppo.act_dim(),
                env.obs_dim(),
                env.act_dim()
            ),
        });
    }
    let runs = drive_courses(&mut env, |obs, n| ppo.mean_action(obs, n));
    line(&format!("# {header}"));
    line("# course  body_bearing_deg  lab_bearing_deg  reached_at_step  distance_left  closing_speed");
    for (i, r) in runs.iter().enumerate() {
        let at = r.reached_at.map_or("-".to_string(), |s| s.to_string());
        let v = r.closing_speed(p.dt()).map_or("-".to_string(), |v| format!("{v:.5}"));
        line(&format!("{i} {:.1} {:.1} {at} {:.3} {v}", r.body_bearing, r.lab_bearing, r.left()));
    }
    let reached = runs.iter().filter(|r| r.reached_at.is_some()).count();
    let speed = learned_speed(&runs, p.dt());
    let ratio = speed.and_then(|v| time_ratio(&runs, p.dt(), v, task.distance, task.success_radius));
    let show = |x: Option<f64>, digits: usize| x.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    line(&format!(
        "summary reached={reached} of={courses} success={:.3} speed={} time_ratio={}",
        reached as f64 / courses as f64,
        show(speed, 5),
        show(ratio, 3)
    ));
    Ok(TestSummary { reached, of: courses, speed, time_ratio: ratio })
}
