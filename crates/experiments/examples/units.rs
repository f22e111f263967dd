//! Where the noise study's breakdown of detection falls in physical size (docs/units.md):
//!
//! ```text
//! cargo run --release -p experiments --example units -- docs/results/study-noise/summary.json docs/units-breakdown.svg
//! ```
//!
//! Reads the noise study's rows (`study.rows`: `kt`, `missed`) from the summary, takes the
//! breakdown as the interval between the largest `k_BT*` at which every switch was detected and
//! the smallest at which one was missed, prints the scaled `k_BT*`, `Re` and `Pe` of a robot of
//! 1, 10 and 100 µm arms in water and in a glycerol-like fluid (driven at one arm length per
//! second, `V_c = L / 1 s`) and the arm lengths at which each fluid's thermal energy crosses the
//! breakdown, writes the same text to `OUT.md` beside the figure (docs/units.md excerpts its
//! tables: `cargo xtask docs`), and draws `k_BT*` against `L` with the breakdown band.

use std::fmt::Write as _;
use std::path::PathBuf;

use experiments::plot::{self, register_font, sci, tick};
use microbot_physics::units::{Fluid, Scales, friction_number};
use plotters::prelude::*;
use serde::Deserialize;

/// The paper's sphere radius, in arm lengths.
const RADIUS: f64 = 0.1;
/// Arm lengths per second at full actuation.
const RATE: f64 = 1.0;
/// The fluids of the table and the figure, with their colours.
const FLUIDS: [(Fluid, RGBColor); 2] =
    [(Fluid::WATER, RGBColor(40, 40, 40)), (Fluid::GLYCEROL_LIKE, RGBColor(140, 90, 40))];

#[derive(Deserialize)]
struct Summary {
    study: Study,
}
#[derive(Deserialize)]
struct Study {
    kind: String,
    rows: Vec<Row>,
}
#[derive(Deserialize)]
struct Row {
    kt: f64,
    missed: u64,
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let [summary, out] = args.as_slice() else {
        return Err("usage: units SUMMARY.json OUT.svg (the noise study's summary; the figure to write)".into());
    };
    let s: Summary = plot::read_json(summary).map_err(|e| e.to_string())?;
    if s.study.kind != "noise" {
        return Err(format!("{}: a `{}` study, not the noise study", summary.display(), s.study.kind));
    }
    let mut rows = s.study.rows;
    rows.sort_by(|a, b| a.kt.total_cmp(&b.kt));
    let first_missed = rows.iter().find(|r| r.missed > 0).map(|r| r.kt).ok_or("no noise level missed a switch")?;
    let last_clean = rows.iter().filter(|r| r.missed == 0 && r.kt < first_missed).map(|r| r.kt).fold(0.0, f64::max);
    // Writing into a String cannot fail.
    let mut text = String::new();
    let _ = writeln!(
        text,
        "breakdown: every switch detected at k_BT* = {}, switches missed from {}",
        sci(last_clean),
        sci(first_missed)
    );
    let _ = writeln!(text, "\n| fluid | L | μL²V_c (J) | k_BT* | Re | Pe (one sphere) |\n|---|---|---|---|---|---|");
    for (fluid, _) in FLUIDS {
        for l_um in [1.0, 10.0, 100.0] {
            let l = l_um * 1e-6;
            let sc = Scales::new(fluid, l, RATE * l).map_err(|e| e.to_string())?;
            let _ = writeln!(
                text,
                "| {} | {l_um} µm | {} | {} | {} | {} |",
                fluid.name,
                tick(&sc.energy_unit()),
                tick(&sc.kt()),
                tick(&sc.reynolds()),
                tick(&sc.peclet(RADIUS))
            );
        }
    }
    let _ = writeln!(
        text,
        "\n| fluid | L where k_BT* = {} | L where k_BT* = {} |\n|---|---|---|",
        sci(last_clean),
        sci(first_missed)
    );
    for (fluid, _) in FLUIDS {
        let um = |kt: f64| Scales::arm_length_at(fluid, RATE, kt) * 1e6;
        let _ = writeln!(text, "| {} | {:.0} µm | {:.0} µm |", fluid.name, um(last_clean), um(first_missed));
    }
    let _ = writeln!(
        text,
        "\nfriction number Fc*/(6πR*) of the paper's substrate (Fc* = 1): {:.3}",
        friction_number(1.0, RADIUS)
    );
    print!("{text}");
    let md = out.with_extension("md");
    experiments::fsio::write_atomic(&md, text.as_bytes()).map_err(|e| e.to_string())?;
    draw(out, last_clean, first_missed).map_err(|e| e.to_string())?;
    println!("wrote {} and {}", out.display(), md.display());
    Ok(())
}

fn draw(out: &std::path::Path, last_clean: f64, first_missed: f64) -> Result<(), experiments::ExperimentError> {
    register_font();
    let (lo, hi) = (0.5f64, 500.0f64);
    plot::svg(out, (760, 480), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption("Thermal energy k_BT* against robot size (V_c = one arm length per second)", ("sans-serif", 17))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d((lo..hi).log_scale(), (1e-11f64..1e2).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("arm length L (µm)")
            .y_desc("k_BT* = k_BT / (μ L² V_c)")
            .x_label_formatter(&|v| tick(v))
            .y_label_formatter(&|v| sci(*v))
            .label_style(("sans-serif", 13))
            .draw()?;
        let band = RGBColor(210, 50, 40);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(lo, last_clean), (hi, first_missed)],
                band.mix(0.25).filled(),
            )))?
            .label(format!(
                "detection breaks: every switch found at {}, missed from {}",
                sci(last_clean),
                sci(first_missed)
            ))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], band.mix(0.25).filled()));
        for (fluid, colour) in FLUIDS {
            let kt =
                |l_um: f64| Scales::new(fluid, l_um * 1e-6, RATE * l_um * 1e-6).map(|s| s.kt()).unwrap_or(f64::NAN);
            let pts: Vec<(f64, f64)> =
                (0..=120).map(|i| lo * (hi / lo).powf(i as f64 / 120.0)).map(|l| (l, kt(l))).collect();
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
                .label(format!(
                    "{} (μ = {} Pa s, {} °C)",
                    fluid.name,
                    tick(&fluid.viscosity),
                    tick(&(fluid.temperature - 273.15))
                ))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            chart.draw_series([1.0, 10.0, 100.0].map(|l| Circle::new((l, kt(l)), 4, colour.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .draw()?;
        Ok(())
    })
}
