//! The context-switching learner (see the crate documentation for its rules).

use std::time::{Duration, Instant};

use context_detect::{Detector, Event, PartialModel};
use microbot_rl::PpoValidParams;
use microbot_rl::buffer::Sample;
use microbot_rl::{Acted, Ppo, RolloutBuffer, UpdateStats};

use crate::ContextError;
use crate::params::{NewContext, SwitchingValidParams};
use probe::Probe;

mod learning_rate;
mod probe;
mod train;

pub use train::TrainLog;

/// One step of the environment, as the agent saw and did it.
///
/// ```
/// use context_detect::FixedGaussian;
/// use context_ppo::{ContextualPpo, SwitchingParams, Transition};
/// use microbot_rl::PpoParams;
/// let ppo = PpoParams { minibatch_size: 2, ..PpoParams::default() }.check().unwrap();
/// let switching = SwitchingParams { update_every: 4, ..SwitchingParams::default() }.check().unwrap();
/// let mut agent: ContextualPpo<FixedGaussian> = ContextualPpo::announced(ppo, 1, 1, 2, switching, 7).unwrap();
/// let obs = [0.0f32];
/// let acted = agent.act(&obs, false);
/// let tr = Transition { acted: &acted, obs: &obs, next_obs: &obs, reward: 1.0, terminated: true, truncated: false, reset_obs: &obs };
/// let out = agent.observe(tr, &[], &[], true).unwrap();
/// assert_eq!(out.context, 0);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// What the policy did at `obs` ([`ContextualPpo::act`]).
    pub acted: &'a Acted,
    /// Observation before the step.
    pub obs: &'a [f32],
    /// Observation after it (the final observation when the episode ended here).
    pub next_obs: &'a [f32],
    /// Reward of the step.
    pub reward: f32,
    /// The episode ended in a terminal state (bootstrap 0).
    pub terminated: bool,
    /// The episode was cut by a time limit (bootstrap `V(next_obs)`).
    pub truncated: bool,
    /// Where the next step starts (the next episode's first observation after an episode end,
    /// `next_obs` otherwise).
    pub reset_obs: &'a [f32],
}

/// What one step did.
///
/// ```
/// use context_detect::Event;
/// use context_detect::FixedGaussian;
/// use context_ppo::{ContextualPpo, SwitchingParams, Transition};
/// use microbot_rl::PpoParams;
/// let ppo = PpoParams { minibatch_size: 2, ..PpoParams::default() }.check().unwrap();
/// let switching = SwitchingParams { update_every: 4, ..SwitchingParams::default() }.check().unwrap();
/// let mut agent: ContextualPpo<FixedGaussian> = ContextualPpo::announced(ppo, 1, 1, 2, switching, 7).unwrap();
/// let obs = [0.0f32];
/// let acted = agent.act(&obs, false);
/// let tr = Transition { acted: &acted, obs: &obs, next_obs: &obs, reward: 1.0, terminated: true, truncated: false, reset_obs: &obs };
/// let outcomes: Vec<_> = (0..4).map(|_| agent.observe(tr, &[], &[], true).unwrap()).collect();
/// assert!(outcomes.iter().all(|o| o.event == Event::Stay && o.dropped == 0), "no detector: no event");
/// assert!(outcomes[3].update.is_some(), "the fourth transition fills the rollout: an update");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// Context whose policy acted.
    pub context: usize,
    /// The detector's verdict on this transition (`Stay` without a detector).
    pub event: Event,
    /// Transitions removed from the old context's rollout at a switch, the trigger included.
    pub dropped: usize,
    /// Statistics of the update this step triggered.
    pub update: Option<UpdateStats>,
}

/// A seed for stream `k` derived from `seed` (SplitMix64 of both): independent streams from one
/// root seed.
///
/// ```
/// use context_ppo::derive_seed;
/// assert_ne!(derive_seed(1, 0), derive_seed(1, 1));
/// assert_eq!(derive_seed(1, 0), derive_seed(1, 0));
/// ```
pub fn derive_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(0x6a09_e667_f3bc_c909);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of the learner of context `id` opened after the first, from the agent's root
/// `seed`: stream `100 + id` of [`derive_seed`].
///
/// ```
/// assert_eq!(context_ppo::context_learner_seed(42, 1), context_ppo::derive_seed(42, 101));
/// ```
pub fn context_learner_seed(seed: u64, id: usize) -> u64 {
    derive_seed(seed, 100 + id as u64)
}

/// One PPO learner per detected context, fed one transition at a time (see the crate
/// documentation). The first learner is seeded with `ppo.seed`; the learner of a context created
/// later, `k`, samples from [`context_learner_seed`]`(seed, k)`.
///
/// ```
/// use context_detect::FixedGaussian;
/// use context_ppo::{ContextualPpo, SwitchingParams, Transition};
/// use microbot_rl::PpoParams;
/// let ppo = PpoParams { minibatch_size: 2, ..PpoParams::default() }.check().unwrap();
/// let switching = SwitchingParams { update_every: 4, ..SwitchingParams::default() }.check().unwrap();
/// let mut agent: ContextualPpo<FixedGaussian> = ContextualPpo::announced(ppo, 1, 1, 2, switching, 7).unwrap();
/// agent.announce(1, &[0.0], true).unwrap();
/// assert_eq!((agent.current(), agent.n_contexts()), (1, 2));
/// ```
#[derive(Debug, Clone)]
pub struct ContextualPpo<M> {
    ppo: PpoValidParams,
    obs_dim: usize,
    act_dim: usize,
    learners: Vec<Ppo>,
    buffers: Vec<RolloutBuffer>,
    /// Index of every transition in each rollout (as the detector counts them).
    buffer_steps: Vec<Vec<u64>>,
    detector: Option<Detector<M>>,
    /// Without a detector: the context the caller last announced ([`ContextualPpo::announce`]).
    announced: usize,
    /// Without a detector: how many contexts may be announced (learners not created yet are
    /// copies made at their first announcement).
    announceable: usize,
    params: SwitchingValidParams,
    seed: u64,
    steps: u64,
    detector_time: Duration,
    /// The probe of the known policies at a new context, while it runs
    /// ([`SwitchingParams::probe_steps`](crate::SwitchingParams::probe_steps)).
    probe: Option<Probe>,
    /// Per context: whether a probe has chosen its policy (an untrusted context is probed once;
    /// not saved).
    probed: Vec<bool>,
}

impl<M: PartialModel + Clone> ContextualPpo<M> {
    /// A fresh agent: one learner (context 0) and, optionally, a detector. A detector that
    /// already knows several contexts gets a fresh learner for each.
    pub fn new(
        ppo: PpoValidParams,
        obs_dim: usize,
        act_dim: usize,
        detector: Option<Detector<M>>,
        params: SwitchingValidParams,
        seed: u64,
    ) -> Result<Self, ContextError> {
        let known = detector.as_ref().map_or(1, |d| d.n_contexts());
        let mut learners = vec![Ppo::new(ppo.clone(), obs_dim, act_dim)?];
        for id in 1..known {
            learners.push(Ppo::new(ppo.clone().with_seed(context_learner_seed(seed, id)), obs_dim, act_dim)?);
        }
        Self::from_parts(learners, detector, params, seed)
    }

    /// An agent from saved learners (context `k` = `learners[k]`) and detector, with empty
    /// rollouts. The detector must know exactly as many contexts as there are learners.
    pub fn from_parts(
        learners: Vec<Ppo>,
        detector: Option<Detector<M>>,
        params: SwitchingValidParams,
        seed: u64,
    ) -> Result<Self, ContextError> {
        let first = learners.first().ok_or_else(|| ContextError::InvalidParam {
            field: crate::ContextParam::Learners,
            reason: "at least one learner is needed".into(),
        })?;
        let (ppo, obs_dim, act_dim) = (first.valid_params(), first.obs_dim(), first.act_dim());
        if let Some(d) = &detector
            && d.n_contexts() != learners.len()
        {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::Learners,
                reason: format!(
                    "the detector knows {} contexts but {} learners were given",
                    d.n_contexts(),
                    learners.len()
                ),
            });
        }
        if let Some(l) = learners.iter().find(|l| l.obs_dim() != obs_dim || l.act_dim() != act_dim) {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::Learners,
                reason: format!(
                    "learners disagree on dimensions: ({obs_dim}, {act_dim}) and ({}, {})",
                    l.obs_dim(),
                    l.act_dim()
                ),
            });
        }
        let k = learners.len();
        Ok(Self {
            buffers: vec![RolloutBuffer::new(1, obs_dim, act_dim); k],
            buffer_steps: vec![vec![]; k],
            learners,
            detector,
            announced: 0,
            announceable: k,
            ppo,
            obs_dim,
            act_dim,
            params,
            seed,
            steps: 0,
            detector_time: Duration::ZERO,
            probe: None,
            probed: vec![false; k],
        })
    }

    /// The context whose policy acts now: the detector's, or the one last announced.
    pub fn current(&self) -> usize {
        self.detector.as_ref().map_or(self.announced, |d| d.current())
    }

    /// An agent without a detector for `n` contexts, which the caller names with
    /// [`ContextualPpo::announce`] (an *oracle*: it is told the true context instead of
    /// detecting it). Learner 0 is seeded with `ppo.seed`. The other contexts' learners start
    /// as a detector's new contexts do (`params.new_context`): with
    /// [`NewContext::Fresh`] all `n` are initialised now, learner
    /// `k > 0` from [`context_learner_seed`]`(seed, k)`; with
    /// [`NewContext::Copy`] context `k` is created when it is first
    /// announced, as a copy of the learner acting then, sampling from that seed — so an oracle
    /// and a detecting agent with the same rules differ by detection alone.
    ///
    /// ```
    /// use context_detect::FixedGaussian;
    /// use context_ppo::{ContextualPpo, NewContext, SwitchingParams};
    /// use microbot_rl::PpoParams;
    /// let ppo = PpoParams::default().check().unwrap();
    /// let fresh = SwitchingParams { new_context: NewContext::Fresh, ..SwitchingParams::default() };
    /// let mut agent: ContextualPpo<FixedGaussian> =
    ///     ContextualPpo::announced(ppo.clone(), 1, 1, 2, fresh.check().unwrap(), 7).unwrap();
    /// assert_eq!((agent.n_contexts(), agent.current()), (2, 0));
    /// agent.announce(1, &[0.5], true).unwrap();
    /// assert_eq!(agent.current(), 1);
    /// assert!(agent.announce(2, &[0.5], true).is_err(), "only the contexts it has");
    /// // Copied learners are created when first announced, from the acting one.
    /// let mut agent: ContextualPpo<FixedGaussian> =
    ///     ContextualPpo::announced(ppo, 1, 1, 2, SwitchingParams::default().check().unwrap(), 7).unwrap();
    /// assert_eq!(agent.n_contexts(), 1);
    /// agent.announce(1, &[0.5], true).unwrap();
    /// assert_eq!((agent.n_contexts(), agent.current()), (2, 1));
    /// assert_eq!(agent.learner(1).parameters(), agent.learner(0).parameters());
    /// ```
    pub fn announced(
        ppo: PpoValidParams,
        obs_dim: usize,
        act_dim: usize,
        n: usize,
        params: SwitchingValidParams,
        seed: u64,
    ) -> Result<Self, ContextError> {
        let mut learners = vec![Ppo::new(ppo.clone(), obs_dim, act_dim)?];
        if params.params().new_context == NewContext::Fresh {
            for id in 1..n.max(1) {
                learners.push(Ppo::new(ppo.clone().with_seed(context_learner_seed(seed, id)), obs_dim, act_dim)?);
            }
        }
        let mut agent = Self::from_parts(learners, None, params, seed)?;
        agent.announceable = n.max(1);
        Ok(agent)
    }

    /// Tell an agent without a detector that the next transitions belong to context `k`, observed
    /// at `obs`, the state the next action is taken in. A change of context is a switch with zero
    /// delay: with `learn`, the old context's open segment is closed with its own `V(obs)`
    /// (nothing is dropped: every stored transition was taken in its context); the new context
    /// resumes its own learner and rollout. An error with a detector (it decides the context) or
    /// for a context the agent does not have.
    pub fn announce(&mut self, k: usize, obs: &[f32], learn: bool) -> Result<(), ContextError> {
        if self.detector.is_some() {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::Announce,
                reason: "an agent with a detector follows its detector".into(),
            });
        }
        if k >= self.announceable.max(self.learners.len()) {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::Announce,
                reason: format!(
                    "context {k} announced to an agent of {} contexts",
                    self.announceable.max(self.learners.len())
                ),
            });
        }
        if k != self.announced {
            if learn {
                self.close_open_segment(self.announced, obs);
            }
            while self.learners.len() <= k {
                self.create_context(self.learners.len(), self.announced)?;
            }
            self.announced = k;
        }
        Ok(())
    }

    /// How many contexts an agent without a detector may be announced (its learners, and those
    /// [`ContextualPpo::announced`] will copy at their first announcement); the detector's
    /// contexts otherwise.
    pub fn announceable(&self) -> usize {
        self.detector.as_ref().map_or(self.announceable.max(self.learners.len()), |d| d.n_contexts())
    }

    /// The agent, without a detector, able to be announced `n` contexts (at least its learners):
    /// an oracle restored from its saved learners before all its contexts came, whose missing
    /// learners are made as [`ContextualPpo::announced`] makes them.
    ///
    /// ```
    /// use context_detect::FixedGaussian;
    /// use context_ppo::{ContextualPpo, SwitchingParams};
    /// use microbot_rl::{Ppo, PpoParams};
    /// let l = Ppo::new(PpoParams::default().check().unwrap(), 1, 1).unwrap();
    /// let p = SwitchingParams::default().check().unwrap();
    /// let restored: ContextualPpo<FixedGaussian> = ContextualPpo::from_parts(vec![l], None, p, 7).unwrap();
    /// assert_eq!(restored.announceable(), 1);
    /// let mut oracle = restored.announcing(2);
    /// oracle.announce(1, &[0.0], false).unwrap();
    /// assert_eq!(oracle.n_contexts(), 2);
    /// ```
    pub fn announcing(mut self, n: usize) -> Self {
        self.announceable = n.max(self.learners.len());
        self
    }

    /// Number of contexts (learners).
    pub fn n_contexts(&self) -> usize {
        self.learners.len()
    }

    /// The learner of context `k`.
    pub fn learner(&self, k: usize) -> &Ppo {
        &self.learners[k]
    }

    /// Drop every context's rollout in progress (the transitions not yet used by an update), a
    /// probe in progress and the memory of which contexts were probed: learning goes on from
    /// empty rollouts, as it does in an agent restored by [`ContextualPpo::from_parts`]. A new phase — a deployment after training — starts so, and
    /// then an agent deployed as training left it and the same agent saved and restored learn
    /// the same.
    ///
    /// ```
    /// use context_detect::FixedGaussian;
    /// use context_ppo::{ContextualPpo, SwitchingParams, Transition};
    /// use microbot_rl::PpoParams;
    /// let ppo = PpoParams { minibatch_size: 2, ..PpoParams::default() }.check().unwrap();
    /// let switching = SwitchingParams { update_every: 4, ..SwitchingParams::default() }.check().unwrap();
    /// let mut agent: ContextualPpo<FixedGaussian> = ContextualPpo::announced(ppo, 1, 1, 1, switching, 7).unwrap();
    /// let (obs, next) = ([0.5f32], [0.6f32]);
    /// let acted = agent.act(&obs, false);
    /// let tr = Transition { acted: &acted, obs: &obs, next_obs: &next, reward: 1.0, terminated: false, truncated: false, reset_obs: &next };
    /// agent.observe(tr, &[], &[], true).unwrap();
    /// assert_eq!(agent.rollout(0).len(), 1);
    /// agent.clear_rollouts();
    /// assert_eq!(agent.rollout(0).len(), 0);
    /// ```
    pub fn clear_rollouts(&mut self) {
        for (buffer, steps) in self.buffers.iter_mut().zip(&mut self.buffer_steps) {
            buffer.clear();
            steps.clear();
        }
        // Neither is saved: a restored agent starts without them, and so does a new phase.
        self.probe = None;
        self.probed.fill(false);
    }

    /// The rollout context `k` is filling.
    pub fn rollout(&self, k: usize) -> &RolloutBuffer {
        &self.buffers[k]
    }

    /// The detector, if the agent has one.
    pub fn detector(&self) -> Option<&Detector<M>> {
        self.detector.as_ref()
    }

    /// Wall time spent inside the detector so far (not saved).
    pub fn detector_time(&self) -> Duration {
        self.detector_time
    }

    /// Go on with the switching rules `params` (the learners, rollouts and detector as they
    /// are): e.g. a trained agent deployed with a probe of its known policies at new contexts
    /// ([`SwitchingParams::probe_steps`](crate::SwitchingParams::probe_steps)). A probe in
    /// progress ends.
    ///
    /// ```
    /// use context_detect::FixedGaussian;
    /// use context_ppo::{ContextualPpo, SwitchingParams};
    /// use microbot_rl::PpoParams;
    /// let ppo = PpoParams::default().check().unwrap();
    /// let mut agent: ContextualPpo<FixedGaussian> =
    ///     ContextualPpo::new(ppo, 1, 1, None, SwitchingParams::default().check().unwrap(), 7).unwrap();
    /// agent.set_switching_params(SwitchingParams { probe_steps: 50, ..SwitchingParams::default() }.check().unwrap());
    /// assert_eq!(agent.switching_params().params().probe_steps, 50);
    /// ```
    pub fn set_switching_params(&mut self, params: SwitchingValidParams) {
        self.params = params;
        self.probe = None;
    }

    /// The switching rules the agent follows.
    pub fn switching_params(&self) -> &SwitchingValidParams {
        &self.params
    }

    /// Run the agent's detector on with `params` ([`Detector::set_params`]: its contexts, models
    /// and statistics as they are). An error if the agent has no detector.
    pub fn set_detector_params(&mut self, params: context_detect::DetectorValidParams) -> Result<(), ContextError> {
        match &mut self.detector {
            None => Err(ContextError::InvalidParam {
                field: crate::ContextParam::Detector,
                reason: "the agent has no detector to retune".into(),
            }),
            Some(d) => Ok(d.set_params(params)?),
        }
    }

    /// Put `detector` in place of the agent's (a retuned copy of it: the same contexts, other
    /// parameters). An error if the agent has none or the new one knows another number of
    /// contexts.
    pub fn replace_detector(&mut self, detector: Detector<M>) -> Result<(), ContextError> {
        let bad = |reason: String| Err(ContextError::InvalidParam { field: crate::ContextParam::Detector, reason });
        match &self.detector {
            None => return bad("the agent has no detector to replace".into()),
            Some(d) if d.n_contexts() != detector.n_contexts() => {
                return bad(format!("{} contexts, the agent has {}", detector.n_contexts(), d.n_contexts()));
            }
            Some(_) => {}
        }
        self.detector = Some(detector);
        Ok(())
    }

    /// The action of the current context's policy at observation `obs`: sampled (with its
    /// log-probability and value, for learning; the observation normaliser, if any, is updated)
    /// or the mean.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Acted {
        // A probe acts with the policy it is trying, with its mean action.
        let probing = self.probing();
        let k = probing.unwrap_or_else(|| self.current());
        let deterministic = deterministic || probing.is_some();
        let learner = &mut self.learners[k];
        if !deterministic {
            learner.observe_raw(obs, 1);
        }
        learner.act(obs, 1, deterministic)
    }

    /// Feed one transition and what the detector sees of it, `(x, y)`. With `learn`, the
    /// transition is stored and learners update when their rollout is full; without, only the
    /// detector follows it.
    pub fn observe(
        &mut self,
        tr: Transition<'_>,
        x: &[f64],
        y: &[f64],
        learn: bool,
    ) -> Result<StepOutcome, ContextError> {
        let Transition { acted, obs, next_obs, reward, terminated, truncated, reset_obs } = tr;
        let mut t = self.steps;
        self.steps += 1;
        let c = self.current();
        let probing = self.probing();
        let mut event = Event::Stay;
        if let Some(det) = &mut self.detector {
            // Transitions are indexed as the detector counts them, so that its change-point
            // estimate applies to the rollouts directly.
            t = det.steps();
            let start = Instant::now();
            event = det.observe(x, y)?;
            self.detector_time += start.elapsed();
            if let Event::Switched { change_at, .. } | Event::Created { change_at, .. } = event {
                let mut dropped = 0;
                if learn && self.params.params().drop_after_change {
                    let steps = &mut self.buffer_steps[c];
                    let keep = steps.partition_point(|&s| s < change_at);
                    dropped = steps.len() - keep;
                    steps.truncate(keep);
                    self.buffers[c].truncate(0, keep);
                }
                if learn {
                    // Nothing dropped: the last kept transition led to `obs`.
                    self.close_open_segment(c, obs);
                }
                if let Event::Created { id, .. } = event {
                    self.create_context(id, c)?;
                }
                if let Some(k) = probing {
                    // A probe runs to its end: the detector moves on beneath it (and decides who
                    // acts after it), the policies on trial keep their turns.
                    self.advance_probe(reward);
                    return Ok(StepOutcome { context: k, event, dropped: dropped + 1, update: None });
                }
                match event {
                    Event::Created { id, .. } => self.start_probe(id, (0..id).collect()),
                    Event::Switched { to, .. } if self.params.params().probe_untrusted => {
                        let det = self.detector.as_ref().expect("a detector switched");
                        if !det.has_samples_to_trust(to) && !self.probed[to] {
                            self.start_probe(to, (0..self.learners.len()).collect());
                        }
                    }
                    _ => {}
                }
                // The triggering transition was taken by the old policy: it trains neither.
                return Ok(StepOutcome { context: c, event, dropped: dropped + 1, update: None });
            }
        }
        if let Some(k) = probing {
            // Taken by a policy on trial: it trains no learner.
            self.advance_probe(reward);
            return Ok(StepOutcome { context: k, event, dropped: 1, update: None });
        }
        let mut update = None;
        if learn {
            let sample =
                Sample { obs: &acted.obs, act: &acted.actions, logp: acted.logp[0], value: acted.values[0], reward };
            self.buffers[c].push(0, sample);
            self.buffer_steps[c].push(t);
            if terminated {
                self.buffers[c].end_segment(0, 0.0);
            } else if truncated {
                let v = self.learners[c].value(next_obs, 1)[0];
                self.buffers[c].end_segment(0, v);
            }
            if self.buffers[c].len() >= self.params.params().update_every {
                self.close_open_segment(c, if terminated || truncated { reset_obs } else { next_obs });
                let stats = self.learners[c].update(&self.buffers[c])?;
                self.buffers[c].clear();
                self.buffer_steps[c].clear();
                update = Some(stats);
            }
        }
        Ok(StepOutcome { context: c, event, dropped: 0, update })
    }

    /// Close context `k`'s open segment (if any) with `V_k(obs)`.
    fn close_open_segment(&mut self, k: usize, obs: &[f32]) {
        if !self.buffers[k].is_closed() {
            let v = self.learners[k].value(obs, 1)[0];
            self.buffers[k].end_segment(0, v);
        }
    }

    fn push_learner(&mut self, learner: Ppo) {
        self.learners.push(learner);
        self.probed.push(false);
        self.buffers.push(RolloutBuffer::new(1, self.obs_dim, self.act_dim));
        self.buffer_steps.push(vec![]);
    }

    fn create_context(&mut self, id: usize, from: usize) -> Result<(), ContextError> {
        debug_assert_eq!(id, self.learners.len());
        let seed = context_learner_seed(self.seed, id);
        let learner = match self.params.params().new_context {
            NewContext::Copy => {
                let mut l = self.learners[from].clone();
                l.reseed(seed);
                l
            }
            NewContext::Fresh => Ppo::new(self.ppo.clone().with_seed(seed), self.obs_dim, self.act_dim)?,
        };
        self.push_learner(learner);
        Ok(())
    }
}
