//! Rollout collection: lockstep steps of a [`VecEnv`] into a [`RolloutBuffer`], every segment
//! closed with its bootstrap value.

use crate::buffer::Sample;
use crate::{RlError, RolloutBuffer, StepBatch, VecEnv};

use super::{Ppo, RolloutStats};

/// That `env`, `buffer` and a learner of `(obs_dim, act_dim)` agree: as many streams as
/// environments, the same observation and action sizes everywhere.
pub(crate) fn check_dimensions<E: VecEnv>(
    env: &E,
    buffer: &RolloutBuffer,
    (obs_dim, act_dim): (usize, usize),
) -> Result<(), RlError> {
    let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.act_dim());
    if buffer.streams() != n {
        return Err(RlError::Dimension(format!(
            "the rollout buffer has {} streams but the environment {n} environments",
            buffer.streams()
        )));
    }
    if od != obs_dim || ad != act_dim || buffer.obs_dim() != od || buffer.act_dim() != ad {
        return Err(RlError::Dimension(format!(
            "environment ({od} obs, {ad} act), buffer ({}, {}) and learner ({obs_dim}, {act_dim}) must agree",
            buffer.obs_dim(),
            buffer.act_dim(),
        )));
    }
    Ok(())
}

impl Ppo {
    /// Collect `steps` lockstep steps from `env` into `buffer` (cleared first), continuing the
    /// episodes of the previous rollout. Every segment is closed with its bootstrap value.
    pub fn collect<E: VecEnv>(
        &mut self,
        env: &mut E,
        steps: usize,
        buffer: &mut RolloutBuffer,
    ) -> Result<RolloutStats, RlError> {
        let (n, od, ad) = (env.num_envs(), env.obs_dim(), env.act_dim());
        check_dimensions(env, buffer, (self.obs_dim, self.act_dim))?;
        buffer.clear();
        let mut obs = match self.state.pending_obs.take() {
            Some(o) if o.len() == n * od => o,
            _ => {
                let mut o = vec![0.0; n * od];
                env.reset(&mut o);
                self.state.running_returns = vec![0.0; n];
                o
            }
        };
        if self.state.running_returns.len() != n {
            self.state.running_returns = vec![0.0; n];
        }
        let mut out = StepBatch::new(n, od);
        let mut stats = RolloutStats::default();
        for _ in 0..steps {
            self.observe_raw(&obs, n);
            let acted = self.act(&obs, n, false);
            env.step(&acted.actions, &mut out);
            if out.obs.iter().any(|v| !v.is_finite()) {
                return Err(RlError::NonFinite { what: "observation" });
            }
            for e in 0..n {
                let r = out.rewards[e];
                if !r.is_finite() {
                    return Err(RlError::NonFinite { what: "reward" });
                }
                buffer.push(
                    e,
                    Sample {
                        obs: &acted.obs[e * od..(e + 1) * od],
                        act: &acted.actions[e * ad..(e + 1) * ad],
                        logp: acted.logp[e],
                        value: acted.values[e],
                        reward: r,
                    },
                );
                self.state.running_returns[e] += r as f64;
                if out.terminated[e] || out.truncated[e] {
                    let final_obs = &out.final_obs[e * od..(e + 1) * od];
                    if out.truncated[e] && !out.terminated[e] && final_obs.iter().any(|v| !v.is_finite()) {
                        return Err(RlError::NonFinite { what: "final observation" });
                    }
                    let v_end = if out.terminated[e] { 0.0 } else { self.value(final_obs, 1)[0] };
                    buffer.end_segment(e, v_end);
                    stats.episode_returns.push(self.state.running_returns[e]);
                    self.state.running_returns[e] = 0.0;
                }
            }
            obs.copy_from_slice(&out.obs);
        }
        // Close the segments still open with V(s_next); one that ended on the last step keeps
        // its own bootstrap (0 after a termination, V(final_obs) after a truncation).
        let v_next = self.value(&obs, n);
        for (e, v) in v_next.iter().enumerate() {
            if !buffer.is_stream_closed(e) {
                buffer.end_segment(e, *v);
            }
        }
        self.state.pending_obs = Some(obs);
        stats.steps = steps * n;
        self.state.env_steps += (steps * n) as u64;
        Ok(stats)
    }
}
