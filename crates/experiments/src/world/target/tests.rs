use super::*;
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise};
use microbot_rl::StepBatch;

fn task() -> TargetTask {
    TargetTask {
        distance: 10.0,
        success_radius: 1.0,
        max_steps: 50,
        joint_max: DEFAULT_JOINT_MAX,
        obstacles: 0,
        obstacle_radius: 1.0,
    }
}

fn env(seed: u64, task: TargetTask) -> TargetEnv {
    let friction = PlanarMedium::Friction { coefficients: vec![1.0, 1.2, 0.9] };
    TargetEnv::new(RobotValidParams::default(), friction, 3, 3, task, seed).unwrap()
}

fn wave(t: usize) -> Vec<f32> {
    (0..9).map(|i| ((t * 3 + i * 7) as f32 * 0.4).sin()).collect()
}

/// The reward is the decrease of the distance to the target, episodes are cut at
/// `max_steps`, and the observation's bearing is the target's direction in the robot's frame.
#[test]
fn the_reward_is_progress_and_the_bearing_is_in_the_body_frame() {
    let mut e = env(3, task());
    let mut obs = vec![0.0; 3 * 6];
    e.reset(&mut obs);
    let mut out = StepBatch::new(3, 6);
    for t in 0..50 {
        let before: Vec<f64> = (0..3).map(|i| e.distance(i)).collect();
        let robots: Vec<Linkage> = (0..3).map(|i| e.robot(i).clone()).collect();
        let targets: Vec<[f64; 2]> = (0..3).map(|i| e.target(i)).collect();
        e.step(&wave(t), &mut out);
        for i in 0..3 {
            if t < 49 {
                let progress = before[i] - e.distance(i);
                assert!((f64::from(out.rewards[i]) - progress).abs() < 1e-6);
                let o = &out.obs[6 * i..6 * i + 6];
                let (c, g, h) = (e.robot(i).centroid(), e.target(i), e.robot(i).heading);
                let (dx, dy) = (g[0] - c[0], g[1] - c[1]);
                let body = [h.cos() * dx + h.sin() * dy, -h.sin() * dx + h.cos() * dy];
                let rho = (dx * dx + dy * dy).sqrt();
                assert!(
                    (f64::from(o[4]) - body[0] / rho).abs() < 1e-6 && (f64::from(o[5]) - body[1] / rho).abs() < 1e-6
                );
                assert_eq!(targets[i], e.target(i), "the target stays put within an episode");
                let _ = &robots;
            }
        }
        assert_eq!(out.truncated.iter().all(|x| *x), t == 49);
    }
}

/// Reaching the success radius terminates the episode (not a truncation), and a new one starts
/// with the target at distance `d` again.
#[test]
fn reaching_the_target_terminates() {
    let near = TargetTask { success_radius: 9.999, max_steps: 1000, ..task() };
    let mut e = env(5, near);
    let mut obs = vec![0.0; 18];
    e.reset(&mut obs);
    let mut out = StepBatch::new(3, 6);
    let mut ended = 0;
    for t in 0..200 {
        e.step(&wave(t), &mut out);
        for i in 0..3 {
            if out.terminated[i] {
                ended += 1;
                assert!(!out.truncated[i]);
                assert!(f64::from(out.final_obs[6 * i + 3]) <= 0.9999 + 1e-6);
                assert!((out.obs[6 * i + 3] - 1.0).abs() < 1e-6);
            }
        }
    }
    assert!(ended > 0, "some robot got 0.001 closer in 200 steps");
}

/// The same seed gives the same episodes bit for bit; another seed other ones.
#[test]
fn the_seed_fixes_every_draw() {
    let run = |seed| {
        let mut e = env(seed, task());
        let mut obs = vec![0.0; 18];
        e.reset(&mut obs);
        let mut out = StepBatch::new(3, 6);
        for t in 0..60 {
            e.step(&wave(t), &mut out);
            obs.extend_from_slice(&out.obs);
        }
        obs
    };
    assert_eq!(run(9), run(9));
    assert_ne!(run(9), run(10));
}

#[test]
fn a_bad_task_is_refused_by_key() {
    let p = RobotValidParams::default();
    let viscous = PlanarMedium::Viscous(Pairwise::Oseen);
    let err = |t: TargetTask| TargetEnv::new(p, viscous.clone(), 3, 1, t, 0).unwrap_err().to_string();
    assert!(err(TargetTask { distance: -1.0, ..task() }).contains("target.distance"));
    assert!(err(TargetTask { success_radius: 20.0, ..task() }).contains("target.success_radius"));
    assert!(err(TargetTask { max_steps: 0, ..task() }).contains("target.max_steps"));
    assert!(err(TargetTask { obstacles: 2, obstacle_radius: 1.5, ..task() }).contains("target.obstacle_radius"));
    assert!(TargetEnv::new(p, viscous, 3, 0, task(), 0).unwrap_err().to_string().contains("num_envs"));
}

/// With obstacles on the way, no sphere ever ends a step inside one, whatever the actions;
/// a robot driven into one is stopped at the contact; the obstacles lie between start and
/// target, and the observation reports the nearest.
#[test]
fn no_sphere_ends_a_step_inside_an_obstacle() {
    let dense = TargetTask { distance: 12.0, obstacles: 4, obstacle_radius: 1.4, max_steps: 400, ..task() };
    let mut e = env(11, dense);
    assert_eq!(e.obs_dim(), 9);
    let mut obs = vec![0.0; 27];
    e.reset(&mut obs);
    for i in 0..3 {
        let (c, g) = (e.robot(i).centroid(), e.target(i));
        for o in e.obstacles(i) {
            let u = ((o[0] - c[0]) * (g[0] - c[0]) + (o[1] - c[1]) * (g[1] - c[1])) / 144.0;
            assert!((0.3 - 1e-9..=0.7 + 1e-9).contains(&u), "between start and target: {u}");
        }
    }
    let mut out = StepBatch::new(3, 9);
    for t in 0..400 {
        e.step(&wave(t), &mut out);
        for i in 0..3 {
            assert!(e.clearance(i) >= 0.0, "step {t}, robot {i}: clearance {}", e.clearance(i));
        }
    }
    // A crawler pushed straight at an obstacle stops touching it.
    let p = RobotValidParams::default();
    let robot = Linkage::new([0.0, 0.0], 0.0, &[0.9, 0.9], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
    e.set_course(0, robot, [12.0, 0.0], vec![[4.0, 0.0], [0.0, 5.0], [0.0, -5.0], [-5.0, 0.0]]);
    // The contraction wave that crawls towards +x on a line (tests/cli_simulate.rs).
    let push = |t: usize| match t % 12 / 4 {
        0 => [-1.0, 0.0, 0.0],
        1 => [1.0, -1.0, 0.0],
        _ => [0.0, 1.0, 0.0],
    };
    let mut touched = false;
    for t in 0..400 {
        let a: Vec<f32> = (0..3).flat_map(|_| push(t)).collect();
        e.step(&a, &mut out);
        let gap = e.clearance(0);
        assert!(gap >= 0.0);
        touched |= gap < 1e-6;
    }
    assert!(touched, "the robot reached the obstacle and was stopped there");
}

/// On a path, reaching a waypoint hands the robot the next as its target (not an episode's end,
/// and the observation turns to it); the last ends the episode, terminated.
#[test]
fn a_path_hands_over_its_waypoints_and_ends_at_the_last() {
    let p = RobotValidParams::default();
    let mut env = TargetEnv::new(p, PlanarMedium::Friction { coefficients: vec![1.0; 3] }, 3, 1, task(), 1).unwrap();
    let robot = Linkage::new([-0.8, 0.0], 0.0, &[0.8, 0.8], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
    // The centroid stands at the origin; the first two waypoints are within the success radius.
    let path = [[0.5, 0.0], [0.0, 0.6], [6.0, 0.0]];
    env.set_path(0, robot, &path);
    assert_eq!((env.waypoints_left(0), env.target(0)), (3, path[0]));
    let mut out = StepBatch::new(1, env.obs_dim());
    env.step(&[0.0; 3], &mut out);
    assert!(!out.terminated[0] && !out.truncated[0], "a waypoint is not the end");
    assert_eq!((env.waypoints_left(0), env.target(0)), (2, path[1]));
    env.step(&[0.0; 3], &mut out);
    assert_eq!((env.waypoints_left(0), env.target(0)), (1, path[2]));
    // The observation is the new target's: 6 away, straight ahead.
    assert!((f64::from(out.obs[3]) * 10.0 - 6.0).abs() < 1e-5 && (out.obs[4] - 1.0).abs() < 1e-6);
    // Put the robot at the last waypoint: the episode ends there.
    let there = Linkage::new([5.2, 0.0], 0.0, &[0.8, 0.8], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
    env.set_path(0, there, &[[6.0, 0.0]]);
    env.step(&[0.0; 3], &mut out);
    assert!(out.terminated[0]);
    assert_eq!(env.waypoints_left(0), 1, "the next course has one target");
}

/// The curves start at the origin and end where their formulas say, their waypoints a spacing
/// apart along them; a trajectory on the curve is at distance 0 from it.
#[test]
fn the_curves_run_where_their_formulas_say() {
    let eight = Curve::FigureEight { half_width: 3.0 };
    let end = *eight.waypoints(0.5).last().unwrap();
    assert!(end[0].abs() < 1e-9 && end[1].abs() < 1e-9, "the figure eight closes");
    let sine = Curve::Sine { amplitude: 1.0, wavelength: 4.0, length: 5.0 };
    let w = sine.waypoints(0.5);
    let last = *w.last().unwrap();
    assert!((last[0] - 5.0).abs() < 1e-9 && (last[1] - (std::f64::consts::TAU * 5.0 / 4.0).sin()).abs() < 1e-9);
    for pair in w.windows(2).take(w.len() - 2) {
        let chord = (pair[1][0] - pair[0][0]).hypot(pair[1][1] - pair[0][1]);
        assert!(chord <= 0.5 + 1e-9 && chord > 0.45, "waypoints 0.5 apart along the curve: chord {chord}");
    }
    assert!(PathTrace::of(&sine, &w).max < 1e-9);
    let beside =
        PathTrace::of(&Curve::Sine { amplitude: 0.0, wavelength: 4.0, length: 5.0 }, &[[1.0, 0.3], [2.0, -0.1]]);
    assert!((beside.mean - 0.2).abs() < 1e-12 && (beside.max - 0.3).abs() < 1e-12);
}

fn shore_medium() -> PlanarMedium {
    TargetEnv::shore_medium(vec![1.0, 1.2, 0.9], Pairwise::Oseen)
}

/// A course with a shore: the robot starts in the fluid and its target lies on the substrate
/// beyond; each course gets its own shore, across its own way. A step on the fluid side is, bit
/// for bit, the fluid's step, and beyond the shore the substrate's.
#[test]
fn a_shore_lies_across_every_course() {
    let p = RobotValidParams::default();
    let mut env = TargetEnv::new(p, shore_medium(), 3, 3, task(), 4).unwrap().with_shore(0.5).unwrap();
    for e in 0..3 {
        let region = env.shore(e).unwrap();
        assert!(env.robot(e).positions().iter().all(|x| !region.contains(*x)), "the start is in the fluid");
        assert!(region.contains(env.target(e)), "the target is beyond the shore");
    }
    assert_ne!(env.shore(0), env.shore(1), "each course its own shore");
    let act = [0.6f32, -0.4, 0.5];
    let rate = |a: f32| f64::from(a) * p.rate_max(); // as the env reads an action
    let (rates, turn) = ([rate(act[0]), rate(act[1])], [rate(act[2])]);
    let mut out = StepBatch::new(3, env.obs_dim());
    let mut wet = env.robot(0).clone();
    env.step(&[act, act, act].concat(), &mut out);
    let mut fluid = PlanarSwimmer::new(p, PlanarMedium::Viscous(Pairwise::Oseen), 3, DEFAULT_JOINT_MAX).unwrap();
    fluid.step(&mut wet, &rates, &turn).unwrap();
    assert_eq!(env.robot(0), &wet);
    // Put robot 0 just short of its target, beyond the shore: the substrate's step.
    let (g, c) = (env.target(0), env.robot(0).centroid());
    let way = (g[1] - c[1]).atan2(g[0] - c[0]);
    let back = [g[0] - 2.6 * way.cos(), g[1] - 2.6 * way.sin()];
    let near = Linkage::new(back, way, &[0.8, 0.8], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
    let shore = env.shore(0);
    env.set_course(0, near.clone(), g, vec![]);
    assert_eq!(env.shore(0), shore, "set_course keeps the course's shore");
    assert!(near.positions().iter().all(|x| shore.unwrap().contains(*x)), "2.6 to 1 short of the target");
    env.step(&[act, act, act].concat(), &mut out);
    let mut dry = near;
    let mut crawl =
        PlanarSwimmer::new(p, PlanarMedium::Friction { coefficients: vec![1.0, 1.2, 0.9] }, 3, DEFAULT_JOINT_MAX)
            .unwrap();
    crawl.step(&mut dry, &rates, &turn).unwrap();
    assert_eq!(env.robot(0), &dry);
}

/// A shore needs an interface, and lies strictly between the start and the target.
#[test]
fn a_shore_is_refused_without_an_interface_or_off_the_way() {
    let p = RobotValidParams::default();
    let fluid = TargetEnv::new(p, PlanarMedium::Viscous(Pairwise::Oseen), 3, 1, task(), 0).unwrap();
    assert!(fluid.with_shore(0.5).unwrap_err().to_string().contains("target.shore"));
    for at in [0.0, 1.0, f64::NAN] {
        let env = TargetEnv::new(p, shore_medium(), 3, 1, task(), 0).unwrap();
        assert!(env.with_shore(at).is_err(), "{at}");
    }
}

/// A uniform flow carries every robot of the batch: holding its shape, each centroid moves by
/// exactly `U Δt e(φ)` a step (to 1e-12), which is its reward's share of the way to the target.
#[test]
fn a_flow_carries_every_robot_of_the_batch() {
    let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    let flow = microbot_physics::Flow::Constant { speed: 0.07 };
    let mut e =
        TargetEnv::new(RobotValidParams::default(), fluid, 3, 3, task(), 4).unwrap().with_flow(flow, 2.0).unwrap();
    let mut obs = vec![0.0; 3 * 6];
    e.reset(&mut obs);
    let mut out = StepBatch::new(3, 6);
    let starts: Vec<[f64; 2]> = (0..3).map(|i| e.robot(i).centroid()).collect();
    for t in 1..=20 {
        e.step(&[0.0; 9], &mut out);
        for (i, s) in starts.iter().enumerate() {
            let c = e.robot(i).centroid();
            let carried = 0.07 * 0.1 * t as f64;
            assert!(
                (c[0] - s[0] - carried * 2.0f64.cos()).abs() < 1e-12
                    && (c[1] - s[1] - carried * 2.0f64.sin()).abs() < 1e-12
            );
        }
    }
    let ground = TargetEnv::new(
        RobotValidParams::default(),
        PlanarMedium::Friction { coefficients: vec![1.0; 3] },
        3,
        3,
        task(),
        4,
    );
    let err = ground.unwrap().with_flow(microbot_physics::Flow::Constant { speed: 0.07 }, 0.0).unwrap_err();
    assert!(err.to_string().contains("viscous fluid"), "{err}");
}

/// Thermal noise is seeded: two batches of the same seeds see the same observations, bit for bit,
/// and they are not the quiet batch's.
#[test]
fn noisy_courses_are_a_function_of_their_seeds() {
    let run = |kt: f64| {
        let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
        let mut e = TargetEnv::new(RobotValidParams::default(), fluid, 3, 3, task(), 9)
            .unwrap()
            .with_thermal_noise(kt, 17)
            .unwrap();
        let mut obs = vec![0.0; 3 * 6];
        e.reset(&mut obs);
        let mut out = StepBatch::new(3, 6);
        let mut seen = vec![];
        for t in 0..30 {
            e.step(&wave(t), &mut out);
            seen.extend_from_slice(&out.obs);
        }
        seen
    };
    assert_eq!(run(1e-3), run(1e-3));
    assert_ne!(run(1e-3), run(0.0));
}

/// `drive_courses` records each course as stepping by hand sees it: the distance after every
/// step, the step its target was reached, and nothing after a course has ended.
#[test]
fn driven_courses_record_what_stepping_by_hand_sees() {
    let near = TargetTask { success_radius: 9.999, max_steps: 40, ..task() };
    let mut t = 0;
    let runs = drive_courses(&mut env(5, near), |_, _| {
        t += 1;
        wave(t - 1)
    });
    let mut e = env(5, near);
    let mut obs = vec![0.0; 18];
    e.reset(&mut obs);
    let mut out = StepBatch::new(3, 6);
    let mut by_hand: Vec<(Vec<f64>, Option<u64>)> = vec![(vec![], None); 3];
    let mut open = [true; 3];
    for t in 0..40 {
        let at_start: Vec<[f64; 2]> = (0..3).map(|i| e.target(i)).collect();
        e.step(&wave(t), &mut out);
        for i in 0..3 {
            if !open[i] {
                continue;
            }
            let c = if out.terminated[i] || out.truncated[i] {
                e.finished(i).unwrap().robot.centroid()
            } else {
                e.robot(i).centroid()
            };
            by_hand[i].0.push((c[0] - at_start[i][0]).hypot(c[1] - at_start[i][1]));
            if out.terminated[i] || out.truncated[i] {
                open[i] = false;
                by_hand[i].1 = out.terminated[i].then_some(t as u64 + 1);
            }
        }
        if !open.iter().any(|o| *o) {
            break;
        }
    }
    assert!(runs.iter().any(|r| r.reached_at.is_some()), "some course is reached 0.001 closer");
    for (run, (rho, reached)) in runs.iter().zip(&by_hand) {
        assert_eq!(run.reached_at, *reached);
        assert_eq!(run.rho.len(), rho.len());
        for (a, b) in run.rho.iter().zip(rho) {
            approx::assert_relative_eq!(*a, *b, max_relative = 1e-6);
        }
    }
}
