//! The checked `[detection.adaptive]`: the rules of the `adaptive` kind
//! ([`crate::config::AdaptiveConfig`] is what a configuration writes).

use context_detect::DetectorValidParams;
use context_ppo::SwitchingValidParams;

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
