//! Checkpoints: the whole learner as one JSON file, written atomically; loading checks that the
//! file matches its own configuration.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{LearnerState, Ppo};
use crate::{PpoParams, RlError};

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    config: PpoParams,
    obs_dim: usize,
    act_dim: usize,
    state: LearnerState,
}

const FORMAT: &str = "microbot-rl ppo checkpoint v1";

impl Ppo {
    /// The whole learner (weights, optimiser, RNG, normaliser, counters, the rollout it will
    /// continue from) as one JSON text, what [`Ppo::save`] writes and [`Ppo::from_json`] reads.
    ///
    /// ```
    /// use microbot_rl::{Ppo, PpoParams};
    /// let ppo = Ppo::new(PpoParams { seed: 3, ..PpoParams::default() }.check().unwrap(), 2, 1).unwrap();
    /// let back = Ppo::from_json(&ppo.to_json()).unwrap();
    /// assert_eq!(back.parameters(), ppo.parameters());
    /// assert!(Ppo::from_json("{}").unwrap_err().to_string().contains("corrupt"));
    /// ```
    pub fn to_json(&self) -> String {
        let ck = Checkpoint {
            format: FORMAT.into(),
            config: self.cfg.clone(),
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            state: self.state.clone(),
        };
        // Plain data (numbers, strings, vectors): serialisation cannot fail.
        serde_json::to_string(&ck).expect("a checkpoint serialises")
    }

    /// A learner from [`Ppo::to_json`]'s text; a corrupt or mismatched text is an error naming
    /// the problem (the path reads `<memory>`).
    pub fn from_json(text: &str) -> Result<Self, RlError> {
        Self::from_checkpoint(text.as_bytes(), "<memory>")
    }

    /// Save the whole learner ([`Ppo::to_json`]) to `path`, atomically (a temporary
    /// `<path>.tmp<pid>-<n>` unique to this writer, then a rename).
    pub fn save(&self, path: &Path) -> Result<(), RlError> {
        write_atomically(path, &self.to_json())
    }

    /// Load a learner saved by [`Ppo::save`]; a corrupt or mismatched file is an error naming
    /// the problem.
    pub fn load(path: &Path) -> Result<Self, RlError> {
        Self::from_checkpoint(&read(path)?, &path.display().to_string())
    }

    fn from_checkpoint(bytes: &[u8], path: &str) -> Result<Self, RlError> {
        let err = |m: String| RlError::Checkpoint { path: path.to_string(), message: m };
        let ck: Checkpoint = serde_json::from_slice(bytes).map_err(|e| err(format!("corrupt file: {e}")))?;
        if ck.format != FORMAT {
            return Err(err(format!("unknown format `{}` (expected `{FORMAT}`)", ck.format)));
        }
        let config = ck.config.check().map_err(|e| err(e.to_string()))?;
        let mut ppo = Ppo::new(config, ck.obs_dim, ck.act_dim).map_err(|e| err(e.to_string()))?;
        let st = &ck.state;
        let flat = [("theta", st.theta.len()), ("adam_m", st.adam_m.len()), ("adam_v", st.adam_v.len())];
        check_saved(&err, flat, ppo.state.theta.len(), st.norm.as_ref(), ppo.state.norm.is_some(), ck.obs_dim)?;
        ppo.state = ck.state;
        Ok(ppo)
    }
}

/// The bytes of the checkpoint at `path` (an error names it).
pub(crate) fn read(path: &Path) -> Result<Vec<u8>, RlError> {
    std::fs::read(path).map_err(|e| RlError::Checkpoint { path: path.display().to_string(), message: e.to_string() })
}

/// What every learner's checkpoint holds beside its layout, checked against a learner built from
/// its configuration: the flat vectors (`(name, length)`, each `n` long) and the observation
/// normaliser (present as configured, of dimension `obs_dim`).
pub(crate) fn check_saved(
    err: &dyn Fn(String) -> RlError,
    flat: [(&str, usize); 3],
    n: usize,
    norm: Option<&crate::RunningNorm>,
    normalises: bool,
    obs_dim: usize,
) -> Result<(), RlError> {
    for (what, len) in flat {
        if len != n {
            return Err(err(format!("`{what}` has {len} values, the configured networks have {n}")));
        }
    }
    if norm.is_some() != normalises {
        return Err(err("observation normaliser does not match the configuration".into()));
    }
    if let Some(norm) = norm
        && norm.dim() != obs_dim
    {
        return Err(err(format!(
            "the observation normaliser has dimension {}, the observations {obs_dim}",
            norm.dim()
        )));
    }
    Ok(())
}

/// Write `text` to `path` atomically: a temporary `<path>.tmp<pid>-<n>` unique to this writer
/// (process and call), in the same folder, then a rename.
pub(crate) fn write_atomically(path: &Path, text: &str) -> Result<(), RlError> {
    let err = |m: String| RlError::Checkpoint { path: path.display().to_string(), message: m };
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp{}-{n}", std::process::id()));
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| err(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| err(e.to_string()))
}
