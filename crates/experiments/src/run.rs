//! One job of the reproduction: train one agent (a kind and a seed), then score it, record its
//! gaits and run it through the three test schedules. The [`JobResult`] holds everything the
//! figures need; it is a pure function of the configuration and the job (no wall-clock data).
//! Also: a trained agent driven through any schedule, as a trace or as a film.

use context_detect::Event;
use microbot_rl::{StepBatch, VecEnv};

use crate::ExperimentError;
use crate::agent::{Agent, Transition, derive_seed};
use crate::config::Experiment;
use crate::env::{MediumId, RobotEnv, Schedule};
use crate::records::{Gait, Job, JobResult, TestId, Trace, TrainingRecord, medium_index};

/// One of the paper's supplementary movies: the first seed's detecting agent (`cd-s0`, loaded
/// from the output folder) acting deterministically, its detector live.
#[derive(Debug, Clone, PartialEq)]
pub struct MovieSpec {
    /// Output file.
    pub file: &'static str,
    /// Title in the picture.
    pub title: &'static str,
    /// The media the agent moves through.
    pub schedule: Schedule,
    /// Action steps.
    pub steps: u64,
    /// Magnification (the fluid gait moves little: see it larger).
    pub zoom: f64,
}

/// SI Movies 1–3 of the paper: swimming, crawling, and switching gaits as the medium changes.
pub const MOVIES: [MovieSpec; 3] = [
    MovieSpec {
        file: "movie1.svg",
        title: "Movie 1 — swimming: the detecting agent (cd-s0) in the viscous fluid",
        schedule: Schedule::Fixed { medium: MediumId::Viscous },
        steps: 200,
        zoom: 1.6,
    },
    MovieSpec {
        file: "movie2.svg",
        title: "Movie 2 — crawling: the detecting agent (cd-s0) on dry friction",
        schedule: Schedule::Fixed { medium: MediumId::Friction },
        steps: 200,
        zoom: 1.0,
    },
    MovieSpec {
        file: "movie3.svg",
        title: "Movie 3 — switching: cd-s0 through fluid and friction, 200 steps each",
        schedule: Schedule::PeriodicSteps { period: 400, friction_fraction: 0.5 },
        steps: 800,
        zoom: 1.0,
    },
];

/// Train the job's agent; `progress(episodes_done)` is called after every episode.
pub fn train(job: Job, exp: &Experiment, progress: &dyn Fn(u64)) -> Result<(Agent, TrainingRecord), ExperimentError> {
    let cfg = exp.config();
    let seed = job.seed(exp);
    let mut agent = Agent::new(job.kind, exp, seed)?;
    let t = cfg.training;
    let mut env =
        RobotEnv::new(exp.params(), 2, 1, t.episode_steps, job.kind.training_schedule(exp), derive_seed(seed, 2))?;
    let mut obs = vec![0.0f32; 2];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, 2);
    let mut rec = TrainingRecord::default();
    let (mut ret, mut previous) = (0.0f64, None);
    for step in 0..t.episodes * t.episode_steps {
        let acted = agent.act(&obs, false);
        env.step(&acted.actions, &mut out);
        let medium = env.last_media()[0];
        let truncated = out.truncated[0];
        let next: &[f32] = if truncated { &out.final_obs } else { &out.obs };
        let tr = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: next,
            reward: out.rewards[0],
            terminated: false,
            truncated,
            reset_obs: &out.obs,
        };
        let o = agent.observe(tr, env.model_transition(0), true)?;
        rec.context_media.resize(agent.n_contexts().max(rec.context_media.len()), [0, 0]);
        rec.context_media[o.context][medium_index(medium)] += 1;
        rec.detection.record(step, medium, &mut previous, o.event);
        if o.event != Event::Stay {
            tracing::debug!(step, medium = medium.name(), event = ?o.event, "detection");
        }
        rec.dropped_transitions += o.dropped as u64;
        ret += out.rewards[0] as f64;
        if truncated {
            rec.episode_rewards.push(ret as f32);
            rec.episode_media.push(medium);
            rec.episode_contexts.push(agent.current() as u16);
            ret = 0.0;
            progress(rec.episode_rewards.len() as u64);
        }
        obs.copy_from_slice(&out.obs);
    }
    rec.updates = (0..agent.n_contexts()).map(|k| agent.learner(k).updates()).collect();
    Ok((agent, rec))
}

/// Deterministic episode rewards of context `k`'s policy from the fixed initial states.
pub fn score(agent: &Agent, k: usize, medium: MediumId, exp: &Experiment) -> Result<Vec<f32>, ExperimentError> {
    let e = &exp.config().evaluation;
    let n = e.score_states;
    let steps = exp.config().training.episode_steps;
    let mut env = RobotEnv::new(exp.params(), 2, n, steps, Schedule::Fixed { medium }, e.state_seed)?;
    let mut obs = vec![0.0f32; 2 * n];
    env.reset(&mut obs);
    let mut out = StepBatch::new(n, 2);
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
pub fn gait(agent: &Agent, k: usize, medium: MediumId, exp: &Experiment) -> Result<Gait, ExperimentError> {
    let e = &exp.config().evaluation;
    let mut env = RobotEnv::new(exp.params(), 2, 1, u64::MAX, Schedule::Fixed { medium }, e.state_seed)?;
    let mut obs = vec![0.0f32; 2];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, 2);
    let mut g = Gait { arms: vec![[obs[0], obs[1]]], displacement: vec![0.0] };
    let mut x = 0.0f64;
    for _ in 0..e.gait_steps {
        let a = agent.learner(k).mean_action(&obs, 1);
        env.step(&a, &mut out);
        x += out.rewards[0] as f64;
        obs.copy_from_slice(&out.obs);
        g.arms.push([obs[0], obs[1]]);
        g.displacement.push(x as f32);
    }
    Ok(g)
}

/// Run a copy of the trained agent through `test` (deterministic, detector live, no learning).
pub fn trace(agent: &Agent, last_medium: MediumId, test: TestId, exp: &Experiment) -> Result<Trace, ExperimentError> {
    let steps = exp.config().evaluation.steps;
    let mut tr = Trace::default();
    let mut previous = Some(last_medium);
    drive(agent, test.schedule(exp), steps, exp, |step, d| {
        tr.media.push(d.medium);
        tr.displacement.push(d.displacement as f32);
        tr.contexts.push(d.context as u16);
        tr.detection.record(step, d.medium, &mut previous, d.event);
    })?;
    Ok(tr)
}

/// One step of [`drive`].
struct Driven<'a> {
    medium: MediumId,
    displacement: f64,
    context: usize,
    event: Event,
    chain: &'a microbot_physics::Chain,
    /// The arm rates the physics applied (after clipping).
    rates: &'a [f64],
}

/// A copy of the agent acting deterministically (detector live, no learning) for `steps` steps
/// of `schedule`, from the evaluation's initial state; `each(step, what happened)`.
fn drive(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    mut each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    let e = &exp.config().evaluation;
    let mut agent = agent.clone();
    let mut env = RobotEnv::new(exp.params(), 2, 1, u64::MAX, schedule, derive_seed(e.state_seed, 3))?;
    let mut obs = vec![0.0f32; 2];
    env.reset(&mut obs);
    let start = env.chains()[0].clone();
    let mut out = StepBatch::new(1, 2);
    let mut x = 0.0f64;
    for step in 0..steps {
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
        let rates = &env.model_transition(0).0[2..];
        let (context, event, chain) = (o.context, o.event, &env.chains()[0]);
        each(step, Driven { medium, displacement: x, context, event, chain, rates });
        obs.copy_from_slice(&out.obs);
    }
    Ok(start)
}

/// A film of a copy of the trained agent acting for `steps` steps of `schedule` (as in
/// [`trace`]): every step's medium, the rates the physics applied, state, acting context and
/// detection.
pub fn film(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    title: &str,
) -> Result<crate::movie::Film, ExperimentError> {
    use microbot_physics::Medium;
    let detecting = agent.detector().is_some();
    let mut shots = vec![];
    let start = drive(agent, schedule, steps, exp, |_, d| {
        let medium = match d.medium {
            MediumId::Viscous => Medium::Viscous,
            MediumId::Friction => Medium::uniform_friction(3),
        };
        let event = match d.event {
            Event::Stay => None,
            Event::Switched { to, .. } => Some(("switch", to)),
            Event::Created { id, .. } => Some(("new", id)),
        };
        shots.push((medium, d.rates.to_vec(), d.chain.clone(), detecting.then_some(d.context), event));
    })?;
    let mut film = crate::movie::Film::new(exp.params(), start, title);
    for (medium, rates, end, context, event) in shots {
        film.push(medium, rates, end, context, event);
    }
    Ok(film)
}

/// Train, score, record gaits and run the tests of one job.
///
/// ```
/// use experiments::agent::AgentKind;
/// use experiments::config::ExperimentConfig;
/// use experiments::records::Job;
/// use experiments::run::run_job;
/// let cfg = ExperimentConfig::from_toml(
///     "[training]\nepisodes = 4\nepisode_steps = 25\nupdate_every = 50\n\
///      [ppo]\nminibatch_size = 25\nepochs = 1\n\
///      [evaluation]\nscore_states = 2\nsteps = 40\ngait_steps = 5",
/// )
/// .unwrap();
/// let exp = cfg.check().unwrap();
/// let job = Job::main(AgentKind::FrictionSpecialist, 0);
/// let (agent, result) = run_job(job, &exp, &|_episodes_done| {}).unwrap();
/// assert_eq!(result.training.episode_rewards.len(), 4);
/// assert_eq!(agent.learner(0).updates(), 2); // 100 transitions, one update per 50
/// assert_eq!(result.tests.len(), 3); // Figs 4a, 4b, 5
/// ```
pub fn run_job(job: Job, exp: &Experiment, progress: &dyn Fn(u64)) -> Result<(Agent, JobResult), ExperimentError> {
    let exp = &job.experiment(exp);
    let (agent, training) = train(job, exp, progress)?;
    let media = [MediumId::Viscous, MediumId::Friction];
    let ctx = media.map(|m| training.context_for(m));
    let scores = [score(&agent, ctx[0], media[0], exp)?, score(&agent, ctx[1], media[1], exp)?];
    let gaits = [gait(&agent, ctx[0], media[0], exp)?, gait(&agent, ctx[1], media[1], exp)?];
    let last = training.episode_media.last().copied().unwrap_or(MediumId::Viscous);
    let tests =
        TestId::ALL.iter().map(|&t| Ok((t, trace(&agent, last, t, exp)?))).collect::<Result<_, ExperimentError>>()?;
    let result = JobResult {
        kind: job.kind,
        seed_index: job.seed_index,
        seed: job.seed(exp),
        training,
        scores,
        gaits,
        tests,
        model: job.model,
    };
    Ok((agent, result))
}
