//! Paired comparisons over seeds: is agent A ahead of agent B, behind it, or can the seeds not
//! tell?
//!
//! Two agent kinds trained with the same seed index `i` meet the same test schedule from the same
//! initial state, so their outcomes `a_i`, `b_i` are compared seed by seed: the differences
//! `d_i = a_i − b_i`, their mean `d̄`, their sample standard deviation
//! `s = √(Σ (d_i − d̄)² / (n − 1))`, and the 95 % interval of the mean difference from Student's
//! t distribution with `n − 1` degrees of freedom,
//!
//! ```text
//! d̄ ± t_{0.975, n−1} · s / √n.
//! ```
//!
//! The verdict is *ahead* when the whole interval lies above 0, *behind* when it lies below,
//! *tie* when it contains 0 — a two-sided paired t-test at the 5 % level. With one seed there is
//! no interval and no verdict (*undetermined*).
//!
//! **Why Student t and not a bootstrap over seeds.** With the reproduction's five seeds a
//! percentile bootstrap resamples five numbers: its interval is the spread of means of
//! resamples, narrower than the t interval by about `√((n−1)/n) · z_{0.975} / t_{0.975, n−1}`
//! (0.63 at n = 5), so it would call ties "ahead" far more often than 5 % of the time. The t
//! interval assumes the differences are roughly normal; where they are not — the bimodal fluid
//! specialist, whose seeds fall in two gaits — its `s` is large and the interval honestly wide,
//! which is why the per-seed differences are always reported beside it.
//!
//! **The signed-rank test beside it** ([`Wilcoxon`]). Where seeds fall into a few identical gaits
//! the differences are far from normal, and the t interval can say *tie* while seven seeds of ten
//! are behind. Wilcoxon's signed-rank test assumes only that the differences are symmetric about
//! their median under the null: the nonzero `|d_i|` are ranked (ties take their mean rank), and
//! `W⁺ = Σ_{d_i > 0} rank_i`. Under the null each rank carries either sign with probability ½,
//! so the exact distribution of `W⁺` is that of a sum over a random subset of the ranks —
//! counted here by dynamic programming over the doubled ranks (integers even with ties), which is
//! exact for any `n` a run has. The two-sided p-value is `min(1, 2 min(P(W⁺ ≤ w), P(W⁺ ≥ w)))`,
//! the one-sided p-value of a positive lean `P(W⁺ ≥ w)`.
//! Zero differences are dropped (Wilcoxon's rule).
//!
//! **A family of comparisons** is corrected by Holm's step-down method ([`holm`]): the sorted
//! p-values `p_(1) ≤ … ≤ p_(m)` become `max_{j ≤ i} min(1, (m − j + 1) p_(j))`, which keeps the
//! chance of any false rejection in the family at most the level, whatever the dependence.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The outcome of a paired comparison (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The 95 % interval of the mean difference lies above 0.
    Ahead,
    /// It lies below 0.
    Behind,
    /// It contains 0: the seeds cannot tell the two apart.
    Tie,
    /// One seed: no interval.
    Undetermined,
}

impl Verdict {
    /// The word used in reports.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Ahead => "ahead",
            Verdict::Behind => "behind",
            Verdict::Tie => "tie",
            Verdict::Undetermined => "undetermined",
        }
    }

    /// The verdict as a relation whose subject is `a`, before `b`'s name: `ahead of`, `behind`,
    /// `tie with`, `undetermined against`.
    ///
    /// ```
    /// use experiments::stats::Verdict;
    /// assert_eq!(format!("detecting {} single", Verdict::Ahead.relation()), "detecting ahead of single");
    /// ```
    pub fn relation(self) -> &'static str {
        match self {
            Verdict::Ahead => "ahead of",
            Verdict::Behind => "behind",
            Verdict::Tie => "tie with",
            Verdict::Undetermined => "undetermined against",
        }
    }
}

/// A paired comparison of `a` against `b` over seeds: per-seed differences `a_i − b_i`, their
/// mean, the 95 % Student-t interval of the mean and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// `a_i − b_i`, one per seed index.
    pub differences: Vec<f64>,
    /// Mean difference.
    pub mean: f64,
    /// 95 % interval of the mean difference (`None` with fewer than two seeds).
    pub ci95: Option<(f64, f64)>,
    /// Ahead, behind or tie.
    pub verdict: Verdict,
}

impl Paired {
    /// The comparison of `a` against `b`, paired by index (the shorter length counts).
    ///
    /// ```
    /// use experiments::stats::{Paired, Verdict};
    /// let p = Paired::of(&[3.0, 5.0, 4.0, 6.0, 7.0], &[1.0, 2.0, 2.0, 3.0, 2.0]);
    /// assert_eq!(p.differences, [2.0, 3.0, 2.0, 3.0, 5.0]);
    /// assert_eq!(p.verdict, Verdict::Ahead);
    /// let tie = Paired::of(&[1.0, 2.0, 3.0], &[2.0, 1.0, 3.0]);
    /// assert_eq!(tie.verdict, Verdict::Tie);
    /// ```
    pub fn of(a: &[f64], b: &[f64]) -> Paired {
        let differences: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
        let n = differences.len();
        let mean = differences.iter().sum::<f64>() / n.max(1) as f64;
        if n < 2 {
            return Paired { differences, mean, ci95: None, verdict: Verdict::Undetermined };
        }
        let var = differences.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let half = t_975(n - 1) * (var / n as f64).sqrt();
        let (lo, hi) = (mean - half, mean + half);
        let verdict = if lo > 0.0 {
            Verdict::Ahead
        } else if hi < 0.0 {
            Verdict::Behind
        } else {
            Verdict::Tie
        };
        Paired { differences, mean, ci95: Some((lo, hi)), verdict }
    }
}

/// The 0.975 quantile of Student's t distribution with `dof` degrees of freedom (`dof ≥ 1`).
///
/// ```
/// approx::assert_relative_eq!(experiments::stats::t_975(4), 2.7764451051977987, max_relative = 1e-9);
/// ```
pub fn t_975(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof.max(1) as f64).expect("positive degrees of freedom").inverse_cdf(0.975)
}

/// Wilcoxon's signed-rank test of paired differences (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wilcoxon {
    /// Nonzero differences ranked.
    pub n: usize,
    /// The sum of the ranks of the positive differences.
    pub w_plus: f64,
    /// The exact two-sided p-value (1 with no nonzero difference).
    pub p_two_sided: f64,
    /// The exact one-sided p-value `P(W⁺ ≥ w⁺)` of the alternative that the differences lean
    /// positive (1 with no nonzero difference).
    pub p_greater: f64,
}

impl Wilcoxon {
    /// The exact test of the differences `d` (zeros dropped, tied `|d|` at their mean rank).
    ///
    /// ```
    /// use experiments::stats::Wilcoxon;
    /// // Five positive differences: W⁺ = 15, P(W⁺ ≥ 15) = 1/32, two-sided 1/16.
    /// let w = Wilcoxon::of(&[2.0, 3.0, 2.0, 3.0, 5.0]);
    /// assert_eq!((w.n, w.w_plus, w.p_two_sided, w.p_greater), (5, 15.0, 0.0625, 0.03125));
    /// // Mirrored, the one-sided p of a positive lean is 1.
    /// assert_eq!(Wilcoxon::of(&[-2.0, -3.0, -2.0, -3.0, -5.0]).p_greater, 1.0);
    /// ```
    pub fn of(d: &[f64]) -> Wilcoxon {
        let mut nz: Vec<f64> = d.iter().copied().filter(|x| *x != 0.0).collect();
        let n = nz.len();
        if n == 0 {
            return Wilcoxon { n, w_plus: 0.0, p_two_sided: 1.0, p_greater: 1.0 };
        }
        nz.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        // Doubled mean ranks: a run of ties over positions i..j (1-based) gets i + j.
        let mut rank2 = vec![0usize; n];
        let mut i = 0;
        while i < n {
            let mut j = i;
            while j + 1 < n && nz[j + 1].abs() == nz[i].abs() {
                j += 1;
            }
            for r in &mut rank2[i..=j] {
                *r = (i + 1) + (j + 1);
            }
            i = j + 1;
        }
        let w2: usize = nz.iter().zip(&rank2).filter(|(x, _)| **x > 0.0).map(|(_, r)| *r).sum();
        // Number of sign patterns giving each doubled sum.
        let total: usize = rank2.iter().sum();
        let mut count = vec![0f64; total + 1];
        count[0] = 1.0;
        for &r in &rank2 {
            for s in (r..=total).rev() {
                count[s] += count[s - r];
            }
        }
        let all = 2f64.powi(n as i32);
        let below: f64 = count[..=w2].iter().sum::<f64>() / all;
        let above: f64 = count[w2..].iter().sum::<f64>() / all;
        Wilcoxon {
            n,
            w_plus: w2 as f64 / 2.0,
            p_two_sided: (2.0 * below.min(above)).min(1.0),
            p_greater: above.min(1.0),
        }
    }
}

/// Holm's step-down adjustment of a family of p-values, in their given order (see the module
/// documentation).
///
/// ```
/// let adjusted = experiments::stats::holm(&[0.01, 0.04, 0.03]);
/// // sorted 0.01, 0.03, 0.04 → 0.03, 0.06, max(0.06, 0.04) = 0.06
/// assert_eq!(adjusted.len(), 3);
/// approx::assert_relative_eq!(adjusted[0], 0.03, epsilon = 1e-12);
/// approx::assert_relative_eq!(adjusted[1], 0.06, epsilon = 1e-12);
/// approx::assert_relative_eq!(adjusted[2], 0.06, epsilon = 1e-12);
/// ```
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![0.0; m];
    let mut running = 0.0_f64;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// By hand: d = (2, 3, 2, 3, 5), d̄ = 3, s² = (1 + 0 + 1 + 0 + 4) / 4 = 1.5, the standard
    /// error √(1.5 / 5) = 0.547723, t_{0.975, 4} = 2.776445 (tables), so the interval is
    /// 3 ± 1.520722 = [1.479278, 4.520722], above 0: ahead.
    #[test]
    fn a_paired_comparison_by_hand() {
        let p = Paired::of(&[3.0, 5.0, 4.0, 6.0, 7.0], &[1.0, 2.0, 2.0, 3.0, 2.0]);
        assert_eq!(p.differences, vec![2.0, 3.0, 2.0, 3.0, 5.0]);
        assert_relative_eq!(p.mean, 3.0);
        let (lo, hi) = p.ci95.unwrap();
        assert_relative_eq!(lo, 1.479278, epsilon = 1e-6);
        assert_relative_eq!(hi, 4.520722, epsilon = 1e-6);
        assert_eq!(p.verdict, Verdict::Ahead);
        // Swapping the agents mirrors the interval and the verdict.
        let q = Paired::of(&[1.0, 2.0, 2.0, 3.0, 2.0], &[3.0, 5.0, 4.0, 6.0, 7.0]);
        assert_relative_eq!(q.ci95.unwrap().0, -hi, epsilon = 1e-12);
        assert_eq!(q.verdict, Verdict::Behind);
    }

    /// The Student quantiles of the tables (two-sided 95 %): 12.706 at 1 degree of freedom,
    /// 2.776 at 4, 2.262 at 9, and 1.960 in the normal limit.
    #[test]
    fn t_quantiles_match_the_tables() {
        assert_relative_eq!(t_975(1), 12.7062047, epsilon = 1e-6);
        assert_relative_eq!(t_975(4), 2.7764451, epsilon = 1e-6);
        assert_relative_eq!(t_975(9), 2.2621572, epsilon = 1e-6);
        assert_relative_eq!(t_975(100_000), 1.959985, epsilon = 1e-4);
    }

    /// A mean difference inside its interval's half-width is a tie, even if most seeds agree in
    /// sign (the bimodal case: four small gains, one large loss); one seed has no verdict; equal
    /// outcomes are a tie with a zero-width interval.
    #[test]
    fn ties_and_undetermined() {
        let p = Paired::of(&[1.0, 1.0, 1.0, 1.0, -9.0], &[0.0; 5]);
        assert_eq!(p.verdict, Verdict::Tie);
        assert_eq!(Paired::of(&[4.0], &[1.0]).verdict, Verdict::Undetermined);
        let same = Paired::of(&[2.0, 3.0], &[2.0, 3.0]);
        assert_eq!((same.verdict, same.ci95), (Verdict::Tie, Some((0.0, 0.0))));
    }

    /// Against scipy 1.17.1's `wilcoxon(d, method="exact")` on differences without ties or
    /// zeros: ten with seven negative (statistic min(W⁺, W⁻) = 7, p = 0.037109375) and twelve
    /// with three negative (8, p = 0.01220703125).
    #[test]
    fn the_signed_rank_test_agrees_with_scipy() {
        let d = [-1.2, -3.4, 0.5, -2.2, -0.7, -4.1, 1.9, -2.8, -0.3, -5.0];
        let w = Wilcoxon::of(&d);
        assert_eq!((w.n, w.w_plus), (10, 7.0));
        assert_relative_eq!(w.p_two_sided, 0.037109375, epsilon = 1e-15);
        let d = [0.8, -0.1, 1.3, 2.2, 0.4, -0.6, 1.7, 0.9, 1.1, -0.2, 0.3, 2.5];
        let w = Wilcoxon::of(&d);
        assert_eq!((w.n, 78.0 - w.w_plus), (12, 8.0));
        assert_relative_eq!(w.p_two_sided, 0.01220703125, epsilon = 1e-15);
    }

    /// Ties and zeros by hand: d = (0, 1, −1, 2) drops the zero and ranks |d| = 1, 1, 2 as 1.5,
    /// 1.5, 3; W⁺ = 4.5. The 8 sign patterns give sums 0, 1.5, 1.5, 3, 3, 4.5, 4.5, 6: P(W⁺ ≥ 4.5)
    /// = 3/8, P(W⁺ ≤ 4.5) = 7/8, so p = 3/4. No nonzero difference: p = 1.
    #[test]
    fn ties_take_mean_ranks_and_zeros_are_dropped() {
        let w = Wilcoxon::of(&[0.0, 1.0, -1.0, 2.0]);
        assert_eq!((w.n, w.w_plus), (3, 4.5));
        assert_relative_eq!(w.p_two_sided, 0.75, epsilon = 1e-15);
        assert_eq!(Wilcoxon::of(&[0.0, 0.0]).p_two_sided, 1.0);
    }

    /// Holm never lowers a p-value, keeps the order of the raw ones, and is Bonferroni for the
    /// smallest.
    #[test]
    fn holm_is_monotone_and_bonferroni_at_the_smallest() {
        let p = [0.2, 0.001, 0.04, 0.03, 0.5];
        let a = holm(&p);
        assert!(p.iter().zip(&a).all(|(x, y)| y >= x));
        assert_relative_eq!(a[1], 0.005, epsilon = 1e-12);
        let mut pairs: Vec<(f64, f64)> = p.iter().copied().zip(a.iter().copied()).collect();
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        assert!(pairs.windows(2).all(|w| w[0].1 <= w[1].1));
    }

    proptest::proptest! {
        /// Mirroring the differences leaves the two-sided p-value unchanged and turns W⁺ into
        /// W⁻ = n(n + 1)/2 − W⁺; the p-value is in (0, 1].
        #[test]
        fn the_signed_rank_test_is_symmetric(d in proptest::collection::vec(-10.0f64..10.0, 1..15)) {
            let w = Wilcoxon::of(&d);
            let m: Vec<f64> = d.iter().map(|x| -x).collect();
            let v = Wilcoxon::of(&m);
            proptest::prop_assert!((w.p_two_sided - v.p_two_sided).abs() < 1e-12);
            let n = w.n as f64;
            proptest::prop_assert!((w.w_plus + v.w_plus - n * (n + 1.0) / 2.0).abs() < 1e-9);
            proptest::prop_assert!(w.p_two_sided > 0.0 && w.p_two_sided <= 1.0);
        }
    }

    proptest::proptest! {
        /// The interval always contains the mean difference, and shifting every `a_i` by c
        /// shifts the mean and the interval by c (the differences are what is compared).
        #[test]
        fn the_interval_is_centred_and_shift_equivariant(
            a in proptest::collection::vec(-100.0f64..100.0, 2..8),
            c in -10.0f64..10.0,
        ) {
            let b: Vec<f64> = a.iter().map(|x| x * 0.5 + 1.0).collect();
            let p = Paired::of(&a, &b);
            let (lo, hi) = p.ci95.unwrap();
            proptest::prop_assert!(lo <= p.mean && p.mean <= hi);
            let shifted: Vec<f64> = a.iter().map(|x| x + c).collect();
            let q = Paired::of(&shifted, &b);
            let (qlo, qhi) = q.ci95.unwrap();
            proptest::prop_assert!((q.mean - p.mean - c).abs() < 1e-9);
            proptest::prop_assert!((qlo - lo - c).abs() < 1e-6 && (qhi - hi - c).abs() < 1e-6);
        }
    }
}
