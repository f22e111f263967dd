//! `REPORT.md`: the paper's numbers next to the measured ones, how they compare, the
//! partial-model table, the figures and the movies — written from `summary.json`,
//! `config.toml` and `timing.json` alone (by [`crate::figures::draw_all`]).

use std::fmt::Write as _;
use std::path::Path;

use crate::ExperimentError;
use crate::agent::AgentKind;
use crate::config::ExperimentConfig;
use crate::fsio::write_atomic;
use crate::outputs::{Delays, Spread, Summary};
use crate::records::{Job, Timing};

/// What the paper reports (Zou et al. 2023: Figs 3a, 4a and the detection delays of its text),
/// quoted in the table and in the comparisons.
mod paper {
    /// Episode reward on friction (Fig 3a).
    pub const FRICTION_REWARD: &str = "≈ 2";
    /// Episode reward in the fluid (Fig 3a).
    pub const FLUID_REWARD: &str = "≈ 0.1";
    /// Detection delay after a switch, steps.
    pub const DELAY: &str = "3–7";
    /// The same, as a range.
    pub const DELAY_RANGE: std::ops::RangeInclusive<f64> = 3.0..=7.0;
    /// Fig 4a: detecting agent over the fluid specialist.
    pub const FIG4A_OVER_FLUID: &str = "≈ 6";
    /// Fig 4a: detecting agent over the friction specialist.
    pub const FIG4A_OVER_FRICTION: &str = "≈ 2";
}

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
pub(crate) fn write_report(
    dir: &Path,
    s: &Summary,
    cfg: &ExperimentConfig,
    timing: Option<&Timing>,
) -> Result<(), ExperimentError> {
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
        "Zou et al., *Adaptive micro-locomotion in a dynamically changing environment via context detection*, CNSNS 2023.\n\
         Every number and figure below was produced by the run whose configuration is `config.toml` in this folder \
         ({} seeds per agent kind, {} training episodes of {} steps each, switching medium every {} episodes for the detecting agent). \
         Spreads are sample standard deviations over seeds.\n",
        s.seeds, s.episodes, cfg.training.episode_steps, cfg.training.switch_every_episodes
    );
    if let Some(t) = timing {
        let per_job: f64 = t.jobs.iter().map(|j| j.1).sum::<f64>() / t.jobs.len().max(1) as f64;
        let _ = writeln!(
            r,
            "**Wall time**: {:.1} min for everything on {} worker thread(s) ({} jobs, {:.0} s per job on average{}).\n",
            t.total_seconds / 60.0,
            t.threads,
            t.jobs.len(),
            per_job,
            if t.resumed.is_empty() {
                String::new()
            } else {
                format!("; {} jobs loaded from an earlier run", t.resumed.len())
            }
        );
    }
    let er = |k: &str| s.episode_reward.get(k).map(spread).unwrap_or_else(|| "—".into());
    let _ = writeln!(r, "## Key numbers\n\n| figure | quantity | paper | measured |\n|---|---|---|---|");
    let rows = [
        (
            "3a",
            "episode reward on friction, detecting agent (deterministic, 100 fixed states)",
            paper::FRICTION_REWARD,
            er("cd_in_friction"),
        ),
        ("3a", "episode reward in the fluid, detecting agent", paper::FLUID_REWARD, er("cd_in_viscous")),
        ("3a", "episode reward, friction specialist on friction", paper::FRICTION_REWARD, er("friction_specialist")),
        ("3a", "episode reward, fluid specialist in the fluid", paper::FLUID_REWARD, er("viscous_specialist")),
        (
            "3a",
            "episode reward, fluid specialist on friction",
            "< 0 (moves backwards)",
            er("viscous_specialist_in_friction"),
        ),
        (
            "3a",
            "episode reward, friction specialist in the fluid",
            "< 0 (moves backwards)",
            er("friction_specialist_in_viscous"),
        ),
        ("3a", "contexts created by the detecting agent", "2", format!("{:?}", s.contexts_created)),
        (
            "3a",
            "training steps acting with the medium's own context",
            "—",
            format!("{:.2} %", 100.0 * s.context_purity.mean),
        ),
        ("—", "detection delay, trained agents, Figs 4a/4b/5 (steps)", paper::DELAY, delays(&s.detection_delay_steps)),
        (
            "—",
            "false alarms, trained agents",
            "—",
            format!("{} in {} stationary steps", s.false_alarms.count, s.false_alarms.stationary_steps),
        ),
        ("—", "detection delay during training (steps)", paper::DELAY, delays(&s.training_detection_delay_steps)),
        (
            "—",
            "false alarms during training",
            "—",
            format!(
                "{} in {} stationary steps",
                s.training_false_alarms.count, s.training_false_alarms.stationary_steps
            ),
        ),
    ];
    for (f, q, p, m) in rows {
        let _ = writeln!(r, "| {f} | {q} | {p} | {m} |");
    }
    for (name, t, paper_v, paper_f) in [
        ("4a", &s.fig4a, paper::FIG4A_OVER_FLUID, paper::FIG4A_OVER_FRICTION),
        ("4b", &s.fig4b, "fluid specialist ends < 0", "> 1, smaller than in 4a"),
        ("5", &s.fig5, "> 1 (detecting agent ahead)", "> 1 (detecting agent ahead)"),
    ] {
        let _ = writeln!(
            r,
            "| {name} | final displacement: detecting / fluid specialist / friction specialist | — | {} / {} / {} |",
            spread(&t.cd),
            spread(&t.viscous_specialist),
            spread(&t.friction_specialist)
        );
        let ratio = |q: f64, specialist: &Spread| {
            if specialist.mean <= 0.0 { format!("{q:.2} (the specialist moves backwards)") } else { format!("{q:.2}") }
        };
        let _ = writeln!(
            r,
            "| {name} | detecting ÷ fluid specialist | {paper_v} | {} |",
            ratio(t.cd_over_viscous, &t.viscous_specialist)
        );
        let _ = writeln!(
            r,
            "| {name} | detecting ÷ friction specialist | {paper_f} | {} |",
            ratio(t.cd_over_friction, &t.friction_specialist)
        );
    }
    let _ = writeln!(
        r,
        "\nTraining rewards of the stochastic policy over the last {} episodes in each medium (the right end of Fig 3a):\n",
        cfg.training.switch_every_episodes
    );
    for (k, v) in &s.final_training_reward {
        let _ = writeln!(r, "- `{k}`: {}", spread(v));
    }
    let _ = writeln!(r, "\n## How the measured values compare\n");
    let check = |ok: bool| if ok { "agrees" } else { "differs" };
    let fr = s.episode_reward.get("cd_in_friction").map_or(f64::NAN, |v| v.mean);
    let vr = s.episode_reward.get("cd_in_viscous").map_or(f64::NAN, |v| v.mean);
    let _ = writeln!(
        r,
        "- Gait quality (Fig 3a): the detecting agent earns {fr:.2} per episode on friction and {vr:.3} in the fluid; the paper reports {} and {} — {} in order of magnitude and in the ≈ 20× ratio between media ({:.0}× here).",
        paper::FRICTION_REWARD,
        paper::FLUID_REWARD,
        check((0.5..8.0).contains(&fr) && (0.03..0.3).contains(&vr)),
        fr / vr
    );
    let med = s.detection_delay_steps.median.unwrap_or(f64::NAN);
    let _ = writeln!(
        r,
        "- Detection (paper: {} steps): median {med} steps after a switch — {}.",
        paper::DELAY,
        check(paper::DELAY_RANGE.contains(&med))
    );
    let _ = writeln!(
        r,
        "- Fig 4a: the detecting agent travels {:.2}× as far as the fluid specialist (paper {}) and {:.2}× the friction specialist (paper {}). The ratios depend on how far each specialist moves in the medium it was not trained for, which differs between our agents and the paper's (see the episode rewards of the specialists in the other medium above).",
        s.fig4a.cd_over_viscous,
        paper::FIG4A_OVER_FLUID,
        s.fig4a.cd_over_friction,
        paper::FIG4A_OVER_FRICTION
    );
    let _ = writeln!(
        r,
        "- Fig 4b: the fluid specialist ends at {:.2} (paper: below zero) — {}.",
        s.fig4b.viscous_specialist.mean,
        check(s.fig4b.viscous_specialist.mean < 0.0)
    );
    for (name, t) in [("4b", &s.fig4b), ("5", &s.fig5)] {
        let ahead = t.cd.mean > t.viscous_specialist.mean && t.cd.mean > t.friction_specialist.mean;
        let _ = writeln!(
            r,
            "- Fig {name}: the detecting agent ends at {:.2}, the fluid specialist at {:.2}, the friction specialist at {:.2}; \
             the paper has the detecting agent ahead of both — {}.",
            t.cd.mean,
            t.viscous_specialist.mean,
            t.friction_specialist.mean,
            if ahead {
                "agrees".to_string()
            } else {
                let who = if t.friction_specialist.mean >= t.viscous_specialist.mean { "friction" } else { "fluid" };
                format!("differs: the {who} specialist ends ahead")
            }
        );
    }
    write_ablation(&mut r, s, cfg, timing);
    let _ = writeln!(r, "\n## Figures\n");
    for (f, cap) in [
        ("fig3a", "Fig 3a — training curves (moving mean, range over seeds shaded)"),
        ("fig3b", "Fig 3b — swimming gait of the detecting agent in the fluid"),
        ("fig3c", "Fig 3c — crawling gait of the detecting agent on friction"),
        ("fig4a", "Fig 4a — periodic switching (paper: 10 % friction)"),
        ("fig4b", "Fig 4b — periodic switching (paper: 50 % friction)"),
        ("fig5", "Fig 5 — non-periodic switching"),
    ] {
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
    for m in &crate::run::MOVIES {
        let _ = writeln!(r, "**{}** (`{}`, {} steps)\n\n![{}]({})\n", m.title, m.file, m.steps, m.title, m.file);
    }
    write_atomic(&dir.join("REPORT.md"), r.as_bytes())
}

/// The partial-model table: the detecting agent with each model (same seeds).
fn write_ablation(r: &mut String, s: &Summary, cfg: &ExperimentConfig, timing: Option<&Timing>) {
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
        cfg.detection.partial_model.label()
    );
    let _ = writeln!(
        r,
        "| model | contexts per seed | training delay median / p95 / max | missed (training) | false alarms / 10⁴ (training) \
         | test delay median / p95 / max | missed (tests) | false alarms / 10⁴ (tests) | reward fluid | reward friction \
         | Fig 4a | Fig 4b | Fig 5 | µs per step | fit s per job | share of job time |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let opt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v}"));
    let per_1e4 = |f: &crate::outputs::FalseAlarms| 1e4 * f.count as f64 / f.stationary_steps.max(1) as f64;
    for m in &s.partial_models {
        let cost = timing.map(|t| {
            // A detecting job of this model: an ablation job names it, a main job uses the configured one.
            let of_model = |name: &str| {
                Job::from_name(name).is_some_and(|j| {
                    j.kind == AgentKind::ContextDetecting
                        && j.model.unwrap_or(cfg.detection.partial_model).label() == m.model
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
        let d = |x: &crate::outputs::Delays| format!("{} / {} / {}", opt(x.median), opt(x.p95), opt(x.max));
        let fd = |k: &str| m.final_displacement.get(k).map(spread).unwrap_or_else(|| "—".into());
        let _ = writeln!(
            r,
            "| `{}` | {:?} | {} | {} | {:.2} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {us} | {fit} | {share} |",
            m.model,
            m.contexts_created,
            d(&m.training_detection_delay_steps),
            m.training_detection_delay_steps.missed,
            per_1e4(&m.training_false_alarms),
            d(&m.detection_delay_steps),
            m.detection_delay_steps.missed,
            per_1e4(&m.false_alarms),
            spread(&m.episode_reward_viscous),
            spread(&m.episode_reward_friction),
            fd("fig4a"),
            fd("fig4b"),
            fd("fig5"),
        );
    }
    let _ = writeln!(
        r,
        "\n`µs per step`: detector time minus fitting, per observed transition (predictions of every context's model, \
         the statistics, the models' online updates); `fit s per job`: seconds fitting ensembles per detecting job; \
         `share`: detector time over the jobs' wall time."
    );
}
