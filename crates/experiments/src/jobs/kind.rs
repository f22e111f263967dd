//! The kinds of agent: the context-detecting agent, one specialist per training medium, and the
//! two baselines the paper's argument needs — one policy trained through the same switches
//! (`single`) and one policy per medium told the true medium (`oracle`) — and the medium schedule
//! each trains in.

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::world::{MediumIx, Schedule};

/// The kinds of agent: the context-detecting agent, one specialist per training medium, and,
/// when the training cycle has two or more media, the baselines `single` and `oracle`.
///
/// Serialised (and in files) by name: `cd`, `<medium>_specialist`, `single`, `oracle`.
///
/// ```
/// use experiments::jobs::AgentKind;
/// let k = AgentKind::from_name("friction_specialist").unwrap();
/// assert_eq!(k, AgentKind::Specialist("friction".into()));
/// assert_eq!(k.name(), "friction_specialist");
/// assert_eq!(AgentKind::from_name("cd"), Some(AgentKind::ContextDetecting));
/// assert_eq!(AgentKind::from_name("oracle"), Some(AgentKind::Oracle));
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
    /// One PPO learner trained through the detecting agent's switching schedule without
    /// detection: plain RL in a changing world, the baseline the paper argues against (its
    /// policy must serve every medium, and what it learns in one it may forget in the next).
    Single,
    /// One learner per training medium, told the true medium at every step — zero delay, never
    /// wrong: the bound on what a detector can add. In a medium it did not train in it keeps the
    /// learner of the last medium it knows.
    Oracle,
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
    /// Every kind of an experiment, in report order: the detecting agent, the specialist of each
    /// training medium, then — when the training cycle has two or more media — `single` and
    /// `oracle`, then the specialists of `training.specialists` (media outside the cycle). (A
    /// kind's seeds derive from its place here: each addition comes last so that it changed no
    /// other kind's seeds.)
    pub fn all(exp: &Experiment) -> Vec<AgentKind> {
        let baselines =
            if exp.training_media().len() >= 2 { vec![AgentKind::Single, AgentKind::Oracle] } else { vec![] };
        let specialist = |&m: &MediumIx| AgentKind::Specialist(exp.media()[m].name.clone());
        std::iter::once(AgentKind::ContextDetecting)
            .chain(exp.training_media().iter().map(specialist))
            .chain(baselines)
            .chain(exp.other_specialists().iter().map(specialist))
            .collect()
    }

    /// Name used in files (`cd`, `viscous_specialist`, …).
    pub fn name(&self) -> String {
        match self {
            AgentKind::ContextDetecting => "cd".into(),
            AgentKind::Specialist(m) => format!("{m}_specialist"),
            AgentKind::Single => "single".into(),
            AgentKind::Oracle => "oracle".into(),
        }
    }

    /// Parse [`AgentKind::name`] (the medium is checked against an experiment elsewhere).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cd" => Some(AgentKind::ContextDetecting),
            "single" => Some(AgentKind::Single),
            "oracle" => Some(AgentKind::Oracle),
            _ => name.strip_suffix("_specialist").filter(|m| !m.is_empty()).map(|m| AgentKind::Specialist(m.into())),
        }
    }

    /// The specialist's medium (`None` for the other kinds or a medium `exp` lacks).
    pub fn medium(&self, exp: &Experiment) -> Option<MediumIx> {
        match self {
            AgentKind::Specialist(m) => exp.medium_index(m),
            _ => None,
        }
    }

    /// Whether the agent trains through the switching cycle (the detecting agent and the
    /// baselines), not in one medium.
    pub fn cycles(&self) -> bool {
        !matches!(self, AgentKind::Specialist(_))
    }

    /// A legend's words for the kind (`context detection`, `friction only`, `one policy, no
    /// detection`, `oracle (told the medium)`).
    pub fn legend(&self) -> String {
        match self {
            AgentKind::ContextDetecting => "context detection".into(),
            AgentKind::Specialist(m) => format!("{m} only"),
            AgentKind::Single => "one policy, no detection".into(),
            AgentKind::Oracle => "oracle (told the medium)".into(),
        }
    }

    /// The medium schedule the agent trains in.
    pub fn training_schedule(&self, exp: &Experiment) -> Result<Schedule, ExperimentError> {
        let every = exp.switch_every_episodes();
        match self {
            AgentKind::ContextDetecting | AgentKind::Single | AgentKind::Oracle => {
                Ok(Schedule::CycleEpisodes { episodes: every, cycle: exp.cycle().to_vec() })
            }
            AgentKind::Specialist(_) => self
                .medium(exp)
                .map(|medium| Schedule::Fixed { medium })
                .ok_or_else(|| ExperimentError::NoSuchSpecialist { kind: self.name() }),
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
    /// The baselines come only with a cycle of two or more media, after the other kinds.
    #[test]
    fn one_medium_has_no_baselines() {
        let cfg = ExperimentConfig::from_toml(&format!(
            "{}\n",
            include_str!("../../tests/data/tiny.toml").replace("[training]", "[training]\ncycle = [\"friction\"]")
        ))
        .unwrap();
        let names: Vec<String> = AgentKind::all(&cfg.check().unwrap()).iter().map(AgentKind::name).collect();
        assert_eq!(names, ["cd", "friction_specialist"]);
    }

    #[test]
    fn kinds_have_names_and_training_schedules() {
        let exp = exp();
        let kinds = AgentKind::all(&exp);
        assert_eq!(
            kinds.iter().map(AgentKind::name).collect::<Vec<_>>(),
            ["cd", "viscous_specialist", "friction_specialist", "single", "oracle"]
        );
        for k in &kinds {
            assert_eq!(AgentKind::from_name(&k.name()).as_ref(), Some(k));
        }
        assert_eq!(AgentKind::from_name("robot"), None);
        assert_eq!(AgentKind::from_name("_specialist"), None);
        let (viscous, friction) = (exp.medium_index("viscous").unwrap(), exp.medium_index("friction").unwrap());
        let s = AgentKind::ContextDetecting.training_schedule(&exp).unwrap();
        let every = exp.switch_every_episodes();
        assert_eq!(s.medium_at(0, 0), viscous);
        assert_eq!(s.medium_at(every - 1, 0), viscous);
        assert_eq!(s.medium_at(every, 0), friction);
        assert_eq!(s.medium_at(2 * every, 0), viscous);
        let f = kinds[2].training_schedule(&exp).unwrap();
        assert!((0..5 * every).all(|e| f.medium_at(e, 0) == friction));
        for baseline in [AgentKind::Single, AgentKind::Oracle] {
            let b = baseline.training_schedule(&exp).unwrap();
            assert!((0..5 * every).all(|e| b.medium_at(e, 0) == s.medium_at(e, 0)), "the detecting agent's switches");
        }
        assert!(AgentKind::Specialist("honey".into()).training_schedule(&exp).is_err());
    }
}
