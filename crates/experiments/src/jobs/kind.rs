//! The kinds of agent: the context-detecting agent and one specialist per training medium, and
//! the medium schedule each trains in.

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::world::{MediumIx, Schedule};

/// The kinds of agent: the context-detecting agent, and one specialist per training medium.
///
/// Serialised (and in files) by name: `cd`, `<medium>_specialist`.
///
/// ```
/// use experiments::jobs::AgentKind;
/// let k = AgentKind::from_name("friction_specialist").unwrap();
/// assert_eq!(k, AgentKind::Specialist("friction".into()));
/// assert_eq!(k.name(), "friction_specialist");
/// assert_eq!(AgentKind::from_name("cd"), Some(AgentKind::ContextDetecting));
/// assert_eq!(AgentKind::from_name("robot"), None);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum AgentKind {
    /// Trained in the training cycle with context detection (blue in the paper).
    ContextDetecting,
    /// Trained only in the named medium, no detection (the paper's green fluid and red
    /// friction specialists).
    Specialist(String),
}

impl From<AgentKind> for String {
    fn from(k: AgentKind) -> String {
        k.name()
    }
}

impl TryFrom<String> for AgentKind {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        AgentKind::from_name(&s).ok_or_else(|| format!("unknown agent kind {s:?}"))
    }
}

impl AgentKind {
    /// Every kind of an experiment, in report order: the detecting agent, then the specialist of
    /// each training medium.
    pub fn all(exp: &Experiment) -> Vec<AgentKind> {
        std::iter::once(AgentKind::ContextDetecting)
            .chain(exp.training_media().iter().map(|&m| AgentKind::Specialist(exp.media()[m].name.clone())))
            .collect()
    }

    /// Name used in files (`cd`, `viscous_specialist`, …).
    pub fn name(&self) -> String {
        match self {
            AgentKind::ContextDetecting => "cd".into(),
            AgentKind::Specialist(m) => format!("{m}_specialist"),
        }
    }

    /// Parse [`AgentKind::name`] (the medium is checked against an experiment elsewhere).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cd" => Some(AgentKind::ContextDetecting),
            _ => name.strip_suffix("_specialist").filter(|m| !m.is_empty()).map(|m| AgentKind::Specialist(m.into())),
        }
    }

    /// The specialist's medium (`None` for the detecting agent or a medium `exp` lacks).
    pub fn medium(&self, exp: &Experiment) -> Option<MediumIx> {
        match self {
            AgentKind::ContextDetecting => None,
            AgentKind::Specialist(m) => exp.medium_index(m),
        }
    }

    /// The medium schedule the agent trains in.
    pub fn training_schedule(&self, exp: &Experiment) -> Result<Schedule, ExperimentError> {
        let every = exp.config().training.switch_every_episodes;
        match self {
            AgentKind::ContextDetecting => Ok(Schedule::CycleEpisodes { episodes: every, cycle: exp.cycle().to_vec() }),
            AgentKind::Specialist(_) => self
                .medium(exp)
                .map(|medium| Schedule::Fixed { medium })
                .ok_or_else(|| ExperimentError::Usage(format!("{}: no such medium in the configuration", self.name()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;

    fn exp() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap().check().unwrap()
    }

    /// Names round-trip; the specialists train in one medium, the detecting agent goes through
    /// `training.cycle`, `switch_every_episodes` episodes each.
    #[test]
    fn kinds_have_names_and_training_schedules() {
        let exp = exp();
        let kinds = AgentKind::all(&exp);
        assert_eq!(
            kinds.iter().map(AgentKind::name).collect::<Vec<_>>(),
            ["cd", "viscous_specialist", "friction_specialist"]
        );
        for k in &kinds {
            assert_eq!(AgentKind::from_name(&k.name()).as_ref(), Some(k));
        }
        assert_eq!(AgentKind::from_name("robot"), None);
        assert_eq!(AgentKind::from_name("_specialist"), None);
        let (viscous, friction) = (exp.medium_index("viscous").unwrap(), exp.medium_index("friction").unwrap());
        let s = AgentKind::ContextDetecting.training_schedule(&exp).unwrap();
        let every = exp.config().training.switch_every_episodes;
        assert_eq!(s.medium_at(0, 0), viscous);
        assert_eq!(s.medium_at(every - 1, 0), viscous);
        assert_eq!(s.medium_at(every, 0), friction);
        assert_eq!(s.medium_at(2 * every, 0), viscous);
        let f = kinds[2].training_schedule(&exp).unwrap();
        assert!((0..5 * every).all(|e| f.medium_at(e, 0) == friction));
        assert!(AgentKind::Specialist("honey".into()).training_schedule(&exp).is_err());
    }
}
