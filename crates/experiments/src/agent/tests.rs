//! The agents' unit tests: kinds, rules, memory, saving and loading.

use super::*;
use crate::config::ExperimentConfig;
use crate::jobs::Job;

fn exp() -> Experiment {
    ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap().check().unwrap()
}

/// A kind that leaves an adaptive rule out follows the rules without it: no probe, or every
/// context learning at deployment as the test says; the others keep `adaptive`'s.
#[test]
fn a_left_out_rule_is_off_in_the_agent() {
    let tiny = include_str!("../../tests/data/tiny.toml");
    let text = format!("{tiny}\n[detection.adaptive]\nleave_one_out = true\n");
    let exp = ExperimentConfig::from_toml(&text).unwrap().check().unwrap();
    let probe = |k: AgentKind| Agent::deploy_switching_of(&k, &exp).params().probe_steps;
    assert_eq!((probe(AgentKind::Adaptive), probe(AgentKind::AdaptiveNoProbe)), (200, 0));
    assert_eq!(probe(AgentKind::AdaptiveNoLearnOpened), 200);
    let learns = |k: AgentKind| Agent::learns_opened_only(&k, &exp);
    assert!(learns(AgentKind::Adaptive) && learns(AgentKind::AdaptiveNoProbe));
    assert!(!learns(AgentKind::AdaptiveNoLearnOpened) && !learns(AgentKind::ContextDetecting));
    let recognises =
        |k: AgentKind| Agent::detector_params(&k, &exp).unwrap().map(|d| d.params().recognise_while_untrusted);
    assert_eq!(recognises(AgentKind::AdaptiveNoRecognise), Some(false));
    assert_eq!(recognises(AgentKind::AdaptiveNoReuse), Some(true));
    assert_eq!(recognises(AgentKind::Single), None);
}

/// Only the detecting agent has a detector; a saved agent loads back acting and detecting as
/// before (a deterministic action is the same bits; the detector's verdicts on the same
/// transitions are the same); a folder without a learner is named.
#[test]
fn an_agent_saves_and_loads_exactly() {
    let exp = exp();
    assert!(Agent::new(AgentKind::Specialist("viscous".into()), &exp, 3).unwrap().detector().is_none());
    let mut a = Agent::new(AgentKind::ContextDetecting, &exp, 3).unwrap();
    let dir = std::env::temp_dir().join(format!("microbot-agent-unit-{}", std::process::id()));
    a.save(&dir).unwrap();
    let mut b = Agent::load(&Job::main(AgentKind::ContextDetecting, 0), &exp, &dir).unwrap();
    for k in 0..40 {
        let obs = [0.6 + 0.01 * k as f32, 0.9 - 0.005 * k as f32];
        let (x, y) = (a.act(&obs, true), b.act(&obs, true));
        assert_eq!(x.actions, y.actions);
        let acted = x;
        let tr = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &obs,
            reward: 0.01,
            terminated: false,
            truncated: false,
            reset_obs: &obs,
        };
        let model_x = [obs[0] as f64, obs[1] as f64, 0.1, -0.1];
        let (oa, ob) =
            (a.observe(tr, (&model_x, 0.01), false).unwrap(), b.observe(tr, (&model_x, 0.01), false).unwrap());
        assert_eq!((oa.context, oa.event), (ob.context, ob.event));
    }
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let err = Agent::load(&Job::main(AgentKind::ContextDetecting, 0), &exp, &empty).unwrap_err().to_string();
    assert!(err.contains("ctx0.json"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// `history` reads its arm lengths and a window of its last steps: a step it observes is
/// the newest entry of the window, scaled (rates by `rate_max`, the reward by
/// `rate_max · dt`); an episode's end empties the window, so the next episode's first input
/// is the lengths and zeros. Saved, it loads back only into a configuration with its window.
#[test]
fn history_remembers_its_last_steps_within_an_episode() {
    let exp = exp();
    let mut h = Agent::new(AgentKind::History, &exp, 3).unwrap();
    let k = exp.history_steps();
    assert_eq!(h.learner(0).obs_dim(), 2 + k * 5);
    let obs = [0.8f32, 0.9];
    let acted = h.act(&obs, true);
    assert_eq!(&h.inputs[0][2..], vec![0.0; k * 5].as_slice(), "no past yet");
    let next = [0.81f32, 0.89];
    let tr = |truncated| Transition {
        acted: &acted,
        obs: &obs,
        next_obs: &next,
        reward: 0.004,
        terminated: false,
        truncated,
        reset_obs: &next,
    };
    let x = [0.8, 0.9, 0.1, -0.1];
    h.observe(tr(false), (&x, 0.004), true).unwrap();
    h.act(&next, true);
    let p = exp.params();
    let (rate, reward) = ((0.1 / p.rate_max()) as f32, (0.004 * (1.0 / (p.rate_max() * p.dt()))) as f32);
    assert_eq!(&h.inputs[0][..7], &[0.81, 0.89, 0.8, 0.9, rate, -rate, reward]);
    assert!(h.inputs[0][7..].iter().all(|&v| v == 0.0), "one step remembered");
    h.observe(tr(true), (&x, 0.004), true).unwrap();
    assert_eq!(&h.inputs[1][7..12], &h.inputs[1][2..7], "after the step: two steps remembered");
    h.act(&next, true);
    assert!(h.inputs[0][2..].iter().all(|&v| v == 0.0), "a new episode starts with an empty window");
    let dir = std::env::temp_dir().join(format!("microbot-history-unit-{}", std::process::id()));
    h.save(&dir).unwrap();
    let job = Job::main(AgentKind::History, 0);
    assert_eq!(Agent::load(&job, &exp, &dir).unwrap().learner(0).parameters(), h.learner(0).parameters());
    let mut shorter = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
    shorter.training.history_steps = 2;
    let err = Agent::load(&job, &shorter.check().unwrap(), &dir).unwrap_err().to_string();
    assert!(err.contains("reads 22 inputs") && err.contains("reads 12"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

/// `recurrent` exists only with `[training.recurrent]`: one GRU learner, no detector, one
/// context; the same arm lengths twice in an episode get different actions (it remembers)
/// and the first step of the next episode the first one's again (it forgot); it updates
/// every `update_every` transitions; saved, it loads back acting the same; its many-robot
/// mean action is its own deterministic action.
#[test]
fn recurrent_is_one_gru_policy_that_remembers_within_an_episode() {
    let plain = exp();
    assert!(!AgentKind::all(&plain).contains(&AgentKind::Recurrent));
    let err = Agent::new(AgentKind::Recurrent, &plain, 3).unwrap_err().to_string();
    assert!(err.contains("training.recurrent"), "{err}");
    let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
    cfg.training.recurrent = Some(crate::config::RecurrentConfig {
        gru_hidden: 8,
        bptt_len: 5,
        shared_torso: false,
        reward_scale_horizon: None,
    });
    let exp = cfg.check().unwrap();
    assert_eq!(AgentKind::all(&exp).last(), Some(&AgentKind::Recurrent));
    let mut a = Agent::new(AgentKind::Recurrent, &exp, 3).unwrap();
    assert!(a.detector().is_none() && a.n_contexts() == 1);
    assert_eq!(a.recurrent_learner().unwrap().obs_dim(), 2 + 5, "the arm lengths and the last step");
    let obs = [0.8f32, 0.9];
    let x = [0.8, 0.9, 0.1, -0.1];
    let step = |a: &mut Agent, truncated: bool, learn: bool| {
        let acted = a.act(&obs, true);
        let tr = Transition {
            acted: &acted,
            obs: &obs,
            next_obs: &obs,
            reward: 0.01,
            terminated: false,
            truncated,
            reset_obs: &obs,
        };
        let out = a.observe(tr, (&x, 0.01), learn).unwrap();
        (acted.actions, out.update.is_some())
    };
    let (first, _) = step(&mut a, false, false);
    let (second, _) = step(&mut a, true, false);
    let (third, _) = step(&mut a, false, false);
    assert_ne!(first, second, "the same arm lengths, another memory");
    assert_eq!(first, third, "a new episode starts from an empty memory");
    let mut memory = a.memory(1);
    assert_eq!(a.mean_actions(0, &obs, 1, memory.as_mut(), &mut vec![]), first);
    a.forget_past();
    let updates: usize = (0..200).map(|k| usize::from(step(&mut a, k % 20 == 19, true).1)).sum();
    assert_eq!((updates, a.updates(0)), (1, 1), "one update per 200 transitions");
    let dir = std::env::temp_dir().join(format!("microbot-recurrent-unit-{}", std::process::id()));
    a.save(&dir).unwrap();
    let mut b = Agent::load(&Job::main(AgentKind::Recurrent, 0), &exp, &dir).unwrap();
    a.forget_past();
    assert_eq!(step(&mut a, false, false).0, step(&mut b, false, false).0);
    let _ = std::fs::remove_dir_all(dir);
}

/// `training.reward_scale_horizon` gives the memory kinds, and only them, a running reward
/// scale; without it none has one; `[training.recurrent]` may give the recurrent kind its own.
#[test]
fn only_the_memory_kinds_scale_their_rewards() {
    let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
    cfg.training.recurrent = Some(crate::config::RecurrentConfig::default());
    let plain = cfg.check().unwrap();
    cfg.training.reward_scale_horizon = Some(500);
    let exp = cfg.check().unwrap();
    for kind in AgentKind::all(&exp) {
        let memory = kind.recipe().memory || kind.recipe().recurrent;
        assert_eq!(Agent::reward_scale_of(&kind, &exp).is_some(), memory, "{}", kind.name());
        assert!(Agent::reward_scale_of(&kind, &plain).is_none());
    }
    // `[training.recurrent]`'s own horizon is the recurrent kind's; history keeps training's.
    cfg.training.reward_scale_horizon = Some(3000);
    cfg.training.recurrent.as_mut().unwrap().reward_scale_horizon = Some(1000);
    let own = cfg.check().unwrap();
    assert_eq!(Agent::reward_scale_of(&AgentKind::Recurrent, &own), Some(RewardScale::new(1000)));
    assert_eq!(Agent::reward_scale_of(&AgentKind::History, &own), Some(RewardScale::new(3000)));
    cfg.training.recurrent.as_mut().unwrap().reward_scale_horizon = Some(0);
    let err = cfg.check().unwrap_err().to_string();
    assert!(err.contains("training.recurrent.reward_scale_horizon"), "{err}");
    cfg.training.recurrent.as_mut().unwrap().reward_scale_horizon = None;
    cfg.training.reward_scale_horizon = Some(0);
    assert!(cfg.check().unwrap_err().to_string().contains("training.reward_scale_horizon"));
}

/// The oracle's second learner is made when its medium first comes, as a copy of the
/// acting one; `oracle_fresh` has both from the start, and its first is the oracle's.
#[test]
fn the_oracle_copies_where_oracle_fresh_starts_apart() {
    let exp = exp();
    let friction = exp.medium_index("friction").unwrap();
    let mut copy = Agent::new(AgentKind::Oracle, &exp, 5).unwrap();
    let fresh = Agent::new(AgentKind::OracleFresh, &exp, 5).unwrap();
    assert_eq!((copy.n_contexts(), fresh.n_contexts()), (1, 2));
    assert_eq!(copy.learner(0).parameters(), fresh.learner(0).parameters());
    copy.tell(friction, &[0.8, 0.9], true).unwrap();
    assert_eq!(copy.learner(1).parameters(), copy.learner(0).parameters());
    assert_ne!(fresh.learner(1).parameters(), fresh.learner(0).parameters());
    let job = |kind| Job::main(kind, 1);
    assert_eq!(job(AgentKind::OracleFresh).seed(&exp), job(AgentKind::Oracle).seed(&exp), "paired");
}
/// `adaptive` exists only with `[detection.adaptive]`; it starts as the detecting agent of
/// the same seed (the same learner, the same partial model), its detector recognising known
/// contexts while untrusted and its switching rules probing; the table does not move the
/// other kinds' training keys, only its own.
#[test]
fn adaptive_is_the_detecting_agent_with_its_own_rules() {
    let plain = exp();
    assert!(!AgentKind::all(&plain).contains(&AgentKind::Adaptive));
    assert!(Agent::new(AgentKind::Adaptive, &plain, 3).unwrap_err().to_string().contains("detection.adaptive"));
    let mut cfg = ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap();
    cfg.detection.adaptive = Some(crate::config::AdaptiveConfig::default());
    let exp = cfg.check().unwrap();
    assert_eq!(AgentKind::all(&exp).last(), Some(&AgentKind::Adaptive));
    let (cd, adaptive) =
        (Agent::new(AgentKind::ContextDetecting, &exp, 3).unwrap(), Agent::new(AgentKind::Adaptive, &exp, 3).unwrap());
    assert_eq!(cd.learner(0).parameters(), adaptive.learner(0).parameters());
    let (dc, da) = (cd.detector().unwrap(), adaptive.detector().unwrap());
    assert!(!dc.params().recognise_while_untrusted && da.params().recognise_while_untrusted);
    assert_eq!(adaptive.switching().params().probe_steps, 200);
    assert_eq!(cd.switching().params().probe_steps, 0);
    let job = |kind| Job::main(kind, 1);
    assert_eq!(job(AgentKind::Adaptive).seed(&exp), job(AgentKind::ContextDetecting).seed(&exp), "paired");
    for kind in [AgentKind::ContextDetecting, AgentKind::Single] {
        assert_eq!(job(kind.clone()).training_key(&exp).unwrap(), job(kind).training_key(&plain).unwrap());
    }
    let mut other = cfg.clone();
    other.detection.adaptive = Some(crate::config::AdaptiveConfig { probe_steps: 50, ..Default::default() });
    let other = other.check().unwrap();
    assert_ne!(
        job(AgentKind::Adaptive).training_key(&exp).unwrap(),
        job(AgentKind::Adaptive).training_key(&other).unwrap()
    );
    let dir = std::env::temp_dir().join(format!("microbot-adaptive-unit-{}", std::process::id()));
    adaptive.save(&dir).unwrap();
    let back = Agent::load(&job(AgentKind::Adaptive), &exp, &dir).unwrap();
    assert!(back.detector().unwrap().params().recognise_while_untrusted);
    assert_eq!(back.switching().params().probe_steps, 200);
    let _ = std::fs::remove_dir_all(dir);
}

/// `oracle_contact` exists only with `training.contact_oracle`, moves no other kind's training
/// key, and trains as the oracle of the same seed does — to the same bits (in the uniform
/// training media the two are told the same).
#[test]
fn the_contact_oracle_trains_as_the_oracle() {
    let plain = exp();
    assert!(!AgentKind::all(&plain).contains(&AgentKind::OracleContact));
    let tiny = include_str!("../../tests/data/tiny.toml");
    let exp = ExperimentConfig::from_toml(&tiny.replace("[training]\n", "[training]\ncontact_oracle = true\n"))
        .unwrap()
        .check()
        .unwrap();
    assert_eq!(AgentKind::all(&exp).last(), Some(&AgentKind::OracleContact));
    let job = |kind| Job::main(kind, 0);
    for kind in [AgentKind::Oracle, AgentKind::ContextDetecting, AgentKind::Single] {
        assert_eq!(job(kind.clone()).training_key(&exp).unwrap(), job(kind).training_key(&plain).unwrap());
    }
    let (oracle, _) = crate::agent::train(&job(AgentKind::Oracle), &exp, &|_| {}).unwrap();
    let (contact, _) = crate::agent::train(&job(AgentKind::OracleContact), &exp, &|_| {}).unwrap();
    assert_eq!(oracle.n_contexts(), contact.n_contexts());
    for k in 0..oracle.n_contexts() {
        assert_eq!(oracle.learner(k).parameters(), contact.learner(k).parameters(), "learner {k}");
    }
}
