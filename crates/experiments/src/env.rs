//! The three-sphere robot as a batched PPO environment, in a fixed medium or a non-stationary
//! schedule of media.
//!
//! Observation `(L_1, …, L_{N−1})`, action the arm rates (clipped by the physics), reward the
//! centroid displacement, episodes of `episode_steps` steps (100 in the paper) starting from
//! arm lengths drawn uniformly in `[L_min, L_max]`. The agent is never told the medium.

use microbot_physics::{Chain, Medium, Params, PhysicsError, Simulator};
use microbot_rl::{StepBatch, VecEnv};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// The two media of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MediumId {
    /// Viscous fluid.
    Viscous,
    /// Dry friction.
    Friction,
}

impl MediumId {
    /// `viscous` or `friction` (the spelling of the CSV files).
    pub fn name(self) -> &'static str {
        match self {
            MediumId::Viscous => "viscous",
            MediumId::Friction => "friction",
        }
    }
}

/// Which medium an environment is in, as a function of its episode and step counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Schedule {
    /// Always the same medium.
    Fixed {
        /// The medium.
        medium: MediumId,
    },
    /// Alternate every `episodes` episodes, starting with `first` (training: 100).
    PeriodicEpisodes {
        /// Episodes per segment.
        episodes: u64,
        /// Medium of the first segment.
        first: MediumId,
    },
    /// Alternate by steps: a period of `period` steps of which the last `friction_fraction` is
    /// friction (Figs 4a, 4b).
    PeriodicSteps {
        /// Steps per period.
        period: u64,
        /// Fraction of each period on friction.
        friction_fraction: f64,
    },
    /// Explicit segments `(medium, steps)`, repeated (Fig 5: seeded random lengths).
    Segments {
        /// The segments, in order.
        segments: Vec<(MediumId, u64)>,
    },
}

impl Schedule {
    /// The medium at global step `step` of episode `episode`.
    pub fn medium_at(&self, episode: u64, step: u64) -> MediumId {
        use MediumId::*;
        match self {
            Schedule::Fixed { medium } => *medium,
            Schedule::PeriodicEpisodes { episodes, first } => {
                if (episode / episodes.max(&1)).is_multiple_of(2) {
                    *first
                } else if *first == Viscous {
                    Friction
                } else {
                    Viscous
                }
            }
            Schedule::PeriodicSteps { period, friction_fraction } => {
                let p = (*period).max(1);
                let viscous_steps = ((1.0 - friction_fraction) * p as f64).round() as u64;
                if step % p < viscous_steps { Viscous } else { Friction }
            }
            Schedule::Segments { segments } => {
                let total: u64 = segments.iter().map(|s| s.1).sum();
                if total == 0 {
                    return Viscous;
                }
                let mut t = step % total;
                for &(m, len) in segments {
                    if t < len {
                        return m;
                    }
                    t -= len;
                }
                Viscous
            }
        }
    }

    /// Seeded random segments alternating from viscous, lengths uniform in `[min, max]`, until
    /// `total` steps are covered (Fig 5).
    pub fn random_segments(seed: u64, total: u64, min: u64, max: u64) -> Self {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut segments = vec![];
        let (mut covered, mut m) = (0, MediumId::Viscous);
        while covered < total {
            let len = rng.random_range(min..=max.max(min));
            segments.push((m, len));
            covered += len;
            m = if m == MediumId::Viscous { MediumId::Friction } else { MediumId::Viscous };
        }
        Schedule::Segments { segments }
    }
}

/// `num_envs` three-sphere robots stepped in lockstep (see the module documentation).
#[derive(Debug)]
pub struct RobotEnv {
    params: Params,
    viscous: Simulator,
    friction: Simulator,
    chains: Vec<Chain>,
    episode_steps: u64,
    schedule: Schedule,
    /// Per env: episodes finished, steps within the episode, steps overall.
    episode: Vec<u64>,
    t_in_episode: Vec<u64>,
    t_total: Vec<u64>,
    rng: Pcg64,
    rates: Vec<f64>,
    last_media: Vec<MediumId>,
    /// Per env: the last step's arm lengths before it, then the rates the physics applied.
    model_x: Vec<f64>,
    /// Per env: the last step's exact reward.
    model_y: Vec<f64>,
}

impl RobotEnv {
    /// Robots with `n_arms` arms (the paper: 2) following `schedule`.
    pub fn new(
        params: Params,
        n_arms: usize,
        num_envs: usize,
        episode_steps: u64,
        schedule: Schedule,
        seed: u64,
    ) -> Result<Self, PhysicsError> {
        let n = n_arms + 1;
        let mut env = Self {
            viscous: Simulator::new(params, Medium::Viscous, n)?,
            friction: Simulator::new(params, Medium::uniform_friction(n), n)?,
            chains: vec![Chain::from_arms(0.0, &vec![params.arm_max(); n_arms], &params)?; num_envs],
            params,
            episode_steps: episode_steps.max(1),
            schedule,
            episode: vec![0; num_envs],
            t_in_episode: vec![0; num_envs],
            t_total: vec![0; num_envs],
            rng: Pcg64::new(seed as u128, 0xa02b_dbf7_bb3c_0a7a),
            rates: vec![0.0; n_arms],
            last_media: vec![MediumId::Viscous; num_envs],
            model_x: vec![0.0; 2 * n_arms * num_envs],
            model_y: vec![0.0; num_envs],
        };
        for e in 0..num_envs {
            env.new_episode(e);
        }
        Ok(env)
    }

    fn new_episode(&mut self, e: usize) {
        let (lo, hi) = (self.params.arm_min(), self.params.arm_max());
        let arms: Vec<f64> = (0..self.rates.len()).map(|_| self.rng.random_range(lo..=hi)).collect();
        self.chains[e] = Chain::from_arms(0.0, &arms, &self.params).expect("drawn inside the bounds");
        self.t_in_episode[e] = 0;
    }

    /// The medium each environment stepped in at its last step.
    pub fn last_media(&self) -> &[MediumId] {
        &self.last_media
    }

    /// What a partial model sees of environment `e`'s last step, exactly (in `f64`, as the
    /// physics computed it): the input `(L_1, …, L_k, a_1, …, a_k)` — the arm lengths before the
    /// step and the rates actually applied after clipping — and the reward.
    pub fn model_transition(&self, e: usize) -> (&[f64], f64) {
        let k = 2 * self.rates.len();
        (&self.model_x[e * k..(e + 1) * k], self.model_y[e])
    }

    /// The chains (for gait plots).
    pub fn chains(&self) -> &[Chain] {
        &self.chains
    }

    fn write_obs(&self, e: usize, obs: &mut [f32]) {
        let k = self.rates.len();
        for (o, l) in obs[e * k..(e + 1) * k].iter_mut().zip(self.chains[e].arms()) {
            *o = *l as f32;
        }
    }
}

impl VecEnv for RobotEnv {
    fn num_envs(&self) -> usize {
        self.chains.len()
    }
    fn obs_dim(&self) -> usize {
        self.rates.len()
    }
    fn act_dim(&self) -> usize {
        self.rates.len()
    }
    fn reset(&mut self, obs: &mut [f32]) {
        for e in 0..self.num_envs() {
            self.new_episode(e);
            self.write_obs(e, obs);
        }
    }
    fn step(&mut self, actions: &[f32], out: &mut StepBatch) {
        let k = self.rates.len();
        for e in 0..self.num_envs() {
            for (r, a) in self.rates.iter_mut().zip(&actions[e * k..(e + 1) * k]) {
                // A non-finite policy output is treated as "hold still" rather than a crash.
                *r = if a.is_finite() { *a as f64 } else { 0.0 };
            }
            let medium = self.schedule.medium_at(self.episode[e], self.t_total[e]);
            self.last_media[e] = medium;
            let sim = match medium {
                MediumId::Viscous => &mut self.viscous,
                MediumId::Friction => &mut self.friction,
            };
            let x = &mut self.model_x[2 * k * e..2 * k * (e + 1)];
            x[..k].copy_from_slice(self.chains[e].arms());
            let rep = sim.step(&mut self.chains[e], &self.rates).expect("finite, well-sized actions");
            x[k..].copy_from_slice(rep.rates);
            let reward = rep.reward;
            self.model_y[e] = reward;
            out.rewards[e] = reward as f32;
            out.terminated[e] = false;
            self.t_in_episode[e] += 1;
            self.t_total[e] += 1;
            let done = self.t_in_episode[e] >= self.episode_steps;
            out.truncated[e] = done;
            if done {
                self.write_obs(e, &mut out.final_obs);
                self.episode[e] += 1;
                self.new_episode(e);
            }
            self.write_obs(e, &mut out.obs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use MediumId::*;

    /// Training schedule: 100 episodes of each medium in turn.
    #[test]
    fn periodic_episode_schedule_alternates() {
        let s = Schedule::PeriodicEpisodes { episodes: 100, first: Viscous };
        assert_eq!(
            (s.medium_at(0, 0), s.medium_at(99, 0), s.medium_at(100, 0), s.medium_at(200, 0)),
            (Viscous, Viscous, Friction, Viscous)
        );
    }

    /// Fig 4a: 10 % of every period on friction.
    #[test]
    fn periodic_step_schedule_has_the_friction_fraction() {
        let s = Schedule::PeriodicSteps { period: 200, friction_fraction: 0.1 };
        let friction = (0..2000).filter(|&t| s.medium_at(0, t) == Friction).count();
        assert_eq!(friction, 200);
        assert_eq!(s.medium_at(0, 179), Viscous);
        assert_eq!(s.medium_at(0, 180), Friction);
    }

    /// Fig 5: seeded random segments, reproducible, alternating, covering the horizon.
    #[test]
    fn random_segments_are_seeded_and_alternate() {
        let a = Schedule::random_segments(7, 5000, 100, 900);
        assert_eq!(a, Schedule::random_segments(7, 5000, 100, 900));
        let Schedule::Segments { segments } = &a else { unreachable!() };
        assert!(segments.iter().map(|s| s.1).sum::<u64>() >= 5000);
        assert!(segments.windows(2).all(|w| w[0].0 != w[1].0));
        assert!(segments.iter().all(|s| (100..=900).contains(&s.1)));
    }

    /// Episodes are truncated after 100 steps, restart inside the bounds, and the crawl gait
    /// earns the physics' reward through the environment.
    #[test]
    fn robot_env_truncates_and_rewards_displacement() {
        let mut env = RobotEnv::new(Params::default(), 2, 3, 100, Schedule::Fixed { medium: Friction }, 1).unwrap();
        let mut obs = vec![0.0; 6];
        env.reset(&mut obs);
        assert!(obs.iter().all(|l| (0.6..=1.0).contains(l)));
        let mut out = StepBatch::new(3, 2);
        let mut truncations = 0;
        for t in 0..250 {
            env.step(&[1.0, 1.0, -1.0, 0.0, 0.0, 1.0], &mut out);
            truncations += out.truncated.iter().filter(|x| **x).count();
            if t == 99 {
                assert!(out.truncated.iter().all(|x| *x));
            }
            assert!(out.rewards.iter().all(|r| r.abs() <= 0.1 / 3.0 + 1e-6));
        }
        assert_eq!(truncations, 6);
    }
}
