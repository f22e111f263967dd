//! The SVG of a [`Movie`]: one function per part of the picture — the header, the medium, the
//! world (ruler, trail, arms, spheres; moved by the camera), the overlays (title, scale, time,
//! medium and context, detections) and the displacement strip — all reading one [`Scene`], the
//! layout computed once.

use std::fmt::Write as _;

use microbot_physics::{Contact, Medium};

use super::{Film, Frame, Movie};

/// A number of pixels with two decimals, trailing zeros dropped.
pub(super) fn px(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// Colour of a sphere by contact (the darker tone of its medium's colour in the figures).
fn contact_colour(c: Contact) -> String {
    crate::plot::hex(crate::plot::contact_tone(c))
}

/// The fluid's and the substrate's colours and the substrate's darker tone
/// ([`crate::plot::medium_shade`], [`crate::plot::contact_tone`]), as the SVG writes them.
mod fluid;

const FLUID: &str = "#e2e8f0";
const SAND: &str = "#f0e4c4";
const MUCUS: &str = "#daead6";
const SAND_TONE: &str = "#a16207";

/// Runs of equal `key` over the steps: (first step, one past the last, key), 0-based steps.
fn runs<T: PartialEq + Clone>(keys: &[T]) -> Vec<(usize, usize, T)> {
    let mut out: Vec<(usize, usize, T)> = vec![];
    for (i, k) in keys.iter().enumerate() {
        match out.last_mut() {
            Some(last) if last.2 == *k => last.1 = i + 1,
            _ => out.push((i, i + 1, k.clone())),
        }
    }
    out
}

/// Writes the animation, or one still frame of it (`at`): each animated attribute starts at (or,
/// for a still, is) its value at that frame.
struct Animator {
    at: Option<usize>,
    dur: String,
    /// Frame index → 0-based step (the step a frame lies in; the initial frame is in step 0).
    frame_step: Vec<usize>,
    steps: usize,
}

impl Animator {
    fn frame(&self) -> usize {
        self.at.unwrap_or(0)
    }
    fn step(&self) -> usize {
        self.frame_step[self.frame()]
    }
    /// Evenly timed linear animation of `attr` through one value per frame; returns the
    /// attribute's static value and the `<animate>` element (empty for a still).
    fn linear(&self, attr: &str, values: &[String]) -> (String, String) {
        let v = values[self.frame()].clone();
        if self.at.is_some() {
            return (v, String::new());
        }
        let el = format!(
            "<animate attributeName=\"{attr}\" values=\"{}\" dur=\"{}\" repeatCount=\"indefinite\"/>",
            values.join(";"),
            self.dur
        );
        (v, el)
    }
    /// Stepwise animation of `attr` through one value per action step.
    fn discrete(&self, attr: &str, per_step: &[String]) -> (String, String) {
        let v = per_step[self.step()].clone();
        if self.at.is_some() {
            return (v, String::new());
        }
        let rs = runs(per_step);
        let values: Vec<&str> = rs.iter().map(|x| x.2.as_str()).collect();
        let times: Vec<String> = rs.iter().map(|x| format!("{:.6}", x.0 as f64 / self.steps as f64)).collect();
        let el = format!(
            "<animate attributeName=\"{attr}\" calcMode=\"discrete\" values=\"{}\" keyTimes=\"{}\" dur=\"{}\" repeatCount=\"indefinite\"/>",
            values.join(";"),
            times.join(";"),
            self.dur
        );
        (v, el)
    }
    /// Visible during steps `[a, b)`: the static visibility and the `<animate>` element.
    fn window(&self, a: usize, b: usize) -> (&'static str, String) {
        let now = self.step();
        let vis = if a <= now && now < b { "visible" } else { "hidden" };
        if self.at.is_some() {
            return (vis, String::new());
        }
        let (fa, fb) = (a as f64 / self.steps as f64, (b as f64 / self.steps as f64).min(1.0));
        let (values, times) = if a == 0 && fb >= 1.0 {
            ("visible".to_string(), "0".to_string())
        } else if a == 0 {
            ("visible;hidden".to_string(), format!("0;{fb:.6}"))
        } else if fb >= 1.0 {
            ("hidden;visible".to_string(), format!("0;{fa:.6}"))
        } else {
            ("hidden;visible;hidden".to_string(), format!("0;{fa:.6};{fb:.6}"))
        };
        let el = format!(
            "<animate attributeName=\"visibility\" calcMode=\"discrete\" values=\"{values}\" keyTimes=\"{times}\" dur=\"{}\" repeatCount=\"indefinite\"/>",
            self.dur
        );
        (
            if self.at.is_some() {
                vis
            } else if a == 0 {
                "visible"
            } else {
                "hidden"
            },
            el,
        )
    }
}

/// What every part of the picture needs: the film, its frames and the layout.
struct Scene<'a> {
    film: &'a Film,
    frames: &'a [Frame],
    /// Spheres.
    n: usize,
    steps: usize,
    /// Pixels per unit length.
    s: f64,
    w: f64,
    /// Sphere radius in pixels.
    r: f64,
    dt: f64,
    view_h: f64,
    strip_h: f64,
    h: f64,
    /// The chain's axis.
    y0: f64,
    an: Animator,
    /// The initial centroid.
    c0: f64,
    /// The smallest and largest sphere position of the whole film.
    lo: f64,
    hi: f64,
    /// Whether the camera follows the centroid (the motion does not fit the view).
    follow: bool,
    at: Option<usize>,
    /// Each step's contacts, and whether a sphere is in fluid.
    media: Vec<Vec<Contact>>,
    fluid: Vec<bool>,
    /// The camera's translation at every frame.
    cam: Vec<String>,
}

impl<'a> Scene<'a> {
    fn new(movie: &'a Movie, at: Option<usize>) -> Self {
        let film = &movie.film;
        let frames = &movie.frames;
        let n = film.start.n_spheres();
        let steps = film.steps();
        let s = movie.scale();
        let w = movie.opts.width as f64;
        let r = film.params.radius() * s;
        let dt = film.params.dt();
        let (view_h, strip_h) = (240.0, 120.0);
        let h = view_h + strip_h;
        let y0 = 120.0; // the chain's axis
        let an = Animator {
            at,
            dur: format!("{}s", px(steps as f64 * movie.opts.seconds_per_step)),
            frame_step: frames.iter().map(|f| f.step.saturating_sub(1)).collect(),
            steps,
        };
        let centroid = |f: &Frame| f.positions.iter().sum::<f64>() / n as f64;
        let c0 = centroid(&frames[0]);
        let (lo, hi) = frames
            .iter()
            .flat_map(|f| f.positions.iter())
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        // The camera: fixed if everything fits with a margin, else on the centroid.
        let follow = (hi - lo) * s + 2.0 * r > 0.9 * w;
        let origin = w / 2.0;
        let tx = |c: f64| px(origin - c * s);
        let cam: Vec<String> =
            frames.iter().map(|f| format!("{},0", tx(if follow { centroid(f) } else { (lo + hi) / 2.0 }))).collect();

        // Each step's contacts where its spheres stand at its start, as the simulator took them.
        let starts = std::iter::once(&film.start).chain(film.shots.iter().map(|sh| &sh.end));
        let media: Vec<Vec<Contact>> =
            film.shots.iter().zip(starts).map(|(sh, at)| sh.medium.contacts(at.positions()).collect()).collect();
        let fluid: Vec<bool> = media.iter().map(|c| c.iter().any(|&c| c != Contact::Substrate)).collect();
        Scene {
            film,
            frames,
            n,
            steps,
            s,
            w,
            r,
            dt,
            view_h,
            strip_h,
            h,
            y0,
            an,
            c0,
            lo,
            hi,
            follow,
            at,
            media,
            fluid,
            cam,
        }
    }

    fn centroid(&self, f: &Frame) -> f64 {
        f.positions.iter().sum::<f64>() / self.n as f64
    }
}

/// The SVG of `movie`, animated or (`at`) one still frame.
pub(super) fn render(movie: &Movie, at: Option<usize>) -> String {
    let sc = Scene::new(movie, at);
    let mut o = String::new();
    header(&sc, &mut o);
    medium(&sc, &mut o);
    world(&sc, &mut o);
    overlays(&sc, &mut o);
    fluid::draw(&sc, &mut o);
    strip(&sc, &mut o);
    o.push_str("</svg>\n");
    o
}

/// `<svg>`, its title and its description.
fn header(sc: &Scene<'_>, o: &mut String) {
    let Scene { film, frames, steps, s, w, dt, h, at, .. } = *sc;
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"13\">",
        w = px(w),
        h = px(h),
    );
    let _ = writeln!(
        o,
        "<title>{}</title>\n<desc>{}; positions from the physics, true to scale: 1 arm length = {} px. {} steps of {} each.</desc>",
        xml(&film.title),
        match at {
            None => "Animated (SMIL)".to_string(),
            Some(k) => format!("Frame {k} of {}", frames.len() - 1),
        },
        px(s),
        steps,
        dt
    );
}
/// The medium, per step: fluid shading when a sphere is in fluid, a substrate when one touches it.
fn medium(sc: &Scene<'_>, o: &mut String) {
    let Scene { w, r, view_h, y0, .. } = *sc;
    let (an, media, fluid) = (&sc.an, &sc.media, &sc.fluid);
    let bg: Vec<String> = fluid
        .iter()
        .zip(&sc.film.shots)
        .map(|(&f, sh)| match (f, &sh.medium) {
            (true, Medium::Viscoelastic { .. }) => MUCUS,
            (true, _) => FLUID,
            (false, _) => "#fafaf9",
        })
        .map(String::from)
        .collect();
    let (v, el) = an.discrete("fill", &bg);
    let _ = writeln!(o, "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"{v}\">{el}</rect>", px(w), px(view_h));
    let ground: Vec<String> =
        media.iter().map(|c| if c.iter().any(|&c| c != Contact::Fluid) { "1" } else { "0" }.to_string()).collect();
    let (v, el) = an.discrete("opacity", &ground);
    let _ = writeln!(
        o,
        "<rect x=\"0\" y=\"{}\" width=\"{}\" height=\"14\" fill=\"{SAND}\" stroke=\"{SAND_TONE}\" opacity=\"{v}\">{el}</rect>",
        px(y0 + r),
        px(w)
    );
}
/// The world, moved by the camera: ruler, trail, arms, spheres.
fn world(sc: &Scene<'_>, o: &mut String) {
    let Scene { frames, n, s, w, r, y0, c0, lo, hi, follow, .. } = *sc;
    let (an, media, cam) = (&sc.an, &sc.media, &sc.cam);
    let centroid = |f: &Frame| sc.centroid(f);
    let (v, el) = an.linear("transform", cam);
    let el = if follow { el.replace("<animate ", "<animateTransform type=\"translate\" ") } else { String::new() };
    let _ = writeln!(o, "<g transform=\"translate({v})\">{el}");
    let ruler_y = y0 + r + 30.0;
    let (first, last) = ((lo - 2.0 * w / s).floor() as i64 * 10, (hi + 2.0 * w / s).ceil() as i64 * 10);
    let tick_every = if s >= 60.0 { 1 } else { 10 };
    let _ = write!(o, "<path stroke=\"#57534e\" stroke-width=\"1\" d=\"");
    for t in (first..=last).filter(|t| t % tick_every == 0) {
        let len = if t % 10 == 0 { 10.0 } else { 5.0 };
        let _ = write!(o, "M{} {}v{}", px(t as f64 / 10.0 * s), px(ruler_y), px(len));
    }
    let _ = writeln!(o, "\"/>");
    let label_every = if s >= 40.0 { 10 } else { 50 };
    for t in (first..=last).filter(|t| t % label_every == 0) {
        let _ = writeln!(
            o,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"#57534e\" font-size=\"11\">{}</text>",
            px(t as f64 / 10.0 * s),
            px(ruler_y + 24.0),
            t / 10
        );
    }
    // Trail: from the start to the centroid, with the centroid marked.
    let trail_y = px(y0 - r - 12.0);
    let cx: Vec<String> = frames.iter().map(|f| px(centroid(f) * s)).collect();
    let (v, el) = an.linear("x2", &cx);
    let _ = writeln!(
        o,
        "<line x1=\"{}\" y1=\"{trail_y}\" x2=\"{v}\" y2=\"{trail_y}\" stroke=\"#dc2626\" stroke-width=\"3\" stroke-opacity=\"0.6\">{el}</line>",
        px(c0 * s)
    );
    let marks: Vec<String> = cx.iter().map(|x| format!("{x},{trail_y}")).collect();
    let (v, el) = an.linear("transform", &marks);
    let el = el.replace("<animate ", "<animateTransform type=\"translate\" ");
    let _ = writeln!(o, "<path d=\"M0 0l-5 8h10z\" fill=\"#dc2626\" transform=\"translate({v})\">{el}</path>");
    let columns: Vec<Vec<String>> = (0..n).map(|i| frames.iter().map(|f| px(f.positions[i] * s)).collect()).collect();
    for a in 0..n - 1 {
        let (v1, e1) = an.linear("x1", &columns[a]);
        let (v2, e2) = an.linear("x2", &columns[a + 1]);
        let _ = writeln!(
            o,
            "<line x1=\"{v1}\" y1=\"{y}\" x2=\"{v2}\" y2=\"{y}\" stroke=\"#1c1917\" stroke-width=\"4\">{e1}{e2}</line>",
            y = px(y0)
        );
    }
    for (i, col) in columns.iter().enumerate() {
        let fills: Vec<String> = media.iter().map(|c| contact_colour(c[i]).to_string()).collect();
        let (vx, ex) = an.linear("cx", col);
        let (vf, ef) = an.discrete("fill", &fills);
        let _ = writeln!(
            o,
            "<circle class=\"sphere\" cx=\"{vx}\" cy=\"{}\" r=\"{}\" fill=\"{vf}\" stroke=\"#0c0a09\">{ex}{ef}</circle>",
            px(y0),
            px(r)
        );
    }
    let _ = writeln!(o, "</g>");
}
/// Title, scale caption, time, medium and context, events.
fn overlays(sc: &Scene<'_>, o: &mut String) {
    let Scene { film, steps, s, w, dt, view_h, follow, .. } = *sc;
    let an = &sc.an;
    let _ = writeln!(o, "<text x=\"12\" y=\"22\" font-size=\"15\" font-weight=\"bold\">{}</text>", xml(&film.title));
    let _ = writeln!(
        o,
        "<text x=\"12\" y=\"{}\" fill=\"#44403c\" font-size=\"11\">true to scale: 1 arm length = {} px (ruler in arm lengths){}</text>",
        px(view_h - 10.0),
        px(s),
        if follow { "; the camera follows the centroid" } else { "" }
    );
    let every = (steps / 200).clamp(1, 25);
    for k in (0..steps).step_by(every) {
        let (vis, el) = an.window(k, k + every);
        let _ = writeln!(
            o,
            "<text x=\"{}\" y=\"22\" text-anchor=\"end\" visibility=\"{vis}\">step {} of {steps}, t = {:.1}{el}</text>",
            px(w - 12.0),
            k + 1,
            (k + 1) as f64 * dt,
        );
    }
    let code = |c: &Contact| match c {
        Contact::Fluid => "f",
        Contact::Substrate => "s",
        Contact::Both => "b",
    };
    let labels: Vec<String> = film
        .shots
        .iter()
        .map(|sh| {
            let m = match &sh.medium {
                Medium::Viscous => "viscous fluid".to_string(),
                Medium::Viscoelastic { beta, relaxation_time, .. } => {
                    format!("viscoelastic fluid (β = {beta}, λ = {relaxation_time})")
                }
                Medium::Friction { .. } => "dry friction".to_string(),
                Medium::Mixed { contacts, .. } => {
                    format!("mixed ({})", contacts.iter().map(code).collect::<Vec<_>>().join(","))
                }
                Medium::Interface { .. } => "interface".to_string(),
            };
            match sh.context {
                Some(c) => format!("medium: {m} · acting context: {c}"),
                None => format!("medium: {m}"),
            }
        })
        .collect();
    for (a, b, label) in runs(&labels) {
        let (vis, el) = an.window(a, b);
        let _ = writeln!(o, "<text x=\"12\" y=\"42\" visibility=\"{vis}\">{}{el}</text>", xml(&label));
    }
    let shown_for = (steps / 20).max(10);
    for (i, sh) in film.shots.iter().enumerate() {
        if let Some((what, to)) = sh.event {
            let text = if what == "new" {
                format!("detected: new context {to}")
            } else {
                format!("detected: switch to context {to}")
            };
            let (vis, el) = an.window(i, i + shown_for);
            let _ = writeln!(
                o,
                "<text x=\"12\" y=\"62\" fill=\"#dc2626\" font-weight=\"bold\" visibility=\"{vis}\">{} (step {}){el}</text>",
                xml(&text),
                i + 1
            );
        }
    }
}
/// Centroid displacement against time, revealed as time passes.
fn strip(sc: &Scene<'_>, o: &mut String) {
    let ax = StripAxes::of(sc);
    strip_background(sc, &ax, o);
    strip_curve(sc, &ax, o);
}

/// The strip's axes: its box, the displacement at each frame and the ranges drawn.
struct StripAxes {
    /// Left, right, top and bottom of the plotting box.
    sx0: f64,
    sx1: f64,
    sy0: f64,
    sy1: f64,
    /// Each frame's centroid displacement.
    disp: Vec<f64>,
    dmin: f64,
    dmax: f64,
    t_end: f64,
}

impl StripAxes {
    fn of(sc: &Scene<'_>) -> Self {
        let Scene { frames, w, view_h, h, c0, .. } = *sc;
        let disp: Vec<f64> = frames.iter().map(|f| sc.centroid(f) - c0).collect();
        let (dmin, dmax) = disp.iter().fold((0.0f64, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
        let t_end = frames.last().map_or(1.0, |f| f.time).max(1e-12);
        StripAxes { sx0: 60.0, sx1: w - 20.0, sy0: view_h + 14.0, sy1: h - 24.0, disp, dmin, dmax, t_end }
    }
    /// The abscissa of time `t`.
    fn fx(&self, t: f64) -> f64 {
        self.sx0 + (self.sx1 - self.sx0) * t / self.t_end
    }
    /// The ordinate of displacement `d`.
    fn fy(&self, d: f64) -> f64 {
        self.sy1 - (self.sy1 - self.sy0) * (d - self.dmin) / (self.dmax - self.dmin).max(1e-9)
    }
}

/// The strip's white ground, the media's shades along time, its axes, labels and caption.
fn strip_background(sc: &Scene<'_>, ax: &StripAxes, o: &mut String) {
    let Scene { w, dt, view_h, strip_h, h, .. } = *sc;
    let StripAxes { sx0, sx1, sy0, sy1, dmin, dmax, t_end, .. } = *ax;
    let fluid = &sc.fluid;
    let fx = |t: f64| ax.fx(t);
    let _ = writeln!(
        o,
        "<rect x=\"0\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\"/>",
        px(view_h),
        px(w),
        px(strip_h)
    );
    for (a, b, f) in runs(fluid) {
        let _ = writeln!(
            o,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>",
            px(fx(a as f64 * dt)),
            px(sy0),
            px(fx(b as f64 * dt) - fx(a as f64 * dt)),
            px(sy1 - sy0),
            if f { FLUID } else { SAND }
        );
    }
    let _ =
        writeln!(o, "<path d=\"M{} {}V{}H{}\" stroke=\"#44403c\" fill=\"none\"/>", px(sx0), px(sy0), px(sy1), px(sx1));
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"11\">{}</text>",
        px(sx0 - 4.0),
        px(sy0 + 8.0),
        crate::plot::tick(&dmax)
    );
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"11\">{}</text>",
        px(sx0 - 4.0),
        px(sy1),
        crate::plot::tick(&dmin)
    );
    // The shades the film shows: pale sage only where a medium is viscoelastic.
    let mucus = sc.film.shots.iter().any(|sh| matches!(sh.medium, Medium::Viscoelastic { .. }));
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"{}\" font-size=\"11\">centroid displacement (L, the extended arm) against time (L/V_c), 0 … {}; background pale slate: fluid, {}sand: substrate (the figures' colours)</text>",
        px(sx0),
        px(h - 8.0),
        crate::plot::tick(&t_end),
        if mucus { "pale sage: viscoelastic fluid, " } else { "" }
    );
}

/// The displacement curve, revealed by a clip that grows with time, and the time cursor.
fn strip_curve(sc: &Scene<'_>, ax: &StripAxes, o: &mut String) {
    let Scene { frames, at, .. } = *sc;
    let an = &sc.an;
    let StripAxes { sx0, sx1, sy0, sy1, .. } = *ax;
    let (fx, fy, disp) = (|t: f64| ax.fx(t), |d: f64| ax.fy(d), &ax.disp);
    let mut d = String::new();
    for (i, (f, x)) in frames.iter().zip(disp).enumerate() {
        let _ = write!(d, "{}{} {}", if i == 0 { "M" } else { "L" }, px(fx(f.time)), px(fy(*x)));
    }
    // Revealed by a clip rectangle that grows linearly in time (the curve's abscissa is time).
    let widths: Vec<String> = frames.iter().map(|f| px(fx(f.time) - sx0 + 2.0)).collect();
    let (v, _) = an.linear("width", &widths);
    let el = if at.is_none() {
        format!(
            "<animate attributeName=\"width\" values=\"2;{}\" dur=\"{}\" repeatCount=\"indefinite\"/>",
            px(sx1 - sx0 + 2.0),
            an.dur
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        o,
        "<clipPath id=\"elapsed\"><rect x=\"{}\" y=\"{}\" width=\"{v}\" height=\"{}\">{el}</rect></clipPath>",
        px(sx0 - 2.0),
        px(sy0 - 2.0),
        px(sy1 - sy0 + 4.0),
    );
    let _ = writeln!(
        o,
        "<path d=\"{d}\" fill=\"none\" stroke=\"#dc2626\" stroke-width=\"1.5\" clip-path=\"url(#elapsed)\"/>"
    );
    let cursor: Vec<String> = frames.iter().map(|f| px(fx(f.time))).collect();
    let (v, _) = an.linear("x1", &cursor);
    let el = if at.is_none() {
        let (a, b) = (px(sx0), px(sx1));
        format!(
            "<animate attributeName=\"x1\" values=\"{a};{b}\" dur=\"{d}\" repeatCount=\"indefinite\"/><animate attributeName=\"x2\" values=\"{a};{b}\" dur=\"{d}\" repeatCount=\"indefinite\"/>",
            d = an.dur
        )
    } else {
        String::new()
    };
    let _ =
        writeln!(o, "<line x1=\"{v}\" x2=\"{v}\" y1=\"{}\" y2=\"{}\" stroke=\"#1c1917\">{el}</line>", px(sy0), px(sy1));
}
/// Text escaped for XML.
pub(super) fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{contact_tone, hex, medium_shade};
    use microbot_physics::Medium;

    /// The movies draw each medium in the colour the figures shade it with.
    #[test]
    fn movies_and_figures_share_the_media_colours() {
        assert_eq!(FLUID, hex(medium_shade(&Medium::Viscous).0));
        assert_eq!(SAND, hex(medium_shade(&Medium::Friction { coefficients: vec![1.0; 3] }).0));
        assert_eq!(MUCUS, hex(medium_shade(&Medium::jeffreys(0.5, 1.0)).0));
        assert_eq!(SAND_TONE, hex(contact_tone(Contact::Substrate)));
        assert_eq!(contact_colour(Contact::Fluid), hex(contact_tone(Contact::Fluid)));
    }
}
