//! [`summarize`]: the summary's numbers computed from finished jobs.

use std::collections::BTreeMap;

use super::*;
use crate::config::Experiment;
use crate::jobs::{AgentKind, JobResult};
use crate::world::MediumIx;

impl ModelSummary {
    fn of(model: String, cd: &[&JobResult], exp: &Experiment) -> Self {
        let score = |p: usize| Spread::of(cd.iter().map(|r| mean(&r.scores[p])).collect());
        let d = cd_detection(cd);
        ModelSummary {
            model,
            contexts_created: cd.iter().map(|r| r.training.context_media.len()).collect(),
            training_detection_delay_steps: d.training_delays,
            training_false_alarms: d.training_false_alarms,
            detection_delay_steps: d.test_delays,
            false_alarms: d.test_false_alarms,
            episode_reward: Ordered(
                exp.training_media()
                    .iter()
                    .enumerate()
                    .map(|(p, &m)| (format!("episode_reward_{}", exp.media()[m].name), score(p)))
                    .collect(),
            ),
            final_displacement: exp.tests().iter().map(|t| (t.name.clone(), final_displacement(cd, &t.name))).collect(),
        }
    }
}

/// Detection figures of a set of detecting agents.
struct CdDetection {
    test_delays: Delays,
    test_false_alarms: FalseAlarms,
    training_delays: Delays,
    training_false_alarms: FalseAlarms,
}

fn cd_detection(cd: &[&JobResult]) -> CdDetection {
    let test_logs = || cd.iter().flat_map(|r| r.tests.iter().map(|(_, tr)| (&tr.detection, tr.media.len() as u64)));
    let training_logs = cd.iter().map(|r| (&r.training.detection, r.training.steps()));
    CdDetection {
        test_delays: Delays::of(test_logs().flat_map(|(l, _)| l.delays())),
        test_false_alarms: FalseAlarms::of(test_logs()),
        training_delays: Delays::of(cd.iter().flat_map(|r| r.training.detection.delays())),
        training_false_alarms: FalseAlarms::of(training_logs),
    }
}

fn final_displacement(results: &[&JobResult], test: &str) -> Spread {
    Spread::of(
        results
            .iter()
            .filter_map(|r| r.tests.iter().find(|t| t.0 == test))
            .map(|(_, tr)| tr.displacement.last().copied().unwrap_or(0.0) as f64)
            .collect(),
    )
}

/// The main (non-ablation) jobs of `kind`.
fn of_kind<'a>(results: &'a [JobResult], kind: &AgentKind) -> impl Iterator<Item = &'a JobResult> {
    let kind = kind.clone();
    results.iter().filter(move |r| r.kind == kind && r.model.is_none())
}

fn mean(v: &[f32]) -> f64 {
    v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64
}

/// [`Summary::failed_seeds`]: per kind and trained medium, the seeds whose deterministic episode
/// reward is below half the median of the medium's specialist's seeds.
fn failed_seeds(results: &[JobResult], exp: &Experiment) -> BTreeMap<String, Vec<usize>> {
    let mut out = BTreeMap::new();
    for (p, &m) in exp.training_media().iter().enumerate() {
        let name = &exp.media()[m].name;
        let specialist = AgentKind::Specialist(name.clone());
        let mut rewards: Vec<f64> = of_kind(results, &specialist).map(|r| mean(&r.scores[p])).collect();
        let Some(reference) = crate::studies::tally::median(&mut rewards).filter(|r| *r > 0.0) else {
            continue;
        };
        for kind in AgentKind::all(exp).into_iter().filter(|k| k.trains_through_the_cycle() || *k == specialist) {
            let mut failed: Vec<usize> = of_kind(results, &kind)
                .filter(|r| mean(&r.scores[p]) < 0.5 * reference)
                .map(|r| r.seed_index)
                .collect();
            failed.sort_unstable();
            if !failed.is_empty() {
                let key = if kind == specialist { kind.name() } else { format!("{}_in_{name}", kind.name()) };
                out.insert(key, failed);
            }
        }
    }
    out
}

/// The summary of finished jobs (every kind present) of experiment `exp`.
pub fn summarize(results: &[JobResult], exp: &Experiment) -> Summary {
    let (label, smoke, window) = (exp.label(), exp.smoke(), exp.switch_every_episodes());
    let cd_kind = AgentKind::ContextDetecting;
    let seeds = of_kind(results, &cd_kind).count();
    let media = exp.training_media();
    let kinds = AgentKind::all(exp);
    let episode_reward = episode_rewards(results, exp, &kinds);
    let failed_seeds = Some(failed_seeds(results, exp));
    let final_training_reward = final_training_rewards(results, exp, &kinds, window);
    let cd: Vec<&JobResult> = of_kind(results, &cd_kind).collect();
    let d = cd_detection(&cd);
    let mut partial_models = vec![ModelSummary::of(exp.partial_model_kind().label(), &cd, exp)];
    for m in exp.ablation() {
        let of_model: Vec<&JobResult> = results.iter().filter(|r| r.model == Some(*m)).collect();
        partial_models.push(ModelSummary::of(m.label(), &of_model, exp));
    }
    let contexts_created = cd.iter().map(|r| r.training.context_media.len()).collect();
    let purity = purity(&cd, media);
    let tests = test_summaries(results, exp, &kinds, &cd);
    let paired = paired(results, exp, &kinds);
    Summary {
        label: label.into(),
        smoke,
        seeds,
        episodes: cd.first().map_or(0, |r| r.training.episode_rewards.len() as u64),
        episode_reward,
        failed_seeds,
        final_training_reward,
        contexts_created,
        context_purity: Spread::of(purity),
        detection_delay_steps: d.test_delays,
        false_alarms: d.test_false_alarms,
        training_detection_delay_steps: d.training_delays,
        training_false_alarms: d.training_false_alarms,
        tests: Ordered(tests),
        partial_models,
        paired,
        study: None,
    }
}

/// `episode_reward`: each training medium's specialist, the detecting agent and each reference
/// kind in it, and each specialist in the other training media.
fn episode_rewards(results: &[JobResult], exp: &Experiment, kinds: &[AgentKind]) -> BTreeMap<String, Spread> {
    let name = |m: usize| exp.media()[m].name.as_str();
    let specialist = |m: usize| AgentKind::Specialist(name(m).to_string());
    let cd_kind = AgentKind::ContextDetecting;
    let media = exp.training_media();
    let mut episode_reward = BTreeMap::new();
    let score = |kind: &AgentKind, p: usize| Spread::of(of_kind(results, kind).map(|r| mean(&r.scores[p])).collect());
    for (p, &m) in media.iter().enumerate() {
        episode_reward.insert(format!("{}_specialist", name(m)), score(&specialist(m), p));
        episode_reward.insert(format!("cd_in_{}", name(m)), score(&cd_kind, p));
        for baseline in kinds.iter().filter(|k| k.role().is_reference()) {
            episode_reward.insert(format!("{}_in_{}", baseline.name(), name(m)), score(baseline, p));
        }
        for (q, &other) in media.iter().enumerate() {
            if q != p {
                episode_reward.insert(format!("{}_specialist_in_{}", name(m), name(other)), score(&specialist(m), q));
            }
        }
    }
    episode_reward
}

/// `final_training_reward`: per kind and training medium, the mean stochastic reward of the last
/// `window` episodes there.
fn final_training_rewards(
    results: &[JobResult],
    exp: &Experiment,
    kinds: &[AgentKind],
    window: u64,
) -> BTreeMap<String, Spread> {
    let name = |m: usize| exp.media()[m].name.as_str();
    let media = exp.training_media();
    let mut final_training_reward = BTreeMap::new();
    for kind in kinds {
        for &m in media {
            let per_seed: Vec<f64> = of_kind(results, kind)
                .filter_map(|r| {
                    let t = &r.training;
                    let last: Vec<f32> = (0..t.episode_rewards.len())
                        .rev()
                        .filter(|&e| t.episode_media[e] as usize == m)
                        .take(window as usize)
                        .map(|e| t.episode_rewards[e])
                        .collect();
                    (!last.is_empty()).then(|| mean(&last))
                })
                .collect();
            if !per_seed.is_empty() {
                final_training_reward.insert(format!("{}_in_{}", kind.name(), name(m)), Spread::of(per_seed));
            }
        }
    }
    final_training_reward
}

/// Per detecting agent, the share of training steps acting with the medium's own context.
fn purity(cd: &[&JobResult], media: &[MediumIx]) -> Vec<f64> {
    // Share of training steps acting with the medium's own context: each medium's majority
    // context, counted once (a context two media share counts for the first).
    cd.iter()
        .map(|r| {
            let t = &r.training;
            let mut used = vec![];
            let mut own = 0;
            for &m in media {
                let c = t.context_for(m);
                if !used.contains(&c) {
                    own += t.context_media.get(c).and_then(|cm| cm.get(m)).copied().unwrap_or(0);
                    used.push(c);
                }
            }
            own as f64 / t.steps().max(1) as f64
        })
        .collect()
}

/// Each test's summary: the final displacement of every kind, the detecting agents' delays and
/// false alarms.
fn test_summaries(
    results: &[JobResult],
    exp: &Experiment,
    kinds: &[AgentKind],
    cd: &[&JobResult],
) -> Vec<(String, TestSummary)> {
    let name = |m: usize| exp.media()[m].name.as_str();
    let specialist = |m: usize| AgentKind::Specialist(name(m).to_string());
    let cd_kind = AgentKind::ContextDetecting;
    let media = exp.training_media();
    exp.tests()
        .iter()
        .map(|t| {
            let final_of = |kind: &AgentKind| final_displacement(&of_kind(results, kind).collect::<Vec<_>>(), &t.name);
            let c = final_of(&cd_kind);
            let mut specialists = Specialists::default();
            for &m in media {
                let v = final_of(&specialist(m));
                specialists.cd_over.push((name(m).to_string(), c.mean / v.mean));
                specialists.finals.push((name(m).to_string(), v));
            }
            let traces = || cd.iter().filter_map(|r| r.tests.iter().find(|x| x.0 == t.name)).map(|(_, tr)| tr);
            let delays = Delays::of(traces().flat_map(|tr| tr.detection.delays()));
            let false_alarms = FalseAlarms::of(traces().map(|tr| (&tr.detection, tr.media.len() as u64)));
            let references = References(
                kinds.iter().filter(|k| k.role().is_reference()).map(|k| (k.clone(), final_of(k))).collect(),
            );
            let t_summary = TestSummary { cd: c, specialists, references, detection_delay_steps: delays, false_alarms };
            (t.name.clone(), t_summary)
        })
        .collect()
}

/// The detecting agent against every other kind, seed by seed: each test's final displacement,
/// then each training medium's deterministic episode reward.
fn paired(results: &[JobResult], exp: &Experiment, kinds: &[AgentKind]) -> Vec<Comparison> {
    let name = |m: usize| exp.media()[m].name.as_str();
    let media = exp.training_media();
    let mut paired = vec![];
    for t in exp.tests() {
        paired.extend(comparisons(&t.name, kinds, |k| {
            of_kind(results, k)
                .filter_map(|r| {
                    let tr = &r.tests.iter().find(|x| x.0 == t.name)?.1;
                    Some((r.seed_index, tr.displacement.last().copied().unwrap_or(0.0) as f64))
                })
                .collect()
        }));
    }
    for (p, &m) in media.iter().enumerate() {
        paired.extend(comparisons(&format!("episode_reward_{}", name(m)), kinds, |k| {
            of_kind(results, k).filter_map(|r| Some((r.seed_index, mean(r.scores.get(p)?)))).collect()
        }));
    }
    paired
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;
    use crate::jobs::{Gait, Trace, TrainingRecord};

    fn tiny() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../../../tests/data/tiny.toml")).unwrap().check().unwrap()
    }

    /// A job result whose training is `episodes` (medium, reward) pairs, whose every deterministic
    /// score in training medium `p` is `scores[p]`, and whose every test ends at `finals`.
    fn job(
        kind: AgentKind,
        seed: usize,
        episodes: &[(u16, f32)],
        scores: [f32; 2],
        finals: f32,
        exp: &Experiment,
    ) -> JobResult {
        let training = TrainingRecord {
            episode_rewards: episodes.iter().map(|e| e.1).collect(),
            episode_media: episodes.iter().map(|e| e.0).collect(),
            episode_contexts: vec![0; episodes.len()],
            context_media: vec![vec![90, 10], vec![0, 100]],
            ..TrainingRecord::default()
        };
        let trace =
            Trace { media: vec![0, 1], displacement: vec![0.0, finals], contexts: vec![0, 1], ..Trace::default() };
        JobResult {
            kind,
            seed_index: seed,
            seed: 0,
            training,
            scores: scores.iter().map(|&s| vec![s, s]).collect(),
            gaits: vec![Gait::default(), Gait::default()],
            tests: exp.tests().iter().map(|t| (t.name.clone(), trace.clone())).collect(),
            model: None,
        }
    }

    /// `summarize` by hand on two seeds of every kind: episode rewards are per-seed means of the
    /// scores; the final training reward averages the last `switch_every_episodes` episodes of a
    /// medium; the purity counts each medium's majority context; `cd_over_<m>` is a ratio of means.
    #[test]
    fn summarize_computes_the_key_numbers() {
        let exp = tiny();
        let (cd, v, f) = (
            AgentKind::ContextDetecting,
            AgentKind::Specialist("viscous".into()),
            AgentKind::Specialist("friction".into()),
        );
        // 12 training episodes in friction (medium 1): the last 10 (switch_every_episodes) count.
        let fr: Vec<(u16, f32)> = (0..12).map(|e| (1, e as f32)).collect();
        let results = vec![
            job(cd.clone(), 0, &fr, [0.1, 2.0], 8.0, &exp),
            job(cd.clone(), 1, &fr, [0.3, 4.0], 12.0, &exp),
            job(v.clone(), 0, &fr, [0.2, -1.0], 2.0, &exp),
            job(v.clone(), 1, &fr, [0.2, -1.0], 2.0, &exp),
            job(f.clone(), 0, &fr, [-0.1, 3.0], 5.0, &exp),
            job(f, 1, &fr, [-0.1, 3.0], 5.0, &exp),
            job(AgentKind::Single, 0, &fr, [0.05, 1.0], 4.0, &exp),
            job(AgentKind::Single, 1, &fr, [0.05, 1.0], 6.0, &exp),
            job(AgentKind::Oracle, 1, &fr, [0.3, 4.0], 13.0, &exp),
            job(AgentKind::Oracle, 0, &fr, [0.1, 2.0], 9.0, &exp),
        ];
        let s = summarize(&results, &exp);
        assert_eq!(s.seeds, 2);
        // Failed: below half the specialist's median (viscous 0.2 → 0.1, friction 3 → 1.5), in
        // a medium the kind trains in. Exactly half (cd's and the oracle's 0.1) is not below.
        let failed: Vec<(&str, Vec<usize>)> =
            s.failed_seeds.as_ref().unwrap().iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        assert_eq!(failed, [("single_in_friction", vec![0, 1]), ("single_in_viscous", vec![0, 1])]);
        approx::assert_relative_eq!(s.episode_reward["cd_in_viscous"].mean, 0.2, max_relative = 1e-6);
        approx::assert_relative_eq!(s.episode_reward["cd_in_friction"].mean, 3.0);
        approx::assert_relative_eq!(s.episode_reward["viscous_specialist_in_friction"].mean, -1.0);
        approx::assert_relative_eq!(s.episode_reward["friction_specialist"].mean, 3.0);
        // Mean of episodes 2..=11.
        approx::assert_relative_eq!(s.final_training_reward["cd_in_friction"].mean, 6.5);
        assert_eq!(s.contexts_created, vec![2, 2]);
        // Context 0 is viscous's (90 steps), context 1 friction's (100): (90 + 100) / 200.
        approx::assert_relative_eq!(s.context_purity.mean, 0.95);
        let t = s.tests.get("fig4a").unwrap();
        approx::assert_relative_eq!(t.cd.mean, 10.0);
        approx::assert_relative_eq!(t.cd_over("viscous"), 5.0);
        approx::assert_relative_eq!(t.cd_over("friction"), 2.0);
        approx::assert_relative_eq!(t.of_kind("single").unwrap().mean, 5.0);
        approx::assert_relative_eq!(t.of_kind("oracle").unwrap().mean, 11.0);
        approx::assert_relative_eq!(s.episode_reward["oracle_in_friction"].mean, 3.0);
        // Paired by seed index, whatever the order of the results: against the oracle,
        // d = (8 − 9, 12 − 13) = (−1, −1): no spread, behind.
        let o = s.comparison("fig4a", "oracle").unwrap();
        assert_eq!((o.seeds.clone(), o.paired.differences.clone()), (vec![0, 1], vec![-1.0, -1.0]));
        assert_eq!(o.paired.verdict, crate::stats::Verdict::Behind);
        // Against the fluid specialist: d = (6, 10), d̄ = 8, s = 2√2, the standard error 2, and
        // t_{0.975, 1} = 12.706: 8 ± 25.41 contains 0 — two seeds cannot tell.
        let v = s.comparison("fig4a", "viscous_specialist").unwrap();
        approx::assert_relative_eq!(v.paired.mean, 8.0);
        approx::assert_relative_eq!(v.paired.ci95.unwrap().1, 8.0 + 2.0 * 12.7062047, epsilon = 1e-6);
        assert_eq!(v.paired.verdict, crate::stats::Verdict::Tie);
        // Episode rewards are compared too: in friction, cd (2, 4) against single (1, 1).
        let r = s.comparison("episode_reward_friction", "single").unwrap();
        assert_eq!(r.paired.differences, vec![1.0, 3.0]);
        let against: Vec<&str> = s.paired.iter().filter(|c| c.measure == "fig5").map(|c| c.against.as_str()).collect();
        assert_eq!(against, ["viscous_specialist", "friction_specialist", "single", "oracle"]);
    }
}
