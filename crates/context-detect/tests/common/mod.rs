//! What the stream tests share: a Gaussian model of one target and the events of a detector
//! over a stream.

use context_detect::{Detector, DetectorParams, Event, GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams};

/// A Gaussian of one target, its mean's prior flat enough for any offset.
pub fn gaussian() -> LinearGaussian {
    let prior = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
    LinearGaussian::gaussian(1, prior.check().unwrap()).unwrap()
}

/// Events of a detector with `params` (a Gaussian of the targets per context) over `ys`.
pub fn events(params: &DetectorParams, ys: &[f64]) -> Vec<(usize, Event)> {
    let mut det = Detector::new(params.clone().check().unwrap(), gaussian()).unwrap();
    ys.iter()
        .enumerate()
        .filter_map(|(t, &y)| match det.observe(&[], &[y]).unwrap() {
            Event::Stay => None,
            e => Some((t, e)),
        })
        .collect()
}
