//! Each rule of the context-switching learner, on streams whose contexts are known exactly
//! (fixed Gaussian models: the detector is a classical CUSUM whose decisions are computed by
//! hand in each test).

use context_detect::{Detector, DetectorParams, Event, FixedGaussian};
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

fn agent(
    det: Option<Detector<FixedGaussian>>,
    update_every: usize,
    new_context: NewContext,
) -> ContextualPpo<FixedGaussian> {
    let params = SwitchingParams { update_every, drop_after_change: true, new_context, probe_steps: 0 };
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
    let params =
        SwitchingParams { update_every: 1000, drop_after_change: false, new_context: NewContext::Copy, probe_steps: 0 };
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
    let params =
        SwitchingParams { update_every: 1000, drop_after_change: true, new_context: NewContext::Fresh, probe_steps: 0 };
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
    let feed = |a: &mut ContextualPpo<FixedGaussian>, y: f64| {
        let acted = a.act(&obs, false);
        let tr = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &obs,
            reward: acted.actions[0],
            terminated: false,
            truncated: false,
            reset_obs: &obs,
        };
        a.observe(tr, &[0.0], &[y], true).unwrap()
    };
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
