//! Feature maps `φ` of the linear-Gaussian model: raw inputs, every monomial up to a degree,
//! or a user's closure; their sizes are counted before anything is allocated.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

/// Most features a [`LinearGaussian`](crate::LinearGaussian) model may have: it keeps two `p × p` matrices of `f64`
/// (2048² · 8 B = 32 MiB each).
///
/// ```
/// use context_detect::{Features, LinearGaussian, LinearParams, MAX_FEATURES};
/// let p = LinearParams::default().check().unwrap();
/// // 20 inputs to degree 4: C(24, 4) = 10 626 monomials, more than MAX_FEATURES.
/// assert!(10_626 > MAX_FEATURES);
/// assert!(LinearGaussian::new(20, 1, Features::Polynomial { degree: 4 }, p).is_err());
/// ```
pub const MAX_FEATURES: usize = 2048;

/// `C(inputs + degree, degree)`, the number of monomials of total degree ≤ `degree`, saturating
/// at `usize::MAX`.
pub(crate) fn monomial_count(inputs: usize, degree: usize) -> usize {
    let mut c: u128 = 1;
    for i in 0..degree as u128 {
        // C(n, i + 1) = C(n, i) · (n − i) / (i + 1), exact at every step.
        c = c.saturating_mul(inputs as u128 + degree as u128 - i) / (i + 1);
        if c > usize::MAX as u128 {
            return usize::MAX;
        }
    }
    c as usize
}

/// A user-supplied feature map: writes `φ(x)` into the slice (of the declared dimension).
///
/// ```
/// use std::sync::Arc;
/// use context_detect::{FeatureFn, Features, LinearGaussian, LinearParams};
/// let square: FeatureFn = Arc::new(|x, phi| { phi[0] = 1.0; phi[1] = x[0] * x[0]; });
/// let features = Features::Custom { dim: 2, map: square };
/// assert!(LinearGaussian::new(1, 1, features, LinearParams::default().check().unwrap()).is_ok());
/// ```
pub type FeatureFn = Arc<dyn Fn(&[f64], &mut [f64]) + Send + Sync>;

/// The feature map `φ` of a [`LinearGaussian`](crate::LinearGaussian) model.
///
/// ```
/// use context_detect::{Features, LinearGaussian, LinearParams, PartialModel};
/// let p = LinearParams::default().check().unwrap();
/// let quadratic = LinearGaussian::new(2, 1, Features::Polynomial { degree: 2 }, p).unwrap();
/// assert_eq!(quadratic.input_dim(), 2);
/// let json = serde_json::to_string(&Features::Polynomial { degree: 2 }).unwrap();
/// assert_eq!(json, r#"{"kind":"polynomial","degree":2}"#);
/// ```
#[derive(Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Features {
    /// `φ(x) = (1, x_1, …, x_m)`.
    Raw,
    /// Every monomial of the inputs of total degree `0 ≤ k ≤ degree` (`C(m + degree, degree)`
    /// features, the constant included).
    Polynomial {
        /// Highest total degree.
        degree: usize,
    },
    /// A closure and its output dimension (not serialisable).
    #[serde(skip)]
    Custom {
        /// Number of features written.
        dim: usize,
        /// The map.
        map: FeatureFn,
    },
}

impl std::fmt::Debug for Features {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Features::Raw => write!(f, "Raw"),
            Features::Polynomial { degree } => write!(f, "Polynomial {{ degree: {degree} }}"),
            Features::Custom { dim, .. } => write!(f, "Custom {{ dim: {dim} }}"),
        }
    }
}

/// Monomial features built incrementally: feature `k` = feature `parent[k]` × `x[var[k]]`.
#[derive(Debug, Clone)]
pub(super) struct Monomials {
    pub(super) parent: Vec<usize>,
    var: Vec<usize>,
}

impl Monomials {
    pub(super) fn new(inputs: usize, degree: usize) -> Self {
        // Graded order; each monomial extends a lower one by a variable index ≥ its last one.
        let (mut parent, mut var, mut last) = (vec![0], vec![0], vec![0usize]);
        let mut level = vec![0usize];
        for _ in 0..degree {
            let mut next = vec![];
            for &k in &level {
                let start = if k == 0 { 0 } else { last[k] };
                for v in start..inputs {
                    parent.push(k);
                    var.push(v);
                    last.push(v);
                    next.push(parent.len() - 1);
                }
            }
            level = next;
        }
        Self { parent, var }
    }
    pub(super) fn eval(&self, x: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        for k in 1..self.parent.len() {
            out[k] = out[self.parent[k]] * x[self.var[k]];
        }
    }
}

/// A feature map ready to evaluate.
#[derive(Clone)]
pub(super) enum Map {
    Raw,
    Poly(Monomials),
    Custom(FeatureFn),
}

impl Map {
    /// Write `φ(x)` into `phi`.
    pub(super) fn eval(&self, x: &[f64], phi: &mut [f64]) {
        match self {
            Map::Raw => {
                phi[0] = 1.0;
                phi[1..].copy_from_slice(x);
            }
            Map::Poly(m) => m.eval(x, phi),
            Map::Custom(f) => f(x, phi),
        }
    }
}
