//! The high-confidence MCUSUM detector (Alegre, Bazzan & da Silva 2021, as their public code
//! `mbcd/mbcd.py` runs it; docs/context-detection.md).
//!
//! For each transition `(x, y)` and each known context `k` with predictive Gaussian
//! `N(μ_k(x), diag σ_k²(x) + ε)` over the likelihood dimensions `D` (`d = |D|`):
//!
//! ```text
//!     ℓ_k   = log( N(y_D; μ_k, σ_k²) + φ )                                  (φ = 10⁻⁸ floor)
//!     ℓ_new = log( exp(−½ [d log 2π + Σ_{j∈D} log σ_{c,j}² + d κ²]) + φ )
//!     W_k   ← max(0, W_k + ℓ_k − ℓ_c)   (k ≠ c),     W_new ← max(0, W_new + ℓ_new − ℓ_c)
//! ```
//!
//! computed stably as `log(e^a + e^b)`. `ℓ_new` is the density of the current model `κ`
//! standard deviations away in every dimension: a transition that the current model explains
//! worse than that counts for an unseen context. The statistics move only while the gate is
//! open — the current model is trusted: epistemic uncertainty `u_c < σ_max` and `n_c > N_min`
//! samples — and are frozen, not reset, while it is closed. When `max W > h` the detector
//! switches to the argmax (a tie goes to the new context) and reports the change point, the
//! first transition after the winner's statistic was last zero (Page's estimate); a new context gets a fresh model
//! (its policy starts as a copy of the current one, which is the caller's business); all `W`
//! are reset; the old context's model forgets its last `n` transitions (they most likely came
//! after the true change); the triggering transition belongs to the new context. A known context
//! that recurs is re-selected.
//!
//! Without the floor and with exact models this is Page's CUSUM on log-likelihood ratios:
//! false-alarm run length `≥ e^h` (Lorden), mean delay `≈ h / KL` (see [`crate::calibration`]);
//! for `W_new` the bound is `e^{θ* h}` with the tilt root `θ*` of [`crate::tradeoff`].
//!
//! Three options make it fit a stream one knows nothing about (on by default, off in
//! [`DetectorParams::mbcd`]); three more are off in both: one measures the floors in each
//! context's own units, two let a young context hand back:
//!
//! * **`standardise`** — every likelihood is measured in units of each target's running standard
//!   deviation `s_j` (Welford, over every observation before the current one): with
//!   `r_j = (y_j − μ_j)/s_j` and `ṽ_j = σ_j²/s_j² + ε`, `ℓ = log(N(r; 0, ṽ) + φ)`. Differences
//!   `ℓ_k − ℓ_c` are unchanged where `ε` and `φ` do not matter; what changes is that `ε` and `φ`
//!   are now fractions of the stream's own scale, so multiplying the stream by any constant
//!   changes nothing.
//! * **`forget_after_change`** — the old model forgets the transitions from the estimated change
//!   point `change_at` on (at most `forget_on_switch`), rather than always the last
//!   `forget_on_switch`: on segments shorter than that the fixed rule would empty the model, and
//!   the context could never be recognised when it recurs.
//! * **`hold_while_suspect`** — while any statistic is above zero, the transitions are held back
//!   from the current model (at most `forget_on_switch`; a full buffer commits its oldest). When
//!   every statistic is back at zero they are committed to it; on a switch, those before
//!   `change_at` go to the old model and the rest to the context switched to. A young model
//!   that learned every transition at once would absorb the very change it should detect: its
//!   mean moves toward the new level and its variance inflates, and the evidence stops growing.
//! * **`context_scale`** (off in both) — `ε` and `φ` in units of each context's own spread
//!   `s_k` (the running standard deviation of the targets observed while `k` was current; the
//!   stream's while it has seen fewer than two): `ℓ_k = log(N(y; μ_k, σ_k² + ε s_k²) + φ/Π_j s_kj)`
//!   in the stream's units, so the models stay comparable. A context whose spread is far below
//!   another's keeps its own resolution: with `standardise` alone, `ε` is a fraction of the
//!   whole stream's variance, and in a narrow context every change below about `κ√ε` times the
//!   whole stream's spread is hidden (tests/context_scale.rs). With `scale_by_residuals`, `s_k²`
//!   is the mean square of `k`'s own model's prequential residuals instead. The price: `ℓ_new`
//!   is the current model's `κ`-outlier density, so once two contexts' predictive variances
//!   differ by more than `e^{κ² − 1}`, a return from the narrow one to the wide one opens a
//!   context (an absolute floor above both spreads hides this).
//! * **`recognise_while_untrusted`** — while the gate is closed, every other context `k` whose
//!   own model is trusted (`n_k > N_min`) tests whether the stream is its own again:
//!
//!   ```text
//!       ℓ_new^(k) = log( exp(−½ [d log 2π + Σ_{j∈D} log σ_{k,j}² + d κ²]) + φ )
//!       W_k ← max(0, W_k + ℓ_k − ℓ_new^(k)),     switch to k when W_k > h
//!   ```
//!
//!   — `W_new`'s test turned round: `k` explains the transition better than it would explain one
//!   `κ` standard deviations off. Under `k`'s law the increment averages `½ d (κ² − 1)`; under
//!   another it is as negative as that law is far. MBCD freezes every statistic until the
//!   current model has `N_min` samples, so a context opened at a passing disturbance (a false
//!   alarm, a robot astride a shoreline) holds the agent for `N_min` steps even when the stream
//!   is a known context's again; with this rule it hands back within `≈ 2h / (d (κ² − 1))` steps.
//! * **`reuse_untrusted`** — while some context has at most `N_min` samples, an alarm of `W_new`
//!   re-selects the youngest such context instead of creating another (one unknown world at a
//!   time). With recognition alone, a stream alternating between a known context and something
//!   new opens a context at every alternation.

mod buffers;
mod likelihood;
mod recognise;
mod state;

pub use state::DetectorState;

use likelihood::Scale;

use crate::params::DetectorValidParams;
use crate::{DetectError, DetectorParams, PartialModel};

/// What one observation did.
///
/// ```
/// use context_detect::{Detector, DetectorParams, Event, FixedGaussian};
/// let proto = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
/// let params = DetectorParams { threshold: 5.0, min_samples: 0, sigma_max: f64::INFINITY, ..DetectorParams::mbcd() };
/// let mut det = Detector::new(params.check().unwrap(), proto).unwrap();
/// assert_eq!(det.observe(&[0.0], &[0.1]).unwrap(), Event::Stay);
/// let events: Vec<Event> = (0..20).map(|_| det.observe(&[0.0], &[8.0]).unwrap()).collect();
/// let created = events.iter().find(|e| matches!(e, Event::Created { .. })).unwrap();
/// assert_eq!(created.name(), "new");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Event {
    /// No change detected.
    Stay,
    /// Switched to the known context `to`.
    Switched {
        /// Previous context.
        from: usize,
        /// The recurring context now active.
        to: usize,
        /// Estimated change point: the index (0-based, counting every observation) of the
        /// first transition after the winning statistic `W_to` was last zero.
        change_at: u64,
    },
    /// Created the new context `id` (ids count up from 0) and switched to it.
    Created {
        /// Previous context.
        from: usize,
        /// The new context.
        id: usize,
        /// Estimated change point: the index of the first transition after `W_new` was last
        /// zero.
        change_at: u64,
    },
}

impl Event {
    /// `none`, `switch` or `new` (the `microbot detect` spelling).
    pub fn name(&self) -> &'static str {
        match self {
            Event::Stay => "none",
            Event::Switched { .. } => "switch",
            Event::Created { .. } => "new",
        }
    }
}

/// A snapshot of the detector's statistics after the last observation (for plots of W).
///
/// ```
/// use context_detect::{Detector, DetectorParams, FixedGaussian};
/// let proto = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
/// let det = Detector::new(DetectorParams::mbcd().check().unwrap(), proto).unwrap();
/// let s = det.statistics();
/// assert_eq!((s.w, s.w_max()), (&[0.0][..], 0.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Statistics<'a> {
    /// `W_k` for every known context (0 for the current one).
    pub w: &'a [f64],
    /// `W_new`.
    pub w_new: f64,
    /// `ℓ_k` of the last transition for every known context.
    pub log_lik: &'a [f64],
    /// `ℓ_new` of the last transition.
    pub log_lik_new: f64,
    /// Whether the gate was open for the last transition.
    pub gate_open: bool,
}

impl Statistics<'_> {
    /// `max(W_new, max_k W_k)`.
    pub fn w_max(&self) -> f64 {
        self.w.iter().copied().fold(self.w_new, f64::max)
    }
}

/// The detector, generic over the partial model (new contexts start from a clone of the
/// prototype).
///
/// ```
/// use context_detect::{Detector, DetectorParams, Event, FixedGaussian};
/// // Two known contexts, N(0, 1) (current) and N(3, 1); a stream from the second.
/// let params = DetectorParams { threshold: 10.0, density_floor: None, ..DetectorParams::mbcd() };
/// let proto = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
/// let mut det = Detector::with_models(params.check().unwrap(), proto.clone(), vec![proto, FixedGaussian::new(1, vec![3.0], vec![1.0]).unwrap()]).unwrap();
/// let mut events = vec![];
/// for _ in 0..5 {
///     events.push(det.observe(&[0.0], &[3.0]).unwrap());
/// }
/// assert_eq!(events[..2], [Event::Stay, Event::Stay]);
/// // 3 × 4.5 nats > 10; W_1 was zero before the first observation, so the change is at 0.
/// assert_eq!(events[2], Event::Switched { from: 0, to: 1, change_at: 0 });
/// assert_eq!(det.current(), 1);
/// ```
#[derive(Debug, Clone)]
pub struct Detector<M> {
    params: DetectorValidParams,
    prototype: M,
    models: Vec<M>,
    /// Everything that evolves besides the models (saved as it is in [`DetectorState`]).
    cusum: Cusum,
    dims: Vec<usize>,
    mean: Vec<f64>,
    var: Vec<f64>,
    /// The current model's prequential residual of the transition being observed
    /// (`scale_by_residuals`).
    residual: Vec<f64>,
}

/// The detector's evolving state besides its models.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Cusum {
    current: usize,
    /// `W_k` per context.
    w: Vec<f64>,
    w_new: f64,
    /// The last step's `ℓ_k` and `ℓ_new`.
    ll: Vec<f64>,
    ll_new: f64,
    gate_open: bool,
    /// Ring buffer of the current context's last transitions (x then y, flat).
    recent: Vec<f64>,
    recent_len: usize,
    recent_head: usize,
    steps: u64,
    /// Per context (and for `W_new`): the index of the first observation after the statistic
    /// was last zero (0 while it has not left zero since the start).
    since_zero: Vec<u64>,
    since_zero_new: u64,
    /// Running moments of every target (used only with `standardise` or `context_scale`;
    /// empty in states saved before the option existed).
    #[serde(default)]
    scale: Scale,
    /// With `context_scale`: per context, the running moments of the targets observed while it
    /// was current (empty without the option, and so not written).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    context_scales: Vec<Scale>,
    /// Transitions held back from the current model while a statistic is above zero (x then y,
    /// flat, oldest first; `hold_while_suspect`).
    #[serde(default)]
    held: Vec<f64>,
    #[serde(default)]
    held_len: usize,
}

impl<M: PartialModel + Clone> Detector<M> {
    /// A detector with one fresh context (id 0) cloned from `prototype`.
    pub fn new(params: DetectorValidParams, prototype: M) -> Result<Self, DetectError> {
        let first = prototype.clone();
        Self::with_models(params, prototype, vec![first])
    }

    /// A detector that already knows `models` (context `i` = `models[i]`; context 0 is current).
    pub fn with_models(params: DetectorValidParams, prototype: M, models: Vec<M>) -> Result<Self, DetectError> {
        let (dx, dy) = (prototype.input_dim(), prototype.output_dim());
        if models.is_empty() {
            return Err(DetectError::InvalidParam {
                field: crate::DetectParam::Models,
                reason: "at least one context is needed".into(),
            });
        }
        if let Some(m) = models.iter().find(|m| m.input_dim() != dx || m.output_dim() != dy) {
            return Err(DetectError::Dimension { what: "model", expected: dy, got: m.output_dim() });
        }
        let dims: Vec<usize> = params.params().likelihood_on.clone().unwrap_or_else(|| (0..dy).collect());
        if let Some(&j) = dims.iter().find(|&&j| j >= dy) {
            return Err(DetectError::InvalidParam {
                field: crate::DetectParam::LikelihoodOn,
                reason: format!("target dimension {j} does not exist (targets have {dy} dimensions)"),
            });
        }
        let k = models.len();
        let cap = params.params().forget_on_switch;
        Ok(Self {
            prototype,
            cusum: Cusum {
                current: 0,
                w: vec![0.0; k],
                w_new: 0.0,
                ll: vec![0.0; k],
                ll_new: 0.0,
                gate_open: false,
                recent: vec![0.0; cap * (dx + dy)],
                recent_len: 0,
                recent_head: 0,
                steps: 0,
                since_zero: vec![0; k],
                since_zero_new: 0,
                scale: Scale::new(dy),
                context_scales: if params.params().context_scale { vec![Scale::new(dy); k] } else { vec![] },
                held: Vec::with_capacity(cap * (dx + dy)),
                held_len: 0,
            },
            dims,
            mean: vec![0.0; dy],
            var: vec![0.0; dy],
            residual: vec![0.0; dy],
            models,
            params,
        })
    }

    /// The active context.
    pub fn current(&self) -> usize {
        self.cusum.current
    }

    /// Number of contexts known.
    pub fn n_contexts(&self) -> usize {
        self.models.len()
    }

    /// The partial model of context `k`.
    pub fn model(&self, k: usize) -> &M {
        &self.models[k]
    }

    /// Whether context `k`'s model has seen enough of its context to be trusted: more than
    /// `min_samples` samples (the gate's count; the gate also asks `u < σ_max` at each input).
    /// The rules that let a young context hand back (`recognise_while_untrusted`,
    /// `reuse_untrusted`) tell trusted from young by it.
    ///
    /// ```
    /// use context_detect::{Detector, DetectorParams, LinearGaussian, LinearParams};
    /// let proto = LinearGaussian::gaussian(1, LinearParams::default().check().unwrap()).unwrap();
    /// let mut det = Detector::new(DetectorParams { min_samples: 2, ..DetectorParams::mbcd() }.check().unwrap(), proto).unwrap();
    /// for _ in 0..2 {
    ///     det.observe(&[], &[0.0]).unwrap();
    /// }
    /// assert!(!det.has_samples_to_trust(0), "two samples, not more than two");
    /// det.observe(&[], &[0.0]).unwrap();
    /// assert!(det.has_samples_to_trust(0));
    /// ```
    pub fn has_samples_to_trust(&self, k: usize) -> bool {
        self.models[k].samples() > self.params.params().min_samples
    }

    /// The validated parameters.
    pub fn params(&self) -> &DetectorParams {
        self.params.params()
    }

    /// Run on with `params`: the models, statistics and buffers stay as they are (a constant
    /// swept on a trained detector). `forget_on_switch` sizes the buffers of recent and held
    /// transitions, so it must stay as it is; `likelihood_on` must name target dimensions.
    ///
    /// ```
    /// use context_detect::{Detector, DetectorParams, Features, LinearGaussian, LinearParams};
    /// let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    /// let mut det = Detector::new(DetectorParams::mbcd().check().unwrap(), proto).unwrap();
    /// det.set_params(DetectorParams { threshold: 5.0, ..DetectorParams::mbcd() }.check().unwrap()).unwrap();
    /// assert_eq!(det.params().threshold, 5.0);
    /// let other_buffers = DetectorParams { forget_on_switch: 7, ..DetectorParams::mbcd() }.check().unwrap();
    /// assert!(det.set_params(other_buffers).is_err());
    /// ```
    pub fn set_params(&mut self, params: DetectorValidParams) -> Result<(), DetectError> {
        let old = self.params.params().forget_on_switch;
        if params.params().forget_on_switch != old {
            return Err(DetectError::InvalidParam {
                field: crate::DetectParam::ForgetOnSwitch,
                reason: format!("sizes the detector's buffers: it stays {old} on a running detector"),
            });
        }
        let dy = self.prototype.output_dim();
        let dims: Vec<usize> = params.params().likelihood_on.clone().unwrap_or_else(|| (0..dy).collect());
        if let Some(&j) = dims.iter().find(|&&j| j >= dy) {
            return Err(DetectError::InvalidParam {
                field: crate::DetectParam::LikelihoodOn,
                reason: format!("target dimension {j} does not exist (targets have {dy} dimensions)"),
            });
        }
        self.dims = dims;
        // Per-context moments start where the option starts (a running detector learns them from
        // here on), and go where it goes.
        if !params.params().context_scale {
            self.cusum.context_scales.clear();
        } else if self.cusum.context_scales.is_empty() {
            self.cusum.context_scales = vec![Scale::new(dy); self.models.len()];
        }
        self.params = params;
        Ok(())
    }

    /// Statistics after the last observation.
    pub fn statistics(&self) -> Statistics<'_> {
        Statistics {
            w: &self.cusum.w,
            w_new: self.cusum.w_new,
            log_lik: &self.cusum.ll,
            log_lik_new: self.cusum.ll_new,
            gate_open: self.cusum.gate_open,
        }
    }

    /// Observations processed so far.
    pub fn steps(&self) -> u64 {
        self.cusum.steps
    }

    fn check(&self, x: &[f64], y: &[f64]) -> Result<(), DetectError> {
        let (dx, dy) = (self.prototype.input_dim(), self.prototype.output_dim());
        if x.len() != dx {
            return Err(DetectError::Dimension { what: "input", expected: dx, got: x.len() });
        }
        if y.len() != dy {
            return Err(DetectError::Dimension { what: "target", expected: dy, got: y.len() });
        }
        for (what, v) in [("input", x), ("target", y)] {
            if let Some((index, &value)) = v.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(DetectError::NonFinite { what, index, value });
            }
        }
        Ok(())
    }

    /// Process one transition: update the statistics (if the gate is open), switch if one
    /// exceeds the threshold, then add the transition to the (possibly new) current model.
    pub fn observe(&mut self, x: &[f64], y: &[f64]) -> Result<Event, DetectError> {
        self.check(x, y)?;
        let t = self.cusum.steps;
        self.cusum.steps += 1;
        let raw = self.params.params();
        let (sigma_max, kappa) = (raw.sigma_max, raw.kappa);
        let c = self.cusum.current;
        let mut event = Event::Stay;
        // The current model's prediction serves both the gate and ℓ_c.
        let u = self.models[c].predict_with_epistemic(x, &mut self.mean, &mut self.var);
        for ((r, y), m) in self.residual.iter_mut().zip(y).zip(&self.mean) {
            *r = y - m;
        }
        self.cusum.gate_open = self.has_samples_to_trust(c) && u < sigma_max;
        if self.cusum.gate_open {
            let (lc, base_c) = self.log_lik_of_prediction(c, y);
            let d = self.dims.len() as f64;
            self.cusum.ll[c] = lc;
            self.cusum.ll_new = self.floor(c, -0.5 * (base_c + d * kappa * kappa));
            for k in 0..self.models.len() {
                if k != c {
                    let (lk, _) = self.log_lik(k, x, y);
                    self.cusum.ll[k] = lk;
                    self.cusum.w[k] = (self.cusum.w[k] + lk - lc).max(0.0);
                }
            }
            let can_create = self.params.params().max_contexts.is_none_or(|m| self.models.len() < m);
            if can_create {
                self.cusum.w_new = (self.cusum.w_new + self.cusum.ll_new - lc).max(0.0);
            }
            let h = self.params.threshold();
            let (mut best, mut best_w) = (None, self.cusum.w_new);
            for (k, &wk) in self.cusum.w.iter().enumerate() {
                if k != c && wk > best_w {
                    best = Some(k);
                    best_w = wk;
                }
            }
            if best_w > h {
                // With `reuse_untrusted`, the youngest context not yet trusted takes a
                // new-context alarm (never the current one: the gate is open, it is trusted).
                let young = || {
                    let reuse = self.params.params().reuse_untrusted;
                    (0..self.models.len()).rev().find(|&k| reuse && !self.has_samples_to_trust(k))
                };
                event = match best {
                    None if let Some(k) = young() => {
                        Event::Switched { from: c, to: k, change_at: self.cusum.since_zero_new }
                    }
                    None if can_create => {
                        let id = self.models.len();
                        self.models.push(self.prototype.clone());
                        self.cusum.w.push(0.0);
                        self.cusum.ll.push(0.0);
                        self.cusum.since_zero.push(t + 1);
                        if !self.cusum.context_scales.is_empty() {
                            self.cusum.context_scales.push(Scale::new(self.prototype.output_dim()));
                        }
                        Event::Created { from: c, id, change_at: self.cusum.since_zero_new }
                    }
                    None => Event::Stay,
                    Some(k) => Event::Switched { from: c, to: k, change_at: self.cusum.since_zero[k] },
                };
                if let Event::Switched { to: next, change_at, .. } | Event::Created { id: next, change_at, .. } = event
                {
                    self.switch_to(next, t, change_at);
                }
            }
        } else if raw.recognise_while_untrusted {
            event = self.recognise(x, y, t);
        }
        // Every statistic at zero now (all of them after a switch) restarts its change point.
        for (k, &w) in self.cusum.w.iter().enumerate() {
            if w == 0.0 {
                self.cusum.since_zero[k] = t + 1;
            }
        }
        if self.cusum.w_new == 0.0 {
            self.cusum.since_zero_new = t + 1;
        }
        let suspect = self.cusum.w_new > 0.0 || self.cusum.w.iter().any(|&w| w > 0.0);
        if event == Event::Stay && suspect && self.params.params().hold_while_suspect {
            self.hold(x, y);
        } else {
            // Evidence back at zero: what was held is the current context's after all.
            self.commit_held(self.cusum.held_len, true);
            self.models[self.cusum.current].observe(x, y);
            self.remember(x, y);
        }
        let raw = self.params.params();
        if raw.standardise || raw.context_scale {
            self.cusum.scale.push(y);
        }
        if raw.scale_by_residuals {
            // The model's error where the transition is its context's beyond doubt.
            if event == Event::Stay
                && !suspect
                && let Some(own) = self.cusum.context_scales.get_mut(c)
            {
                own.push(&self.residual);
            }
        } else if let Some(own) = self.cusum.context_scales.get_mut(self.cusum.current) {
            own.push(y);
        }
        Ok(event)
    }

    /// Make `next` current at step `t` (the triggering transition, not yet observed), the change
    /// estimated at `change_at`. The old model forgets what it learned from `change_at` on (with
    /// `forget_after_change`; else its last `forget_on_switch`); of the held transitions, those
    /// before `change_at` go to the old model, the others to `next`.
    fn switch_to(&mut self, next: usize, t: u64, change_at: u64) {
        let held = self.cusum.held_len as u64;
        let first_held = t - held;
        let forget = if self.params.params().forget_after_change {
            usize::try_from(first_held.saturating_sub(change_at)).unwrap_or(usize::MAX)
        } else {
            usize::MAX
        };
        let before = usize::try_from(change_at.saturating_sub(first_held).min(held)).unwrap_or(usize::MAX);
        let (dx, dy) = (self.prototype.input_dim(), self.prototype.output_dim());
        let cap = self.params.params().forget_on_switch;
        let stride = dx + dy;
        let old = self.cusum.current;
        for i in 0..self.cusum.recent_len.min(forget) {
            let slot = (self.cusum.recent_head + cap - 1 - i) % cap;
            let rec = &self.cusum.recent[slot * stride..(slot + 1) * stride];
            self.models[old].forget(&rec[..dx], &rec[dx..]);
        }
        self.cusum.recent_len = 0;
        self.cusum.recent_head = 0;
        // Held transitions before the change are the old context's (its buffer of recent
        // transitions is done with); the rest came after it and are `next`'s.
        self.commit_held(before, false);
        self.cusum.w.iter_mut().for_each(|w| *w = 0.0);
        self.cusum.w_new = 0.0;
        self.cusum.current = next;
        self.commit_held(self.cusum.held_len, true);
    }
}
