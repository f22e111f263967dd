//! The output contract: one CSV per figure and `summary.json`, written atomically.
//!
//! | file | columns |
//! |---|---|
//! | `fig3a.csv` | `kind,seed,episode,medium,reward,context` — every training episode |
//! | `fig3b.csv`, `fig3c.csv` | `kind,seed,step,l1,l2,displacement` — gaits in the fluid / on friction |
//! | `fig4a.csv`, `fig4b.csv`, `fig5.csv` | `kind,seed,step,medium,displacement,context,event` |
//!
//! `kind` is `cd`, `viscous_specialist` or `friction_specialist`; `seed` the seed index; `event`
//! is `none`, `switch` or `new` (a detection at that step). `summary.json` holds the key numbers
//! (see [`Summary`]).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::agent::AgentKind;
use crate::config::ExperimentConfig;
use crate::env::MediumId;
use crate::fsio::write_atomic;
use crate::records::{DetectionLog, JobResult, TestId, Trace};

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
    fn of(delays: impl IntoIterator<Item = Option<u64>>) -> Self {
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
    fn of<'a>(logs: impl IntoIterator<Item = (&'a DetectionLog, u64)>) -> Self {
        let (mut count, mut stationary_steps) = (0, 0);
        for (log, steps) in logs {
            count += log.false_alarms();
            let in_windows: u64 = log.delays().iter().map(|d| d.unwrap_or(0)).sum();
            stationary_steps += steps.saturating_sub(in_windows);
        }
        Self { count, stationary_steps }
    }
}

/// Final displacement of each kind in one test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestSummary {
    /// The context-detecting agents.
    pub cd: Spread,
    /// The fluid specialists.
    pub viscous_specialist: Spread,
    /// The friction specialists.
    pub friction_specialist: Spread,
    /// `cd` mean over `viscous_specialist` mean (paper, Fig 4a: ≈ 6).
    pub cd_over_viscous: f64,
    /// `cd` mean over `friction_specialist` mean (paper, Fig 4a: ≈ 2).
    pub cd_over_friction: f64,
    /// Detection delays of the detecting agents in this test.
    pub detection_delay_steps: Delays,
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
    /// Deterministic episode reward on the fixed initial states: `viscous_specialist`,
    /// `friction_specialist`, `cd_in_viscous`, `cd_in_friction`, and each specialist in the
    /// other medium.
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
    /// Fig 4a (10 % friction).
    pub fig4a: TestSummary,
    /// Fig 4b (50 % friction).
    pub fig4b: TestSummary,
    /// Fig 5 (non-periodic).
    pub fig5: TestSummary,
    /// The detecting agent with each partial model: the configured one first, then the
    /// ablations (`detection.ablation`), same seeds.
    #[serde(default)]
    pub partial_models: Vec<ModelSummary>,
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
    /// Deterministic episode reward in the fluid (the policy of the fluid's context).
    pub episode_reward_viscous: Spread,
    /// … and on friction.
    pub episode_reward_friction: Spread,
    /// Final displacement in Fig 4a, 4b and 5.
    pub final_displacement: BTreeMap<String, Spread>,
}

impl ModelSummary {
    fn of(model: String, cd: &[&JobResult]) -> Self {
        let score = |m: usize| Spread::of(cd.iter().map(|r| mean(&r.scores[m])).collect());
        let d = cd_detection(cd);
        ModelSummary {
            model,
            contexts_created: cd.iter().map(|r| r.training.context_media.len()).collect(),
            training_detection_delay_steps: d.training_delays,
            training_false_alarms: d.training_false_alarms,
            detection_delay_steps: d.test_delays,
            false_alarms: d.test_false_alarms,
            episode_reward_viscous: score(0),
            episode_reward_friction: score(1),
            final_displacement: TestId::ALL
                .iter()
                .map(|&id| (id.name().to_string(), final_displacement(cd, id)))
                .collect(),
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
    let training_logs =
        cd.iter().map(|r| (&r.training.detection, r.training.context_media.iter().map(|c| c[0] + c[1]).sum()));
    CdDetection {
        test_delays: Delays::of(test_logs().flat_map(|(l, _)| l.delays())),
        test_false_alarms: FalseAlarms::of(test_logs()),
        training_delays: Delays::of(cd.iter().flat_map(|r| r.training.detection.delays())),
        training_false_alarms: FalseAlarms::of(training_logs),
    }
}

fn final_displacement(results: &[&JobResult], id: TestId) -> Spread {
    Spread::of(
        results
            .iter()
            .filter_map(|r| r.tests.iter().find(|t| t.0 == id))
            .map(|(_, tr)| tr.displacement.last().copied().unwrap_or(0.0) as f64)
            .collect(),
    )
}

/// The main (non-ablation) jobs of `kind`.
fn of_kind(results: &[JobResult], kind: AgentKind) -> impl Iterator<Item = &JobResult> {
    results.iter().filter(move |r| r.kind == kind && r.model.is_none())
}

fn mean(v: &[f32]) -> f64 {
    v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64
}

/// The summary of finished jobs (every kind present) of configuration `cfg`.
pub fn summarize(results: &[JobResult], cfg: &ExperimentConfig) -> Summary {
    use AgentKind::*;
    let (label, smoke, window) = (cfg.run.label.as_str(), cfg.run.smoke, cfg.training.switch_every_episodes);
    let seeds = of_kind(results, ContextDetecting).count();
    let mut episode_reward = BTreeMap::new();
    let score = |kind, m: usize| Spread::of(of_kind(results, kind).map(|r| mean(&r.scores[m])).collect());
    episode_reward.insert("viscous_specialist".into(), score(ViscousSpecialist, 0));
    episode_reward.insert("friction_specialist".into(), score(FrictionSpecialist, 1));
    episode_reward.insert("cd_in_viscous".into(), score(ContextDetecting, 0));
    episode_reward.insert("cd_in_friction".into(), score(ContextDetecting, 1));
    episode_reward.insert("viscous_specialist_in_friction".into(), score(ViscousSpecialist, 1));
    episode_reward.insert("friction_specialist_in_viscous".into(), score(FrictionSpecialist, 0));
    let mut final_training_reward = BTreeMap::new();
    for kind in AgentKind::ALL {
        for m in [MediumId::Viscous, MediumId::Friction] {
            let per_seed: Vec<f64> = of_kind(results, kind)
                .filter_map(|r| {
                    let t = &r.training;
                    let last: Vec<f32> = (0..t.episode_rewards.len())
                        .rev()
                        .filter(|&e| t.episode_media[e] == m)
                        .take(window as usize)
                        .map(|e| t.episode_rewards[e])
                        .collect();
                    (!last.is_empty()).then(|| mean(&last))
                })
                .collect();
            if !per_seed.is_empty() {
                final_training_reward.insert(format!("{}_in_{}", kind.name(), m.name()), Spread::of(per_seed));
            }
        }
    }
    let cd: Vec<&JobResult> = of_kind(results, ContextDetecting).collect();
    let d = cd_detection(&cd);
    let mut partial_models = vec![ModelSummary::of(cfg.detection.partial_model.label(), &cd)];
    for m in &cfg.detection.ablation {
        let of_model: Vec<&JobResult> = results.iter().filter(|r| r.model == Some(*m)).collect();
        partial_models.push(ModelSummary::of(m.label(), &of_model));
    }
    let contexts_created = cd.iter().map(|r| r.training.context_media.len()).collect();
    let purity = cd
        .iter()
        .map(|r| {
            let t = &r.training;
            let (v, f) = (t.context_for(MediumId::Viscous), t.context_for(MediumId::Friction));
            let total: u64 = t.context_media.iter().map(|c| c[0] + c[1]).sum();
            (t.context_media[v][0] + if f != v { t.context_media[f][1] } else { 0 }) as f64 / total.max(1) as f64
        })
        .collect();
    let test = |id: TestId| {
        let final_of = |kind| final_displacement(&of_kind(results, kind).collect::<Vec<_>>(), id);
        let (c, v, f) = (final_of(ContextDetecting), final_of(ViscousSpecialist), final_of(FrictionSpecialist));
        let delays = Delays::of(
            cd.iter().filter_map(|r| r.tests.iter().find(|t| t.0 == id)).flat_map(|(_, tr)| tr.detection.delays()),
        );
        TestSummary {
            cd_over_viscous: c.mean / v.mean,
            cd_over_friction: c.mean / f.mean,
            cd: c,
            viscous_specialist: v,
            friction_specialist: f,
            detection_delay_steps: delays,
        }
    };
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
        fig4a: test(TestId::Fig4a),
        fig4b: test(TestId::Fig4b),
        fig5: test(TestId::Fig5),
        partial_models,
    }
}

/// One row of `fig3a.csv`: a training episode.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct EpisodeRow {
    /// Agent kind.
    pub kind: String,
    /// Seed index.
    pub seed: usize,
    /// Episode index.
    pub episode: usize,
    /// Medium of the episode.
    pub medium: String,
    /// Undiscounted reward.
    pub reward: f64,
    /// Context active at the episode's end.
    pub context: u16,
}

impl EpisodeRow {
    /// The header, in field order.
    pub const HEADER: &str = "kind,seed,episode,medium,reward,context";
}

/// One row of `fig3b.csv` / `fig3c.csv`: a step of a gait.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct GaitRow {
    /// Agent kind.
    pub kind: String,
    /// Seed index.
    pub seed: usize,
    /// Step (0: the initial state).
    pub step: usize,
    /// Arm 1's length.
    pub l1: f64,
    /// Arm 2's length.
    pub l2: f64,
    /// Centroid displacement since the start.
    pub displacement: f64,
}

impl GaitRow {
    /// The header, in field order.
    pub const HEADER: &str = "kind,seed,step,l1,l2,displacement";
}

/// One row of `fig4a.csv`, `fig4b.csv`, `fig5.csv`: a step of a test trace, after the agent's
/// `kind,seed` ([`TRACE_COLUMNS`] alone is what `microbot evaluate` prints).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TraceRow {
    /// Agent kind.
    pub kind: String,
    /// Seed index.
    pub seed: usize,
    /// Step (0-based).
    pub step: usize,
    /// Medium of the step.
    pub medium: String,
    /// Centroid displacement after the step.
    pub displacement: f64,
    /// Context acting at the step.
    pub context: u16,
    /// `none`, `switch` or `new`.
    pub event: String,
}

/// The columns of a test trace.
pub const TRACE_COLUMNS: &str = "step,medium,displacement,context,event";

impl TraceRow {
    /// The header, in field order: `kind,seed,` then [`TRACE_COLUMNS`].
    pub fn header() -> String {
        format!("kind,seed,{TRACE_COLUMNS}")
    }
}

/// Append the rows of `tr` in [`TRACE_COLUMNS`], each after `prefix` (e.g. `cd,0,`).
fn push_trace(s: &mut String, prefix: &str, tr: &Trace) {
    for (k, ((m, x), e)) in tr.media.iter().zip(&tr.displacement).zip(tr.events()).enumerate() {
        let _ = writeln!(s, "{prefix}{k},{},{x},{},{e}", m.name(), tr.contexts[k]);
    }
}

/// A trace as CSV with the header [`TRACE_COLUMNS`] (what `microbot evaluate` prints).
pub fn trace_csv(tr: &Trace) -> String {
    let mut s = format!("{TRACE_COLUMNS}\n");
    push_trace(&mut s, "", tr);
    s
}

/// Write every CSV and `summary.json` of `results` into `dir`.
pub fn write_outputs(dir: &Path, results: &[JobResult], summary: &Summary) -> Result<(), ExperimentError> {
    // The figures show the main jobs; ablations enter the summary only.
    let results: Vec<&JobResult> = results.iter().filter(|r| r.model.is_none()).collect();
    let results = results.as_slice();
    let mut s = format!("{}\n", EpisodeRow::HEADER);
    for r in results {
        let t = &r.training;
        for (e, reward) in t.episode_rewards.iter().enumerate() {
            let (m, c) = (t.episode_media[e].name(), t.episode_contexts[e]);
            let _ = writeln!(s, "{},{},{e},{m},{reward},{c}", r.kind.name(), r.seed_index);
        }
    }
    write_atomic(&dir.join("fig3a.csv"), s.as_bytes())?;
    for (m, file) in [(0, "fig3b.csv"), (1, "fig3c.csv")] {
        let mut s = format!("{}\n", GaitRow::HEADER);
        for r in results {
            let g = &r.gaits[m];
            for (k, (a, x)) in g.arms.iter().zip(&g.displacement).enumerate() {
                let _ = writeln!(s, "{},{},{k},{},{},{x}", r.kind.name(), r.seed_index, a[0], a[1]);
            }
        }
        write_atomic(&dir.join(file), s.as_bytes())?;
    }
    for id in TestId::ALL {
        let mut s = format!("{}\n", TraceRow::header());
        for r in results {
            let Some((_, tr)) = r.tests.iter().find(|t| t.0 == id) else { continue };
            push_trace(&mut s, &format!("{},{},", r.kind.name(), r.seed_index), tr);
        }
        write_atomic(&dir.join(format!("{}.csv", id.name())), s.as_bytes())?;
    }
    let json = serde_json::to_string_pretty(summary).expect("summary serialises");
    write_atomic(&dir.join("summary.json"), json.as_bytes())
}
