//! [`ContextualPpo::set_learning_rate`]: the step size of every learner, set from outside — what
//! a learning-rate schedule (Stable-Baselines3's, of the remaining progress) needs.

use context_detect::PartialModel;

use super::ContextualPpo;
use crate::ContextError;

impl<M: PartialModel + Clone> ContextualPpo<M> {
    /// Set every learner's step size from now on, and that of the learners still to be made
    /// (a learning-rate schedule's value; checked as `PpoParams::learning_rate` is, and a
    /// refused rate changes nothing).
    ///
    /// ```
    /// use context_detect::FixedGaussian;
    /// use context_ppo::{ContextualPpo, SwitchingParams};
    /// use microbot_rl::PpoParams;
    /// let ppo = PpoParams::default().check().unwrap();
    /// let switching = SwitchingParams::default().check().unwrap();
    /// let mut agent: ContextualPpo<FixedGaussian> = ContextualPpo::announced(ppo, 1, 1, 2, switching, 7).unwrap();
    /// agent.set_learning_rate(1e-4).unwrap();
    /// agent.announce(1, &[0.0], true).unwrap(); // a learner made after the change has it too
    /// assert!((0..2).all(|k| agent.learner(k).config().learning_rate == 1e-4));
    /// assert!(agent.set_learning_rate(0.0).is_err());
    /// ```
    pub fn set_learning_rate(&mut self, lr: f64) -> Result<(), ContextError> {
        let ppo = microbot_rl::PpoParams { learning_rate: lr, ..self.ppo.params().clone() }.check()?;
        for l in &mut self.learners {
            l.set_learning_rate(lr)?;
        }
        self.ppo = ppo;
        Ok(())
    }
}
