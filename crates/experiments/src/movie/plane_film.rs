//! A planar robot's course as a movie seen from above (`microbot animate --planar`): an SVG
//! that plays by itself (SMIL `<animate>`, no JavaScript), one frame per action step.
//!
//! **The camera** is fixed for the film: the square of half-width `h`, centred on the box that
//! bounds every sphere of every frame, the target and the obstacles, `h` half the box's longer
//! side plus one unit. A lab point `(x, y)` is drawn at `u = W/2 + s (x − x_c)`,
//! `v = W/2 − s (y − y_c)` (`y` up), `s = W / 2h` pixels per unit length: distances, angles and
//! the robot's size are true to scale.
//!
//! **Layers**, bottom to top: the medium's shade (the figures' slate for the fluid, sand for the
//! substrate; at an interface its region drawn as its shape — a half-plane clipped to the view,
//! or a disk — over the other side's shade), a faint grid every unit of length, the obstacles
//! (dark discs of their radius), the target (a red circle of the success radius around a dot),
//! the centroid's path (faint in full, drawn over in dark as the robot goes), the arms, and the
//! spheres in their contact's tone (which changes where a sphere crosses a shore; sphere 1,
//! whose arm sets the heading, ringed in red). Frame `k` is the robot after `k` steps, shown for
//! `seconds_per_step`; the film loops. Coordinates are written with two decimals of a pixel.

use std::fmt::Write as _;

use microbot_physics::Contact;
use microbot_physics::planar::{PlanarMedium, Region};

use super::MovieError;
use super::plane::contact_of;
use super::render::{px, xml};
use crate::plot::{FLUID_SHADE, SUBSTRATE_SHADE, contact_tone, hex};

/// A planar course as it was run: the spheres' positions after each step, and what it ran in.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFilm {
    /// Per frame (the start, then after each step), each sphere's position in the lab.
    pub positions: Vec<Vec<[f64; 2]>>,
    /// The spheres' radius `R`.
    pub radius: f64,
    /// The medium (its region drawn at an interface, the spheres' contacts in a mixture).
    pub medium: PlanarMedium,
    /// The target, if the course has one, and its success radius.
    pub target: Option<([f64; 2], f64)>,
    /// The obstacles' centres, and their radius.
    pub obstacles: (Vec<[f64; 2]>, f64),
    /// The title written in the top left corner.
    pub title: String,
}

/// The polygon `poly` cut to its part where `n · x ≥ offset` (one Sutherland–Hodgman pass).
fn clip(poly: &[[f64; 2]], n: [f64; 2], offset: f64) -> Vec<[f64; 2]> {
    let side = |p: [f64; 2]| n[0] * p[0] + n[1] * p[1] - offset;
    let mut out = vec![];
    for (k, &a) in poly.iter().enumerate() {
        let b = poly[(k + 1) % poly.len()];
        let (da, db) = (side(a), side(b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

impl PlaneFilm {
    /// The camera: the centre of the square shown and its half-width (module documentation).
    pub fn view(&self) -> ([f64; 2], f64) {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut grow = |p: [f64; 2], r: f64| {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d] - r);
                hi[d] = hi[d].max(p[d] + r);
            }
        };
        self.positions.iter().flatten().for_each(|p| grow(*p, self.radius));
        if let Some((g, r)) = self.target {
            grow(g, r);
        }
        self.obstacles.0.iter().for_each(|o| grow(*o, self.obstacles.1));
        let half = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]) + 1.0;
        ([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])], half)
    }

    /// The movie, `width` pixels square, each step shown for `seconds_per_step`.
    ///
    /// ```
    /// use experiments::movie::PlaneFilm;
    /// use microbot_physics::planar::{Pairwise, PlanarMedium};
    /// let frames = (0..3).map(|k| vec![[0.1 * k as f64, 0.0], [1.0, 0.0], [2.0, 0.1 * k as f64]]).collect();
    /// let film = PlaneFilm {
    ///     positions: frames, radius: 0.1, medium: PlanarMedium::Viscous(Pairwise::Oseen),
    ///     target: Some(([4.0, 0.0], 0.5)), obstacles: (vec![], 1.0), title: "a swimmer".into(),
    /// };
    /// let svg = film.svg(0.05, 400).unwrap();
    /// assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
    /// assert_eq!(svg.matches("attributeName=\"cx\"").count(), 3); // each sphere moves
    /// assert!(svg.contains("dur=\"0.1s\""));                     // two steps of 0.05 s
    /// assert!(film.svg(0.0, 400).is_err());
    /// ```
    pub fn svg(&self, seconds_per_step: f64, width: u32) -> Result<String, MovieError> {
        let option = |option, reason: String| Err(MovieError::Option { option, reason });
        if !(seconds_per_step > 0.0 && seconds_per_step.is_finite()) {
            return option("seconds_per_step", format!("must be positive, got {seconds_per_step}"));
        }
        if !(100..=4000).contains(&width) {
            return option("width", format!("must be in 100..=4000 pixels, got {width}"));
        }
        let n = self.positions.first().map_or(0, Vec::len);
        if self.positions.len() < 2 || n == 0 {
            return Err(MovieError::Empty);
        }
        if let Some(k) = self.positions.iter().position(|f| f.len() != n) {
            return Err(MovieError::Shot {
                step: k,
                reason: format!("{} spheres, the first frame {n}", self.positions[k].len()),
            });
        }
        if let Some(k) = self.positions.iter().position(|f| f.iter().flatten().any(|v| !v.is_finite())) {
            return Err(MovieError::Shot { step: k, reason: "a position is not finite".into() });
        }
        let w = f64::from(width);
        let ([cx, cy], half) = self.view();
        let s = w / (2.0 * half);
        let at = |p: [f64; 2]| (w / 2.0 + s * (p[0] - cx), w / 2.0 - s * (p[1] - cy));
        let frames = self.positions.len();
        let dur = format!("{}s", px((frames - 1) as f64 * seconds_per_step));
        let anim = |attr: &str, values: Vec<String>| {
            format!(
                "<animate attributeName=\"{attr}\" dur=\"{dur}\" repeatCount=\"indefinite\" values=\"{}\"/>",
                values.join(";")
            )
        };
        let mut o = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{width}\" viewBox=\"0 0 {width} {width}\">\n"
        );
        // The medium.
        let shade = |c: Contact| hex(if c.on_substrate() { SUBSTRATE_SHADE.0 } else { FLUID_SHADE.0 });
        let ground = match &self.medium {
            PlanarMedium::Interface { outside, .. } => *outside,
            m => contact_of(m, 0, [cx, cy]),
        };
        let _ = writeln!(o, "<rect width=\"{width}\" height=\"{width}\" fill=\"{}\"/>", shade(ground));
        if let PlanarMedium::Interface { region, inside, .. } = &self.medium {
            match *region {
                Region::HalfPlane { normal, offset } => {
                    let box_ = [
                        [cx - half, cy - half],
                        [cx + half, cy - half],
                        [cx + half, cy + half],
                        [cx - half, cy + half],
                    ];
                    let part = clip(&box_, normal, offset);
                    if !part.is_empty() {
                        let points: Vec<String> =
                            part.iter().map(|p| at(*p)).map(|(u, v)| format!("{},{}", px(u), px(v))).collect();
                        let _ = writeln!(o, "<polygon points=\"{}\" fill=\"{}\"/>", points.join(" "), shade(*inside));
                    }
                }
                Region::Disk { centre, radius } => {
                    let (u, v) = at(centre);
                    let _ = writeln!(
                        o,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>",
                        px(u),
                        px(v),
                        px(s * radius),
                        shade(*inside)
                    );
                }
            }
        }
        // The grid.
        let _ = writeln!(o, "<g stroke=\"#94a3b8\" stroke-opacity=\"0.35\" stroke-width=\"1\">");
        for k in (cx - half).ceil() as i64..=(cx + half).floor() as i64 {
            let u = at([k as f64, 0.0]).0;
            let _ = writeln!(o, "<line x1=\"{0}\" y1=\"0\" x2=\"{0}\" y2=\"{width}\"/>", px(u));
        }
        for k in (cy - half).ceil() as i64..=(cy + half).floor() as i64 {
            let v = at([0.0, k as f64]).1;
            let _ = writeln!(o, "<line x1=\"0\" y1=\"{0}\" x2=\"{width}\" y2=\"{0}\"/>", px(v));
        }
        o += "</g>\n";
        for c in &self.obstacles.0 {
            let (u, v) = at(*c);
            let _ = writeln!(
                o,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"#44403c\" stroke=\"#0c0a09\"/>",
                px(u),
                px(v),
                px(s * self.obstacles.1)
            );
        }
        if let Some((g, r)) = self.target {
            let (u, v) = at(g);
            let _ = writeln!(
                o,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"#dc2626\" stroke-width=\"2\"/>",
                px(u),
                px(v),
                px(s * r)
            );
            let _ = writeln!(o, "<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"#dc2626\"/>", px(u), px(v));
        }
        // The centroid's path: faint in full, drawn over as the robot goes.
        let centroids: Vec<(f64, f64)> = self
            .positions
            .iter()
            .map(|f| {
                at([f.iter().map(|p| p[0]).sum::<f64>() / n as f64, f.iter().map(|p| p[1]).sum::<f64>() / n as f64])
            })
            .collect();
        let mut walked = vec![0.0];
        for p in centroids.windows(2) {
            walked.push(walked[walked.len() - 1] + (p[1].0 - p[0].0).hypot(p[1].1 - p[0].1));
        }
        let length = walked[walked.len() - 1].max(1e-9);
        let points: Vec<String> = centroids.iter().map(|(u, v)| format!("{},{}", px(*u), px(*v))).collect();
        let points = points.join(" ");
        let _ = writeln!(
            o,
            "<polyline points=\"{points}\" fill=\"none\" stroke=\"#475569\" stroke-opacity=\"0.3\" stroke-width=\"1.5\"/>"
        );
        let _ = writeln!(
            o,
            "<polyline points=\"{points}\" fill=\"none\" stroke=\"#1c1917\" stroke-width=\"1.5\" stroke-dasharray=\"{0} {0}\">{1}</polyline>",
            px(length),
            anim("stroke-dashoffset", walked.iter().map(|d| px(length - d)).collect())
        );
        // The robot.
        let coord = |i: usize, d: usize| -> Vec<String> {
            self.positions.iter().map(|f| at(f[i])).map(|uv| px(if d == 0 { uv.0 } else { uv.1 })).collect()
        };
        let r = (s * self.radius).max(2.0);
        let arm = (r / 1.5).clamp(2.0, 8.0);
        for i in 0..n - 1 {
            let _ = writeln!(
                o,
                "<line stroke=\"#1c1917\" stroke-width=\"{}\" stroke-linecap=\"round\">{}{}{}{}</line>",
                px(arm),
                anim("x1", coord(i, 0)),
                anim("y1", coord(i, 1)),
                anim("x2", coord(i + 1, 0)),
                anim("y2", coord(i + 1, 1))
            );
        }
        for i in 0..n {
            let tones: Vec<String> =
                self.positions.iter().map(|f| hex(contact_tone(contact_of(&self.medium, i, f[i])))).collect();
            let fill =
                if tones.iter().all(|t| *t == tones[0]) { format!(" fill=\"{}\"", tones[0]) } else { String::new() };
            let ring = if i == 0 { "#dc2626" } else { "#0c0a09" };
            let _ = write!(o, "<circle r=\"{}\"{fill} stroke=\"{ring}\" stroke-width=\"1.5\">", px(r));
            o += &anim("cx", coord(i, 0));
            o += &anim("cy", coord(i, 1));
            if fill.is_empty() {
                let times: Vec<String> =
                    (0..frames).map(|k| format!("{:.5}", k as f64 / (frames - 1) as f64)).collect();
                let _ = write!(
                    o,
                    "<animate attributeName=\"fill\" calcMode=\"discrete\" dur=\"{dur}\" repeatCount=\"indefinite\" keyTimes=\"{}\" values=\"{}\"/>",
                    times.join(";"),
                    tones.join(";")
                );
            }
            o += "</circle>\n";
        }
        let title = xml(&self.title);
        let _ = writeln!(
            o,
            "<text x=\"10\" y=\"22\" font-family=\"sans-serif\" font-size=\"16\" fill=\"#1c1917\">{title}</text>"
        );
        o += "</svg>\n";
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use microbot_physics::planar::Pairwise;

    fn film(medium: PlanarMedium) -> PlaneFilm {
        let positions = (0..5).map(|k| (0..3).map(|i| [i as f64 + 0.5 * k as f64, 0.0]).collect()).collect();
        PlaneFilm {
            positions,
            radius: 0.1,
            medium,
            target: Some(([5.0, 0.0], 0.5)),
            obstacles: (vec![[3.0, 2.0]], 0.5),
            title: "a <test>".into(),
        }
    }

    /// Every sphere, target, obstacle and frame is inside the picture.
    #[test]
    fn the_camera_holds_the_whole_course() {
        let f = film(PlanarMedium::Viscous(Pairwise::Oseen));
        let ([cx, cy], half) = f.view();
        for p in f.positions.iter().flatten().chain([&[5.0, 0.0], &[3.0, 2.0]]) {
            assert!((p[0] - cx).abs() < half && (p[1] - cy).abs() < half, "{p:?}");
        }
    }

    /// The first sphere's x is animated through its frames at the picture's scale: frame `k`'s
    /// value is the lab position drawn by `u = W/2 + s (x − x_c)`.
    #[test]
    fn a_spheres_frames_are_its_positions_to_scale() {
        let f = film(PlanarMedium::Friction { coefficients: vec![1.0; 3] });
        let svg = f.svg(0.1, 400).unwrap();
        let ([cx, _], half) = f.view();
        let s = 400.0 / (2.0 * half);
        let want: Vec<String> = (0..5).map(|k| px(200.0 + s * (0.5 * k as f64 - cx))).collect();
        assert!(svg.contains(&format!(
            "attributeName=\"cx\" dur=\"0.4s\" repeatCount=\"indefinite\" values=\"{}\"",
            want.join(";")
        )));
        assert!(svg.contains("a &lt;test&gt;"));
        assert!(svg.contains(&hex(SUBSTRATE_SHADE.0)) && !svg.contains("attributeName=\"fill\""));
    }

    /// Across a shore the substrate side is drawn as its half-plane, and a sphere that crosses
    /// changes tone on the frame it does.
    #[test]
    fn a_shore_is_drawn_and_crossed() {
        let region = Region::HalfPlane { normal: [1.0, 0.0], offset: 2.2 };
        let f = film(PlanarMedium::Interface {
            region,
            inside: Contact::Substrate,
            outside: Contact::Fluid,
            coefficients: vec![1.0; 3],
            pairwise: Pairwise::Oseen,
        });
        let svg = f.svg(0.1, 400).unwrap();
        assert!(svg.contains("<polygon points=") && svg.contains(&hex(SUBSTRATE_SHADE.0)));
        // Sphere 1 goes 0, 0.5, …, 2: always in the fluid; sphere 2 crosses 2.2 at frame 3.
        let fills: Vec<&str> = svg.matches("attributeName=\"fill\"").collect();
        assert_eq!(fills.len(), 2);
        let (fluid, sand) = (hex(contact_tone(Contact::Fluid)), hex(contact_tone(Contact::Substrate)));
        assert!(svg.contains(&format!("values=\"{fluid};{fluid};{fluid};{sand};{sand}\"")));
        assert_eq!(
            clip(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]], [1.0, 0.0], 2.2),
            vec![[2.2, 0.0], [4.0, 0.0], [4.0, 4.0], [2.2, 4.0]]
        );
    }

    /// Films that cannot be drawn are refused by name.
    #[test]
    fn bad_films_are_refused() {
        let mut f = film(PlanarMedium::Viscous(Pairwise::Oseen));
        assert!(f.svg(0.1, 50).unwrap_err().to_string().starts_with("width"));
        f.positions[2][1][0] = f64::NAN;
        assert!(f.svg(0.1, 400).unwrap_err().to_string().contains("not finite"));
        f.positions.truncate(1);
        assert!(matches!(f.svg(0.1, 400), Err(MovieError::Empty)));
    }
}
