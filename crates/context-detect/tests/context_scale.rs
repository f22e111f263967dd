//! `context_scale`: the variance and density floors in units of each context's own spread.
//! Scale-free (a stream multiplied by a constant gives the same events), and a change that is
//! small against another context's spread but large against its own context's is seen.

mod common;

use common::{events, gaussian};

use context_detect::{Detector, DetectorParams, Event, LinearGaussian, LinearState};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

/// The default detector with context-relative floors.
fn relative() -> DetectorParams {
    DetectorParams { context_scale: true, ..DetectorParams::default() }
}

/// Segments of `len` points, segment `i` drawn from N(levels[i], sds[i]²) (both cycled).
fn segments(levels: &[f64], sds: &[f64], len: usize, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n * len)
        .map(|t| {
            let z: f64 = StandardNormal.sample(&mut rng);
            let i = t / len;
            levels[i % levels.len()] + sds[i % sds.len()] * z
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// Multiplying the stream by `c` changes no event, with the spreads of the targets or of
    /// the models' residuals: each context's floors
    /// scale with its own spread, and every likelihood shifts by the same `−log c`. (Down to
    /// `c = 0.1`: below it the narrow contexts' variance, `c² · 0.0025`, nears the Gaussian
    /// model's own variance floor of 10⁻⁸ in absolute units, which no detector setting moves. A
    /// shift is left out: the model's prior on its mean is centred at 0, and an offset of 400 of
    /// the narrow contexts' standard deviations was seen to move an event by one step.)
    #[test]
    fn multiplying_a_stream_changes_no_event(log_c in -1.0f64..5.0, seed in 0u64..1000) {
        let base = segments(&[0.0, 2.5, 0.0, -1.0], &[0.5, 0.5, 0.05, 0.05], 60, 8, seed);
        let c = 10f64.powf(log_c);
        let ys: Vec<f64> = base.iter().map(|y| c * y).collect();
        let by_residuals = DetectorParams { scale_by_residuals: true, variance_epsilon: 1.0, ..relative() };
        for params in [relative(), by_residuals] {
            prop_assert_eq!(events(&params, &ys), events(&params, &base));
        }
    }
}

/// A wide context (σ = 1) and a narrow one (σ = 10⁻⁴), then in the narrow one a shift of ten of
/// its own standard deviations. With the floor a fraction of the stream's spread (`standardise`,
/// the default: ε s² ≈ 5·10⁻⁷ against the narrow context's σ² = 10⁻⁸) the shift is below the
/// floor and never seen; with `context_scale` it opens a context within 20 steps (13 here).
#[test]
fn a_change_small_against_another_context_is_seen_in_its_own() {
    let mut ys = segments(&[0.0, 5.0], &[1.0, 1e-4], 200, 4, 3);
    let at = ys.len();
    ys.extend(segments(&[5.0 + 1e-3], &[1e-4], 200, 1, 4));
    let after = |params: &DetectorParams| events(params, &ys).into_iter().filter(|(t, _)| *t >= at).collect::<Vec<_>>();
    let stream_units = after(&DetectorParams::default());
    assert!(stream_units.is_empty(), "{stream_units:?}");
    let own_units = after(&relative());
    let (t, event) = own_units.first().expect("the shift is detected");
    println!("a 10 σ shift in the narrow context: found {} steps after it: {event:?}", t - at);
    assert!(*t < at + 20 && matches!(event, Event::Created { .. }), "{own_units:?}");
    // Before it, both find the switches between the two contexts.
    let before = |params: &DetectorParams| events(params, &ys).into_iter().filter(|(t, _)| *t < at).count();
    assert_eq!((before(&DetectorParams::default()), before(&relative())), (3, 3));
}

/// A state saved with per-context moments restores and continues bit for bit; a state of a
/// detector without them restores into one with `context_scale` with fresh moments.
#[test]
fn per_context_moments_are_state() {
    let ys = segments(&[0.0, 4.0], &[1.0, 0.1], 40, 4, 5);
    let mut det = Detector::new(relative().check().unwrap(), gaussian()).unwrap();
    for y in &ys[..100] {
        det.observe(&[], &[*y]).unwrap();
    }
    let json = serde_json::to_string(&det.state(LinearGaussian::state)).unwrap();
    assert!(json.contains("context_scales"));
    let state: context_detect::DetectorState<LinearState> = serde_json::from_str(&json).unwrap();
    let mut back =
        Detector::from_state(state, |s| LinearGaussian::from_state(s, context_detect::Features::Raw)).unwrap();
    for y in &ys[100..] {
        assert_eq!(det.observe(&[], &[*y]).unwrap(), back.observe(&[], &[*y]).unwrap());
    }
    let plain = Detector::new(DetectorParams::default().check().unwrap(), gaussian()).unwrap();
    let json = serde_json::to_string(&plain.state(LinearGaussian::state)).unwrap();
    assert!(!json.contains("context_scales"), "no per-context moments written without the option");
}

/// Turned on in a running detector (a study retuning trained agents), the per-context moments
/// are learned from then on: the narrow context's 10 σ shift is found, as in a detector that had
/// it from the start.
#[test]
fn turned_on_in_a_running_detector_it_learns_the_moments_from_then_on() {
    let mut ys = segments(&[0.0, 5.0], &[1.0, 1e-4], 200, 4, 3);
    let at = ys.len();
    ys.extend(segments(&[5.0 + 1e-3], &[1e-4], 200, 1, 4));
    let mut det = Detector::new(DetectorParams::default().check().unwrap(), gaussian()).unwrap();
    for y in &ys[..at - 100] {
        det.observe(&[], &[*y]).unwrap();
    }
    det.set_params(relative().check().unwrap()).unwrap();
    let found = ys[at - 100..]
        .iter()
        .enumerate()
        .map(|(i, y)| (at - 100 + i, det.observe(&[], &[*y]).unwrap()))
        .find(|(_, e)| *e != Event::Stay);
    let (t, event) = found.expect("the shift is found");
    assert!(t >= at && t < at + 20 && matches!(event, Event::Created { .. }), "{t}: {event:?}");
}

/// Why a floor in each context's units fragments a stream of a wide and a narrow context: the
/// new-context density `ℓ_new` is the current model's `κ` standard deviations off, so from a
/// narrow context a return to a known wide one — whose exact model scores
/// `−½ log(2π σ_wide²) − ½` — loses to `ℓ_new` once `log(σ_wide²/σ_narrow²) > κ² − 1`, and opens a
/// context — with `standardise`'s floor too (10⁻⁶ of the stream's variance is still far below the
/// wide context's). An absolute floor as wide as the wide context (as `ε` = 10⁻⁶ is for the
/// robot's fluid and substrate alike, both models' spreads being below it) makes the two
/// comparable, and the return is recognised.
#[test]
fn from_a_narrow_context_a_return_to_a_wide_one_opens_a_context() {
    let ys = segments(&[0.0, 5.0], &[1.0, 1e-4], 200, 4, 3);
    let kinds = |params: &DetectorParams| -> Vec<&'static str> {
        events(params, &ys)
            .iter()
            .map(|(_, e)| if matches!(e, Event::Created { .. }) { "created" } else { "switched" })
            .collect()
    };
    // log(σ_wide² / σ_narrow²) = log 10⁸ ≈ 18.4 ≫ κ² − 1 = 3.
    assert_eq!(kinds(&relative()), ["created", "created", "switched"]);
    assert_eq!(kinds(&DetectorParams::default()), ["created", "created", "switched"]);
    // An absolute floor as wide as the wide context lifts the narrow one to it: recognised.
    let absolute = DetectorParams { standardise: false, variance_epsilon: 1.0, ..DetectorParams::default() };
    assert_eq!(kinds(&absolute), ["created", "switched", "switched"]);
}
