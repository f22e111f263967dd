//! [`ContextualPpo::train_on`]: the agent driven on any single-environment `VecEnv`, and what
//! it saw ([`TrainLog`]).

use context_detect::{Event, PartialModel};
use microbot_rl::{StepBatch, VecEnv};

use super::{ContextualPpo, Transition};
use crate::ContextError;

/// What [`ContextualPpo::train_on`] saw.
///
/// ```
/// use context_ppo::TrainLog;
/// let log = TrainLog::default();
/// assert!(log.events.is_empty() && log.episode_returns.is_empty() && log.updates == 0);
/// ```
/// ([`ContextualPpo::train_on`] shows one filled by a run.)
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrainLog {
    /// Every detection: the step it happened at (counting from 0 in this call) and the event.
    pub events: Vec<(u64, Event)>,
    /// Undiscounted return of every episode that ended.
    pub episode_returns: Vec<f64>,
    /// Context that acted at each episode's end.
    pub episode_contexts: Vec<usize>,
    /// Learner updates done.
    pub updates: usize,
}

impl<M: PartialModel + Clone> ContextualPpo<M> {
    /// Learn on a single-environment [`VecEnv`] for `steps` steps. `features(obs, action,
    /// next_obs, reward, x, y)` writes what the detector sees of each transition into `x` and
    /// `y` (sized as the detector's models expect); `action` is the policy's raw sample.
    ///
    /// ```
    /// use context_detect::{Detector, DetectorParams, Features, LinearGaussian, LinearParams};
    /// use context_ppo::{ContextualPpo, SwitchingParams};
    /// use microbot_rl::{PpoParams, StepBatch, VecEnv};
    /// /// One-step episodes, reward −(a − c s)²; `c` flips from +1 to −1 halfway.
    /// struct Flip { s: f32, t: u64 }
    /// impl VecEnv for Flip {
    ///     fn num_envs(&self) -> usize { 1 }
    ///     fn obs_dim(&self) -> usize { 1 }
    ///     fn act_dim(&self) -> usize { 1 }
    ///     fn reset(&mut self, obs: &mut [f32]) { obs[0] = self.s }
    ///     fn step(&mut self, a: &[f32], out: &mut StepBatch) {
    ///         let c = if self.t < 3000 { 1.0 } else { -1.0 };
    ///         out.rewards[0] = -(a[0] - c * self.s).powi(2);
    ///         out.terminated[0] = true;
    ///         out.final_obs[0] = self.s;
    ///         self.t += 1;
    ///         self.s = ((self.t * 7919) % 200) as f32 / 100.0 - 1.0;
    ///         out.obs[0] = self.s;
    ///     }
    /// }
    /// let model = LinearGaussian::new(2, 1, Features::Polynomial { degree: 2 }, LinearParams::default().check().unwrap()).unwrap();
    /// let det = Detector::new(DetectorParams { min_samples: 500, ..DetectorParams::mbcd() }.check().unwrap(), model).unwrap();
    /// let params = SwitchingParams { update_every: 1000, ..SwitchingParams::default() }.check().unwrap();
    /// let ppo = PpoParams { actor_hidden: vec![16], critic_hidden: vec![16], ..PpoParams::default() };
    /// let mut agent = ContextualPpo::new(ppo.check().unwrap(), 1, 1, Some(det), params, 1).unwrap();
    /// let mut env = Flip { s: 0.3, t: 0 };
    /// let log = agent
    ///     .train_on(&mut env, 4000, |obs, a, _next, r, x, y| {
    ///         x.copy_from_slice(&[obs[0] as f64, a[0] as f64]);
    ///         y[0] = r as f64;
    ///     })
    ///     .unwrap();
    /// assert_eq!(agent.n_contexts(), 2);
    /// let (t, _) = log.events[0];
    /// assert!((3000..3010).contains(&t), "detected at {t}");
    /// ```
    pub fn train_on<E: VecEnv>(
        &mut self,
        env: &mut E,
        steps: u64,
        mut features: impl FnMut(&[f32], &[f32], &[f32], f32, &mut [f64], &mut [f64]),
    ) -> Result<TrainLog, ContextError> {
        if env.num_envs() != 1 || env.obs_dim() != self.obs_dim || env.act_dim() != self.act_dim {
            return Err(ContextError::InvalidParam {
                field: crate::ContextParam::Env,
                reason: format!(
                    "needs 1 environment with {} observations and {} actions, got {} with {} and {}",
                    self.obs_dim,
                    self.act_dim,
                    env.num_envs(),
                    env.obs_dim(),
                    env.act_dim()
                ),
            });
        }
        let (dx, dy) = self.detector.as_ref().map_or((0, 0), |d| (d.model(0).input_dim(), d.model(0).output_dim()));
        let (mut x, mut y) = (vec![0.0; dx], vec![0.0; dy]);
        let mut obs = vec![0.0f32; self.obs_dim];
        env.reset(&mut obs);
        let mut out = StepBatch::new(1, self.obs_dim);
        let mut log = TrainLog::default();
        let mut ret = 0.0f64;
        for t in 0..steps {
            let acted = self.act(&obs, false);
            env.step(&acted.actions, &mut out);
            let ended = out.terminated[0] || out.truncated[0];
            let next: &[f32] = if ended { &out.final_obs } else { &out.obs };
            if self.detector.is_some() {
                features(&obs, &acted.actions, next, out.rewards[0], &mut x, &mut y);
            }
            let tr = Transition {
                acted: &acted,
                obs: &obs,
                next_obs: next,
                reward: out.rewards[0],
                terminated: out.terminated[0],
                truncated: out.truncated[0],
                reset_obs: &out.obs,
            };
            let o = self.observe(tr, &x, &y, true)?;
            if o.event != Event::Stay {
                log.events.push((t, o.event));
            }
            log.updates += usize::from(o.update.is_some());
            ret += out.rewards[0] as f64;
            if ended {
                log.episode_returns.push(ret);
                log.episode_contexts.push(o.context);
                ret = 0.0;
            }
            obs.copy_from_slice(&out.obs);
        }
        Ok(log)
    }
}
