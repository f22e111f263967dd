//! Measuring a detector: average run length to false alarm (ARL₀) and detection delay, by
//! Monte Carlo on synthetic streams.
//!
//! Every run draws from its own PCG stream (`Pcg64::new(seed, run)`), so results are
//! reproducible and independent of the order runs are executed in.
//!
//! Reference values for Page's CUSUM with exact log-likelihood ratios, `N(0,1) → N(1,1)`,
//! `h = 5`: ARL₀ ≈ 938 (Siegmund's approximation), ≥ `e^h` ≈ 148 (Lorden's bound), mean delay
//! ≈ 10.3 from `W = 0`.

use rand_pcg::Pcg64;

use crate::{DetectError, Detector, Event, PartialModel};

/// Summary of a set of run lengths (steps until the first event, the event step counted).
#[derive(Debug, Clone, PartialEq)]
pub struct RunLengths {
    /// Completed run lengths.
    pub lengths: Vec<u64>,
    /// Runs that reached the step budget without an event (not in `lengths`).
    pub censored: usize,
}

impl RunLengths {
    /// Mean of the completed run lengths.
    pub fn mean(&self) -> f64 {
        self.lengths.iter().sum::<u64>() as f64 / self.lengths.len().max(1) as f64
    }
    /// Standard error of the mean (sample standard deviation / √n).
    pub fn std_err(&self) -> f64 {
        let n = self.lengths.len() as f64;
        if n < 2.0 {
            return f64::INFINITY;
        }
        let m = self.mean();
        let var = self.lengths.iter().map(|&l| (l as f64 - m).powi(2)).sum::<f64>() / (n - 1.0);
        (var / n).sqrt()
    }
    /// The `q`-quantile (nearest rank) of the completed run lengths.
    pub fn quantile(&self, q: f64) -> u64 {
        let mut s = self.lengths.clone();
        s.sort_unstable();
        if s.is_empty() {
            return 0;
        }
        s[((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1]
    }
}

/// A source of synthetic transitions: fills `x` and `y`.
pub trait Stream {
    /// Draw the next transition.
    fn sample(&mut self, rng: &mut Pcg64, x: &mut [f64], y: &mut [f64]);
}

impl<F: FnMut(&mut Pcg64, &mut [f64], &mut [f64])> Stream for F {
    fn sample(&mut self, rng: &mut Pcg64, x: &mut [f64], y: &mut [f64]) {
        self(rng, x, y)
    }
}

/// Steps until the first event of a fresh detector fed `stream` (run length to false alarm when
/// the stream does not change), for `runs` runs of at most `max_steps` steps each.
///
/// # Errors
/// The detector's error when the stream produces a transition it refuses (a non-finite value,
/// a wrong dimension).
///
/// ```
/// use context_detect::{calibration, Detector, DetectorParams, FixedGaussian};
/// use rand_distr::{Distribution, StandardNormal};
/// let params = DetectorParams { threshold: 3.0, density_floor: None, kappa: 1e3, ..DetectorParams::mbcd() };
/// let make = || {
///     let a = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
///     Detector::with_models(params.clone().check().unwrap(), a.clone(), vec![a, FixedGaussian::new(1, vec![1.0], vec![1.0]).unwrap()]).unwrap()
/// };
/// let normal = |rng: &mut rand_pcg::Pcg64, _x: &mut [f64], y: &mut [f64]| y[0] = StandardNormal.sample(rng);
/// let rl = calibration::run_lengths(make, normal, 200, 100_000, 42).unwrap();
/// assert_eq!(rl.censored, 0);
/// assert!(rl.mean() > 3f64.exp()); // Lorden: ARL₀ ≥ e^h
/// ```
pub fn run_lengths<M, F, S>(
    make: F,
    mut stream: S,
    runs: usize,
    max_steps: u64,
    seed: u64,
) -> Result<RunLengths, DetectError>
where
    M: PartialModel + Clone,
    F: Fn() -> Detector<M>,
    S: Stream,
{
    let mut lengths = Vec::with_capacity(runs);
    let mut censored = 0;
    for run in 0..runs {
        let mut det = make();
        let mut rng = Pcg64::new(seed as u128, run as u128);
        let (mut x, mut y) = (vec![0.0; det.model(0).input_dim()], vec![0.0; det.model(0).output_dim()]);
        let mut hit = None;
        for t in 1..=max_steps {
            stream.sample(&mut rng, &mut x, &mut y);
            if det.observe(&x, &y)? != Event::Stay {
                hit = Some(t);
                break;
            }
        }
        match hit {
            Some(t) => lengths.push(t),
            None => censored += 1,
        }
    }
    Ok(RunLengths { lengths, censored })
}

/// Detection delays: each run feeds `warmup` transitions of `before` (runs that alarm during
/// the warm-up are counted in `false_alarms` and skipped), then `after` until the first event;
/// the delay is the number of post-change transitions up to and including the detecting one.
#[derive(Debug, Clone, PartialEq)]
pub struct Delays {
    /// Delays of the runs that detected within the budget.
    pub delays: RunLengths,
    /// Runs with an event before the change.
    pub false_alarms: usize,
    /// Whether each detecting run's event was the expected one (by the predicate).
    pub correct: usize,
}

/// Measure detection delays (see [`Delays`]); `expected` tells whether an event is the right one.
///
/// # Errors
/// The detector's error when a stream produces a transition it refuses.
#[allow(clippy::too_many_arguments)]
pub fn detection_delays<M, F, S1, S2, P>(
    make: F,
    mut before: S1,
    mut after: S2,
    warmup: u64,
    runs: usize,
    max_after: u64,
    seed: u64,
    expected: P,
) -> Result<Delays, DetectError>
where
    M: PartialModel + Clone,
    F: Fn() -> Detector<M>,
    S1: Stream,
    S2: Stream,
    P: Fn(Event) -> bool,
{
    let (mut lengths, mut censored, mut false_alarms, mut correct) = (vec![], 0, 0, 0);
    'runs: for run in 0..runs {
        let mut det = make();
        let mut rng = Pcg64::new(seed as u128, run as u128);
        let (mut x, mut y) = (vec![0.0; det.model(0).input_dim()], vec![0.0; det.model(0).output_dim()]);
        for _ in 0..warmup {
            before.sample(&mut rng, &mut x, &mut y);
            if det.observe(&x, &y)? != Event::Stay {
                false_alarms += 1;
                continue 'runs;
            }
        }
        for t in 1..=max_after {
            after.sample(&mut rng, &mut x, &mut y);
            let e = det.observe(&x, &y)?;
            if e != Event::Stay {
                lengths.push(t);
                correct += usize::from(expected(e));
                continue 'runs;
            }
        }
        censored += 1;
    }
    Ok(Delays { delays: RunLengths { lengths, censored }, false_alarms, correct })
}
