//! Bayesian linear-Gaussian regression on a feature map, fitted by recursive least squares.
//!
//! With features `φ(x) ∈ ℝᵖ` and independent outputs `y_j = w_jᵀ φ(x) + ε_j`,
//! `ε_j ~ N(0, σ_j²)`, and a Gaussian prior `w_j ~ N(0, σ_j² / λ₀ I)`, the posterior after `n`
//! pairs is
//!
//! ```text
//!     Λ = λ₀ I + Σ φ φᵀ,    P = Λ⁻¹,    W = P Σ φ yᵀ,
//!     predictive:  y_j | x ~ N(w_jᵀ φ,  σ_j² (1 + φᵀ P φ)),
//! ```
//!
//! and `σ_j²` is estimated from the regularised residual sum `S_j = Σ y_j² − b_jᵀ w_j`
//! (`b_j = Σ φ y_j`) as `σ_j² = max(floor, (S_j + n₀ s₀) / (n + n₀))`. An observation updates `P`
//! and `W` by the Sherman–Morrison (RLS) recursion in `O(p²)`, and `S_j += e_j² / (1 + φᵀPφ)`
//! with `e_j` the a-priori error. Forgetting a pair subtracts it from the sufficient statistics
//! `(Λ, Σ φ yᵀ, Σ y²)` and refactorises `Λ` with faer (Cholesky), which also runs every
//! `refresh_every` updates to keep round-off from accumulating. The epistemic uncertainty is the
//! posterior standard deviation of the mean, `sqrt(mean_j σ_j² · φᵀPφ)`.

mod features;
mod state;

pub use features::{FeatureFn, Features, MAX_FEATURES};
pub use state::LinearState;

pub(crate) use features::monomial_count;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Mat, Par};
use serde::{Deserialize, Serialize};

use crate::{DetectError, PartialModel};
use features::{Map, Monomials};

/// A prior precision for [`LinearGaussian::gaussian`] that makes the learned mean and variance
/// those of the sample for any offset a stream is likely to have: the prior adds `λ₀ ȳ²` to the
/// residual sum `n σ²`, negligible while `|ȳ|/σ ≪ √(n/λ₀) = 1000 √n`. With one constant feature the
/// prior regularises nothing, and `P = 1/(λ₀ + n)` stays well conditioned.
///
/// ```
/// use context_detect::{GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams, PartialModel};
/// let p = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
/// let mut g = LinearGaussian::gaussian(1, p.check().unwrap()).unwrap();
/// for y in [1000.0, 1002.0, 998.0, 1000.0] {
///     g.observe(&[], &[y]);
/// }
/// let (mut mean, mut var) = ([0.0], [0.0]);
/// g.predict(&[], &mut mean, &mut var);
/// assert!((mean[0] - 1000.0).abs() < 1e-3, "the sample mean, {}", mean[0]);
/// ```
pub const GAUSSIAN_PRIOR_PRECISION: f64 = 1e-6;

/// Hyper-parameters of a [`LinearGaussian`] model (serde).
///
/// ```
/// use context_detect::LinearParams;
/// let p: LinearParams = toml::from_str("prior_precision = 0.01").unwrap();
/// assert_eq!(p, LinearParams { prior_precision: 0.01, ..LinearParams::default() });
/// assert!(LinearParams { prior_variance: -1.0, ..p }.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinearParams {
    /// Prior precision `λ₀` of the weights (default 1e-3).
    pub prior_precision: f64,
    /// Prior noise variance `s₀` (default 1).
    pub prior_variance: f64,
    /// Prior pseudo-count `n₀` of that variance (default 0: the residuals alone, once there are
    /// any — a unit prior variance would swamp targets as small as a micro-robot's reward).
    pub prior_count: f64,
    /// Smallest noise variance (default 1e-8).
    pub variance_floor: f64,
    /// Refactorise `Λ` every this many updates (default 4096).
    pub refresh_every: u64,
}

impl LinearParams {
    /// The parameters, validated: `λ₀`, `s₀` and the floor finite and > 0, `n₀` finite and ≥ 0,
    /// `refresh_every ≥ 1` ([`LinearGaussian::new`] checks them so).
    ///
    /// ```
    /// use context_detect::LinearParams;
    /// assert!(LinearParams::default().check().is_ok());
    /// let bad = LinearParams { prior_precision: 0.0, ..LinearParams::default() };
    /// assert!(bad.check().unwrap_err().to_string().contains("prior_precision"));
    /// ```
    pub fn check(self) -> Result<LinearValidParams, DetectError> {
        let bad = |field, reason: String| Err(DetectError::InvalidParam { field, reason });
        for (field, v) in [
            (crate::DetectParam::PriorPrecision, self.prior_precision),
            (crate::DetectParam::PriorVariance, self.prior_variance),
            (crate::DetectParam::VarianceFloor, self.variance_floor),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, format!("must be finite and > 0, got {v}"));
            }
        }
        if !(self.prior_count.is_finite() && self.prior_count >= 0.0) {
            return bad(crate::DetectParam::PriorCount, format!("must be finite and ≥ 0, got {}", self.prior_count));
        }
        if self.refresh_every == 0 {
            return bad(crate::DetectParam::RefreshEvery, "must be ≥ 1".into());
        }
        Ok(LinearValidParams(self))
    }
}

/// Validated [`LinearParams`] (from [`LinearParams::check`]; what [`LinearGaussian::new`] takes).
///
/// ```
/// use context_detect::{Features, LinearGaussian, LinearParams, LinearValidParams};
/// let p: LinearValidParams = LinearParams::default().check().unwrap();
/// assert!(LinearGaussian::new(1, 1, Features::Raw, p).is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearValidParams(LinearParams);

impl LinearValidParams {
    /// The parameters as written (every field checked).
    pub fn params(&self) -> &LinearParams {
        &self.0
    }
}

impl Default for LinearValidParams {
    fn default() -> Self {
        LinearParams::default().check().expect("the default priors are valid")
    }
}

impl Default for LinearParams {
    fn default() -> Self {
        Self { prior_precision: 1e-3, prior_variance: 1.0, prior_count: 0.0, variance_floor: 1e-8, refresh_every: 4096 }
    }
}

/// Bayesian linear-Gaussian regression (see the module documentation).
///
/// ```
/// use context_detect::{Features, LinearGaussian, LinearParams, PartialModel};
/// let mut m = LinearGaussian::new(1, 1, Features::Polynomial { degree: 2 }, LinearParams::default().check().unwrap()).unwrap();
/// for k in 0..200 {
///     let x = k as f64 / 100.0 - 1.0;
///     m.observe(&[x], &[1.0 + 2.0 * x * x]);
/// }
/// let (mut mu, mut var) = ([0.0], [0.0]);
/// m.predict(&[0.5], &mut mu, &mut var);
/// assert!((mu[0] - 1.5).abs() < 1e-3); // the weak prior (λ₀ = 1e-3) shrinks a little
/// // Epistemic spread of the mean: σ² φᵀPφ with σ² ≈ s₀/(n+1) for noise-free data.
/// assert!(m.epistemic(&[0.5]) < 0.01);
/// ```
#[derive(Clone)]
pub struct LinearGaussian {
    /// Everything learned: `Λ` (p×p, row-major), `P = Λ⁻¹` (only the upper triangle kept
    /// current), `W` (p×d), `Σ φ yᵀ` (p×d), `Σ y²`, the residual sums `S_j`, the counts, and the
    /// features observed but not yet added to `Λ` (`p × PENDING`, feature-major).
    state: LinearState,
    map: Map,
    scratch: std::cell::RefCell<Scratch>,
    /// The Cholesky factor, right-hand sides and faer's workspace of [`Self::refresh`], sized
    /// once.
    chol: Refactor,
}

/// Workspace of a refactorisation: `L` (p×p), `[I | B]` (p×(p+d)) and faer's scratch.
struct Refactor {
    l: Mat<f64>,
    rhs: Mat<f64>,
    mem: MemBuffer,
}

impl Refactor {
    fn new(p: usize, d: usize) -> Self {
        let req = llt::factor::cholesky_in_place_scratch::<f64>(p, Par::Seq, Default::default())
            .or(llt::solve::solve_in_place_scratch::<f64>(p, p + d, Par::Seq));
        Self { l: Mat::zeros(p, p), rhs: Mat::zeros(p, p + d), mem: MemBuffer::new(req) }
    }
}

impl Clone for Refactor {
    fn clone(&self) -> Self {
        Self::new(self.l.nrows(), self.rhs.ncols() - self.l.nrows())
    }
}

/// Feature rows batched before `Λ += ΦᵀΦ`.
const PENDING: usize = 32;

#[derive(Clone)]
struct Scratch {
    phi: Vec<f64>,
    pphi: Vec<f64>,
    e: Vec<f64>,
    /// `x` whose `φ`, `Pφ` and `φᵀPφ` are in `phi`, `pphi` and `s` (valid until `P` changes), so
    /// that `observe` after `predict_with_epistemic` at the same `x` reuses them.
    cached_x: Vec<f64>,
    cached: bool,
    s: f64,
}

impl std::fmt::Debug for LinearGaussian {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinearGaussian")
            .field("inputs", &self.state.inputs)
            .field("outputs", &self.state.outputs)
            .field("features", &self.state.p)
            .field("samples", &self.state.n)
            .finish_non_exhaustive()
    }
}

impl LinearGaussian {
    /// A fresh model (the prior) for `inputs`-dimensional `x` and `outputs`-dimensional `y`.
    /// With `inputs = 0` every feature map is the constant `φ = (1)`: see
    /// [`LinearGaussian::gaussian`].
    pub fn new(
        inputs: usize,
        outputs: usize,
        features: Features,
        params: LinearValidParams,
    ) -> Result<Self, DetectError> {
        let bad = |field, reason: String| Err(DetectError::InvalidParam { field, reason });
        if outputs == 0 {
            return bad(crate::DetectParam::Outputs, "a model needs ≥ 1 output".into());
        }
        let params = *params.params();
        let too_many = |what: &str, p: usize| {
            bad(
                crate::DetectParam::Features,
                format!("{what} give {p} features, more than the {MAX_FEATURES} a model can hold (its p × p matrices)"),
            )
        };
        let (p, map) = match features {
            Features::Raw if inputs + 1 > MAX_FEATURES => return too_many(&format!("{inputs} raw inputs"), inputs + 1),
            Features::Raw => (inputs + 1, Map::Raw),
            Features::Polynomial { degree } => {
                if degree > 8 {
                    return bad(crate::DetectParam::Degree, format!("must be ≤ 8, got {degree}"));
                }
                let count = monomial_count(inputs, degree);
                if count > MAX_FEATURES {
                    let shown = if count == usize::MAX { "more than 2⁶⁴".to_string() } else { count.to_string() };
                    return bad(
                        crate::DetectParam::Features,
                        format!(
                            "{inputs} inputs at degree {degree} give {shown} monomials, more than the {MAX_FEATURES} \
                             a model can hold (its p × p matrices); use fewer inputs or a lower degree"
                        ),
                    );
                }
                let m = Monomials::new(inputs, degree);
                (m.parent.len(), Map::Poly(m))
            }
            Features::Custom { dim, map } => {
                if dim == 0 {
                    return bad(crate::DetectParam::Dim, "a custom feature map needs ≥ 1 feature".into());
                }
                if dim > MAX_FEATURES {
                    return too_many("the custom map's dimension", dim);
                }
                (dim, Map::Custom(map))
            }
        };
        let mut lambda = vec![0.0; p * p];
        let mut cov = vec![0.0; p * p];
        for i in 0..p {
            lambda[i * p + i] = params.prior_precision;
            cov[i * p + i] = 1.0 / params.prior_precision;
        }
        Ok(Self {
            state: LinearState {
                inputs,
                outputs,
                p,
                params,
                lambda,
                cov,
                w: vec![0.0; p * outputs],
                b: vec![0.0; p * outputs],
                yy: vec![0.0; outputs],
                sse: vec![0.0; outputs],
                n: 0,
                since_refresh: 0,
                pending: vec![0.0; PENDING * p],
                n_pending: 0,
            },
            map,
            scratch: std::cell::RefCell::new(Scratch {
                phi: vec![0.0; p],
                pphi: vec![0.0; p],
                e: vec![0.0; outputs],
                cached_x: vec![0.0; inputs],
                cached: false,
                s: 0.0,
            }),
            chol: Refactor::new(p, outputs),
        })
    }

    /// A model of a stream without inputs: each of the `outputs` targets is Gaussian,
    /// `y_j ~ N(μ_j, σ_j²)`, with the mean learned as the one weight on `φ = (1)` and the
    /// variance from the residuals (the formulas of the module documentation with `p = 1`:
    /// `μ_j = Σ y_j / (n + λ₀)`, predictive variance `σ_j² (1 + 1/(n + λ₀))`). The targets are
    /// independent given the context (a diagonal covariance, the detector's likelihood).
    /// Observe it with an empty `x`.
    ///
    /// The weights' prior `N(0, σ²/λ₀)` pulls the mean toward 0 and adds `λ₀ ȳ²` to the residual
    /// sum, which matters when the level is far from 0 against the spread (`|ȳ|/σ` in the
    /// hundreds with the default `λ₀ = 10⁻³`): for such streams take a small `λ₀`
    /// ([`GAUSSIAN_PRIOR_PRECISION`], what `microbot detect` uses without inputs), which keeps the
    /// model, and so the detector, invariant under shifts of the stream as well as scalings.
    ///
    /// ```
    /// use context_detect::{LinearGaussian, LinearValidParams, PartialModel};
    /// let mut m = LinearGaussian::gaussian(2, LinearValidParams::default()).unwrap();
    /// for k in 0..1000 {
    ///     let e = if k % 2 == 0 { 0.5 } else { -0.5 };
    ///     m.observe(&[], &[3.0 + e, -1.0 + 2.0 * e]);
    /// }
    /// let (mut mu, mut var) = ([0.0; 2], [0.0; 2]);
    /// m.predict(&[], &mut mu, &mut var);
    /// assert!((mu[0] - 3.0).abs() < 1e-2 && (mu[1] + 1.0).abs() < 1e-2);
    /// assert!((var[0] - 0.25).abs() < 1e-2 && (var[1] - 1.0).abs() < 1e-2);
    /// ```
    pub fn gaussian(outputs: usize, params: LinearValidParams) -> Result<Self, DetectError> {
        Self::new(0, outputs, Features::Raw, params)
    }

    /// Number of features `p`.
    pub fn feature_dim(&self) -> usize {
        self.state.p
    }

    /// Noise variance estimate `σ_j²` of output `j` (the prior `s₀` before any data).
    pub fn noise_variance(&self, j: usize) -> f64 {
        let n0 = self.state.params.prior_count;
        let count = self.state.n as f64 + n0;
        if count <= 0.0 {
            return self.state.params.prior_variance;
        }
        ((self.state.sse[j].max(0.0) + n0 * self.state.params.prior_variance) / count)
            .max(self.state.params.variance_floor)
    }

    /// Posterior mean weights of output `j` (one per feature).
    pub fn weights(&self, j: usize) -> Vec<f64> {
        (0..self.state.p).map(|i| self.state.w[i * self.state.outputs + j]).collect()
    }

    fn features(&self, x: &[f64], phi: &mut [f64]) {
        self.map.eval(x, phi);
    }

    /// `φᵀ P φ` and `P φ` (into `pphi`), reading only the upper triangle of the symmetric `P`
    /// (the only part the updates maintain): row `i` gives `Σ_{j≥i} P_ij φ_j` to `(Pφ)_i` and
    /// `P_ij φ_i` to every `(Pφ)_j`, `j > i`.
    fn quad(cov: &[f64], p: usize, phi: &[f64], pphi: &mut [f64]) -> f64 {
        pphi.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..p {
            let row = &cov[i * p + i..(i + 1) * p];
            pphi[i] += dot(row, &phi[i..]);
            let fi = phi[i];
            for (acc, pij) in pphi[i + 1..].iter_mut().zip(&row[1..]) {
                *acc += pij * fi;
            }
        }
        dot(pphi, phi)
    }

    /// `φᵀPφ` from the upper triangle of the symmetric `P` (half the work of [`Self::quad`]).
    fn half_quad(cov: &[f64], p: usize, phi: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..p {
            let off = dot(&cov[i * p + i + 1..(i + 1) * p], &phi[i + 1..]);
            s += phi[i] * (cov[i * p + i] * phi[i] + 2.0 * off);
        }
        s
    }

    /// Predictive mean and variance (into the slices) and the epistemic uncertainty, sharing
    /// one evaluation of the features and of `φᵀPφ`. With `keep`, `Pφ` is computed too and
    /// cached for an `observe` at the same `x`.
    fn predict_inner(&self, x: &[f64], mean: &mut [f64], var: &mut [f64], keep: bool) -> f64 {
        let (p, d) = (self.state.p, self.state.outputs);
        let mut scratch = self.scratch.borrow_mut();
        let sc = &mut *scratch;
        self.features(x, &mut sc.phi);
        let s = if keep {
            let s = Self::quad(&self.state.cov, p, &sc.phi, &mut sc.pphi);
            sc.cached_x.copy_from_slice(x);
            sc.cached = true;
            sc.s = s;
            s
        } else {
            sc.cached = false;
            Self::half_quad(&self.state.cov, p, &sc.phi)
        }
        .max(0.0);
        let phi = &sc.phi;
        let mut mean_var = 0.0;
        for j in 0..d {
            let nv = self.noise_variance(j);
            mean[j] =
                if d == 1 { dot(&self.state.w, phi) } else { (0..p).map(|i| self.state.w[i * d + j] * phi[i]).sum() };
            var[j] = nv * (1.0 + s);
            mean_var += nv;
        }
        (mean_var / d as f64 * s).sqrt()
    }

    /// Add the batched feature vectors to `Λ`: `Λ += ΦᵀΦ`.
    fn flush(&mut self) {
        if self.state.n_pending == 0 {
            return;
        }
        let (p, m) = (self.state.p, self.state.n_pending);
        // `pending` is feature-major (row i holds feature i of the batch): Λ_ij += ⟨row_i, row_j⟩.
        for i in 0..p {
            let ri = &self.state.pending[i * PENDING..i * PENDING + m];
            for j in i..p {
                let v = dot(ri, &self.state.pending[j * PENDING..j * PENDING + m]);
                self.state.lambda[i * p + j] += v;
                if j != i {
                    self.state.lambda[j * p + i] += v;
                }
            }
        }
        self.state.n_pending = 0;
    }

    /// Recompute `P`, `W` and `S` from the sufficient statistics (faer Cholesky of `Λ`).
    fn refresh(&mut self) {
        self.flush();
        let p = self.state.p;
        let d = self.state.outputs;
        let Refactor { l, rhs, mem } = &mut self.chol;
        for i in 0..p {
            for j in 0..p {
                l[(i, j)] = self.state.lambda[i * p + j];
            }
        }
        if llt::factor::cholesky_in_place(
            l.as_mut(),
            Default::default(),
            Par::Seq,
            MemStack::new(mem),
            Default::default(),
        )
        .is_err()
        {
            // Λ ⪰ λ₀ I in exact arithmetic; if round-off broke it, keep the recursive estimates.
            return;
        }
        for i in 0..p {
            for j in 0..p + d {
                rhs[(i, j)] = if j < p { if i == j { 1.0 } else { 0.0 } } else { self.state.b[i * d + (j - p)] };
            }
        }
        llt::solve::solve_in_place(l.as_ref(), rhs.as_mut(), Par::Seq, MemStack::new(mem));
        for i in 0..p {
            for j in 0..p {
                self.state.cov[i * p + j] = rhs[(i, j)];
            }
            for j in 0..d {
                self.state.w[i * d + j] = rhs[(i, p + j)];
            }
        }
        for j in 0..d {
            let bw: f64 = (0..p).map(|i| self.state.b[i * d + j] * self.state.w[i * d + j]).sum();
            self.state.sse[j] = (self.state.yy[j] - bw).max(0.0);
        }
        self.state.since_refresh = 0;
        self.scratch.get_mut().cached = false;
    }
}

impl PartialModel for LinearGaussian {
    fn input_dim(&self) -> usize {
        self.state.inputs
    }
    fn output_dim(&self) -> usize {
        self.state.outputs
    }

    fn observe(&mut self, x: &[f64], y: &[f64]) {
        let (p, d) = (self.state.p, self.state.outputs);
        let scratch = self.scratch.get_mut();
        let reuse = scratch.cached && scratch.cached_x == x;
        scratch.cached = false; // P changes below
        let (phi, pphi, e) = (&mut scratch.phi, &mut scratch.pphi, &mut scratch.e);
        let s = if reuse {
            scratch.s
        } else {
            self.map.eval(x, phi);
            Self::quad(&self.state.cov, p, phi, pphi)
        };
        let denom = 1.0 + s;
        for j in 0..d {
            let pred: f64 =
                if d == 1 { dot(&self.state.w, phi) } else { (0..p).map(|i| self.state.w[i * d + j] * phi[i]).sum() };
            e[j] = y[j] - pred;
            self.state.sse[j] += e[j] * e[j] / denom;
            self.state.yy[j] += y[j] * y[j];
        }
        for i in 0..p {
            let k = pphi[i] / denom;
            for j in 0..d {
                self.state.w[i * d + j] += k * e[j];
                self.state.b[i * d + j] += phi[i] * y[j];
            }
            // Upper triangle only: P stays symmetric in exact arithmetic.
            let row = &mut self.state.cov[i * p + i..(i + 1) * p];
            for (c, pj) in row.iter_mut().zip(pphi[i..].iter()) {
                *c -= k * pj;
            }
        }
        // Λ += φφᵀ is deferred: feature vectors are batched and added as one ΦᵀΦ product.
        for (i, f) in scratch.phi.iter().enumerate() {
            self.state.pending[i * PENDING + self.state.n_pending] = *f;
        }
        self.state.n_pending += 1;
        if self.state.n_pending == PENDING {
            self.flush();
        }
        self.state.n += 1;
        self.state.since_refresh += 1;
        if self.state.since_refresh >= self.state.params.refresh_every {
            self.refresh();
        }
    }

    fn forget(&mut self, x: &[f64], y: &[f64]) {
        if self.state.n == 0 {
            return;
        }
        self.flush();
        let (p, d) = (self.state.p, self.state.outputs);
        let mut phi = std::mem::take(&mut self.scratch.get_mut().phi);
        self.features(x, &mut phi);
        for i in 0..p {
            for j in 0..p {
                self.state.lambda[i * p + j] -= phi[i] * phi[j];
            }
            for j in 0..d {
                self.state.b[i * d + j] -= phi[i] * y[j];
            }
        }
        for j in 0..d {
            self.state.yy[j] -= y[j] * y[j];
        }
        self.scratch.get_mut().phi = phi;
        self.scratch.get_mut().cached = false;
        self.state.n -= 1;
        self.refresh();
    }

    fn predict(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) {
        self.predict_inner(x, mean, var, false);
    }

    fn predict_with_epistemic(&self, x: &[f64], mean: &mut [f64], var: &mut [f64]) -> f64 {
        self.predict_inner(x, mean, var, true)
    }

    fn epistemic(&self, x: &[f64]) -> f64 {
        let p = self.state.p;
        let mut scratch = self.scratch.borrow_mut();
        scratch.cached = false;
        let Scratch { phi, pphi, .. } = &mut *scratch;
        self.features(x, phi);
        let s = Self::quad(&self.state.cov, p, phi, pphi);
        let mean_var = (0..self.state.outputs).map(|j| self.noise_variance(j)).sum::<f64>() / self.state.outputs as f64;
        (mean_var * s.max(0.0)).sqrt()
    }

    fn samples(&self) -> u64 {
        self.state.n
    }
}

/// Dot product with eight independent accumulators (lets the compiler use SIMD lanes).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    let mut acc = [0.0f64; 8];
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail
}

#[cfg(test)]
mod tests;
