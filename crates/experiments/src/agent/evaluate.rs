//! A trained agent evaluated: the deterministic episode rewards of a context's policy from the
//! fixed initial states ([`score`]), its gait ([`gait`]), its trace through a test schedule
//! ([`trace`]: deterministic actions, detector live, no learning), and the step loop all of them
//! and the studies and movies share ([`drive`]).

use context_detect::Event;
use microbot_rl::{StepBatch, VecEnv};

use super::{Agent, Transition};
use crate::ExperimentError;
use crate::config::{Experiment, TestDef};
use crate::jobs::{Gait, Trace};
use crate::seeds::{self, Stream};
use crate::world::{MediumIx, RobotEnv, Schedule};

/// Deterministic episode rewards of context `k`'s policy from the fixed initial states.
pub fn score(agent: &Agent, k: usize, medium: MediumIx, exp: &Experiment) -> Result<Vec<f32>, ExperimentError> {
    let e = &exp.config().evaluation;
    let n = e.score_states;
    let steps = exp.config().training.episode_steps;
    let arms = exp.arms();
    let mut env = RobotEnv::new(exp.params(), exp.media(), arms, n, steps, Schedule::Fixed { medium }, e.state_seed)?;
    let mut obs = vec![0.0f32; arms * n];
    env.reset(&mut obs);
    let mut out = StepBatch::new(n, arms);
    let mut total = vec![0.0f64; n];
    for _ in 0..steps {
        let a = agent.learner(k).mean_action(&obs, n);
        env.step(&a, &mut out);
        for (t, r) in total.iter_mut().zip(&out.rewards) {
            *t += *r as f64;
        }
        obs.copy_from_slice(&out.obs);
    }
    Ok(total.into_iter().map(|t| t as f32).collect())
}

/// The arm lengths of context `k`'s deterministic policy over `evaluation.gait_steps` steps in
/// `medium`, from the first scoring state.
pub fn gait(agent: &Agent, k: usize, medium: MediumIx, exp: &Experiment) -> Result<Gait, ExperimentError> {
    let e = &exp.config().evaluation;
    let arms = exp.arms();
    let mut env =
        RobotEnv::new(exp.params(), exp.media(), arms, 1, u64::MAX, Schedule::Fixed { medium }, e.state_seed)?;
    let mut obs = vec![0.0f32; arms];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, arms);
    let mut g = Gait { arms: vec![obs.clone()], displacement: vec![0.0] };
    let mut x = 0.0f64;
    for _ in 0..e.gait_steps {
        let a = agent.learner(k).mean_action(&obs, 1);
        env.step(&a, &mut out);
        x += out.rewards[0] as f64;
        obs.copy_from_slice(&out.obs);
        g.arms.push(obs.clone());
        g.displacement.push(x as f32);
    }
    Ok(g)
}

/// Run a copy of the trained agent through `test` (deterministic, detector live, no learning; the
/// oracle told every step's medium).
/// A test through an interface medium also records the spheres on the substrate at every step.
pub fn trace(agent: &Agent, last_medium: MediumIx, test: &TestDef, exp: &Experiment) -> Result<Trace, ExperimentError> {
    let steps = exp.config().evaluation.steps;
    let mut tr = Trace::default();
    let mut previous = Some(last_medium);
    let crossing = test
        .schedule
        .media()
        .iter()
        .any(|&m| matches!(exp.media()[m].medium, microbot_physics::Medium::Interface { .. }));
    drive(agent, test.schedule.clone(), steps, exp, test_start(exp), |step, d| {
        tr.media.push(d.medium as u16);
        tr.displacement.push(d.displacement as f32);
        tr.contexts.push(d.context as u16);
        tr.detection.record(step, d.medium, &mut previous, d.event);
        if crossing {
            tr.on_substrate.push(d.contacts.iter().filter(|c| c.on_substrate()).count() as u8);
        }
    })?;
    Ok(tr)
}

/// One step of [`drive`]: what happened, as the physics and the detector computed it.
#[derive(Debug)]
pub struct Driven<'a> {
    /// The medium of the step.
    pub medium: MediumIx,
    /// Each sphere's contact during the step.
    pub contacts: &'a [microbot_physics::Contact],
    /// Centroid displacement since the start, after the step.
    pub displacement: f64,
    /// The context that acted.
    pub context: usize,
    /// The detector's verdict on the step.
    pub event: Event,
    /// The chain after the step.
    pub chain: &'a microbot_physics::Chain,
    /// The arm rates the physics applied (after clipping).
    pub rates: &'a [f64],
    /// The detector's per-step log-likelihood ratios against the acting context: the new-context
    /// score `ℓ_new − ℓ_c` and the best known context's `max_k ℓ_k − ℓ_c` (`None` without a
    /// detector or with its gate closed).
    pub llr: Option<(f64, f64)>,
}

/// The seed of the tests' initial state and noise streams ([`Stream::TestStart`]).
pub fn test_start(exp: &Experiment) -> u64 {
    seeds::derive(exp.config().evaluation.state_seed, Stream::TestStart)
}

/// A copy of the agent acting deterministically (detector live, no learning) for `steps` steps
/// of `schedule`, from the initial state (and noise streams) of `seed` — [`test_start`] for the
/// tests; `each(step, what happened)`. Returns the chain it started from.
pub fn drive(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    seed: u64,
    mut each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    let e = &exp.config().evaluation;
    let mut agent = agent.clone();
    let arms = exp.arms();
    let mut env = RobotEnv::new(exp.params(), exp.media(), arms, 1, u64::MAX, schedule, seed)?.starting_at(e.start_x);
    let mut obs = vec![0.0f32; arms];
    env.reset(&mut obs);
    let start = env.chains()[0].clone();
    let mut out = StepBatch::new(1, arms);
    let mut x = 0.0f64;
    for step in 0..steps {
        agent.tell(env.upcoming_medium(0), &obs, false)?;
        let acted = agent.act(&obs, true);
        env.step(&acted.actions, &mut out);
        let medium = env.last_media()[0];
        let seen = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &out.obs,
            reward: out.rewards[0],
            terminated: false,
            truncated: false,
            reset_obs: &out.obs,
        };
        let o = agent.observe(seen, env.model_transition(0), false)?;
        x += out.rewards[0] as f64;
        let rates = &env.model_transition(0).0[arms..];
        let (context, event, chain) = (o.context, o.event, &env.chains()[0]);
        let contacts = env.simulator(medium).contacts();
        let llr = agent.detector().map(|d| d.statistics()).filter(|s| s.gate_open).map(|s| {
            let c = s.log_lik.get(o.context).copied().unwrap_or(0.0);
            let known = (0..s.log_lik.len())
                .filter(|&k| k != o.context)
                .map(|k| s.log_lik[k] - c)
                .fold(f64::NEG_INFINITY, f64::max);
            (s.log_lik_new - c, known)
        });
        each(step, Driven { medium, contacts, displacement: x, context, event, chain, rates, llr });
        obs.copy_from_slice(&out.obs);
    }
    Ok(start)
}
