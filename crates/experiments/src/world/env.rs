//! The N-sphere robot as a batched PPO environment, in a fixed medium or a non-stationary
//! schedule of media.
//!
//! Observation `(L_1, …, L_{N−1})`, action the arm rates (clipped by the physics), reward the
//! centroid displacement, episodes of `episode_steps` steps (100 in the paper) starting from
//! arm lengths drawn uniformly in `[L_min, L_max]`. The agent is never told the medium. The media
//! are the experiment's named list ([`MediumDef`]); a schedule refers to them by index.

use microbot_physics::{Chain, Flow, PhysicsError, RobotValidParams, Simulator};
use microbot_rl::{StepBatch, VecEnv};
use rand::RngExt;
use rand_pcg::Pcg64;

use super::{MediumDef, MediumIx, Schedule};
use crate::seeds::{self, Stream};

/// `num_envs` robots stepped in lockstep (see the module documentation).
#[derive(Debug)]
pub struct RobotEnv {
    params: RobotValidParams,
    start_x: f64,
    /// Whether `start_x` places the front sphere (`x_N`) rather than the first (`x_1`).
    start_front: bool,
    /// One simulator per medium of the experiment.
    sims: Vec<Simulator>,
    chains: Vec<Chain>,
    episode_steps: u64,
    schedule: Schedule,
    /// Per env: episodes finished, steps within the episode, steps overall.
    episode: Vec<u64>,
    t_in_episode: Vec<u64>,
    t_total: Vec<u64>,
    rng: Pcg64,
    rates: Vec<f64>,
    last_media: Vec<MediumIx>,
    /// Per env: the last step's arm lengths before it, then the rates the physics applied.
    model_x: Vec<f64>,
    /// Per env: the last step's exact reward.
    model_y: Vec<f64>,
    /// Per env: what a background flow carried the centroid in the last step.
    advection: Vec<f64>,
}

impl RobotEnv {
    /// Robots with `n_arms` arms (the paper: 2) following `schedule` through `media`; the
    /// initial states and each medium's noise stream derive from `seed`.
    ///
    /// ```
    /// use experiments::world::{MediumDef, RobotEnv, Schedule};
    /// use microbot_physics::RobotValidParams;
    /// use microbot_rl::{StepBatch, VecEnv};
    /// let media = MediumDef::paper(3);
    /// let mut env = RobotEnv::new(RobotValidParams::default(), &media, 2, 1, 100, Schedule::Fixed { medium: 1 }, 0).unwrap();
    /// let mut obs = vec![0.0; 2];
    /// env.reset(&mut obs);
    /// let mut out = StepBatch::new(1, 2);
    /// env.step(&[-1.0, 0.0], &mut out);
    /// assert_eq!(env.last_media()[0], 1);
    /// assert!(env.simulator(1).contacts().iter().all(|c| c.on_substrate()));
    /// ```
    pub fn new(
        params: RobotValidParams,
        media: &[MediumDef],
        n_arms: usize,
        num_envs: usize,
        episode_steps: u64,
        schedule: Schedule,
        seed: u64,
    ) -> Result<Self, PhysicsError> {
        let n = n_arms + 1;
        let sims = media
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let mut sim = Simulator::new(params, m.medium.clone(), n)?;
                if m.kt > 0.0 {
                    sim = sim.with_thermal_noise(m.kt, seeds::derive(seed, Stream::MediumNoise(i)))?;
                }
                match &m.flow {
                    Some(Flow::Telegraph { speed, rate, seed: own }) => sim.with_flow(Flow::Telegraph {
                        speed: *speed,
                        rate: *rate,
                        seed: own ^ seeds::derive(seed, Stream::MediumFlow(i)),
                    }),
                    Some(flow) => sim.with_flow(flow.clone()),
                    None => Ok(sim),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut env = Self {
            start_x: 0.0,
            start_front: false,
            sims,
            chains: vec![Chain::from_arms(0.0, &vec![params.arm_max(); n_arms], &params)?; num_envs],
            params,
            episode_steps: episode_steps.max(1),
            episode: vec![0; num_envs],
            t_in_episode: vec![0; num_envs],
            t_total: vec![0; num_envs],
            rng: Pcg64::new(seed as u128, 0xa02b_dbf7_bb3c_0a7a),
            rates: vec![0.0; n_arms],
            last_media: vec![schedule.medium_at(0, 0); num_envs],
            schedule,
            model_x: vec![0.0; 2 * n_arms * num_envs],
            model_y: vec![0.0; num_envs],
            advection: vec![0.0; num_envs],
        };
        for e in 0..num_envs {
            env.new_episode(e);
        }
        Ok(env)
    }

    /// The same environment with every episode starting with the first sphere at `x` (where an
    /// interface is crossed from; the default is 0).
    pub fn starting_at(mut self, x: f64) -> Self {
        self.start_x = x;
        for c in &mut self.chains {
            c.translate(x);
        }
        self
    }

    /// The same environment with every episode starting with the *front* sphere (`x_N`, the
    /// one nearest an interface the robot moves towards) at `x`: the first sphere stands at
    /// `x − Σ L_j` of the episode's drawn arm lengths.
    ///
    /// ```
    /// use experiments::world::{MediumDef, RobotEnv, Schedule};
    /// use microbot_physics::RobotValidParams;
    /// use microbot_rl::VecEnv;
    /// let media = MediumDef::paper(3);
    /// let env = RobotEnv::new(RobotValidParams::default(), &media, 2, 1, 100, Schedule::Fixed { medium: 0 }, 4).unwrap();
    /// let mut env = env.front_at(2.0);
    /// let mut obs = vec![0.0; 2];
    /// env.reset(&mut obs); // a new episode: new arm lengths, the front sphere still at 2
    /// let front = env.chains()[0].positions().last().unwrap();
    /// assert!((front - 2.0).abs() < 1e-12);
    /// assert!((env.chains()[0].arms()[0] - obs[0] as f64).abs() < 1e-6);
    /// ```
    pub fn front_at(mut self, x: f64) -> Self {
        self.start_x = x;
        self.start_front = true;
        for c in &mut self.chains {
            let front = c.positions().last().unwrap_or(c.x1());
            c.translate(x - front);
        }
        self
    }

    fn new_episode(&mut self, e: usize) {
        let (lo, hi) = (self.params.arm_min(), self.params.arm_max());
        let arms: Vec<f64> = (0..self.rates.len()).map(|_| self.rng.random_range(lo..=hi)).collect();
        // The chain's clock is the world's: a flow runs on across episodes.
        let t = self.t_total[e] as f64 * self.params.dt();
        let x1 = if self.start_front { self.start_x - arms.iter().sum::<f64>() } else { self.start_x };
        self.chains[e] = Chain::from_arms(x1, &arms, &self.params)
            .and_then(|c| c.at_time(t))
            .expect("drawn inside the bounds, at a finite time");
        self.t_in_episode[e] = 0;
    }

    /// The medium each environment stepped in at its last step.
    pub fn last_media(&self) -> &[MediumIx] {
        &self.last_media
    }

    /// The medium environment `e`'s next step will be taken in (what an oracle is told).
    pub fn upcoming_medium(&self, e: usize) -> MediumIx {
        self.schedule.medium_at(self.episode[e], self.t_total[e])
    }

    /// The simulator of medium `m` (its contacts are those of the last step taken in it).
    pub fn simulator(&self, m: MediumIx) -> &Simulator {
        &self.sims[m]
    }

    /// What a partial model sees of environment `e`'s last step, exactly (in `f64`, as the
    /// physics computed it): the input `(L_1, …, L_k, a_1, …, a_k)` — the arm lengths before the
    /// step and the rates actually applied after clipping — and the reward.
    pub fn model_transition(&self, e: usize) -> (&[f64], f64) {
        let k = 2 * self.rates.len();
        (&self.model_x[e * k..(e + 1) * k], self.model_y[e])
    }

    /// What a background flow carried environment `e`'s centroid in its last step
    /// ([`microbot_physics::StepReport::advection`]; 0 without a flow): the step's reward minus
    /// it is the displacement relative to the flow.
    pub fn last_advection(&self, e: usize) -> f64 {
        self.advection[e]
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
            let sim = &mut self.sims[medium];
            let x = &mut self.model_x[2 * k * e..2 * k * (e + 1)];
            x[..k].copy_from_slice(self.chains[e].arms());
            let rep = sim.step(&mut self.chains[e], &self.rates).expect("finite, well-sized actions");
            x[k..].copy_from_slice(rep.rates);
            let reward = rep.reward;
            self.advection[e] = rep.advection;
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
    const FRICTION: MediumIx = 1;

    /// Episodes are truncated after 100 steps, restart inside the bounds, and the crawl gait
    /// earns the physics' reward through the environment.
    #[test]
    fn robot_env_truncates_and_rewards_displacement() {
        let media = MediumDef::paper(3);
        let mut env =
            RobotEnv::new(RobotValidParams::default(), &media, 2, 3, 100, Schedule::Fixed { medium: FRICTION }, 1)
                .unwrap();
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
