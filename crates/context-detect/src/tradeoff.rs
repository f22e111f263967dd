//! The threshold for a false-alarm budget, and the detection delay it costs.
//!
//! On a stream that the current model explains, the new-context statistic `W_new` is a CUSUM
//! whose increments are, with the standardised residuals `r_j = (y_j − μ_j)/σ_j` over the `d`
//! likelihood dimensions,
//!
//! ```text
//!     X = ℓ_new − ℓ_c = ½ (Q − d κ²),        Q = Σ_j r_j²
//! ```
//!
//! (the log-determinants cancel). For an exact Gaussian model `Q ~ χ²_d` and
//! `E X = ½ d (1 − κ²) < 0` when `κ > 1`. The classical bound for a CUSUM (Wald's martingale
//! `e^{θ* W}`, as in Lorden 1971) uses the *tilt root* `θ* > 0` of `E e^{θ X} = 1`:
//!
//! ```text
//!     ARL₀ ≥ e^{θ* h},        so   h = ln(ARL₀) / θ*   keeps false alarms at most 1 / ARL₀ per step.
//! ```
//!
//! For `Q ~ χ²_d`, `E e^{θX} = (1 − θ)^{−d/2} e^{−θ d κ²/2}`, and the root solves
//! `ln(1 − θ) + θ κ² = 0` — the same for every `d` (κ = 2: `θ* ≈ 0.980`, `h(10⁴) ≈ 9.4`, `h(10⁸) ≈ 18.8`). The
//! exact log-likelihood ratios of two exact models have `θ* = 1` (Lorden's `e^h`), so the root of
//! `W_new` is the binding one. With `K` contexts known, `K` statistics race: budget `ARL₀ · K`
//! for the same overall rate.
//!
//! A fitted null replaces `χ²_d` by the empirical distribution of `Q` on a stationary stretch of
//! the user's stream ([`Tradeoff::from_stretch`]): heavy tails give a smaller `θ*` and so a larger
//! `h`. A finite stretch cannot show the far tail that decides `E e^{θX}` near `θ = 1` (for a
//! normal sample of 4·10⁵ points the empirical root is ≈ 1.2, not 0.98), so the stretch's root is
//! never taken above the Gaussian one: a stretch can only raise `h`. [`Tradeoff::simulate_arl`]
//! measures the run length itself, by drawing from the null (resampling the stretch, which has
//! the same blind spot); the bound is conservative: measured run lengths are longer.
//!
//! After a shift of the mean by `δ` standard deviations (per dimension), `E X = ½(|δ|² + d − dκ²)`:
//! the shift is seen only when `|δ|² > d(κ² − 1)` ([`Tradeoff::smallest_shift`]), and Wald's
//! approximation of the mean delay from `W = 0` is `h / E X` ([`Tradeoff::delay`]);
//! [`Tradeoff::simulate_delay`] measures it. The density floor caps one step's evidence; both
//! the bound and the delay ignore it (it only lowers increments, so the bound stays valid).
//!
//! ```
//! use context_detect::{DetectorParams, tradeoff::Tradeoff};
//! let t = Tradeoff::gaussian(2.0, 1).unwrap();
//! assert!((t.theta() - 0.9802).abs() < 1e-3);
//! let h = t.threshold_for_arl(1e8);
//! assert!((h - 18.79).abs() < 0.01);
//! assert_eq!(h, DetectorParams::default().threshold);
//! // A 3 σ shift: E X = ½(9 + 1 − 4) = 3 nats per step, so about h / 3 ≈ 6 steps.
//! assert!((t.delay(h, &[3.0]).unwrap() - h / 3.0).abs() < 1e-12);
//! assert!(t.delay(h, &[1.5]).is_none()); // below √3 σ it is never seen
//! ```

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

use crate::DetectError;

/// `h = ln(arl)/θ*` for an exact Gaussian null (any dimension); `None` when `κ ≤ 1` (then
/// `W_new` drifts up even on a stream the model explains).
pub fn gaussian_threshold_for_arl(arl: f64, kappa: f64) -> Option<f64> {
    gaussian_theta(kappa).map(|theta| arl.max(1.0).ln() / theta)
}

/// The root `θ* ∈ (0, 1)` of `ln(1 − θ) + θκ² = 0`, by bisection.
fn gaussian_theta(kappa: f64) -> Option<f64> {
    let k2 = kappa * kappa;
    if !(k2.is_finite() && k2 > 1.0) {
        return None;
    }
    // g(θ) = ln(1 − θ) + θκ² is > 0 just above 0 (g'(0) = κ² − 1) and → −∞ at 1.
    let g = |t: f64| (-t).ln_1p() + t * k2;
    let (mut lo, mut hi) = (1e-12, 1.0 - 1e-16);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

/// The null distribution of `Q`: exact `χ²_d`, or the standardised residuals of a stretch.
#[derive(Debug, Clone, PartialEq)]
enum Null {
    Gaussian,
    /// Standardised residual vectors, flat, `d` per transition.
    Empirical(Vec<f64>),
}

/// The delay / false-alarm trade-off of the new-context statistic (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Tradeoff {
    kappa: f64,
    dims: usize,
    null: Null,
    theta: f64,
}

impl Tradeoff {
    /// For an exact Gaussian null in `dims` likelihood dimensions.
    ///
    /// # Errors
    /// `kappa ≤ 1` (no root: `W_new` drifts upward on the null) or `dims = 0`.
    pub fn gaussian(kappa: f64, dims: usize) -> Result<Self, DetectError> {
        check_dims(dims)?;
        let theta = gaussian_theta(kappa).ok_or_else(|| no_root(kappa))?;
        Ok(Self { kappa, dims, null: Null::Gaussian, theta })
    }

    /// For the empirical null of a stationary stretch: `y` holds `n` transitions of `dims`
    /// targets (row-major); each target is standardised with the stretch's mean and standard
    /// deviation (the fitted null), and `Q` is resampled from what remains.
    ///
    /// ```
    /// use context_detect::tradeoff::Tradeoff;
    /// // A heavy-tailed stretch (a ±3 outlier every 20 points) needs a larger h than χ².
    /// let y: Vec<f64> = (0..2000).map(|t| if t % 20 == 0 { 3.0 } else { ((t * 7919) % 13) as f64 / 6.0 - 1.0 }).collect();
    /// let stretch = Tradeoff::from_stretch(2.0, 1, &y).unwrap();
    /// let exact = Tradeoff::gaussian(2.0, 1).unwrap();
    /// assert!(stretch.threshold_for_arl(1e4) > exact.threshold_for_arl(1e4));
    /// ```
    ///
    /// # Errors
    /// `dims = 0`, a length not a multiple of `dims`, fewer than 10 transitions, a non-finite
    /// value, a constant target, or a stretch whose `Q` has no tilt root (`E X ≥ 0`, or never
    /// positive: no false alarm is possible and no budget needs a threshold).
    pub fn from_stretch(kappa: f64, dims: usize, y: &[f64]) -> Result<Self, DetectError> {
        check_dims(dims)?;
        let bad = |reason: String| Err(DetectError::InvalidParam { field: crate::DetectParam::Stretch, reason });
        if !y.len().is_multiple_of(dims) {
            return bad(format!("{} values are not a whole number of {dims}-target transitions", y.len()));
        }
        let n = y.len() / dims;
        if n < 10 {
            return bad(format!("{n} transitions; at least 10 are needed to fit a null"));
        }
        if let Some((index, &value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DetectError::NonFinite { what: "stretch", index, value });
        }
        let mut r = y.to_vec();
        for j in 0..dims {
            let col = || r.iter().skip(j).step_by(dims);
            let mean = col().sum::<f64>() / n as f64;
            let var = col().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            if var.is_nan() || var <= 0.0 {
                return bad(format!("target {j} is constant on the stretch"));
            }
            let sd = var.sqrt();
            r.iter_mut().skip(j).step_by(dims).for_each(|v| *v = (*v - mean) / sd);
        }
        let k2 = kappa * kappa;
        let xs: Vec<f64> =
            r.chunks(dims).map(|c| 0.5 * (c.iter().map(|v| v * v).sum::<f64>() - dims as f64 * k2)).collect();
        let theta = empirical_theta(&xs).ok_or_else(|| DetectError::InvalidParam {
            field: crate::DetectParam::Stretch,
            reason: format!("with κ = {kappa} the new-context increments have no tilt root on this stretch"),
        })?;
        let theta = theta.min(gaussian_theta(kappa).ok_or_else(|| no_root(kappa))?);
        Ok(Self { kappa, dims, null: Null::Empirical(r), theta })
    }

    /// The tilt root `θ*`.
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// The threshold whose false-alarm run length is at least `arl` steps: `ln(arl)/θ*`.
    pub fn threshold_for_arl(&self, arl: f64) -> f64 {
        arl.max(1.0).ln() / self.theta
    }

    /// The lower bound `e^{θ* h}` on the false-alarm run length at threshold `h`.
    pub fn arl_bound(&self, h: f64) -> f64 {
        (self.theta * h).exp()
    }

    /// Mean increment `E X` after a mean shift of `shift[j]` standard deviations in dimension `j`
    /// (missing entries are 0): `½(|δ|² + d − dκ²)`. For the empirical null it is measured on the
    /// stretch's residuals shifted by `δ`.
    pub fn drift(&self, shift: &[f64]) -> f64 {
        let d = self.dims as f64;
        let k2 = self.kappa * self.kappa;
        match &self.null {
            Null::Gaussian => {
                let s2: f64 = shift.iter().take(self.dims).map(|v| v * v).sum();
                0.5 * (s2 + d - d * k2)
            }
            Null::Empirical(r) => {
                let n = r.len() / self.dims;
                r.chunks(self.dims).map(|c| self.increment(c, shift)).sum::<f64>() / n as f64
            }
        }
    }

    /// Smallest shift, in standard deviations and in one dimension, that makes `W_new` drift up
    /// under the Gaussian null: `√(d(κ² − 1))`.
    pub fn smallest_shift(&self) -> f64 {
        (self.dims as f64 * (self.kappa * self.kappa - 1.0)).sqrt()
    }

    /// Wald's approximation of the mean delay `h / E X` after a shift (see [`Tradeoff::drift`]);
    /// `None` when the shift does not make the statistic drift up.
    pub fn delay(&self, h: f64, shift: &[f64]) -> Option<f64> {
        let mu = self.drift(shift);
        (mu > 0.0).then(|| h / mu)
    }

    /// Monte Carlo false-alarm run length at threshold `h`: the mean, over `runs` runs seeded
    /// `(seed, run)`, of the first step at which `W_new > h`, each run stopped at `max_steps`
    /// (censored runs count as `max_steps`, so the mean is a lower estimate when any are).
    pub fn simulate_arl(&self, h: f64, runs: usize, max_steps: u64, seed: u64) -> f64 {
        let total: u64 = (0..runs).map(|run| self.first_passage(h, &[], max_steps, seed, run)).sum();
        total as f64 / runs.max(1) as f64
    }

    /// Monte Carlo mean delay after a shift (from `W = 0`, the step of the passage counted),
    /// runs seeded as in [`Tradeoff::simulate_arl`].
    pub fn simulate_delay(&self, h: f64, shift: &[f64], runs: usize, max_steps: u64, seed: u64) -> f64 {
        let total: u64 = (0..runs).map(|run| self.first_passage(h, shift, max_steps, seed, run)).sum();
        total as f64 / runs.max(1) as f64
    }

    /// The smallest `h` whose simulated run length reaches `arl`, by bisection with common random
    /// numbers (the simulated run length is then non-decreasing in `h`).
    pub fn threshold_for_arl_simulated(&self, arl: f64, runs: usize, seed: u64) -> f64 {
        let max_steps = (arl * 20.0).min(1e9) as u64;
        let (mut lo, mut hi) = (0.0, self.threshold_for_arl(arl));
        while self.simulate_arl(hi, runs, max_steps, seed) < arl {
            lo = hi;
            hi *= 2.0;
        }
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if self.simulate_arl(mid, runs, max_steps, seed) >= arl {
                hi = mid
            } else {
                lo = mid
            }
            if hi - lo < 1e-3 * hi {
                break;
            }
        }
        hi
    }

    fn increment(&self, residual: &[f64], shift: &[f64]) -> f64 {
        let q: f64 = residual.iter().enumerate().map(|(j, r)| (r + shift.get(j).copied().unwrap_or(0.0)).powi(2)).sum();
        0.5 * (q - self.dims as f64 * self.kappa * self.kappa)
    }

    fn first_passage(&self, h: f64, shift: &[f64], max_steps: u64, seed: u64, run: usize) -> u64 {
        let mut rng = Pcg64::new(seed as u128, run as u128);
        let mut draw = vec![0.0; self.dims];
        let mut w = 0.0f64;
        for t in 1..=max_steps {
            match &self.null {
                Null::Gaussian => draw.iter_mut().for_each(|v| *v = StandardNormal.sample(&mut rng)),
                Null::Empirical(r) => {
                    let i = rng.random_range(0..r.len() / self.dims);
                    draw.copy_from_slice(&r[i * self.dims..(i + 1) * self.dims]);
                }
            }
            w = (w + self.increment(&draw, shift)).max(0.0);
            if w > h {
                return t;
            }
        }
        max_steps
    }
}

/// The root `θ* > 0` of `mean_t e^{θ x_t} = 1`, if the mean is negative and some `x_t > 0`.
fn empirical_theta(xs: &[f64]) -> Option<f64> {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let top = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(mean < 0.0 && top > 0.0) {
        return None;
    }
    // ln mean e^{θx} (stable) is convex, 0 at θ = 0 with slope mean < 0, and → +∞.
    let f = |t: f64| {
        let m = xs.iter().map(|x| t * x).fold(f64::NEG_INFINITY, f64::max);
        m + (xs.iter().map(|x| (t * x - m).exp()).sum::<f64>() / n).ln()
    };
    let mut hi = 1.0;
    while f(hi) < 0.0 {
        hi *= 2.0;
        if hi > 1e12 {
            return None;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

fn check_dims(dims: usize) -> Result<(), DetectError> {
    if dims == 0 {
        return Err(DetectError::InvalidParam {
            field: crate::DetectParam::Dims,
            reason: "at least one likelihood dimension".into(),
        });
    }
    Ok(())
}

fn no_root(kappa: f64) -> DetectError {
    DetectError::InvalidParam {
        field: crate::DetectParam::Kappa,
        reason: format!(
            "must be > 1 for a false-alarm budget, got {kappa}: below, W_new drifts up on a stream the model explains"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// θ* solves ln(1 − θ) + θκ² = 0. On a normal sample the empirical root lies above it (the
    /// sample lacks the far tail), so a normal stretch gets the Gaussian root; a Laplace stretch
    /// (heavier tails, same variance) gets a smaller root and a larger threshold.
    #[test]
    fn a_stretch_can_only_raise_the_threshold() {
        let t = Tradeoff::gaussian(2.0, 1).unwrap();
        approx::assert_abs_diff_eq!((-t.theta()).ln_1p() + 4.0 * t.theta(), 0.0, epsilon = 1e-9);
        let mut rng = Pcg64::new(7, 0);
        let normal: Vec<f64> = (0..100_000).map(|_| StandardNormal.sample(&mut rng)).collect();
        let xs: Vec<f64> = normal.iter().map(|z| 0.5 * (z * z - 4.0)).collect();
        assert!(empirical_theta(&xs).unwrap() > t.theta());
        assert_eq!(Tradeoff::from_stretch(2.0, 1, &normal).unwrap().theta(), t.theta());
        let laplace: Vec<f64> = (0..100_000)
            .map(|_| {
                let u: f64 = rng.random_range(-0.5..0.5);
                -u.signum() * (1.0 - 2.0 * u.abs()).ln()
            })
            .collect();
        let heavy = Tradeoff::from_stretch(2.0, 1, &laplace).unwrap();
        assert!(heavy.theta() < 0.9 * t.theta(), "Laplace root {}", heavy.theta());
        assert!(heavy.threshold_for_arl(1e4) > t.threshold_for_arl(1e4));
    }

    /// The bound is conservative: the simulated false-alarm run length at h(ARL₀) is at least
    /// ARL₀, and the simulated threshold is below the bound's.
    #[test]
    fn simulated_run_length_is_at_least_the_bound() {
        let t = Tradeoff::gaussian(2.0, 1).unwrap();
        let h = t.threshold_for_arl(500.0);
        assert!(t.simulate_arl(h, 200, 100_000, 1) >= 500.0);
        assert!(t.threshold_for_arl_simulated(500.0, 200, 1) <= h);
    }

    /// Wald's h / E X is close to the simulated delay for a large shift (small overshoot
    /// relative to h is the approximation's error).
    #[test]
    fn wald_delay_is_close_to_the_simulated_delay() {
        let t = Tradeoff::gaussian(2.0, 2).unwrap();
        let h = 30.0;
        let wald = t.delay(h, &[4.0, 0.0]).unwrap();
        let sim = t.simulate_delay(h, &[4.0, 0.0], 400, 10_000, 3);
        assert!((sim - wald).abs() < 0.25 * wald, "simulated {sim}, Wald {wald}");
        approx::assert_abs_diff_eq!(t.smallest_shift(), 6f64.sqrt(), epsilon = 1e-12);
    }

    #[test]
    fn refuses_what_has_no_budget() {
        assert!(Tradeoff::gaussian(1.0, 1).is_err());
        assert!(Tradeoff::gaussian(2.0, 0).is_err());
        assert!(Tradeoff::from_stretch(2.0, 1, &[1.0; 50]).is_err());
        assert!(Tradeoff::from_stretch(2.0, 2, &[1.0; 51]).is_err());
        assert!(Tradeoff::from_stretch(2.0, 1, &[1.0, 2.0]).is_err());
        assert!(Tradeoff::from_stretch(2.0, 1, &[f64::NAN; 20]).is_err());
    }
}
