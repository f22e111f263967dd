//! A job's training run: the agent acts with its stochastic policy in its training schedule
//! ([`AgentKind::training_schedule`](crate::jobs::AgentKind::training_schedule)) for
//! `training.episodes` episodes, learning from every transition; the record keeps every
//! episode's reward, medium and context, and every detection. [`train_and_evaluate`] is a whole
//! job: train, score, record the gaits and run the test schedules. Both are pure functions of the
//! configuration and the job.

use context_detect::Event;
use microbot_rl::{StepBatch, VecEnv};

use super::{Agent, Transition, gait, score, trace};
use crate::ExperimentError;
use crate::config::Experiment;
use crate::jobs::{Job, JobResult, TrainingRecord};
use crate::seeds::{self, Stream};
use crate::world::RobotEnv;

/// Train the job's agent; `progress(episodes_done)` is called after every episode.
pub fn train(job: &Job, exp: &Experiment, progress: &dyn Fn(u64)) -> Result<(Agent, TrainingRecord), ExperimentError> {
    let seed = job.seed(exp);
    let mut agent = Agent::new(job.kind.clone(), exp, seed)?;
    let k = exp.arms();
    let schedule = job.kind.training_schedule(exp)?;
    let mut env = RobotEnv::new(
        exp.params(),
        exp.media(),
        k,
        1,
        exp.episode_steps(),
        schedule,
        seeds::derive(seed, Stream::TrainingEnv),
    )?;
    let mut obs = vec![0.0f32; k];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, k);
    let mut rec = TrainingRecord::default();
    let (mut ret, mut previous) = (0.0f64, None);
    for step in 0..exp.episodes() * exp.episode_steps() {
        agent.tell(env.upcoming_medium(0), &obs, true)?;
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
    rec.updates = (0..agent.n_contexts()).map(|k| agent.updates(k)).collect();
    Ok((agent, rec))
}

/// Train, score, record gaits and run the tests of one job.
///
/// ```
/// use experiments::agent::train_and_evaluate;
/// use experiments::config::ExperimentConfig;
/// use experiments::jobs::{AgentKind, Job};
/// let cfg = ExperimentConfig::from_toml(
///     "[training]\nepisodes = 4\nepisode_steps = 25\nupdate_every = 50\n\
///      [ppo]\nminibatch_size = 25\nepochs = 1\n\
///      [evaluation]\nscore_states = 2\nsteps = 40\ngait_steps = 5",
/// )
/// .unwrap();
/// let exp = cfg.check().unwrap();
/// let job = Job::main(AgentKind::Specialist("friction".into()), 0);
/// let (agent, result) = train_and_evaluate(job, &exp, &|_episodes_done| {}).unwrap();
/// assert_eq!(result.training.episode_rewards.len(), 4);
/// assert_eq!(agent.learner(0).updates(), 2); // 100 transitions, one update per 50
/// assert_eq!(result.tests.len(), 3); // Figs 4a, 4b, 5
/// ```
pub fn train_and_evaluate(
    job: Job,
    exp: &Experiment,
    progress: &dyn Fn(u64),
) -> Result<(Agent, JobResult), ExperimentError> {
    let exp = &job.experiment(exp)?;
    let (agent, training) = train(&job, exp, progress)?;
    let result = evaluate_trained(&job, &agent, training, exp)?;
    Ok((agent, result))
}

/// The rest of a job once its agent is trained: score and record the gait of each training
/// medium's policy, and run the test schedules. `exp` is the job's experiment
/// ([`Job::experiment`]); the agent may have been trained in another run whose training was the
/// same ([`Job::training_key`]), with `training` its record there.
pub fn evaluate_trained(
    job: &Job,
    agent: &Agent,
    training: TrainingRecord,
    exp: &Experiment,
) -> Result<JobResult, ExperimentError> {
    let mut scores = vec![];
    let mut gaits = vec![];
    for &m in exp.training_media() {
        let ctx = training.context_for(m);
        scores.push(score(agent, ctx, m, exp)?);
        gaits.push(gait(agent, ctx, m, exp)?);
    }
    let last = training.last_medium().unwrap_or(exp.cycle()[0]);
    let tests = exp
        .tests()
        .iter()
        .map(|t| Ok((t.name.clone(), trace(agent, last, t, exp)?)))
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
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;
    use crate::jobs::AgentKind;

    fn exp() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap().check().unwrap()
    }

    /// The oracle acts, in training, with the learner of the medium it is told: context 0 takes
    /// every viscous step and context 1 every friction step (no delay, no mistake), and both
    /// learners update. `single` goes through the same switches with one learner.
    #[test]
    fn the_oracle_routes_every_step_to_its_medium_and_single_has_one_policy() {
        let exp = exp();
        let steps = exp.episodes() * exp.episode_steps();
        let (viscous, friction) = (exp.medium_index("viscous").unwrap(), exp.medium_index("friction").unwrap());
        let (oracle, rec) = train(&Job::main(AgentKind::Oracle, 0), &exp, &|_| {}).unwrap();
        assert_eq!(oracle.n_contexts(), 2);
        let half = steps / 2;
        assert_eq!(rec.context_media[0][viscous] + rec.context_media[0][friction], half);
        assert_eq!((rec.context_media[0][friction], rec.context_media[1][viscous]), (0, 0));
        assert_eq!(rec.context_media[1][friction], half);
        assert!(rec.updates.iter().all(|&u| u > 0), "both learners learn: {:?}", rec.updates);
        assert_eq!(rec.dropped_transitions, 0);
        let (single, rec) = train(&Job::main(AgentKind::Single, 0), &exp, &|_| {}).unwrap();
        assert_eq!((single.n_contexts(), rec.context_media.len()), (1, 1));
        assert_eq!(rec.context_media[0][viscous], half);
        assert_eq!(rec.context_media[0][friction], half);
    }
}
