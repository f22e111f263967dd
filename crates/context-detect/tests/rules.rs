//! The detector's rules one by one, its likelihood against statrs, and an end-to-end run on
//! piecewise linear-Gaussian streams.

use approx::assert_abs_diff_eq;
use context_detect::{
    DetectError, Detector, DetectorParams, Event, Features, FixedGaussian, LinearGaussian, LinearParams, PartialModel,
};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use statrs::distribution::{Continuous, Normal};

fn exact(threshold: f64) -> DetectorParams {
    DetectorParams { threshold, density_floor: None, variance_epsilon: 0.0, ..DetectorParams::mbcd() }
}

/// ℓ_k is the log of the diagonal Gaussian density (statrs), and with the floor it is
/// log(p + 1e-8) — equal to ln(1e-8) far in the tails instead of −∞.
#[test]
fn log_likelihood_is_the_diagonal_gaussian_density() {
    let (mu, var) = (vec![0.3, -1.0], vec![0.5, 2.0]);
    let y = [0.9, 0.2];
    let m = FixedGaussian::new(1, mu.clone(), var.clone()).unwrap();
    let mut det = Detector::new(exact(1e9).check().unwrap(), m.clone()).unwrap();
    det.observe(&[0.0], &y).unwrap();
    let closed: f64 = (0..2).map(|j| Normal::new(mu[j], var[j].sqrt()).unwrap().ln_pdf(y[j])).sum();
    assert_abs_diff_eq!(det.statistics().log_lik[0], closed, epsilon = 1e-12);

    let floored = DetectorParams { threshold: 1e9, variance_epsilon: 0.0, ..DetectorParams::mbcd() };
    let mut det = Detector::new(floored.check().unwrap(), m).unwrap();
    det.observe(&[0.0], &y).unwrap();
    let p: f64 = (0..2).map(|j| Normal::new(mu[j], var[j].sqrt()).unwrap().pdf(y[j])).product();
    assert_abs_diff_eq!(det.statistics().log_lik[0], (p + 1e-8).ln(), epsilon = 1e-12);
    det.observe(&[0.0], &[1e6, 1e6]).unwrap(); // density underflows to 0
    assert_abs_diff_eq!(det.statistics().log_lik[0], 1e-8f64.ln(), epsilon = 1e-12);
}

/// Only the configured target dimensions enter the likelihood.
#[test]
fn likelihood_uses_only_the_selected_dimensions() {
    let m = FixedGaussian::new(1, vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
    let params = DetectorParams { likelihood_on: Some(vec![1]), ..exact(1e9) };
    let mut det = Detector::new(params.check().unwrap(), m).unwrap();
    det.observe(&[0.0], &[1e3, 0.5]).unwrap();
    let closed = Normal::new(0.0, 1.0).unwrap().ln_pdf(0.5);
    assert_abs_diff_eq!(det.statistics().log_lik[0], closed, epsilon = 1e-12);
    let bad = DetectorParams { likelihood_on: Some(vec![2]), ..exact(1e9) };
    assert!(matches!(
        Detector::new(bad.check().unwrap(), FixedGaussian::new(1, vec![0.0; 2], vec![1.0; 2]).unwrap()),
        Err(DetectError::InvalidParam { field: context_detect::DetectParam::LikelihoodOn, .. })
    ));
}

/// Gate closed (too few samples) → statistics frozen, not reset; once open they move again.
#[test]
fn closed_gate_freezes_statistics() {
    let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    let params = DetectorParams { min_samples: 50, threshold: 1e9, ..DetectorParams::mbcd() };
    let mut det = Detector::new(params.check().unwrap(), proto).unwrap();
    // The gate needs n_c > 50 before an observation: the first 51 find it closed.
    for t in 0..51 {
        det.observe(&[t as f64 / 50.0], &[t as f64 / 50.0]).unwrap();
        assert!(!det.statistics().gate_open);
        assert_eq!(det.statistics().w_new, 0.0);
    }
    det.observe(&[0.5], &[7.0]).unwrap(); // the gate is open now: a surprising target moves W_new
    let s = det.statistics();
    assert!(s.gate_open);
    assert!(s.w_new > 0.0);
}

/// σ_max closes the gate on a model that is not yet sure of its mean.
#[test]
fn epistemic_uncertainty_closes_the_gate() {
    let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    let params = DetectorParams { min_samples: 0, sigma_max: 1e-9, threshold: 1e9, ..DetectorParams::mbcd() };
    let mut det = Detector::new(params.check().unwrap(), proto).unwrap();
    for t in 0..100 {
        det.observe(&[t as f64], &[1.0]).unwrap();
        assert!(!det.statistics().gate_open);
    }
}

/// On a switch every W is reset, the triggering transition trains the new context, and the
/// old context's model forgets its last `forget_on_switch` transitions.
#[test]
fn switch_resets_statistics_and_assigns_the_trigger() {
    let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    let params = DetectorParams { min_samples: 100, threshold: 30.0, forget_on_switch: 7, ..DetectorParams::mbcd() };
    let mut det = Detector::new(params.check().unwrap(), proto).unwrap();
    let mut t = 0;
    loop {
        let x = (t % 20) as f64 / 10.0 - 1.0;
        let y = if t < 300 { x } else { 5.0 - x };
        let e = det.observe(&[x], &[y]).unwrap();
        t += 1;
        if e != Event::Stay {
            // W_new was zero up to the last transition of the old world: Page's estimate of
            // the change point is exact here.
            assert_eq!(e, Event::Created { from: 0, id: 1, change_at: 300 });
            break;
        }
        assert!(t < 400, "no detection");
    }
    let detected_after = t - 300;
    assert!(detected_after <= 7, "more steps after the change than the forget window");
    // Context 0 saw t − 1 transitions before the trigger, then forgot the last 7 of them.
    assert_eq!(det.model(0).samples(), (t - 1 - 7) as u64);
    assert_eq!(det.model(1).samples(), 1, "the trigger belongs to the new context");
    let s = det.statistics();
    assert!(s.w.iter().all(|w| *w == 0.0) && s.w_new == 0.0);
    assert_eq!(det.current(), 1);
}

/// A tie between a known context and the new-context hypothesis goes to the new context.
#[test]
fn ties_go_to_the_new_context() {
    // Current N(0,1); known N(2,1). With κ = 2 and y = 2: ℓ_known = −½ log 2π and
    // ℓ_new = −½(log 2π + 4) ... not a tie; build one: known model with variance e^{-4}·…
    // Simpler: make the known context identical to the new hypothesis at y by choosing
    // its variance so both densities coincide at every step.
    let kappa = 2.0f64;
    // ℓ_new = −½(log 2π + log 1 + κ²); a known N(μ, 1) at y = μ + κ gives the same value.
    let cur = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let known = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let params = DetectorParams { kappa, threshold: 5.0, ..exact(5.0) };
    let mut det = Detector::with_models(params.check().unwrap(), cur.clone(), vec![cur, known]).unwrap();
    let mut e = Event::Stay;
    // y = κ + 1 = 3: ℓ_known = ℓ_c, so W_known stays 0; W_new grows by ½(9 − 4) = 2.5.
    for _ in 0..3 {
        e = det.observe(&[0.0], &[3.0]).unwrap();
    }
    assert!(matches!(e, Event::Created { from: 0, id: 2, .. }), "{e:?}");
    // Now an exact tie: two identical known alternatives and the new one can't win (κ huge).
    let a = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let b = FixedGaussian::new(1, vec![3.0], vec![1.0]).unwrap();
    let params = DetectorParams { kappa: 1e3, threshold: 5.0, ..exact(5.0) };
    let mut det = Detector::with_models(params.check().unwrap(), a.clone(), vec![a, b.clone(), b]).unwrap();
    let mut e = Event::Stay;
    while e == Event::Stay {
        e = det.observe(&[0.0], &[3.0]).unwrap();
    }
    assert!(matches!(e, Event::Switched { from: 0, to: 1, .. }), "between equal known contexts the first wins: {e:?}");
}

/// The new-context hypothesis itself, tied with a known context, wins the tie.
#[test]
fn exact_tie_with_new_context_creates() {
    // Known context: N(0, σ²) with ℓ_known(y) = ℓ_new for every y would need a flat density;
    // instead feed y where both increments are equal: ℓ_known − ℓ_c = ℓ_new − ℓ_c.
    // Current N(0,1), known N(μ,1): ℓ_known − ℓ_c = μ y − μ²/2; ℓ_new − ℓ_c = (y² − κ²)/2.
    // With μ = 4, κ = 2 and y = 4 ± … take y = 4: 16 − 8 = 8 and (16 − 4)/2 = 6 — choose κ so
    // they are equal: (16 − κ²)/2 = 8 ⇒ κ = 0 … use μ = 2, y = 3: 6 − 2 = 4, (9 − κ²)/2 = 4 ⇒ κ = 1.
    let cur = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let known = FixedGaussian::new(1, vec![2.0], vec![1.0]).unwrap();
    let params = DetectorParams { kappa: 1.0, ..exact(10.0) };
    let mut det = Detector::with_models(params.check().unwrap(), cur.clone(), vec![cur, known]).unwrap();
    let mut e = Event::Stay;
    for _ in 0..3 {
        e = det.observe(&[0.0], &[3.0]).unwrap();
        let s = det.statistics();
        assert_abs_diff_eq!(s.w[1], s.w_new, epsilon = 0.0);
    }
    assert_eq!(e, Event::Created { from: 0, id: 2, change_at: 0 });
}

/// Bad input is an error value naming the problem.
#[test]
fn bad_observations_are_errors() {
    let mut det =
        Detector::new(DetectorParams::mbcd().check().unwrap(), FixedGaussian::new(2, vec![0.0], vec![1.0]).unwrap())
            .unwrap();
    assert_eq!(det.observe(&[0.0], &[0.0]), Err(DetectError::Dimension { what: "input", expected: 2, got: 1 }));
    assert!(matches!(
        det.observe(&[0.0, f64::NAN], &[0.0]),
        Err(DetectError::NonFinite { what: "input", index: 1, .. })
    ));
    assert!(matches!(
        DetectorParams { threshold: 0.0, ..DetectorParams::mbcd() }.check(),
        Err(DetectError::InvalidParam { field: context_detect::DetectParam::Threshold, .. })
    ));
}

/// End to end on linear-Gaussian streams A, B, A, B, C (2 inputs, 1 target, noise 0.2):
/// exactly three contexts, every change detected, A and B re-identified, no alarm inside a
/// stationary segment, and delays close to CUSUM theory (floor off, so each step counts its
/// full log-likelihood ratio): h / KL for a known context, h / (KL − ½(κ² − 1)) for a new one
/// (the drift of W_new). Delays run up to ≈ 1.5× the prediction because, as in the original
/// algorithm, the current model keeps training on the transitions after the change while they
/// are being detected, which inflates its variance and slows its own rejection.
#[test]
fn piecewise_streams_are_segmented_and_recurring_contexts_reidentified() {
    let coeffs: [[f64; 3]; 3] = [[0.0, 0.5, -0.3], [0.4, 0.3, 0.2], [-0.3, -0.4, 0.1]];
    let sigma = 0.2;
    let schedule = [0usize, 1, 0, 1, 2];
    let seg = 3000;
    let proto = LinearGaussian::new(2, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    let params = DetectorParams { min_samples: 1000, threshold: 100.0, density_floor: None, ..DetectorParams::mbcd() };
    let mut det = Detector::new(params.clone().check().unwrap(), proto).unwrap();
    let mut rng = Pcg64::seed_from_u64(11);
    let mut events = vec![];
    let mut kl_sum = vec![0.0; schedule.len()];
    for (s, &ctx) in schedule.iter().enumerate() {
        for t in 0..seg {
            let x = [rand::RngExt::random_range(&mut rng, -1.0..1.0), rand::RngExt::random_range(&mut rng, -1.0..1.0)];
            let mean = |c: usize| coeffs[c][0] + coeffs[c][1] * x[0] + coeffs[c][2] * x[1];
            let z: f64 = StandardNormal.sample(&mut rng);
            let y = mean(ctx) + sigma * z;
            if s > 0 {
                let prev = schedule[s - 1];
                kl_sum[s] += (mean(ctx) - mean(prev)).powi(2) / (2.0 * sigma * sigma);
            }
            let e = det.observe(&x, &[y]).unwrap();
            if e != Event::Stay {
                events.push((s, t, e));
            }
        }
    }
    println!("{events:?}");
    assert_eq!(det.n_contexts(), 3);
    assert_eq!(events.len(), 4, "one detection per change, none inside a segment");
    let expect = [(0, 1, true), (1, 0, false), (0, 1, false), (1, 2, true)];
    for (i, (s, t, e)) in events.iter().enumerate() {
        assert_eq!(*s, i + 1, "detected in the segment after change {}", i + 1);
        let (from, to, created, change_at) = match *e {
            Event::Created { from, id, change_at } => (from, id, true, change_at),
            Event::Switched { from, to, change_at } => (from, to, false, change_at),
            Event::Stay => unreachable!(),
        };
        assert_eq!((from, to, created), expect[i]);
        // The change-point estimate lands within a few steps of the true change.
        let true_change = (s * seg) as i64;
        assert!((change_at as i64 - true_change).abs() <= 10, "change {} estimated at {change_at}", true_change);
        let kl = kl_sum[*s] / seg as f64;
        let drift = if matches!(e, Event::Created { .. }) { kl - 0.5 * (params.kappa.powi(2) - 1.0) } else { kl };
        let predicted = params.threshold / drift;
        println!("change {}: delay {} steps, predicted {predicted:.1} (KL {kl:.2})", i + 1, t + 1);
        assert!((t + 1) as f64 <= 1.6 * predicted + 5.0 && (t + 1) as f64 >= 0.6 * predicted);
    }
}

/// A stream without inputs (each context's model a Gaussian of the bivariate target,
/// [`LinearGaussian::gaussian`]): regimes A, B, A, B, C differing in the mean of one target (B:
/// 5 σ) or in the spread of the other (C: 5×) — every change is detected once, within 60 steps,
/// A and B are re-identified when they recur, C opens a third context, and no alarm fires inside
/// a segment. (With B's shift at 2.7 σ this stream's A → B changes went undetected: `ℓ_new`
/// sits κ = 2 standard deviations away in *every* dimension, so one shifted target of two
/// barely beats it.)
#[test]
fn an_input_free_stream_is_segmented_by_mean_and_by_variance() {
    // (mean of y₁, sd of y₁, mean of y₂, sd of y₂) per regime.
    let regimes = [[0.0, 0.3, 1.0, 0.3], [1.5, 0.3, 1.0, 0.3], [0.0, 0.3, 1.0, 1.5]];
    let schedule = [0usize, 1, 0, 1, 2];
    let seg = 2000;
    let proto = LinearGaussian::gaussian(2, LinearParams::default().check().unwrap()).unwrap();
    let params = DetectorParams { min_samples: 500, threshold: 50.0, ..DetectorParams::mbcd() };
    let mut det = Detector::new(params.check().unwrap(), proto).unwrap();
    let mut rng = Pcg64::seed_from_u64(5);
    let mut events = vec![];
    for (s, &r) in schedule.iter().enumerate() {
        for t in 0..seg {
            let z: [f64; 2] = [StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng)];
            let g = regimes[r];
            let y = [g[0] + g[1] * z[0], g[2] + g[3] * z[1]];
            let e = det.observe(&[], &y).unwrap();
            if e != Event::Stay {
                events.push((s, t, e, det.current()));
            }
        }
    }
    assert_eq!(det.n_contexts(), 3, "{events:?}");
    assert_eq!(events.len(), 4, "one detection per change: {events:?}");
    for (i, &(s, t, _, current)) in events.iter().enumerate() {
        assert_eq!(s, i + 1, "{events:?}");
        assert!(t < 60, "change {} detected {t} steps late", i + 1);
        assert_eq!(current, schedule[s], "regime {} is context {}: {events:?}", schedule[s], schedule[s]);
    }
}

/// A Gaussian of one target, its mean's prior flat enough for any level.
fn flat_gaussian() -> LinearGaussian {
    let prior = LinearParams { prior_precision: context_detect::GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
    LinearGaussian::gaussian(1, prior.check().unwrap()).unwrap()
}

/// `n` points of N(0, 0.1²), at level 5 where `away(t)`, seeded.
fn levels(seed: u64, n: usize, away: impl Fn(usize) -> bool) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|t| {
            let z: f64 = StandardNormal.sample(&mut rng);
            (if away(t) { 5.0 } else { 0.0 }) + 0.1 * z
        })
        .collect()
}

/// `recognise_while_untrusted`: a context opened at a passing disturbance hands back to the
/// trusted context within `≈ 2h / (d (κ² − 1))` steps of the stream being that context's again,
/// where MBCD's closed gate holds it until the young context has `min_samples` samples. The
/// rule never fires while the current context is trusted, and with it off the events are MBCD's.
#[test]
fn a_young_context_hands_back_to_a_known_one() {
    let proto = flat_gaussian();
    // 400 points of N(0, 0.1²), a 60-point disturbance at level 5, then N(0, 0.1²) again.
    let ys = levels(3, 1000, |t| (400..460).contains(&t));
    let base = DetectorParams { threshold: 20.0, min_samples: 200, sigma_max: f64::INFINITY, ..DetectorParams::mbcd() };
    let run = |params: &DetectorParams| {
        let mut det = Detector::new(params.clone().check().unwrap(), proto.clone()).unwrap();
        let events: Vec<(usize, Event)> = ys
            .iter()
            .enumerate()
            .filter_map(|(t, &y)| match det.observe(&[], &[y]).unwrap() {
                Event::Stay => None,
                e => Some((t, e)),
            })
            .collect();
        events
    };
    let mbcd = run(&base);
    let with = run(&DetectorParams { recognise_while_untrusted: true, ..base.clone() });
    // Both open context 1 a few steps into the disturbance.
    assert!(matches!(mbcd[0], (t, Event::Created { id: 1, .. }) if (400..410).contains(&t)), "{mbcd:?}");
    assert_eq!(with[0], mbcd[0], "the same creation: the rule does not act while the current model is trusted");
    // MBCD: nothing before context 1 has its 200 samples.
    let (created, _) = mbcd[0];
    assert!(mbcd[1..].iter().all(|&(t, _)| t > created + 200), "{mbcd:?}");
    // With the rule: back to context 0 right after the disturbance. Under N(0, 0.1²) the
    // increment of W_0 averages ½ (κ² − 1) = 1.5 nats: h / 1.5 ≈ 14 steps, and W_0 falls to zero
    // during the disturbance, so the estimated change point is its end.
    let (t, e) = with[1];
    assert!(matches!(e, Event::Switched { from: 1, to: 0, change_at: 460 }), "{e:?}");
    assert!((460..460 + 30).contains(&t), "handed back at {t}");
    assert_eq!(with.len(), 2, "no false alarm after it: {with:?}");
    // A serialised state does not mention the rule when it is off (saved detectors unchanged).
    let json = serde_json::to_string(&base).unwrap();
    assert!(!json.contains("recognise"), "{json}");
}

/// `reuse_untrusted`: a stream alternating between a known context and something new. With
/// recognition alone every return of the new thing opens another context; with reuse the young
/// context takes every alarm of `W_new` until it is trusted: one unknown world at a time.
#[test]
fn one_unknown_world_at_a_time() {
    let proto = flat_gaussian();
    // 400 points of N(0, 0.1²), then four times 60 at level 5 and 100 at level 0.
    let ys = levels(5, 1040, |t| t >= 400 && (t - 400) % 160 < 60);
    let base = DetectorParams {
        threshold: 20.0,
        min_samples: 200,
        sigma_max: f64::INFINITY,
        recognise_while_untrusted: true,
        ..DetectorParams::mbcd()
    };
    let contexts = |params: &DetectorParams| {
        let mut det = Detector::new(params.clone().check().unwrap(), proto.clone()).unwrap();
        let mut visits = vec![];
        for &y in &ys {
            if det.observe(&[], &[y]).unwrap() != Event::Stay {
                visits.push(det.current());
            }
        }
        (det.n_contexts(), visits)
    };
    let (n, visits) = contexts(&base);
    assert_eq!(n, 5, "a context per excursion: {visits:?}");
    let (n, visits) = contexts(&DetectorParams { reuse_untrusted: true, ..base });
    assert_eq!(n, 2, "{visits:?}");
    assert_eq!(visits, [1, 0, 1, 0, 1, 0, 1, 0], "every excursion to the same young context, and back");
}
