//! The defaults on streams one knows nothing about: scale-free, short segments, recurring phases,
//! a young model that must not absorb the change it should detect, and a real annotated series.

mod common;

use common::{events, gaussian};

use context_detect::{Detector, DetectorParams, Event, LinearGaussian, LinearState};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

/// Segments of `len` points alternating between the levels, N(level, sd²).
fn alternating(levels: &[f64], len: usize, segments: usize, sd: f64, seed: u64) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..segments * len)
        .map(|t| {
            let z: f64 = StandardNormal.sample(&mut rng);
            levels[(t / len) % levels.len()] + sd * z
        })
        .collect()
}

fn context_after(e: &Event) -> usize {
    match *e {
        Event::Switched { to, .. } => to,
        Event::Created { id, .. } => id,
        Event::Stay => unreachable!(),
    }
}

/// With `standardise` the likelihoods are measured in units of the stream's own standard
/// deviation, so multiplying the stream by any constant and shifting it leaves every event
/// unchanged (with the models' mean prior flat, GAUSSIAN_PRIOR_PRECISION); MBCD's absolute ε = 10⁻⁶ and floor 10⁻⁸ make its events depend on the units.
#[test]
fn defaults_are_scale_free() {
    let base = alternating(&[0.0, 2.5], 60, 6, 0.5, 1);
    let reference = events(&DetectorParams::default(), &base);
    assert_eq!(reference.len(), 5, "{reference:?}");
    // (The models' own variance floor, 1e-8 in absolute units, sets the smallest scale.)
    for (scale, shift) in [(1e-3, 0.0), (1e-2, 3.0), (7.0, -20.0), (1e5, 1e6)] {
        let ys: Vec<f64> = base.iter().map(|y| shift + scale * y).collect();
        assert_eq!(events(&DetectorParams::default(), &ys), reference, "scale {scale}, shift {shift}");
    }
    let short_gate = DetectorParams { min_samples: 10, threshold: 18.8, ..DetectorParams::mbcd() };
    let tiny: Vec<f64> = base.iter().map(|y| 1e-3 * y).collect();
    assert_ne!(events(&short_gate, &tiny), events(&short_gate, &base), "MBCD's units are absolute");
}

/// A, B, A, B, A, B of 30 points each (a 5 σ shift): every change found within 6 points, and
/// the phases recognised when they recur — contexts 1, 0, 1, 0, 1, never a third. With MBCD's
/// rule (forget the last 100 transitions on a switch) the old context's model is emptied at
/// every switch — a segment of 30 is all it had — so no phase is ever recognised.
#[test]
fn recurring_phases_of_short_segments_are_recognised() {
    let ys = alternating(&[0.0, 5.0], 30, 6, 1.0, 2);
    let found = events(&DetectorParams::default(), &ys);
    let contexts: Vec<usize> = found.iter().map(|(_, e)| context_after(e)).collect();
    assert_eq!(contexts, [1, 0, 1, 0, 1], "{found:?}");
    for (k, (t, _)) in found.iter().enumerate() {
        assert!((30 * (k + 1)..30 * (k + 1) + 6).contains(t), "{found:?}");
    }
    let fixed = DetectorParams { forget_after_change: false, forget_on_switch: 100, ..DetectorParams::default() };
    let found = events(&fixed, &ys);
    assert!(found.iter().all(|(_, e)| matches!(e, Event::Created { .. })), "{found:?}");
}

/// A model that has seen 40 points of N(0, 1) meets a 3 σ shift. Held back, the post-change
/// points cannot move its mean or inflate its variance, so the evidence grows by about
/// ½(3² + 1 − κ²) = 3 nats a step. Learned at once (MBCD's rule), five points move the mean by 0.3
/// and double the variance: the shift shrinks toward √3 σ and the statistic stalls. Over 200
/// seeded streams, the change found within 20 points: held ≥ 90 %, and at least 30 streams more
/// than learned at once.
#[test]
fn a_young_model_does_not_absorb_the_change() {
    let at_once = DetectorParams { hold_while_suspect: false, ..DetectorParams::default() };
    let (mut held_found, mut at_once_found) = (0, 0);
    for seed in 0..200 {
        let mut ys = alternating(&[0.0], 40, 1, 1.0, seed);
        ys.extend(alternating(&[3.0], 20, 1, 1.0, seed + 1000));
        let found = |p: &DetectorParams| events(p, &ys).iter().any(|(t, _)| (40..60).contains(t));
        held_found += usize::from(found(&DetectorParams::default()));
        at_once_found += usize::from(found(&at_once));
    }
    println!("3 σ shift after 40 points, found within 20: held {held_found}/200, learned at once {at_once_found}/200");
    assert!(held_found >= 180, "{held_found}");
    assert!(at_once_found + 30 <= held_found, "{at_once_found} vs {held_found}");
}

/// The held transitions are part of the state: a detector saved in the middle of a suspect
/// stretch and restored continues bit-identically.
#[test]
fn state_with_held_transitions_round_trips() {
    let ys = alternating(&[0.0, 4.0], 40, 4, 1.0, 5);
    let params = DetectorParams::default().check().unwrap();
    let mut det = Detector::new(params, gaussian()).unwrap();
    let mut cut = 0;
    while cut < ys.len() && (cut < 40 || det.statistics().w_max() == 0.0) {
        det.observe(&[], &[ys[cut]]).unwrap();
        cut += 1;
    }
    assert!(det.statistics().w_max() > 0.0 && cut < 60, "saved while suspect, at {cut}");
    let json = serde_json::to_string(&det.state(LinearGaussian::state)).unwrap();
    let state: context_detect::DetectorState<LinearState> = serde_json::from_str(&json).unwrap();
    let mut back =
        Detector::from_state(state, |s| LinearGaussian::from_state(s, context_detect::Features::Raw)).unwrap();
    for &y in &ys[cut..] {
        assert_eq!(det.observe(&[], &[y]).unwrap(), back.observe(&[], &[y]).unwrap());
        assert_eq!(det.statistics().w_max().to_bits(), back.statistics().w_max().to_bits());
    }
}

/// A real annotated series (tests/data/README.md): a runner's pace in interval training,
/// annotated changes at about 60, 96, 114, 174, 204, 240, 258, 317. With the defaults, every
/// annotated change has an estimated start (`change_at`) within 5 points, and the run and walk
/// phases are recognised when they recur: far fewer contexts than events.
#[test]
fn a_runners_intervals_are_segmented_and_recognised() {
    let text = include_str!("data/run_log_pace.csv");
    let ys: Vec<f64> = text.lines().skip(1).map(|l| l.parse().unwrap()).collect();
    assert_eq!(ys.len(), 376);
    let found = events(&DetectorParams::default(), &ys);
    let starts: Vec<u64> = found
        .iter()
        .map(|(_, e)| match *e {
            Event::Switched { change_at, .. } | Event::Created { change_at, .. } => change_at,
            Event::Stay => unreachable!(),
        })
        .collect();
    for truth in [60u64, 96, 114, 174, 204, 240, 258, 317] {
        assert!(starts.iter().any(|s| s.abs_diff(truth) <= 5), "no start near {truth}: {starts:?}");
    }
    let contexts = 1 + found.iter().filter(|(_, e)| matches!(e, Event::Created { .. })).count();
    let returns = found.iter().filter(|(_, e)| matches!(e, Event::Switched { .. })).count();
    assert!(returns > contexts, "{contexts} contexts, {returns} returns: {found:?}");
}
