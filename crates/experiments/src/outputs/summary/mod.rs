//! `summary.json`: the key numbers of a reproduction ([`Summary`], computed by [`summarize`]
//! from the finished jobs), with the statistics it is made of — [`Spread`] over seeds,
//! [`Delays`] of detections, [`FalseAlarms`] — and its per-medium and per-test keys built from
//! the names (`cd_in_viscous`, `fig4a`, …), in the configuration's order.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::jobs::{AgentKind, DetectionLog};
use crate::stats::Paired;
use crate::studies::StudyOutcome;

mod build;

pub use build::summarize;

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
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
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

/// The final displacements of the reference kinds in one test — the baselines and oracles
/// ([`Role::is_reference`](crate::kinds::Role::is_reference)) the experiment has —, by kind
/// name in [`AgentKind::all`]'s order: written inline in the test's object under each kind's
/// name (`single`, `oracle`, …).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct References(pub Vec<(AgentKind, Spread)>);

impl Serialize for References {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(&k.name(), v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for References {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = References;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("entries named by reference kinds (`single`, `oracle`, …)")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
                let mut out = References::default();
                while let Some(k) = a.next_key::<String>()? {
                    match AgentKind::from_name(&k).filter(|k| k.role().is_reference()) {
                        Some(kind) => out.0.push((kind, a.next_value()?)),
                        None => {
                            a.next_value::<serde::de::IgnoredAny>()?;
                        }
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
    /// The baselines and oracles the experiment has.
    #[serde(flatten)]
    pub references: References,
    /// Detection delays of the detecting agents in this test.
    pub detection_delay_steps: Delays,
    /// The detecting agents' false alarms in this test (absent from summaries written before
    /// it was recorded: read as none).
    #[serde(default)]
    pub false_alarms: FalseAlarms,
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
    /// The baselines and oracles the test has, in report order (the baselines, then the
    /// oracles, each in [`AgentKind::all`]'s order: `single`, `history`, `oracle`,
    /// `oracle_fresh`), each with its final displacement.
    pub fn baselines(&self) -> Vec<(String, &Spread)> {
        let mut out: Vec<(&AgentKind, &Spread)> = self.references.0.iter().map(|(k, v)| (k, v)).collect();
        out.sort_by_key(|(k, _)| k.role().report_rank());
        out.into_iter().map(|(k, v)| (k.name(), v)).collect()
    }
    /// The final displacement of the kind named `kind` (`cd`, a baseline, `<medium>_specialist`).
    pub fn of_kind(&self, kind: &str) -> Option<&Spread> {
        if kind == crate::kinds::CD_NAME {
            return Some(&self.cd);
        }
        self.references
            .0
            .iter()
            .find(|(k, _)| k.name() == kind)
            .map(|(_, v)| v)
            .or_else(|| self.specialist(crate::kinds::specialist::medium_of(kind)?))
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
    /// Seeds that failed to learn a medium they train in, by `<kind>_in_<medium>` (a specialist:
    /// `<medium>_specialist`): their deterministic episode reward there is below half the median
    /// of that medium's specialist's seeds (judged only where that median is positive). Only
    /// kinds with a failed seed are listed; `None` in a summary written before the field existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_seeds: Option<BTreeMap<String, Vec<usize>>>,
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
    /// The report's paragraph on [`Summary::failed_seeds`] (empty for a summary without them).
    ///
    /// ```
    /// let mut s: experiments::outputs::Summary = serde_json::from_str(include_str!(
    ///     "../../../tests/data/tiny-expected/summary.json"
    /// )).unwrap();
    /// s.failed_seeds = Some([("oracle_in_friction".to_string(), vec![2])].into());
    /// assert!(s.failed_seeds_paragraph().contains("`oracle_in_friction`: seed 2"));
    /// s.failed_seeds = None;
    /// assert!(s.failed_seeds_paragraph().is_empty());
    /// ```
    pub fn failed_seeds_paragraph(&self) -> String {
        let rule = "deterministic episode reward in a medium the agent trains in below half the median of that \
                    medium's specialist's seeds";
        let Some(failed) = &self.failed_seeds else { return String::new() };
        if failed.is_empty() {
            return format!("**Failed seeds** ({rule}): none.\n");
        }
        let listed: Vec<String> = failed
            .iter()
            .map(|(k, seeds)| {
                let seeds: Vec<String> = seeds.iter().map(|s| s.to_string()).collect();
                format!("`{k}`: seed{} {}", if seeds.len() > 1 { "s" } else { "" }, seeds.join(", "))
            })
            .collect();
        format!("**Failed seeds** ({rule}): {}. Their kinds' means below include them.\n", listed.join("; "))
    }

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::Detection;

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
}
