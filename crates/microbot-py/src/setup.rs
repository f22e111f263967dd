//! A robot's experiment from the Python arguments: a configuration (the paper's by default),
//! `spheres` and `kt` replaced, and a further medium given as a dict.

use experiments::{Experiment, ExperimentConfig};
use pyo3::PyResult;

use crate::value_error;

/// The experiment of a configuration text (the paper's when `None`), with `spheres` and `kt`
/// replaced when given, and `extra` (a `[[media]]` entry as JSON) added to its media.
pub(crate) fn experiment(
    config: Option<&str>,
    spheres: Option<usize>,
    kt: Option<f64>,
    extra: Option<&str>,
) -> PyResult<Experiment> {
    let cfg = match config {
        None => ExperimentConfig::profile("paper"),
        Some(path) => ExperimentConfig::from_file(std::path::Path::new(path)),
    };
    let mut cfg = cfg.map_err(|e| value_error(format!("config: {e}")))?;
    if let Some(n) = spheres {
        cfg.spheres = n;
    }
    if let Some(json) = extra {
        let m: experiments::config::MediumConfig =
            serde_json::from_str(json).map_err(|e| value_error(format!("medium: {e}")))?;
        if cfg.media.iter().any(|c| c.name == m.name) {
            return Err(value_error(format!("medium: the configuration already has a medium named {:?}", m.name)));
        }
        cfg.media.push(m);
        let exp = cfg.check().map_err(|e| value_error(format!("medium: {e}")))?;
        return with_kt(exp, kt);
    }
    let exp = cfg.check().map_err(|e| value_error(format!("config: {e}")))?;
    with_kt(exp, kt)
}

fn with_kt(exp: Experiment, kt: Option<f64>) -> PyResult<Experiment> {
    Ok(match kt {
        Some(kt) if !(kt.is_finite() && kt >= 0.0) => {
            return Err(value_error(format!("kt: must be finite and ≥ 0, got {kt}")));
        }
        Some(kt) => exp.with_kt(kt).map_err(|e| value_error(format!("kt: {e}")))?,
        None => exp,
    })
}

pub(crate) fn medium_index(exp: &Experiment, name: &str, arg: &str) -> PyResult<usize> {
    exp.medium_index(name).ok_or_else(|| {
        let known: Vec<&str> = exp.media().iter().map(|m| m.name.as_str()).collect();
        value_error(format!("{arg}: unknown medium {name:?}; the configuration's media are {}", known.join(", ")))
    })
}
