//! The paper's key numbers in `REPORT.md`: what Zou et al. report next to what was measured,
//! and how the two compare (for an experiment of the paper's shape: its media and its tests).

use std::fmt::Write as _;

use super::{against_words, delays, paired_words, per_seed, spread, write_training_rewards};
use crate::config::Experiment;
use crate::outputs::{Delays, FalseAlarms, References, Spread, Summary, TestSummary};

/// What the paper reports (Zou et al. 2023: Figs 3a, 4a and the detection delays of its text),
/// quoted in the table and in the comparisons.
mod claims {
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

/// Whether the experiment is the paper's: media `viscous` and `friction`, tests `fig4a`, `fig4b`,
/// `fig5` (its report then quotes the paper's numbers).
pub(super) fn paper_shaped(exp: &Experiment) -> bool {
    let media: Vec<&str> = exp.training_media().iter().map(|&m| exp.media()[m].name.as_str()).collect();
    let tests: Vec<&str> = exp.tests().iter().map(|t| t.name.as_str()).collect();
    media == ["viscous", "friction"] && tests == ["fig4a", "fig4b", "fig5"]
}

fn empty_test() -> TestSummary {
    TestSummary {
        cd: Spread::of(vec![f64::NAN]),
        specialists: Default::default(),
        references: References::default(),
        detection_delay_steps: Delays { median: None, p95: None, max: None, all: vec![], missed: 0 },
        false_alarms: FalseAlarms::default(),
    }
}

/// The paper's key numbers next to the measured ones, and how they compare.
pub(super) fn write_paper_numbers(r: &mut String, s: &Summary, exp: &Experiment) {
    write_key_numbers(r, s, exp.training_media().len());
    write_final_displacements(r, s);
    write_training_rewards(r, s, exp);
    write_agreements(r, s);
    for (name, test) in [("4a", "fig4a"), ("4b", "fig4b"), ("5", "fig5")] {
        write_fig_verdict(r, s, name, test);
    }
}

/// The test `name`'s summary (an empty one if the run has no such test).
fn test_of(s: &Summary, name: &str) -> TestSummary {
    s.tests.get(name).cloned().unwrap_or_else(empty_test)
}

/// The final displacements of `t`'s specialist in `m` (NaN if it has none).
fn specialist_of(t: &TestSummary, m: &str) -> Spread {
    t.specialist(m).cloned().unwrap_or_else(|| Spread::of(vec![f64::NAN]))
}

/// The seeds whose detecting agent opened more contexts in training than there are training
/// media (`media`): each extra context is a false alarm, one the stationary count can miss (it
/// opens within a switch's detection window). Words for the report: `0 seeds` or `2 seeds
/// (7, 9)`.
fn spurious_contexts(s: &Summary, media: usize) -> String {
    let seeds: Vec<String> =
        s.contexts_created.iter().enumerate().filter(|(_, n)| **n > media).map(|(i, _)| i.to_string()).collect();
    match seeds.len() {
        0 => "0 seeds".into(),
        n => format!("{n} seed{} ({})", if n == 1 { "" } else { "s" }, seeds.join(", ")),
    }
}

/// The key numbers' table: Fig 3a's rewards and contexts, the detections and false alarms.
fn write_key_numbers(r: &mut String, s: &Summary, media: usize) {
    let er = |k: &str| s.episode_reward.get(k).map(spread).unwrap_or_else(|| "—".into());
    let _ = writeln!(r, "## Key numbers\n\n| figure | quantity | paper | measured |\n|---|---|---|---|");
    let rows = [
        (
            "3a",
            "episode reward on friction, detecting agent (deterministic, 100 fixed states)",
            claims::FRICTION_REWARD,
            er("cd_in_friction"),
        ),
        ("3a", "episode reward in the fluid, detecting agent", claims::FLUID_REWARD, er("cd_in_viscous")),
        ("3a", "episode reward, friction specialist on friction", claims::FRICTION_REWARD, er("friction_specialist")),
        ("3a", "episode reward, fluid specialist in the fluid", claims::FLUID_REWARD, er("viscous_specialist")),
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
        ("—", "detection delay, trained agents, Figs 4a/4b/5 (steps)", claims::DELAY, delays(&s.detection_delay_steps)),
        (
            "—",
            "false alarms, trained agents",
            "—",
            format!("{} in {} stationary steps", s.false_alarms.count, s.false_alarms.stationary_steps),
        ),
        ("—", "detection delay during training (steps)", claims::DELAY, delays(&s.training_detection_delay_steps)),
        (
            "—",
            "false alarms during training",
            "—",
            format!(
                "{} in {} stationary steps; a context no medium needs opened in {}",
                s.training_false_alarms.count,
                s.training_false_alarms.stationary_steps,
                spurious_contexts(s, media)
            ),
        ),
    ];
    for (f, q, p, m) in rows {
        let _ = writeln!(r, "| {f} | {q} | {p} | {m} |");
    }
}

/// The key numbers' rows of Figs 4a, 4b and 5: every kind's final displacement, and the
/// detecting agent's paired verdicts against each.
fn write_final_displacements(r: &mut String, s: &Summary) {
    let (fig4a, fig4b, fig5) = (test_of(s, "fig4a"), test_of(s, "fig4b"), test_of(s, "fig5"));
    for (name, test, t, paper_claim) in [
        (
            "4a",
            "fig4a",
            &fig4a,
            format!("ahead of both ({} fluid, {} friction)", claims::FIG4A_OVER_FLUID, claims::FIG4A_OVER_FRICTION),
        ),
        ("4b", "fig4b", &fig4b, "ahead of both; fluid specialist ends < 0".to_string()),
        ("5", "fig5", &fig5, "ahead of both".to_string()),
    ] {
        let finals: Vec<String> = [Some(&t.cd), t.specialist("viscous"), t.specialist("friction")]
            .into_iter()
            .flatten()
            .chain(t.baselines().into_iter().map(|(_, v)| v))
            .map(spread)
            .collect();
        let _ = writeln!(r, "| {name} | final displacement: {} | — | {} |", final_names(t), finals.join(" / "));
        let verdicts: Vec<String> = s
            .paired
            .iter()
            .filter(|c| c.measure == test)
            .map(|c| format!("{} {}", c.paired.verdict.relation(), against_words(&c.against)))
            .collect();
        let _ = writeln!(
            r,
            "| {name} | detecting agent against each kind, paired over seeds (95 % t interval; table below) | {paper_claim} | {} |",
            if verdicts.is_empty() { "—".to_string() } else { format!("detecting {}", verdicts.join("; ")) }
        );
    }
}

/// How the measured values compare with the paper's: gaits, detection, Figs 4a and 4b.
fn write_agreements(r: &mut String, s: &Summary) {
    let (fig4a, fig4b) = (test_of(s, "fig4a"), test_of(s, "fig4b"));
    let sp = specialist_of;
    let _ = writeln!(r, "\n## How the measured values compare\n");
    let check = |ok: bool| if ok { "agrees" } else { "differs" };
    let fr = s.episode_reward.get("cd_in_friction").map_or(f64::NAN, |v| v.mean);
    let vr = s.episode_reward.get("cd_in_viscous").map_or(f64::NAN, |v| v.mean);
    let _ = writeln!(
        r,
        "- Gait quality (Fig 3a): the detecting agent earns {fr:.2} per episode on friction and {vr:.3} in the fluid; the paper reports {} and {} — {} in order of magnitude and in the ≈ 20× ratio between media ({:.0}× here).",
        claims::FRICTION_REWARD,
        claims::FLUID_REWARD,
        check((0.5..8.0).contains(&fr) && (0.03..0.3).contains(&vr)),
        fr / vr
    );
    let med = s.detection_delay_steps.median.unwrap_or(f64::NAN);
    let _ = writeln!(
        r,
        "- Detection (paper: {} steps): median {med} steps after a switch — {}.",
        claims::DELAY,
        check(claims::DELAY_RANGE.contains(&med))
    );
    let _ = writeln!(
        r,
        "- Fig 4a, as the paper states it (the detecting agent {} the fluid and {} the friction specialist): ratios of means {:.2} and {:.2}. A ratio of means hides the fluid specialist's modes (per seed {}); the paired comparisons below are the measure.",
        claims::FIG4A_OVER_FLUID,
        claims::FIG4A_OVER_FRICTION,
        fig4a.cd_over("viscous"),
        fig4a.cd_over("friction"),
        per_seed(&sp(&fig4a, "viscous")),
    );
    let below = sp(&fig4b, "viscous").per_seed.iter().filter(|v| **v < 0.0).count();
    let _ = writeln!(
        r,
        "- Fig 4b: the fluid specialist ends at {:.2} on average (paper: below zero) — {} for the mean; per seed {below} of {} end below zero ({}).",
        sp(&fig4b, "viscous").mean,
        check(sp(&fig4b, "viscous").mean < 0.0),
        sp(&fig4b, "viscous").per_seed.len(),
        per_seed(&sp(&fig4b, "viscous")),
    );
}

/// Fig `name`'s verdict sentence: the detecting agent against each kind, and whether the
/// paper's claim (ahead of both specialists) holds.
fn write_fig_verdict(r: &mut String, s: &Summary, name: &str, test: &str) {
    let pair = |test: &str, against: &str| s.comparison(test, against);
    let of = |k: &str| pair(test, k).map_or("—".to_string(), paired_words);
    let specialists = ["viscous_specialist", "friction_specialist"];
    let verdict_of = |k: &str| pair(test, k).map(|c| c.paired.verdict);
    let who = |v: crate::stats::Verdict| {
        specialists
            .iter()
            .filter(|k| verdict_of(k) == Some(v))
            .map(|k| against_words(k))
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let judged = if specialists.iter().all(|k| verdict_of(k) == Some(crate::stats::Verdict::Ahead)) {
        // The sign is the claim; its size stands in the paper's column of the table above.
        let ratio = |m: &str| s.tests.get(test).map_or(f64::NAN, |t| t.cd_over(m));
        format!(
            "the sign agrees; the size is {:.2}× the friction specialist's and {:.2}× the fluid specialist's final displacement (ratio of means)",
            ratio("friction"),
            ratio("viscous")
        )
    } else if !who(crate::stats::Verdict::Behind).is_empty() {
        format!("differs: behind the {}", who(crate::stats::Verdict::Behind))
    } else if !who(crate::stats::Verdict::Tie).is_empty() {
        format!("not shown: a tie with the {}", who(crate::stats::Verdict::Tie))
    } else {
        "undetermined (one seed)".to_string()
    };
    let _ = writeln!(
        r,
        "- Fig {name}, detecting agent − friction specialist: {}; − fluid specialist: {}; − one policy without detection (`single`): {}; − one policy with memory (`history`): {}; − oracle: {}. The paper has the detecting agent ahead of both specialists — {}.",
        of("friction_specialist"),
        of("viscous_specialist"),
        of("single"),
        of("history"),
        of("oracle"),
        judged
    );
}

/// The kinds a test's final displacements list, in order.
fn final_names(t: &TestSummary) -> String {
    let mut names = vec!["detecting"];
    names.extend(t.specialists.finals.iter().map(|(m, _)| {
        if m == "viscous" {
            "fluid specialist"
        } else if m == "friction" {
            "friction specialist"
        } else {
            m.as_str()
        }
    }));
    let baselines: Vec<String> = t.baselines().into_iter().map(|(k, _)| against_words(&k)).collect();
    names.extend(baselines.iter().map(String::as_str));
    names.join(" / ")
}
