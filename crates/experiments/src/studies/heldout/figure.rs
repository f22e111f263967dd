//! The held-out benchmark's figure: per condition, each kind's seeds as points (the values of
//! `study-seeds.csv`, each seed's mean over its starts) and their mean as a bar.

use std::path::Path;

use plotters::prelude::*;

use crate::ExperimentError;
use crate::plot::svg;

/// A kind's name short enough for a panel's axis (`viscous_specialist` → `visc sp`,
/// `oracle_contact` → `oracle c`).
fn short(kind: &str) -> String {
    let head = |s: &str, n: usize| s.chars().take(n).collect::<String>();
    if let Some(m) = kind.strip_suffix("_specialist") {
        return format!("{} sp", head(m, 4));
    }
    match kind.split_once('_') {
        Some((first, rest)) => format!("{} {}", head(first, 6), head(rest, 1)),
        None => kind.to_string(),
    }
}

/// One panel per condition of `study-seeds.csv`: each kind's seeds as points (displacement),
/// the kinds along x, their mean as a bar.
pub(super) fn draw_seeds(dir: &Path) -> Result<(), ExperimentError> {
    #[derive(serde::Deserialize)]
    struct Seed {
        condition: String,
        kind: String,
        displacement: f64,
    }
    let path = dir.join("study-seeds.csv");
    let seeds: Vec<Seed> = crate::plot::read_csv(&path)?;
    let mut conditions: Vec<&str> = vec![];
    let mut kinds: Vec<&str> = vec![];
    for s in &seeds {
        if !conditions.contains(&s.condition.as_str()) {
            conditions.push(&s.condition);
        }
        if !kinds.contains(&s.kind.as_str()) {
            kinds.push(&s.kind);
        }
    }
    let media: Vec<&str> = kinds.iter().filter_map(|k| k.strip_suffix("_specialist")).collect();
    let cols = 3usize;
    let rows = conditions.len().div_ceil(cols).max(1);
    let (w, h) = (1500u32, 330 * rows as u32 + 40);
    svg(&dir.join("study.svg"), (w, h), |root| {
        let root = root
            .titled("Held-out benchmark: each seed's mean displacement over its random starts", ("sans-serif", 18))?;
        let panels = root.split_evenly((rows, cols));
        for (panel, cond) in panels.iter().zip(&conditions) {
            let here: Vec<&Seed> = seeds.iter().filter(|s| s.condition == *cond).collect();
            let (lo, hi) = crate::plot::bounds(here.iter().map(|s| s.displacement));
            let mut chart = ChartBuilder::on(panel)
                .caption(*cond, ("sans-serif", 14))
                .margin(6)
                .x_label_area_size(28)
                .y_label_area_size(55)
                .build_cartesian_2d(-0.5f64..kinds.len() as f64 - 0.5, lo..hi)?;
            chart
                .configure_mesh()
                .x_labels(kinds.len())
                .x_label_formatter(&|x| {
                    let i = x.round();
                    let at = (x - i).abs() < 1e-6 && i >= 0.0;
                    at.then(|| kinds.get(i as usize).map(|k| short(k))).flatten().unwrap_or_default()
                })
                .x_label_style(("sans-serif", 9))
                .y_desc("displacement (L)")
                .draw()?;
            for (i, k) in kinds.iter().enumerate() {
                let colour = crate::kinds::colour_of(k, &media);
                let mine: Vec<f64> = here.iter().filter(|s| s.kind == *k).map(|s| s.displacement).collect();
                let n = mine.len().max(1) as f64;
                let m = mine.iter().sum::<f64>() / n;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(i as f64 - 0.3, m), (i as f64 + 0.3, m)],
                    colour.stroke_width(2),
                )))?;
                chart.draw_series(mine.iter().enumerate().map(|(s, &v)| {
                    let x = i as f64 - 0.2 + 0.4 * s as f64 / n;
                    Circle::new((x, v), 3, colour.filled())
                }))?;
            }
        }
        Ok(())
    })
}
