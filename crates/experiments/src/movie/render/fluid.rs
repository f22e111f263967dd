//! The fluid's state in a movie: the background flow at the centroid (an arrow and its value)
//! and the polymer stresses of a viscoelastic medium.

use std::fmt::Write as _;

use microbot_physics::{Medium, RobotValidParams, Simulator};

use super::{Scene, px, runs, xml};

/// The flow's velocity at the centroid at the start of every step (`None` for a step without).
fn flow_at_centroid(sc: &Scene<'_>) -> Vec<Option<f64>> {
    let mut probes: Vec<(microbot_physics::Flow, Simulator)> = vec![];
    let mut from = &sc.film.start;
    let mut out = Vec::with_capacity(sc.steps);
    for sh in &sc.film.shots {
        let u = sh.flow.as_ref().and_then(|flow| {
            let k = match probes.iter().position(|(f, _)| f == flow) {
                Some(k) => k,
                None => {
                    // A flow its simulator refuses (none that a film records) is not drawn.
                    let sim = Simulator::new(RobotValidParams::default(), Medium::Viscous, 3)
                        .and_then(|s| s.with_flow(flow.clone()))
                        .ok()?;
                    probes.push((flow.clone(), sim));
                    probes.len() - 1
                }
            };
            let (speed, strain) = probes[k].1.flow_at(from.time());
            Some(speed + strain * from.centroid())
        });
        out.push(u);
        from = &sh.end;
    }
    out
}

/// Draw the flow (when any step has one) and the stresses (when any step left some).
pub(super) fn draw(sc: &Scene<'_>, o: &mut String) {
    let an = &sc.an;
    let flows = flow_at_centroid(sc);
    if flows.iter().any(Option::is_some) {
        let umax = flows.iter().flatten().fold(0.0f64, |a, u| a.max(u.abs())).max(1e-12);
        let (x0, y) = (sc.w / 2.0, 80.0);
        let ends: Vec<String> = flows.iter().map(|u| px(x0 + 80.0 * u.unwrap_or(0.0) / umax)).collect();
        let (x2, el) = an.discrete("x2", &ends);
        let _ = writeln!(
            o,
            "<defs><marker id=\"flowhead\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#0369a1\"/></marker></defs>"
        );
        let _ = writeln!(
            o,
            "<line class=\"flow\" x1=\"{}\" y1=\"{}\" x2=\"{x2}\" y2=\"{}\" stroke=\"#0369a1\" stroke-width=\"3\" marker-end=\"url(#flowhead)\">{el}</line>",
            px(x0),
            px(y),
            px(y)
        );
        let labels: Vec<String> = flows
            .iter()
            .map(|u| match u {
                Some(u) => format!("flow at the centroid: u = {u:+.4} (arrow: 80 px = {umax:.4})"),
                None => "no flow".to_string(),
            })
            .collect();
        for (a, b, label) in runs(&labels) {
            let (vis, el) = an.window(a, b);
            let _ = writeln!(
                o,
                "<text x=\"12\" y=\"{}\" fill=\"#0369a1\" font-size=\"11\" visibility=\"{vis}\">{}{el}</text>",
                px(y + 4.0),
                xml(&label)
            );
        }
    }
    if sc.film.shots.iter().any(|sh| !sh.end.stress().is_empty()) {
        let labels: Vec<String> = sc
            .film
            .shots
            .iter()
            .map(|sh| {
                let s: Vec<String> = sh.end.stress().iter().map(|v| format!("{v:+.4}")).collect();
                if s.is_empty() {
                    "polymer stress: none".to_string()
                } else {
                    format!("polymer stress σ on the spheres: ({})", s.join(", "))
                }
            })
            .collect();
        for (a, b, label) in runs(&labels) {
            let (vis, el) = an.window(a, b);
            let _ = writeln!(
                o,
                "<text class=\"stress\" x=\"12\" y=\"98\" fill=\"#166534\" font-size=\"11\" visibility=\"{vis}\">{}{el}</text>",
                xml(&label)
            );
        }
    }
}
