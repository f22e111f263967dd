//! Saving and loading an agent: what acting needs, in one folder per job.

use std::path::Path;

use context_detect::{Detector, DetectorState};
use context_ppo::ContextualPpo;
use microbot_rl::Ppo;
use microbot_rl::recurrent::RecurrentPpo;

use super::{Agent, Brain, RECURRENT_FILE};
use crate::ExperimentError;
use crate::config::Experiment;
use crate::jobs::{AgentKind, Job};
use crate::world::{AnyModel, AnyModelState};

impl Agent {
    /// Save what acting needs — every context's learner (`ctx<k>.json`, microbot-rl checkpoints)
    /// and the detector (`detector.json`), or the recurrent learner (`recurrent.json`) — into
    /// `dir`. Rollouts in progress are not saved.
    pub fn save(&self, dir: &Path) -> Result<(), ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io { path: dir.to_path_buf(), source })?;
        if let Some(r) = self.recurrent_learner() {
            return Ok(r.save(&dir.join(RECURRENT_FILE))?);
        }
        for k in 0..self.n_contexts() {
            self.learner(k).save(&dir.join(format!("ctx{k}.json")))?;
        }
        if let Some(det) = self.detector() {
            let json = serde_json::to_string(&det.state(AnyModel::state)).expect("detector state serialises");
            crate::fsio::write_atomic(&dir.join("detector.json"), json.as_bytes())?;
        }
        Ok(())
    }

    /// The agent of `job` restored from [`Agent::save`]: it acts and detects exactly as the
    /// saved one, and learns on as it would have (its learners' weights, Adam moments and random
    /// streams are saved, and a context it opens gets the learner seed of the job's root seed);
    /// only the rollouts in progress are not saved — learning restarts from empty ones.
    pub fn load(job: &Job, exp: &Experiment, dir: &Path) -> Result<Self, ExperimentError> {
        let kind = job.kind.clone();
        if kind.recipe().recurrent {
            return Self::load_recurrent(kind, exp, dir);
        }
        let mut learners = vec![];
        while dir.join(format!("ctx{}.json", learners.len())).exists() {
            learners.push(Ppo::load(&dir.join(format!("ctx{}.json", learners.len())))?);
        }
        if learners.is_empty() {
            return Err(ExperimentError::Corrupt {
                path: dir.to_path_buf(),
                reason: "no saved learner (ctx0.json)".into(),
            });
        }
        let detector = match Self::detector_params(&kind, exp)? {
            Some(_) => {
                let path = dir.join("detector.json");
                let text = std::fs::read_to_string(&path)
                    .map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
                let corrupt = |reason: String| ExperimentError::Corrupt { path: path.clone(), reason };
                let state: DetectorState<AnyModelState> =
                    serde_json::from_str(&text).map_err(|e| corrupt(e.to_string()))?;
                let det = Detector::from_state(state, |s| AnyModel::from_state(s, exp.partial_model_kind()))
                    .map_err(|e| corrupt(e.to_string()))?;
                if det.n_contexts() != learners.len() {
                    return Err(corrupt(format!("{} contexts but {} learners", det.n_contexts(), learners.len())));
                }
                Some(det)
            }
            None => None,
        };
        let obs_dim = Self::obs_dim_of(&kind, exp);
        if learners[0].obs_dim() != obs_dim {
            return Err(ExperimentError::Corrupt {
                path: dir.to_path_buf(),
                reason: format!(
                    "its learner reads {} inputs; a {} agent of this configuration reads {obs_dim}",
                    learners[0].obs_dim(),
                    kind.name()
                ),
            });
        }
        if kind.recipe().oracle.is_some() && learners.len() != exp.training_media().len() {
            return Err(ExperimentError::Corrupt {
                path: dir.to_path_buf(),
                reason: format!(
                    "an oracle needs one learner per training medium ({}), found {}",
                    exp.training_media().len(),
                    learners.len()
                ),
            });
        }
        let inner = ContextualPpo::from_parts(learners, detector, Self::switching_of(&kind, exp), job.seed(exp))?;
        Ok(Self::assemble(kind, exp, Brain::Contextual(inner)))
    }

    /// A `recurrent` agent restored from [`Agent::save`], checked against the configuration.
    fn load_recurrent(kind: AgentKind, exp: &Experiment, dir: &Path) -> Result<Self, ExperimentError> {
        let ppo = RecurrentPpo::load(&dir.join(RECURRENT_FILE))?;
        let want = Self::recurrent_params(exp)?.params();
        let obs_dim = Self::obs_dim_of(&kind, exp);
        if ppo.obs_dim() != obs_dim || ppo.config().gru_hidden != want.gru_hidden {
            return Err(ExperimentError::Corrupt {
                path: dir.join(RECURRENT_FILE),
                reason: format!(
                    "a recurrent learner of {} inputs and {} units; this configuration's has {} and {}",
                    ppo.obs_dim(),
                    ppo.config().gru_hidden,
                    obs_dim,
                    want.gru_hidden
                ),
            });
        }
        Ok(Self::recurrent(kind, exp, ppo))
    }
}
