//! What a kind is, as the agents, plots, report and studies read it: its [`About`] card (name,
//! words, colour, [`Role`], [`Place`], [`Recipe`]), the [`Kind`] trait each kind's file
//! implements, and the [`Roster`] of an experiment it is present in.

use plotters::style::RGBColor;

use crate::world::MediumIx;

/// The first seed slot of kinds added after the paper's ([`Kind::seed_slot`]): far above the
/// slots of the specialists of `training.specialists` (`n + 4` on).
pub const NEW_KIND_SLOTS: u64 = 1 << 20;

/// What a kind is for in the argument: the studies, the report and the summary group kinds by
/// it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// It detects its context (it has a detector): `cd`, `adaptive`.
    Detecting,
    /// Trained through the switches without a detector and not told the medium: `single`,
    /// `history`.
    Baseline,
    /// Told the true medium: `oracle`, `oracle_fresh`.
    Oracle,
    /// Trained in one medium only.
    Specialist,
}

impl Role {
    /// Whether kinds of this role train through the switching cycle (all but the specialists).
    pub fn trains_through_the_cycle(self) -> bool {
        self != Role::Specialist
    }
    /// Whether the kind is one of the paper's comparisons without detection trained through the
    /// cycle (a baseline or an oracle): the summary gives each its own keys.
    pub fn is_reference(self) -> bool {
        matches!(self, Role::Baseline | Role::Oracle)
    }
    /// Where kinds of this role stand in the report's tables of references: the baselines, then
    /// the oracles (each in [`AgentKind::all`](super::AgentKind::all)'s order, by a stable sort on this rank).
    pub fn report_rank(self) -> u8 {
        match self {
            Role::Detecting => 0,
            Role::Baseline => 1,
            Role::Oracle => 2,
            Role::Specialist => 3,
        }
    }
}

/// Where a kind stands in report order ([`AgentKind::all`](super::AgentKind::all)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Place {
    /// Before every specialist.
    First,
    /// After the specialists of the training media, before those of `training.specialists`.
    AfterTrainingSpecialists,
    /// After every specialist.
    Last,
}

/// Whose rules a kind follows: the configuration's (`[detection]`, `[detection.switching]`,
/// `evaluation.probe_steps` at deployment) or the adaptive kind's own (`[detection.adaptive]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rules {
    /// The configuration's detector and switching rules.
    Configured,
    /// `[detection.adaptive]`'s detector and switching rules, in training and at deployment (an
    /// experiment without that table has no such kind).
    Adaptive,
}

/// One rule of `[detection.adaptive]` (docs/context-detection.md), for the kinds that leave one
/// out to measure what it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AdaptiveRule {
    /// At a new context, probe the known policies and copy the one that earns most
    /// (`probe_steps`; left out: 0, the acting policy is copied, as MBCD).
    Probe,
    /// While untrusted, hand back to a trusted context that explains the stream again
    /// (`recognise_while_untrusted`).
    Recognise,
    /// While untrusted, a new-context alarm re-selects and probes that context instead of
    /// opening another (`reuse_untrusted`).
    Reuse,
    /// At deployment, only the contexts opened there learn (`learn_opened`; left out: as the
    /// test says).
    LearnOpened,
}

impl AdaptiveRule {
    /// Every rule, in the order of `[detection.adaptive]`.
    pub const ALL: [AdaptiveRule; 4] =
        [AdaptiveRule::Probe, AdaptiveRule::Recognise, AdaptiveRule::Reuse, AdaptiveRule::LearnOpened];
}

/// How an oracle's learners start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OracleStart {
    /// As the detecting agent's contexts do (`detection.new_context_policy`).
    AsDetecting,
    /// Each learner fresh (independently initialised).
    Fresh,
}

/// What an agent of a kind is made of: plain data the agents read
/// ([`crate::agent::Agent::new`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recipe {
    /// Whether it runs a detector (with [`Recipe::rules`]' parameters and partial models).
    pub detector: bool,
    /// Whose detector and switching rules it follows.
    pub rules: Rules,
    /// Whether its policy reads a window of its last `training.history_steps` steps.
    pub memory: bool,
    /// An oracle: one learner per training medium, told the medium, starting so.
    pub oracle: Option<OracleStart>,
    /// Whether at deployment only the contexts it opens there learn, when its rules say so
    /// (`[detection.adaptive] learn_opened`), whatever the test says.
    pub learns_opened_only: bool,
    /// With [`Rules::Adaptive`], the one rule it leaves out (`None`: every rule).
    pub without: Option<AdaptiveRule>,
    /// Its policy is one recurrent learner (`[training.recurrent]`) reading the arm lengths and
    /// the last step (lengths, rates, reward: RL²'s last action and reward), remembering through
    /// a GRU what it felt; no detector.
    pub recurrent: bool,
    /// An oracle told, at deployment, the training medium most of its spheres stand in (their
    /// contacts: on the substrate or in the fluid) rather than the schedule's medium — a bound at
    /// interfaces and in media it never trained in. (Training media are uniform: there the two
    /// tell the same, so it trains as the oracle does.)
    pub told_contacts: bool,
}

impl Recipe {
    /// One learner, no detector, no memory, the configuration's rules: `single` and the
    /// specialists.
    pub const PLAIN: Recipe = Recipe {
        detector: false,
        rules: Rules::Configured,
        memory: false,
        oracle: None,
        learns_opened_only: false,
        without: None,
        recurrent: false,
        told_contacts: false,
    };

    /// The recipe as training reads it: what acts at deployment only — learning only where it
    /// opened ([`Recipe::learns_opened_only`], and leaving that rule out), being told its
    /// contacts ([`Recipe::told_contacts`]: training media are uniform, so the contacts tell the
    /// medium) — set as [`Recipe::PLAIN`] has it. Two kinds with the same training recipe, seed
    /// slot and training schedule train the same agent, bit for bit
    /// ([`AgentKind::trains_as`](super::AgentKind::trains_as)).
    ///
    /// ```
    /// use experiments::kinds::{AdaptiveRule, AgentKind, Recipe};
    /// let adaptive = AgentKind::Adaptive.recipe();
    /// let without = Recipe { without: Some(AdaptiveRule::LearnOpened), ..adaptive };
    /// assert_eq!(without.trained(), adaptive.trained());
    /// let no_probe = Recipe { without: Some(AdaptiveRule::Probe), ..adaptive };
    /// assert_ne!(no_probe.trained(), adaptive.trained());
    /// ```
    pub fn trained(self) -> Recipe {
        Recipe {
            learns_opened_only: false,
            without: self.without.filter(|rule| *rule != AdaptiveRule::LearnOpened),
            told_contacts: false,
            ..self
        }
    }
}

/// What a kind is, as plain data: its words, colour, role, place and recipe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct About {
    /// The name in files and on the command line (`cd`, `single`, …).
    pub name: &'static str,
    /// A legend's words (`context detection`, `one policy, no detection`, …).
    pub legend: &'static str,
    /// The report's short words for it in tables (`detecting`, `oracle (fresh)`, …).
    pub words: &'static str,
    /// Its colour, in every figure.
    pub colour: RGBColor,
    /// What it is for.
    pub role: Role,
    /// Where it stands in report order.
    pub place: Place,
    /// What it is made of.
    pub recipe: Recipe,
}

/// A kind of agent (one file of this module each; see the module documentation): what it is
/// ([`Kind::about`]), when an experiment has it and which seeds it takes.
///
/// ```
/// use experiments::kinds::{AgentKind, Role};
/// let cd = AgentKind::ContextDetecting.card().unwrap();
/// assert_eq!((cd.name(), cd.role()), ("cd", Role::Detecting));
/// assert!(cd.recipe().detector);
/// ```
pub trait Kind: Sync {
    /// What the kind is.
    fn about(&self) -> About;
    /// Whether experiment `exp` has this kind (for a kind trained through the cycle, only where
    /// the cycle has two or more media).
    fn present(&self, exp: &dyn Roster) -> bool;
    /// The slot whose seed stream it takes, given `n` training media (see the module
    /// documentation).
    fn seed_slot(&self, n: u64) -> u64;
    /// [`About::name`].
    fn name(&self) -> &'static str {
        self.about().name
    }
    /// [`About::legend`].
    fn legend(&self) -> &'static str {
        self.about().legend
    }
    /// [`About::words`].
    fn words(&self) -> &'static str {
        self.about().words
    }
    /// [`About::colour`].
    fn colour(&self) -> RGBColor {
        self.about().colour
    }
    /// [`About::role`].
    fn role(&self) -> Role {
        self.about().role
    }
    /// [`About::place`].
    fn place(&self) -> Place {
        self.about().place
    }
    /// [`About::recipe`].
    fn recipe(&self) -> Recipe {
        self.about().recipe
    }
}

/// What the kinds need to know of an experiment (the checked configuration,
/// [`crate::config::Experiment`], is one): which media it trains in, what its configuration
/// asks for. The kinds sit below the configuration, so that its study plans hold kinds, not
/// names.
pub trait Roster {
    /// The media of the training cycle, each once, in order of first appearance.
    fn training_media(&self) -> &[MediumIx];
    /// The media of `training.specialists` (outside the cycle).
    fn other_specialists(&self) -> &[MediumIx];
    /// The training cycle, one medium per `switch_every_episodes` episodes.
    fn cycle(&self) -> &[MediumIx];
    /// Episodes per medium of the cycle.
    fn switch_every_episodes(&self) -> u64;
    /// The name of medium `m`.
    fn medium_name(&self, m: MediumIx) -> &str;
    /// The medium named `name`.
    fn medium_index(&self, name: &str) -> Option<MediumIx>;
    /// `training.history_steps`.
    fn history_steps(&self) -> usize;
    /// `training.fresh_oracle`.
    fn fresh_oracle(&self) -> bool;
    /// `training.contact_oracle`.
    fn contact_oracle(&self) -> bool;
    /// Whether the configuration has `[training.recurrent]`.
    fn has_recurrent(&self) -> bool;
    /// Whether the configuration has `[detection.adaptive]`.
    fn has_adaptive_rules(&self) -> bool;
    /// Whether it also trains the adaptive kind with each rule left out in turn
    /// (`[detection.adaptive] leave_one_out`).
    fn leaves_adaptive_rules_out(&self) -> bool;
}

/// Whether the training cycle of `exp` has two or more media (the baselines and oracles come
/// only then).
pub(super) fn has_switching_cycle(exp: &dyn Roster) -> bool {
    exp.training_media().len() >= 2
}
