//! One stream learned transition by transition, for callers that run their own loop (an agent
//! that steps a simulator itself, one robot at a time): [`Online::act`], then
//! [`Online::observe`] with what the step did; the learner updates once `update_every`
//! transitions are stored. The rollout is the one [`RecurrentPpo::collect`] would have stored
//! for the same steps (chunks of `bptt_len` with their starting states, bootstraps at cuts).

use super::{Memory, RecurrentPpo, RecurrentRollout};
use crate::buffer::Sample;
use crate::{Acted, RlError, UpdateStats};

/// A recurrent learner with one stream's memory and rollout (module docs).
///
/// ```
/// use microbot_rl::recurrent::{Online, RecurrentParams, RecurrentPpo};
/// let cfg = RecurrentParams { gru_hidden: 4, bptt_len: 2, ..RecurrentParams::default() };
/// let mut online = Online::new(RecurrentPpo::new(cfg.check().unwrap(), 1, 1).unwrap());
/// let mut updates = 0;
/// for t in 0..8 {
///     let acted = online.act(&[t as f32 * 0.1], false);
///     let step = online.observe(&acted, -acted.actions[0].abs(), false, t % 4 == 3, &[0.0], &[0.0], 4).unwrap();
///     updates += usize::from(step.is_some());
/// }
/// assert_eq!((updates, online.learner().updates()), (2, 2));
/// ```
#[derive(Debug, Clone)]
pub struct Online {
    ppo: RecurrentPpo,
    memory: Memory,
    /// Whether the next step is an episode's first.
    start: bool,
    rollout: RecurrentRollout,
    /// Whether the last action began an episode, until it is observed.
    pending: Option<bool>,
    /// The state before the last action ([`Memory::values`]' layout; reused).
    before: Vec<f32>,
}

impl Online {
    /// `ppo` with a fresh stream: zero state, the next step an episode's first.
    pub fn new(ppo: RecurrentPpo) -> Self {
        let memory = ppo.memory(1);
        let mut rollout = RecurrentRollout::new(1, ppo.obs_dim(), ppo.act_dim());
        rollout.clear(ppo.cfg.bptt_len, ppo.memory_width());
        Self { ppo, memory, start: true, rollout, pending: None, before: vec![] }
    }

    /// The learner.
    pub fn learner(&self) -> &RecurrentPpo {
        &self.ppo
    }

    /// The stream's hidden state.
    pub fn memory(&self) -> &Memory {
        &self.memory
    }

    /// Act at raw observation `obs` (sampled, updating the observation normaliser, or the mean
    /// when `deterministic`), advancing the stream's state.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Acted {
        if !deterministic {
            self.ppo.observe_raw(obs, 1);
        }
        self.before.clear();
        self.before.extend_from_slice(&self.memory.actor);
        self.before.extend_from_slice(&self.memory.critic);
        self.pending = Some(self.start);
        let start = [self.start];
        self.start = false;
        self.ppo.act(obs, &mut self.memory, &start, deterministic)
    }

    /// What the step begun by [`Online::act`] did: its reward, how the episode ended, the
    /// observation after it (`next_obs`, the final one if the episode ended) and where the next
    /// step starts (`reset_obs`). With `update_every > 0` the transition is stored and the
    /// learner updates once that many are (the statistics returned); with 0 nothing is learned.
    #[allow(clippy::too_many_arguments)]
    pub fn observe(
        &mut self,
        acted: &Acted,
        reward: f32,
        terminated: bool,
        truncated: bool,
        next_obs: &[f32],
        reset_obs: &[f32],
        update_every: usize,
    ) -> Result<Option<UpdateStats>, RlError> {
        let start =
            self.pending.take().ok_or_else(|| RlError::Buffer("observe: no action to observe (act first)".into()))?;
        let ended = terminated || truncated;
        self.start = ended;
        if update_every == 0 {
            return Ok(None);
        }
        if !reward.is_finite() {
            return Err(RlError::NonFinite { what: "reward" });
        }
        let sample =
            Sample { obs: &acted.obs, act: &acted.actions, logp: acted.logp[0], value: acted.values[0], reward };
        self.rollout.push_step(0, sample, start, &self.before);
        if terminated {
            self.rollout.buffer.end_segment(0, 0.0);
        } else if truncated {
            let v = self.ppo.value_after(next_obs, &self.memory, 0, false);
            self.rollout.buffer.end_segment(0, v);
        }
        if self.rollout.buffer.len() < update_every {
            return Ok(None);
        }
        if !self.rollout.buffer.is_closed() {
            let v = self.ppo.value_after(reset_obs, &self.memory, 0, ended);
            self.rollout.buffer.end_segment(0, v);
        }
        let stats = self.ppo.update(&self.rollout)?;
        self.rollout.clear(self.ppo.cfg.bptt_len, self.ppo.memory_width());
        Ok(Some(stats))
    }

    /// Forget the stream's past: zero state, the next step an episode's first (a deployment
    /// starts so).
    pub fn forget(&mut self) {
        self.memory.clear();
        self.start = true;
        self.pending = None;
    }

    /// Drop the transitions stored since the last update.
    pub fn clear_rollout(&mut self) {
        self.rollout.clear(self.ppo.cfg.bptt_len, self.ppo.memory_width());
    }
}
