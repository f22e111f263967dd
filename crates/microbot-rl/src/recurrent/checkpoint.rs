//! Checkpoints of the recurrent learner: the whole learner — weights, optimiser, stream,
//! normaliser, and the observations, episode starts and hidden states its next rollout continues
//! from — as one JSON file, written atomically by the feed-forward learner's writer.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{LearnerState, RecurrentParams, RecurrentPpo};
use crate::RlError;

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    config: RecurrentParams,
    obs_dim: usize,
    act_dim: usize,
    state: LearnerState,
}

const FORMAT: &str = "microbot-rl recurrent ppo checkpoint v1";

impl RecurrentPpo {
    /// The whole learner as one JSON text ([`RecurrentPpo::save`] writes it).
    ///
    /// ```
    /// use microbot_rl::recurrent::{RecurrentParams, RecurrentPpo};
    /// let ppo = RecurrentPpo::new(RecurrentParams::default().check().unwrap(), 2, 1).unwrap();
    /// let back = RecurrentPpo::from_json(&ppo.to_json()).unwrap();
    /// assert_eq!(back.parameters(), ppo.parameters());
    /// assert!(RecurrentPpo::from_json("{}").unwrap_err().to_string().contains("corrupt"));
    /// ```
    pub fn to_json(&self) -> String {
        let ck = Checkpoint {
            format: FORMAT.into(),
            config: self.cfg.clone(),
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            state: self.state.clone(),
        };
        serde_json::to_string(&ck).expect("a checkpoint serialises")
    }

    /// A learner from [`RecurrentPpo::to_json`]'s text; a corrupt or mismatched text is an
    /// error naming the problem.
    pub fn from_json(text: &str) -> Result<Self, RlError> {
        Self::from_checkpoint(text.as_bytes(), "<memory>")
    }

    /// Save the whole learner to `path`, atomically (a temporary file, then a rename).
    pub fn save(&self, path: &Path) -> Result<(), RlError> {
        crate::ppo::write_atomically(path, &self.to_json())
    }

    /// Load a learner saved by [`RecurrentPpo::save`].
    pub fn load(path: &Path) -> Result<Self, RlError> {
        Self::from_checkpoint(&crate::ppo::read_checkpoint(path)?, &path.display().to_string())
    }

    fn from_checkpoint(bytes: &[u8], path: &str) -> Result<Self, RlError> {
        let err = |m: String| RlError::Checkpoint { path: path.to_string(), message: m };
        let ck: Checkpoint = serde_json::from_slice(bytes).map_err(|e| err(format!("corrupt file: {e}")))?;
        if ck.format != FORMAT {
            return Err(err(format!("unknown format `{}` (expected `{FORMAT}`)", ck.format)));
        }
        let config = ck.config.check().map_err(|e| err(e.to_string()))?;
        let mut ppo = RecurrentPpo::new(config, ck.obs_dim, ck.act_dim).map_err(|e| err(e.to_string()))?;
        let st = &ck.state;
        let flat = [("theta", st.theta.len()), ("adam_m", st.adam_m.len()), ("adam_v", st.adam_v.len())];
        crate::ppo::check_saved(
            &err,
            flat,
            ppo.state.theta.len(),
            st.norm.as_ref(),
            ppo.state.norm.is_some(),
            ck.obs_dim,
        )?;
        if let Some(p) = &st.pending {
            let want = ppo.memory(p.memory.rows);
            let rows = p.memory.rows;
            if p.obs.len() != rows * ck.obs_dim
                || p.starts.len() != rows
                || p.memory.actor.len() != want.actor.len()
                || p.memory.critic.len() != want.critic.len()
            {
                return Err(err("the pending rollout's observations or hidden states do not fit".into()));
            }
        }
        ppo.state = ck.state;
        Ok(ppo)
    }
}
