//! The studies the paper's conclusion asks for, run on the trained agents of a reproduction
//! (`[study]` in the configuration; `configs/study-*.toml`). Each writes `study.csv` (one row per
//! swept value or per crossing), `study.svg`, a `study` object in `summary.json` and a section of
//! `REPORT.md`. The agents are the run's own (`jobs/`); a study only drives them, deterministic and
//! without learning, detector live — as the test schedules do.
//!
//! * **Noise** (`kind = "noise"`): every medium's Brownian `k_BT` set to each value of `kt` in turn
//!   (docs/physics.md §6: thermal forces on the fluid spheres, athermal dry contact), the agents
//!   driven through test `test`. Per value: the detecting agents' detection delays, missed switches,
//!   false alarms per 10⁴ stationary steps and contexts opened, and every kind's mean reward per
//!   step.
//! * **Similar environments** (`kind = "similar"`): from `base`, a single switch to each medium of
//!   `variants` (e.g. a lubricated substrate with a vanishing friction share), `before` + `after`
//!   steps, `repeats` initial states per detecting agent. Per variant: delay, missed, false alarms
//!   before the switch (the detector's first switch back to the base medium's own context — the
//!   agent starts in its last training context — is not one), and the measured distance — the mean per-step log-likelihood ratio the
//!   detector accumulates after the switch, `D = ⟨max(ℓ_new, max_k ℓ_k) − ℓ_c⟩` — with the CUSUM
//!   prediction `h / D` (Page: the statistic drifts by `D` per step and alarms at `h`).
//! * **Crossing** (`kind = "crossing"`): the agents through tests made of interface media (each
//!   sphere's contact follows its position). Per test and detecting agent: when the first and the
//!   last sphere crossed (the crossing's duration), the detector's events from the crossing's start
//!   (switches, contexts opened), the delay from the crossing's end to the first switch to the
//!   context the agent uses in the medium it entered, and the final displacement of every kind;
//!   `crossing.csv` holds every step (displacement, acting context, spheres on the substrate).

use std::fmt::Write as _;
use std::path::Path;

use context_detect::Event;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::ExperimentError;
use crate::agent::{Agent, AgentKind, derive_seed};
use crate::config::Experiment;
use crate::env::{MediumIx, Schedule};
use crate::fsio::write_atomic;
use crate::records::{Job, JobResult};

/// `[study]`: which study to run on the trained agents (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StudyConfig {
    /// A sweep of Brownian noise strengths through one test schedule.
    Noise {
        /// The test schedule (a name of `[[evaluation.tests]]`).
        test: String,
        /// `k_BT` values, scaled units (0 = none).
        kt: Vec<f64>,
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
    },
    /// Tests through interface media.
    Crossing {
        /// Names of `[[evaluation.tests]]` (each through an interface medium).
        tests: Vec<String>,
    },
}

impl StudyConfig {
    /// Check names and sizes against the experiment, naming the key.
    pub fn check(&self, exp: &Experiment) -> Result<(), ExperimentError> {
        let bad = |key: &str, why: String| Err(ExperimentError::Config(format!("study.{key}: {why}")));
        let test_exists = |t: &str| exp.tests().iter().any(|d| d.name == t);
        match self {
            StudyConfig::Noise { test, kt } => {
                if !test_exists(test) {
                    return bad("test", format!("no test named `{}`", crate::csvio::shown(test)));
                }
                if kt.is_empty() || kt.len() > 64 {
                    return bad("kt", "1 to 64 values".into());
                }
                if let Some(k) = kt.iter().find(|k| !(k.is_finite() && **k >= 0.0 && **k <= 1e3)) {
                    return bad("kt", format!("each in [0, 1000], got {k}"));
                }
            }
            StudyConfig::Similar { base, variants, parameter, before, after, repeats, .. } => {
                if exp.medium_index(base).is_none() {
                    return bad("base", format!("no medium named `{}`", crate::csvio::shown(base)));
                }
                if variants.is_empty() || variants.len() > 64 || parameter.len() != variants.len() {
                    return bad("variants", "1 to 64 media, and one `parameter` value each".into());
                }
                if let Some((i, v)) = variants.iter().enumerate().find(|(_, v)| exp.medium_index(v).is_none()) {
                    return bad(&format!("variants[{i}]"), format!("no medium named `{}`", crate::csvio::shown(v)));
                }
                if *before == 0 || *after == 0 || before + after > 1_000_000 {
                    return bad("before", "before, after ≥ 1 and before + after ≤ 10⁶".into());
                }
                if *repeats == 0 || *repeats > 1000 {
                    return bad("repeats", format!("must be in 1..=1000, got {repeats}"));
                }
            }
            StudyConfig::Crossing { tests } => {
                if tests.is_empty() {
                    return bad("tests", "at least one test".into());
                }
                if let Some((i, t)) = tests.iter().enumerate().find(|(_, t)| !test_exists(t)) {
                    return bad(&format!("tests[{i}]"), format!("no test named `{}`", crate::csvio::shown(t)));
                }
            }
        }
        Ok(())
    }
}

/// The main jobs' saved agents, by kind then seed.
fn agents(exp: &Experiment, dir: &Path) -> Result<Vec<(Job, Agent)>, ExperimentError> {
    Job::all(exp)
        .into_iter()
        .filter(|j| j.model.is_none())
        .map(|j| {
            let a = Agent::load(j.kind.clone(), exp, &dir.join("jobs").join(j.name()))?;
            Ok((j, a))
        })
        .collect()
}

/// Run the configured study on the agents saved in `dir`: write `study.csv`; return the `study`
/// object of `summary.json` (its rows are the CSV's).
pub fn run(exp: &Experiment, dir: &Path, results: &[JobResult]) -> Result<Option<Value>, ExperimentError> {
    let Some(study) = exp.config().study.clone() else { return Ok(None) };
    study.check(exp)?;
    let agents = agents(exp, dir)?;
    let (rows, x) = match &study {
        StudyConfig::Noise { test, kt } => (noise(exp, &agents, results, test, kt)?, "kt"),
        StudyConfig::Similar { base, variants, parameter, before, after, repeats, parameter_name } => (
            similar(exp, &agents, results, base, variants, parameter, (*before, *after, *repeats))?,
            parameter_name.as_str(),
        ),
        StudyConfig::Crossing { tests } => {
            write_atomic(&dir.join("crossing.csv"), crossing_steps(results, tests).as_bytes())?;
            (crossing(exp, results, tests)?, "test")
        }
    };
    let columns: Vec<String> = rows.first().map(|r| r.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let mut csv = columns.join(",") + "\n";
    for r in &rows {
        let cells: Vec<String> = r.iter().map(|(_, v)| cell(v)).collect();
        let _ = writeln!(csv, "{}", cells.join(","));
    }
    write_atomic(&dir.join("study.csv"), csv.as_bytes())?;
    let kind = serde_json::to_value(&study).ok().and_then(|v| v["kind"].as_str().map(String::from)).unwrap_or_default();
    let rows: Vec<Value> =
        rows.into_iter().map(|r| Value::Object(r.into_iter().collect::<serde_json::Map<_, _>>())).collect();
    Ok(Some(json!({ "kind": kind, "x": x, "columns": columns, "rows": rows })))
}

fn cell(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        v => v.to_string(),
    }
}

type Row = Vec<(String, Value)>;

/// What the detecting agents did over the switches of one swept value.
#[derive(Default)]
struct Tally {
    switches: u64,
    delays: Vec<f64>,
    missed: u64,
    alarms: u64,
    /// Steps in which an alarm would be false.
    stationary: u64,
    created: u64,
}

impl Tally {
    /// The detection columns of a row; `alarms` names the false-alarm count's column.
    fn columns(mut self, alarms: &str) -> Row {
        vec![
            ("switches".into(), json!(self.switches)),
            ("delay_median".into(), median(&mut self.delays).map_or(Value::Null, num)),
            ("delay_max".into(), self.delays.iter().copied().reduce(f64::max).map_or(Value::Null, num)),
            ("missed".into(), json!(self.missed)),
            (alarms.into(), json!(self.alarms)),
            ("false_alarms_per_1e4".into(), num(1e4 * self.alarms as f64 / self.stationary.max(1) as f64)),
            ("contexts_opened".into(), json!(self.created)),
        ]
    }
}

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// The training record of `job` among `results`.
fn record_of<'a>(results: &'a [JobResult], job: &Job) -> Option<&'a JobResult> {
    results.iter().find(|r| r.kind == job.kind && r.seed_index == job.seed_index && r.model == job.model)
}

/// The noise sweep (module documentation).
fn noise(
    exp: &Experiment,
    agents: &[(Job, Agent)],
    results: &[JobResult],
    test: &str,
    kts: &[f64],
) -> Result<Vec<Row>, ExperimentError> {
    let steps = exp.config().evaluation.steps;
    let mut rows = vec![];
    for &kt in kts {
        let noisy = exp.with_kt(kt);
        let t = noisy.tests().iter().find(|t| t.name == test).expect("checked").clone();
        let mut tally = Tally::default();
        let mut reward: Vec<(String, Vec<f64>)> = AgentKind::all(exp).iter().map(|k| (k.name(), vec![])).collect();
        for (job, agent) in agents {
            // As in the tests: the last training medium counts as the one before step 0.
            let last = record_of(results, job).and_then(|r| r.training.last_medium()).unwrap_or(exp.cycle()[0]);
            let tr = crate::run::trace(agent, last, &t, &noisy)?;
            let per_step = tr.displacement.last().copied().unwrap_or(0.0) as f64 / steps as f64;
            if let Some(r) = reward.iter_mut().find(|r| r.0 == job.kind.name()) {
                r.1.push(per_step);
            }
            if job.kind == AgentKind::ContextDetecting {
                let d = tr.detection.delays();
                tally.switches += d.len() as u64;
                tally.missed += d.iter().filter(|x| x.is_none()).count() as u64;
                tally.delays.extend(d.iter().flatten().map(|&x| x as f64));
                tally.alarms += tr.detection.false_alarms() as u64;
                tally.stationary += steps - d.iter().map(|x| x.unwrap_or(0)).sum::<u64>();
                tally.created += tr.detection.detections.iter().filter(|x| x.created).count() as u64;
            }
        }
        let (switches, missed, alarms) = (tally.switches, tally.missed, tally.alarms);
        let mut row: Row = vec![("kt".into(), num(kt))];
        row.extend(tally.columns("false_alarms"));
        for (k, v) in reward {
            row.push((format!("reward_per_step_{k}"), num(v.iter().sum::<f64>() / v.len().max(1) as f64)));
        }
        tracing::info!(kt, switches, missed, alarms, "noise study");
        rows.push(row);
    }
    Ok(rows)
}

/// The similar-environments sweep (module documentation).
fn similar(
    exp: &Experiment,
    agents: &[(Job, Agent)],
    results: &[JobResult],
    base: &str,
    variants: &[String],
    parameter: &[f64],
    (before, after, repeats): (u64, u64, u64),
) -> Result<Vec<Row>, ExperimentError> {
    let h = exp.detector().threshold();
    let base_ix = exp.medium_index(base).expect("checked");
    let mut rows = vec![];
    for (v, &p) in variants.iter().zip(parameter) {
        let vix: MediumIx = exp.medium_index(v).expect("checked");
        let schedule = Schedule::Segments { segments: vec![(base_ix, before), (vix, after)] };
        let (mut tally, mut drifts) = (Tally::default(), vec![]);
        for (job, agent) in agents.iter().filter(|(j, _)| j.kind == AgentKind::ContextDetecting) {
            // The agent starts in its last training context: its detector's first move to the
            // base medium's own context is the expected re-identification, not an alarm.
            let own = record_of(results, job).map(|r| r.training.context_for(base_ix));
            for r in 0..repeats {
                tally.switches += 1;
                tally.stationary += before;
                let seed = derive_seed(exp.config().evaluation.state_seed, 100 + r);
                let (mut detected, mut llr_sum, mut llr_n) = (None, 0.0, 0u64);
                crate::run::drive_from(agent, schedule.clone(), before + after, exp, seed, |step, d| {
                    let fired = d.event != Event::Stay;
                    let to_own = matches!(d.event, Event::Switched { to, .. } if Some(to) == own);
                    if step < before && fired && !to_own {
                        tally.alarms += 1;
                    }
                    if step >= before && detected.is_none() {
                        if let Some((new, known)) = d.llr
                            && !fired
                        {
                            llr_sum += new.max(known);
                            llr_n += 1;
                        }
                        if fired {
                            detected = Some(step - before + 1);
                            tally.created += matches!(d.event, Event::Created { .. }) as u64;
                        }
                    }
                })?;
                match detected {
                    Some(t) => tally.delays.push(t as f64),
                    None => tally.missed += 1,
                }
                if llr_n > 0 {
                    drifts.push(llr_sum / llr_n as f64);
                }
            }
        }
        let drift = drifts.iter().sum::<f64>() / drifts.len().max(1) as f64;
        let predicted = if drift > 0.0 { num(h / drift) } else { Value::Null };
        tracing::info!(variant = %v, drift, missed = tally.missed, "similar-environments study");
        let mut row: Row = vec![("variant".into(), json!(v)), ("parameter".into(), num(p))];
        row.extend(tally.columns("false_alarms_before"));
        row.extend([("llr_per_step".into(), num(drift)), ("cusum_delay_h_over_llr".into(), predicted)]);
        rows.push(row);
    }
    Ok(rows)
}

/// Every step of the detecting agents through the crossing tests: `test,seed,step,displacement,
/// context,on_substrate` (what `study.svg` plots).
fn crossing_steps(results: &[JobResult], tests: &[String]) -> String {
    let mut out = String::from("test,seed,step,displacement,context,on_substrate\n");
    for test in tests {
        for r in results.iter().filter(|r| r.model.is_none() && r.kind == AgentKind::ContextDetecting) {
            let Some((_, tr)) = r.tests.iter().find(|t| &t.0 == test) else { continue };
            for (k, ((x, c), s)) in tr.displacement.iter().zip(&tr.contexts).zip(&tr.on_substrate).enumerate() {
                let _ = writeln!(out, "{test},{},{k},{x},{c},{s}", r.seed_index);
            }
        }
    }
    out
}

/// The crossing study: from the runs' own traces (module documentation).
fn crossing(exp: &Experiment, results: &[JobResult], tests: &[String]) -> Result<Vec<Row>, ExperimentError> {
    let n = exp.spheres() as u8;
    let mut rows = vec![];
    for test in tests {
        let finals = |kind: &AgentKind| -> Vec<f64> {
            results
                .iter()
                .filter(|r| r.model.is_none() && r.kind == *kind)
                .filter_map(|r| r.tests.iter().find(|t| &t.0 == test))
                .map(|(_, tr)| tr.displacement.last().copied().unwrap_or(0.0) as f64)
                .collect()
        };
        for r in results.iter().filter(|r| r.model.is_none() && r.kind == AgentKind::ContextDetecting) {
            let Some((_, tr)) = r.tests.iter().find(|t| &t.0 == test) else { continue };
            let sub = &tr.on_substrate;
            let Some(&first) = sub.first() else { continue };
            // The crossing: from the first step with a sphere in the other medium to the first
            // step with every sphere in it.
            let target = if first == 0 { n } else { 0 };
            let start = sub.iter().position(|&s| s != first);
            let end = sub.iter().position(|&s| s == target);
            let events: Vec<String> = tr
                .detection
                .detections
                .iter()
                .filter(|d| start.is_some_and(|s| d.step as usize >= s))
                .map(|d| format!("{}{}@{}", if d.created { "new" } else { "switch" }, d.to, d.step))
                .collect();
            // The context the agent uses in the medium it enters (its training majority there).
            let entered = exp.training_media().iter().copied().find(|&m| {
                let substrate = !matches!(exp.media()[m].medium, microbot_physics::Medium::Viscous);
                substrate == (target == n)
            });
            let want = entered.map(|m| r.training.context_for(m));
            let delay = match (end, want) {
                (Some(e), Some(c)) => tr
                    .detection
                    .detections
                    .iter()
                    .find(|d| d.step as usize >= start.unwrap_or(e) && d.to == c)
                    .map(|d| d.step as i64 - e as i64),
                _ => None,
            };
            let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
            let mut row: Row = vec![
                ("test".into(), json!(test)),
                ("seed".into(), json!(r.seed_index)),
                ("direction".into(), json!(if target == n { "fluid→substrate" } else { "substrate→fluid" })),
                ("crossing_start".into(), start.map_or(Value::Null, |s| json!(s))),
                ("crossing_end".into(), end.map_or(Value::Null, |s| json!(s))),
                ("crossing_steps".into(), start.zip(end).map_or(Value::Null, |(s, e)| json!(e as i64 - s as i64))),
                ("detections_after_start".into(), json!(events.join(" "))),
                ("contexts_opened".into(), json!(tr.detection.detections.iter().filter(|d| d.created).count())),
                ("switch_to_own_context_after_end".into(), delay.map_or(Value::Null, |d| json!(d))),
                ("final_cd".into(), num(tr.displacement.last().copied().unwrap_or(0.0) as f64)),
            ];
            for k in AgentKind::all(exp).into_iter().skip(1) {
                row.push((format!("final_{}_mean", k.name()), num(mean(finals(&k)))));
            }
            rows.push(row);
        }
    }
    Ok(rows)
}

/// The study's section of `REPORT.md`: its rows as a table.
pub(crate) fn report(r: &mut String, study: &Value) {
    let kind = study["kind"].as_str().unwrap_or("");
    let what = match kind {
        "noise" => {
            "Brownian noise: every medium's k_BT swept; the agents trained without noise, driven through one test"
        }
        "similar" => {
            "similar environments: one switch from the base medium to each variant, several initial states per detecting agent; `llr_per_step` is the mean per-step log-likelihood ratio the detector accumulated after the switch, `cusum_delay_h_over_llr` the CUSUM prediction h / llr"
        }
        "crossing" => {
            "crossing interfaces: each sphere's contact follows its position; per detecting agent, when the first and the last sphere crossed, the detector's events from then on (`switchK@step`, `newK@step`), and the steps from the crossing's end to the switch to the agent's own context of the medium entered"
        }
        _ => "study",
    };
    let cols: Vec<String> = study["columns"]
        .as_array()
        .map(|c| c.iter().filter_map(|v| v.as_str().map(String::from)).collect())
        .unwrap_or_default();
    let _ = writeln!(r, "\n## Study — {kind}\n\n{what} (data: `study.csv`, figure `study.svg`).\n");
    let _ = writeln!(r, "| {} |\n|{}", cols.join(" | "), "---|".repeat(cols.len()));
    for row in study["rows"].as_array().into_iter().flatten() {
        let cells: Vec<String> = cols
            .iter()
            .map(|c| match &row[c] {
                Value::Number(x) => x.as_f64().map_or(x.to_string(), |f| {
                    if f == f.trunc() && f.abs() < 1e9 { format!("{f}") } else { format!("{f:.4}") }
                }),
                v => cell(v),
            })
            .collect();
        let _ = writeln!(r, "| {} |", cells.join(" | "));
    }
    let _ = writeln!(r, "\n![study](study.svg)\n");
}
