//! The kinds of agent, one file each: the context-detecting agent (`cd`), one specialist per
//! medium, the baselines the paper's argument needs — one policy through the same switches
//! (`single`), the same with a memory of its last steps (`history`), one policy per medium told
//! the true medium (`oracle`, and `oracle_fresh` whose learners start apart) — and the project's
//! own detecting agent (`adaptive`), and a policy with a recurrent memory (`recurrent`).
//!
//! A kind is a [`Kind`]: what it is as plain data ([`About`]: its name, legend, colour and
//! report words, its [`Role`], its place, its [`Recipe`]), when an experiment has it and the
//! seed slot it takes. The recipe says what the agent is made of (a detector or none, whose
//! rules, a memory, oracle contexts, how it learns at deployment). The agents, plots, report
//! and summary read the recipe and the role, never a kind's name. The specialists are a
//! family, one kind per medium ([`specialist`]).
//!
//! The registry (`registry!` below) lists the fixed kinds; the macro makes [`AgentKind`]
//! of them (one variant each, plus [`AgentKind::Specialist`]), with [`AgentKind::from_name`] and
//! the dispatch [`AgentKind::card`]. A new kind is one file and one registry line.
//!
//! The kinds of an experiment, in report order ([`AgentKind::all`]): the kinds of
//! [`Place::First`], the specialists of the training media, the kinds of
//! [`Place::AfterTrainingSpecialists`], the specialists of `training.specialists` (media outside
//! the cycle), then the kinds of [`Place::Last`] — each group in registry order, each kind only
//! where [`Kind::present`] says the experiment has it.
//!
//! ## Seed slots
//! A kind's seeds derive from its slot ([`AgentKind::seed_slot`], through
//! [`Stream::Kind`](crate::seeds::Stream::Kind)), fixed whichever other kinds a configuration
//! has, so that a study that adds a kind still trains — and can take over — the paper's agents.
//! With `n` training media: `cd` 0, the specialists of the training media `1..=n`, `single`
//! `n + 1`, `oracle` `n + 2`, `history` `n + 3`, the specialists of `training.specialists`
//! `n + 4` on; `oracle_fresh` and `oracle_contact` take the oracle's slot and `adaptive` the detecting agent's, to
//! be paired with them. A new kind takes a slot of its own from [`NEW_KIND_SLOTS`] on (one no
//! specialist reaches in practice) or shares one to be paired: `recurrent` takes the first.

mod card;
pub mod specialist;

pub use card::{About, AdaptiveRule, Kind, NEW_KIND_SLOTS, OracleStart, Place, Recipe, Role, Roster, Rules};
pub use cd::{COLOUR as CD_COLOUR, NAME as CD_NAME};

use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::world::{MediumIx, Schedule};
use card::has_switching_cycle;

/// Makes [`AgentKind`] from the registry: the kinds' modules (`name => file::Type`), one
/// variant per fixed kind (its documentation the line's), [`AgentKind::Specialist`], the fixed
/// kinds in registry order ([`AgentKind::FIXED`]) and the dispatch [`AgentKind::card`].
macro_rules! registry {
    ($( $(#[$doc:meta])* $variant:ident => $module:ident :: $ty:ident, )*) => {
        $(mod $module;)*

        /// The kinds of agent (see the [module documentation](self)).
        ///
        /// Serialised (and in files) by name: `cd`, `<medium>_specialist`, `single`, `oracle`,
        /// `history`, `oracle_fresh`, `adaptive`, `recurrent`, `oracle_contact`.
        ///
        /// ```
        /// use experiments::kinds::AgentKind;
        /// let k = AgentKind::from_name("friction_specialist").unwrap();
        /// assert_eq!(k, AgentKind::Specialist("friction".into()));
        /// assert_eq!(k.name(), "friction_specialist");
        /// assert_eq!(AgentKind::from_name("cd"), Some(AgentKind::ContextDetecting));
        /// assert_eq!(AgentKind::from_name("oracle_fresh"), Some(AgentKind::OracleFresh));
        /// assert_eq!(AgentKind::from_name("robot"), None);
        /// ```
        #[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(into = "String", try_from = "String")]
        pub enum AgentKind {
            $( $(#[$doc])* $variant, )*
            /// Trained only in the named medium, no detection (the paper's green fluid and red
            /// friction specialists): [`specialist`].
            Specialist(String),
        }

        impl AgentKind {
            /// The fixed kinds (every kind but the specialists), in registry order.
            pub const FIXED: &'static [AgentKind] = &[$(AgentKind::$variant),*];

            /// The kind's [`Kind`] (`None` for a specialist, whose functions are
            /// [`specialist`]'s).
            pub fn card(&self) -> Option<&'static dyn Kind> {
                match self {
                    $(AgentKind::$variant => Some(&$module::$ty),)*
                    AgentKind::Specialist(_) => None,
                }
            }
        }
    };
}

registry! {
    /// Trained in the training cycle with context detection (blue in the paper).
    ContextDetecting => cd::ContextDetecting,
    /// One PPO learner trained through the detecting agent's switching schedule without
    /// detection: plain RL in a changing world, the baseline the paper argues against.
    Single => single::Single,
    /// One learner per training medium, told the true medium at every step: the bound on what
    /// a detector can add (in a medium it did not train in, it keeps the learner of the last
    /// medium it knows).
    Oracle => oracle::Oracle,
    /// One PPO learner through the same switches as `single`, no detector, whose observation is
    /// the arm lengths and the last `training.history_steps` steps.
    History => history::History,
    /// The oracle with every learner fresh from the start, paired with the oracle.
    OracleFresh => oracle_fresh::OracleFresh,
    /// The project's own detecting agent (`[detection.adaptive]`), paired with `cd`.
    Adaptive => adaptive::Adaptive,
    /// `adaptive` without the probe (`[detection.adaptive] leave_one_out`).
    AdaptiveNoProbe => adaptive_no_probe::AdaptiveNoProbe,
    /// `adaptive` without the hand-back to a trusted context.
    AdaptiveNoRecognise => adaptive_no_recognise::AdaptiveNoRecognise,
    /// `adaptive` without the reuse of an untrusted context.
    AdaptiveNoReuse => adaptive_no_reuse::AdaptiveNoReuse,
    /// `adaptive` with every context learning at deployment as the test says.
    AdaptiveNoLearnOpened => adaptive_no_learn_opened::AdaptiveNoLearnOpened,
    /// One recurrent (GRU) learner through the same switches as `single`, no detector
    /// (`[training.recurrent]`).
    Recurrent => recurrent::Recurrent,
    /// The oracle told the training medium its spheres stand in (`training.contact_oracle`).
    OracleContact => oracle_contact::OracleContact,
}

impl From<AgentKind> for String {
    fn from(k: AgentKind) -> String {
        k.name()
    }
}

/// A name that is no kind's ([`AgentKind::from_name`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown agent kind {0:?}")]
pub struct UnknownKind(pub String);

impl TryFrom<String> for AgentKind {
    type Error = UnknownKind;
    fn try_from(s: String) -> Result<Self, UnknownKind> {
        AgentKind::from_name(&s).ok_or(UnknownKind(s))
    }
}

impl AgentKind {
    /// Every kind of an experiment, in report order (see the module documentation). A kind's
    /// seeds derive from its fixed slot ([`AgentKind::seed_slot`]), not from its place here.
    ///
    /// ```
    /// use experiments::config::ExperimentConfig;
    /// use experiments::kinds::AgentKind;
    /// let paper = ExperimentConfig::default().check().unwrap();
    /// let names: Vec<String> = AgentKind::all(&paper).iter().map(AgentKind::name).collect();
    /// assert_eq!(names, ["cd", "viscous_specialist", "friction_specialist", "single", "oracle", "history", "oracle_fresh"]);
    /// ```
    pub fn all(exp: &dyn Roster) -> Vec<AgentKind> {
        let fixed = |place: Place| {
            Self::FIXED.iter().filter(move |k| k.card().is_some_and(|c| c.place() == place && c.present(exp))).cloned()
        };
        let specialist = |&m: &MediumIx| AgentKind::Specialist(exp.medium_name(m).to_string());
        fixed(Place::First)
            .chain(exp.training_media().iter().map(specialist))
            .chain(fixed(Place::AfterTrainingSpecialists))
            .chain(exp.other_specialists().iter().map(specialist))
            .chain(fixed(Place::Last))
            .collect()
    }

    /// The slot whose seed stream the kind takes ([`Job::seed`](crate::jobs::Job::seed); the
    /// module documentation gives the table).
    ///
    /// ```
    /// use experiments::config::ExperimentConfig;
    /// use experiments::kinds::AgentKind;
    /// let paper = ExperimentConfig::default().check().unwrap();
    /// let slots: Vec<u64> = AgentKind::all(&paper).iter().map(|k| k.seed_slot(&paper)).collect();
    /// assert_eq!(slots, [0, 1, 2, 3, 4, 5, 4]); // cd, 2 specialists, single, oracle, history, oracle_fresh
    /// ```
    pub fn seed_slot(&self, exp: &dyn Roster) -> u64 {
        let n = exp.training_media().len() as u64;
        match self {
            AgentKind::Specialist(m) => specialist::seed_slot(m, exp),
            k => k.card().map_or(0, |c| c.seed_slot(n)),
        }
    }

    /// What the kind is for.
    pub fn role(&self) -> Role {
        self.card().map_or(specialist::ROLE, |c| c.role())
    }

    /// What an agent of the kind is made of.
    pub fn recipe(&self) -> Recipe {
        self.card().map_or(specialist::RECIPE, |c| c.recipe())
    }

    /// Whether the kind detects its context (`cd`, `adaptive`): it has a detector.
    pub fn detects(&self) -> bool {
        self.role() == Role::Detecting
    }

    /// Whether the agent trains through the switching cycle (every kind but the specialists).
    pub fn trains_through_the_cycle(&self) -> bool {
        self.role().trains_through_the_cycle()
    }

    /// Name used in files (`cd`, `viscous_specialist`, …).
    pub fn name(&self) -> String {
        match self {
            AgentKind::Specialist(m) => specialist::name(m),
            k => k.card().map_or_else(String::new, |c| c.name().to_string()),
        }
    }

    /// Parse [`AgentKind::name`] (the medium is checked against an experiment elsewhere).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::FIXED
            .iter()
            .find(|k| k.card().is_some_and(|c| c.name() == name))
            .cloned()
            .or_else(|| specialist::medium_of(name).map(|m| AgentKind::Specialist(m.into())))
    }

    /// The specialist's medium (`None` for the other kinds or a medium `exp` lacks).
    pub fn medium(&self, exp: &dyn Roster) -> Option<MediumIx> {
        match self {
            AgentKind::Specialist(m) => exp.medium_index(m),
            _ => None,
        }
    }

    /// A legend's words for the kind (`context detection`, `fluid specialist` — the viscous
    /// medium's, as the text calls it —, `friction specialist`, `one policy, no detection`, …).
    pub fn legend(&self) -> String {
        match self {
            AgentKind::Specialist(m) => specialist::legend(m),
            k => k.card().map_or_else(String::new, |c| c.legend().to_string()),
        }
    }

    /// The report's short words for the kind in its tables (`detecting`, `fluid specialist`,
    /// `single`, `oracle (fresh)`, …).
    pub fn words(&self) -> String {
        match self {
            AgentKind::Specialist(m) => specialist::legend(m),
            k => k.card().map_or_else(String::new, |c| c.words().to_string()),
        }
    }

    /// The kind's colour given the training media in order: one colour per kind in every
    /// figure (a specialist's by its medium's place among them).
    pub fn colour(&self, training_media: &[&str]) -> RGBColor {
        match self {
            AgentKind::Specialist(m) => specialist::colour(m, training_media),
            k => k.card().map_or(RGBColor(0, 0, 0), |c| c.colour()),
        }
    }

    /// The kind whose training this kind's is, bit for bit, if another kind of `exp` comes first
    /// with the same seed slot, training schedule and [training recipe](Recipe::trained): a kind
    /// that differs from it only at deployment (`adaptive_no_learn_opened` trains as `adaptive`,
    /// `oracle_contact` as `oracle`). A run takes that kind's trained agent instead of training
    /// it again (`crate::reproduce`; its `twin_tests.rs` trains both and compares).
    ///
    /// ```
    /// use experiments::config::{AdaptiveConfig, ExperimentConfig};
    /// use experiments::kinds::AgentKind;
    /// let mut cfg = ExperimentConfig::default();
    /// cfg.detection.adaptive = Some(AdaptiveConfig { leave_one_out: true, ..AdaptiveConfig::default() });
    /// cfg.training.contact_oracle = true;
    /// let exp = cfg.check().unwrap();
    /// assert_eq!(AgentKind::AdaptiveNoLearnOpened.trains_as(&exp).unwrap(), Some(AgentKind::Adaptive));
    /// assert_eq!(AgentKind::OracleContact.trains_as(&exp).unwrap(), Some(AgentKind::Oracle));
    /// assert_eq!(AgentKind::AdaptiveNoProbe.trains_as(&exp).unwrap(), None);
    /// assert_eq!(AgentKind::Adaptive.trains_as(&exp).unwrap(), None);
    /// ```
    pub fn trains_as(&self, exp: &dyn Roster) -> Result<Option<AgentKind>, ExperimentError> {
        let key = |k: &AgentKind| -> Result<_, ExperimentError> {
            Ok((k.seed_slot(exp), k.training_schedule(exp)?, k.recipe().trained()))
        };
        let mine = key(self)?;
        for k in Self::all(exp) {
            if k == *self {
                return Ok(None);
            }
            if key(&k)? == mine {
                return Ok(Some(k));
            }
        }
        Ok(None)
    }

    /// The medium schedule the agent trains in: the training cycle, `switch_every_episodes`
    /// episodes per medium, or a specialist's one medium.
    pub fn training_schedule(&self, exp: &dyn Roster) -> Result<Schedule, ExperimentError> {
        if self.trains_through_the_cycle() {
            return Ok(Schedule::CycleEpisodes { episodes: exp.switch_every_episodes(), cycle: exp.cycle().to_vec() });
        }
        self.medium(exp)
            .map(|medium| Schedule::Fixed { medium })
            .ok_or_else(|| ExperimentError::NoSuchSpecialist { kind: self.name() })
    }
}

/// The kinds' names for a command line's help: every fixed kind with its legend, then the
/// specialists' form.
///
/// ```
/// let help = experiments::kinds::names_help();
/// assert!(help.starts_with("cd: context detection; single: one policy, no detection; "));
/// assert!(help.ends_with("; MEDIUM_specialist: trained in that medium only"));
/// ```
pub fn names_help() -> String {
    let fixed: Vec<String> =
        AgentKind::FIXED.iter().filter_map(AgentKind::card).map(|c| format!("{}: {}", c.name(), c.legend())).collect();
    format!("{}; MEDIUM_specialist: trained in that medium only", fixed.join("; "))
}

/// The colour of the agent kind named `kind` (`cd`, `single`, `<medium>_specialist`, …) given
/// the training media in order ([`AgentKind::colour`]; a name that is no kind's is drawn as a
/// specialist of no training medium).
///
/// ```
/// use experiments::kinds::{colour_of, AgentKind};
/// let media = ["viscous", "friction"];
/// assert_eq!(colour_of("cd", &media), AgentKind::ContextDetecting.colour(&media));
/// assert_ne!(colour_of("friction_specialist", &media), colour_of("viscous_specialist", &media));
/// ```
pub fn colour_of(kind: &str, training_media: &[&str]) -> RGBColor {
    AgentKind::from_name(kind).map_or_else(|| specialist::colour(kind, training_media), |k| k.colour(training_media))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Experiment, ExperimentConfig};

    fn exp() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap().check().unwrap()
    }

    /// A cycle of one medium has no baselines: the detecting agent and its specialist only.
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

    /// With `leave_one_out`, the four kinds that leave one adaptive rule out come after
    /// `adaptive`, in its seed slot (paired with it), each with its rule in its recipe; without
    /// it (the paper's runs) there are none.
    #[test]
    fn leave_one_out_adds_one_paired_kind_per_adaptive_rule() {
        let tiny = include_str!("../../tests/data/tiny.toml");
        let with = |table: &str| ExperimentConfig::from_toml(&format!("{tiny}\n{table}")).unwrap().check().unwrap();
        let names = |exp: &Experiment| AgentKind::all(exp).iter().map(AgentKind::name).collect::<Vec<_>>();
        let plain = with("[detection.adaptive]\n");
        assert_eq!(names(&plain).last().map(String::as_str), Some("adaptive"));
        let exp = with("[detection.adaptive]\nleave_one_out = true\n");
        let all = names(&exp);
        let tail: Vec<&str> = all[all.len() - 5..].iter().map(String::as_str).collect();
        assert_eq!(
            tail,
            ["adaptive", "adaptive_no_probe", "adaptive_no_recognise", "adaptive_no_reuse", "adaptive_no_learn_opened"]
        );
        for (name, rule) in tail[1..].iter().zip(AdaptiveRule::ALL) {
            let kind = AgentKind::from_name(name).unwrap();
            assert_eq!((kind.seed_slot(&exp), kind.role(), kind.recipe().without), (0, Role::Detecting, Some(rule)));
            assert!(kind.detects() && kind.trains_through_the_cycle());
        }
    }

    /// Names round-trip; the specialists train in one medium, every other kind goes through
    /// `training.cycle`, `switch_every_episodes` episodes each.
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
        for other in kinds.iter().filter(|k| k.trains_through_the_cycle()) {
            let b = other.training_schedule(&exp).unwrap();
            assert!((0..5 * every).all(|e| b.medium_at(e, 0) == s.medium_at(e, 0)), "the detecting agent's switches");
        }
        assert!(AgentKind::Specialist("honey".into()).training_schedule(&exp).is_err());
    }

    /// Every fixed kind has a name of its own, words and a colour no other fixed kind has, and
    /// the detecting kinds (and only they) run a detector.
    #[test]
    fn fixed_kinds_are_distinct_and_their_recipes_agree_with_their_roles() {
        let cards: Vec<&dyn Kind> = AgentKind::FIXED.iter().filter_map(AgentKind::card).collect();
        assert_eq!(cards.len(), AgentKind::FIXED.len());
        for (i, a) in cards.iter().enumerate() {
            for b in &cards[i + 1..] {
                assert_ne!(a.name(), b.name());
                assert_ne!(a.words(), b.words());
                assert_ne!(a.colour(), b.colour(), "{} and {}", a.name(), b.name());
            }
            assert_eq!(a.recipe().detector, a.role() == Role::Detecting, "{}", a.name());
            assert_eq!(a.recipe().oracle.is_some(), a.role() == Role::Oracle, "{}", a.name());
            assert!(specialist::medium_of(a.name()).is_none(), "a fixed kind's name is no specialist's");
        }
    }

    /// The paired kinds share seeds: `oracle_fresh` the oracle's, `adaptive` the detecting
    /// agent's; the others' slots are distinct.
    #[test]
    fn seed_slots_pair_what_they_should() {
        let exp = exp();
        let slot = |k: AgentKind| k.seed_slot(&exp);
        assert_eq!(slot(AgentKind::OracleFresh), slot(AgentKind::Oracle));
        assert_eq!(slot(AgentKind::Adaptive), slot(AgentKind::ContextDetecting));
        let mut slots: Vec<u64> =
            AgentKind::all(&exp).iter().filter(|k| **k != AgentKind::OracleFresh).map(|k| k.seed_slot(&exp)).collect();
        let n = slots.len();
        slots.sort_unstable();
        slots.dedup();
        assert_eq!(slots.len(), n);
    }
}
