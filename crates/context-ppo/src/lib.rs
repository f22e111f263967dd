//! # context-ppo — PPO with context detection
//!
//! The learning rule of Zou et al. (CNSNS 128, 2024), after Alegre et al.'s MBCD (AAMAS 2021) with PPO
//! in place of SAC: a [`context_detect::Detector`] watches every transition and keeps one
//! [`microbot_rl::Ppo`] learner per context it has detected; the agent acts with the learner of
//! the context the detector currently believes in. The rules, each unit-tested:
//!
//! 1. **Routing.** A transition is stored in the rollout of the context that was active when it
//!    was taken, and a context's learner updates once its rollout holds `update_every`
//!    transitions, the open segment bootstrapped with `V(s_{t+1})`.
//! 2. **Cut at the change point.** When the detector switches (or creates a context) it reports
//!    its change-point estimate `τ̂` (the first transition after the winning statistic was last
//!    zero). With `drop_after_change`, the old context's rollout drops what it received from
//!    `τ̂` on — taken, most likely, in the other environment — and the kept part ends a segment
//!    bootstrapped with the stored value of the first dropped state, `V(s_τ̂)`.
//! 3. **The trigger trains nobody.** The transition that triggered the switch was taken by the old
//!    policy in the new environment: it is stored in neither rollout.
//! 4. **New contexts.** A created context's learner starts as a copy of the current one (weights
//!    and optimiser state, as MBCD copies its policy) with its own sampling stream, or fresh, as
//!    configured.
//! 5. **Recurring contexts.** A context the detector re-selects resumes its own learner and
//!    rollout.
//!
//! Beyond MBCD, off by default (`SwitchingParams::probe_steps = 0` keeps the rules above exact):
//!
//! 6. **A probe of the known policies.** With `probe_steps = n > 0`, a context created while
//!    `k ≥ 2` exist does not simply copy the acting learner: each of the `k` known policies acts
//!    in turn for `n` steps with its mean action, and the new context's learner starts as a copy
//!    of the one that earned most (the first of equals), with its own sampling stream. The
//!    probe's `k n` steps train no learner (rule 3's reason: they were taken by policies on trial);
//!    a probe runs to its end — the detector's events during it move the detector, which decides
//!    the context acting after it, but not the turns. With `probe_untrusted`, a switch to a known
//!    context whose model is untrusted starts a probe too, once per context, every policy (its
//!    own included) a candidate.
//!    For a robot meeting a medium it never trained in — a shoreline — the policy that already
//!    works there may be another medium's, not the one acting when the world changed.
//!
//! **An agent that never stalls** (the `adaptive` kind of the micro-robot's experiments,
//! docs/context-detection.md) is rule 6 with a detector that recognises known contexts while
//! the current one is untrusted (`context_detect::DetectorParams::recognise_while_untrusted`):
//! a context opened at a passing disturbance starts as the best known policy and hands back to a
//! trusted context as soon as the stream is that one's again, instead of holding the agent for
//! `min_samples` steps. Learning only in the contexts opened at deployment is the caller's
//! `learn` flag of [`ContextualPpo::observe`]. Nothing of it knows the environment:
//!
//! ```
//! use context_detect::{Detector, DetectorParams, FixedGaussian};
//! use context_ppo::{ContextualPpo, SwitchingParams};
//! use microbot_rl::PpoParams;
//! let model = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
//! let detector = DetectorParams { recognise_while_untrusted: true, ..DetectorParams::mbcd() };
//! let detector = Detector::new(detector.check().unwrap(), model).unwrap();
//! let switching = SwitchingParams { probe_steps: 200, ..SwitchingParams::default() };
//! let agent = ContextualPpo::new(PpoParams::default().check().unwrap(), 1, 1, Some(detector), switching.check().unwrap(), 7).unwrap();
//! assert!(agent.detector().unwrap().params().recognise_while_untrusted);
//! ```
//!
//! Without a detector the agent is a single PPO learner fed one transition at a time — or, built
//! with [`ContextualPpo::announced`], one learner per context with the context *told* by the
//! caller ([`ContextualPpo::announce`]): the oracle that knows every switch at once, the bound
//! on what a detector can add. Rules 1 and 5 hold for it; a switch drops nothing (every stored
//! transition was taken in its own context) and the old context's open segment is closed with its
//! own `V(s)` at the state the new context acts in. Its learners start as rule 4 starts a
//! detector's new contexts: fresh all at once, or — with `NewContext::Copy` — each a copy of the
//! acting learner when its context is first announced, so that an oracle and a detecting agent
//! with the same rules differ by detection alone.
//! [`ContextualPpo::train_on`] drives it on any single-environment `microbot_rl::VecEnv`.
//! Nothing here knows the environment: the caller chooses what the detector sees, `(x, y)`, for
//! each transition (for a robot, its shape and arm rates as `x`, the reward as `y`).
//!
//! ```
//! use context_detect::{Detector, DetectorParams, FixedGaussian};
//! use context_ppo::{ContextualPpo, SwitchingParams, Transition};
//! use microbot_rl::PpoParams;
//! // Two known contexts whose "reward model" is N(0, 1) and N(5, 1).
//! let a = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
//! let b = FixedGaussian::new(1, vec![5.0], vec![1.0]).unwrap();
//! let det = Detector::with_models(DetectorParams { threshold: 10.0, density_floor: None, ..DetectorParams::mbcd() }.check().unwrap(), a.clone(), vec![a, b]).unwrap();
//! let params = SwitchingParams { update_every: 8, ..SwitchingParams::default() };
//! let mut agent = ContextualPpo::new(PpoParams { minibatch_size: 4, ..PpoParams::default() }.check().unwrap(), 1, 1, Some(det), params.check().unwrap(), 7).unwrap();
//! let mut obs = [0.0f32];
//! for t in 0..20 {
//!     let reward = if t < 10 { 0.0 } else { 5.0 };
//!     let acted = agent.act(&obs, false);
//!     let next = [obs[0] + 0.1];
//!     let tr = Transition { acted: &acted, obs: &obs, next_obs: &next, reward, terminated: false, truncated: false, reset_obs: &next };
//!     agent.observe(tr, &[0.0], &[reward as f64], true).unwrap();
//!     obs = next;
//! }
//! assert_eq!(agent.current(), 1); // the detector moved to context 1 and its learner acts
//! ```

pub mod agent;
pub mod error;
pub mod params;

pub use agent::{ContextualPpo, StepOutcome, TrainLog, Transition, context_learner_seed, derive_seed};
pub use error::{ContextError, ContextParam};
pub use params::{NewContext, SwitchingParams, SwitchingValidParams};
