//! Each rule of the context-switching learner, on streams whose contexts are known exactly
//! (fixed Gaussian models: the detector is a classical CUSUM whose decisions are computed by
//! hand in each test), and the rules beyond MBCD on Gaussians fitted to known levels.

use context_detect::{
    Detector, DetectorParams, Event, FixedGaussian, GAUSSIAN_PRIOR_PRECISION, LinearGaussian, LinearParams,
    PartialModel,
};
use context_ppo::{ContextualPpo, NewContext, SwitchingParams, Transition, context_learner_seed};
use microbot_rl::{Ppo, PpoParams};

/// Context models: N(0, 1) and N(5, 1). A transition with y = 5 adds 12.5 nats to W_1 while
/// context 0 is current, so with h = 20 the second such transition switches, and the first one
/// is the change point.
fn two_contexts() -> Detector<FixedGaussian> {
    let a = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let b = FixedGaussian::new(1, vec![5.0], vec![1.0]).unwrap();
    // κ large: the new-context hypothesis never wins.
    let params = DetectorParams { threshold: 20.0, kappa: 100.0, density_floor: None, ..DetectorParams::mbcd() };
    Detector::with_models(params.check().unwrap(), a.clone(), vec![a, b]).unwrap()
}

fn ppo() -> PpoParams {
    PpoParams {
        actor_hidden: vec![8],
        critic_hidden: vec![8],
        minibatch_size: 4,
        epochs: 1,
        seed: 3,
        ..PpoParams::default()
    }
}

/// One step at `obs` whose reward is the action taken (so the policy with the larger mean action
/// is the better one), the detector seeing `(x, y)`; the agent learns.
fn step_rewarding_action<M: PartialModel + Clone>(
    a: &mut ContextualPpo<M>,
    obs: &[f32],
    x: &[f64],
    y: f64,
) -> context_ppo::StepOutcome {
    let acted = a.act(obs, false);
    let tr = Transition {
        acted: &acted,
        obs,
        next_obs: obs,
        reward: acted.actions[0],
        terminated: false,
        truncated: false,
        reset_obs: obs,
    };
    a.observe(tr, x, &[y], true).unwrap()
}

/// A Gaussian of one target whose mean's prior is flat enough for any level, fitted on `n`
/// points around `level` (spread 0.05; `n = 0`: unfitted, the prototype of new contexts).
fn fitted(level: f64, n: usize) -> LinearGaussian {
    let prior = LinearParams { prior_precision: GAUSSIAN_PRIOR_PRECISION, ..LinearParams::default() };
    let mut m = LinearGaussian::gaussian(1, prior.check().unwrap()).unwrap();
    for k in 0..n {
        m.observe(&[], &[level + 0.05 * ((k % 17) as f64 - 8.0) / 8.0]);
    }
    m
}

fn agent(
    det: Option<Detector<FixedGaussian>>,
    update_every: usize,
    new_context: NewContext,
) -> ContextualPpo<FixedGaussian> {
    let params =
        SwitchingParams { update_every, drop_after_change: true, new_context, probe_steps: 0, probe_untrusted: false };
    ContextualPpo::new(ppo().check().unwrap(), 1, 1, det, params.check().unwrap(), 42).unwrap()
}

/// Feed one transition whose detector target is `y`; returns the outcome.
fn step(agent: &mut ContextualPpo<FixedGaussian>, t: usize, y: f64) -> context_ppo::StepOutcome {
    let obs = [t as f32 / 100.0];
    let next = [(t + 1) as f32 / 100.0];
    let acted = agent.act(&obs, false);
    let tr = Transition {
        acted: &acted,
        obs: &obs,
        next_obs: &next,
        reward: y as f32,
        terminated: false,
        truncated: false,
        reset_obs: &next,
    };
    agent.observe(tr, &[0.0], &[y], true).unwrap()
}

/// Routing: every transition goes to the rollout of the context that was active when it was
/// taken; after the switch, to the new context's.
#[test]
fn transitions_are_routed_to_the_active_context() {
    let mut a = agent(Some(two_contexts()), 1000, NewContext::Copy);
    for t in 0..10 {
        assert_eq!(step(&mut a, t, 0.0).context, 0);
    }
    assert_eq!((a.rollout(0).len(), a.rollout(1).len()), (10, 0));
    step(&mut a, 10, 5.0);
    let o = step(&mut a, 11, 5.0);
    assert_eq!(o.event, Event::Switched { from: 0, to: 1, change_at: 10 });
    for t in 12..20 {
        assert_eq!(step(&mut a, t, 5.0).context, 1);
    }
    assert_eq!(a.rollout(1).len(), 8);
}

/// Cut at the change point: the old rollout keeps exactly the transitions before the
/// detector's estimate (10 of the 11 it received), closed with a bootstrap; the trigger is in
/// neither rollout, so 2 transitions are dropped in all.
#[test]
fn the_old_rollout_is_cut_at_the_change_point_and_the_trigger_dropped() {
    let mut a = agent(Some(two_contexts()), 1000, NewContext::Copy);
    for t in 0..10 {
        step(&mut a, t, 0.0);
    }
    assert_eq!(step(&mut a, 10, 5.0).event, Event::Stay);
    assert_eq!(a.rollout(0).len(), 11, "the first transition of the new world is stored, not yet known");
    let o = step(&mut a, 11, 5.0);
    assert_eq!(o.dropped, 2);
    assert_eq!(a.rollout(0).len(), 10);
    assert!(a.rollout(0).is_closed(), "the kept part ends a segment with V(s_τ̂)");
    assert_eq!(a.rollout(1).len(), 0, "the trigger was taken by the old policy");
}

/// Without `drop_after_change` the old rollout keeps everything it received, still closed.
#[test]
fn dropping_is_optional() {
    let params = SwitchingParams {
        update_every: 1000,
        drop_after_change: false,
        new_context: NewContext::Copy,
        probe_steps: 0,
        probe_untrusted: false,
    };
    let mut a =
        ContextualPpo::new(ppo().check().unwrap(), 1, 1, Some(two_contexts()), params.check().unwrap(), 42).unwrap();
    for t in 0..10 {
        step(&mut a, t, 0.0);
    }
    step(&mut a, 10, 5.0);
    let o = step(&mut a, 11, 5.0);
    assert_eq!((o.dropped, a.rollout(0).len()), (1, 11));
    assert!(a.rollout(0).is_closed());
}

/// One known context N(0, 1); y = 10 adds −κ²/2 + y²/2 = 48 nats to W_new (κ = 2), so the first
/// such transition creates context 1.
fn one_context() -> Detector<FixedGaussian> {
    let a = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let params = DetectorParams { threshold: 20.0, density_floor: None, ..DetectorParams::mbcd() };
    Detector::new(params.check().unwrap(), a).unwrap()
}

/// A created context's learner is a copy of the current one — same weights and optimiser — with
/// its own sampling stream.
#[test]
fn a_new_context_starts_as_a_copy_with_its_own_stream() {
    let mut a = agent(Some(one_context()), 8, NewContext::Copy);
    for t in 0..12 {
        step(&mut a, t, 0.0); // one update of context 0 at 8 transitions
    }
    assert_eq!(a.learner(0).updates(), 1);
    let o = step(&mut a, 12, 10.0);
    assert!(matches!(o.event, Event::Created { from: 0, id: 1, .. }), "{o:?}");
    assert_eq!(a.n_contexts(), 2);
    assert_eq!(a.learner(1).parameters(), a.learner(0).parameters());
    assert_eq!(a.learner(1).updates(), 1, "the optimiser state is copied too");
    let (mut l0, mut l1) = (a.learner(0).clone(), a.learner(1).clone());
    assert_ne!(l0.act(&[0.5], 1, false).actions, l1.act(&[0.5], 1, false).actions, "independent sampling");
}

/// With `fresh`, a created context's learner is a new initialisation, seeded from the agent's
/// seed and the context id.
#[test]
fn a_fresh_context_is_a_new_learner() {
    let mut a = agent(Some(one_context()), 1000, NewContext::Fresh);
    for t in 0..5 {
        step(&mut a, t, 0.0);
    }
    step(&mut a, 5, 10.0);
    let expected = Ppo::new(PpoParams { seed: context_learner_seed(42, 1), ..ppo() }.check().unwrap(), 1, 1).unwrap();
    assert_eq!(a.learner(1).parameters(), expected.parameters());
    assert_ne!(a.learner(1).parameters(), a.learner(0).parameters());
}

/// A recurring context resumes its own learner and rollout: after A, B, A the first context's
/// rollout continues from what it kept before the switch, and its learner was not touched while
/// B was active.
#[test]
fn a_recurring_context_resumes_its_learner() {
    let mut a = agent(Some(two_contexts()), 1000, NewContext::Copy);
    for t in 0..10 {
        step(&mut a, t, 0.0);
    }
    step(&mut a, 10, 5.0);
    step(&mut a, 11, 5.0); // switch to 1
    let before = a.learner(0).parameters().to_vec();
    for t in 12..20 {
        step(&mut a, t, 5.0);
    }
    step(&mut a, 20, 0.0);
    let o = step(&mut a, 21, 0.0);
    assert!(matches!(o.event, Event::Switched { from: 1, to: 0, change_at: 20 }), "{o:?}");
    assert_eq!(a.current(), 0);
    assert_eq!(a.learner(0).parameters(), before.as_slice());
    assert_eq!(a.rollout(0).len(), 10);
    step(&mut a, 22, 0.0);
    assert_eq!(a.rollout(0).len(), 11, "context 0's rollout continues");
}

/// A learner updates when its rollout holds `update_every` transitions, then starts a new
/// rollout; without a detector everything is context 0.
#[test]
fn a_learner_updates_when_its_rollout_is_full() {
    let mut a = agent(None, 8, NewContext::Copy);
    let mut updates = vec![];
    for t in 0..20 {
        let o = step(&mut a, t, 1.0);
        assert_eq!((o.context, o.event), (0, Event::Stay));
        if o.update.is_some() {
            updates.push(t);
        }
    }
    assert_eq!(updates, vec![7, 15]);
    assert_eq!((a.learner(0).updates(), a.rollout(0).len()), (2, 4));
}

/// Saved parts rebuild an agent only when the detector and the learners agree.
#[test]
fn from_parts_checks_the_contexts() {
    let params = SwitchingParams::default().check().unwrap();
    let l = Ppo::new(ppo().check().unwrap(), 1, 1).unwrap();
    let err = ContextualPpo::from_parts(vec![l.clone()], Some(two_contexts()), params, 0).unwrap_err();
    assert!(err.to_string().contains("2 contexts"), "{err}");
    assert_eq!(ContextualPpo::from_parts(vec![l.clone(), l], Some(two_contexts()), params, 0).unwrap().n_contexts(), 2);
}

/// The oracle: told its context, it routes each transition to the announced context's rollout
/// (rule 1) and resumes it when the context recurs (rule 5); a switch closes the old context's
/// open segment with its own `V(s)` at the state the next action is taken in, drops nothing,
/// and leaves the old learner untouched. Its learners start as a detector's new contexts do:
/// fresh ones all at once, copies at the first announcement (of the learner acting then). An
/// agent with a detector cannot be told.
#[test]
fn an_announced_context_routes_with_zero_delay() {
    let params = SwitchingParams {
        update_every: 1000,
        drop_after_change: true,
        new_context: NewContext::Fresh,
        probe_steps: 0,
        probe_untrusted: false,
    };
    let mut a: ContextualPpo<FixedGaussian> =
        ContextualPpo::announced(ppo().check().unwrap(), 1, 1, 2, params.check().unwrap(), 42).unwrap();
    assert_eq!(a.learner(1).parameters().len(), a.learner(0).parameters().len());
    assert_ne!(a.learner(1).parameters(), a.learner(0).parameters(), "learner 1 has its own initial weights");
    let copy = SwitchingParams { new_context: NewContext::Copy, ..params };
    let mut c: ContextualPpo<FixedGaussian> =
        ContextualPpo::announced(ppo().check().unwrap(), 1, 1, 2, copy.check().unwrap(), 42).unwrap();
    assert_eq!(c.n_contexts(), 1, "a copy is made when its context first comes");
    assert_eq!(c.learner(0).parameters(), a.learner(0).parameters(), "the first learner is the same");
    for t in 0..6 {
        step(&mut c, t, 0.0);
    }
    c.announce(1, &[0.06], true).unwrap();
    assert_eq!((c.n_contexts(), c.current()), (2, 1));
    assert_eq!(c.learner(1).parameters(), c.learner(0).parameters(), "a copy of the acting learner");
    assert!(c.announce(2, &[0.06], true).is_err(), "only the contexts it was made for");
    for t in 0..6 {
        assert_eq!(step(&mut a, t, 0.0).context, 0);
    }
    assert!(!a.rollout(0).is_closed(), "the segment is open before the switch");
    let before = a.learner(0).parameters().to_vec();
    a.announce(1, &[0.06], true).unwrap();
    assert!(a.rollout(0).is_closed(), "the switch closes context 0's segment");
    for t in 6..10 {
        let o = step(&mut a, t, 5.0);
        assert_eq!((o.context, o.event, o.dropped), (1, Event::Stay, 0));
    }
    assert_eq!((a.rollout(0).len(), a.rollout(1).len()), (6, 4), "nothing dropped, nothing misrouted");
    a.announce(0, &[0.10], true).unwrap();
    step(&mut a, 10, 0.0);
    assert_eq!(a.rollout(0).len(), 7, "context 0's rollout continues");
    assert_eq!(a.learner(0).parameters(), before.as_slice());
    let with_detector = &mut agent(Some(two_contexts()), 8, NewContext::Copy);
    assert!(with_detector.announce(1, &[0.0], true).is_err());
}

/// The probe (`probe_steps`): a context created while two exist starts as a copy of the known
/// policy that earns most in its first steps — each tried in turn for `probe_steps` steps with
/// its mean action — not of the one acting when the world changed; the probe's steps train no
/// learner (counted as dropped); then the new context acts and learns. With one known context
/// there is nothing to choose and no probe.
#[test]
fn a_probe_starts_a_new_context_as_the_best_known_policy() {
    // N(0, 1) and N(5, 1); y = 20 adds −κ²/2 + y²/2 = 198 nats to W_new, more than to W_1.
    let a_model = FixedGaussian::new(1, vec![0.0], vec![1.0]).unwrap();
    let b_model = FixedGaussian::new(1, vec![5.0], vec![1.0]).unwrap();
    let det = DetectorParams { threshold: 20.0, density_floor: None, ..DetectorParams::mbcd() };
    let det = Detector::with_models(det.check().unwrap(), a_model.clone(), vec![a_model, b_model]).unwrap();
    let params = SwitchingParams { update_every: 1000, probe_steps: 3, ..SwitchingParams::default() };
    let mut a = ContextualPpo::new(ppo().check().unwrap(), 1, 1, Some(det), params.check().unwrap(), 42).unwrap();
    let obs = [0.5f32];
    // The reward of a step is the action taken: the known policy with the larger mean action
    // at `obs` is the one that works here.
    let mean = |a: &ContextualPpo<FixedGaussian>, k: usize| a.learner(k).clone().act(&obs, 1, true).actions[0];
    let (m0, m1) = (mean(&a, 0), mean(&a, 1));
    assert_ne!(m0, m1);
    let best = if m1 > m0 { 1 } else { 0 };
    let feed = |a: &mut ContextualPpo<FixedGaussian>, y: f64| step_rewarding_action(a, &obs, &[0.0], y);
    for _ in 0..3 {
        feed(&mut a, 0.0);
    }
    let o = feed(&mut a, 20.0);
    assert!(matches!(o.event, Event::Created { id: 2, .. }), "{o:?}");
    for k in 0..2 {
        for _ in 0..3 {
            assert_eq!(a.probing(), Some(k));
            let o = feed(&mut a, 0.0);
            assert_eq!((o.context, o.dropped, o.update.is_none()), (k, 1, true));
            assert_eq!(a.rollout(k).len(), if k == 0 { 3 } else { 0 }, "a probe step trains no learner");
        }
    }
    assert_eq!(a.probing(), None);
    assert_eq!(a.learner(2).parameters(), a.learner(best).parameters(), "a copy of the better policy");
    let o = feed(&mut a, 0.0);
    assert_eq!((o.context, o.dropped, a.rollout(2).len()), (2, 0, 1), "then the new context acts and learns");

    // One known context: the created context copies it at once.
    let params = SwitchingParams { update_every: 1000, probe_steps: 3, ..SwitchingParams::default() };
    let mut one =
        ContextualPpo::new(ppo().check().unwrap(), 1, 1, Some(one_context()), params.check().unwrap(), 42).unwrap();
    feed(&mut one, 0.0);
    let o = feed(&mut one, 10.0);
    assert!(matches!(o.event, Event::Created { id: 1, .. }), "{o:?}");
    assert_eq!(one.probing(), None);
    assert_eq!(one.learner(1).parameters(), one.learner(0).parameters());
}

/// The adaptive rules on an environment that is not a robot ([`ContextualPpo::train_on`] on a
/// `VecEnv`): the environment passes through a regime no context knows (a transient) into the
/// second known one. The reward is the action, so the policy with the larger mean action is
/// the one that works. With MBCD's rules the transient opens a context, a copy of the acting
/// policy, which then holds the agent until its model has `min_samples` samples, though the world
/// is the second context's after 300 steps. With the probe and `recognise_while_untrusted` the
/// opened context starts as the better known policy, and the detector hands back to the known
/// context within a few tens of steps of its return.
#[test]
fn adaptive_rules_on_any_vec_env() {
    use microbot_rl::{StepBatch, VecEnv};
    /// Observation: the regime's signature (0, then 20 from step 100, 5 from step 300, 20 again
    /// from 450 and 5 from 650) with a little noise; reward: the action.
    struct Regimes {
        t: u64,
    }
    impl Regimes {
        fn signature(&self) -> f32 {
            let level = match self.t {
                0..100 => 0.0,
                100..300 | 450..650 => 20.0,
                _ => 5.0,
            };
            level + 0.05 * (((self.t * 7919) % 17) as f32 - 8.0) / 8.0
        }
    }
    impl VecEnv for Regimes {
        fn num_envs(&self) -> usize {
            1
        }
        fn obs_dim(&self) -> usize {
            1
        }
        fn act_dim(&self) -> usize {
            1
        }
        fn reset(&mut self, obs: &mut [f32]) {
            obs[0] = self.signature();
        }
        fn step(&mut self, a: &[f32], out: &mut StepBatch) {
            self.t += 1;
            out.rewards[0] = a[0];
            out.terminated[0] = false;
            out.truncated[0] = false;
            out.obs[0] = self.signature();
        }
    }
    let proto = fitted(0.0, 0);
    let run = |adaptive: bool| {
        // Two known contexts, each model fitted on 2000 points of its level (0 and 5, sd 0.05).
        let det = DetectorParams {
            threshold: 20.0,
            min_samples: 1000,
            sigma_max: f64::INFINITY,
            recognise_while_untrusted: adaptive,
            reuse_untrusted: adaptive,
            ..DetectorParams::mbcd()
        };
        let det =
            Detector::with_models(det.check().unwrap(), proto.clone(), vec![fitted(0.0, 2000), fitted(5.0, 2000)])
                .unwrap();
        // No update in the 600 steps: the learners' weights show which policy was copied.
        let params = SwitchingParams {
            update_every: 10_000,
            probe_steps: if adaptive { 50 } else { 0 },
            probe_untrusted: adaptive,
            ..SwitchingParams::default()
        };
        // Context 1's policy is the one with the larger mean action in the transient: the
        // better one there, and not the one acting when it comes.
        let mut learners = vec![
            Ppo::new(ppo().check().unwrap(), 1, 1).unwrap(),
            Ppo::new(PpoParams { seed: 4, ..ppo() }.check().unwrap(), 1, 1).unwrap(),
        ];
        let mean = |l: &Ppo| l.clone().act(&[20.0], 1, true).actions[0];
        if mean(&learners[0]) > mean(&learners[1]) {
            learners.swap(0, 1);
        }
        let mut agent = ContextualPpo::from_parts(learners, Some(det), params.check().unwrap(), 42).unwrap();
        let best = if mean(agent.learner(1)) > mean(agent.learner(0)) { 1 } else { 0 };
        let mut env = Regimes { t: 0 };
        let features = |_: &[f32], _: &[f32], next: &[f32], _: f32, _: &mut [f64], y: &mut [f64]| y[0] = next[0] as f64;
        let log = agent.train_on(&mut env, 440, features).unwrap();
        (agent, log, best, env)
    };
    let (mbcd, mbcd_log, _, _) = run(false);
    let (mut adaptive, log, best, mut env) = run(true);
    // Both open context 2 a few steps into the transient.
    for l in [&mbcd_log, &log] {
        assert!(matches!(l.events[0], (t, Event::Created { id: 2, .. }) if (99..110).contains(&t)), "{:?}", l.events);
    }
    // MBCD: the opened context holds the agent to step 440 (its model has < 1000 samples).
    assert_eq!(mbcd_log.events.len(), 1, "{:?}", mbcd_log.events);
    assert_eq!(mbcd.n_contexts(), 3);
    assert_eq!(mbcd.current(), 2);
    // Adaptive: the probe ran (2 × 50 steps) and chose the better policy at the transient; then
    // the known context 1 took over within 30 steps of its return at step 300.
    let (t, e) = log.events[1];
    assert!(matches!(e, Event::Switched { from: 2, to: 1, .. }), "{e:?}");
    assert!((299..330).contains(&t), "handed back at {t}");
    assert_eq!(adaptive.current(), 1);
    // The opened context is a copy of the better known policy at the transient; MBCD's, of the
    // acting one (context 0).
    assert_eq!(adaptive.learner(2).parameters(), adaptive.learner(best).parameters());
    assert_eq!(mbcd.learner(2).parameters(), mbcd.learner(0).parameters());
    assert_eq!(best, 1);
    // The transient again (from step 450): the young context 2 takes the alarm (no fourth
    // context), with the policy its probe chose (a context is probed once), and at the return
    // to level 5 the known context takes over again.
    let features = |_: &[f32], _: &[f32], next: &[f32], _: f32, _: &mut [f64], y: &mut [f64]| y[0] = next[0] as f64;
    let more = adaptive.train_on(&mut env, 140, features).unwrap();
    let (t, e) = more.events[0];
    assert!(matches!(e, Event::Switched { from: 1, to: 2, .. }), "{e:?}");
    assert!((449..470).contains(&(440 + t)), "re-selected at {}", 440 + t);
    assert_eq!(adaptive.probing(), None, "probed at its creation already");
    let rest = adaptive.train_on(&mut env, 260, features).unwrap();
    assert!(matches!(rest.events.last(), Some((_, Event::Switched { from: 2, to: 1, .. }))), "{:?}", rest.events);
    assert_eq!((adaptive.n_contexts(), adaptive.current()), (3, 1));
}

/// `probe_untrusted`: a switch to a known context whose model is untrusted, and that no probe
/// has chosen a policy for, starts a probe with every context a candidate, its own included;
/// a probe runs to its end whatever the detector does meanwhile.
#[test]
fn an_untrusted_context_is_probed_once_when_it_is_switched_to() {
    let proto = fitted(0.0, 0);
    // Context 0 trusted at level 0, context 1 young (20 samples) at level 5.
    let det = DetectorParams {
        threshold: 20.0,
        min_samples: 1000,
        sigma_max: f64::INFINITY,
        recognise_while_untrusted: true,
        ..DetectorParams::mbcd()
    };
    let det =
        Detector::with_models(det.check().unwrap(), proto.clone(), vec![fitted(0.0, 2000), fitted(5.0, 20)]).unwrap();
    let params =
        SwitchingParams { update_every: 10_000, probe_steps: 4, probe_untrusted: true, ..SwitchingParams::default() };
    let learners = vec![
        Ppo::new(ppo().check().unwrap(), 1, 1).unwrap(),
        Ppo::new(PpoParams { seed: 4, ..ppo() }.check().unwrap(), 1, 1).unwrap(),
    ];
    let mut a = ContextualPpo::from_parts(learners, Some(det), params.check().unwrap(), 42).unwrap();
    let obs = [0.5f32];
    let feed = |a: &mut ContextualPpo<LinearGaussian>, y: f64| step_rewarding_action(a, &obs, &[], y);
    let mut t = 0;
    while !matches!(feed(&mut a, 5.0).event, Event::Switched { to: 1, .. }) {
        t += 1;
        assert!(t < 20, "no switch to the young context");
    }
    assert_eq!(a.probing(), Some(0), "the probe starts with context 0's policy");
    for k in [0, 0, 0, 0, 1, 1, 1, 1] {
        assert_eq!(a.probing(), Some(k));
        feed(&mut a, 5.0);
    }
    assert_eq!(a.probing(), None);
    // Back to context 0 and to the young context again: no second probe.
    let until = |a: &mut ContextualPpo<LinearGaussian>, y: f64, to: usize| {
        for _ in 0..200 {
            if matches!(feed(a, y).event, Event::Switched { to: k, .. } if k == to) {
                return;
            }
        }
        panic!("no switch to context {to}");
    };
    until(&mut a, 0.0, 0);
    until(&mut a, 5.0, 1);
    assert_eq!(a.probing(), None, "a context is probed once");
}
