//! The model's learned state, exactly what a checkpoint stores.

use serde::{Deserialize, Serialize};

use super::{LinearGaussian, PENDING};
use crate::{DetectError, Features, LinearParams};

/// The learned state of a [`LinearGaussian`] (serde), without its feature map: what a
/// checkpoint stores — and what the model itself holds (the model is this state, its feature
/// map and scratch space). Restore it with [`LinearGaussian::from_state`] and the same features.
///
/// ```
/// use context_detect::{Features, LinearGaussian, LinearParams, LinearState, PartialModel};
/// let mut m = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
/// m.observe(&[0.5], &[2.0]);
/// let state: LinearState = m.state();
/// let back = LinearGaussian::from_state(state.clone(), Features::Raw).unwrap();
/// assert_eq!(back.state(), state);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearState {
    pub(super) inputs: usize,
    pub(super) outputs: usize,
    /// The number of features `p`.
    #[serde(rename = "features")]
    pub(super) p: usize,
    pub(super) params: LinearParams,
    pub(super) lambda: Vec<f64>,
    pub(super) cov: Vec<f64>,
    pub(super) w: Vec<f64>,
    pub(super) b: Vec<f64>,
    pub(super) yy: Vec<f64>,
    pub(super) sse: Vec<f64>,
    pub(super) n: u64,
    pub(super) since_refresh: u64,
    pub(super) pending: Vec<f64>,
    pub(super) n_pending: usize,
}

impl LinearGaussian {
    /// Snapshot of everything learned (exact: restoring it continues bit-identically).
    ///
    /// ```
    /// use context_detect::{Features, LinearGaussian, LinearParams, PartialModel};
    /// let mut m = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    /// m.observe(&[1.0], &[2.0]);
    /// let json = serde_json::to_string(&m.state()).unwrap();
    /// let back = LinearGaussian::from_state(serde_json::from_str(&json).unwrap(), Features::Raw).unwrap();
    /// let (mut a, mut va, mut b, mut vb) = ([0.0], [0.0], [0.0], [0.0]);
    /// m.predict(&[0.5], &mut a, &mut va);
    /// back.predict(&[0.5], &mut b, &mut vb);
    /// assert_eq!((a, va), (b, vb));
    /// ```
    pub fn state(&self) -> LinearState {
        self.state.clone()
    }

    /// A model restored from [`LinearGaussian::state`] with the feature map it was built with;
    /// an error names any mismatch.
    pub fn from_state(state: LinearState, features: Features) -> Result<Self, DetectError> {
        let mut m = Self::new(state.inputs, state.outputs, features, state.params.check()?)?;
        let bad = |what: &str, expected: usize, got: usize| {
            Err(DetectError::InvalidParam {
                field: crate::DetectParam::State,
                reason: format!("{what}: expected {expected} values, the saved state has {got}"),
            })
        };
        let (p, d) = (m.state.p, m.state.outputs);
        if state.p != p {
            return bad("feature count", p, state.p);
        }
        for (what, expected, got) in [
            ("lambda", p * p, state.lambda.len()),
            ("cov", p * p, state.cov.len()),
            ("w", p * d, state.w.len()),
            ("b", p * d, state.b.len()),
            ("yy", d, state.yy.len()),
            ("sse", d, state.sse.len()),
            ("pending", PENDING * p, state.pending.len()),
        ] {
            if expected != got {
                return bad(what, expected, got);
            }
        }
        if state.n_pending > PENDING {
            return bad("pending rows", PENDING, state.n_pending);
        }
        m.state = state;
        Ok(m)
    }
}
