//! The held-out benchmark: the claims of docs/preregistration.md, tested on conditions no rule or
//! constant was developed on, from many random starts, with the statistics declared first.
//!
//! **Starts.** Each condition is a test of `[[evaluation.tests]]`, driven frozen (deterministic
//! actions, detector live, no learning) by every trained agent from `starts` random starts:
//! start `j`'s initial arm lengths are drawn uniformly in `[L_min, L_max]` and its noise streams
//! seeded from [`Stream::StudyStart`]`(j)` of the study's `seed`; for a course through one
//! interface line at `x = b`, the front sphere starts at `b − δ`, `δ ~ U[lo, hi]` from
//! [`Stream::StartPlace`]`(j)`. Every agent meets the same starts (common random numbers).
//!
//! **Measures** of one drive:
//!
//! * *displacement* — the centroid's, less what a background flow carried it (`Σ (r_t − a_t)`
//!   with `a_t` the step's advection; the plain displacement without a flow);
//! * *per-medium efficiency* — every step belongs to the contact class, on the substrate or in
//!   the fluid, of most of the robot's spheres during it; `E = mean_c D_c / (n_c ρ_c)` over the
//!   classes met, with `D_c` the displacement earned in class `c`'s `n_c` steps and `ρ_c` the
//!   per-step reward of the specialist of the first training medium of that class (its
//!   deterministic episode reward, mean over its seeds). 1 means "as good as each specialist at
//!   home", whatever the medium's scale.
//!
//! **The unit is the seed** (what was trained at random): a kind's value at a seed is its mean
//! over the starts. A claim compares kinds `a` and `b` paired over seeds, `d_i = a_i − b_i`:
//!
//! * `ahead` — the one-sided exact signed-rank test ([`Wilcoxon::p_greater`]) of `d_i`;
//! * `noninferior` with margin `m` — the same test of `d_i + m·|b̄|` (`a` no worse than `b` by
//!   more than `m` of `b`'s mean).
//!
//! Over `every` condition the claim is an intersection–union test: it holds only if it holds in
//! each condition, so its p is the largest of the conditions' and its row shows the worst
//! condition. `pooled`, the test runs on each seed's mean over the conditions. The claims are
//! one family: their p-values are adjusted by Holm's method ([`holm`]), and a claim holds when
//! its adjusted p is below the level. Beside every test, the 95 % Student-t interval of the mean
//! of `d_i` (unshifted).
//!
//! **Outputs.** `study.csv` has a row per claim (`part = claim`) and, for each condition and
//! each pair of kinds a claim names, a row per measure (`part = condition`: the difference, its
//! interval, the two-sided signed-rank p, unadjusted — a description, not a test of the family).
//! `study-seeds.csv` holds every value behind them: per condition, kind and seed, the means over
//! the starts (and for a detecting kind the contexts opened and the steps with an untrusted
//! model); `study-starts.csv` every start. `kinds` limits the kinds driven (default: all). The figure draws, per condition, each kind's seeds as
//! points.
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::heldout`].

use std::fmt::Write as _;
use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde_json::Value;

mod figure;

use super::{Findings, ReadError, RowCells, RowReader, Study, TrainedAgents, num, rows_of};
use crate::ExperimentError;
use crate::agent::{Start, StartAt, drive_from};
use crate::config::study::heldout::{Claim, ClaimTest, Condition, HeldoutPlan, Measure, Over};
use crate::fsio::write_atomic;
use crate::jobs::AgentKind;
use crate::seeds::{self, Stream};
use crate::stats::{Paired, Wilcoxon, holm};

/// What one drive measured.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Drive {
    /// Displacement less the flow's advection.
    displacement: f64,
    /// Per contact class (fluid, substrate): displacement and steps.
    by_class: [(f64, u64); 2],
    /// Contexts the detector opened.
    opened: u32,
    /// Steps acted with an untrusted model (every step without a detector).
    untrusted: u64,
}

impl Drive {
    fn efficiency(&self, rate: [f64; 2]) -> f64 {
        let [fluid, substrate] = self.by_class;
        super::per_medium_efficiency([fluid.0, substrate.0], [fluid.1, substrate.1], rate)
    }
    fn measure(&self, m: Measure, rate: [f64; 2]) -> f64 {
        match m {
            Measure::Displacement => self.displacement,
            Measure::Efficiency => self.efficiency(rate),
        }
    }
}

/// The start `j` of `condition` (see the module documentation).
///
/// ```
/// use experiments::config::{ExperimentConfig, TestDef};
/// use experiments::config::study::heldout::Condition;
/// use experiments::agent::StartAt;
/// use experiments::studies::heldout::start_of;
/// let exp = ExperimentConfig::default().check().unwrap();
/// let course = Condition { test: exp.tests()[0].clone(), distance: Some((2.3, 0.2, 3.0)) };
/// for j in 0..50 {
///     let StartAt::Front(x) = start_of(&course, &exp, 7, j).at else { unreachable!() };
///     assert!((2.3 - 3.0..=2.3 - 0.2).contains(&x));
/// }
/// assert_eq!(start_of(&course, &exp, 7, 3), start_of(&course, &exp, 7, 3), "seeded");
/// assert_ne!(start_of(&course, &exp, 7, 3).seed, start_of(&course, &exp, 7, 4).seed);
/// ```
pub fn start_of(condition: &Condition, exp: &crate::config::Experiment, seed: u64, j: u64) -> Start {
    let state = seeds::derive(seed, Stream::StudyStart(j));
    match condition.distance {
        None => Start::of_tests(exp, state),
        Some((line, lo, hi)) => {
            let mut rng = Pcg64::seed_from_u64(seeds::derive(seed, Stream::StartPlace(j)));
            let d = lo + (hi - lo) * rng.random::<f64>();
            Start { seed: state, at: StartAt::Front(line - d) }
        }
    }
}

/// The contact class of the step: 1 (substrate) when most spheres were on the substrate.
fn class_of(contacts: &[microbot_physics::Contact]) -> usize {
    usize::from(2 * contacts.iter().filter(|c| c.on_substrate()).count() > contacts.len())
}

/// `ρ_c` of each contact class: the rate of the specialist of the first training medium of it.
fn class_rates(on: &TrainedAgents<'_>) -> [f64; 2] {
    let exp = on.exp;
    [0, 1].map(|c| {
        exp.training_media()
            .iter()
            .find(|&&m| {
                let contacts: Vec<_> = exp.media()[m].medium.contacts((0..exp.arms() + 1).map(|i| i as f64)).collect();
                class_of(&contacts) == c
            })
            .map_or(f64::NAN, |&m| super::specialist_rate(on, m))
    })
}

/// One row of the benchmark's table: a claim, or one condition's difference for one pair.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldoutRow {
    /// `claim` or `condition`.
    pub part: String,
    /// The claim's name (a condition row: the test's).
    pub name: String,
    /// The condition: the test, `pooled`, or for a claim over every condition the worst one.
    pub condition: String,
    /// The kind claimed for.
    pub a: String,
    /// The kind compared with.
    pub b: String,
    /// `displacement` or `efficiency`.
    pub measure: String,
    /// The test: `noninferior(m)`, `ahead`, or for a condition row `two-sided`.
    pub test: String,
    /// Seeds paired.
    pub seeds: usize,
    /// `a`'s mean over seeds.
    pub a_mean: f64,
    /// `b`'s.
    pub b_mean: f64,
    /// Mean of `a_i − b_i`.
    pub diff: f64,
    /// Its 95 % t interval.
    pub ci95: Option<(f64, f64)>,
    /// Seeds with `a_i > b_i`.
    pub a_ahead_seeds: usize,
    /// The signed-rank p: one-sided for a claim (the largest over the conditions for `every`),
    /// two-sided for a condition row.
    pub p: f64,
    /// Holm-adjusted over the claims (`None` for a condition row).
    pub p_holm: Option<f64>,
    /// `holds` or `fails` for a claim; the t interval's `ahead`/`tie`/`behind` for a condition.
    pub verdict: String,
}

impl HeldoutRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> RowCells {
        let opt = |v: Option<f64>| v.map_or(Value::Null, num);
        vec![
            ("part".into(), Value::String(self.part.clone())),
            ("name".into(), Value::String(self.name.clone())),
            ("condition".into(), Value::String(self.condition.clone())),
            ("a".into(), Value::String(self.a.clone())),
            ("b".into(), Value::String(self.b.clone())),
            ("measure".into(), Value::String(self.measure.clone())),
            ("test".into(), Value::String(self.test.clone())),
            ("seeds".into(), Value::from(self.seeds)),
            ("a_mean".into(), num(self.a_mean)),
            ("b_mean".into(), num(self.b_mean)),
            ("diff".into(), num(self.diff)),
            ("lo".into(), opt(self.ci95.map(|c| c.0))),
            ("hi".into(), opt(self.ci95.map(|c| c.1))),
            ("a_ahead_seeds".into(), Value::from(self.a_ahead_seeds)),
            ("p".into(), num(self.p)),
            ("p_holm".into(), opt(self.p_holm)),
            ("verdict".into(), Value::String(self.verdict.clone())),
        ]
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(row: &Value) -> Result<Self, ReadError> {
        let r = RowReader(row);
        let ci95 = match (r.opt_f64("lo")?, r.opt_f64("hi")?) {
            (Some(lo), Some(hi)) => Some((lo, hi)),
            _ => None,
        };
        Ok(HeldoutRow {
            part: r.text("part")?,
            name: r.text("name")?,
            condition: r.text("condition")?,
            a: r.text("a")?,
            b: r.text("b")?,
            measure: r.text("measure")?,
            test: r.text("test")?,
            seeds: r.u64("seeds")? as usize,
            a_mean: r.f64("a_mean")?,
            b_mean: r.f64("b_mean")?,
            diff: r.f64("diff")?,
            ci95,
            a_ahead_seeds: r.u64("a_ahead_seeds")? as usize,
            p: r.f64("p")?,
            p_holm: r.opt_f64("p_holm")?,
            verdict: r.text("verdict")?,
        })
    }
}

/// Per condition, each agent's values at every start.
type Drives = Vec<Vec<Vec<Drive>>>;

/// Kind `k`'s per-seed mean over the starts of `condition` (seed order), with the seed indices.
fn per_seed(
    on: &TrainedAgents<'_>,
    drives: &Drives,
    k: &AgentKind,
    c: usize,
    f: &dyn Fn(&Drive) -> f64,
) -> Vec<(usize, f64)> {
    on.agents
        .iter()
        .zip(drives)
        .filter(|((j, _), _)| j.kind == *k)
        .map(|((j, _), d)| (j.seed_index, d[c].iter().map(f).sum::<f64>() / d[c].len().max(1) as f64))
        .collect()
}

/// One condition of a claim over every condition: its p and the paired values.
struct Tested {
    condition: usize,
    p: f64,
    a: Vec<f64>,
    b: Vec<f64>,
}

/// Each seed's mean over the conditions of its per-condition values (`per[c]`, seed order of the
/// first; NaN where a condition lacks the seed).
fn pooled(per: &[Vec<(usize, f64)>]) -> Vec<(usize, f64)> {
    let Some(first) = per.first() else { return vec![] };
    first
        .iter()
        .map(|(s, _)| {
            let at: Vec<f64> = per.iter().map(|v| v.iter().find(|(t, _)| t == s).map_or(f64::NAN, |x| x.1)).collect();
            (*s, mean(&at))
        })
        .collect()
}

/// `a` and `b` paired by seed index.
fn paired(a: &[(usize, f64)], b: &[(usize, f64)]) -> (Vec<f64>, Vec<f64>) {
    a.iter().filter_map(|(s, x)| b.iter().find(|(t, _)| t == s).map(|(_, y)| (*x, *y))).unzip()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The one-sided p of a claim on paired values (`a`, `b`).
fn claim_p(test: ClaimTest, a: &[f64], b: &[f64]) -> f64 {
    let shift = match test {
        ClaimTest::Noninferior { margin } => margin * mean(b).abs(),
        ClaimTest::Ahead => 0.0,
    };
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y + shift).collect();
    Wilcoxon::of(&d).p_greater
}

fn test_words(test: ClaimTest) -> String {
    match test {
        ClaimTest::Noninferior { margin } => format!("noninferior({margin})"),
        ClaimTest::Ahead => "ahead".into(),
    }
}

/// A row of `a − b` on paired values (`p` and the verdict given).
fn row_of(
    part: &str,
    name: &str,
    condition: &str,
    claim: (&AgentKind, &AgentKind, Measure),
    test: String,
    values: (&[f64], &[f64]),
) -> HeldoutRow {
    let (a, b) = values;
    let pair = Paired::of(a, b);
    HeldoutRow {
        part: part.into(),
        name: name.into(),
        condition: condition.into(),
        a: claim.0.name(),
        b: claim.1.name(),
        measure: claim.2.name().into(),
        test,
        seeds: a.len(),
        a_mean: mean(a),
        b_mean: mean(b),
        diff: pair.mean,
        ci95: pair.ci95,
        a_ahead_seeds: pair.differences.iter().filter(|d| **d > 0.0).count(),
        p: Wilcoxon::of(&pair.differences).p_two_sided,
        p_holm: None,
        verdict: pair.verdict.word().into(),
    }
}

impl Study for HeldoutPlan {
    const KIND: &'static str = "heldout";
    type Outcome = Vec<HeldoutRow>;

    fn run(&self, on: &TrainedAgents<'_>) -> Result<Vec<HeldoutRow>, ExperimentError> {
        let exp = on.exp;
        let rate = class_rates(on);
        let agents = on
            .agents
            .iter()
            .filter(|(j, _)| self.kinds.as_ref().is_none_or(|k| k.contains(&j.kind)))
            .cloned()
            .collect();
        let on = &TrainedAgents { exp, dir: on.dir, agents, results: on.results };
        let drives: Drives = super::each_agent(on, "held-out benchmark", |agent| {
            self.conditions
                .iter()
                .map(|c| {
                    (0..self.starts)
                        .map(|j| {
                            let mut d = Drive::default();
                            let start = start_of(c, exp, self.seed, j);
                            drive_from(agent, c.test.schedule.clone(), c.test.steps, exp, start, |_, s| {
                                let own = s.reward - s.advection;
                                d.displacement += own;
                                let class = &mut d.by_class[class_of(s.contacts)];
                                class.0 += own;
                                class.1 += 1;
                                d.opened += u32::from(matches!(s.event, context_detect::Event::Created { .. }));
                                d.untrusted += u64::from(!s.trusted);
                            })?;
                            Ok(d)
                        })
                        .collect::<Result<Vec<_>, ExperimentError>>()
                })
                .collect()
        })?;
        write_atomic(&on.dir.join("study-seeds.csv"), self.seeds_csv(on, &drives, rate).as_bytes())?;
        write_atomic(&on.dir.join("study-starts.csv"), self.starts_csv(on, &drives, rate).as_bytes())?;
        let values = |k: &AgentKind, c: usize, m: Measure| per_seed(on, &drives, k, c, &|d: &Drive| d.measure(m, rate));
        let n_conditions = self.conditions.len();
        let mut claims = vec![];
        for claim in &self.claims {
            let Claim { a, b, measure, .. } = claim;
            let words = test_words(claim.test);
            let row = match claim.over {
                Over::Every => {
                    // The intersection–union test: the claim's p is its worst condition's.
                    let tested = (0..n_conditions).map(|c| {
                        let (x, y) = paired(&values(a, c, *measure), &values(b, c, *measure));
                        Tested { condition: c, p: claim_p(claim.test, &x, &y), a: x, b: y }
                    });
                    let worst = tested.max_by(|l, r| l.p.total_cmp(&r.p)).expect("at least one condition");
                    let name = format!("every (worst: {})", self.conditions[worst.condition].test.name);
                    let row = row_of("claim", &claim.name, &name, (a, b, *measure), words, (&worst.a, &worst.b));
                    HeldoutRow { p: worst.p, ..row }
                }
                Over::Pooled => {
                    let of =
                        |k: &AgentKind| pooled(&(0..n_conditions).map(|c| values(k, c, *measure)).collect::<Vec<_>>());
                    let (x, y) = paired(&of(a), &of(b));
                    let p = claim_p(claim.test, &x, &y);
                    HeldoutRow { p, ..row_of("claim", &claim.name, "pooled", (a, b, *measure), words, (&x, &y)) }
                }
            };
            claims.push(row);
        }
        let adjusted = holm(&claims.iter().map(|r| r.p).collect::<Vec<_>>());
        for (r, q) in claims.iter_mut().zip(adjusted) {
            r.p_holm = Some(q);
            r.verdict = if q < self.level { "holds" } else { "fails" }.into();
        }
        let mut pairs: Vec<(&AgentKind, &AgentKind)> = vec![];
        for c in &self.claims {
            if !pairs.contains(&(&c.a, &c.b)) {
                pairs.push((&c.a, &c.b));
            }
        }
        let mut rows = claims;
        for (c, cond) in self.conditions.iter().enumerate() {
            for &(a, b) in &pairs {
                for m in [Measure::Displacement, Measure::Efficiency] {
                    let (x, y) = paired(&values(a, c, m), &values(b, c, m));
                    let name = &cond.test.name;
                    rows.push(row_of("condition", name, name, (a, b, m), "two-sided".into(), (&x, &y)));
                }
            }
        }
        Ok(rows)
    }
}

impl HeldoutPlan {
    /// `study-seeds.csv`: per condition, kind and seed, the means over the starts.
    fn seeds_csv(&self, on: &TrainedAgents<'_>, drives: &Drives, rate: [f64; 2]) -> String {
        let mut out =
            String::from("condition,kind,seed_index,displacement,efficiency,contexts_opened,untrusted_steps\n");
        for (c, cond) in self.conditions.iter().enumerate() {
            for ((job, _), d) in on.agents.iter().zip(drives) {
                let d = &d[c];
                let m = |f: &dyn Fn(&Drive) -> f64| d.iter().map(f).sum::<f64>() / d.len().max(1) as f64;
                let (opened, untrusted) = if job.kind.detects() {
                    (format!("{}", m(&|x| f64::from(x.opened))), format!("{}", m(&|x| x.untrusted as f64)))
                } else {
                    (String::new(), String::new())
                };
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{opened},{untrusted}",
                    cond.test.name,
                    job.kind.name(),
                    job.seed_index,
                    m(&|x| x.displacement),
                    m(&|x| x.efficiency(rate)),
                );
            }
        }
        out
    }

    /// `study-starts.csv`: every drive.
    fn starts_csv(&self, on: &TrainedAgents<'_>, drives: &Drives, rate: [f64; 2]) -> String {
        let mut out = String::from("condition,kind,seed_index,start,displacement,efficiency,contexts_opened\n");
        for (c, cond) in self.conditions.iter().enumerate() {
            for ((job, _), d) in on.agents.iter().zip(drives) {
                for (j, x) in d[c].iter().enumerate() {
                    let _ = writeln!(
                        out,
                        "{},{},{},{j},{},{},{}",
                        cond.test.name,
                        job.kind.name(),
                        job.seed_index,
                        x.displacement,
                        x.efficiency(rate),
                        x.opened
                    );
                }
            }
        }
        out
    }
}

impl Findings for Vec<HeldoutRow> {
    fn x(&self) -> &str {
        "name"
    }

    fn cells(&self) -> Vec<RowCells> {
        self.iter().map(HeldoutRow::cells).collect()
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        rows_of(study)?.iter().map(HeldoutRow::from_row).collect()
    }

    fn description(&self) -> &'static str {
        "The held-out benchmark (docs/preregistration.md): every trained agent driven frozen from random starts through conditions no rule was developed on; a kind's value at a seed is its mean over the starts. `claim` rows: the pre-registered claims, one-sided exact signed-rank p (the largest over the conditions for `every`), Holm-adjusted over the claims, `holds` below the level; `condition` rows: per condition, the same pairs' differences with the 95 % t interval and the two-sided signed-rank p, unadjusted"
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        figure::draw_seeds(dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;

    /// By hand: five differences all positive give `W⁺ = 15`, `P(W⁺ ≥ 15) = 1/32`. Behind by 1
    /// against a mean of 100 is within a 5 % margin (shifted: +4 each, p = 1/32); behind by 10
    /// is not (shifted: −5 each, p = 1).
    #[test]
    fn a_claims_p_by_hand() {
        assert_eq!(claim_p(ClaimTest::Ahead, &[2.0, 3.0, 4.0, 5.0, 6.0], &[1.0; 5]), 1.0 / 32.0);
        let within = ClaimTest::Noninferior { margin: 0.05 };
        assert_eq!(claim_p(within, &[99.0; 5], &[100.0; 5]), 1.0 / 32.0);
        assert_eq!(claim_p(within, &[90.0; 5], &[100.0; 5]), 1.0);
        assert_eq!(claim_p(ClaimTest::Ahead, &[90.0; 5], &[100.0; 5]), 1.0);
    }

    /// Each contact class is weighed by its own specialist's rate; a class not met does not
    /// count; most spheres decide a step's class.
    #[test]
    fn efficiency_weighs_each_class_by_its_specialist() {
        let d = Drive { displacement: 0.0, by_class: [(1.0, 100), (30.0, 100)], opened: 0, untrusted: 0 };
        approx::assert_relative_eq!(d.efficiency([0.01, 0.3]), 1.0);
        approx::assert_relative_eq!(d.efficiency([0.02, 0.3]), 0.75);
        let fluid_only = Drive { by_class: [(1.0, 100), (0.0, 0)], ..d };
        approx::assert_relative_eq!(fluid_only.efficiency([0.01, f64::NAN]), 1.0);
        use microbot_physics::Contact::{Both, Fluid, Substrate};
        assert_eq!((class_of(&[Fluid, Fluid, Substrate]), class_of(&[Fluid, Substrate, Both])), (0, 1));
    }

    /// The schema refuses, naming the key: a distance where no line is, a kind the run lacks, a
    /// non-inferiority claim without its margin, an `ahead` claim with one, no starts.
    #[test]
    fn the_schema_names_what_it_refuses() {
        let claim = |rest: &str| {
            format!(
                "[[study.claims]]\nname = \"c\"\na = \"cd\"\nb = \"single\"\nmeasure = \"displacement\"\nover = \"every\"\n{rest}"
            )
        };
        let err = |conditions: &str, claims: &str, starts: u64| {
            let text = format!("[study]\nkind = \"heldout\"\nstarts = {starts}\nseed = 1\n{conditions}\n{claims}");
            ExperimentConfig::from_toml(&text).unwrap().check().unwrap_err().to_string()
        };
        let fig4a = "[[study.conditions]]\ntest = \"fig4a\"\n";
        assert!(
            err("[[study.conditions]]\ntest = \"fig4a\"\ndistance = [0.2, 3.0]\n", &claim("test = \"ahead\""), 5)
                .contains("study.conditions[0].distance")
        );
        assert!(err(fig4a, &claim("test = \"noninferior\""), 5).contains("study.claims[0].margin"));
        assert!(err(fig4a, &claim("test = \"ahead\"\nmargin = 0.1"), 5).contains("study.claims[0].margin"));
        let unknown = claim("test = \"ahead\"").replace("b = \"single\"", "b = \"adaptive\"");
        assert!(err(fig4a, &unknown, 5).contains("study.claims[0].b"));
        assert!(err(fig4a, &claim("test = \"ahead\""), 0).contains("study.starts"));
        let text = format!("[study]\nkind = \"heldout\"\nstarts = 2\nseed = 1\n{fig4a}\n{}", claim("test = \"ahead\""));
        assert!(ExperimentConfig::from_toml(&text).unwrap().check().is_ok());
    }
}
