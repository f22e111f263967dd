//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong configuring or feeding a detector.
#[derive(Debug, Clone, PartialEq, Error)]
///
/// ```
/// use context_detect::{DetectError, DetectorParams};
/// let err = DetectorParams { threshold: -1.0, ..DetectorParams::mbcd() }.check().unwrap_err();
/// assert!(matches!(err, DetectError::InvalidParam { field: "threshold", .. }));
/// ```
pub enum DetectError {
    /// A parameter is out of range; the field is named as in configuration files.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParam {
        /// Field name.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// An input or target vector has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    Dimension {
        /// `input` or `target`.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// An input or target value is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// `input` or `target`.
        what: &'static str,
        /// Position in the vector.
        index: usize,
        /// The value.
        value: f64,
    },
}
