//! The ensemble's unit tests: early stopping, and `forget` through the pair keys.

use super::*;

/// After training, each member's parameters are those of its best epoch: the holdout MSE of
/// the kept parameters is the best MSE early stopping recorded, not the last epoch's.
#[test]
fn early_stopping_keeps_each_members_best_epoch() {
    let p = EnsembleParams {
        members: 3,
        hidden: vec![8],
        weight_decay: vec![0.0, 0.0],
        max_epochs: 40,
        patience: 3,
        learning_rate: 3e-2, // large: later epochs overshoot, so the best is not the last
        batch_size: 16,
        ..EnsembleParams::default()
    };
    let mut m = Ensemble::new(1, 1, &p.check().unwrap()).unwrap();
    let n = 200;
    let xs: Vec<f32> = (0..n).map(|k| ((k * 37) % n) as f32 / n as f32 * 2.0 - 1.0).collect();
    let ys: Vec<f32> = xs.iter().map(|x| (3.0 * x).sin()).collect();
    let (hold, boot) = split(n, 3, m.cfg.params(), &mut Pcg64::seed_from_u64(5));
    let (best, epochs) = m.train_members(&xs, &ys, &hold, boot);
    assert!((1..=40).contains(&epochs));
    let kept = m.holdout_mse(&hold, &xs, &ys);
    for (k, b) in kept.iter().zip(&best) {
        approx::assert_relative_eq!(*k, *b, max_relative = 1e-12);
    }
}

/// `forget` as it was written first: the last slot equal to the pair, found by comparing
/// every slot.
fn forget_by_scan(m: &mut Ensemble, x: &[f64], y: &[f64]) {
    let (dx, dy) = (m.input_dim, m.output_dim);
    let found = (0..m.memory_len())
        .rev()
        .find(|&i| m.learned.memory_x[i * dx..(i + 1) * dx] == *x && m.learned.memory_y[i * dy..(i + 1) * dy] == *y);
    if let Some(i) = found {
        for (mem, d) in [(&mut m.learned.memory_x, dx), (&mut m.learned.memory_y, dy)] {
            let last = mem.len() - d;
            mem.copy_within(last.., i * d);
            mem.truncate(last);
        }
        m.learned.head = 0;
    }
    m.learned.seen = m.learned.seen.saturating_sub(1);
}

proptest::proptest! {
    /// Through any run of observations and forgettings — pairs drawn from a few values, so
    /// that copies, `−0` beside `+0` and NaNs are common, in either memory, full or not —
    /// the keys stay those of the stored pairs, and forgetting through them leaves the
    /// state that comparing every slot leaves.
    #[test]
    fn forgetting_through_keys_is_forgetting_by_scan(
        ops in proptest::collection::vec((proptest::bool::weighted(0.6), 0usize..5, 0usize..5), 1..120),
        newest in proptest::bool::ANY,
    ) {
        let values = [0.0, -0.0, 1.5, f64::NAN, -2.0];
        let memory = if newest { MemoryKind::Newest } else { MemoryKind::Reservoir };
        let p = EnsembleParams { members: 2, hidden: vec![4], weight_decay: vec![0.0, 0.0], capacity: 9, memory, first_fit: u64::MAX, ..EnsembleParams::default() };
        let mut m = Ensemble::new(2, 1, &p.check().unwrap()).unwrap();
        for (observe, a, b) in ops {
            let (x, y) = ([values[a], values[b]], [values[(a + b) % 5]]);
            if observe {
                m.observe(&x, &y);
            } else {
                let mut scanned = m.clone();
                forget_by_scan(&mut scanned, &x, &y);
                m.forget(&x, &y);
                proptest::prop_assert_eq!(format!("{:?}", m.learned), format!("{:?}", scanned.learned));
            }
            let keys: Vec<u64> = (0..m.memory_len())
                .map(|i| pair_key(&m.learned.memory_x[2 * i..2 * i + 2], &m.learned.memory_y[i..i + 1]))
                .collect();
            proptest::prop_assert_eq!(&m.keys, &keys);
        }
    }
}

/// The key search finds the last slot holding a key, in the vector part and in the tail.
#[test]
fn the_key_search_finds_the_last_match() {
    let keys: Vec<u64> = (0..21).map(|i| i % 10).collect();
    assert_eq!(last_key(&keys, 3), Some(13));
    assert_eq!(last_key(&keys, 0), Some(20));
    assert_eq!(last_key(&keys[..16], 7), Some(7));
    assert_eq!(last_key(&keys, 11), None);
    assert_eq!(last_key(&[], 0), None);
}
