//! The break-even map: on which schedules does detection pay?
//!
//! One schedule (Fig 4a) decides the paper's claim; this study asks it of a whole family. A cell
//! of the map is a share `p` of the second medium (friction, in the paper's cycle) and a mean
//! segment length `ℓ`: a schedule of the cell alternates the two media with segments of mean
//! length `2ℓ(1 − p)` (first medium) and `2ℓp` (second), each drawn uniformly in
//! `[½, 3⁄2] ×` its mean (at least one step), starting in the second medium with probability
//! `p`, for `steps` steps. So `ℓ` is the mean of the two media's segment lengths and `2ℓ` the
//! mean period. Schedule `r` of every cell uses the same random draws ([`Stream::MapSchedule`],
//! common random numbers), its initial state and noise the stream [`Stream::StudyStart`]`(r)`.
//!
//! Every trained agent (every kind, every seed) is driven frozen through every schedule. Two
//! measures per drive:
//!
//! * **displacement** — the centroid's, over the whole schedule;
//! * **per-medium efficiency** — `E = mean_m D_m / (n_m ρ_m)` over the media met, with `D_m` the
//!   displacement earned in medium `m`'s `n_m` steps and `ρ_m` the per-step reward of medium
//!   `m`'s specialist there (its deterministic episode reward over `training.episode_steps`,
//!   mean over its seeds). A crawl earns ≈ 26× a swim per step, so displacement on a
//!   friction-heavy schedule measures the crawl and nothing else; `E` weighs each medium as
//!   the best known policy of that medium would, 1 meaning "as good as each specialist at
//!   home".
//!
//! Per cell and for every other kind `X`, the detecting agent against `X`: per seed index, the
//! mean over the cell's schedules of each agent's measure, then the paired difference over
//! seeds with its 95 % t interval and verdict ([`Paired`]) — the schedules average out the
//! schedule's luck, the interval is over seeds (the agents are what was trained at random).
//!
//! Beside the t interval, each cell gives Wilcoxon's exact signed-rank p-value of the same
//! per-seed differences ([`Wilcoxon`]), and what the detecting agent did there: the contexts it
//! opened and the steps it acted with an untrusted model (its gate shut), per schedule, mean over
//! seeds. Every value behind every interval is written to `study-seeds.csv`: per cell, kind and
//! seed, the mean over the cell's schedules of the displacement, the efficiency and — for the
//! kinds that detect — the contexts opened and untrusted steps.
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::breakeven`].

use std::path::Path;

use plotters::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde_json::Value;

use super::ReadError;
use super::{Findings, RowCells, Study, TrainedAgents, rows_of};
use crate::ExperimentError;
use crate::agent::drive;
use crate::config::Experiment;
use crate::config::study::breakeven::BreakevenPlan;
use crate::fsio::write_atomic;
use crate::jobs::AgentKind;
use crate::plot::svg;
use crate::seeds::{self, Stream};
use crate::stats::{Paired, Verdict, Wilcoxon};
use crate::world::{MediumIx, Schedule};

mod minority;
mod rows;
pub use minority::minority_segment;
pub use rows::{Audit, BreakevenRow, Difference};

/// Schedule `r` of cell (`share`, `segment_steps`): the media alternate with segment lengths
/// uniform in `[½, 3⁄2] ×` their means (see the module documentation), covering `steps`.
///
/// ```
/// use experiments::studies::breakeven::map_schedule;
/// use experiments::world::Schedule;
/// let s = map_schedule([0, 1], 0.25, 100, 5000, 1, 3);
/// let Schedule::Segments { segments } = &s else { unreachable!() };
/// assert!(segments.iter().map(|s| s.1).sum::<u64>() >= 5000);
/// assert!(segments.windows(2).all(|w| w[0].0 != w[1].0), "the media alternate");
/// let friction: u64 = segments.iter().filter(|s| s.0 == 1).map(|s| s.1).sum();
/// assert!((friction as f64 / 5000.0 - 0.25).abs() < 0.1);
/// assert_eq!(s, map_schedule([0, 1], 0.25, 100, 5000, 1, 3), "seeded");
/// ```
pub fn map_schedule(media: [MediumIx; 2], share: f64, segment_steps: u64, steps: u64, seed: u64, r: u64) -> Schedule {
    let mut rng = Pcg64::seed_from_u64(seeds::derive(seed, Stream::MapSchedule(r)));
    let mean = [2.0 * segment_steps as f64 * (1.0 - share), 2.0 * segment_steps as f64 * share];
    let mut which = usize::from(rng.random::<f64>() < share);
    let (mut segments, mut covered) = (vec![], 0u64);
    while covered < steps {
        let len = ((mean[which] * (0.5 + rng.random::<f64>())).round() as u64).max(1);
        segments.push((media[which], len));
        covered += len;
        which = 1 - which;
    }
    Schedule::Segments { segments }
}

/// What one drive measured: the displacement earned in each of the two media and their steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Drive {
    displacement: [f64; 2],
    steps: [u64; 2],
    /// Contexts the agent's detector opened.
    opened: u32,
    /// Steps acted with an untrusted model (every step for a kind without a detector).
    untrusted: u64,
}

impl Drive {
    fn total(&self) -> f64 {
        self.displacement[0] + self.displacement[1]
    }
    fn efficiency(&self, rate: [f64; 2]) -> f64 {
        super::per_medium_efficiency(self.displacement, self.steps, rate)
    }
}

impl Study for BreakevenPlan {
    const KIND: &'static str = "breakeven";
    type Outcome = Vec<BreakevenRow>;

    fn run(&self, on: &TrainedAgents<'_>) -> Result<Vec<BreakevenRow>, ExperimentError> {
        let exp = match self.kt {
            Some(kt) => on.exp.with_kt(kt)?,
            None => on.exp.clone(),
        };
        let cells: Vec<(f64, u64)> =
            self.share.iter().flat_map(|&p| self.segment_steps.iter().map(move |&l| (p, l))).collect();
        let schedules: Vec<Vec<Schedule>> = cells
            .iter()
            .map(|&(p, l)| {
                (0..self.schedules).map(|r| map_schedule(self.media, p, l, self.steps, self.seed, r)).collect()
            })
            .collect();
        let rate = self.media.map(|m| super::specialist_rate(on, m));
        let drives = drive_all(on, &exp, self, &schedules)?;
        let kinds = AgentKind::all(on.exp);
        let of_kind = |k: &AgentKind| -> Vec<(usize, &Vec<Drive>)> {
            on.agents
                .iter()
                .zip(&drives)
                .filter(|((j, _), _)| j.kind == *k)
                .map(|((j, _), d)| (j.seed_index, d))
                .collect()
        };
        let detecting = &self.detecting;
        let cd = of_kind(detecting);
        let n = self.schedules as usize;
        // Every agent meets the same schedules: any one's step counts give each cell's share.
        let realised: Vec<f64> = (0..cells.len())
            .map(|c| {
                let second = drives.first().map_or(0, |d| d[c * n..(c + 1) * n].iter().map(|x| x.steps[1]).sum());
                second as f64 / (n as f64 * self.steps as f64)
            })
            .collect();
        write_atomic(&on.dir.join("study-seeds.csv"), seeds_csv(on, &cells, &drives, n, rate).as_bytes())?;
        let mut rows = vec![];
        for other in kinds.iter().filter(|k| *k != detecting) {
            let theirs = of_kind(other);
            let pairs: Vec<(&Vec<Drive>, &Vec<Drive>)> =
                cd.iter().filter_map(|(s, a)| theirs.iter().find(|(t, _)| t == s).map(|(_, b)| (*a, *b))).collect();
            for (c, &(share, segment_steps)) in cells.iter().enumerate() {
                let cell = |d: &Vec<Drive>, f: &dyn Fn(&Drive) -> f64| {
                    d[c * n..(c + 1) * n].iter().map(f).sum::<f64>() / n as f64
                };
                let measure = |f: &dyn Fn(&Drive) -> f64| -> (Vec<f64>, Vec<f64>) {
                    pairs.iter().map(|(a, b)| (cell(a, f), cell(b, f))).unzip()
                };
                let (a_d, b_d) = measure(&Drive::total);
                let (a_e, b_e) = measure(&|d: &Drive| d.efficiency(rate));
                let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
                let (opened, _) = measure(&|d: &Drive| f64::from(d.opened));
                let (untrusted_steps, _) = measure(&|d: &Drive| d.untrusted as f64);
                let (paired_d, paired_e) = (Paired::of(&a_d, &b_d), Paired::of(&a_e, &b_e));
                let audit = Audit {
                    displacement_wilcoxon_p: Wilcoxon::of(&paired_d.differences).p_two_sided,
                    efficiency_wilcoxon_p: Wilcoxon::of(&paired_e.differences).p_two_sided,
                    cd_contexts_opened: mean(&opened),
                    cd_untrusted_steps: mean(&untrusted_steps),
                };
                rows.push(BreakevenRow {
                    share,
                    segment_steps,
                    realised_share: realised[c],
                    against: other.name(),
                    seeds: pairs.len(),
                    cd_displacement: mean(&a_d),
                    other_displacement: mean(&b_d),
                    displacement: Difference::from(&paired_d),
                    cd_efficiency: mean(&a_e),
                    other_efficiency: mean(&b_e),
                    efficiency: Difference::from(&paired_e),
                    detecting: self.detecting.name(),
                    audit: Some(audit),
                });
            }
        }
        Ok(rows)
    }
}

/// `study-seeds.csv`: per cell, kind and seed, the mean over the cell's schedules of each
/// measure (the values behind every interval of the map); the contexts opened and untrusted
/// steps only for the kinds that detect.
fn seeds_csv(on: &TrainedAgents<'_>, cells: &[(f64, u64)], drives: &[Vec<Drive>], n: usize, rate: [f64; 2]) -> String {
    let mut out =
        String::from("share,segment_steps,kind,seed_index,displacement,efficiency,contexts_opened,untrusted_steps\n");
    for (c, &(share, segment_steps)) in cells.iter().enumerate() {
        for ((job, _), d) in on.agents.iter().zip(drives) {
            let cell = &d[c * n..(c + 1) * n];
            let mean = |f: &dyn Fn(&Drive) -> f64| cell.iter().map(f).sum::<f64>() / n as f64;
            let (opened, untrusted) = if job.kind.detects() {
                (format!("{}", mean(&|x| f64::from(x.opened))), format!("{}", mean(&|x| x.untrusted as f64)))
            } else {
                (String::new(), String::new())
            };
            out.push_str(&format!(
                "{share},{segment_steps},{},{},{},{},{opened},{untrusted}\n",
                job.kind.name(),
                job.seed_index,
                mean(&Drive::total),
                mean(&|x| x.efficiency(rate)),
            ));
        }
    }
    out
}

/// Every agent through every schedule of every cell (cell-major, schedule-minor), on the
/// experiment's threads ([`super::each_agent`]: the result does not depend on the thread count).
fn drive_all(
    on: &TrainedAgents<'_>,
    exp: &Experiment,
    plan: &BreakevenPlan,
    schedules: &[Vec<Schedule>],
) -> Result<Vec<Vec<Drive>>, ExperimentError> {
    super::each_agent(on, "break-even map", |agent| {
        let mut out = vec![];
        for cell in schedules {
            for (r, s) in cell.iter().enumerate() {
                let start = seeds::derive(exp.state_seed(), Stream::StudyStart(r as u64));
                let mut d = Drive::default();
                drive(agent, s.clone(), plan.steps, exp, start, |_, step| {
                    if let Some(k) = plan.media.iter().position(|&m| m == step.medium) {
                        d.displacement[k] += step.reward;
                        d.steps[k] += 1;
                    }
                    d.opened += u32::from(matches!(step.event, context_detect::Event::Created { .. }));
                    d.untrusted += u64::from(!step.trusted);
                })?;
                out.push(d);
            }
        }
        Ok(out)
    })
}

impl Findings for Vec<BreakevenRow> {
    fn x(&self) -> &str {
        "cell"
    }

    fn cells(&self) -> Vec<RowCells> {
        self.iter().map(BreakevenRow::cells).collect()
    }

    /// `detecting`, when the map is not `cd`'s (so that the files written before it existed
    /// read back and write the same).
    fn extra_json(&self, study: &mut Value) {
        if let Some(r) = self.first().filter(|r| r.detecting != crate::kinds::CD_NAME) {
            study["detecting"] = Value::String(r.detecting.clone());
        }
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        // The detecting kind of the map: `cd` in the files written before the key existed.
        let detecting = match &study["detecting"] {
            Value::Null => crate::kinds::CD_NAME.to_string(),
            Value::String(s) => s.clone(),
            v => return Err(ReadError::wrong("detecting", "a kind name", v)),
        };
        rows_of(study)?
            .iter()
            .map(|r| BreakevenRow::from_row(r).map(|row| BreakevenRow { detecting: detecting.clone(), ..row }))
            .collect()
    }

    fn description(&self) -> &'static str {
        "The break-even map (the `cd_` columns hold the study's detecting kind, `detecting` in summary.json): random two-medium schedules over a grid of the second medium's share and the mean segment length (steps), every trained agent driven frozen; per cell, the detecting agent against each other kind, paired over seeds (each seed's mean over the cell's schedules), for the displacement and for the per-medium efficiency (each medium's displacement over what its specialist earns there, averaged over the media)"
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        minority::draw(self, &dir.join("study-minority.svg"))?;
        draw_map(self, &dir.join("study.svg"))
    }
}

/// The verdict's cell colour: detecting ahead (blue, its colour), behind (red), tie (grey).
fn verdict_colour(v: Verdict) -> RGBColor {
    match v {
        Verdict::Ahead => RGBColor(150, 185, 240),
        Verdict::Behind => RGBColor(240, 160, 150),
        Verdict::Tie | Verdict::Undetermined => RGBColor(228, 228, 228),
    }
}

/// The kinds the map compares the detecting kind with, in the rows' order (one figure column
/// each).
fn kinds_against(rows: &[BreakevenRow]) -> Vec<&str> {
    let mut against: Vec<&str> = vec![];
    for r in rows {
        if !against.contains(&r.against.as_str()) {
            against.push(&r.against);
        }
    }
    against
}

/// Heat maps: one column per other kind, a row for displacement and one for efficiency; each
/// cell coloured by the verdict and labelled with the mean difference.
fn draw_map(rows: &[BreakevenRow], path: &Path) -> Result<(), ExperimentError> {
    let against = kinds_against(rows);
    let mut shares: Vec<f64> = rows.iter().map(|r| r.share).collect();
    shares.sort_by(f64::total_cmp);
    shares.dedup();
    let mut lengths: Vec<u64> = rows.iter().map(|r| r.segment_steps).collect();
    lengths.sort_unstable();
    lengths.dedup();
    let (w, h) = (60 + 250 * against.len() as u32, 640);
    svg(path, (w, h), |root| {
        let (top, body) = root.split_vertically(70);
        let who = rows.first().map_or(crate::kinds::CD_NAME, |r| r.detecting.as_str());
        let who = if who == crate::kinds::CD_NAME { "detecting agent".to_string() } else { who.to_string() };
        top.draw(&Text::new(
            format!("Study — where detection pays: {who} − each kind, paired over seeds"),
            (20, 12),
            ("sans-serif", 20).into_font(),
        ))?;
        top.draw(&Text::new(
            "blue: detecting ahead (95 % interval above 0) · grey: tie · red: behind; numbers: mean difference",
            (20, 42),
            ("sans-serif", 14).into_font().color(&RGBColor(80, 80, 80)),
        ))?;
        let panels = body.split_evenly((2, against.len()));
        for (i, panel) in panels.iter().enumerate() {
            let (measure, k) = (i / against.len(), i % against.len());
            let name = against[k];
            let words = AgentKind::from_name(name).map_or(name.to_string(), |k| k.legend());
            let title =
                if measure == 0 { format!("vs {words}: displacement") } else { format!("vs {words}: efficiency") };
            let mut chart = ChartBuilder::on(panel)
                .caption(title, ("sans-serif", 13))
                .margin(6)
                .x_label_area_size(34)
                .y_label_area_size(if k == 0 { 44 } else { 8 })
                .build_cartesian_2d(0.0..lengths.len() as f64, 0.0..shares.len() as f64)?;
            let ls = lengths.clone();
            let ss = shares.clone();
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(lengths.len() * 2 + 1)
                .y_labels(shares.len() * 2 + 1)
                .x_label_formatter(&|x| {
                    let i = (x - 0.5).round();
                    if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                        ls.get(i as usize).map_or(String::new(), |l| l.to_string())
                    } else {
                        String::new()
                    }
                })
                .y_label_formatter(&|y| {
                    let i = (y - 0.5).round();
                    if k == 0 && (y - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                        ss.get(i as usize).map_or(String::new(), |p| format!("{p}"))
                    } else {
                        String::new()
                    }
                })
                .x_desc("mean segment length (steps)")
                .y_desc(if k == 0 { "friction share" } else { "" })
                .draw()?;
            draw_cells(&mut chart, rows.iter().filter(|r| r.against == name), measure, &lengths, &shares)?;
        }
        Ok(())
    })
}

/// The cells of one panel of the map: each row's verdict colour and its mean difference
/// (displacement for `measure` 0, else efficiency), at its segment length and share.
fn draw_cells<'r, DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    rows: impl Iterator<Item = &'r BreakevenRow>,
    measure: usize,
    lengths: &[u64],
    shares: &[f64],
) -> Result<(), crate::plot::DrawError> {
    for r in rows {
        let (Some(x), Some(y)) =
            (lengths.iter().position(|&l| l == r.segment_steps), shares.iter().position(|&p| p == r.share))
        else {
            continue;
        };
        let d = if measure == 0 { r.displacement } else { r.efficiency };
        let (x, y) = (x as f64, y as f64);
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x + 0.03, y + 0.03), (x + 0.97, y + 0.97)],
            verdict_colour(d.verdict).filled(),
        )))?;
        let label = if measure == 0 { format!("{:+.1}", d.mean) } else { format!("{:+.2}", d.mean) };
        chart.draw_series(std::iter::once(Text::new(label, (x + 0.14, y + 0.62), ("sans-serif", 11).into_font())))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A drive's efficiency is each medium's displacement over its steps at the specialist's
    /// rate, averaged over the media it met; a medium never met does not count.
    #[test]
    fn efficiency_weighs_each_medium_by_its_specialist() {
        let d = Drive { displacement: [1.0, 30.0], steps: [100, 1000], ..Drive::default() };
        approx::assert_relative_eq!(d.efficiency([0.01, 0.03]), 1.0);
        approx::assert_relative_eq!(d.efficiency([0.02, 0.03]), 0.75);
        let only = Drive { displacement: [0.0, 15.0], steps: [0, 1000], ..Drive::default() };
        approx::assert_relative_eq!(only.efficiency([0.01, 0.03]), 0.5);
    }

    /// Across many schedules the share of the second medium is the cell's and the mean
    /// segment length is `ℓ`.
    #[test]
    fn schedules_have_the_cells_share_and_segment_length() {
        for (p, l) in [(0.1, 30), (0.5, 100), (0.9, 10)] {
            let (mut second, mut total, mut segments) = (0u64, 0u64, 0u64);
            for r in 0..200 {
                let Schedule::Segments { segments: s } = map_schedule([0, 1], p, l, 5000, 7, r) else { unreachable!() };
                segments += s.len() as u64;
                total += s.iter().map(|x| x.1).sum::<u64>();
                second += s.iter().filter(|x| x.0 == 1).map(|x| x.1).sum::<u64>();
            }
            let share = second as f64 / total as f64;
            assert!((share - p).abs() < 0.02, "share {share} for {p}");
            let mean = total as f64 / segments as f64;
            assert!((mean / l as f64 - 1.0).abs() < 0.1, "mean segment {mean} for {l}");
        }
    }
}
