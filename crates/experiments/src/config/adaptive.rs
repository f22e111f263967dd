//! The checked `[detection.adaptive]`: the rules of the `adaptive` kind
//! ([`crate::config::AdaptiveConfig`] is what a configuration writes).

use context_detect::DetectorValidParams;
use context_ppo::SwitchingValidParams;

use super::AdaptiveConfig;
use crate::kinds::AdaptiveRule;

/// The checked rules of the `adaptive` kind (`[detection.adaptive]`): the detecting agent's
/// detector with `recognise_while_untrusted`, its switching rules with the probe, in training
/// and at deployment, and whether only the contexts opened at deployment learn there.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveRules {
    detector: DetectorValidParams,
    switching: SwitchingValidParams,
    learn_opened: bool,
}

impl AdaptiveRules {
    /// The rules from their checked parts ([`crate::config::ExperimentConfig::check`] makes them).
    pub(crate) fn new(detector: DetectorValidParams, switching: SwitchingValidParams, learn_opened: bool) -> Self {
        Self { detector, switching, learn_opened }
    }
    /// The kind's detector parameters.
    pub fn detector(&self) -> &DetectorValidParams {
        &self.detector
    }
    /// The kind's switching rules (training and deployment).
    pub fn switching(&self) -> SwitchingValidParams {
        self.switching
    }
    /// Whether at deployment only the contexts opened there learn, whatever the test says.
    pub fn learn_opened(&self) -> bool {
        self.learn_opened
    }
}

impl AdaptiveConfig {
    /// The same rules with `rule` left out: no probe (`probe_steps = 0`), no hand-back
    /// (`recognise_while_untrusted = false`), no reuse of an untrusted context
    /// (`reuse_untrusted = false`), or every context learning at deployment as the test says
    /// (`learn_opened = false`).
    ///
    /// ```
    /// use experiments::config::AdaptiveConfig;
    /// use experiments::kinds::AdaptiveRule;
    /// let all = AdaptiveConfig::default();
    /// assert_eq!(all.without(AdaptiveRule::Probe), AdaptiveConfig { probe_steps: 0, ..all });
    /// assert_eq!(all.without(AdaptiveRule::LearnOpened), AdaptiveConfig { learn_opened: false, ..all });
    /// ```
    pub fn without(self, rule: AdaptiveRule) -> AdaptiveConfig {
        match rule {
            AdaptiveRule::Probe => AdaptiveConfig { probe_steps: 0, ..self },
            AdaptiveRule::Recognise => AdaptiveConfig { recognise_while_untrusted: false, ..self },
            AdaptiveRule::Reuse => AdaptiveConfig { reuse_untrusted: false, ..self },
            AdaptiveRule::LearnOpened => AdaptiveConfig { learn_opened: false, ..self },
        }
    }
}

/// The checked rules of `[detection.adaptive]` with every rule, and with each left out in turn
/// (what the leave-one-out kinds follow), all checked with the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveFamily {
    all: AdaptiveRules,
    /// In [`AdaptiveRule::ALL`]'s order.
    left_out: [AdaptiveRules; 4],
}

impl AdaptiveFamily {
    /// The family from the rules checked with every rule and with each left out, in
    /// [`AdaptiveRule::ALL`]'s order.
    pub(crate) fn new(all: AdaptiveRules, left_out: [AdaptiveRules; 4]) -> Self {
        Self { all, left_out }
    }
    /// The rules with `without` left out (`None`: every rule).
    pub fn rules(&self, without: Option<AdaptiveRule>) -> &AdaptiveRules {
        match without {
            None => &self.all,
            Some(AdaptiveRule::Probe) => &self.left_out[0],
            Some(AdaptiveRule::Recognise) => &self.left_out[1],
            Some(AdaptiveRule::Reuse) => &self.left_out[2],
            Some(AdaptiveRule::LearnOpened) => &self.left_out[3],
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::ExperimentConfig;
    use crate::kinds::AdaptiveRule;

    /// Each rule set of the family differs from the one with every rule in its own rule only.
    #[test]
    fn each_left_out_set_differs_in_its_rule_only() {
        let exp = ExperimentConfig::from_toml("[detection.adaptive]\n").unwrap().check().unwrap();
        let all = exp.adaptive().unwrap();
        let of = |rule| exp.adaptive_without(Some(rule)).unwrap();
        let (d, s) = (all.detector().params(), *all.switching().params());
        assert!(d.recognise_while_untrusted && d.reuse_untrusted && s.probe_steps == 200 && all.learn_opened());

        let no_probe = of(AdaptiveRule::Probe);
        assert_eq!((no_probe.detector(), no_probe.learn_opened()), (all.detector(), true));
        assert_eq!(*no_probe.switching().params(), context_ppo::SwitchingParams { probe_steps: 0, ..s });

        let no_recognise = of(AdaptiveRule::Recognise);
        let without = context_detect::DetectorParams { recognise_while_untrusted: false, ..d.clone() };
        assert_eq!(*no_recognise.detector().params(), without);
        assert_eq!((no_recognise.switching(), no_recognise.learn_opened()), (all.switching(), true));

        let no_reuse = of(AdaptiveRule::Reuse);
        assert_eq!(
            *no_reuse.detector().params(),
            context_detect::DetectorParams { reuse_untrusted: false, ..d.clone() }
        );
        let switching = context_ppo::SwitchingParams { probe_untrusted: false, ..s };
        assert_eq!((*no_reuse.switching().params(), no_reuse.learn_opened()), (switching, true));

        let no_learn = of(AdaptiveRule::LearnOpened);
        assert_eq!((no_learn.detector(), no_learn.switching()), (all.detector(), all.switching()));
        assert!(!no_learn.learn_opened());
    }
}
