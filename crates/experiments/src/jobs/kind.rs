//! The kinds of agent: the context-detecting agent, one specialist per training medium, and the
//! baselines the paper's argument needs — one policy trained through the same switches
//! (`single`), the same with a memory of its last steps (`history`), and one policy per medium
//! told the true medium (`oracle`, and `oracle_fresh` whose learners start apart) — and the
//! medium schedule each trains in.

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::Experiment;
use crate::world::{MediumIx, Schedule};

/// The kinds of agent: the context-detecting agent, one specialist per training medium, and,
/// when the training cycle has two or more media, the baselines `single`, `oracle`, `history`
/// (with `training.history_steps > 0`) and `oracle_fresh` (with `training.fresh_oracle`).
///
/// Serialised (and in files) by name: `cd`, `<medium>_specialist`, `single`, `oracle`,
/// `history`, `oracle_fresh`, `adaptive`.
///
/// ```
/// use experiments::jobs::AgentKind;
/// let k = AgentKind::from_name("friction_specialist").unwrap();
/// assert_eq!(k, AgentKind::Specialist("friction".into()));
/// assert_eq!(k.name(), "friction_specialist");
/// assert_eq!(AgentKind::from_name("cd"), Some(AgentKind::ContextDetecting));
/// assert_eq!(AgentKind::from_name("oracle"), Some(AgentKind::Oracle));
/// assert_eq!(AgentKind::from_name("history"), Some(AgentKind::History));
/// assert_eq!(AgentKind::from_name("oracle_fresh"), Some(AgentKind::OracleFresh));
/// assert_eq!(AgentKind::from_name("adaptive"), Some(AgentKind::Adaptive));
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
    /// wrong: the bound on what a detector can add. A medium's learner starts as the detecting
    /// agent's contexts do (`detection.new_context_policy`: in the paper a copy of the learner
    /// acting when that medium first comes), so that the two differ by detection alone. In a
    /// medium it did not train in it keeps the learner of the last medium it knows.
    Oracle,
    /// One PPO learner through the same switches as `single`, no detector, whose observation is
    /// the arm lengths and the last `training.history_steps` steps (lengths, applied rates,
    /// reward): a policy that can infer the medium from what it just felt
    /// ([`Agent`](crate::agent::Agent) states the window and its scaling).
    History,
    /// The oracle with every learner fresh from the start (independently initialised): the
    /// variant that shows what the oracle's start costs. It shares the oracle's seeds, so the
    /// two are paired.
    OracleFresh,
    /// The project's own detecting agent (`[detection.adaptive]`, docs/context-detection.md):
    /// the detecting agent with three rules beyond MBCD — at a new context it probes the
    /// policies it knows and copies the one that earns most; a context it opened hands back to
    /// a trusted one as soon as the stream is that one's again; at deployment only the contexts
    /// it opened learn. It shares the detecting agent's seeds, so the two are paired and differ
    /// by these rules alone.
    Adaptive,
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
    /// `oracle`, then the specialists of `training.specialists` (media outside the cycle), then
    /// `history` and `oracle_fresh`, then `adaptive` (with `[detection.adaptive]`). (A kind's seeds derive from its fixed slot,
    /// [`AgentKind::seed_slot`], not from its place here.)
    pub fn all(exp: &Experiment) -> Vec<AgentKind> {
        let cycles = exp.training_media().len() >= 2;
        let baselines = if cycles { vec![AgentKind::Single, AgentKind::Oracle] } else { vec![] };
        let history = (cycles && exp.history_steps() > 0).then_some(AgentKind::History);
        let fresh = (cycles && exp.fresh_oracle()).then_some(AgentKind::OracleFresh);
        let adaptive = exp.adaptive().is_some().then_some(AgentKind::Adaptive);
        let specialist = |&m: &MediumIx| AgentKind::Specialist(exp.media()[m].name.clone());
        std::iter::once(AgentKind::ContextDetecting)
            .chain(exp.training_media().iter().map(specialist))
            .chain(baselines)
            .chain(exp.other_specialists().iter().map(specialist))
            .chain(history)
            .chain(fresh)
            .chain(adaptive)
            .collect()
    }

    /// The kind whose place in [`AgentKind::all`] seeds this one: itself, but for
    /// `oracle_fresh`, which takes the oracle's seeds (the two are paired: the same first
    /// learner and training episodes, the start of the other learners apart), and `adaptive`,
    /// which takes the detecting agent's (the same learners, models and episodes, other rules).
    pub fn seed_kind(&self) -> AgentKind {
        match self {
            AgentKind::OracleFresh => AgentKind::Oracle,
            AgentKind::Adaptive => AgentKind::ContextDetecting,
            k => k.clone(),
        }
    }

    /// The slot whose seed stream the kind takes ([`Job::seed`](crate::jobs::Job::seed)): the
    /// detecting agent 0, the specialists of the `n` training media `1..=n`, `single` `n + 1`,
    /// the oracle (and `oracle_fresh`, paired with it) `n + 2`, `history` `n + 3`, and the
    /// specialists of `training.specialists` `n + 4` on. The slots are fixed, whichever other
    /// kinds a configuration has, so that a study that adds a specialist still trains — and can
    /// take over — the paper's agents. (They are the kinds' places in the paper's
    /// [`AgentKind::all`], where no specialist comes from `training.specialists`.)
    ///
    /// ```
    /// use experiments::config::ExperimentConfig;
    /// use experiments::jobs::AgentKind;
    /// let paper = ExperimentConfig::default().check().unwrap();
    /// let slots: Vec<u64> = AgentKind::all(&paper).iter().map(|k| k.seed_slot(&paper)).collect();
    /// assert_eq!(slots, [0, 1, 2, 3, 4, 5, 4]); // cd, 2 specialists, single, oracle, history, oracle_fresh
    /// ```
    pub fn seed_slot(&self, exp: &Experiment) -> u64 {
        let n = exp.training_media().len() as u64;
        let medium = |name: &str| exp.media().iter().position(|m| m.name == name);
        match self.seed_kind() {
            AgentKind::ContextDetecting | AgentKind::Adaptive => 0,
            AgentKind::Specialist(name) => {
                let m = medium(&name);
                let trained = exp.training_media().iter().position(|&t| Some(t) == m);
                let other = exp.other_specialists().iter().position(|&t| Some(t) == m);
                match (trained, other) {
                    (Some(i), _) => 1 + i as u64,
                    (None, Some(j)) => n + 4 + j as u64,
                    (None, None) => 0,
                }
            }
            AgentKind::Single => n + 1,
            AgentKind::Oracle | AgentKind::OracleFresh => n + 2,
            AgentKind::History => n + 3,
        }
    }

    /// Whether the kind is one of the baselines (no detector, trained through the cycle).
    pub fn is_baseline(&self) -> bool {
        matches!(self, AgentKind::Single | AgentKind::Oracle | AgentKind::History | AgentKind::OracleFresh)
    }

    /// Whether the kind detects its context (`cd`, `adaptive`): it has a detector.
    pub fn detects(&self) -> bool {
        matches!(self, AgentKind::ContextDetecting | AgentKind::Adaptive)
    }

    /// Whether the kind is an oracle (told the medium: one learner per training medium).
    pub fn is_oracle(&self) -> bool {
        matches!(self, AgentKind::Oracle | AgentKind::OracleFresh)
    }

    /// Name used in files (`cd`, `viscous_specialist`, …).
    pub fn name(&self) -> String {
        match self {
            AgentKind::ContextDetecting => "cd".into(),
            AgentKind::Specialist(m) => format!("{m}_specialist"),
            AgentKind::Single => "single".into(),
            AgentKind::Oracle => "oracle".into(),
            AgentKind::History => "history".into(),
            AgentKind::OracleFresh => "oracle_fresh".into(),
            AgentKind::Adaptive => "adaptive".into(),
        }
    }

    /// Parse [`AgentKind::name`] (the medium is checked against an experiment elsewhere).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cd" => Some(AgentKind::ContextDetecting),
            "single" => Some(AgentKind::Single),
            "oracle" => Some(AgentKind::Oracle),
            "history" => Some(AgentKind::History),
            "oracle_fresh" => Some(AgentKind::OracleFresh),
            "adaptive" => Some(AgentKind::Adaptive),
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

    /// A legend's words for the kind (`context detection`, `fluid specialist` — the viscous
    /// medium's, as the text calls it —, `friction specialist`, `one policy, no detection`,
    /// `oracle (told the medium)`, `one policy with memory`, `oracle, fresh learners`,
    /// `adaptive detection`).
    pub fn legend(&self) -> String {
        match self {
            AgentKind::ContextDetecting => "context detection".into(),
            AgentKind::Specialist(m) if m == "viscous" => "fluid specialist".into(),
            AgentKind::Specialist(m) => format!("{m} specialist"),
            AgentKind::Single => "one policy, no detection".into(),
            AgentKind::Oracle => "oracle (told the medium)".into(),
            AgentKind::History => "one policy with memory".into(),
            AgentKind::OracleFresh => "oracle, fresh learners".into(),
            AgentKind::Adaptive => "adaptive detection".into(),
        }
    }

    /// The medium schedule the agent trains in.
    pub fn training_schedule(&self, exp: &Experiment) -> Result<Schedule, ExperimentError> {
        let every = exp.switch_every_episodes();
        match self {
            AgentKind::ContextDetecting
            | AgentKind::Single
            | AgentKind::Oracle
            | AgentKind::History
            | AgentKind::OracleFresh
            | AgentKind::Adaptive => Ok(Schedule::CycleEpisodes { episodes: every, cycle: exp.cycle().to_vec() }),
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
            ["cd", "viscous_specialist", "friction_specialist", "single", "oracle", "history", "oracle_fresh"]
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
        for baseline in kinds.iter().filter(|k| k.is_baseline()) {
            let b = baseline.training_schedule(&exp).unwrap();
            assert!((0..5 * every).all(|e| b.medium_at(e, 0) == s.medium_at(e, 0)), "the detecting agent's switches");
        }
        assert!(AgentKind::Specialist("honey".into()).training_schedule(&exp).is_err());
    }
}
