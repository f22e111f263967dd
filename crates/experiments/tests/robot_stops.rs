//! A robot that stops must be seen to stop (issue 46): a robot that has kept one stroke in one
//! medium long enough for its context's model to be trusted suddenly moves at 0 % or 9 % of its
//! displacement rate while its arms keep moving — stuck, for whatever cause — and the detector
//! must open a context within 200 steps, in the fluid and on the substrate.
//!
//! The detector is the paper's (`DetectorParams::mbcd()`: h = 100, κ = 2, gate at 5000 samples)
//! with the physics-informed partial model (`kinematic2`, exact enough that its spread is the
//! model's, not the data's). With the floors in each context's own units (`context_scale`) the
//! stop is seen in both media. With the paper's absolute floor `ε` = 10⁻⁶, σ ≥ 10⁻³ in the
//! reward's units, larger than the whole swimming reward per step: in the fluid the stop is
//! never seen (docs/context-detection.md, *Scales*), which the last assertion records.

use context_detect::{Detector, DetectorParams, Event, PartialModel};
use experiments::config::ExperimentConfig;
use experiments::world::models::{AnyModel, PartialModelKind};
use experiments::world::{MediumDef, MediumIx, RobotEnv, Schedule};
use microbot_physics::RobotValidParams;
use microbot_rl::{StepBatch, VecEnv};

const STROKE_STEPS: usize = 6000;
const STUCK_STEPS: usize = 300;
/// What is left of the displacement once stuck: nothing, and just under a tenth.
const STUCK_SHARES: [f64; 2] = [0.0, 0.09];

/// The four-phase stroke of the three-sphere swimmer: shorten arm 1, then arm 2, lengthen arm 1,
/// then arm 2, each until it is within 2 % of its bound.
struct Stroke {
    phase: usize,
}

impl Stroke {
    fn rates(&mut self, arms: &[f32], lo: f64, hi: f64) -> [f32; 2] {
        let margin = 0.02 * (hi - lo);
        let (arm, sign) = [(0, -1.0), (1, -1.0), (0, 1.0), (1, 1.0)][self.phase];
        let l = arms[arm] as f64;
        if (sign < 0.0 && l <= lo + margin) || (sign > 0.0 && l >= hi - margin) {
            self.phase = (self.phase + 1) % 4;
            return self.rates(arms, lo, hi);
        }
        let mut r = [0.0; 2];
        r[arm] = sign as f32;
        r
    }
}

/// The robot's transitions `(x, r)` in `medium`: `STROKE_STEPS + STUCK_STEPS` of the stroke, and
/// the mean reward per step of the first `STROKE_STEPS`.
fn stream(medium: MediumIx) -> (Vec<([f64; 4], f64)>, f64) {
    let params = RobotValidParams::default();
    let media = MediumDef::paper(3);
    let mut env = RobotEnv::new(params, &media, 2, 1, 100, Schedule::Fixed { medium }, 11).unwrap();
    let mut obs = vec![0.0_f32; 2];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, 2);
    let mut stroke = Stroke { phase: 0 };
    let mut steps = Vec::with_capacity(STROKE_STEPS + STUCK_STEPS);
    for _ in 0..STROKE_STEPS + STUCK_STEPS {
        let a = stroke.rates(&obs, params.arm_min(), params.arm_max());
        env.step(&a, &mut out);
        obs.copy_from_slice(&out.obs);
        let (x, r) = env.model_transition(0);
        steps.push(([x[0], x[1], x[2], x[3]], r));
    }
    let mean = steps[..STROKE_STEPS].iter().map(|s| s.1).sum::<f64>() / STROKE_STEPS as f64;
    (steps, mean)
}

fn model() -> AnyModel {
    let d = ExperimentConfig::default().detection;
    PartialModelKind::Kinematic { degree: 2 }
        .build(2, &d.ensemble.check().unwrap(), &d.linear.check().unwrap(), 1)
        .unwrap()
}

/// The same transitions with the displacement after `STROKE_STEPS` cut to `share` of itself.
fn stuck(steps: &[([f64; 4], f64)], share: f64) -> Vec<([f64; 4], f64)> {
    steps.iter().enumerate().map(|(t, &(x, r))| (x, if t >= STROKE_STEPS { share * r } else { r })).collect()
}

/// The first event of a detector with `params` over `steps`, and its step.
fn first_event(params: DetectorParams, steps: &[([f64; 4], f64)]) -> Option<(usize, Event)> {
    let mut det = Detector::new(params.check().unwrap(), model()).unwrap();
    steps.iter().enumerate().find_map(|(t, (x, r))| match det.observe(x, &[*r]).unwrap() {
        Event::Stay => None,
        e => Some((t, e)),
    })
}

#[test]
fn a_robot_that_stops_is_seen_within_200_steps_with_floors_in_its_context_units() {
    let paper = ExperimentConfig::default().detection.detector;
    assert_eq!(paper, DetectorParams::mbcd(), "the robot's detector is MBCD's");
    let own_units = DetectorParams { context_scale: true, ..paper.clone() };
    for (medium, name) in [(0, "fluid"), (1, "substrate")] {
        let (steps, mean) = stream(medium);
        assert!(mean.abs() > 1e-4, "{name}: the stroke moves the robot ({mean:e} per step)");
        for share in STUCK_SHARES {
            let found = first_event(own_units.clone(), &stuck(&steps, share));
            let Some((t, e)) = found else { panic!("{name}, {share}: the stop is never seen") };
            assert!(
                (STROKE_STEPS..STROKE_STEPS + 200).contains(&t) && matches!(e, Event::Created { .. }),
                "{name}, {share}: a context opened {} steps after the stop ({e:?}); the stroke moved {mean:e} per step",
                t as i64 - STROKE_STEPS as i64
            );
            eprintln!("{name}: {mean:.3e} per step; moving at {share} of it seen {} steps after", t - STROKE_STEPS);
        }
    }
    let (steps, mean) = stream(0);
    assert_eq!(
        first_event(paper, &stuck(&steps, 0.0)),
        None,
        "with ε absolute the fluid's stop ({mean:e} per step) is unseen"
    );
}

/// The partial model is trusted in both media before the stop (its gate opens at 5000 samples):
/// the test measures detection, not a gate that was still shut.
#[test]
fn the_stroke_fills_the_gate_before_the_stop() {
    let mut m = model();
    let (steps, _) = stream(0);
    for (x, r) in &steps[..STROKE_STEPS] {
        m.observe(x, &[*r]);
    }
    assert!(m.samples() >= DetectorParams::mbcd().min_samples);
}
