//! One picture of a planar robot on its course, seen from above: what
//! `PlanarTargetEnv(render_mode="rgb_array")` returns.
//!
//! The camera is fixed for a course: it shows the square of half-width
//! `h = |g − c₀|/2 + (N − 1) L_max + 1` centred between the start `c₀` (the origin, where every
//! episode starts) and the target `g`, widened to keep the robot inside if it wanders off. A lab
//! point `(x, y)` is drawn at column `u = W/2 + s (x − x_c)` and row `v = H/2 − s (y − y_c)`
//! (`y` up), `s = min(W, H) / 2h` pixels per unit length, so distances and angles are true to
//! scale. Over the medium's shade (the figures' slate for the fluid, sand for the substrate, each
//! pixel by its region at an interface) a faint grid marks every unit of length; the target is a red circle of the success radius
//! around a dot, the obstacles dark discs of their radius, the arms dark segments and the
//! spheres discs in their contact's tone (sphere 1, whose arm sets the heading, ringed in red):
//! where the centre stands at an interface, its own in a mixed medium.

use microbot_physics::Contact;
use microbot_physics::planar::{Linkage, PlanarMedium, Region};
use plotters::style::RGBColor;

use super::picture::{ARM, ORIGIN, OUTLINE, Picture};
use crate::plot::{FLUID_SHADE, SUBSTRATE_SHADE, contact_tone};
use crate::world::target::TargetEnv;

const GRID: RGBColor = RGBColor(148, 163, 184);
const OBSTACLE: RGBColor = RGBColor(68, 64, 60);

/// What a picture of a planar course shows (module documentation).
#[derive(Debug, Clone, Copy)]
pub struct PlaneScene<'a> {
    /// Each sphere's position in the lab.
    pub positions: &'a [[f64; 2]],
    /// The spheres' radius `R`.
    pub radius: f64,
    /// The medium (its region drawn at an interface, the spheres' contacts in a mixture).
    pub medium: &'a PlanarMedium,
    /// The target `g`.
    pub target: [f64; 2],
    /// The success radius around it.
    pub success_radius: f64,
    /// The obstacles' centres.
    pub obstacles: &'a [[f64; 2]],
    /// Their radius.
    pub obstacle_radius: f64,
    /// The camera: the centre of the square shown and its half-width (lab units).
    pub view: ([f64; 2], f64),
}

impl PlaneScene<'_> {
    /// Draws the scene over `picture`.
    ///
    /// ```
    /// use experiments::movie::{Picture, PlaneScene};
    /// use microbot_physics::planar::{Pairwise, PlanarMedium};
    /// let mut p = Picture::new(200, 200).unwrap();
    /// let robot = [[0.0, 0.0], [0.8, 0.0], [1.6, 0.0]];
    /// let scene = PlaneScene {
    ///     positions: &robot, radius: 0.1, medium: &PlanarMedium::Viscous(Pairwise::Oseen), target: [5.0, 5.0], success_radius: 1.0,
    ///     obstacles: &[], obstacle_radius: 1.0, view: ([2.5, 2.5], 5.0),
    /// };
    /// scene.draw(&mut p);
    /// assert_eq!(p.pixel(1, 1), [226, 232, 240]); // the fluid's slate in a corner
    /// assert_eq!(p.pixel(150, 50), [220, 38, 38]); // the target's dot, red
    /// ```
    pub fn draw(&self, picture: &mut Picture) {
        let (w, h) = (picture.width() as f64, picture.height() as f64);
        let ([cx, cy], half) = self.view;
        let s = w.min(h) / (2.0 * half);
        let at = |p: [f64; 2]| (w / 2.0 + s * (p[0] - cx), h / 2.0 - s * (p[1] - cy));
        let shade_of = |c: Contact| if c.on_substrate() { SUBSTRATE_SHADE.0 } else { FLUID_SHADE.0 };
        if let PlanarMedium::Interface { region, inside, outside, .. } = self.medium {
            for v in 0..picture.height() {
                for u in 0..picture.width() {
                    let x = [cx + (u as f64 + 0.5 - w / 2.0) / s, cy - (v as f64 + 0.5 - h / 2.0) / s];
                    let c = if region.contains(x) { *inside } else { *outside };
                    picture.blend(u as i64, v as i64, shade_of(c), 1.0);
                }
            }
        } else {
            let ground = shade_of(contact_of(self.medium, 0, [0.0; 2]));
            picture.rect((0, picture.width() as i64), (0, picture.height() as i64), ground);
        }
        // The grid, one line per unit of length, faint.
        let (x0, x1) = ((cx - w / (2.0 * s)).floor() as i64, (cx + w / (2.0 * s)).ceil() as i64);
        let (y0, y1) = ((cy - h / (2.0 * s)).floor() as i64, (cy + h / (2.0 * s)).ceil() as i64);
        for k in x0..=x1 {
            let u = at([k as f64, 0.0]).0.floor() as i64;
            for v in 0..picture.height() as i64 {
                picture.blend(u, v, GRID, 0.25);
            }
        }
        for k in y0..=y1 {
            let v = at([0.0, k as f64]).1.floor() as i64;
            for u in 0..picture.width() as i64 {
                picture.blend(u, v, GRID, 0.25);
            }
        }
        for o in self.obstacles {
            picture.disc(at(*o), s * self.obstacle_radius, OBSTACLE, OUTLINE);
        }
        picture.ring(at(self.target), s * self.success_radius, 2.0, ORIGIN);
        picture.disc(at(self.target), 3.0, ORIGIN, ORIGIN);
        let r = (s * self.radius).max(2.0);
        let half_arm = (r / 3.0).clamp(1.0, 4.0);
        for pair in self.positions.windows(2) {
            picture.segment(at(pair[0]), at(pair[1]), half_arm, ARM);
        }
        for (i, p) in self.positions.iter().enumerate() {
            let tone = contact_tone(contact_of(self.medium, i, *p));
            picture.disc(at(*p), r, tone, if i == 0 { ORIGIN } else { OUTLINE });
        }
    }
}

/// The contact of sphere `i` standing at `x` in `medium`: the medium's one, its own in a mixture,
/// its region's at an interface.
pub(super) fn contact_of(medium: &PlanarMedium, i: usize, x: [f64; 2]) -> Contact {
    match medium {
        PlanarMedium::Viscous(_) => Contact::Fluid,
        PlanarMedium::Friction { .. } => Contact::Substrate,
        PlanarMedium::Mixed { contacts, .. } => contacts.get(i).copied().unwrap_or(Contact::Fluid),
        PlanarMedium::Interface { region, inside, outside, .. } => {
            if region.contains(x) {
                *inside
            } else {
                *outside
            }
        }
    }
}

impl TargetEnv {
    /// Draws robot `e` on its course as it stands over `picture` (module documentation).
    ///
    /// ```
    /// use experiments::movie::Picture;
    /// use experiments::world::target::{TargetEnv, TargetTask};
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, PlanarMedium};
    /// let task = TargetTask { distance: 10.0, success_radius: 1.0, max_steps: 500, joint_max: DEFAULT_JOINT_MAX, obstacles: 1, obstacle_radius: 0.8 };
    /// let crawl = PlanarMedium::Friction { coefficients: vec![1.0; 3] };
    /// let env = TargetEnv::new(RobotValidParams::default(), crawl, 3, 1, task, 7).unwrap();
    /// let mut p = Picture::new(300, 300).unwrap();
    /// env.draw(0, &mut p);
    /// let sand = p.rgb().chunks(3).filter(|c| *c == [240, 228, 196]).count();
    /// assert!(sand > 300 * 300 / 2); // the substrate's sand, under a faint grid
    /// ```
    pub fn draw(&self, e: usize, picture: &mut Picture) {
        self.draw_course(self.robot(e), self.target(e), self.obstacles(e), self.shore(e), picture);
    }

    /// Draws where robot `e`'s last episode ended ([`TargetEnv::finished`]); `false` (and nothing
    /// drawn) if none has since the last reset.
    pub fn draw_finished(&self, e: usize, picture: &mut Picture) -> bool {
        let Some(course) = self.finished(e) else { return false };
        self.draw_course(&course.robot, course.target, &course.obstacles, course.shore, picture);
        true
    }

    fn draw_course(
        &self,
        robot: &Linkage,
        g: [f64; 2],
        obstacles: &[[f64; 2]],
        shore: Option<Region>,
        picture: &mut Picture,
    ) {
        // The course's own shore, where each course has one.
        let mut medium = self.medium().clone();
        if let (Some(r), PlanarMedium::Interface { region, .. }) = (shore, &mut medium) {
            *region = r;
        }
        let positions = robot.positions();
        let (task, params) = (self.task(), self.params());
        let reach = (positions.len() as f64 - 1.0) * params.arm_max();
        let centre = [0.5 * g[0], 0.5 * g[1]];
        let c = robot.centroid();
        let half = (0.5 * (g[0].hypot(g[1])) + reach + 1.0).max((c[0] - centre[0]).hypot(c[1] - centre[1]) + reach);
        PlaneScene {
            positions: &positions,
            radius: params.radius(),
            medium: &medium,
            target: g,
            success_radius: task.success_radius,
            obstacles,
            obstacle_radius: task.obstacle_radius,
            view: (centre, half),
        }
        .draw(picture);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::target::TargetTask;
    use microbot_physics::RobotValidParams;
    use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise};
    use microbot_rl::{StepBatch, VecEnv};

    fn course(medium: PlanarMedium, obstacles: usize) -> TargetEnv {
        let task = TargetTask {
            distance: 10.0,
            success_radius: 1.0,
            max_steps: 100,
            joint_max: DEFAULT_JOINT_MAX,
            obstacles,
            obstacle_radius: 0.8,
        };
        let p = RobotValidParams::default();
        let mut env = TargetEnv::new(p, medium, 3, 1, task, 3).unwrap();
        let robot = Linkage::new([0.0, 0.0], 0.0, &[0.8, 0.8], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
        env.set_course(0, robot, [10.0, 0.0], vec![[5.0, 0.0]; obstacles]);
        env
    }

    /// The view's half-width is 10/2 + 2 + 1 = 8 units, 25 px per unit on a 400 px square,
    /// centred at (5, 0): the obstacle's centre at the picture's centre, the target 125 px to
    /// its right, sphere 1 (ringed red) 125 px to its left, each in its colour.
    #[test]
    fn the_course_is_drawn_true_to_scale_from_above() {
        let env = course(PlanarMedium::Viscous(Pairwise::Oseen), 1);
        let mut p = Picture::new(400, 400).unwrap();
        env.draw(0, &mut p);
        let rgb = |c: RGBColor| [c.0, c.1, c.2];
        assert_eq!(p.pixel(200, 200), rgb(OBSTACLE));
        assert_eq!(p.pixel(325, 200), rgb(ORIGIN), "the target's dot");
        assert_eq!(p.pixel(325, 175), rgb(ORIGIN), "the success circle, one unit above the target");
        assert_eq!(p.pixel(332, 188), rgb(FLUID_SHADE.0), "inside the circle, the fluid");
        // Sphere 2 at (0.8, 0): column 75 + 20; its disc in the fluid's tone.
        assert_eq!(p.pixel(95, 200), rgb(contact_tone(Contact::Fluid)));
        // Sphere 1's outline is red, sphere 2's dark: two pixels above each centre.
        assert!(p.pixel(75, 198)[0] > 120 && p.pixel(95, 198)[0] < 60, "{:?} {:?}", p.pixel(75, 198), p.pixel(95, 198));
    }

    /// On the substrate the ground is sand and the spheres its darker tone; the same robot.
    #[test]
    fn a_crawler_is_drawn_on_sand() {
        let env = course(PlanarMedium::Friction { coefficients: vec![1.0; 3] }, 0);
        let mut p = Picture::new(400, 400).unwrap();
        env.draw(0, &mut p);
        let rgb = |c: RGBColor| [c.0, c.1, c.2];
        assert_eq!(p.pixel(3, 3), rgb(SUBSTRATE_SHADE.0));
        assert_eq!(p.pixel(95, 200), rgb(contact_tone(Contact::Substrate)));
    }

    /// A robot that wandered off widens the view to keep it inside.
    #[test]
    fn a_robot_off_its_course_stays_in_the_picture() {
        let mut env = course(PlanarMedium::Viscous(Pairwise::Oseen), 0);
        let p = RobotValidParams::default();
        let far = Linkage::new([-20.0, 14.0], 1.0, &[0.8, 0.8], &[0.3], &p, DEFAULT_JOINT_MAX).unwrap();
        env.set_course(0, far, [10.0, 0.0], vec![]);
        let mut pic = Picture::new(300, 300).unwrap();
        env.draw(0, &mut pic);
        let tone = contact_tone(Contact::Fluid);
        let found = (0..300).any(|v| (0..300).any(|u| pic.pixel(u, v) == [tone.0, tone.1, tone.2]));
        assert!(found, "a sphere is in the picture");
    }

    /// The episode's last picture shows where it ended, not the next course the robot has
    /// begun: a robot that reaches its target is drawn at it.
    #[test]
    fn the_last_step_of_an_episode_is_drawn_where_it_ended() {
        let mut env = course(PlanarMedium::Friction { coefficients: vec![1.0; 3] }, 0);
        let p = RobotValidParams::default();
        let near = Linkage::new([9.0, 0.0], 0.0, &[0.8, 0.8], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
        env.set_course(0, near, [10.4, 0.0], vec![]);
        let mut pic = Picture::new(400, 400).unwrap();
        assert!(!env.draw_finished(0, &mut pic), "no episode has ended");
        let mut out = StepBatch::new(1, env.obs_dim());
        env.step(&[0.0, 0.0, 0.0], &mut out);
        assert!(out.terminated[0], "the centroid was within the success radius");
        assert!(env.draw_finished(0, &mut pic));
        let ended = env.finished(0).unwrap();
        assert_eq!(ended.target, [10.4, 0.0]);
        assert_eq!(ended.robot.origin, [9.0, 0.0]);
        assert_ne!(env.robot(0).origin, [9.0, 0.0], "the robot has begun its next course");
        let mut obs = vec![0.0; env.obs_dim()];
        env.reset(&mut obs);
        assert!(env.finished(0).is_none(), "a reset forgets it");
    }

    /// At a shore the ground is drawn by region, fluid on one side and sand on the other, and
    /// each sphere in the tone of where it stands.
    #[test]
    fn a_shore_is_drawn_by_region() {
        use microbot_physics::planar::Region;
        let shore = PlanarMedium::Interface {
            region: Region::HalfPlane { normal: [1.0, 0.0], offset: 0.4 },
            inside: Contact::Substrate,
            outside: Contact::Fluid,
            coefficients: vec![1.0; 3],
            pairwise: Pairwise::Oseen,
        };
        let env = course(shore, 0);
        let mut p = Picture::new(400, 400).unwrap();
        env.draw(0, &mut p);
        let rgb = |c: RGBColor| [c.0, c.1, c.2];
        // x = 0.4 is column 200 + 25 (0.4 − 5) = 85: fluid left of it, sand right of it.
        assert_eq!(p.pixel(40, 30), rgb(FLUID_SHADE.0));
        assert_eq!(p.pixel(130, 30), rgb(SUBSTRATE_SHADE.0));
        // Sphere 1 at x = 0 swims, sphere 2 at 0.8 stands on the substrate.
        assert_eq!(p.pixel(75, 200), rgb(contact_tone(Contact::Fluid)));
        assert_eq!(p.pixel(95, 200), rgb(contact_tone(Contact::Substrate)));
    }
}
