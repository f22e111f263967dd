//! The ensemble partial model: memory, fitting schedule, moment-matched prediction.

use std::time::{Duration, Instant};

use burn::tensor::Device;
use context_detect::PartialModel;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::fit::{EarlyStop, shuffle, split};
use crate::net::Layout;
use crate::params::{EnsembleValidParams, MAX_OUTPUT, MAX_WIDTH, MemoryKind};
use crate::scaler::{Scaler, moments, standardised};
use crate::{EnsembleError, EnsembleParams};

/// What the last fit did (in standardised target units).
///
/// ```
/// use context_detect::PartialModel;
/// use context_ensemble::{Ensemble, EnsembleParams};
/// let params = EnsembleParams { members: 2, hidden: vec![8], weight_decay: vec![1e-4, 1e-4], max_epochs: 2, ..EnsembleParams::default() };
/// let mut e = Ensemble::new(1, 1, &params.check().unwrap()).unwrap();
/// for t in 0..64 {
///     let x = t as f64 / 32.0 - 1.0;
///     e.observe(&[x], &[3.0 * x + 1.0]);
/// }
/// e.fit();
/// let report = e.last_fit().unwrap();
/// assert_eq!(report.samples, 64);
/// assert!(report.holdout < 64 && report.epochs >= 1);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Transitions in the memory at the fit.
    pub samples: usize,
    /// Of which held out.
    pub holdout: usize,
    /// Epochs run.
    pub epochs: usize,
    /// Best holdout mean squared error of each member.
    pub holdout_mse: Vec<f64>,
    /// Mean Gaussian negative log-likelihood per target value of the holdout under the mixture
    /// `N(μ̄, σ̄²)` of the kept members (nats, `½ log 2π` included).
    pub holdout_nll: f64,
}

/// Everything that changes while the model learns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Learned {
    theta: Vec<f32>,
    adam_m: Vec<f32>,
    adam_v: Vec<f32>,
    adam_t: u64,
    rng: Pcg64,
    scaler: Option<Scaler>,
    /// The stored transitions, flat (see [`MemoryKind`] for which ones).
    memory_x: Vec<f64>,
    memory_y: Vec<f64>,
    /// `Newest`: the slot the next transition overwrites once the memory is full.
    head: usize,
    seen: u64,
    next_fit: u64,
    fits: u64,
    last_fit: Option<FitReport>,
}

/// The whole state of an [`Ensemble`] (serde): restoring it with [`Ensemble::from_state`]
/// continues bit-identically.
///
/// ```
/// use context_detect::PartialModel;
/// use context_ensemble::{Ensemble, EnsembleParams};
/// let params = EnsembleParams { members: 2, hidden: vec![8], weight_decay: vec![1e-4, 1e-4], max_epochs: 2, ..EnsembleParams::default() };
/// let mut e = Ensemble::new(1, 1, &params.check().unwrap()).unwrap();
/// for t in 0..64 {
///     let x = t as f64 / 32.0 - 1.0;
///     e.observe(&[x], &[3.0 * x + 1.0]);
/// }
/// e.fit();
/// let back = Ensemble::from_state(e.state()).unwrap();
/// assert_eq!(back.state(), e.state());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnsembleState {
    format: String,
    params: EnsembleParams,
    input_dim: usize,
    output_dim: usize,
    learned: Learned,
}

const FORMAT: &str = "context-ensemble state v1";

/// A probabilistic ensemble of MLPs predicting a Gaussian over `y` given `x`, learned from the
/// transitions it observes (see the crate documentation for the model and its training).
///
/// ```
/// use context_detect::PartialModel;
/// use context_ensemble::{Ensemble, EnsembleParams};
/// let params = EnsembleParams { first_fit: 1000, max_epochs: 100, ..EnsembleParams::default() };
/// let mut model = Ensemble::new(1, 1, &params.check().unwrap()).unwrap();
/// for k in 0..1000 {
///     let x = ((k * 379) % 1000) as f64 / 500.0 - 1.0;
///     model.observe(&[x], &[x.abs()]); // fitted once the 1000th pair arrives
/// }
/// let (mut mean, mut var) = ([0.0], [0.0]);
/// model.predict(&[0.5], &mut mean, &mut var);
/// assert!((mean[0] - 0.5).abs() < 0.1 && var[0] < 0.01, "{mean:?} {var:?}");
/// ```
#[derive(Debug, Clone)]
pub struct Ensemble {
    cfg: EnsembleValidParams,
    input_dim: usize,
    output_dim: usize,
    layout: Layout,
    learned: Learned,
    device: Device,
    /// Wall time spent fitting (not part of the state).
    fit_time: Duration,
    /// A hash of each stored pair ([`pair_key`]), slot for slot: `forget` scans these instead
    /// of the pairs (derived from the memory, not part of the state).
    keys: Vec<u64>,
}

/// A hash of a pair's bits, `−0` read as `+0`: pairs equal as numbers have equal keys (a pair
/// with a NaN equals nothing, whatever its key).
fn pair_key(x: &[f64], y: &[f64]) -> u64 {
    x.iter().chain(y).fold(0xcbf2_9ce4_8422_2325, |h: u64, &v| {
        (h.rotate_left(5) ^ (v + 0.0).to_bits()).wrapping_mul(0x517c_c1b7_2722_0a95)
    })
}

/// The last slot of `keys` holding `k`: eight keys at a time, so that the compare runs on
/// vector instructions.
fn last_key(keys: &[u64], k: u64) -> Option<usize> {
    let split = keys.len() - keys.len() % 8;
    if let Some(i) = keys[split..].iter().rposition(|&v| v == k) {
        return Some(split + i);
    }
    let chunks = keys[..split].chunks_exact(8);
    for (c, chunk) in chunks.enumerate().rev() {
        if chunk.iter().fold(false, |any, &v| any | (v == k)) {
            return chunk.iter().rposition(|&v| v == k).map(|i| c * 8 + i);
        }
    }
    None
}

impl Ensemble {
    /// An untrained ensemble for inputs of length `input_dim` (at most [`MAX_WIDTH`]) and targets
    /// of length `output_dim` (at most [`MAX_OUTPUT`]).
    pub fn new(input_dim: usize, output_dim: usize, params: &EnsembleValidParams) -> Result<Self, EnsembleError> {
        let bad = |field, reason: String| Err(EnsembleError::InvalidParam { field, reason });
        if !(1..=MAX_WIDTH).contains(&input_dim) {
            return bad(crate::EnsembleParam::InputDim, format!("must be in 1..={MAX_WIDTH}, got {input_dim}"));
        }
        if !(1..=MAX_OUTPUT).contains(&output_dim) {
            return bad(crate::EnsembleParam::OutputDim, format!("must be in 1..={MAX_OUTPUT}, got {output_dim}"));
        }
        let p = params.params();
        let layout = Layout::new(p.members, input_dim, &p.hidden, output_dim);
        let mut rng = Pcg64::seed_from_u64(p.seed);
        let mut theta = vec![0.0; layout.len()];
        layout.init(&mut theta, p.max_logvar, p.min_logvar, &mut rng);
        let n = theta.len();
        Ok(Self {
            input_dim,
            output_dim,
            layout,
            learned: Learned {
                theta,
                adam_m: vec![0.0; n],
                adam_v: vec![0.0; n],
                adam_t: 0,
                rng,
                scaler: None,
                memory_x: Vec::new(),
                memory_y: Vec::new(),
                head: 0,
                seen: 0,
                next_fit: p.first_fit,
                fits: 0,
                last_fit: None,
            },
            device: params.backend().device(),
            keys: Vec::new(),
            cfg: params.clone(),
            fit_time: Duration::ZERO,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &EnsembleParams {
        self.cfg.params()
    }

    /// Fits done so far.
    pub fn fits(&self) -> u64 {
        self.learned.fits
    }

    /// The report of the last fit.
    pub fn last_fit(&self) -> Option<&FitReport> {
        self.learned.last_fit.as_ref()
    }

    /// The scaler of the last fit (`None` before the first).
    pub fn scaler(&self) -> Option<&Scaler> {
        self.learned.scaler.as_ref()
    }

    /// Wall time spent in fits since this value was created or restored (not saved).
    pub fn fit_time(&self) -> Duration {
        self.fit_time
    }

    /// Transitions currently in the memory.
    pub fn memory_len(&self) -> usize {
        self.learned.memory_y.len() / self.output_dim
    }

    /// All parameters, flat (layer by layer, each layer's members together, then the
    /// log-variance bounds).
    pub fn parameters(&self) -> &[f32] {
        &self.learned.theta
    }

    /// Snapshot of the whole model.
    pub fn state(&self) -> EnsembleState {
        EnsembleState {
            format: FORMAT.into(),
            params: self.cfg.params().clone(),
            input_dim: self.input_dim,
            output_dim: self.output_dim,
            learned: self.learned.clone(),
        }
    }

    /// A model restored from [`Ensemble::state`]; a state that does not fit its own
    /// configuration is an error naming the mismatch.
    pub fn from_state(state: EnsembleState) -> Result<Self, EnsembleError> {
        if state.format != FORMAT {
            return Err(EnsembleError::Corrupt(format!("unknown format `{}` (expected `{FORMAT}`)", state.format)));
        }
        let mut model = Self::new(state.input_dim, state.output_dim, &state.params.check()?)?;
        let l = &state.learned;
        let n = model.learned.theta.len();
        for (what, len) in [("theta", l.theta.len()), ("adam_m", l.adam_m.len()), ("adam_v", l.adam_v.len())] {
            if len != n {
                return Err(EnsembleError::Corrupt(format!("`{what}` has {len} values, the configured members {n}")));
            }
        }
        let (dx, dy) = (state.input_dim, state.output_dim);
        let rows = l.memory_y.len() / dy;
        if !l.memory_y.len().is_multiple_of(dy)
            || l.memory_x.len() != rows * dx
            || rows > state.params.capacity
            || l.head >= state.params.capacity
        {
            return Err(EnsembleError::Corrupt("memory does not hold whole transitions within the capacity".into()));
        }
        if let Some(s) = &l.scaler
            && (s.x_mean.len() != dx || s.x_std.len() != dx || s.y_mean.len() != dy || s.y_std.len() != dy)
        {
            return Err(EnsembleError::Corrupt("scaler dimensions do not match the model".into()));
        }
        model.keys =
            (0..rows).map(|i| pair_key(&l.memory_x[i * dx..(i + 1) * dx], &l.memory_y[i * dy..(i + 1) * dy])).collect();
        model.learned = state.learned;
        Ok(model)
    }

    /// Fit the members to the memory now (the schedule calls this by itself from
    /// [`PartialModel::observe`]). Does nothing with fewer than two transitions.
    pub fn fit(&mut self) {
        let start = Instant::now();
        self.fit_inner();
        self.fit_time += start.elapsed();
    }

    fn fit_inner(&mut self) {
        let p = self.cfg.params().clone();
        let (dx, dy, e) = (self.input_dim, self.output_dim, p.members);
        let n = self.memory_len();
        if n < 2 {
            return;
        }
        let (x_mean, x_std) = moments(&self.learned.memory_x, dx);
        let (y_mean, y_std) = moments(&self.learned.memory_y, dy);
        let xs = standardised(&self.learned.memory_x, &x_mean, &x_std);
        let ys = standardised(&self.learned.memory_y, &y_mean, &y_std);
        self.learned.scaler = Some(Scaler { x_mean, x_std, y_mean, y_std });

        let (hold, boot) = split(n, e, &p, &mut self.learned.rng);
        let n_hold = hold.len();
        let (best, epochs) = self.train_members(&xs, &ys, &hold, boot);
        let hold = hold.as_slice();
        let holdout_nll = self.holdout_nll(hold, &xs, &ys);
        self.learned.fits += 1;
        tracing::debug!(fit = self.learned.fits, samples = n, epochs, holdout_nll, "ensemble fit");
        self.learned.last_fit = Some(FitReport { samples: n, holdout: n_hold, epochs, holdout_mse: best, holdout_nll });
    }

    /// Train the members on their bootstrap resamples `boot` (indices into the standardised
    /// `xs`, `ys`), epoch by epoch, evaluating each on the holdout `hold` after every epoch; keep
    /// each member's parameters of its best epoch ([`EarlyStop`]) and stop after `patience`
    /// epochs without improvement. Returns each member's best holdout MSE and the epochs run.
    fn train_members(
        &mut self,
        xs: &[f32],
        ys: &[f32],
        hold: &[usize],
        mut boot: Vec<Vec<usize>>,
    ) -> (Vec<f64>, usize) {
        let p = self.cfg.params().clone();
        let (dx, dy, e) = (self.input_dim, self.output_dim, p.members);
        let n_train = boot.first().map_or(0, Vec::len);
        let mut stop = EarlyStop::new(e);
        let mut best_theta = self.learned.theta.clone();
        let mut grad = vec![0.0f32; self.learned.theta.len()];
        let mut epochs = 0usize;
        let bsz = p.batch_size.min(n_train);
        for _ in 0..p.max_epochs {
            epochs += 1;
            for b in boot.iter_mut() {
                shuffle(b, &mut self.learned.rng);
            }
            for start in (0..n_train).step_by(bsz) {
                let end = (start + bsz).min(n_train);
                let rows = end - start;
                let mut xb = Vec::with_capacity(e * rows * dx);
                let mut yb = Vec::with_capacity(e * rows * dy);
                for b in &boot {
                    for &i in &b[start..end] {
                        xb.extend_from_slice(&xs[i * dx..(i + 1) * dx]);
                        yb.extend_from_slice(&ys[i * dy..(i + 1) * dy]);
                    }
                }
                self.layout.train_step(&self.learned.theta, xb, yb, rows, &self.device, &mut grad);
                for (range, l) in self.layout.weight_ranges() {
                    let decay = p.weight_decay[l] as f32;
                    for i in range {
                        grad[i] += decay * self.learned.theta[i];
                    }
                }
                self.adam(&grad, p.learning_rate);
            }
            let mse = self.holdout_mse(hold, xs, ys);
            let improved = stop.observe(&mse);
            for m in (0..e).filter(|&m| improved[m]) {
                self.layout.copy_member(m, &self.learned.theta, &mut best_theta);
            }
            if improved.contains(&true) {
                let bounds = self.layout.len() - 2 * dy;
                best_theta[bounds..].copy_from_slice(&self.learned.theta[bounds..]);
            } else if stop.since > p.patience {
                break;
            }
        }
        self.learned.theta = best_theta;
        (stop.best, epochs)
    }

    /// Adam with PyTorch's constants (`burn_flat::Adam::PYTORCH`, ε = 10⁻⁸).
    fn adam(&mut self, grad: &[f32], lr: f64) {
        let slots = burn_flat::AdamSlots {
            m: &mut self.learned.adam_m,
            v: &mut self.learned.adam_v,
            t: &mut self.learned.adam_t,
        };
        burn_flat::Adam::PYTORCH.step(&mut self.learned.theta, grad, slots, lr);
    }

    fn holdout_mse(&self, hold: &[usize], xs: &[f32], ys: &[f32]) -> Vec<f64> {
        let (dx, dy) = (self.input_dim, self.output_dim);
        let mut mse = vec![0.0; self.cfg.params().members];
        let mut mu = [0.0f32; MAX_OUTPUT];
        let mut scratch = [0.0f32; 2 * MAX_WIDTH];
        for (m, acc) in mse.iter_mut().enumerate() {
            for &i in hold {
                let x = &xs[i * dx..(i + 1) * dx];
                self.layout.forward_member(&self.learned.theta, m, x, &mut scratch, &mut mu[..dy], None);
                *acc += (0..dy).map(|j| ((mu[j] - ys[i * dy + j]) as f64).powi(2)).sum::<f64>();
            }
            *acc /= (hold.len() * dy) as f64;
        }
        mse
    }

    fn holdout_nll(&self, hold: &[usize], xs: &[f32], ys: &[f32]) -> f64 {
        let (dx, dy) = (self.input_dim, self.output_dim);
        let (mut mean, mut var) = ([0.0f64; MAX_OUTPUT], [0.0f64; MAX_OUTPUT]);
        let mut nll = 0.0;
        for &i in hold {
            let mut epi = [0.0f64; MAX_OUTPUT];
            self.mixture(&xs[i * dx..(i + 1) * dx], &mut mean[..dy], &mut var[..dy], &mut epi[..dy]);
            for j in 0..dy {
                let r = ys[i * dy + j] as f64 - mean[j];
                nll += 0.5 * ((2.0 * std::f64::consts::PI * var[j]).ln() + r * r / var[j]);
            }
        }
        nll / (hold.len() * dy) as f64
    }

    /// Moment-matched mixture at a standardised input, in standardised units; `epi` receives
    /// the members' variance of the mean, `Var_m μ̃_{m,j}`, per dimension.
    fn mixture(&self, xs: &[f32], mean: &mut [f64], var: &mut [f64], epi: &mut [f64]) {
        let dy = self.output_dim;
        let e = self.cfg.params().members;
        let (mut mu, mut lv) = ([0.0f32; MAX_OUTPUT], [0.0f32; MAX_OUTPUT]);
        let (mut s1, mut s2, mut sv) = ([0.0f64; MAX_OUTPUT], [0.0f64; MAX_OUTPUT], [0.0f64; MAX_OUTPUT]);
        let mut scratch = [0.0f32; 2 * MAX_WIDTH];
        for m in 0..e {
            self.layout.forward_member(&self.learned.theta, m, xs, &mut scratch, &mut mu[..dy], Some(&mut lv[..dy]));
            for j in 0..dy {
                let u = mu[j] as f64;
                s1[j] += u;
                s2[j] += u * u;
                sv[j] += (lv[j] as f64).exp();
            }
        }
        let en = e as f64;
        for j in 0..dy {
            mean[j] = s1[j] / en;
            epi[j] = (s2[j] / en - mean[j] * mean[j]).max(0.0);
            var[j] = sv[j] / en + epi[j];
        }
    }

    fn standardise(&self, x: &[f64], out: &mut [f32]) -> bool {
        match &self.learned.scaler {
            Some(s) => {
                for (i, v) in x.iter().enumerate() {
                    out[i] = ((v - s.x_mean[i]) / s.x_std[i]) as f32;
                }
                true
            }
            None => false,
        }
    }

    /// Prediction in the units of `y`; before the first fit `N(0, 1)` with infinite epistemic
    /// uncertainty (the model knows nothing).
    fn predict_units(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) -> f64 {
        let mut xs = [0.0f32; MAX_WIDTH];
        if !self.standardise(x, &mut xs[..self.input_dim]) {
            mean.fill(0.0);
            var.fill(1.0);
            return f64::INFINITY;
        }
        let mut epi = [0.0f64; MAX_OUTPUT];
        self.mixture(&xs[..self.input_dim], mean, var, &mut epi[..self.output_dim]);
        let s = self.learned.scaler.as_ref().expect("standardised above");
        let mut spread = 0.0;
        for j in 0..self.output_dim {
            let sd = s.y_std[j];
            mean[j] = s.y_mean[j] + sd * mean[j];
            var[j] *= sd * sd;
            spread += sd * sd * epi[j];
        }
        spread.sqrt()
    }
}

impl PartialModel for Ensemble {
    fn input_dim(&self) -> usize {
        self.input_dim
    }

    fn output_dim(&self) -> usize {
        self.output_dim
    }

    /// Store the pair (see [`MemoryKind`]) and fit when the schedule says so: at `first_fit`
    /// observations, then each time the count doubles, at most `max_fit_interval` apart.
    fn observe(&mut self, x: &[f64], y: &[f64]) {
        let (dx, dy) = (self.input_dim, self.output_dim);
        let p = self.cfg.params();
        self.learned.seen += 1;
        let n = self.memory_len();
        let slot = if n < p.capacity {
            Some(n)
        } else {
            match p.memory {
                MemoryKind::Newest => {
                    let h = self.learned.head;
                    self.learned.head = (h + 1) % p.capacity;
                    Some(h)
                }
                // Algorithm R: the n-th pair replaces a random slot with probability capacity/n.
                MemoryKind::Reservoir => {
                    let j = self.learned.rng.random_range(0..self.learned.seen) as usize;
                    (j < p.capacity).then_some(j)
                }
            }
        };
        match slot {
            Some(i) if i == n => {
                self.learned.memory_x.extend_from_slice(x);
                self.learned.memory_y.extend_from_slice(y);
                self.keys.push(pair_key(x, y));
            }
            Some(i) => {
                self.learned.memory_x[i * dx..(i + 1) * dx].copy_from_slice(x);
                self.learned.memory_y[i * dy..(i + 1) * dy].copy_from_slice(y);
                self.keys[i] = pair_key(x, y);
            }
            None => {}
        }
        if self.learned.seen >= self.learned.next_fit {
            self.fit();
            let p = self.cfg.params();
            self.learned.next_fit = self.learned.seen + self.learned.seen.min(p.max_fit_interval).max(1);
        }
    }

    /// Remove a stored copy of the pair from the memory, if it holds one (the weights keep what
    /// the last fit learned; the next fit no longer sees it), and count it as not observed.
    fn forget(&mut self, x: &[f64], y: &[f64]) {
        let (dx, dy) = (self.input_dim, self.output_dim);
        // The last slot holding the pair: equal pairs have equal keys, so only slots with the
        // pair's key are compared.
        let k = pair_key(x, y);
        let mut end = self.memory_len();
        let found = loop {
            match last_key(&self.keys[..end], k) {
                Some(i)
                    if self.learned.memory_x[i * dx..(i + 1) * dx] == *x
                        && self.learned.memory_y[i * dy..(i + 1) * dy] == *y =>
                {
                    break Some(i);
                }
                Some(i) => end = i,
                None => break None,
            }
        };
        if let Some(i) = found {
            // Move the last slot into the hole: the memory stays compact.
            for (mem, d) in [(&mut self.learned.memory_x, dx), (&mut self.learned.memory_y, dy)] {
                let last = mem.len() - d;
                mem.copy_within(last.., i * d);
                mem.truncate(last);
            }
            self.keys.swap_remove(i);
            self.learned.head = 0;
        }
        self.learned.seen = self.learned.seen.saturating_sub(1);
    }

    /// The mixture `N(μ̄, σ̄²)`: `μ̄ = mean_m μ_m`, `σ̄² = mean_m(μ_m² + σ_m²) − μ̄²` (MBCD's
    /// `get_logprob2`; its `+ 10⁻⁶` is the detector's `variance_epsilon`).
    fn predict(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) {
        self.predict_units(x, mean, var);
    }

    fn predict_with_epistemic(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) -> f64 {
        self.predict_units(x, mean, var)
    }

    /// `‖std_m μ_m‖` over the members, in the units of `y`.
    fn epistemic(&self, x: &[f64]) -> f64 {
        let (mut mean, mut var) = ([0.0f64; MAX_OUTPUT], [0.0f64; MAX_OUTPUT]);
        self.predict_units(x, &mut mean[..self.output_dim], &mut var[..self.output_dim])
    }

    /// Pairs observed and not forgotten (including those that left the memory).
    fn samples(&self) -> u64 {
        self.learned.seen
    }
}

#[cfg(test)]
mod tests;
