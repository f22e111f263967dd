//! The N-sphere robot as a batched PPO environment, in a fixed medium or a non-stationary
//! schedule of media.
//!
//! Observation `(L_1, …, L_{N−1})`, action the arm rates (clipped by the physics), reward the
//! centroid displacement, episodes of `episode_steps` steps (100 in the paper) starting from
//! arm lengths drawn uniformly in `[L_min, L_max]`. The agent is never told the medium. The media
//! are the experiment's named list ([`MediumDef`]); a schedule refers to them by index.

use microbot_physics::{Chain, Medium, Params, PhysicsError, Simulator};
use microbot_rl::{StepBatch, VecEnv};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use context_ppo::derive_seed;

/// A medium of the experiment, checked: its name (how configurations, schedules and CSV files
/// refer to it), a description for figures, the physics and its temperature.
#[derive(Debug, Clone, PartialEq)]
pub struct MediumDef {
    /// Name, e.g. `viscous` (unique within an experiment).
    pub name: String,
    /// What figures call it, e.g. `viscous fluid`.
    pub description: String,
    /// The physics (validated against the robot's number of spheres).
    pub medium: Medium,
    /// `k_BT` of its Brownian noise (0: none; docs/physics.md §6).
    pub kt: f64,
}

impl MediumDef {
    /// The paper's two media, `viscous` and `friction` (uniform coefficients), for `n` spheres.
    pub fn paper(n: usize) -> Vec<MediumDef> {
        vec![
            MediumDef { name: "viscous".into(), description: "viscous fluid".into(), medium: Medium::Viscous, kt: 0.0 },
            MediumDef {
                name: "friction".into(),
                description: "dry friction".into(),
                medium: Medium::uniform_friction(n),
                kt: 0.0,
            },
        ]
    }
}

/// A medium of the experiment, by its index in the experiment's list of media.
pub type MediumIx = usize;

/// Which medium an environment is in, as a function of its episode and step counters (media are
/// indices into the experiment's list).
#[derive(Debug, Clone, PartialEq)]
pub enum Schedule {
    /// Always the same medium.
    Fixed {
        /// The medium.
        medium: MediumIx,
    },
    /// The media of `cycle` in turn, `episodes` episodes each, repeated (training: the paper's
    /// 100 episodes of fluid, then of friction).
    CycleEpisodes {
        /// Episodes per segment.
        episodes: u64,
        /// The media, in order.
        cycle: Vec<MediumIx>,
    },
    /// Explicit segments `(medium, steps)`, repeated (Figs 4a, 4b: one period; Fig 5: seeded
    /// random lengths).
    Segments {
        /// The segments, in order.
        segments: Vec<(MediumIx, u64)>,
    },
}

impl Schedule {
    /// The medium at global step `step` of episode `episode`.
    pub fn medium_at(&self, episode: u64, step: u64) -> MediumIx {
        match self {
            Schedule::Fixed { medium } => *medium,
            Schedule::CycleEpisodes { episodes, cycle } => {
                cycle[((episode / (*episodes).max(1)) % cycle.len().max(1) as u64) as usize]
            }
            Schedule::Segments { segments } => {
                let total: u64 = segments.iter().map(|s| s.1).sum();
                if total == 0 {
                    return segments.first().map_or(0, |s| s.0);
                }
                let mut t = step % total;
                for &(m, len) in segments {
                    if t < len {
                        return m;
                    }
                    t -= len;
                }
                unreachable!("t < total")
            }
        }
    }

    /// Seeded random segments cycling through `media` in order, lengths uniform in `[min, max]`,
    /// until `total` steps are covered (Fig 5: fluid, friction, fluid, …).
    pub fn random_segments(seed: u64, total: u64, min: u64, max: u64, media: &[MediumIx]) -> Self {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut segments = vec![];
        let mut covered = 0;
        for k in 0.. {
            if covered >= total || media.is_empty() {
                break;
            }
            let len = rng.random_range(min..=max.max(min));
            segments.push((media[k % media.len()], len));
            covered += len;
        }
        Schedule::Segments { segments }
    }

    /// Every medium the schedule visits.
    pub fn media(&self) -> Vec<MediumIx> {
        let mut out: Vec<MediumIx> = match self {
            Schedule::Fixed { medium } => vec![*medium],
            Schedule::CycleEpisodes { cycle, .. } => cycle.clone(),
            Schedule::Segments { segments } => segments.iter().map(|s| s.0).collect(),
        };
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// `num_envs` robots stepped in lockstep (see the module documentation).
#[derive(Debug)]
pub struct RobotEnv {
    params: Params,
    start_x: f64,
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
}

impl RobotEnv {
    /// Robots with `n_arms` arms (the paper: 2) following `schedule` through `media`; the
    /// initial states and each medium's noise stream derive from `seed`.
    ///
    /// ```
    /// use experiments::env::{MediumDef, RobotEnv, Schedule};
    /// use microbot_physics::Params;
    /// use microbot_rl::{StepBatch, VecEnv};
    /// let media = MediumDef::paper(3);
    /// let mut env = RobotEnv::new(Params::default(), &media, 2, 1, 100, Schedule::Fixed { medium: 1 }, 0).unwrap();
    /// let mut obs = vec![0.0; 2];
    /// env.reset(&mut obs);
    /// let mut out = StepBatch::new(1, 2);
    /// env.step(&[-1.0, 0.0], &mut out);
    /// assert_eq!(env.last_media()[0], 1);
    /// assert!(env.simulator(1).contacts().iter().all(|c| c.on_substrate()));
    /// ```
    pub fn new(
        params: Params,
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
                let sim = Simulator::new(params, m.medium.clone(), n)?;
                if m.kt > 0.0 { sim.with_thermal_noise(m.kt, derive_seed(seed, 1000 + i as u64)) } else { Ok(sim) }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut env = Self {
            start_x: 0.0,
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

    fn new_episode(&mut self, e: usize) {
        let (lo, hi) = (self.params.arm_min(), self.params.arm_max());
        let arms: Vec<f64> = (0..self.rates.len()).map(|_| self.rng.random_range(lo..=hi)).collect();
        self.chains[e] = Chain::from_arms(self.start_x, &arms, &self.params).expect("drawn inside the bounds");
        self.t_in_episode[e] = 0;
    }

    /// The medium each environment stepped in at its last step.
    pub fn last_media(&self) -> &[MediumIx] {
        &self.last_media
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
    const VISCOUS: MediumIx = 0;
    const FRICTION: MediumIx = 1;

    /// Training schedule: 100 episodes of each medium in turn, repeated; three media cycle.
    #[test]
    fn episode_cycles_visit_the_media_in_turn() {
        let s = Schedule::CycleEpisodes { episodes: 100, cycle: vec![VISCOUS, FRICTION] };
        assert_eq!(
            (s.medium_at(0, 0), s.medium_at(99, 0), s.medium_at(100, 0), s.medium_at(200, 0)),
            (VISCOUS, VISCOUS, FRICTION, VISCOUS)
        );
        let three = Schedule::CycleEpisodes { episodes: 10, cycle: vec![2, 0, 1] };
        assert_eq!((0..4).map(|k| three.medium_at(10 * k, 0)).collect::<Vec<_>>(), vec![2, 0, 1, 2]);
    }

    /// Fig 4a: 10 % of every period on friction, the period repeated.
    #[test]
    fn periodic_step_schedule_has_the_friction_fraction() {
        let s = Schedule::Segments { segments: vec![(VISCOUS, 180), (FRICTION, 20)] };
        let friction = (0..2000).filter(|&t| s.medium_at(0, t) == FRICTION).count();
        assert_eq!(friction, 200);
        assert_eq!(s.medium_at(0, 179), VISCOUS);
        assert_eq!(s.medium_at(0, 180), FRICTION);
        assert_eq!(s.media(), vec![VISCOUS, FRICTION]);
    }

    /// Fig 5: seeded random segments, reproducible, cycling through the media, covering the horizon.
    #[test]
    fn random_segments_are_seeded_and_cycle() {
        let a = Schedule::random_segments(7, 5000, 100, 900, &[VISCOUS, FRICTION]);
        assert_eq!(a, Schedule::random_segments(7, 5000, 100, 900, &[VISCOUS, FRICTION]));
        let Schedule::Segments { segments } = &a else { unreachable!() };
        assert!(segments.iter().map(|s| s.1).sum::<u64>() >= 5000);
        assert!(segments.windows(2).all(|w| w[0].0 != w[1].0));
        assert!(segments.iter().all(|s| (100..=900).contains(&s.1)));
        let Schedule::Segments { segments } = Schedule::random_segments(7, 5000, 100, 900, &[2, 0, 1]) else {
            unreachable!()
        };
        assert!(segments.iter().enumerate().all(|(k, s)| s.0 == [2, 0, 1][k % 3]));
    }

    /// Episodes are truncated after 100 steps, restart inside the bounds, and the crawl gait
    /// earns the physics' reward through the environment.
    #[test]
    fn robot_env_truncates_and_rewards_displacement() {
        let media = MediumDef::paper(3);
        let mut env =
            RobotEnv::new(Params::default(), &media, 2, 3, 100, Schedule::Fixed { medium: FRICTION }, 1).unwrap();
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
