//! Rollouts stored as sequences, and their collection.

use serde::{Deserialize, Serialize};

use super::{Memory, Pending, RecurrentPpo};
use crate::buffer::Sample;
use crate::{RlError, RolloutBuffer, RolloutStats, StepBatch, VecEnv};

/// A recurrent learner's rollout: the transitions (a [`RolloutBuffer`], for GAE), and per
/// stream the episode starts and, every `bptt_len` steps, the hidden state the next training
/// chunk starts from.
///
/// ```
/// use microbot_rl::recurrent::RecurrentRollout;
/// let rollout = RecurrentRollout::new(4, 3, 1);
/// assert_eq!((rollout.transitions().streams(), rollout.chunks()), (4, 0));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecurrentRollout {
    pub(super) buffer: RolloutBuffer,
    /// Steps per chunk (the learner's `bptt_len`, set by `collect`).
    bptt_len: usize,
    /// Values of one stored state (`H` or `2H`).
    width: usize,
    /// Per stream: whether each transition is an episode's first step.
    pub(super) starts: Vec<Vec<bool>>,
    /// Per stream: the state before each chunk's first step (before its mask), `width` each.
    pub(super) chunk_memory: Vec<Vec<f32>>,
}

/// One training sequence: `len` steps of `stream` from step `begin`; `flat` is the first step's
/// index in the concatenated streams.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Chunk {
    pub stream: usize,
    pub begin: usize,
    pub len: usize,
    pub flat: usize,
}

impl RecurrentRollout {
    /// An empty rollout of `streams` streams.
    pub fn new(streams: usize, obs_dim: usize, act_dim: usize) -> Self {
        Self {
            buffer: RolloutBuffer::new(streams, obs_dim, act_dim),
            bptt_len: 1,
            width: 0,
            starts: vec![vec![]; streams],
            chunk_memory: vec![vec![]; streams],
        }
    }

    /// The transitions.
    pub fn transitions(&self) -> &RolloutBuffer {
        &self.buffer
    }

    /// Record step `t`'s transition of `stream`: `memory_before` is the state the step started
    /// from (before its mask, [`Memory::values`] of one row), kept where a chunk begins.
    pub(super) fn push_step(&mut self, stream: usize, sample: Sample<'_>, start: bool, memory_before: &[f32]) {
        if self.buffer.stream_len(stream).is_multiple_of(self.bptt_len) {
            self.chunk_memory[stream].extend_from_slice(memory_before);
        }
        self.buffer.push(stream, sample);
        self.starts[stream].push(start);
    }

    /// Number of training chunks stored.
    pub fn chunks(&self) -> usize {
        self.chunk_memory.iter().map(|m| m.len() / self.width.max(1)).sum()
    }

    pub(super) fn clear(&mut self, bptt_len: usize, width: usize) {
        self.buffer.clear();
        self.bptt_len = bptt_len;
        self.width = width;
        self.starts.iter_mut().for_each(Vec::clear);
        self.chunk_memory.iter_mut().for_each(Vec::clear);
    }

    /// The chunks, stream by stream, and the steps a chunk is cut at.
    pub(super) fn chunk_list(&self) -> Vec<Chunk> {
        let mut out = vec![];
        let mut flat = 0;
        for (stream, starts) in self.starts.iter().enumerate() {
            let n = starts.len();
            for begin in (0..n).step_by(self.bptt_len) {
                out.push(Chunk { stream, begin, len: self.bptt_len.min(n - begin), flat: flat + begin });
            }
            flat += n;
        }
        out
    }

    /// Whether step `t` of `stream` starts an episode.
    pub(super) fn is_start(&self, stream: usize, t: usize) -> bool {
        self.starts[stream][t]
    }

    /// The state chunk `c` starts from (`width` values: actor's, then critic's).
    pub(super) fn start_memory(&self, c: &Chunk) -> &[f32] {
        let k = c.begin / self.bptt_len;
        &self.chunk_memory[c.stream][k * self.width..(k + 1) * self.width]
    }

    pub(super) fn bptt_len(&self) -> usize {
        self.bptt_len
    }

    pub(super) fn width(&self) -> usize {
        self.width
    }
}

impl RecurrentPpo {
    /// Collect `steps` lockstep steps from `env` into `rollout` (cleared first), continuing the
    /// episodes — and the hidden states — of the previous rollout. Every segment is closed with
    /// its bootstrap value, computed from the critic's state at the cut.
    pub fn collect<E: VecEnv>(
        &mut self,
        env: &mut E,
        steps: usize,
        rollout: &mut RecurrentRollout,
    ) -> Result<RolloutStats, RlError> {
        let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.act_dim());
        crate::ppo::check_dimensions(env, &rollout.buffer, (self.obs_dim, self.act_dim))?;
        rollout.clear(self.cfg.bptt_len, self.memory_width());
        let Pending { mut obs, mut starts, mut memory } = match self.state.pending.take() {
            Some(p) if p.obs.len() == n * od && p.memory.rows == n => p,
            _ => {
                let mut o = vec![0.0; n * od];
                env.reset(&mut o);
                self.state.running_returns = vec![0.0; n];
                Pending { obs: o, starts: vec![true; n], memory: self.memory(n) }
            }
        };
        if self.state.running_returns.len() != n {
            self.state.running_returns = vec![0.0; n];
        }
        let mut out = StepBatch::new(n, od);
        let mut stats = RolloutStats::default();
        let width = self.memory_width();
        let mut before = vec![0.0f32; n * width];
        for _ in 0..steps {
            for (e, row) in before.chunks_exact_mut(width).enumerate() {
                // Only a chunk's first step keeps the state it starts from.
                if rollout.buffer.stream_len(e).is_multiple_of(rollout.bptt_len) {
                    row.iter_mut().zip(memory.row(e)).for_each(|(d, v)| *d = v);
                }
            }
            self.observe_raw(&obs, n);
            let acted = self.act(&obs, &mut memory, &starts, false);
            env.step(&acted.actions, &mut out);
            if out.obs.iter().any(|v| !v.is_finite()) {
                return Err(RlError::NonFinite { what: "observation" });
            }
            for e in 0..n {
                let r = out.rewards[e];
                if !r.is_finite() {
                    return Err(RlError::NonFinite { what: "reward" });
                }
                let sample = Sample {
                    obs: &acted.obs[e * od..(e + 1) * od],
                    act: &acted.actions[e * ad..(e + 1) * ad],
                    logp: acted.logp[e],
                    value: acted.values[e],
                    reward: r,
                };
                rollout.push_step(e, sample, starts[e], &before[e * width..(e + 1) * width]);
                self.state.running_returns[e] += r as f64;
                starts[e] = out.terminated[e] || out.truncated[e];
                if starts[e] {
                    let final_obs = &out.final_obs[e * od..(e + 1) * od];
                    if out.truncated[e] && !out.terminated[e] && final_obs.iter().any(|v| !v.is_finite()) {
                        return Err(RlError::NonFinite { what: "final observation" });
                    }
                    let v_end = if out.terminated[e] { 0.0 } else { self.value_after(final_obs, &memory, e, false) };
                    rollout.buffer.end_segment(e, v_end);
                    stats.episode_returns.push(self.state.running_returns[e]);
                    self.state.running_returns[e] = 0.0;
                }
            }
            obs.copy_from_slice(&out.obs);
        }
        for e in 0..n {
            if !rollout.buffer.is_stream_closed(e) {
                let v = self.value_after(&obs[e * od..(e + 1) * od], &memory, e, starts[e]);
                rollout.buffer.end_segment(e, v);
            }
        }
        self.state.pending = Some(Pending { obs, starts, memory });
        stats.steps = steps * n;
        self.state.env_steps += (steps * n) as u64;
        Ok(stats)
    }

    /// Forget the episodes the next rollout would continue: it resets its environment and starts
    /// from zero states (for a learner restored to train on another environment object).
    pub fn restart_episodes(&mut self) {
        self.state.pending = None;
    }

    /// The learner's own memory of the episodes its next rollout continues (`None` before the
    /// first rollout).
    pub fn rollout_memory(&self) -> Option<&Memory> {
        self.state.pending.as_ref().map(|p| &p.memory)
    }
}
