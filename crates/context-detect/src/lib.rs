//! # context-detect — high-confidence change-point detection with partial models
//!
//! Which world am I in? Given a stream of transitions `(x, y)` — for a robot, the state and
//! action as `x`, the reward (and next state) as `y` — keep one *partial model* per context and
//! tell, within a few steps, that the stream changed and whether it changed to a known context
//! or to a new one. The detector is the multivariate CUSUM of Alegre, Bazzan & da Silva (AAMAS
//! 2021, "MBCD"), exactly as their public code runs it; [`detector`] states every rule.
//!
//! Independent of any learner or simulator: anything that predicts a Gaussian implements
//! [`PartialModel`]. Shipped models: [`LinearGaussian`] (Bayesian linear regression on raw,
//! polynomial or user-supplied features, built on faer; [`LinearGaussian::gaussian`] for streams
//! without inputs) and [`FixedGaussian`] (a known distribution). [`calibration`] measures run
//! lengths to false alarm and detection delays; [`tradeoff`] turns a false-alarm budget into the
//! threshold and tells the delay a shift will cost.
//!
//! The defaults ([`DetectorParams::default`]) are for a stream one knows nothing about; the values
//! of Alegre et al.'s experiments are [`DetectorParams::mbcd`]. With the defaults, on a stream
//! whose input-output law changes at t = 1000:
//!
//! ```
//! use context_detect::{Detector, DetectorParams, Event, Features, LinearGaussian, LinearParams};
//! let proto = LinearGaussian::new(1, 1, Features::Raw, LinearParams::default().check().unwrap()).unwrap();
//! let mut det = Detector::new(DetectorParams::default().check().unwrap(), proto).unwrap();
//! let mut events = vec![];
//! for t in 0..2000 {
//!     let x = ((t * 37) % 100) as f64 / 50.0 - 1.0;
//!     let noise = 0.01 * (((t * 7919) % 13) as f64 - 6.0);
//!     let y = if t < 1000 { 2.0 * x + noise } else { 1.0 - x + noise }; // the world changes at t = 1000
//!     let e = det.observe(&[x], &[y]).unwrap();
//!     if e != Event::Stay { events.push((t, e)); }
//! }
//! assert_eq!(events.len(), 1);
//! let (t, e) = events[0];
//! assert!(matches!(e, Event::Created { from: 0, id: 1, .. }));
//! assert!((1000..1005).contains(&t), "detected within a few steps, at {t}");
//! ```

pub mod calibration;
pub mod detector;
pub mod error;
pub mod linear;
pub mod model;
pub mod params;
pub mod tradeoff;

pub use detector::{Detector, DetectorState, Event, Statistics};
pub use error::{DetectError, DetectParam};
pub use linear::{
    FeatureFn, Features, GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams, LinearState, LinearValidParams,
    MAX_FEATURES,
};
pub use model::{FixedGaussian, PartialModel};
pub use params::{DEFAULT_ARL, DetectorParams, DetectorValidParams};
