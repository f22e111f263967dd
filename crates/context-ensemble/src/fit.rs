//! The bookkeeping of a fit: which stored transitions are held out, each member's bootstrap
//! resample of the rest, and early stopping on the holdout (MBPO's rule).

use rand::RngExt;
use rand_pcg::Pcg64;

use crate::EnsembleParams;

/// The holdout of a fit — `holdout_fraction` of the `n` stored transitions, at least one and at
/// most `max_holdout`, drawn by a seeded shuffle — and each of the `members`' bootstrap resample
/// of the rest. The holdout never trains: every resampled index is one of the training part.
pub(crate) fn split(n: usize, members: usize, p: &EnsembleParams, rng: &mut Pcg64) -> (Vec<usize>, Vec<Vec<usize>>) {
    let mut perm: Vec<usize> = (0..n).collect();
    shuffle(&mut perm, rng);
    let n_hold = ((n as f64 * p.holdout_fraction) as usize).clamp(1, p.max_holdout.min(n - 1));
    let (hold, train) = perm.split_at(n_hold);
    let n_train = train.len();
    let boot = (0..members).map(|_| (0..n_train).map(|_| train[rng.random_range(0..n_train)]).collect()).collect();
    (hold.to_vec(), boot)
}

/// Early stopping on the holdout (MBPO's rule): an epoch improves a member when it lowers the
/// member's best holdout MSE by more than 1 % (the first epoch always does); `since` counts the
/// epochs in a row that improved no member.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EarlyStop {
    /// Each member's best holdout MSE.
    pub(crate) best: Vec<f64>,
    /// Epochs in a row without improvement.
    pub(crate) since: usize,
}

impl EarlyStop {
    pub(crate) fn new(members: usize) -> Self {
        Self { best: vec![f64::INFINITY; members], since: 0 }
    }

    /// Note one epoch's holdout MSE per member; which members it improved.
    pub(crate) fn observe(&mut self, mse: &[f64]) -> Vec<bool> {
        let improved: Vec<bool> = self
            .best
            .iter_mut()
            .zip(mse)
            .map(|(b, &m)| {
                let better = b.is_infinite() || (*b - m) / *b > 0.01;
                if better {
                    *b = m;
                }
                better
            })
            .collect();
        if improved.contains(&true) {
            self.since = 0;
        } else {
            self.since += 1;
        }
        improved
    }
}

/// Fisher–Yates shuffle of `v` from `rng`.
pub(crate) fn shuffle(v: &mut [usize], rng: &mut Pcg64) {
    for i in (1..v.len()).rev() {
        let j = rng.random_range(0..=i);
        v.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The holdout and the training part are disjoint, the holdout has `holdout_fraction` of the
    /// data (within `[1, max_holdout]`), and every member's resample draws from the training part
    /// only: the holdout never trains.
    #[test]
    fn the_holdout_never_trains() {
        let p = EnsembleParams { holdout_fraction: 0.2, max_holdout: 30, ..EnsembleParams::default() };
        for seed in 0..20 {
            let mut rng = Pcg64::seed_from_u64(seed);
            let n = 50 + 17 * seed as usize;
            let (hold, boot) = split(n, 4, &p, &mut rng);
            assert_eq!(hold.len(), ((n as f64 * 0.2) as usize).clamp(1, 30));
            assert_eq!(boot.len(), 4);
            for b in &boot {
                assert_eq!(b.len(), n - hold.len());
                assert!(b.iter().all(|i| *i < n && !hold.contains(i)), "seed {seed}");
            }
        }
    }

    /// Early stopping: the first epoch improves every member; a member improves only when its
    /// holdout MSE falls by more than 1 %; `since` counts the epochs that improved no member and
    /// restarts at an improvement.
    #[test]
    fn early_stopping_counts_epochs_without_a_one_percent_gain() {
        let mut s = EarlyStop::new(2);
        assert_eq!(s.observe(&[1.0, 2.0]), [true, true]);
        assert_eq!(s.observe(&[0.995, 2.5]), [false, false]); // 0.5 % better, and worse
        assert_eq!(s.since, 1);
        assert_eq!(s.observe(&[0.98, 2.0]), [true, false]); // 2 % better than 1.0
        assert_eq!((s.since, s.best.clone()), (0, vec![0.98, 2.0]));
        s.observe(&[0.98, 2.0]);
        s.observe(&[0.98, 2.0]);
        assert_eq!(s.since, 2);
    }
}
