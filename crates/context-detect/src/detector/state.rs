//! Saving and restoring a [`Detector`]: its whole state as one serialisable value.

use super::{Cusum, Detector};
use crate::{DetectError, DetectorParams, PartialModel};

/// The whole state of a [`Detector`] (serde), its models converted to a serialisable form `S`
/// (for [`LinearGaussian`](crate::LinearGaussian), [`crate::LinearState`]): restoring it with [`Detector::from_state`]
/// continues bit-identically.
///
/// Its JSON is flat (`params`, `prototype`, `models`, then the statistics); serde cannot deny
/// unknown keys in a flattened struct, so extra keys are ignored, while a missing or mistyped
/// one is an error and [`Detector::from_state`] checks every size.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DetectorState<S> {
    params: DetectorParams,
    prototype: S,
    models: Vec<S>,
    #[serde(flatten)]
    cusum: Cusum,
}

impl<S> DetectorState<S> {
    /// The parameters the state was saved with.
    pub fn params(&self) -> &DetectorParams {
        &self.params
    }

    /// The same state under other parameters — a saved detector retuned (a threshold, `κ`, `ε`
    /// or gate swept on trained models). [`Detector::from_state`] checks them against the state
    /// (`forget_on_switch` sizes its buffers, so it must stay as saved unless those are empty).
    ///
    /// ```
    /// use context_detect::{Detector, DetectorParams, Features, LinearGaussian, LinearParams};
    /// let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    /// let det = Detector::new(DetectorParams::mbcd().check().unwrap(), proto).unwrap();
    /// let state = det.state(LinearGaussian::state).with_params(DetectorParams { threshold: 5.0, ..DetectorParams::mbcd() });
    /// let det = Detector::from_state(state, |s| LinearGaussian::from_state(s, Features::Raw)).unwrap();
    /// assert_eq!(det.params().threshold, 5.0);
    /// ```
    pub fn with_params(self, params: DetectorParams) -> Self {
        DetectorState { params, ..self }
    }
}

impl<M: PartialModel + Clone> Detector<M> {
    /// Snapshot of the detector, each model converted by `save`.
    ///
    /// ```
    /// use context_detect::{Detector, DetectorParams, Features, LinearGaussian, LinearParams};
    /// let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
    /// let mut det = Detector::new(DetectorParams { min_samples: 1, ..DetectorParams::mbcd() }.check().unwrap(), proto).unwrap();
    /// det.observe(&[0.5], &[1.0]).unwrap();
    /// let json = serde_json::to_string(&det.state(LinearGaussian::state)).unwrap();
    /// let restore = |s| LinearGaussian::from_state(s, Features::Raw);
    /// let mut back = Detector::from_state(serde_json::from_str(&json).unwrap(), restore).unwrap();
    /// for k in 0..50 {
    ///     let (x, y) = ([k as f64 / 50.0], [if k < 25 { 1.0 } else { 5.0 }]);
    ///     assert_eq!(det.observe(&x, &y).unwrap(), back.observe(&x, &y).unwrap());
    /// }
    /// ```
    pub fn state<S>(&self, save: impl Fn(&M) -> S) -> DetectorState<S> {
        DetectorState {
            params: self.params.params().clone(),
            prototype: save(&self.prototype),
            models: self.models.iter().map(&save).collect(),
            cusum: self.cusum.clone(),
        }
    }

    /// A detector restored from [`Detector::state`], each model rebuilt by `load`.
    pub fn from_state<S>(
        state: DetectorState<S>,
        load: impl Fn(S) -> Result<M, DetectError>,
    ) -> Result<Self, DetectError> {
        let prototype = load(state.prototype)?;
        let models = state.models.into_iter().map(&load).collect::<Result<Vec<_>, _>>()?;
        let k = models.len();
        let mut det = Self::with_models(state.params.check()?, prototype, models)?;
        let bad = |reason: String| Err(DetectError::InvalidParam { field: "state", reason });
        if state.cusum.current >= k
            || state.cusum.w.len() != k
            || state.cusum.ll.len() != k
            || state.cusum.since_zero.len() != k
        {
            return bad(format!(
                "{k} contexts, but current {} and {} statistics",
                state.cusum.current,
                state.cusum.w.len()
            ));
        }
        if state.cusum.recent.len() != det.cusum.recent.len()
            || state.cusum.recent_len > det.params.params().forget_on_switch
        {
            return bad("the buffer of recent transitions does not match forget_on_switch".into());
        }
        if state.cusum.held.len() != state.cusum.held_len * (det.prototype.input_dim() + det.prototype.output_dim())
            || state.cusum.held_len > det.params.params().forget_on_switch
        {
            return bad("the held transitions do not match their count or forget_on_switch".into());
        }
        let fresh_scale = det.cusum.scale.clone();
        det.cusum = state.cusum;
        let dy = det.prototype.output_dim();
        let scale = &det.cusum.scale;
        if scale.mean.len() != dy || scale.m2.len() != dy {
            if scale.n != 0 {
                return bad(format!("running moments of {} targets, the models have {dy}", scale.mean.len()));
            }
            det.cusum.scale = fresh_scale;
        }
        Ok(det)
    }
}
