//! One job of the reproduction: train one agent (a kind and a seed), then score it, record its
//! gaits and run it through the three test schedules. The [`JobResult`] holds everything the
//! figures need; it is a pure function of the configuration and the job (no wall-clock data).
//!
//! Detection delays: a true switch at step `s` (the first step in the new medium) is detected by
//! the first detector switch at a step `t ∈ [s, s')`, `s'` the next true switch; its delay is
//! `t − s + 1`, the number of steps taken in the new medium up to and including the one that
//! triggered the detection. A switch with no detection before the next one is *missed*; a
//! detection that no true switch claims is a *false alarm*.

use context_detect::Event;
use microbot_rl::{StepBatch, VecEnv};
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::agent::{Agent, AgentKind, Transition, derive_seed};
use crate::config::{Experiment, PartialModelKind};
use crate::env::{MediumId, RobotEnv, Schedule};

/// The three test schedules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TestId {
    /// Periodic, 10 % friction.
    Fig4a,
    /// Periodic, 50 % friction.
    Fig4b,
    /// Non-periodic.
    Fig5,
}

impl TestId {
    /// All tests in figure order.
    pub const ALL: [TestId; 3] = [TestId::Fig4a, TestId::Fig4b, TestId::Fig5];
    /// `fig4a`, `fig4b`, `fig5`.
    pub fn name(self) -> &'static str {
        match self {
            TestId::Fig4a => "fig4a",
            TestId::Fig4b => "fig4b",
            TestId::Fig5 => "fig5",
        }
    }
    /// The schedule of the test.
    pub fn schedule(self, exp: &Experiment) -> Schedule {
        let e = &exp.config().evaluation;
        match self {
            TestId::Fig4a => {
                Schedule::PeriodicSteps { period: e.fig4a.period, friction_fraction: e.fig4a.friction_fraction }
            }
            TestId::Fig4b => {
                Schedule::PeriodicSteps { period: e.fig4b.period, friction_fraction: e.fig4b.friction_fraction }
            }
            TestId::Fig5 => Schedule::random_segments(e.fig5.seed, e.steps, e.fig5.min_segment, e.fig5.max_segment),
        }
    }
}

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

/// A detector switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Detection {
    /// Step of the triggering transition.
    pub step: u64,
    /// Context before.
    pub from: usize,
    /// Context after.
    pub to: usize,
    /// Whether the context was created.
    pub created: bool,
}

/// True switches and detections of one run, and their matching (see the module documentation).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DetectionLog {
    /// First step of every new medium.
    pub true_switches: Vec<u64>,
    /// Every detector switch.
    pub detections: Vec<Detection>,
}

impl DetectionLog {
    /// Delay of each true switch (`None`: missed).
    pub fn delays(&self) -> Vec<Option<u64>> {
        let mut out = vec![];
        for (i, &s) in self.true_switches.iter().enumerate() {
            let end = self.true_switches.get(i + 1).copied().unwrap_or(u64::MAX);
            out.push(self.detections.iter().find(|d| d.step >= s && d.step < end).map(|d| d.step - s + 1));
        }
        out
    }
    /// Detections no true switch claims.
    pub fn false_alarms(&self) -> usize {
        let claimed = self.delays().iter().filter(|d| d.is_some()).count();
        self.detections.len() - claimed
    }
    fn record(&mut self, step: u64, medium: MediumId, previous: &mut Option<MediumId>, event: Event) {
        if previous.is_some_and(|p| p != medium) {
            self.true_switches.push(step);
        }
        *previous = Some(medium);
        match event {
            Event::Stay => {}
            Event::Switched { from, to, .. } => self.detections.push(Detection { step, from, to, created: false }),
            Event::Created { from, id, .. } => self.detections.push(Detection { step, from, to: id, created: true }),
        }
    }
}

/// Training record of one agent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingRecord {
    /// Undiscounted reward of every training episode (stochastic policy).
    pub episode_rewards: Vec<f32>,
    /// Medium of every episode.
    pub episode_media: Vec<MediumId>,
    /// Context active at the end of every episode.
    pub episode_contexts: Vec<u16>,
    /// Steps each context was active in each medium (`[viscous, friction]`).
    pub context_media: Vec<[u64; 2]>,
    /// Switches and detections.
    pub detection: DetectionLog,
    /// Transitions dropped from rollouts at switches.
    pub dropped_transitions: u64,
    /// Updates of each context's learner.
    pub updates: Vec<u64>,
}

impl TrainingRecord {
    /// The context most active in `medium` during training (the agent's policy for it).
    pub fn context_for(&self, medium: MediumId) -> usize {
        let m = medium_index(medium);
        (0..self.context_media.len()).max_by_key(|&k| (self.context_media[k][m], std::cmp::Reverse(k))).unwrap_or(0)
    }
}

fn medium_index(m: MediumId) -> usize {
    match m {
        MediumId::Viscous => 0,
        MediumId::Friction => 1,
    }
}

/// Arm lengths and displacement over a few cycles of a deterministic policy.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// `(L_1, L_2)` before each step, then after the last.
    pub arms: Vec<[f32; 2]>,
    /// Centroid displacement since the start, same indexing.
    pub displacement: Vec<f32>,
}

/// One agent in one test schedule (deterministic actions, no learning, detector live).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Medium of every step.
    pub media: Vec<MediumId>,
    /// Centroid displacement after every step.
    pub displacement: Vec<f32>,
    /// Context acting at every step.
    pub contexts: Vec<u16>,
    /// Switches and detections (the last training medium counts as the one before step 0).
    pub detection: DetectionLog,
}

impl Trace {
    /// The detector's verdict at every step: `none`, `switch` or `new`.
    pub fn events(&self) -> Vec<&'static str> {
        let mut e = vec!["none"; self.media.len()];
        for d in &self.detection.detections {
            if let Some(slot) = e.get_mut(d.step as usize) {
                *slot = if d.created { "new" } else { "switch" };
            }
        }
        e
    }
}

/// Everything one job produces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobResult {
    /// Agent kind.
    pub kind: AgentKind,
    /// Seed index `0..run.seeds`.
    pub seed_index: usize,
    /// The job's root seed.
    pub seed: u64,
    /// Training record.
    pub training: TrainingRecord,
    /// Deterministic episode reward on the fixed initial states, `[viscous, friction]`.
    pub scores: [Vec<f32>; 2],
    /// Gaits `[viscous, friction]` of the policy the agent uses in each medium.
    pub gaits: [Gait; 2],
    /// Figs 4a, 4b, 5.
    pub tests: Vec<(TestId, Trace)>,
    /// The partial model of an ablation job (`None`: the configured one).
    #[serde(default)]
    pub model: Option<PartialModelKind>,
}

/// A job: which agent, which seed, and (for an ablation) which partial model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Job {
    /// Agent kind.
    pub kind: AgentKind,
    /// Seed index.
    pub seed_index: usize,
    /// An ablation job: the detecting agent with this partial model instead of the configured
    /// one (`None` for the main jobs).
    pub model: Option<PartialModelKind>,
}

impl Job {
    /// A main job (the configured partial model).
    pub fn main(kind: AgentKind, seed_index: usize) -> Job {
        Job { kind, seed_index, model: None }
    }

    /// `cd-s0`, `viscous_specialist-s3`, `cd+polynomial3-s1` (an ablation), …
    pub fn name(&self) -> String {
        match self.model {
            None => format!("{}-s{}", self.kind.name(), self.seed_index),
            Some(m) => format!("{}+{}-s{}", self.kind.name(), m.label(), self.seed_index),
        }
    }

    /// The experiment this job runs (the configuration, with the ablation's partial model).
    pub fn experiment(&self, exp: &Experiment) -> Experiment {
        match self.model {
            None => exp.clone(),
            Some(m) => exp.with_partial_model(m),
        }
    }
    /// Parse [`Job::name`].
    ///
    /// ```
    /// use experiments::agent::AgentKind;
    /// use experiments::run::Job;
    /// let job = Job::from_name("cd-s3").unwrap();
    /// assert_eq!((job.kind, job.seed_index), (AgentKind::ContextDetecting, 3));
    /// assert_eq!(job.name(), "cd-s3");
    /// assert!(Job::from_name("cd").is_none());
    /// let ablation = Job::from_name("cd+kinematic2-s1").unwrap();
    /// assert_eq!(ablation.name(), "cd+kinematic2-s1");
    /// assert!(Job::from_name("viscous_specialist+kinematic2-s1").is_none(), "only detecting agents have models");
    /// ```
    pub fn from_name(name: &str) -> Option<Job> {
        let (kind, seed) = name.rsplit_once("-s")?;
        let seed_index = seed.parse().ok()?;
        match kind.split_once('+') {
            None => Some(Job::main(AgentKind::from_name(kind)?, seed_index)),
            Some(("cd", label)) => Some(Job {
                kind: AgentKind::ContextDetecting,
                seed_index,
                model: Some(PartialModelKind::from_label(label)?),
            }),
            Some(_) => None,
        }
    }

    /// The job's root seed (an ablation job shares it with the main job of its seed index:
    /// the comparison is paired).
    pub fn seed(&self, exp: &Experiment) -> u64 {
        let kind = AgentKind::ALL.iter().position(|k| *k == self.kind).unwrap_or(0) as u64;
        derive_seed(derive_seed(exp.config().run.base_seed, kind), self.seed_index as u64)
    }
    /// Every job of the experiment, in output order (kinds, then seeds; then the ablations).
    pub fn all(exp: &Experiment) -> Vec<Job> {
        let seeds = exp.config().run.seeds;
        let main = AgentKind::ALL.iter().flat_map(|&kind| (0..seeds).map(move |i| Job::main(kind, i)));
        let ablation = exp.config().detection.ablation.iter().flat_map(move |&m| {
            (0..seeds).map(move |i| Job { kind: AgentKind::ContextDetecting, seed_index: i, model: Some(m) })
        });
        main.chain(ablation).collect()
    }
}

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

/// `step,medium,displacement,context,event` rows of a trace (what `microbot evaluate` prints).
pub fn trace_csv(tr: &Trace) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("step,medium,displacement,context,event\n");
    for (k, ((m, x), e)) in tr.media.iter().zip(&tr.displacement).zip(tr.events()).enumerate() {
        let _ = writeln!(s, "{k},{},{x},{},{e}", m.name(), tr.contexts[k]);
    }
    s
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
        each(step, Driven { medium, displacement: x, context: o.context, event: o.event, chain: &env.chains()[0] });
        obs.copy_from_slice(&out.obs);
    }
    Ok(start)
}

/// A film of a copy of the trained agent acting for `steps` steps of `schedule` (as in
/// [`trace`]): every step's medium, applied rates, state, acting context and detection.
///
/// The rates are recovered from the arm lengths, `(L(t + Δt) − L(t)) / Δt`: constant over a
/// step, they are what the physics applied after clipping (to round-off).
pub fn film(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    title: &str,
) -> Result<crate::movie::Film, ExperimentError> {
    use microbot_physics::Medium;
    let p = exp.params();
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
        shots.push((medium, d.chain.clone(), detecting.then_some(d.context), event));
    })?;
    let mut film = crate::movie::Film::new(p, start.clone(), title);
    let mut before = start;
    for (medium, end, context, event) in shots {
        let rates = end.arms().iter().zip(before.arms()).map(|(b, a)| (b - a) / p.dt()).collect();
        before = end.clone();
        film.push(medium, rates, end, context, event);
    }
    Ok(film)
}

/// Train, score, record gaits and run the tests of one job.
///
/// ```
/// use experiments::agent::AgentKind;
/// use experiments::config::ExperimentConfig;
/// use experiments::run::{Job, run_job};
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Delays count the steps taken in the new medium up to the detection; a switch detected
    /// only after the next one is missed; unclaimed detections are false alarms.
    #[test]
    fn detection_log_matches_switches_and_detections() {
        let d = |step| Detection { step, from: 0, to: 1, created: false };
        let log = DetectionLog { true_switches: vec![100, 200, 300], detections: vec![d(50), d(104), d(110), d(305)] };
        assert_eq!(log.delays(), vec![Some(5), None, Some(6)]);
        assert_eq!(log.false_alarms(), 2); // steps 50 and 110
    }

    /// The context used for a medium is the one most active in it during training.
    #[test]
    fn context_for_a_medium_is_the_majority_context() {
        let rec = TrainingRecord { context_media: vec![[900, 10], [5, 1000], [95, 0]], ..TrainingRecord::default() };
        assert_eq!((rec.context_for(MediumId::Viscous), rec.context_for(MediumId::Friction)), (0, 1));
    }
}
