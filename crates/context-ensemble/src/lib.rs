//! # context-ensemble — a learned partial model for context detection
//!
//! The partial model of Alegre, Bazzan & da Silva's MBCD (AAMAS 2021), after the probabilistic
//! ensembles of PETS (Chua et al. 2018) and MBPO (Janner et al. 2019): `E` neural networks, each
//! predicting a Gaussian over the target `y` given the input `x`, fitted to one context's own
//! transitions. It knows nothing of where the data come from; it implements
//! [`context_detect::PartialModel`], so the detector's rules do not change. This crate is the
//! only one that brings burn to context detection: `context-detect` itself stays free of it.
//!
//! ## Model
//! Inputs and targets are standardised with the mean and standard deviation of the memory at
//! each fit, `x̃ = (x − m_x)/s_x`, `ỹ = (y − m_y)/s_y` (MBPO's scaler, extended to the targets:
//! a micro-robot's rewards are ~10⁻³–10⁻², far from the unit scale the networks learn best at).
//! Member `m` is an MLP with ReLU hidden layers giving `μ̃_m(x̃)` and a log-variance softly
//! bounded by learned `lo < hi` (see `net`). Trained by Adam on
//!
//! ```text
//!     L = Σ_m mean_{(x,y) ∈ B_m} Σ_j [ (μ̃_{m,j} − ỹ_j)² / σ̃²_{m,j} + log σ̃²_{m,j} ]
//!         + 0.01 Σ_j (hi_j − lo_j) + Σ_l λ_l ‖W_l‖² / 2,
//! ```
//!
//! the Gaussian negative log-likelihood (up to a factor ½ and a constant), each member on its
//! own bootstrap resample of the memory minus a held-out fraction. A fit runs epochs until no
//! member has improved its held-out squared error by more than 1 % for `patience` epochs, and
//! keeps each member at its best epoch. Fits are scheduled by the number of transitions
//! observed: at `first_fit`, then each time the count doubles, at most `max_fit_interval` apart;
//! the weights carry over from one fit to the next.
//!
//! ## Prediction
//! In the units of `y`, `μ_m = m_y + s_y μ̃_m`, `σ²_m = s_y² σ̃²_m`, and the ensemble is moment
//! matched (MBCD's `get_logprob2`):
//!
//! ```text
//!     μ̄ = mean_m μ_m,    σ̄² = mean_m (μ_m² + σ_m²) − μ̄²,    u = ‖std_m μ_m‖ (epistemic).
//! ```
//!
//! MBCD adds 10⁻⁶ to `σ̄²`: that is the detector's `variance_epsilon`, not added here twice.
//!
//! ```
//! use context_detect::{Detector, DetectorParams, Event};
//! use context_ensemble::{Ensemble, EnsembleParams};
//! let params = EnsembleParams { members: 3, max_epochs: 20, ..EnsembleParams::default() };
//! let proto = Ensemble::new(1, 1, &params.check().unwrap()).unwrap();
//! let det_params = DetectorParams { min_samples: 500, threshold: 20.0, ..DetectorParams::mbcd() };
//! let mut det = Detector::new(det_params.check().unwrap(), proto).unwrap();
//! let mut created = None;
//! for t in 0..1200 {
//!     let x = ((t * 37) % 100) as f64 / 50.0 - 1.0;
//!     let y = if t < 1000 { x.abs() } else { 1.0 - x.abs() }; // the world changes at t = 1000
//!     if let Event::Created { .. } = det.observe(&[x], &[y]).unwrap() {
//!         created.get_or_insert(t);
//!     }
//! }
//! let t = created.expect("the change is detected");
//! assert!((1000..1010).contains(&t), "at {t}");
//! ```

pub mod ensemble;
pub mod error;
mod fit;
mod net;
pub mod params;
mod scaler;

pub use ensemble::{Ensemble, EnsembleState, FitReport};
pub use error::{EnsembleError, EnsembleParam};
pub use params::{Backend, EnsembleParams, EnsembleValidParams, MemoryKind};
pub use scaler::Scaler;
