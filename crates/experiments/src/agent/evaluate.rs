//! A trained agent evaluated: the deterministic episode rewards of a context's policy from the
//! fixed initial states ([`score`]), its gait ([`gait`]), its trace through a test schedule
//! ([`trace`]: frozen — deterministic actions, detector live, no learning — unless the test
//! learns), and the step loop the tests, studies and movies share ([`deploy`], frozen: [`drive`]).

use context_detect::Event;
use microbot_rl::{StepBatch, VecEnv};

use super::{Agent, Transition};
use crate::ExperimentError;
use crate::config::{Experiment, LearnContexts, TestDef};
use crate::jobs::{Gait, Opened, Trace};
use crate::seeds::{self, Stream};
use crate::world::{MediumIx, RobotEnv, Schedule};

/// Deterministic episode rewards of context `k`'s policy from the fixed initial states (an agent
/// with a memory starts each with an empty window).
pub fn score(agent: &Agent, k: usize, medium: MediumIx, exp: &Experiment) -> Result<Vec<f32>, ExperimentError> {
    let n = exp.score_states();
    let steps = exp.episode_steps();
    let arms = exp.arms();
    let mut env =
        RobotEnv::new(exp.params(), exp.media(), arms, n, steps, Schedule::Fixed { medium }, exp.state_seed())?;
    let mut obs = vec![0.0f32; arms * n];
    env.reset(&mut obs);
    let mut out = StepBatch::new(n, arms);
    let mut total = vec![0.0f64; n];
    let (mut memory, mut input) = (agent.memory(n), vec![]);
    for _ in 0..steps {
        let a = agent.mean_actions(k, &obs, n, memory.as_mut(), &mut input);
        env.step(&a, &mut out);
        for (t, r) in total.iter_mut().zip(&out.rewards) {
            *t += *r as f64;
        }
        if let Some(m) = &mut memory {
            for i in 0..n {
                let (x, y) = env.model_transition(i);
                m.remember(i, x, y);
            }
        }
        obs.copy_from_slice(&out.obs);
    }
    Ok(total.into_iter().map(|t| t as f32).collect())
}

/// The arm lengths of context `k`'s deterministic policy over `evaluation.gait_steps` steps in
/// `medium`, from the first scoring state.
pub fn gait(agent: &Agent, k: usize, medium: MediumIx, exp: &Experiment) -> Result<Gait, ExperimentError> {
    let arms = exp.arms();
    let mut env =
        RobotEnv::new(exp.params(), exp.media(), arms, 1, u64::MAX, Schedule::Fixed { medium }, exp.state_seed())?;
    let mut obs = vec![0.0f32; arms];
    env.reset(&mut obs);
    let mut out = StepBatch::new(1, arms);
    let mut g = Gait { arms: vec![obs.clone()], displacement: vec![0.0] };
    let mut x = 0.0f64;
    let (mut memory, mut input) = (agent.memory(1), vec![]);
    for _ in 0..exp.gait_steps() {
        let a = agent.mean_actions(k, &obs, 1, memory.as_mut(), &mut input);
        env.step(&a, &mut out);
        if let Some(m) = &mut memory {
            let (x, y) = env.model_transition(0);
            m.remember(0, x, y);
        }
        x += out.rewards[0] as f64;
        obs.copy_from_slice(&out.obs);
        g.arms.push(obs.clone());
        g.displacement.push(x as f32);
    }
    Ok(g)
}

/// Run a copy of the trained agent through `test`: frozen (deterministic, detector live, no
/// learning; the oracle told every step's medium) or, for a learning test, learning as
/// [`deploy`] says. A test through an interface medium also records the spheres on the substrate
/// at every step.
pub fn trace(agent: &Agent, last_medium: MediumIx, test: &TestDef, exp: &Experiment) -> Result<Trace, ExperimentError> {
    trace_with(agent, last_medium, test, exp, |_, _| {})
}

/// [`trace`], with `each(step, what happened)` called at every step as well (what
/// `microbot evaluate --transitions` prints beside the trace).
///
/// ```
/// use experiments::agent::{Agent, trace_with};
/// use experiments::config::ExperimentConfig;
/// use experiments::jobs::AgentKind;
/// let exp = ExperimentConfig::from_toml("[evaluation]\nsteps = 20").unwrap().check().unwrap();
/// let agent = Agent::new(AgentKind::Specialist("viscous".into()), &exp, 0).unwrap();
/// let mut rewards = vec![];
/// let tr = trace_with(&agent, exp.cycle()[0], &exp.tests()[0], &exp, |_, d| rewards.push(d.reward)).unwrap();
/// assert_eq!(rewards.len(), tr.displacement.len());
/// // The trace's displacement is the running sum of the step rewards (in f32 there).
/// let sum: f64 = rewards.iter().sum();
/// assert!((tr.displacement[19] as f64 - sum).abs() < 1e-5);
/// ```
pub fn trace_with(
    agent: &Agent,
    last_medium: MediumIx,
    test: &TestDef,
    exp: &Experiment,
    mut each: impl FnMut(u64, &Driven<'_>),
) -> Result<Trace, ExperimentError> {
    let mut tr = Trace::default();
    let mut previous = Some(last_medium);
    let crossing = test
        .schedule
        .media()
        .iter()
        .any(|&m| matches!(exp.media()[m].medium, microbot_physics::Medium::Interface { .. }));
    let mut agent = agent.clone();
    // As training left it: an oracle keeps, in a medium it never trained in, the learner of the
    // last medium it was told — `last_medium` for an agent loaded from its files, which were
    // told nothing. (Not learning, the announcement stores nothing.)
    agent.tell(last_medium, &vec![0.0; exp.arms()], false)?;
    let known = agent.n_contexts();
    let mut carried = 0.0;
    deploy(&mut agent, test.schedule.clone(), test.steps, exp, test_start(exp), test.learning, |step, d| {
        each(step, &d);
        tr.media.push(d.medium as u16);
        tr.displacement.push(d.displacement as f32);
        if exp.relative_displacement() {
            carried += d.advection;
            tr.relative.push((d.displacement - carried) as f32);
        }
        tr.contexts.push(d.context as u16);
        tr.detection.record(step, d.medium, &mut previous, d.event);
        if crossing {
            tr.on_substrate.push(d.contacts.iter().filter(|c| c.on_substrate()).count() as u8);
        }
        if test.learning.is_some() {
            if tr.updates.len() <= d.context {
                tr.updates.resize(d.context + 1, 0);
            }
            tr.updates[d.context] += d.updated as u64;
        }
        if let context_detect::Event::Created { id, .. } = d.event {
            tr.opened.push(Opened { context: id as u16, step, trusted_at: None });
        }
        if d.trusted
            && d.context >= known
            && let Some(o) = tr.opened.iter_mut().find(|o| o.context as usize == d.context && o.trusted_at.is_none())
        {
            o.trusted_at = Some(step);
        }
    })?;
    if test.learning.is_some() {
        tr.updates.resize(agent.n_contexts(), 0);
    }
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
    /// What the partial models saw of the step, exactly
    /// ([`RobotEnv::model_transition`](crate::world::RobotEnv::model_transition)): the arm
    /// lengths before the step, then the applied rates.
    pub input: &'a [f64],
    /// The step's reward (the centroid's displacement), in `f64`.
    pub reward: f64,
    /// What a background flow carried the centroid in the step (0 without a flow).
    pub advection: f64,
    /// The step's background flow, as its simulator runs it (a telegraph flow with the run's
    /// own seed), if any.
    pub flow: Option<&'a microbot_physics::Flow>,
    /// The detector's per-step log-likelihood ratios against the acting context: the new-context
    /// score `ℓ_new − ℓ_c` and the best known context's `max_k ℓ_k − ℓ_c` (`None` without a
    /// detector or with its gate closed).
    pub llr: Option<(f64, f64)>,
    /// The detector's gate was open at the step: the acting context's model was trusted
    /// (`n_c > min_samples` and `u_c < σ_max`). False without a detector.
    pub trusted: bool,
    /// The acting context's learner updated after the step (learning deployments only).
    pub updated: bool,
}

/// The seed of the tests' initial state and noise streams ([`Stream::TestStart`]).
pub fn test_start(exp: &Experiment) -> u64 {
    seeds::derive(exp.state_seed(), Stream::TestStart)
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
    each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    drive_from(agent, schedule, steps, exp, Start::of_tests(exp, seed), each)
}

/// The detector's log-likelihood ratios against the acting `context` once its gate is open: a
/// new context's, and the best other known context's (−∞ with none).
fn log_likelihood_ratios(s: &context_detect::Statistics<'_>, context: usize) -> (f64, f64) {
    let c = s.log_lik.get(context).copied().unwrap_or(0.0);
    let known =
        (0..s.log_lik.len()).filter(|&k| k != context).map(|k| s.log_lik[k] - c).fold(f64::NEG_INFINITY, f64::max);
    (s.log_lik_new - c, known)
}

/// The agent deployed for `steps` steps of `schedule`, from the initial state (and noise
/// streams) of `seed`, the detector live; `each(step, what happened)`. Returns the chain it
/// started from; `agent` is left as the deployment left it.
///
/// * `learning = None` — frozen, as the paper's tests: every context acts with its mean action
///   and no learner changes (the detector's partial models still learn, as they always do).
/// * `learning = Some(which)` — the training loop goes on: a context that learns (every context
///   with [`LearnContexts::All`]; with [`LearnContexts::Opened`] only those opened after the
///   deployment began, for an agent with a detector) acts with its *sampled* action, stores the
///   transition and updates every `training.update_every` of them, with the rules of training
///   (the rollout cut at a detected change, the triggering transition dropped). It samples
///   because PPO is on-policy: its update weighs each stored action by its probability under the
///   policy that took it, and the mean action is not a sample of that policy. A context that
///   does not learn acts with its mean, as in a frozen test. The episodes of a deployment never
///   end: a rollout is closed with the value of the state it stopped at. A deployment starts
///   with empty rollouts (what training left in progress is dropped), so that an agent deployed
///   as training left it and the same agent saved and loaded ([`Agent::load`]) learn the same.
///
/// A deployment follows the deployment's switching rules ([`Agent::deploy_switching_of`]: a
/// probe of the known policies at new contexts with `evaluation.probe_steps`, the adaptive
/// kind's own rules for it), and leaves the agent with them. The adaptive kind learns in the
/// contexts it opens whatever `learning` says (`[detection.adaptive] learn_opened`).
///
/// ```
/// use experiments::agent::{Agent, deploy, test_start};
/// use experiments::config::{ExperimentConfig, LearnContexts};
/// use experiments::jobs::AgentKind;
/// use experiments::world::Schedule;
/// let cfg = ExperimentConfig::from_toml("[training]\nupdate_every = 100\n[ppo]\nminibatch_size = 50\nepochs = 1").unwrap();
/// let exp = cfg.check().unwrap();
/// let friction = exp.medium_index("friction").unwrap();
/// let mut agent = Agent::new(AgentKind::Specialist("friction".into()), &exp, 7).unwrap();
/// let schedule = Schedule::Fixed { medium: friction };
/// deploy(&mut agent, schedule.clone(), 250, &exp, test_start(&exp), None, |_, _| {}).unwrap();
/// assert_eq!(agent.learner(0).updates(), 0); // frozen
/// deploy(&mut agent, schedule, 250, &exp, test_start(&exp), Some(LearnContexts::All), |_, _| {}).unwrap();
/// assert_eq!(agent.learner(0).updates(), 2); // 250 transitions, an update per 100
/// ```
pub fn deploy(
    agent: &mut Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    seed: u64,
    learning: Option<LearnContexts>,
    each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    deploy_from(agent, schedule, steps, exp, Start::of_tests(exp, seed), learning, each)
}

/// Where a deployment's robot stands at its start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StartAt {
    /// The first sphere (`x_1`) at `x` (the tests': `evaluation.start_x`).
    First(f64),
    /// The front sphere (`x_N`) at `x`: a course that starts a drawn distance before a line.
    Front(f64),
}

/// How a deployment starts: the seed of its initial arm lengths (drawn uniformly in
/// `[L_min, L_max]`) and noise streams, and where the robot stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// The seed of the initial state and the noise streams.
    pub seed: u64,
    /// Where the robot stands.
    pub at: StartAt,
}

impl Start {
    /// The tests' start: `seed`, the first sphere at `evaluation.start_x`.
    pub fn of_tests(exp: &Experiment, seed: u64) -> Start {
        Start { seed, at: StartAt::First(exp.start_x()) }
    }
}

/// [`drive`] from any [`Start`]: a copy of the agent acting deterministically (detector live,
/// no learning).
///
/// ```
/// use experiments::agent::{Agent, Start, StartAt, drive_from};
/// use experiments::config::ExperimentConfig;
/// use experiments::jobs::AgentKind;
/// use experiments::world::Schedule;
/// let exp = ExperimentConfig::from_toml("[evaluation]\nsteps = 5").unwrap().check().unwrap();
/// let agent = Agent::new(AgentKind::Specialist("viscous".into()), &exp, 0).unwrap();
/// let start = Start { seed: 3, at: StartAt::Front(-1.0) };
/// let chain = drive_from(&agent, Schedule::Fixed { medium: 0 }, 5, &exp, start, |_, _| {}).unwrap();
/// assert!((chain.positions().last().unwrap() + 1.0).abs() < 1e-12);
/// ```
pub fn drive_from(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    start: Start,
    each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    deploy_from(&mut agent.clone(), schedule, steps, exp, start, None, each)
}

/// The medium an oracle told its spheres' contacts is told before a step: the first training
/// medium of the class — on the substrate or in the fluid — that most of its spheres stand in
/// (a sphere in both, as on a lubricated substrate, counts as on the substrate); the schedule's
/// `upcoming` medium when no training medium is of that class.
fn medium_of_contacts(exp: &Experiment, chain: &microbot_physics::Chain, upcoming: MediumIx) -> MediumIx {
    let on_substrate = |m: &microbot_physics::Medium, positions: &mut dyn Iterator<Item = f64>| {
        let (mut on, mut n) = (0usize, 0usize);
        for c in m.contacts(positions) {
            on += usize::from(c.on_substrate());
            n += 1;
        }
        2 * on > n
    };
    let here = on_substrate(&exp.media()[upcoming].medium, &mut chain.positions());
    exp.training_media()
        .iter()
        .copied()
        .find(|&m| on_substrate(&exp.media()[m].medium, &mut chain.positions()) == here)
        .unwrap_or(upcoming)
}

/// [`deploy`] from any [`Start`].
pub fn deploy_from(
    agent: &mut Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    start: Start,
    learning: Option<LearnContexts>,
    mut each: impl FnMut(u64, Driven<'_>),
) -> Result<microbot_physics::Chain, ExperimentError> {
    let arms = exp.arms();
    let env = RobotEnv::new(exp.params(), exp.media(), arms, 1, u64::MAX, schedule, start.seed)?;
    let mut env = match start.at {
        StartAt::First(x) => env.starting_at(x),
        StartAt::Front(x) => env.front_at(x),
    };
    let told_contacts = agent.kind().recipe().told_contacts;
    let mut obs = vec![0.0f32; arms];
    env.reset(&mut obs);
    let start = env.chains()[0].clone();
    let mut out = StepBatch::new(1, arms);
    let mut x = 0.0f64;
    agent.forget_past();
    agent.clear_rollouts();
    agent.set_switching(Agent::deploy_switching_of(agent.kind(), exp));
    // The adaptive rules can have a kind learn in the contexts it opens, whatever the test says,
    // and never in the trained ones ([`crate::config::AdaptiveConfig::learn_opened`]).
    let learning = if Agent::learns_opened_only(agent.kind(), exp) { Some(LearnContexts::Opened) } else { learning };
    let known = agent.n_contexts();
    let detects = agent.detector().is_some();
    let learns = |agent: &Agent| match learning {
        None => false,
        Some(LearnContexts::All) => true,
        Some(LearnContexts::Opened) => !detects || agent.current() >= known,
    };
    for step in 0..steps {
        let learn = learns(agent);
        let upcoming = env.upcoming_medium(0);
        let told = if told_contacts { medium_of_contacts(exp, &env.chains()[0], upcoming) } else { upcoming };
        agent.tell(told, &obs, learn)?;
        let learn = learns(agent);
        let acted = agent.act(&obs, !learn);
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
        let o = agent.observe(seen, env.model_transition(0), learn)?;
        x += out.rewards[0] as f64;
        let (input, reward) = env.model_transition(0);
        let rates = &input[arms..];
        let (context, event, chain) = (o.context, o.event, &env.chains()[0]);
        let contacts = env.simulator(medium).contacts();
        let stats = agent.detector().map(|d| d.statistics());
        let trusted = stats.as_ref().is_some_and(|s| s.gate_open);
        let llr = stats.filter(|s| s.gate_open).map(|s| log_likelihood_ratios(&s, o.context));
        each(
            step,
            Driven {
                medium,
                contacts,
                displacement: x,
                context,
                event,
                chain,
                rates,
                input,
                reward,
                advection: env.last_advection(0),
                flow: env.simulator(medium).flow(),
                llr,
                trusted,
                updated: o.update.is_some(),
            },
        );
        obs.copy_from_slice(&out.obs);
    }
    Ok(start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;
    use crate::jobs::AgentKind;

    /// The tiny experiment with a third medium, `lub`, that no agent trains in.
    fn exp() -> Experiment {
        let mut text = include_str!("../../tests/data/tiny.toml").to_string();
        let i = text.find("[training]").unwrap();
        text.insert_str(
            i,
            "[[media]]\nname = \"viscous\"\nkind = \"viscous\"\n\n[[media]]\nname = \"friction\"\nkind = \"friction\"\n\n\
             [[media]]\nname = \"lub\"\nkind = \"mixed\"\ncontacts = [\"both\", \"both\", \"both\"]\ncoefficients = [0.3, 0.3, 0.3]\n\n",
        );
        ExperimentConfig::from_toml(&text).unwrap().check().unwrap()
    }

    /// A detecting agent deployed with learning into a switch it has not seen: the detector
    /// opens a context for the second medium, the context's model earns trust (the gate opens
    /// once it holds `min_samples` transitions), and its learner — a copy of the acting one at
    /// the opening — updates and moves away from it. Frozen, nothing learns; with `opened`, the
    /// context the agent came with is never touched (and, acting with its mean — a fresh
    /// policy's is nearly still — meets no evidence of the switch). The same seed gives the same
    /// bits.
    #[test]
    fn a_context_opened_while_learning_is_trusted_and_learns() {
        let exp = exp();
        let (viscous, friction) = (exp.medium_index("viscous").unwrap(), exp.medium_index("friction").unwrap());
        let schedule = Schedule::Segments { segments: vec![(viscous, 600), (friction, 1400)] };
        let fresh = Agent::new(AgentKind::ContextDetecting, &exp, 5).unwrap();
        let run = |learning: Option<LearnContexts>| {
            let mut agent = fresh.clone();
            let (mut opened, mut trusted, mut updates, mut xs) = (None, None, [0u64; 2], vec![]);
            deploy(&mut agent, schedule.clone(), 2000, &exp, 9, learning, |step, d| {
                if let Event::Created { id, .. } = d.event {
                    opened.get_or_insert((step, id));
                }
                if opened.is_some_and(|(_, id)| d.context == id && d.trusted) {
                    trusted.get_or_insert(step);
                }
                updates[d.context.min(1)] += d.updated as u64;
                xs.push(d.displacement);
            })
            .unwrap();
            (agent, opened, trusted, updates, xs)
        };
        let (agent, opened, trusted, updates, xs) = run(Some(LearnContexts::All));
        let (at, id) = opened.expect("the switch opens a context");
        assert!(at >= 600 && id == 1, "context {id} opened at {at}");
        let trusted = trusted.expect("the new context is trusted within the test");
        let min_samples = exp.detector().params().min_samples;
        assert!(trusted > at + min_samples, "trusted at {trusted}: the gate needs {min_samples} samples");
        // The copy inherits the count of the learner it was copied from (at most all of it).
        assert_eq!(agent.learner(0).updates(), updates[0]);
        assert!(updates[1] > 0 && agent.learner(1).updates() - updates[1] <= updates[0], "{updates:?}");
        assert_ne!(agent.learner(1).parameters(), agent.learner(0).parameters(), "the copy has learned on its own");
        let (again, _, _, _, xs_again) = run(Some(LearnContexts::All));
        assert_eq!(xs, xs_again, "same seed, same trajectory");
        assert_eq!(again.learner(1).parameters(), agent.learner(1).parameters(), "same seed, same weights");
        for learning in [None, Some(LearnContexts::Opened)] {
            let (still, opened, _, updates, _) = run(learning);
            assert_eq!((opened, updates), (None, [0, 0]), "{learning:?}");
            assert_eq!(still.learner(0).parameters(), fresh.learner(0).parameters());
        }
    }

    /// The interface oracle is told the training medium most of its spheres stand in: the
    /// fluid's with one sphere of three on the substrate, the substrate's with two, the
    /// substrate's on a lubricated substrate (every sphere in both). Deployed on the shore's
    /// substrate, it acts with the substrate's learner, where the oracle — told a medium it
    /// never trained in — keeps the one it has.
    #[test]
    fn the_contact_oracle_is_told_where_its_spheres_stand() {
        let mut text =
            include_str!("../../tests/data/tiny.toml").replace("[training]\n", "[training]\ncontact_oracle = true\n");
        let i = text.find("[training]").unwrap();
        text.insert_str(
            i,
            "[[media]]\nname = \"viscous\"\nkind = \"viscous\"\n\n[[media]]\nname = \"friction\"\nkind = \"friction\"\n\n\
             [[media]]\nname = \"shore\"\nkind = \"interface\"\nboundaries = [0.0]\nregions = [\"fluid\", \"substrate\"]\n\
             coefficients = [1.0, 1.0, 1.0]\n\n\
             [[media]]\nname = \"lub\"\nkind = \"mixed\"\ncontacts = [\"both\", \"both\", \"both\"]\ncoefficients = [0.3, 0.3, 0.3]\n\n",
        );
        let exp = ExperimentConfig::from_toml(&text).unwrap().check().unwrap();
        let ix = |m: &str| exp.medium_index(m).unwrap();
        let (viscous, friction, shore, lub) = (ix("viscous"), ix("friction"), ix("shore"), ix("lub"));
        let a = exp.params().arm_min();
        let chain = |x1: f64| microbot_physics::Chain::from_arms(x1, &[a, a], &exp.params()).unwrap();
        for (x1, told) in [(-3.0 * a, viscous), (-1.5 * a, viscous), (-0.5 * a, friction), (0.5 * a, friction)] {
            assert_eq!(medium_of_contacts(&exp, &chain(x1), shore), told, "first sphere at {x1}");
        }
        assert_eq!(medium_of_contacts(&exp, &chain(-9.0), lub), friction);
        assert_eq!(medium_of_contacts(&exp, &chain(-9.0), viscous), viscous);
        for (kind, acting) in [(AgentKind::OracleContact, 1), (AgentKind::Oracle, 0)] {
            let agent = Agent::new(kind.clone(), &exp, 2).unwrap();
            let mut contexts = vec![];
            let start = Start { seed: 1, at: StartAt::First(0.5) };
            drive_from(&agent, Schedule::Fixed { medium: shore }, 3, &exp, start, |_, d| contexts.push(d.context))
                .unwrap();
            assert_eq!(contexts, [acting; 3], "{kind:?}");
        }
    }

    /// A deployment follows `evaluation.probe_steps`; training's rules do not.
    #[test]
    fn a_deployment_probes_as_the_evaluation_says() {
        let exp = ExperimentConfig::from_toml("[evaluation]\nprobe_steps = 7\nsteps = 5").unwrap().check().unwrap();
        assert_eq!((exp.switching().params().probe_steps, exp.deploy_switching().params().probe_steps), (0, 7));
        let mut agent = Agent::new(AgentKind::ContextDetecting, &exp, 3).unwrap();
        assert_eq!(agent.switching().params().probe_steps, 0, "trained without a probe");
        let friction = exp.medium_index("friction").unwrap();
        deploy(&mut agent, Schedule::Fixed { medium: friction }, 5, &exp, test_start(&exp), None, |_, _| {}).unwrap();
        assert_eq!(agent.switching().params().probe_steps, 7);
    }

    /// `evaluation.probe_steps` is checked with the rules it joins: bounded, and only where a
    /// new context copies a learner.
    #[test]
    fn a_probe_is_checked() {
        let err = |t: &str| ExperimentConfig::from_toml(t).unwrap().check().unwrap_err().to_string();
        assert!(err("[evaluation]\nprobe_steps = 2000000").contains("evaluation.probe_steps"));
        let fresh = "[detection]\nnew_context_policy = \"fresh\"\n[evaluation]\nprobe_steps = 5";
        assert!(err(fresh).contains("evaluation.probe_steps"));
    }
}
