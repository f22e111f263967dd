//! `REPORT.md`: the paper's numbers next to the measured ones, how they compare, the
//! partial-model table, the figures and the movies — written from `summary.json`,
//! `config.toml` and `timing.json` (by [`super::render`], from memory or from the files).

use std::fmt::Write as _;
use std::path::Path;

use super::{Comparison, Delays, FalseAlarms, Spread, Summary, gait_file};
use crate::ExperimentError;
use crate::config::Experiment;
use crate::fsio::write_atomic;
use crate::jobs::{AgentKind, Job, Timing};

mod paper;

fn spread(s: &Spread) -> String {
    if s.per_seed.len() > 1 { format!("{:.3} ± {:.3}", s.mean, s.std) } else { format!("{:.3}", s.mean) }
}

fn delays(d: &Delays) -> String {
    match (d.median, d.p95, d.max) {
        (Some(m), Some(p), Some(x)) => {
            format!("median {m}, p95 {p}, max {x} ({} switches, {} missed)", d.all.len() + d.missed, d.missed)
        }
        _ => format!("none detected ({} missed)", d.missed),
    }
}

/// Write `REPORT.md` from the saved summary, configuration and timing.
pub fn write(dir: &Path, s: &Summary, exp: &Experiment, timing: Option<&Timing>) -> Result<(), ExperimentError> {
    let mut r = String::new();
    let _ = writeln!(r, "# Reproduction report — profile `{}`\n", s.label);
    if s.smoke {
        let _ = writeln!(
            r,
            "> **SMOKE RUN — not the paper's scale.** {} seed(s), {} training episodes per agent (the paper: 5 seeds, 2·10⁴ episodes). \
             The numbers below check the pipeline; they are not a reproduction.\n",
            s.seeds, s.episodes
        );
    }
    let _ = writeln!(
        r,
        "Zou et al., *Adaptive micro-locomotion in a dynamically changing environment via context detection*, CNSNS 128, 107666 (2024).\n\
         Every number and figure below was produced by the run whose configuration is `config.toml` in this folder \
         ({} seeds per agent kind, {} training episodes of {} steps each, switching medium every {} episodes for the detecting agent). \
         Spreads are sample standard deviations over seeds.\n",
        s.seeds,
        s.episodes,
        exp.episode_steps(),
        exp.switch_every_episodes()
    );
    if let Some(t) = timing {
        let _ = writeln!(r, "{}", t.paragraphs());
    }
    if paper::paper_shaped(exp) {
        paper::write_paper_numbers(&mut r, s, exp);
    } else {
        write_numbers(&mut r, s, exp);
    }
    let failed = s.failed_seeds_paragraph();
    if !failed.is_empty() {
        let _ = writeln!(r, "\n{failed}");
    }
    write_paired(&mut r, s, exp);
    write_ablation(&mut r, s, exp, timing);
    if let Some(study) = &s.study {
        study.report(&mut r);
    }
    let _ = writeln!(r, "\n## Figures\n");
    let caption = "Fig 3a — training curves (moving mean; seeds' range shaded, or each seed where they split)";
    let mut figures = vec![("fig3a".to_string(), caption.to_string())];
    for (p, &m) in exp.training_media().iter().enumerate() {
        let f = gait_file(p);
        let cap = format!("Fig 3{} — gait of the detecting agent, {}", &f[4..], exp.media()[m].description);
        figures.push((f, cap));
    }
    figures.extend(exp.tests().iter().map(|t| (t.name.clone(), t.title.clone())));
    for (f, cap) in figures {
        let _ = writeln!(r, "**{cap}** (data: `{f}.csv`)\n\n![{cap}]({f}.svg)\n");
    }
    let _ = writeln!(
        r,
        "## Movies\n\nThe paper's supplementary movies, remade from the saved detecting agent of the first seed (`cd-s0`) \
         acting deterministically with its detector live (`microbot animate`). Animated SVG: they play in a browser (open the file \
         if the viewer shows a still). Positions come from the physics, interpolated within each step by sub-steps with the \
         step's rates; everything is true to scale (the scale is printed in each picture; Movie 1 is magnified 1.6×). Sphere \
         colour: blue in fluid, brown on the substrate; the red bar is the centroid's path since the start; the strip below \
         plots the centroid's displacement against time.\n"
    );
    for m in &crate::movie::movies(exp) {
        let _ = writeln!(r, "**{}** (`{}`, {} steps)\n\n![{}]({})\n", m.title, m.file, m.steps, m.title, m.file);
    }
    write_atomic(&dir.join("REPORT.md"), r.as_bytes())
}

/// The stochastic policy's training rewards at the right end of Fig 3a.
fn write_training_rewards(r: &mut String, s: &Summary, exp: &Experiment) {
    let _ = writeln!(
        r,
        "\nTraining rewards of the stochastic policy over the last {} episodes in each medium (the right end of Fig 3a):\n",
        exp.switch_every_episodes()
    );
    for (k, v) in &s.final_training_reward {
        let _ = writeln!(r, "- `{k}`: {}", spread(v));
    }
}

/// Words for the kind a comparison is against.
fn against_words(kind: &str) -> String {
    AgentKind::from_name(kind).map_or(kind.to_string(), |k| k.words())
}

/// `+2.67 [1.21, 4.13]`: a mean difference and its 95 % interval.
fn interval(c: &Comparison) -> String {
    match c.paired.ci95 {
        Some((lo, hi)) => format!("{:+.3} [{:+.3}, {:+.3}]", c.paired.mean, lo, hi),
        None => format!("{:+.3}", c.paired.mean),
    }
}

/// `ahead: +2.67 [1.21, 4.13]` — the verdict, then the mean difference and its interval.
fn paired_words(c: &Comparison) -> String {
    format!("{} ({})", c.paired.verdict.word(), interval(c))
}

/// Per-seed values, comma separated.
fn per_seed(s: &Spread) -> String {
    s.per_seed.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(", ")
}

/// The paired table: every comparison of the detecting agent with another kind.
fn write_paired(r: &mut String, s: &Summary, exp: &Experiment) {
    if s.paired.is_empty() {
        return;
    }
    let _ = writeln!(
        r,
        "\n## Does detection pay? Paired comparisons\n\n\
         Each row compares the detecting agent with another kind seed by seed (same seed index, same schedule, same start): \
         the per-seed differences *detecting − other*, their mean, the 95 % interval of the mean from Student's t with n − 1 \
         degrees of freedom (with {} seeds a bootstrap over seeds would be too narrow; see `experiments::stats`), and the \
         verdict: *ahead* or *behind* when the interval excludes 0, *tie* when it contains it. `single` is one PPO policy \
         trained through the same switches without detection; `history` the same, its policy reading its last steps \
         (arm lengths, applied rates, reward) beside its shape; `oracle` one policy per medium told the true medium at every \
         step (the bound on what detection can add), its learners started as the detecting agent's contexts are (a copy at \
         the first switch); `oracle_fresh` the oracle with learners initialised apart. Tests compare final displacements (L); `episode_reward_<medium>` the \
         deterministic episode rewards on the {} fixed initial states. The ratio of means stands beside the paired figures \
         only.\n",
        s.seeds,
        exp.score_states(),
    );
    let _ = writeln!(
        r,
        "| measure | detecting − | per-seed differences | mean [95 % interval] | verdict | ratio of means |\n|---|---|---|---|---|---|"
    );
    for c in &s.paired {
        let ratio = s
            .tests
            .get(&c.measure)
            .and_then(|t| {
                let other = t.of_kind(&c.against)?;
                Some(t.cd.mean / other.mean)
            })
            .or_else(|| {
                let m = c.measure.strip_prefix("episode_reward_")?;
                let cd = s.episode_reward.get(&format!("cd_in_{m}"))?.mean;
                let key = match c.against.strip_suffix("_specialist") {
                    Some(own) if own == m => c.against.clone(),
                    Some(own) => format!("{own}_specialist_in_{m}"),
                    None => format!("{}_in_{m}", c.against),
                };
                Some(cd / s.episode_reward.get(&key)?.mean)
            });
        let ratio = ratio.filter(|q| q.is_finite()).map_or("—".into(), |q| format!("{q:.2}"));
        let diffs: Vec<String> = c.paired.differences.iter().map(|d| format!("{d:+.3}")).collect();
        let _ = writeln!(
            r,
            "| `{}` | {} | {} | {} | **{}** | {ratio} |",
            c.measure,
            against_words(&c.against),
            diffs.join(", "),
            interval(c),
            c.paired.verdict.word(),
        );
    }
    let _ = writeln!(
        r,
        "\nFinal displacement per seed (L; seed indices 0, 1, …) — where a kind's seeds fall in modes, its mean and the \
         intervals above hide them:\n\n| test | kind | per seed |\n|---|---|---|"
    );
    for (name, t) in &s.tests.0 {
        let mut rows: Vec<(String, &Spread)> = vec![("detecting".into(), &t.cd)];
        rows.extend(t.specialists.finals.iter().map(|(m, v)| (against_words(&format!("{m}_specialist")), v)));
        rows.extend(t.baselines().into_iter().map(|(k, v)| (against_words(&k), v)));
        for (kind, v) in rows {
            let _ = writeln!(r, "| `{name}` | {kind} | {} |", per_seed(v));
        }
    }
}

/// The key numbers of an experiment other than the paper's: rewards per agent and medium,
/// detection, and every test's final displacements.
fn write_numbers(r: &mut String, s: &Summary, exp: &Experiment) {
    let names: Vec<&str> = exp.training_media().iter().map(|&m| exp.media()[m].name.as_str()).collect();
    let _ = writeln!(
        r,
        "## Key numbers\n\nDeterministic episode reward ({} fixed initial states, {} steps) of each agent (rows) in each training \
         medium (columns); the detecting agent acts with the context it uses most in that medium during training.\n",
        exp.score_states(),
        exp.episode_steps()
    );
    let _ = writeln!(r, "| agent | {} |\n|---|{}", names.join(" | "), "---|".repeat(names.len()));
    let mut rows = vec![("cd".to_string(), names.iter().map(|m| format!("cd_in_{m}")).collect::<Vec<_>>())];
    for m in &names {
        let keys = names
            .iter()
            .map(|o| if o == m { format!("{m}_specialist") } else { format!("{m}_specialist_in_{o}") })
            .collect();
        rows.push((format!("{m}_specialist"), keys));
    }
    let mut references: Vec<AgentKind> = AgentKind::all(exp).into_iter().filter(|k| k.role().is_reference()).collect();
    references.sort_by_key(|k| k.role().report_rank());
    for baseline in references.iter().map(AgentKind::name) {
        if names.iter().any(|m| s.episode_reward.contains_key(&format!("{baseline}_in_{m}"))) {
            rows.push((baseline.clone(), names.iter().map(|m| format!("{baseline}_in_{m}")).collect()));
        }
    }
    for (agent, keys) in rows {
        let cells: Vec<String> =
            keys.iter().map(|k| s.episode_reward.get(k).map(spread).unwrap_or_else(|| "—".into())).collect();
        let _ = writeln!(r, "| `{agent}` | {} |", cells.join(" | "));
    }
    let per_1e4 = |f: &FalseAlarms| 1e4 * f.count as f64 / f.stationary_steps.max(1) as f64;
    let _ = writeln!(
        r,
        "\n| quantity | measured |\n|---|---|\n\
         | contexts created by the detecting agent (media: {}) | {:?} |\n\
         | training steps acting with the medium's own context | {:.2} % |\n\
         | detection delay during training (steps) | {} |\n\
         | false alarms during training | {} in {} stationary steps ({:.2} per 10⁴) |\n\
         | detection delay, trained agents, every test (steps) | {} |\n\
         | false alarms, trained agents | {} in {} stationary steps ({:.2} per 10⁴) |",
        names.len(),
        s.contexts_created,
        100.0 * s.context_purity.mean,
        delays(&s.training_detection_delay_steps),
        s.training_false_alarms.count,
        s.training_false_alarms.stationary_steps,
        per_1e4(&s.training_false_alarms),
        delays(&s.detection_delay_steps),
        s.false_alarms.count,
        s.false_alarms.stationary_steps,
        per_1e4(&s.false_alarms),
    );
    write_test_finals(r, s, &names);
    write_training_rewards(r, s, exp);
}

/// Every test's final displacements: the detecting agent, each specialist and the baselines
/// trained, its detection delays and false alarms.
fn write_test_finals(r: &mut String, s: &Summary, names: &[&str]) {
    let _ = writeln!(
        r,
        "\nFinal displacement in each test schedule (detecting agent, then each specialist and the baselines trained; the paired comparisons are in the next section):\n"
    );
    let baselines: Vec<String> =
        s.tests.0.first().map_or(vec![], |(_, t)| t.baselines().into_iter().map(|b| b.0).collect());
    let _ = writeln!(
        r,
        "| test | detecting | {}{} | detection delay | false alarms in stationary steps |\n|---|---|{}---|---|",
        names.iter().map(|m| format!("{m} specialist")).collect::<Vec<_>>().join(" | "),
        baselines.iter().map(|b| format!(" | {b}")).collect::<String>(),
        "---|".repeat(names.len() + baselines.len())
    );
    for (name, t) in &s.tests.0 {
        let cells: Vec<String> = names
            .iter()
            .map(|m| t.specialist(m).map_or("—".into(), spread))
            .chain(t.baselines().into_iter().map(|(_, v)| spread(v)))
            .collect();
        let _ = writeln!(
            r,
            "| `{name}` | {} | {} | {} | {} in {} |",
            spread(&t.cd),
            cells.join(" | "),
            delays(&t.detection_delay_steps),
            t.false_alarms.count,
            t.false_alarms.stationary_steps
        );
    }
}

/// The partial-model table: the detecting agent with each model (same seeds).
fn write_ablation(r: &mut String, s: &Summary, exp: &Experiment, timing: Option<&Timing>) {
    if s.partial_models.is_empty() {
        return;
    }
    let _ = writeln!(
        r,
        "\n## Partial models\n\nThe detecting agent with each partial model of the reward `r ~ (L1, L2, dL1/dt, dL2/dt)`, \
         the same {} seed(s) (`{}` is the configured one; the others are `detection.ablation`). `ensemble` is learned from each \
         context's transitions; `polynomial` is a generic Bayesian linear regression; `kinematic` is a linear regression on \
         features that contain the friction law (median and maximum of the sphere velocities) — given physics, not learned. \
         False alarms are per 10⁴ stationary steps (outside the windows switch → detection). The cost is wall time inside \
         the detector during training, from `timing.json` (it differs between runs; everything else is exact).\n",
        s.seeds,
        exp.partial_model_kind().label()
    );
    let _ = writeln!(
        r,
        "| model | contexts per seed | training delay median / p95 / max | missed (training) | false alarms / 10⁴ (training) \
         | test delay median / p95 / max | missed (tests) | false alarms / 10⁴ (tests) | {} | {} | µs per step | fit s per job | share of job time |\n\
         |---|---|---|---|---|---|---|---|{}{}---|---|---|",
        exp.training_media().iter().map(|&m| format!("reward {}", exp.media()[m].name)).collect::<Vec<_>>().join(" | "),
        exp.tests().iter().map(|t| t.name.as_str()).collect::<Vec<_>>().join(" | "),
        "---|".repeat(exp.training_media().len()),
        "---|".repeat(exp.tests().len()),
    );
    let opt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v}"));
    let per_1e4 = |f: &FalseAlarms| 1e4 * f.count as f64 / f.stationary_steps.max(1) as f64;
    for m in &s.partial_models {
        let cost = timing.map(|t| {
            // A detecting job of this model: an ablation job names it, a main job uses the configured one.
            let of_model = |name: &str| {
                Job::from_name(name).is_some_and(|j| {
                    j.kind == AgentKind::ContextDetecting
                        && j.model.unwrap_or(exp.partial_model_kind()).label() == m.model
                })
            };
            let costs: Vec<_> = t.detectors.iter().filter(|(n, _)| of_model(n)).map(|(_, c)| *c).collect();
            let secs: f64 = t.jobs.iter().filter(|(n, _)| of_model(n)).map(|(_, s)| s).sum();
            let obs: u64 = costs.iter().map(|c| c.observations).sum();
            let det: f64 = costs.iter().map(|c| c.seconds).sum();
            let fit: f64 = costs.iter().map(|c| c.fit_seconds).sum();
            let n = costs.len().max(1) as f64;
            (1e6 * (det - fit) / obs.max(1) as f64, fit / n, det / secs.max(1e-9))
        });
        let (us, fit, share) = match cost {
            Some((us, fit, share)) if share.is_finite() && share > 0.0 => {
                (format!("{us:.1}"), format!("{fit:.1}"), format!("{:.1} %", 100.0 * share))
            }
            _ => ("—".into(), "—".into(), "—".into()),
        };
        let d = |x: &Delays| format!("{} / {} / {}", opt(x.median), opt(x.p95), opt(x.max));
        let fd = |k: &str| m.final_displacement.get(k).map(spread).unwrap_or_else(|| "—".into());
        let _ = writeln!(
            r,
            "| `{}` | {:?} | {} | {} | {:.2} | {} | {} | {:.2} | {} | {} | {us} | {fit} | {share} |",
            m.model,
            m.contexts_created,
            d(&m.training_detection_delay_steps),
            m.training_detection_delay_steps.missed,
            per_1e4(&m.training_false_alarms),
            d(&m.detection_delay_steps),
            m.detection_delay_steps.missed,
            per_1e4(&m.false_alarms),
            m.episode_reward.0.iter().map(|(_, v)| spread(v)).collect::<Vec<_>>().join(" | "),
            exp.tests().iter().map(|t| fd(&t.name)).collect::<Vec<_>>().join(" | "),
        );
    }
    let _ = writeln!(
        r,
        "\n`µs per step`: detector time minus fitting, per observed transition (predictions of every context's model, \
         the statistics, the models' online updates); `fit s per job`: seconds fitting ensembles per detecting job; \
         `share`: detector time over the jobs' wall time."
    );
}
