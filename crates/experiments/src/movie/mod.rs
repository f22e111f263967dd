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
//!
//! * this module — [`Movie`]: options checked, frames computed by the physics;
//! * [`film`] — [`Film`], the record of a chain's steps;
//! * `render` — the SVG, one function per part of the picture;
//! * [`specs`] — the films of trained agents and the report's movies (the paper's SI Movies 1–3);
//! * [`picture`] — one robot as it stands, drawn as an RGB image ([`Picture`], [`Scene`],
//!   [`RobotEnv::draw`](crate::world::RobotEnv::draw)): the Python package's `render()`;
//! * [`plane`] — a planar robot on its course, drawn the same way ([`PlaneScene`]);
//! * [`plane_film`] — a planar course as an animated SVG ([`PlaneFilm`]).

pub mod film;
pub mod picture;
pub mod plane;
pub mod plane_film;
mod render;
pub mod specs;

use microbot_physics::{PhysicsError, RobotParams, Simulator};
use thiserror::Error;

pub use film::{Film, Shot};
pub use picture::{Picture, Scene};
pub use plane::PlaneScene;
pub use plane_film::PlaneFilm;
pub use specs::{MovieSpec, agent_film, movies, write_movies};

use render::render;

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
    /// A recorded step does not fit the chain (the 1-based step is named).
    #[error("step {step}: {reason}")]
    Shot {
        /// 1-based step.
        step: usize,
        /// What is wrong.
        reason: String,
    },
    /// The film has no step.
    #[error("the film is empty (no action step)")]
    Empty,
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
    /// use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
    /// let p = RobotValidParams::default();
    /// let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
    /// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    /// let mut film = Film::new(p, chain.clone(), "swimming");
    /// for a in [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]] {
    ///     let rates = sim.step(&mut chain, &a).unwrap().rates.to_vec();
    ///     film.push(Medium::Viscous, rates, chain.clone(), None, None).unwrap();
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
        let reach =
            self.film.start().n_spheres() as f64 * self.film.params().arm_max() + 2.0 * self.film.params().radius();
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
    let p = film.params();
    let sub = RobotParams { dt: p.dt() / k as f64, ..*p.params() }
        .check()
        .map_err(|error| MovieError::Physics { step: 0, error })?;
    let n = film.start().n_spheres();
    let mut sims: Vec<Simulator> = vec![];
    let mut out = Vec::with_capacity(film.steps() * k + 1);
    out.push(Frame { time: 0.0, step: 0, positions: film.start().positions().collect() });
    let mut from = film.start().clone();
    for (i, shot) in film.shots().iter().enumerate() {
        let physics = |error| MovieError::Physics { step: i + 1, error };
        let s = match sims.iter().position(|s| *s.medium() == shot.medium && s.flow() == shot.flow.as_ref()) {
            Some(s) => s,
            None => {
                let mut sim = Simulator::new(sub, shot.medium.clone(), n).map_err(physics)?;
                if let Some(flow) = &shot.flow {
                    sim = sim.with_flow(flow.clone()).map_err(physics)?;
                }
                sims.push(sim);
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
