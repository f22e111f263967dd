//! A probe of context detection in the plane: two committed learners, a swimmer and a crawler,
//! on courses that cross a shore from the fluid to the substrate, switched by the robot's
//! contacts or by `context-detect`'s detector watching its motion (docs/preregistration-planar.md,
//! *detection across a planar shore*, registered before the first run).
//!
//! ```text
//! cargo run --release -p microbot-experiments --example planar_shore -- [AT]
//! ```
//!
//! Everything is the registration's. The 100 courses (seed 6161) put the target 3 away, success
//! within 0.5, cut at 3000 steps, with a shore a fraction `AT` of the way along (default 0.5,
//! the first registration's; `experiments::world::target::TargetEnv::with_shore`). Five agents act with the mean actions
//! of docs/results/planar-probe/viscous-long.json (the swimmer) and friction.json (the crawler):
//! each alone, the crawler once most or any of the spheres stand on the substrate, and the
//! detector's choice. The detector knows two contexts, each a `LinearGaussian` (degree-2
//! polynomial features) fitted on 16 courses (seed 11) of its learner in its medium alone; it
//! sees `x = (L₁, L₂, β, L̇₁, L̇₂, β̇)` (the rates clipped at ±1) and `y` = the centroid's
//! velocity in the start-of-step body frame and the turning rate, with
//! `DetectorParams::default()` and `max_contexts = 2`. It prints, per agent, the courses reached,
//! their mean steps, and the mean difference in steps with `contact-most` on the courses both
//! reached; for `detect` also the switches, false alarms and delays. Run from the workspace's root
//! (the learners' paths are relative to it); a missing file is refused in one line, exit code 2.

use context_detect::{Detector, DetectorParams, Event, Features, LinearGaussian, LinearParams, PartialModel};
use experiments::world::target::{TargetEnv, TargetTask};
use microbot_physics::RobotValidParams;
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium};
use microbot_rl::{Ppo, StepBatch, VecEnv};

const SWIMMER: &str = "docs/results/planar-probe/viscous-long.json";
const CRAWLER: &str = "docs/results/planar-probe/friction.json";
const COURSES: usize = 100;
const SEED: u64 = 6161;
const FIT_COURSES: usize = 16;
const FIT_SEED: u64 = 11;

/// The two learners: 0 swims, 1 crawls (the detector's context ids too).
type Pair = [Ppo; 2];

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn task(distance: f64, max_steps: u64) -> TargetTask {
    TargetTask {
        distance,
        success_radius: 0.5,
        max_steps,
        joint_max: DEFAULT_JOINT_MAX,
        obstacles: 0,
        obstacle_radius: 1.0,
    }
}

fn run() -> Result<(), String> {
    let at = match std::env::args().nth(1) {
        Some(a) => a.parse::<f64>().map_err(|_| format!("AT must be a number, got `{a}`"))?,
        None => 0.5,
    };
    let load = |p: &str| Ppo::load(std::path::Path::new(p)).map_err(|e| format!("{p}: {e}"));
    let learners: Pair = [load(SWIMMER)?, load(CRAWLER)?];
    let p = RobotValidParams::default();
    let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    let substrate = PlanarMedium::Friction { coefficients: vec![1.0; 3] };
    println!(
        "# planar_shore (docs/preregistration-planar.md): {COURSES} courses of seed {SEED}, the shore {at} of the way"
    );

    // Each context's partial model, fitted on its own learner in its own medium.
    let linear = LinearParams::default().check().map_err(|e| e.to_string())?;
    let proto = LinearGaussian::new(6, 3, Features::Polynomial { degree: 2 }, linear).map_err(|e| e.to_string())?;
    let mut models = vec![proto.clone(), proto.clone()];
    for (k, (medium, t)) in [(fluid.clone(), task(1.0, 1000)), (substrate, task(3.0, 400))].into_iter().enumerate() {
        let mut env = TargetEnv::new(p, medium, 3, FIT_COURSES, t, FIT_SEED).map_err(|e| e.to_string())?;
        drive(&mut env, &learners, &mut Fit { k, model: &mut models[k] });
        println!("# context {k}'s model: {} transitions", models[k].samples());
    }
    let params = DetectorParams { max_contexts: Some(2), ..DetectorParams::default() };
    let detector =
        Detector::with_models(params.check().map_err(|e| e.to_string())?, proto, models).map_err(|e| e.to_string())?;

    let shore = TargetEnv::shore_medium(vec![1.0; 3], Pairwise::Oseen);
    let courses = || -> Result<TargetEnv, String> {
        TargetEnv::new(p, shore.clone(), 3, COURSES, task(3.0, 3000), SEED)
            .and_then(|e| e.with_shore(at))
            .map_err(|e| e.to_string())
    };
    let mut results: Vec<(&str, Driven)> = vec![];
    for (name, rule) in [
        ("swimmer", Rule::Always(0)),
        ("crawler", Rule::Always(1)),
        ("contact-most", Rule::Contact(2)),
        ("contact-any", Rule::Contact(1)),
    ] {
        let mut env = courses()?;
        let reached = drive(&mut env, &learners, &mut { rule });
        results.push((name, reached));
    }
    // The detector: one per course, each learning as it goes.
    let mut env = courses()?;
    let mut detect = Detecting { detectors: vec![detector; COURSES], log: vec![Watch::default(); COURSES] };
    let reached = drive(&mut env, &learners, &mut detect);
    results.push(("detect", reached));

    println!("# agent  reached  of  mean_steps_reached  steps_minus_contact_most_paired  pairs  handovers_per_course");
    let reference = results[2].1.reached.clone();
    for (name, Driven { reached, handovers }) in &results {
        let steps: Vec<u64> = reached.iter().flatten().copied().collect();
        let mean = steps.iter().sum::<u64>() as f64 / steps.len().max(1) as f64;
        let pairs: Vec<f64> = reached
            .iter()
            .zip(&reference)
            .filter_map(|(a, b)| Some(*a.as_ref()? as f64 - *b.as_ref()? as f64))
            .collect();
        let diff = if pairs.is_empty() { f64::NAN } else { pairs.iter().sum::<f64>() / pairs.len() as f64 };
        let per = *handovers as f64 / COURSES as f64;
        println!("{name} {} {COURSES} {mean:.0} {diff:+.1} {} {per:.2}", steps.len(), pairs.len());
    }
    let log = &detect.log;
    let total: usize = log.iter().map(|w| w.switches).sum();
    let alarms: usize = log.iter().map(|w| w.false_alarms).sum();
    let alarmed = log.iter().filter(|w| w.false_alarms > 0).count();
    let mut delays: Vec<i64> = log.iter().filter_map(Watch::delay).collect();
    delays.sort_unstable();
    let ashore = log.iter().filter(|w| w.ashore.is_some()).count();
    println!(
        "# detect: {total} switches over {COURSES} courses; {alarms} false alarms (switches to the substrate with every sphere in the fluid) in {alarmed} courses"
    );
    println!(
        "# detect: {ashore} courses had most spheres ashore, {} of them with the substrate's context then or later; delay from that step, steps (sorted; ≤ 0: it was the substrate's already): {}",
        delays.len(),
        delays.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(",")
    );
    Ok(())
}

/// Which learner acts, from the spheres on the substrate.
#[derive(Debug, Clone, Copy)]
enum Rule {
    /// Always this one.
    Always(usize),
    /// The crawler from this many spheres on the substrate, the swimmer below.
    Contact(usize),
}

/// Who chooses the learner that acts, and watches what the detector would see.
trait Chooser {
    /// The learner that acts for robot `e` at step `t` (from 0), `on` of its spheres on the
    /// substrate.
    fn choose(&mut self, e: usize, on: usize, t: u64) -> usize;
    /// What the detector sees of robot `e`'s step just taken.
    fn seen(&mut self, _e: usize, _x: &[f64], _y: &[f64]) {}
}

impl Chooser for Rule {
    fn choose(&mut self, _: usize, on: usize, _: u64) -> usize {
        match *self {
            Rule::Always(k) => k,
            Rule::Contact(m) => usize::from(on >= m),
        }
    }
}

/// Learner `k` acts, and its context's model learns every step.
struct Fit<'a> {
    k: usize,
    model: &'a mut LinearGaussian,
}

impl Chooser for Fit<'_> {
    fn choose(&mut self, _: usize, _: usize, _: u64) -> usize {
        self.k
    }
    fn seen(&mut self, _: usize, x: &[f64], y: &[f64]) {
        self.model.observe(x, y);
    }
}

/// One detector per course; the learner of its current context acts.
struct Detecting {
    detectors: Vec<Detector<LinearGaussian>>,
    log: Vec<Watch>,
}

impl Chooser for Detecting {
    fn choose(&mut self, e: usize, on: usize, t: u64) -> usize {
        let (w, current) = (&mut self.log[e], self.detectors[e].current());
        if on >= 2 && w.ashore.is_none() {
            w.ashore = Some((t, current == 1));
        }
        w.on = on;
        current
    }
    fn seen(&mut self, e: usize, x: &[f64], y: &[f64]) {
        let event = self.detectors[e].observe(x, y).expect("well-sized, finite inputs");
        let w = &mut self.log[e];
        if !matches!(event, Event::Stay) {
            w.switches += 1;
            if self.detectors[e].current() == 1 {
                w.false_alarms += usize::from(w.on == 0);
                w.to_substrate.push(w.steps);
            }
        }
        w.steps += 1;
    }
}

/// What the detector did on one course.
#[derive(Debug, Clone, Default)]
struct Watch {
    /// Steps observed so far.
    steps: u64,
    /// Spheres on the substrate at the start of the current step.
    on: usize,
    /// The first step with most spheres on the substrate, and whether the substrate's context
    /// was current then.
    ashore: Option<(u64, bool)>,
    /// The steps whose observations switched the detector to the substrate.
    to_substrate: Vec<u64>,
    switches: usize,
    false_alarms: usize,
}

impl Watch {
    /// From the first step with most spheres ashore to the switch that made the substrate's
    /// context current then (≤ 0) or the first one after; `None` if there was neither.
    fn delay(&self) -> Option<i64> {
        let (a, already) = self.ashore?;
        let s = if already {
            self.to_substrate.iter().rev().find(|&&s| s < a)
        } else {
            self.to_substrate.iter().find(|&&s| s >= a)
        };
        s.map(|&s| s as i64 - a as i64)
    }
}

/// How a batch of courses went: the step each was reached at, if it was, and how many times the
/// acting learner changed, over all of them.
struct Driven {
    reached: Vec<Option<u64>>,
    handovers: usize,
}

/// Drives every robot of `env` through one course from a reset, the learners chosen and the
/// steps watched by `who`.
fn drive(env: &mut TargetEnv, learners: &Pair, who: &mut impl Chooser) -> Driven {
    let (n, od, k) = (env.num_envs(), env.obs_dim(), env.act_dim());
    let dt = env.params().dt();
    let mut obs = vec![0.0; n * od];
    env.reset(&mut obs);
    let mut reached = vec![None; n];
    let (mut acting, mut handovers) = (vec![None; n], 0usize);
    let mut open = vec![true; n];
    let mut batch = StepBatch::new(n, od);
    let mut actions = vec![0.0f32; n * k];
    for t in 0..env.task().max_steps {
        let means = [learners[0].mean_action(&obs, n), learners[1].mean_action(&obs, n)];
        let before: Vec<Linkage> = (0..n).map(|e| env.robot(e).clone()).collect();
        for e in (0..n).filter(|&e| open[e]) {
            let on = env.shore(e).map_or(0, |r| before[e].positions().iter().filter(|x| r.contains(**x)).count());
            let a = who.choose(e, on, t);
            handovers += usize::from(acting[e].is_some_and(|b| b != a));
            acting[e] = Some(a);
            actions[e * k..(e + 1) * k].copy_from_slice(&means[a][e * k..(e + 1) * k]);
        }
        env.step(&actions, &mut batch);
        for e in 0..n {
            if !open[e] {
                continue;
            }
            let ended = batch.terminated[e] || batch.truncated[e];
            let after = if ended { &env.finished(e).expect("an episode just ended").robot } else { env.robot(e) };
            let (x, y) = sees(&before[e], after, &actions[e * k..(e + 1) * k], dt);
            who.seen(e, &x, &y);
            if ended {
                open[e] = false;
                reached[e] = batch.terminated[e].then_some(t + 1);
            }
        }
        obs.copy_from_slice(&batch.obs);
        if !open.iter().any(|o| *o) {
            break;
        }
    }
    Driven { reached, handovers }
}

/// What the detector sees of a step from `a` to `b` under `action`: the shape and the clipped
/// rates, and the centroid's velocity in `a`'s body frame with the turning rate.
fn sees(a: &Linkage, b: &Linkage, action: &[f32], dt: f64) -> ([f64; 6], [f64; 3]) {
    let (ca, cb) = (a.centroid(), b.centroid());
    let (s, c) = a.heading.sin_cos();
    let (dx, dy) = (cb[0] - ca[0], cb[1] - ca[1]);
    let turn = (b.heading - a.heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let r = |i: usize| f64::from(action[i]).clamp(-1.0, 1.0);
    (
        [a.lengths()[0], a.lengths()[1], a.joints()[0], r(0), r(1), r(2)],
        [(c * dx + s * dy) / dt, (-s * dx + c * dy) / dt, turn / dt],
    )
}
