//! The seeds' table and the two verdicts of a planar study, read from the reports the seeds
//! wrote (so that a resumed run and a fresh one tabulate the same printed numbers).

use super::SeedOutcome;
use crate::stats::t_975;
use crate::world::target::TestSummary;

/// One seed's row: what its training report and its test printed.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRow {
    /// The seed.
    pub seed: u64,
    /// Courses of 32 its last training-time test reached.
    pub last_reached: Option<u64>,
    /// Courses of the 48 of seed 4242 it reached at the end of training.
    pub held_reached: u64,
    /// Its test.
    pub test: TestSummary,
}

impl SeedRow {
    /// The row of a seed's outcome.
    pub fn of(o: &SeedOutcome) -> Self {
        Self::from_reports(o.seed, &o.train, o.summary)
    }

    /// The row of seed `seed` from its training report and its test's summary.
    pub fn from_reports(seed: u64, train: &str, test: TestSummary) -> Self {
        // The learning curve's last line: `update env_steps train_return test_reached …` (the
        // courses' lines begin with a bearing, the curves' with a name).
        let last_reached = train
            .lines()
            .rfind(|l| l.split(' ').next().is_some_and(|u| u.parse::<u64>().is_ok()))
            .and_then(|l| l.split(' ').nth(3)?.parse::<f64>().ok())
            .map(|share| (share * 32.0).round() as u64);
        let mut held = 0;
        let mut on = false;
        for l in train.lines() {
            if l.starts_with("# test courses") {
                on = true;
            } else if l.starts_with('#') {
                on = false;
            } else if on && l.split(' ').nth(1).is_some_and(|at| at != "-") {
                held += 1;
            }
        }
        Self { seed, last_reached, held_reached: held, test }
    }
}

/// The test summary a test report's `summary` line prints, if it has one.
///
/// ```text
/// summary reached=94 of=100 success=0.940 speed=0.24210 time_ratio=1.166
/// ```
pub(crate) fn parse_summary_line(report: &str) -> Option<TestSummary> {
    let line = report.lines().find(|l| l.starts_with("summary "))?;
    let field = |key: &str| line.split(' ').find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='));
    let opt = |key: &str| -> Option<Option<f64>> {
        let v = field(key)?;
        if v == "-" { Some(None) } else { v.parse().ok().map(Some) }
    };
    Some(TestSummary {
        reached: field("reached")?.parse().ok()?,
        of: field("of")?.parse().ok()?,
        speed: opt("speed")?,
        time_ratio: opt("time_ratio")?,
    })
}

/// The two verdicts over the seeds (docs/preregistration-planar.md).
#[derive(Debug, Clone, PartialEq)]
pub struct Verdicts {
    /// Mean success and its 95 % t interval.
    pub success: (f64, f64, f64),
    /// Seeds at or above 0.95.
    pub at_target: usize,
    /// P1: the mean success ≥ 0.95 (`firm` when the interval's lower end is too).
    pub p1: &'static str,
    /// Mean time ratio over the seeds that reached a course, its interval, their count and the
    /// largest (`None` if none did).
    pub time_ratio: Option<((f64, f64, f64), usize, f64)>,
    /// P2: every seed's time ratio ≤ 2.
    pub p2: Option<&'static str>,
}

/// Mean and 95 % t interval of `x` (a point for one value).
fn mean_interval(x: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let half = if x.len() > 1 {
        let ss: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
        t_975(x.len() - 1) * (ss / (n - 1.0)).sqrt() / n.sqrt()
    } else {
        0.0
    };
    (mean, mean - half, mean + half)
}

/// The verdicts of the rows (module documentation of [`crate::planar`]); success is each row's
/// printed share, the time ratio its printed value.
///
/// ```
/// use experiments::planar::{SeedRow, verdicts};
/// use experiments::world::target::TestSummary;
/// let row = |seed: u64, reached: usize, ratio: Option<f64>| SeedRow {
///     seed, last_reached: None, held_reached: 0,
///     test: TestSummary { reached, of: 100, speed: ratio.map(|_| 0.2), time_ratio: ratio },
/// };
/// let v = verdicts(&[row(1, 100, Some(1.2)), row(2, 96, Some(1.4))]);
/// assert_eq!((v.p1, v.at_target, v.p2), ("holds", 2, Some("holds")));
/// assert_eq!(verdicts(&[row(1, 0, None)]).p2, None);
/// ```
pub fn verdicts(rows: &[SeedRow]) -> Verdicts {
    let success: Vec<f64> = rows.iter().map(|r| (r.test.success() * 1000.0).round() / 1000.0).collect();
    let s = mean_interval(&success);
    let p1 = match (s.0 >= 0.95, s.1 >= 0.95) {
        (true, true) => "holds, firm",
        (true, false) => "holds",
        _ => "fails",
    };
    let ratios: Vec<f64> = rows.iter().filter_map(|r| r.test.time_ratio).collect();
    let time_ratio = (!ratios.is_empty())
        .then(|| (mean_interval(&ratios), ratios.len(), ratios.iter().copied().fold(0.0, f64::max)));
    let p2 = time_ratio.map(|(_, _, worst)| if worst <= 2.0 { "holds" } else { "fails" });
    Verdicts { success: s, at_target: success.iter().filter(|&&x| x >= 0.95).count(), p1, time_ratio, p2 }
}

/// `summary.md`: a title, the seeds' table and the verdicts' table.
pub fn summary_markdown(label: &str, rows: &[SeedRow]) -> String {
    let courses = rows.first().map_or(0, |r| r.test.of);
    let mut s = format!("# {label}: {} seeds\n\n", rows.len());
    s += &format!(
        "| seed | last training test, reached (of 32) | seed 4242, reached (of 48) | test courses reached (of {courses}) | learned speed v | time / straight-line time |\n"
    );
    s += "|---|---|---|---|---|---|\n";
    let show = |x: Option<f64>, digits: usize| x.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    for r in rows {
        let last = r.last_reached.map_or("-".to_string(), |v| v.to_string());
        s += &format!(
            "| {} | {last} | {} | {} | {} | {} |\n",
            r.seed,
            r.held_reached,
            r.test.reached,
            show(r.test.speed, 5),
            show(r.test.time_ratio, 3)
        );
    }
    let v = verdicts(rows);
    s += "\n| claim | mean over seeds [95 % t] | seeds | verdict |\n|---|---|---|---|\n";
    let (m, lo, hi) = v.success;
    s += &format!(
        "| P1 success ≥ 0.95 | {m:.3} [{lo:.3}, {hi:.3}] | {} of {} at or above 0.95 | **{}** |\n",
        v.at_target,
        rows.len(),
        v.p1
    );
    if let (Some(((m, lo, hi), n, worst)), Some(p2)) = (v.time_ratio, v.p2) {
        s += &format!(
            "| P2 time / straight-line time ≤ 2 in every seed that reached a course | {m:.3} [{lo:.3}, {hi:.3}] | {n} seeds reached a course; the largest {worst:.3} | **{p2}** |\n"
        );
    }
    s
}
