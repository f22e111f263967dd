//! Saving and restoring a [`Detector`]: its whole state as one serialisable value.

use super::{Cusum, Detector, Scale};
use crate::{DetectError, DetectorParams, PartialModel};

/// The whole state of a [`Detector`] (serde), its models converted to a serialisable form `S`
/// (for [`LinearGaussian`](crate::LinearGaussian), [`crate::LinearState`]): restoring it with [`Detector::from_state`]
/// continues bit-identically.
///
/// Its JSON is flat (`params`, `prototype`, `models`, then the statistics); serde cannot deny
/// unknown keys in a flattened struct, so extra keys are ignored, while a missing or mistyped
/// one is an error and [`Detector::from_state`] checks every size.
///
/// ```
/// use context_detect::{Detector, DetectorParams, DetectorState, Features, LinearGaussian, LinearParams, LinearState};
/// let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
/// let det = Detector::new(DetectorParams::mbcd().check().unwrap(), proto).unwrap();
/// let state: DetectorState<LinearState> = det.state(LinearGaussian::state);
/// let json = serde_json::to_string(&state).unwrap();
/// let back: DetectorState<LinearState> = serde_json::from_str(&json).unwrap();
/// assert_eq!(back, state);
/// ```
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
        let bad = |reason: String| Err(DetectError::InvalidParam { field: crate::DetectParam::State, reason });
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
        let (own, k) = (&det.cusum.context_scales, det.models.len());
        if det.params.params().context_scale {
            if own.is_empty() {
                det.cusum.context_scales = vec![Scale::new(dy); k];
            } else if own.len() != k || own.iter().any(|s| s.mean.len() != dy || s.m2.len() != dy) {
                return bad(format!("{} contexts' running moments for {k} contexts of {dy} targets", own.len()));
            }
        } else if !own.is_empty() {
            return bad("per-context moments in a state of a detector without context_scale".into());
        }
        Ok(det)
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use crate::{Detector, DetectorParams, Event, Features, LinearGaussian, LinearParams};

    /// A piecewise stream `y = a x + b + noise`: segments of random lengths and levels, the noise
    /// a deterministic function of the step (no generator to thread through proptest).
    fn stream(segments: &[(usize, f64, f64)]) -> Vec<([f64; 1], [f64; 1])> {
        let mut out = vec![];
        for &(len, a, b) in segments {
            for _ in 0..len {
                let t = out.len() as f64;
                let x = (t * 0.37).sin();
                let noise = 0.3 * ((t * 1.618).sin() + (t * 2.9).cos());
                out.push(([x], [a * x + b + noise]));
            }
        }
        out
    }

    fn params() -> impl Strategy<Value = DetectorParams> {
        (1.0f64..30.0, 0.5f64..4.0, 1u64..50, any::<bool>(), any::<bool>(), any::<bool>(), 0usize..60).prop_map(
            |(
                threshold,
                kappa,
                min_samples,
                standardise,
                forget_after_change,
                hold_while_suspect,
                forget_on_switch,
            )| {
                DetectorParams {
                    threshold,
                    kappa,
                    min_samples,
                    standardise,
                    forget_after_change,
                    hold_while_suspect,
                    forget_on_switch,
                    ..DetectorParams::default()
                }
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Saved at any step of any stream (as JSON) and restored, a detector goes on exactly as
        /// the one that was never saved: the same events and the same statistics, bit for bit.
        #[test]
        fn a_saved_detector_continues_bit_identically(
            segments in prop::collection::vec((5usize..120, -3.0f64..3.0, -5.0f64..5.0), 1..5),
            p in params(),
            cut in any::<prop::sample::Index>(),
        ) {
            let data = stream(&segments);
            let features = Features::Polynomial { degree: 1 };
            let proto = LinearGaussian::new(1, 1, features.clone(), LinearParams::default().check().unwrap()).unwrap();
            let mut det = Detector::new(p.check().unwrap(), proto).unwrap();
            let cut = cut.index(data.len());
            for (x, y) in &data[..cut] {
                det.observe(x, y).unwrap();
            }
            let json = serde_json::to_string(&det.state(LinearGaussian::state)).unwrap();
            let state = serde_json::from_str(&json).unwrap();
            let mut back = Detector::from_state(state, |s| LinearGaussian::from_state(s, features.clone())).unwrap();
            prop_assert_eq!((back.current(), back.n_contexts(), back.steps()), (det.current(), det.n_contexts(), det.steps()));
            for (x, y) in &data[cut..] {
                let (e, f): (Event, Event) = (det.observe(x, y).unwrap(), back.observe(x, y).unwrap());
                prop_assert_eq!(e, f);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let (s, t) = (det.statistics(), back.statistics());
                prop_assert_eq!(bits(s.w), bits(t.w));
                prop_assert_eq!(bits(s.log_lik), bits(t.log_lik));
                prop_assert_eq!((s.w_new.to_bits(), s.log_lik_new.to_bits()), (t.w_new.to_bits(), t.log_lik_new.to_bits()));
            }
        }
    }
}
