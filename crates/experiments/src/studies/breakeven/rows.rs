//! A row of the break-even map: one cell against one kind — the paired differences, the audit —
//! as `study.csv` and `summary.json` hold it, written and read back.

use serde_json::Value;

use crate::stats::{Paired, Verdict};
use crate::studies::{ReadError, RowCells, RowReader, num};

/// A paired difference (detecting − other) with its interval and verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    /// Mean over seeds.
    pub mean: f64,
    /// 95 % interval (`None` under two seeds).
    pub ci95: Option<(f64, f64)>,
    /// Its verdict.
    pub verdict: Verdict,
}

impl From<&Paired> for Difference {
    fn from(p: &Paired) -> Self {
        Difference { mean: p.mean, ci95: p.ci95, verdict: p.verdict }
    }
}

/// One cell of the map against one kind.
#[derive(Debug, Clone, PartialEq)]
pub struct BreakevenRow {
    /// The second medium's share `p` asked for.
    pub share: f64,
    /// The mean segment length `ℓ` (steps).
    pub segment_steps: u64,
    /// The share the cell's schedules have (mean over them).
    pub realised_share: f64,
    /// The kind compared with (`friction_specialist`, `history`, …).
    pub against: String,
    /// Seeds paired.
    pub seeds: usize,
    /// The detecting agents' mean displacement (over seeds and schedules).
    pub cd_displacement: f64,
    /// The other kind's.
    pub other_displacement: f64,
    /// Detecting − other, displacement.
    pub displacement: Difference,
    /// The detecting agents' mean per-medium efficiency.
    pub cd_efficiency: f64,
    /// The other kind's.
    pub other_efficiency: f64,
    /// Detecting − other, efficiency.
    pub efficiency: Difference,
    /// The detecting kind (`cd`, `adaptive`) whose values the `cd_` columns hold: a key of the
    /// study object, not a column (files written before it existed are `cd`'s).
    pub detecting: String,
    /// What the audit adds (absent from the files written before it existed, which read back
    /// and write as they were).
    pub audit: Option<Audit>,
}

/// A cell's audit: the signed-rank test of the same differences, and what the detecting agent
/// did in the cell (per schedule, mean over its seeds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Audit {
    /// Wilcoxon's exact two-sided p of the displacement differences.
    pub displacement_wilcoxon_p: f64,
    /// The same for the efficiency differences.
    pub efficiency_wilcoxon_p: f64,
    /// Contexts the detecting agent opened per schedule.
    pub cd_contexts_opened: f64,
    /// Steps it acted with an untrusted model per schedule.
    pub cd_untrusted_steps: f64,
}

fn difference_cells(row: &mut RowCells, name: &str, d: &Difference) {
    row.push((format!("{name}_diff"), num(d.mean)));
    row.push((format!("{name}_lo"), d.ci95.map_or(Value::Null, |c| num(c.0))));
    row.push((format!("{name}_hi"), d.ci95.map_or(Value::Null, |c| num(c.1))));
    row.push((format!("{name}_verdict"), Value::String(d.verdict.word().into())));
}

fn difference_of(row: RowReader<'_>, name: &str) -> Result<Difference, ReadError> {
    let (lo, hi) = (row.opt_f64(&format!("{name}_lo"))?, row.opt_f64(&format!("{name}_hi"))?);
    let word = row.text(&format!("{name}_verdict"))?;
    let verdict = serde_json::from_value(Value::String(word.clone()))
        .map_err(|_| ReadError::wrong(&format!("{name}_verdict"), "a verdict", &word))?;
    Ok(Difference { mean: row.f64(&format!("{name}_diff"))?, ci95: lo.zip(hi), verdict })
}

impl BreakevenRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> RowCells {
        let mut row: RowCells = vec![
            ("share".into(), num(self.share)),
            ("segment_steps".into(), Value::from(self.segment_steps)),
            ("realised_share".into(), num(self.realised_share)),
            ("against".into(), Value::String(self.against.clone())),
            ("seeds".into(), Value::from(self.seeds)),
            ("cd_displacement".into(), num(self.cd_displacement)),
            ("other_displacement".into(), num(self.other_displacement)),
        ];
        difference_cells(&mut row, "displacement", &self.displacement);
        row.push(("cd_efficiency".into(), num(self.cd_efficiency)));
        row.push(("other_efficiency".into(), num(self.other_efficiency)));
        difference_cells(&mut row, "efficiency", &self.efficiency);
        if let Some(a) = &self.audit {
            row.push(("displacement_wilcoxon_p".into(), num(a.displacement_wilcoxon_p)));
            row.push(("efficiency_wilcoxon_p".into(), num(a.efficiency_wilcoxon_p)));
            row.push(("cd_contexts_opened".into(), num(a.cd_contexts_opened)));
            row.push(("cd_untrusted_steps".into(), num(a.cd_untrusted_steps)));
        }
        row
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(v: &Value) -> Result<Self, ReadError> {
        let row = RowReader(v);
        Ok(BreakevenRow {
            share: row.f64("share")?,
            segment_steps: row.u64("segment_steps")?,
            realised_share: row.f64("realised_share")?,
            against: row.text("against")?,
            seeds: row.u64("seeds")? as usize,
            cd_displacement: row.f64("cd_displacement")?,
            other_displacement: row.f64("other_displacement")?,
            displacement: difference_of(row, "displacement")?,
            cd_efficiency: row.f64("cd_efficiency")?,
            other_efficiency: row.f64("other_efficiency")?,
            efficiency: difference_of(row, "efficiency")?,
            detecting: "cd".into(),
            audit: match v.get("displacement_wilcoxon_p") {
                None => None,
                Some(_) => Some(Audit {
                    displacement_wilcoxon_p: row.f64("displacement_wilcoxon_p")?,
                    efficiency_wilcoxon_p: row.f64("efficiency_wilcoxon_p")?,
                    cd_contexts_opened: row.f64("cd_contexts_opened")?,
                    cd_untrusted_steps: row.f64("cd_untrusted_steps")?,
                }),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::Findings;

    /// A row reads back as written.
    #[test]
    fn a_row_reads_back() {
        let d = Difference { mean: 1.5, ci95: Some((0.5, 2.5)), verdict: Verdict::Ahead };
        let row = BreakevenRow {
            share: 0.25,
            segment_steps: 100,
            realised_share: 0.26,
            against: "history".into(),
            seeds: 10,
            cd_displacement: 10.0,
            other_displacement: 8.5,
            displacement: d,
            cd_efficiency: 0.9,
            other_efficiency: 0.8,
            efficiency: Difference { ci95: None, verdict: Verdict::Undetermined, ..d },
            detecting: "cd".into(),
            audit: None,
        };
        let obj = Value::Object(row.cells().into_iter().collect());
        assert_eq!(BreakevenRow::from_row(&obj).unwrap(), row);
        // With the audit: its four columns after the others, read back; without it (a file
        // written before it existed), none of them.
        let audited = BreakevenRow {
            audit: Some(Audit {
                displacement_wilcoxon_p: 0.037109375,
                efficiency_wilcoxon_p: 1.0,
                cd_contexts_opened: 2.5,
                cd_untrusted_steps: 118.0,
            }),
            ..row.clone()
        };
        let cells = audited.cells();
        assert_eq!(cells.len(), row.cells().len() + 4);
        assert_eq!(cells.last().unwrap().0, "cd_untrusted_steps");
        let audited_obj = Value::Object(cells.into_iter().collect());
        assert_eq!(BreakevenRow::from_row(&audited_obj).unwrap(), audited);
        // The detecting kind is a key of the study object: written when the map is another
        // kind's, `cd` when absent (files written before it existed).
        let rows = vec![BreakevenRow { detecting: "adaptive".into(), ..row.clone() }];
        let mut study = serde_json::json!({ "rows": [obj] });
        rows.extra_json(&mut study);
        assert_eq!(<Vec<BreakevenRow> as Findings>::from_json(&study).unwrap(), rows);
        study.as_object_mut().unwrap().remove("detecting");
        assert_eq!(<Vec<BreakevenRow> as Findings>::from_json(&study).unwrap(), vec![row]);
    }
}
