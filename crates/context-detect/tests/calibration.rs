//! Statistical calibration of the detector against CUSUM theory, by seeded Monte Carlo.

use context_detect::calibration::{detection_delays, run_lengths};
use context_detect::{Detector, DetectorParams, Event, FixedGaussian};
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

/// Two exact models N(0,1) (current) and N(1,1); no floor and no new-context hypothesis
/// (κ huge): the detector is Page's CUSUM on the exact log-likelihood ratio y − ½.
fn classic(h: f64) -> impl Fn() -> Detector<FixedGaussian> {
    move || {
        let params = DetectorParams {
            threshold: h,
            density_floor: None,
            variance_epsilon: 0.0,
            kappa: 1e3,
            ..DetectorParams::mbcd()
        };
        let a = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
        let b = FixedGaussian::new(1, vec![1.0], vec![1.0]).unwrap();
        Detector::with_models(params.check().unwrap(), a.clone(), vec![a, b]).unwrap()
    }
}

fn gaussian(mean: f64) -> impl FnMut(&mut Pcg64, &mut [f64], &mut [f64]) {
    move |rng, _x, y| y[0] = mean + Distribution::<f64>::sample(&StandardNormal, rng)
}

/// ARL₀ of CUSUM N(0,1) → N(1,1) at h = 5 is ≈ 938 (Siegmund) and ≥ e^5 (Lorden). The Monte
/// Carlo tolerance is 4 standard errors plus 3 % for the approximation itself.
#[test]
fn false_alarm_run_length_matches_siegmund_and_lorden() {
    let rl = run_lengths(classic(5.0), gaussian(0.0), 1500, 1_000_000, 2021).unwrap();
    assert_eq!(rl.censored, 0);
    let (mean, se) = (rl.mean(), rl.std_err());
    println!("ARL0 = {mean:.1} ± {se:.1} (Siegmund ≈ 938)");
    assert!(mean >= 5f64.exp(), "Lorden's bound");
    assert!((mean - 938.0).abs() < 4.0 * se + 0.03 * 938.0, "ARL0 = {mean} ± {se}");
}

/// Mean detection delay of the same CUSUM from W = 0 is ≈ 10.3 steps (≈ h / KL = 10 plus
/// overshoot); every detection names the right context.
#[test]
fn detection_delay_matches_cusum_theory() {
    let d = detection_delays(classic(5.0), gaussian(0.0), gaussian(1.0), 0, 4000, 10_000, 7, |e| {
        matches!(e, Event::Switched { from: 0, to: 1, .. })
    })
    .unwrap();
    let (mean, se) = (d.delays.mean(), d.delays.std_err());
    println!("delay = {mean:.2} ± {se:.2} (theory ≈ 10.3)");
    assert_eq!(d.delays.censored, 0);
    assert_eq!(d.correct, 4000);
    assert!((mean - 10.3).abs() < 4.0 * se + 0.03 * 10.3, "delay = {mean} ± {se}");
}

/// Without a change, ℓ_new − ℓ_c has mean −½ d (κ² − 1) with exact models: −1.5 for d = 1,
/// κ = 2, and −3·1.5 for d = 3.
#[test]
fn new_context_statistic_drifts_down_without_change() {
    use rand::SeedableRng;
    for d in [1usize, 3] {
        let params =
            DetectorParams { density_floor: None, variance_epsilon: 0.0, threshold: 1e9, ..DetectorParams::mbcd() };
        let m = FixedGaussian::new(1, vec![0.0; d], vec![0.25; d]).unwrap();
        let mut det = Detector::new(params.check().unwrap(), m).unwrap();
        let mut rng = Pcg64::seed_from_u64(d as u64);
        let n = 20000;
        let mut sum = 0.0;
        let mut y = vec![0.0; d];
        for _ in 0..n {
            for v in &mut y {
                let z: f64 = StandardNormal.sample(&mut rng);
                *v = 0.5 * z;
            }
            det.observe(&[0.0], &y).unwrap();
            let s = det.statistics();
            sum += s.log_lik_new - s.log_lik[0];
        }
        let drift = sum / n as f64;
        let expected = -0.5 * d as f64 * 3.0;
        // Var of the increment is d/2 (½ Σ z², χ²_d): SE = sqrt(d/2 / n).
        let se = (d as f64 / 2.0 / n as f64).sqrt();
        println!("d = {d}: drift {drift:.4} (expected {expected})");
        assert!((drift - expected).abs() < 4.0 * se);
    }
}

/// A mean shift δ below the new-context sensitivity √(κ² − 1) = √3 (in standard deviations)
/// gives W_new a negative drift ½(δ² − 3): the detector never fires on it.
#[test]
fn shift_below_sensitivity_never_fires() {
    let make = || {
        let params = DetectorParams { density_floor: None, variance_epsilon: 0.0, ..DetectorParams::mbcd() };
        Detector::new(params.check().unwrap(), FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap()).unwrap()
    };
    let rl = run_lengths(make, gaussian(1.0), 20, 20_000, 3).unwrap();
    assert_eq!(rl.censored, 20, "fired on a sub-threshold shift: {:?}", rl.lengths);
    // A shift well above it (δ = 3: drift +3 per step) is caught after ≈ h / 3 steps.
    let rl = run_lengths(make, gaussian(3.0), 200, 20_000, 4).unwrap();
    assert_eq!(rl.censored, 0);
    println!("delay at δ = 3: {:.1}", rl.mean());
    assert!((rl.mean() - 100.0 / 3.0).abs() < 5.0);
}

/// A stream that produces a non-finite value is an error of the measurement, not a panic.
#[test]
fn a_non_finite_stream_is_an_error() {
    let nan = |_: &mut rand_pcg::Pcg64, _: &mut [f64], y: &mut [f64]| y[0] = f64::NAN;
    assert!(run_lengths(classic(5.0), nan, 3, 10, 1).is_err());
    assert!(detection_delays(classic(5.0), gaussian(0.0), nan, 5, 3, 10, 1, |_| true).is_err());
}
