//! `summary.json`: the key numbers of a reproduction ([`Summary`], computed by [`summarize`]
//! from the finished jobs), with the statistics it is made of — [`Spread`] over seeds,
//! [`Delays`] of detections, [`FalseAlarms`] — and its per-medium and per-test keys built from
//! the names (`cd_in_viscous`, `fig4a`, …), in the configuration's order.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::config::Experiment;
use crate::jobs::{AgentKind, DetectionLog, JobResult};
use crate::stats::Paired;
use crate::studies::StudyOutcome;

/// Mean, sample standard deviation and the values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean over seeds.
    pub mean: f64,
    /// Sample standard deviation over seeds (0 for one seed).
    pub std: f64,
    /// One value per seed.
    pub per_seed: Vec<f64>,
}

impl Spread {
    /// Of the given values.
    pub fn of(values: Vec<f64>) -> Self {
        let n = values.len().max(1) as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = if values.len() > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64
        } else {
            0.0
        };
        Self { mean, std: var.sqrt(), per_seed: values }
    }
}

/// Order statistics of detection delays (steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Delays {
    /// Median (`null` when nothing was detected).
    pub median: Option<f64>,
    /// 95th percentile (nearest rank).
    pub p95: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
    /// Every delay, sorted.
    pub all: Vec<u64>,
    /// True switches not detected before the next one.
    pub missed: usize,
}

impl Delays {
    /// The order statistics of `delays` (`None`: a missed switch); quantiles by nearest rank.
    pub fn of(delays: impl IntoIterator<Item = Option<u64>>) -> Self {
        let (mut all, mut missed) = (vec![], 0);
        for d in delays {
            match d {
                Some(d) => all.push(d),
                None => missed += 1,
            }
        }
        all.sort_unstable();
        let rank = |q: f64| {
            (!all.is_empty()).then(|| all[((q * all.len() as f64).ceil() as usize).clamp(1, all.len()) - 1] as f64)
        };
        Self { median: rank(0.5), p95: rank(0.95), max: all.last().map(|&m| m as f64), all, missed }
    }
}

/// False alarms over the steps spent in a stationary medium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FalseAlarms {
    /// Detections no true switch claims.
    pub count: usize,
    /// Steps observed outside the detection windows (switch → its detection).
    pub stationary_steps: u64,
}

impl FalseAlarms {
    /// The false alarms of `(log, steps observed)` pairs.
    pub fn of<'a>(logs: impl IntoIterator<Item = (&'a DetectionLog, u64)>) -> Self {
        let (mut count, mut stationary_steps) = (0, 0);
        for (log, steps) in logs {
            count += log.false_alarms();
            let in_windows: u64 = log.delays().iter().map(|d| d.unwrap_or(0)).sum();
            stationary_steps += steps.saturating_sub(in_windows);
        }
        Self { count, stationary_steps }
    }
}

/// Entries of a JSON object kept in order (`"<key>": value`; serialised as map entries, so that
/// `#[serde(flatten)]` puts them inline).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ordered<T>(pub Vec<(String, T)>);

impl<T> Ordered<T> {
    /// The value of `key`.
    pub fn get(&self, key: &str) -> Option<&T> {
        self.0.iter().find(|e| e.0 == key).map(|e| &e.1)
    }
}

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Ordered<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = Ordered<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a map")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
                let mut out = vec![];
                while let Some((k, v)) = a.next_entry::<String, T>()? {
                    out.push((k, v));
                }
                Ok(Ordered(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}

/// The specialists' entries of a [`TestSummary`]: `"<medium>_specialist"` (final displacement)
/// for each training medium, then `"cd_over_<medium>"` (the detecting agent's mean over it).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Specialists {
    /// Per training medium (name): the specialist's final displacement.
    pub finals: Vec<(String, Spread)>,
    /// Per training medium: `cd` mean over the specialist's mean (paper, Fig 4a: ≈ 6 fluid, ≈ 2
    /// friction).
    pub cd_over: Vec<(String, f64)>,
}

impl Serialize for Specialists {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(2 * self.finals.len()))?;
        for (k, v) in &self.finals {
            m.serialize_entry(&format!("{k}_specialist"), v)?;
        }
        for (k, v) in &self.cd_over {
            m.serialize_entry(&format!("cd_over_{k}"), v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Specialists {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Specialists;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("`<medium>_specialist` and `cd_over_<medium>` entries")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
                let mut out = Specialists::default();
                while let Some(k) = a.next_key::<String>()? {
                    if let Some(m) = k.strip_suffix("_specialist") {
                        out.finals.push((m.to_string(), a.next_value()?));
                    } else if let Some(m) = k.strip_prefix("cd_over_") {
                        // A ratio over a zero mean is written as null.
                        let v: Option<f64> = a.next_value()?;
                        out.cd_over.push((m.to_string(), v.unwrap_or(f64::NAN)));
                    } else {
                        a.next_value::<serde::de::IgnoredAny>()?;
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_map(V)
    }
}

/// Final displacement of each kind in one test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestSummary {
    /// The context-detecting agents.
    pub cd: Spread,
    /// Each specialist, and the detecting agent over it.
    #[serde(flatten)]
    pub specialists: Specialists,
    /// The baseline trained through the same switches without detection (when the experiment
    /// has it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub single: Option<Spread>,
    /// The oracle told the true medium (when the experiment has it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oracle: Option<Spread>,
    /// Detection delays of the detecting agents in this test.
    pub detection_delay_steps: Delays,
}

impl TestSummary {
    /// The final displacement of the specialist of `medium`.
    pub fn specialist(&self, medium: &str) -> Option<&Spread> {
        self.specialists.finals.iter().find(|e| e.0 == medium).map(|e| &e.1)
    }
    /// `cd` over the specialist of `medium` (NaN when absent).
    pub fn cd_over(&self, medium: &str) -> f64 {
        self.specialists.cd_over.iter().find(|e| e.0 == medium).map_or(f64::NAN, |e| e.1)
    }
}

/// `summary.json`: the key numbers of a reproduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The configuration's label.
    pub label: String,
    /// A smoke run, not the paper's scale.
    pub smoke: bool,
    /// Seeds per kind.
    pub seeds: usize,
    /// Training episodes per agent.
    pub episodes: u64,
    /// Deterministic episode reward on the fixed initial states, per training medium `m`:
    /// `<m>_specialist` (in its own medium), `cd_in_<m>`, and `<m>_specialist_in_<other>`.
    pub episode_reward: BTreeMap<String, Spread>,
    /// Mean stochastic training reward of the last `switch_every_episodes` episodes in each
    /// medium (what the paper's Fig 3a shows at the end).
    pub final_training_reward: BTreeMap<String, Spread>,
    /// Contexts the detecting agent created, per seed.
    pub contexts_created: Vec<usize>,
    /// Share of training steps in which the acting context was the one mapped to the medium.
    pub context_purity: Spread,
    /// Detection delays of the trained detecting agents over the three test schedules.
    pub detection_delay_steps: Delays,
    /// False alarms over the three test schedules.
    pub false_alarms: FalseAlarms,
    /// Detection delays during training (every true switch of the training schedule).
    pub training_detection_delay_steps: Delays,
    /// False alarms during training.
    pub training_false_alarms: FalseAlarms,
    /// Each test by name, in configuration order (the paper: `fig4a`, `fig4b`, `fig5`).
    #[serde(flatten)]
    pub tests: Ordered<TestSummary>,
    /// The detecting agent with each partial model: the configured one first, then the
    /// ablations (`detection.ablation`), same seeds.
    #[serde(default)]
    pub partial_models: Vec<ModelSummary>,
    /// The detecting agent against every other kind, seed by seed: each test's final
    /// displacement, then each training medium's deterministic episode reward.
    #[serde(default)]
    pub paired: Vec<Comparison>,
    /// The study's rows ([`crate::studies`]), when the configuration has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<StudyOutcome>,
}

/// One paired comparison of the detecting agent (`cd`) against another kind on one measure
/// ([`crate::stats`]: per-seed differences, mean, 95 % Student-t interval, verdict).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// What is compared: a test's final displacement (`fig4a`, …) or a training medium's
    /// deterministic episode reward (`episode_reward_<medium>`).
    pub measure: String,
    /// The other kind (`friction_specialist`, `single`, `oracle`, …); the differences are
    /// `cd − against`.
    pub against: String,
    /// The seed indices paired, in order.
    pub seeds: Vec<usize>,
    /// The comparison.
    #[serde(flatten)]
    pub paired: Paired,
}

impl Summary {
    /// The comparison of the detecting agent against `against` on `measure`.
    pub fn comparison(&self, measure: &str, against: &str) -> Option<&Comparison> {
        self.paired.iter().find(|c| c.measure == measure && c.against == against)
    }
}

/// The comparisons of `cd` against every other kind on each measure: `values(kind)` gives each
/// seed index's value of the measure. Seeds are paired by index; a seed one side lacks is left
/// out.
fn comparisons(
    measure: &str,
    kinds: &[AgentKind],
    values: impl Fn(&AgentKind) -> BTreeMap<usize, f64>,
) -> Vec<Comparison> {
    let cd = values(&AgentKind::ContextDetecting);
    kinds
        .iter()
        .filter(|k| **k != AgentKind::ContextDetecting)
        .filter_map(|k| {
            let other = values(k);
            let seeds: Vec<usize> = cd.keys().filter(|s| other.contains_key(s)).copied().collect();
            (!seeds.is_empty()).then(|| {
                let a: Vec<f64> = seeds.iter().map(|s| cd[s]).collect();
                let b: Vec<f64> = seeds.iter().map(|s| other[s]).collect();
                Comparison { measure: measure.into(), against: k.name(), seeds, paired: Paired::of(&a, &b) }
            })
        })
        .collect()
}

/// The detecting agents of one partial model (a row of the report's ablation table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSummary {
    /// The model's label (`ensemble`, `polynomial3`, `kinematic2`).
    pub model: String,
    /// Contexts created, per seed.
    pub contexts_created: Vec<usize>,
    /// Detection delays during training.
    pub training_detection_delay_steps: Delays,
    /// False alarms during training.
    pub training_false_alarms: FalseAlarms,
    /// Detection delays over the three test schedules.
    pub detection_delay_steps: Delays,
    /// False alarms over the three test schedules.
    pub false_alarms: FalseAlarms,
    /// `episode_reward_<m>`: deterministic episode reward in each training medium `m` (the policy
    /// of its context).
    #[serde(flatten)]
    pub episode_reward: Ordered<Spread>,
    /// Final displacement in each test.
    pub final_displacement: BTreeMap<String, Spread>,
}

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

/// The summary of finished jobs (every kind present) of experiment `exp`.
pub fn summarize(results: &[JobResult], exp: &Experiment) -> Summary {
    let cfg = exp.config();
    let (label, smoke, window) = (cfg.run.label.as_str(), cfg.run.smoke, cfg.training.switch_every_episodes);
    let cd_kind = AgentKind::ContextDetecting;
    let seeds = of_kind(results, &cd_kind).count();
    let name = |m: usize| exp.media()[m].name.as_str();
    let specialist = |m: usize| AgentKind::Specialist(name(m).to_string());
    let mut episode_reward = BTreeMap::new();
    let score = |kind: &AgentKind, p: usize| Spread::of(of_kind(results, kind).map(|r| mean(&r.scores[p])).collect());
    let media = exp.training_media();
    let kinds = AgentKind::all(exp);
    for (p, &m) in media.iter().enumerate() {
        episode_reward.insert(format!("{}_specialist", name(m)), score(&specialist(m), p));
        episode_reward.insert(format!("cd_in_{}", name(m)), score(&cd_kind, p));
        for baseline in kinds.iter().filter(|k| matches!(k, AgentKind::Single | AgentKind::Oracle)) {
            episode_reward.insert(format!("{}_in_{}", baseline.name(), name(m)), score(baseline, p));
        }
        for (q, &other) in media.iter().enumerate() {
            if q != p {
                episode_reward.insert(format!("{}_specialist_in_{}", name(m), name(other)), score(&specialist(m), q));
            }
        }
    }
    let mut final_training_reward = BTreeMap::new();
    for kind in kinds.clone() {
        for &m in media {
            let per_seed: Vec<f64> = of_kind(results, &kind)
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
    let cd: Vec<&JobResult> = of_kind(results, &cd_kind).collect();
    let d = cd_detection(&cd);
    let mut partial_models = vec![ModelSummary::of(cfg.detection.partial_model.label(), &cd, exp)];
    for m in &cfg.detection.ablation {
        let of_model: Vec<&JobResult> = results.iter().filter(|r| r.model == Some(*m)).collect();
        partial_models.push(ModelSummary::of(m.label(), &of_model, exp));
    }
    let contexts_created = cd.iter().map(|r| r.training.context_media.len()).collect();
    // Share of training steps acting with the medium's own context: each medium's majority
    // context, counted once (a context two media share counts for the first).
    let purity = cd
        .iter()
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
        .collect();
    let tests = exp
        .tests()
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
            let delays = Delays::of(
                cd.iter()
                    .filter_map(|r| r.tests.iter().find(|x| x.0 == t.name))
                    .flat_map(|(_, tr)| tr.detection.delays()),
            );
            let baseline = |k: AgentKind| kinds.contains(&k).then(|| final_of(&k));
            let (single, oracle) = (baseline(AgentKind::Single), baseline(AgentKind::Oracle));
            (t.name.clone(), TestSummary { cd: c, specialists, single, oracle, detection_delay_steps: delays })
        })
        .collect();
    let mut paired = vec![];
    for t in exp.tests() {
        paired.extend(comparisons(&t.name, &kinds, |k| {
            of_kind(results, k)
                .filter_map(|r| {
                    let tr = &r.tests.iter().find(|x| x.0 == t.name)?.1;
                    Some((r.seed_index, tr.displacement.last().copied().unwrap_or(0.0) as f64))
                })
                .collect()
        }));
    }
    for (p, &m) in media.iter().enumerate() {
        paired.extend(comparisons(&format!("episode_reward_{}", name(m)), &kinds, |k| {
            of_kind(results, k).filter_map(|r| Some((r.seed_index, mean(r.scores.get(p)?)))).collect()
        }));
    }
    Summary {
        label: label.into(),
        smoke,
        seeds,
        episodes: cd.first().map_or(0, |r| r.training.episode_rewards.len() as u64),
        episode_reward,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;
    use crate::jobs::{Detection, Gait, Trace, TrainingRecord};

    /// Mean and sample standard deviation (n − 1) over seeds; one seed has no spread.
    #[test]
    fn spread_is_mean_and_sample_deviation() {
        let s = Spread::of(vec![1.0, 2.0, 6.0]);
        approx::assert_relative_eq!(s.mean, 3.0);
        approx::assert_relative_eq!(s.std, 7.0f64.sqrt()); // ((4 + 1 + 9) / 2)^½
        assert_eq!(Spread::of(vec![5.0]).std, 0.0);
    }

    /// Delays: the median and p95 are nearest-rank order statistics of the detected switches,
    /// the misses counted apart; nothing detected has no statistic.
    #[test]
    fn delays_are_nearest_rank_order_statistics() {
        let mut v: Vec<Option<u64>> = (1..=20).map(Some).collect();
        v.push(None);
        let d = Delays::of(v);
        assert_eq!((d.median, d.p95, d.max, d.missed), (Some(10.0), Some(19.0), Some(20.0), 1));
        assert_eq!(d.all.len(), 20);
        let none = Delays::of([None, None]);
        assert_eq!((none.median, none.p95, none.max, none.missed), (None, None, None, 2));
    }

    /// False alarms are the detections no switch claims; the stationary steps exclude each
    /// detection window (the delay steps of the detected switches).
    #[test]
    fn false_alarms_count_unclaimed_detections_over_stationary_steps() {
        let d = |step| Detection { step, from: 0, to: 1, created: false };
        let a = DetectionLog { true_switches: vec![10, 50], detections: vec![d(3), d(12), d(70)] };
        let b = DetectionLog { true_switches: vec![], detections: vec![d(5)] };
        let f = FalseAlarms::of([(&a, 100), (&b, 40)]);
        // a: the switch at 10 is caught at 12 (delay 3), the one at 50 at 70 (delay 21); 3 is unclaimed.
        assert_eq!(f.count, 2);
        assert_eq!(f.stationary_steps, 100 - 3 - 21 + 40);
    }

    fn tiny() -> Experiment {
        ExperimentConfig::from_toml(include_str!("../../tests/data/tiny.toml")).unwrap().check().unwrap()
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
        approx::assert_relative_eq!(t.single.as_ref().unwrap().mean, 5.0);
        approx::assert_relative_eq!(t.oracle.as_ref().unwrap().mean, 11.0);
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
