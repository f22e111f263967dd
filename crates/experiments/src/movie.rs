//! Movies of the robot: a [`Film`] records what a chain did, step by step (the medium, the arm
//! rates actually applied, the state reached, and — when an agent drove it — the active context
//! and the detector's events); [`Movie`] turns it into frames and an animated SVG.
//!
//! **Frames are physics, not drawing.** Within one action step of duration `Δt` the applied
//! (clipped) arm rates `ȧ` are constant, so the chain's motion over `[t, t + Δt]` is the flow of
//! the same step equations over a shorter time: the state at `t + jΔt/K` is obtained by `j`
//! steps of duration `Δt/K` with the same rates, from the recorded state at `t`. The state at
//! the step's end is the recorded one (what `microbot simulate` prints); the `K` sub-steps
//! reach it to round-off, since the step integration is exact for constant rates (checked by
//! the tests). Displacements are true to scale: one arm length is `scale` pixels on screen, the
//! same for the chain and for the ruler under it.
//!
//! **The SVG plays by itself** (SMIL `<animate>`, no JavaScript): spheres to scale (radius from
//! the parameters), arms, the medium (fluid shading, a substrate under the spheres that touch it,
//! sphere colour by contact), the centroid's trail, a ruler in arm lengths, the time, the active
//! context and detection events, and a displacement-versus-time strip with a moving cursor.
//! When the motion does not fit the view the camera follows the centroid (the ruler slides).
//! Coordinates are written with two decimals of a pixel; the size grows linearly with
//! `steps × frames_per_step` (about 0.1 kB per frame for three spheres).

use std::fmt::Write as _;

use microbot_physics::{Chain, Contact, Medium, Params, PhysicsError, RobotParams, Simulator};
use thiserror::Error;

/// Longest film, in action steps.
pub const MAX_STEPS: usize = 20_000;
/// Most frames per action step.
pub const MAX_FRAMES_PER_STEP: usize = 16;

/// Why a movie could not be made.
#[derive(Debug, Error)]
pub enum MovieError {
    /// An option is out of range.
    #[error("{option}: {reason}")]
    Option {
        /// The option.
        option: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The physics refused a step (the step is named).
    #[error("step {step}: {error}")]
    Physics {
        /// 1-based step.
        step: usize,
        /// The physics error.
        error: PhysicsError,
    },
    /// The film has no step.
    #[error("the film is empty (no action step)")]
    Empty,
}

/// One recorded action step.
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    /// The medium of the step.
    pub medium: Medium,
    /// Arm rates applied (after clipping).
    pub rates: Vec<f64>,
    /// The state at the step's end.
    pub end: Chain,
    /// The context acting in this step, when an agent with a detector drove it.
    pub context: Option<usize>,
    /// A detection at this step: `"switch"` or `"new"`, and the context switched to.
    pub event: Option<(&'static str, usize)>,
}

/// What a chain did: its start and every step.
///
/// ```
/// use experiments::movie::Film;
/// use microbot_physics::{Chain, Medium, Params, Simulator};
/// let p = Params::default();
/// let mut sim = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
/// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
/// let mut film = Film::new(p, chain.clone(), "crawling");
/// for a in [[-1.0, 0.0], [1.0, -1.0], [0.0, 1.0]] {
///     let rates = sim.step(&mut chain, &a).unwrap().rates.to_vec();
///     film.push(sim.medium().clone(), rates, chain.clone(), None, None);
/// }
/// assert_eq!(film.steps(), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    params: Params,
    start: Chain,
    shots: Vec<Shot>,
    title: String,
}

impl Film {
    /// A film of a chain starting in `start`.
    pub fn new(params: Params, start: Chain, title: &str) -> Self {
        Self { params, start, shots: vec![], title: title.to_string() }
    }

    /// Record one step.
    pub fn push(
        &mut self,
        medium: Medium,
        rates: Vec<f64>,
        end: Chain,
        context: Option<usize>,
        event: Option<(&'static str, usize)>,
    ) {
        // An interface is recorded as the mixed medium of the contacts at the step's start.
        let medium = match medium {
            Medium::Interface { ref coefficients, .. } => {
                let start = self.shots.last().map_or(&self.start, |s| &s.end);
                let contacts = start.positions().map(|x| medium.contact_at(x).expect("an interface map")).collect();
                Medium::Mixed { contacts, coefficients: coefficients.clone() }
            }
            m => m,
        };
        self.shots.push(Shot { medium, rates, end, context, event });
    }

    /// Recorded steps.
    pub fn steps(&self) -> usize {
        self.shots.len()
    }

    /// The recorded steps.
    pub fn shots(&self) -> &[Shot] {
        &self.shots
    }

    /// The initial state.
    pub fn start(&self) -> &Chain {
        &self.start
    }

    /// The physical parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
}

/// One frame: the time and every sphere's position.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Time since the start, in units of the step time scale (`step · Δt` at step ends).
    pub time: f64,
    /// The step this frame lies in (0 for the initial frame, else 1-based).
    pub step: usize,
    /// Sphere centres.
    pub positions: Vec<f64>,
}

/// How a movie looks and plays.
#[derive(Debug, Clone, PartialEq)]
pub struct MovieOptions {
    /// Frames per action step (interpolated by sub-steps of the physics; default 4).
    pub frames_per_step: usize,
    /// Playing time of one action step, seconds (default 0.05: 20 steps a second).
    pub seconds_per_step: f64,
    /// Magnification over the default scale (which fits twice the chain's length in the view).
    pub zoom: f64,
    /// Width of the picture in pixels (default 960).
    pub width: u32,
}

impl Default for MovieOptions {
    fn default() -> Self {
        Self { frames_per_step: 4, seconds_per_step: 0.05, zoom: 1.0, width: 960 }
    }
}

/// A film ready to render: options checked, frames computed.
#[derive(Debug, Clone)]
pub struct Movie {
    film: Film,
    opts: MovieOptions,
    frames: Vec<Frame>,
}

impl Movie {
    /// Check the options against the film and compute the frames.
    ///
    /// ```
    /// use experiments::movie::{Film, Movie, MovieOptions};
    /// use microbot_physics::{Chain, Medium, Params, Simulator};
    /// let p = Params::default();
    /// let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
    /// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    /// let mut film = Film::new(p, chain.clone(), "swimming");
    /// for a in [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]] {
    ///     let rates = sim.step(&mut chain, &a).unwrap().rates.to_vec();
    ///     film.push(Medium::Viscous, rates, chain.clone(), None, None);
    /// }
    /// let movie = Movie::new(film, MovieOptions::default()).unwrap();
    /// assert_eq!(movie.frames().len(), 4 * 4 + 1);
    /// assert!(movie.svg().starts_with("<svg"));
    /// ```
    pub fn new(film: Film, opts: MovieOptions) -> Result<Self, MovieError> {
        let bad = |option, reason: String| Err(MovieError::Option { option, reason });
        if !(1..=MAX_FRAMES_PER_STEP).contains(&opts.frames_per_step) {
            return bad(
                "frames_per_step",
                format!("must be in 1..={MAX_FRAMES_PER_STEP}, got {}", opts.frames_per_step),
            );
        }
        if !(opts.seconds_per_step.is_finite() && opts.seconds_per_step > 0.0 && opts.seconds_per_step <= 10.0) {
            return bad("seconds_per_step", format!("must be in (0, 10], got {}", opts.seconds_per_step));
        }
        if !(opts.zoom.is_finite() && opts.zoom > 0.0 && opts.zoom <= 1000.0) {
            return bad("zoom", format!("must be in (0, 1000], got {}", opts.zoom));
        }
        if !(200..=8000).contains(&opts.width) {
            return bad("width", format!("must be in 200..=8000 pixels, got {}", opts.width));
        }
        if film.steps() == 0 {
            return Err(MovieError::Empty);
        }
        if film.steps() > MAX_STEPS {
            return bad("steps", format!("at most {MAX_STEPS} steps in a movie, got {}", film.steps()));
        }
        let frames = frames(&film, opts.frames_per_step)?;
        Ok(Self { film, opts, frames })
    }

    /// The frames: the initial state, then `frames_per_step` per step, the last of each step
    /// being the recorded state.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Pixels per unit length (one arm length at full extension).
    pub fn scale(&self) -> f64 {
        let reach = self.film.start.n_spheres() as f64 * self.film.params.arm_max() + 2.0 * self.film.params.radius();
        self.opts.width as f64 / (2.0 * reach) * self.opts.zoom
    }

    /// The animated SVG.
    pub fn svg(&self) -> String {
        render(self, None)
    }

    /// Frame `k` of the animation as a still SVG (the same picture, nothing animated), or `None`
    /// past the last frame.
    pub fn still(&self, k: usize) -> Option<String> {
        (k < self.frames.len()).then(|| render(self, Some(k)))
    }
}

/// Frames of `film`, `k` per step, by sub-steps of the physics.
fn frames(film: &Film, k: usize) -> Result<Vec<Frame>, MovieError> {
    let p = &film.params;
    let sub = RobotParams { dt: p.dt() / k as f64, ..p.raw() }
        .check()
        .map_err(|error| MovieError::Physics { step: 0, error })?;
    let n = film.start.n_spheres();
    let mut sims: Vec<Simulator> = vec![];
    let mut out = Vec::with_capacity(film.steps() * k + 1);
    out.push(Frame { time: 0.0, step: 0, positions: film.start.positions().collect() });
    let mut from = film.start.clone();
    for (i, shot) in film.shots.iter().enumerate() {
        let physics = |error| MovieError::Physics { step: i + 1, error };
        let s = match sims.iter().position(|s| *s.medium() == shot.medium) {
            Some(s) => s,
            None => {
                sims.push(Simulator::new(sub, shot.medium.clone(), n).map_err(physics)?);
                sims.len() - 1
            }
        };
        let mut chain = from.clone();
        for j in 1..k {
            sims[s].step(&mut chain, &shot.rates).map_err(physics)?;
            let time = (i as f64 + j as f64 / k as f64) * p.dt();
            out.push(Frame { time, step: i + 1, positions: chain.positions().collect() });
        }
        out.push(Frame { time: (i + 1) as f64 * p.dt(), step: i + 1, positions: shot.end.positions().collect() });
        from = shot.end.clone();
    }
    Ok(out)
}

/// A number of pixels with two decimals, trailing zeros dropped.
fn px(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// Colour of a sphere by contact.
fn contact_colour(c: Contact) -> &'static str {
    match c {
        Contact::Fluid => "#2563eb",
        Contact::Substrate => "#b45309",
        Contact::Both => "#7c3aed",
    }
}

/// Per-sphere contacts of a medium.
fn contacts(m: &Medium, n: usize) -> Vec<Contact> {
    match m {
        Medium::Viscous => vec![Contact::Fluid; n],
        Medium::Friction { .. } => vec![Contact::Substrate; n],
        Medium::Mixed { contacts, .. } => contacts.clone(),
        Medium::Interface { regions, .. } => vec![regions[0]; n], // never stored: push() resolves it
    }
}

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

fn render(movie: &Movie, at: Option<usize>) -> String {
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
    let (lo, hi) =
        frames.iter().flat_map(|f| f.positions.iter()).fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    // The camera: fixed if everything fits with a margin, else on the centroid.
    let follow = (hi - lo) * s + 2.0 * r > 0.9 * w;
    let origin = w / 2.0;
    let tx = |c: f64| px(origin - c * s);
    let cam: Vec<String> =
        frames.iter().map(|f| format!("{},0", tx(if follow { centroid(f) } else { (lo + hi) / 2.0 }))).collect();

    let mut o = String::new();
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
    // Medium, per step: fluid shading when a sphere is in fluid, a substrate when one touches it.
    let media: Vec<Vec<Contact>> = film.shots.iter().map(|sh| contacts(&sh.medium, n)).collect();
    let fluid: Vec<bool> = media.iter().map(|c| c.iter().any(|&c| c != Contact::Substrate)).collect();
    let bg: Vec<String> = fluid.iter().map(|&f| if f { "#dbeafe" } else { "#fafaf9" }.to_string()).collect();
    let (v, el) = an.discrete("fill", &bg);
    let _ = writeln!(o, "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"{v}\">{el}</rect>", px(w), px(view_h));
    let ground: Vec<String> =
        media.iter().map(|c| if c.iter().any(|&c| c != Contact::Fluid) { "1" } else { "0" }.to_string()).collect();
    let (v, el) = an.discrete("opacity", &ground);
    let _ = writeln!(
        o,
        "<rect x=\"0\" y=\"{}\" width=\"{}\" height=\"14\" fill=\"#a16207\" opacity=\"{v}\">{el}</rect>",
        px(y0 + r),
        px(w)
    );
    // The world, moved by the camera: ruler, trail, arms, spheres.
    let (v, el) = an.linear("transform", &cam);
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
    // Overlays: title, scale caption, time, medium and context, events.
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
    // Strip: centroid displacement against time, revealed as time passes.
    let (sx0, sx1, sy0, sy1) = (60.0, w - 20.0, view_h + 14.0, h - 24.0);
    let disp: Vec<f64> = frames.iter().map(|f| centroid(f) - c0).collect();
    let (dmin, dmax) = disp.iter().fold((0.0f64, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
    let span = (dmax - dmin).max(1e-9);
    let t_end = frames.last().map_or(1.0, |f| f.time).max(1e-12);
    let fx = |t: f64| sx0 + (sx1 - sx0) * t / t_end;
    let fy = |d: f64| sy1 - (sy1 - sy0) * (d - dmin) / span;
    let _ = writeln!(
        o,
        "<rect x=\"0\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\"/>",
        px(view_h),
        px(w),
        px(strip_h)
    );
    for (a, b, f) in runs(&fluid) {
        let _ = writeln!(
            o,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>",
            px(fx(a as f64 * dt)),
            px(sy0),
            px(fx(b as f64 * dt) - fx(a as f64 * dt)),
            px(sy1 - sy0),
            if f { "#dbeafe" } else { "#fef3c7" }
        );
    }
    let _ =
        writeln!(o, "<path d=\"M{} {}V{}H{}\" stroke=\"#44403c\" fill=\"none\"/>", px(sx0), px(sy0), px(sy1), px(sx1));
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"11\">{dmax:.3}</text>",
        px(sx0 - 4.0),
        px(sy0 + 8.0)
    );
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"11\">{dmin:.3}</text>",
        px(sx0 - 4.0),
        px(sy1)
    );
    let _ = writeln!(
        o,
        "<text x=\"{}\" y=\"{}\" font-size=\"11\">centroid displacement (arm lengths) against time, 0 … {t_end:.1}; blue: fluid, amber: substrate</text>",
        px(sx0),
        px(h - 8.0)
    );
    let mut d = String::new();
    for (i, (f, x)) in frames.iter().zip(&disp).enumerate() {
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
    o.push_str("</svg>\n");
    o
}

/// Text escaped for XML.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
