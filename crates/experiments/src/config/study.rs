//! `[study]`: which study to run on the trained agents of a reproduction, as written
//! ([`StudyConfig`]) and checked ([`StudyPlan`]: every name resolved, every detector setting
//! checked, so that the study itself trusts it). The studies themselves are [`crate::studies`];
//! this schema sits in the configuration's layer so that a checked [`Experiment`] holds its plan.

use context_detect::DetectorValidParams;
use serde::{Deserialize, Serialize};

use super::{Experiment, TestDef};
use crate::ExperimentError;
use crate::kinds::AgentKind;
use crate::text::abbreviated;
use crate::world::MediumIx;

/// `[study]`: which study to run on the trained agents (see [`crate::studies`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StudyConfig {
    /// A sweep of Brownian noise strengths through one test schedule.
    Noise {
        /// The test schedule (a name of `[[evaluation.tests]]`).
        test: String,
        /// `k_BT` values, scaled units (0 = none).
        kt: Vec<f64>,
        /// The detector's constants during the sweep, laid over the trained ones.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        detector: Option<DetectorOverrides>,
    },
    /// One switch from `base` to each variant medium.
    Similar {
        /// The medium the agents start in (a training medium).
        base: String,
        /// The variant media, in sweep order.
        variants: Vec<String>,
        /// What the x axis shows for each variant (e.g. its friction share).
        parameter: Vec<f64>,
        /// The parameter's name on the axis.
        parameter_name: String,
        /// Steps in `base` before the switch.
        before: u64,
        /// Steps in the variant after it.
        after: u64,
        /// Initial states per detecting agent.
        repeats: u64,
        /// The detector's constants during the sweep, laid over the trained ones.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        detector: Option<DetectorOverrides>,
    },
    /// Tests through interface media.
    Crossing {
        /// Names of `[[evaluation.tests]]` (each through an interface medium).
        tests: Vec<String>,
    },
    /// The detector's constants swept on the trained detecting agents (`studies::constants`),
    /// one at a time, the others at the run's values.
    Constants {
        /// The test schedule (a name of `[[evaluation.tests]]`), driven frozen.
        test: String,
        /// Thresholds `h`.
        #[serde(default)]
        threshold: Vec<f64>,
        /// New-context sensitivities `κ`.
        #[serde(default)]
        kappa: Vec<f64>,
        /// Variance floors `ε`.
        #[serde(default)]
        variance_epsilon: Vec<f64>,
        /// Trust gates `min_samples`.
        #[serde(default)]
        min_samples: Vec<f64>,
        /// Every medium's Brownian `k_BT` during the sweep (as the noise study sets it; default:
        /// the media as configured).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kt: Option<f64>,
    },
    /// A medium never seen in training, frozen and learning (`studies::adaptation`).
    Adaptation {
        /// The cases: a medium's tests and its reference specialist.
        cases: Vec<AdaptationCase>,
        /// Steps of the window of the displacement rate (default 500).
        #[serde(default = "default_window")]
        window: u64,
        /// Recovered: the windowed rate reaches this fraction of the reference rate (default 0.9).
        #[serde(default = "default_fraction")]
        fraction: f64,
    },
    /// The break-even map (`studies::breakeven`): random two-medium schedules over a grid of
    /// the second medium's share and the mean segment length, every kind driven frozen; the
    /// detecting agent against each other kind, paired over seeds, per cell.
    Breakeven {
        /// The two media, the share swept being the second's (default: the training cycle's).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        media: Vec<String>,
        /// Shares of the second medium in (0, 1), the map's rows.
        share: Vec<f64>,
        /// Mean segment lengths in steps (the mean of the two media's), the map's columns.
        segment_steps: Vec<u64>,
        /// Random schedules per cell (default 10).
        #[serde(default = "default_schedules")]
        schedules: u64,
        /// Steps of each schedule (default 5000).
        #[serde(default = "default_map_steps")]
        steps: u64,
        /// Seed of the schedules' segment lengths (default 1).
        #[serde(default = "default_map_seed")]
        seed: u64,
        /// Every medium's Brownian `k_BT` during the map (default: the media as configured).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kt: Option<f64>,
        /// The detecting kind whose map it is, against every other kind (`cd`, the default, or
        /// `adaptive`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        detecting: Option<String>,
    },
}

fn default_schedules() -> u64 {
    10
}
fn default_map_steps() -> u64 {
    5000
}
fn default_map_seed() -> u64 {
    1
}

/// `[study.detector]`: detector constants a study runs the trained detecting agents with
/// (each key left out keeps the run's value) — a boundary measured again at another `ε` or `κ`
/// on the same agents.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorOverrides {
    /// The threshold `h`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// The new-context sensitivity `κ`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa: Option<f64>,
    /// The variance floor `ε`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variance_epsilon: Option<f64>,
    /// The trust gate `min_samples`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_samples: Option<u64>,
}

impl DetectorOverrides {
    /// The override of one constant, by its `[detection.detector]` key (`threshold`, `kappa`,
    /// `variance_epsilon`, `min_samples`; a gate must be a whole number of samples in [0, 10⁹]);
    /// an error names `study.<key>`.
    ///
    /// ```
    /// use experiments::config::DetectorOverrides;
    /// let d = DetectorOverrides::one("kappa", 3.0).unwrap();
    /// assert_eq!(d, DetectorOverrides { kappa: Some(3.0), ..DetectorOverrides::default() });
    /// assert!(DetectorOverrides::one("min_samples", 2.5).is_err() && DetectorOverrides::one("h", 1.0).is_err());
    /// ```
    pub fn one(key: &str, value: f64) -> Result<Self, ExperimentError> {
        let bad = |why: String| Err(ExperimentError::config(format!("study.{}", abbreviated(key)), why));
        let mut d = DetectorOverrides::default();
        match key {
            "threshold" => d.threshold = Some(value),
            "kappa" => d.kappa = Some(value),
            "variance_epsilon" => d.variance_epsilon = Some(value),
            "min_samples" if value.fract() == 0.0 && (0.0..=1e9).contains(&value) => d.min_samples = Some(value as u64),
            "min_samples" => return bad(format!("a whole number of samples in [0, 10⁹], got {value}")),
            other => return bad(format!("`{}` is not a constant the study sweeps", abbreviated(other))),
        }
        Ok(d)
    }

    /// `run` with the keys given replaced.
    pub fn over(&self, run: &context_detect::DetectorParams) -> context_detect::DetectorParams {
        let mut p = run.clone();
        p.threshold = self.threshold.unwrap_or(p.threshold);
        p.kappa = self.kappa.unwrap_or(p.kappa);
        p.variance_epsilon = self.variance_epsilon.unwrap_or(p.variance_epsilon);
        p.min_samples = self.min_samples.unwrap_or(p.min_samples);
        p
    }
}

fn default_window() -> u64 {
    500
}

fn default_fraction() -> f64 {
    0.9
}

/// `[[study.cases]]` of the adaptation study: tests through one medium the cycling agents never
/// trained in, and the specialist whose rate says what recovering means there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptationCase {
    /// Names of `[[evaluation.tests]]`: the same medium, frozen first, then learning.
    pub tests: Vec<String>,
    /// The medium whose specialist is the reference (`lubricated`: `lubricated_specialist`; a
    /// medium of the cycle or of `training.specialists`). Left out with `medium`, the case has
    /// no reference and no recovery step (a schedule that switches: its rows count detections).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// The medium the reference is driven in (the one the robot ends up in).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium: Option<String>,
}

/// A checked `[study]`: what [`crate::studies`] runs.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyPlan {
    /// The noise sweep.
    Noise(NoisePlan),
    /// The similar-environments switches.
    Similar(SimilarPlan),
    /// The crossings.
    Crossing(CrossingPlan),
    /// The detector's constants.
    Constants(ConstantsPlan),
    /// The never-seen medium.
    Adaptation(AdaptationPlan),
    /// The break-even map.
    Breakeven(BreakevenPlan),
}

/// `kind = "breakeven"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct BreakevenPlan {
    /// The two media; the share is the second's.
    pub media: [MediumIx; 2],
    /// Shares of the second medium, each in (0, 1).
    pub share: Vec<f64>,
    /// Mean segment lengths (steps), each ≥ 1.
    pub segment_steps: Vec<u64>,
    /// Random schedules per cell.
    pub schedules: u64,
    /// Steps of each schedule.
    pub steps: u64,
    /// Seed of the schedules.
    pub seed: u64,
    /// Every medium's `k_BT` during the map (`None`: as configured).
    pub kt: Option<f64>,
    /// The detecting kind compared with every other (`cd` or `adaptive`).
    pub detecting: AgentKind,
}

/// `kind = "noise"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisePlan {
    /// The test the agents are driven through.
    pub test: TestDef,
    /// The `k_BT` values, each in [0, 1000].
    pub kt: Vec<f64>,
    /// The detector's parameters during the sweep (`None`: as trained).
    pub detector: Option<DetectorValidParams>,
}

/// `kind = "similar"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct SimilarPlan {
    /// The medium the agents start in.
    pub base: MediumIx,
    /// The variant media, each with its parameter, in sweep order.
    pub variants: Vec<(MediumIx, f64)>,
    /// The parameter's name on the axis.
    pub parameter_name: String,
    /// Steps before the switch.
    pub before: u64,
    /// Steps after it.
    pub after: u64,
    /// Initial states per detecting agent.
    pub repeats: u64,
    /// The detector's parameters during the sweep (`None`: as trained).
    pub detector: Option<DetectorValidParams>,
}

/// `kind = "crossing"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossingPlan {
    /// The tests through interface media.
    pub tests: Vec<TestDef>,
}

/// `kind = "constants"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantsPlan {
    /// The test the agents are driven through, frozen.
    pub test: TestDef,
    /// Per swept constant (its `[detection.detector]` key, in [`CONSTANTS`] order, only those
    /// given): each value and the detector parameters it gives, the others at the run's.
    pub sweeps: Vec<(&'static str, Vec<(f64, DetectorValidParams)>)>,
    /// Every medium's `k_BT` during the sweep (`None`: as configured).
    pub kt: Option<f64>,
}

/// The constants the constants study can sweep, by their `[detection.detector]` key.
pub const CONSTANTS: [&str; 4] = ["threshold", "kappa", "variance_epsilon", "min_samples"];

/// `kind = "adaptation"`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationPlan {
    /// The cases.
    pub cases: Vec<AdaptationCasePlan>,
    /// Steps of the window of the displacement rate.
    pub window: u64,
    /// Recovered: the windowed rate reaches this fraction of the reference rate.
    pub fraction: f64,
}

/// One `[[study.cases]]`, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationCasePlan {
    /// Its tests, in order (frozen first, then learning).
    pub tests: Vec<TestDef>,
    /// The reference: the specialist (of a medium that has one) and the medium it is driven in
    /// (`None`: no reference, no recovery step).
    pub reference: Option<(AgentKind, MediumIx)>,
}

impl StudyConfig {
    /// Check names, sizes and detector settings against the experiment, naming the key; resolve
    /// them into the plan.
    pub fn check(&self, exp: &Experiment) -> Result<StudyPlan, ExperimentError> {
        let cx = Checking { exp };
        match self {
            StudyConfig::Noise { test: t, kt, detector } => noise(&cx, t, kt, detector),
            StudyConfig::Similar { base, variants, parameter, parameter_name, before, after, repeats, detector } => {
                similar(&cx, base, variants, parameter, parameter_name, before, after, repeats, detector)
            }
            StudyConfig::Constants { test: t, threshold, kappa, variance_epsilon, min_samples, kt } => {
                constants(&cx, t, threshold, kappa, variance_epsilon, min_samples, kt)
            }
            StudyConfig::Adaptation { cases, window, fraction } => adaptation(&cx, cases, window, fraction),
            StudyConfig::Breakeven { media, share, segment_steps, schedules, steps, seed, kt, detecting } => {
                breakeven(&cx, media, share, segment_steps, schedules, steps, seed, kt, detecting)
            }
            StudyConfig::Crossing { tests } => crossing(&cx, tests),
        }
    }
}

/// What every study's check needs: the experiment, and errors that name the `study.` key.
struct Checking<'a> {
    exp: &'a Experiment,
}

impl Checking<'_> {
    /// An error of `study.<key>`.
    fn bad<T>(&self, key: &str, why: String) -> Result<T, ExperimentError> {
        Err(ExperimentError::config(format!("study.{key}"), why))
    }
    /// The test named `t`.
    fn test(&self, key: &str, t: &str) -> Result<TestDef, ExperimentError> {
        self.exp.test(t).cloned().ok_or_else(|| {
            ExperimentError::config(format!("study.{key}"), format!("no test named `{}`", abbreviated(t)))
        })
    }
    /// The medium named `m`.
    fn medium(&self, key: &str, m: &str) -> Result<MediumIx, ExperimentError> {
        self.exp.medium_index(m).ok_or_else(|| {
            ExperimentError::config(format!("study.{key}"), format!("no medium named `{}`", abbreviated(m)))
        })
    }
    /// The trained detector with `d` laid over it, checked.
    fn retuned(&self, d: &Option<DetectorOverrides>) -> Result<Option<DetectorValidParams>, ExperimentError> {
        d.as_ref()
            .map(|d| d.over(self.exp.detector().params()).check())
            .transpose()
            .map_err(|e| ExperimentError::config("study.detector", e.to_string()))
    }
}

/// `[study]` of kind `noise`, checked.
fn noise(
    cx: &Checking<'_>,
    t: &str,
    kt: &[f64],
    detector: &Option<DetectorOverrides>,
) -> Result<StudyPlan, ExperimentError> {
    let detector = cx.retuned(detector)?;
    let test = cx.test("test", t)?;
    if kt.is_empty() || kt.len() > 64 {
        return cx.bad("kt", "1 to 64 values".into());
    }
    if let Some(k) = kt.iter().find(|k| !(k.is_finite() && **k >= 0.0 && **k <= 1e3)) {
        return cx.bad("kt", format!("each in [0, 1000], got {k}"));
    }
    Ok(StudyPlan::Noise(NoisePlan { test, kt: kt.to_vec(), detector }))
}

/// `[study]` of kind `similar`, checked.
#[expect(clippy::too_many_arguments, reason = "one argument per key of the study's table")]
fn similar(
    cx: &Checking<'_>,
    base: &str,
    variants: &[String],
    parameter: &[f64],
    parameter_name: &str,
    before: &u64,
    after: &u64,
    repeats: &u64,
    detector: &Option<DetectorOverrides>,
) -> Result<StudyPlan, ExperimentError> {
    let detector = cx.retuned(detector)?;
    let base = cx.medium("base", base)?;
    if variants.is_empty() || variants.len() > 64 || parameter.len() != variants.len() {
        return cx.bad("variants", "1 to 64 media, and one `parameter` value each".into());
    }
    let variants = variants
        .iter()
        .zip(parameter)
        .enumerate()
        .map(|(i, (v, &p))| Ok((cx.medium(&format!("variants[{i}]"), v)?, p)))
        .collect::<Result<Vec<_>, ExperimentError>>()?;
    if *before == 0 || *after == 0 || before + after > 1_000_000 {
        return cx.bad("before", "before, after ≥ 1 and before + after ≤ 10⁶".into());
    }
    if *repeats == 0 || *repeats > 1000 {
        return cx.bad("repeats", format!("must be in 1..=1000, got {repeats}"));
    }
    Ok(StudyPlan::Similar(SimilarPlan {
        base,
        variants,
        parameter_name: parameter_name.to_string(),
        before: *before,
        after: *after,
        repeats: *repeats,
        detector,
    }))
}

/// `[study]` of kind `constants`, checked.
fn constants(
    cx: &Checking<'_>,
    t: &str,
    threshold: &[f64],
    kappa: &[f64],
    variance_epsilon: &[f64],
    min_samples: &[f64],
    kt: &Option<f64>,
) -> Result<StudyPlan, ExperimentError> {
    let test = cx.test("test", t)?;
    if let Some(k) = kt.filter(|k| !(k.is_finite() && *k >= 0.0 && *k <= 1e3)) {
        return cx.bad("kt", format!("must be in [0, 1000], got {k}"));
    }
    let lists = [threshold, kappa, variance_epsilon, min_samples];
    if lists.iter().all(|v| v.is_empty()) || lists.iter().any(|v| v.len() > 64) {
        return cx.bad("threshold", "at most 64 values per constant, and at least one in all".into());
    }
    let mut sweeps = vec![];
    for (key, values) in CONSTANTS.into_iter().zip(lists) {
        if values.is_empty() {
            continue;
        }
        let mut sweep = vec![];
        for &v in values.iter() {
            let params = DetectorOverrides::one(key, v)?.over(cx.exp.detector().params());
            match params.check() {
                Ok(p) => sweep.push((v, p)),
                Err(why) => return cx.bad(key, why.to_string()),
            }
        }
        sweeps.push((key, sweep));
    }
    Ok(StudyPlan::Constants(ConstantsPlan { test, sweeps, kt: *kt }))
}

/// `[study]` of kind `adaptation`, checked.
fn adaptation(
    cx: &Checking<'_>,
    cases: &[AdaptationCase],
    window: &u64,
    fraction: &f64,
) -> Result<StudyPlan, ExperimentError> {
    if cases.is_empty() || cases.len() > 64 {
        return cx.bad("cases", "1 to 64 cases".into());
    }
    if *window == 0 || *window > 1_000_000 {
        return cx.bad("window", format!("must be in 1..=1000000, got {window}"));
    }
    if !(fraction.is_finite() && *fraction > 0.0 && *fraction <= 10.0) {
        return cx.bad("fraction", format!("must be in (0, 10], got {fraction}"));
    }
    let mut plans = vec![];
    for (i, c) in cases.iter().enumerate() {
        if c.tests.is_empty() {
            return cx.bad(&format!("cases[{i}].tests"), "at least one test".into());
        }
        let tests = c
            .tests
            .iter()
            .enumerate()
            .map(|(k, t)| cx.test(&format!("cases[{i}].tests[{k}]"), t))
            .collect::<Result<Vec<_>, _>>()?;
        let reference = match (&c.reference, &c.medium) {
            (None, None) => None,
            (Some(reference), Some(m)) => {
                let specialised = cx.exp.training_media().iter().chain(cx.exp.other_specialists());
                if !specialised.map(|&m| &cx.exp.media()[m].name).any(|m| m == reference) {
                    let why = format!(
                        "`{}` has no specialist (a medium of training.cycle or training.specialists)",
                        abbreviated(reference)
                    );
                    return cx.bad(&format!("cases[{i}].reference"), why);
                }
                let specialist = AgentKind::Specialist(reference.clone());
                Some((specialist, cx.medium(&format!("cases[{i}].medium"), m)?))
            }
            (Some(_), None) | (None, Some(_)) => {
                return cx.bad(&format!("cases[{i}]"), "`reference` and `medium` come together".into());
            }
        };
        plans.push(AdaptationCasePlan { tests, reference });
    }
    Ok(StudyPlan::Adaptation(AdaptationPlan { cases: plans, window: *window, fraction: *fraction }))
}

/// `[study]` of kind `breakeven`, checked.
#[expect(clippy::too_many_arguments, reason = "one argument per key of the study's table")]
fn breakeven(
    cx: &Checking<'_>,
    media: &[String],
    share: &[f64],
    segment_steps: &[u64],
    schedules: &u64,
    steps: &u64,
    seed: &u64,
    kt: &Option<f64>,
    detecting: &Option<String>,
) -> Result<StudyPlan, ExperimentError> {
    // A detecting kind this run trains (`cd` by default).
    let detecting = match detecting.as_deref().map(AgentKind::from_name) {
        None => AgentKind::ContextDetecting,
        Some(Some(kind)) if kind.detects() && AgentKind::all(cx.exp).contains(&kind) => kind,
        Some(_) => {
            let name = detecting.as_deref().unwrap_or_default();
            let why = format!(
                "`{}` is not a detecting kind of this run (cd; adaptive with [detection.adaptive])",
                abbreviated(name)
            );
            return cx.bad("detecting", why);
        }
    };
    let names: Vec<String> = if media.is_empty() {
        cx.exp.cycle().iter().map(|&m| cx.exp.media()[m].name.clone()).collect()
    } else {
        media.to_vec()
    };
    let mut ix = vec![];
    for (i, n) in names.iter().enumerate() {
        let m = cx.medium(&format!("media[{i}]"), n)?;
        if !ix.contains(&m) {
            ix.push(m);
        }
    }
    let [a, b] = ix[..] else {
        return cx.bad("media", format!("two different media, got {}", ix.len()));
    };
    if share.is_empty() || share.len() > 64 {
        return cx.bad("share", "1 to 64 values".into());
    }
    if let Some(p) = share.iter().find(|p| !(p.is_finite() && **p > 0.0 && **p < 1.0)) {
        return cx.bad("share", format!("each in (0, 1), got {p}"));
    }
    if segment_steps.is_empty() || segment_steps.len() > 64 {
        return cx.bad("segment_steps", "1 to 64 values".into());
    }
    if let Some(l) = segment_steps.iter().find(|l| **l == 0 || **l > 1_000_000) {
        return cx.bad("segment_steps", format!("each in 1..=1000000, got {l}"));
    }
    if *schedules == 0 || *schedules > 1000 {
        return cx.bad("schedules", format!("must be in 1..=1000, got {schedules}"));
    }
    if *steps == 0 || *steps > 10_000_000 {
        return cx.bad("steps", format!("must be in 1..=10000000, got {steps}"));
    }
    if let Some(k) = kt.filter(|k| !(k.is_finite() && *k >= 0.0 && *k <= 1e3)) {
        return cx.bad("kt", format!("must be in [0, 1000], got {k}"));
    }
    Ok(StudyPlan::Breakeven(BreakevenPlan {
        media: [a, b],
        share: share.to_vec(),
        segment_steps: segment_steps.to_vec(),
        schedules: *schedules,
        steps: *steps,
        seed: *seed,
        kt: *kt,
        detecting,
    }))
}

/// `[study]` of kind `crossing`, checked.
fn crossing(cx: &Checking<'_>, tests: &[String]) -> Result<StudyPlan, ExperimentError> {
    if tests.is_empty() {
        return cx.bad("tests", "at least one test".into());
    }
    let tests =
        tests.iter().enumerate().map(|(i, t)| cx.test(&format!("tests[{i}]"), t)).collect::<Result<Vec<_>, _>>()?;
    Ok(StudyPlan::Crossing(CrossingPlan { tests }))
}
