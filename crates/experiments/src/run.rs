//! One job of the reproduction: train one agent (a kind and a seed), then score it, record its
//! gaits and run it through the three test schedules. The [`JobResult`] holds everything the
//! figures need; it is a pure function of the configuration and the job (no wall-clock data).
//! Also: a trained agent driven through any schedule, as a trace or as a film.

use context_detect::Event;
use microbot_rl::{StepBatch, VecEnv};

use crate::ExperimentError;
use crate::agent::{Agent, Transition, derive_seed};
use crate::config::{Experiment, TestDef};
use crate::env::{MediumIx, RobotEnv, Schedule};
use crate::records::{Gait, Job, JobResult, Trace, TrainingRecord};

/// One of the paper's supplementary movies: the first seed's detecting agent (`cd-s0`, loaded
/// from the output folder) acting deterministically, its detector live.
#[derive(Debug, Clone, PartialEq)]
pub struct MovieSpec {
    /// Output file.
    pub file: String,
    /// Title in the picture.
    pub title: String,
    /// The media the agent moves through.
    pub schedule: Schedule,
    /// Action steps.
    pub steps: u64,
    /// Magnification (the fluid gait moves little: see it larger).
    pub zoom: f64,
}

/// The movies of an experiment, after the paper's SI Movies 1–3: the detecting agent in each
/// training medium (200 steps; magnified 1.6× in a fluid), then switching through them all,
/// 200 steps each.
pub fn movies(exp: &Experiment) -> Vec<MovieSpec> {
    let media = exp.training_media();
    let mut out: Vec<MovieSpec> = media
        .iter()
        .enumerate()
        .map(|(k, &m)| {
            let def = &exp.media()[m];
            MovieSpec {
                file: format!("movie{}.svg", k + 1),
                title: format!("Movie {} — the detecting agent (cd-s0), {} (`{}`)", k + 1, def.description, def.name),
                schedule: Schedule::Fixed { medium: m },
                steps: 200,
                zoom: if matches!(def.medium, microbot_physics::Medium::Viscous) { 1.6 } else { 1.0 },
            }
        })
        .collect();
    if media.len() > 1 {
        let names: Vec<&str> = media.iter().map(|&m| exp.media()[m].name.as_str()).collect();
        out.push(MovieSpec {
            file: format!("movie{}.svg", media.len() + 1),
            title: format!("Movie {} — switching: cd-s0 through {}, 200 steps each", media.len() + 1, names.join(", ")),
            schedule: Schedule::Segments { segments: media.iter().map(|&m| (m, 200)).collect() },
            steps: 200 * media.len() as u64 * 2,
            zoom: 1.0,
        });
    }
    out
}

/// Train the job's agent; `progress(episodes_done)` is called after every episode.
pub fn train(job: &Job, exp: &Experiment, progress: &dyn Fn(u64)) -> Result<(Agent, TrainingRecord), ExperimentError> {
    let cfg = exp.config();
    let seed = job.seed(exp);
    let mut agent = Agent::new(job.kind.clone(), exp, seed)?;
    let t = &cfg.training;
    let k = exp.arms();
    let schedule = job.kind.training_schedule(exp)?;
    let mut env = RobotEnv::new(exp.params(), exp.media(), k, 1, t.episode_steps, schedule, derive_seed(seed, 2))?;
    let mut obs = vec![0.0f32; k];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, k);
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
        let n_media = exp.media().len();
        rec.context_media.resize(agent.n_contexts().max(rec.context_media.len()), vec![0; n_media]);
        rec.context_media[o.context][medium] += 1;
        rec.detection.record(step, medium, &mut previous, o.event);
        if o.event != Event::Stay {
            tracing::debug!(step, medium = exp.media()[medium].name, event = ?o.event, "detection");
        }
        rec.dropped_transitions += o.dropped as u64;
        ret += out.rewards[0] as f64;
        if truncated {
            rec.episode_rewards.push(ret as f32);
            rec.episode_media.push(medium as u16);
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

/// Run a copy of the trained agent through `test` (deterministic, detector live, no learning).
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
    drive(agent, test.schedule.clone(), steps, exp, |step, d| {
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

/// One step of [`drive`].
pub(crate) struct Driven<'a> {
    pub(crate) medium: MediumIx,
    /// Each sphere's contact during the step.
    pub(crate) contacts: &'a [microbot_physics::Contact],
    pub(crate) displacement: f64,
    pub(crate) context: usize,
    pub(crate) event: Event,
    pub(crate) chain: &'a microbot_physics::Chain,
    /// The arm rates the physics applied (after clipping).
    pub(crate) rates: &'a [f64],
    /// The detector's per-step log-likelihood ratios against the acting context: the new-context
    /// score `ℓ_new − ℓ_c` and the best known context's `max_k ℓ_k − ℓ_c` (`None` without a
    /// detector or with its gate closed).
    pub(crate) llr: Option<(f64, f64)>,
}

/// A copy of the agent acting deterministically (detector live, no learning) for `steps` steps
/// of `schedule`, from the evaluation's initial state; `each(step, what happened)`.
fn drive(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    drive_from(agent, schedule, steps, exp, derive_seed(exp.config().evaluation.state_seed, 3), each)
}

/// [`drive`] from the initial state (and noise streams) of `seed`.
pub(crate) fn drive_from(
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
        // An interface is filmed as the mixed medium of each step's contacts.
        let medium = match &exp.media()[d.medium].medium {
            Medium::Interface { coefficients, .. } => {
                Medium::Mixed { contacts: d.contacts.to_vec(), coefficients: coefficients.clone() }
            }
            m => m.clone(),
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
/// let job = Job::main(AgentKind::Specialist("friction".into()), 0);
/// let (agent, result) = run_job(job, &exp, &|_episodes_done| {}).unwrap();
/// assert_eq!(result.training.episode_rewards.len(), 4);
/// assert_eq!(agent.learner(0).updates(), 2); // 100 transitions, one update per 50
/// assert_eq!(result.tests.len(), 3); // Figs 4a, 4b, 5
/// ```
pub fn run_job(job: Job, exp: &Experiment, progress: &dyn Fn(u64)) -> Result<(Agent, JobResult), ExperimentError> {
    let exp = &job.experiment(exp);
    let (agent, training) = train(&job, exp, progress)?;
    let mut scores = vec![];
    let mut gaits = vec![];
    for &m in exp.training_media() {
        let ctx = training.context_for(m);
        scores.push(score(&agent, ctx, m, exp)?);
        gaits.push(gait(&agent, ctx, m, exp)?);
    }
    let last = training.last_medium().unwrap_or(exp.cycle()[0]);
    let tests = exp
        .tests()
        .iter()
        .map(|t| Ok((t.name.clone(), trace(&agent, last, t, exp)?)))
        .collect::<Result<_, ExperimentError>>()?;
    let result = JobResult {
        kind: job.kind.clone(),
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
