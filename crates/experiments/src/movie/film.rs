//! A [`Film`]: what a chain did, step by step — the medium, the arm rates the physics applied,
//! the state reached and, when an agent drove it, the acting context and the detector's events.

use microbot_physics::{Chain, Flow, Medium, RobotValidParams};

use super::MovieError;

/// One recorded action step.
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    /// The medium of the step.
    pub medium: Medium,
    /// The background flow of the step, if any.
    pub flow: Option<Flow>,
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
/// use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
/// let p = RobotValidParams::default();
/// let mut sim = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
/// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
/// let mut film = Film::new(p, chain.clone(), "crawling");
/// for a in [[-1.0, 0.0], [1.0, -1.0], [0.0, 1.0]] {
///     let rates = sim.step(&mut chain, &a).unwrap().rates.to_vec();
///     film.push(sim.medium().clone(), rates, chain.clone(), None, None).unwrap();
/// }
/// assert_eq!(film.steps(), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    pub(super) params: RobotValidParams,
    pub(super) start: Chain,
    pub(super) shots: Vec<Shot>,
    pub(super) title: String,
}

impl Film {
    /// A film of a chain starting in `start`.
    pub fn new(params: RobotValidParams, start: Chain, title: &str) -> Self {
        Self { params, start, shots: vec![], title: title.to_string() }
    }

    /// Record one step: the medium, the rates the physics applied, the state reached and, for
    /// an agent, the acting context and the detector's event (`("switch" | "new", context)`).
    /// An interface is recorded as the mixed medium of each sphere's contact at the step's start.
    ///
    /// # Errors
    /// [`MovieError::Shot`] when the step does not belong to this chain: a rate per arm, each
    /// finite, and the same number of spheres.
    pub fn push(
        &mut self,
        medium: Medium,
        rates: Vec<f64>,
        end: Chain,
        context: Option<usize>,
        event: Option<(&'static str, usize)>,
    ) -> Result<(), MovieError> {
        self.push_in_flow(medium, None, rates, end, context, event)
    }

    /// [`Film::push`] for a step in a background `flow` (drawn as an arrow, and followed by
    /// the movie's in-between frames).
    pub fn push_in_flow(
        &mut self,
        medium: Medium,
        flow: Option<Flow>,
        rates: Vec<f64>,
        end: Chain,
        context: Option<usize>,
        event: Option<(&'static str, usize)>,
    ) -> Result<(), MovieError> {
        let n = self.start.n_spheres();
        let bad = |reason: String| Err(MovieError::Shot { step: self.shots.len() + 1, reason });
        if rates.len() + 1 != n || end.n_spheres() != n {
            return bad(format!("{} rates and {} spheres for a chain of {n} spheres", rates.len(), end.n_spheres()));
        }
        if let Some(r) = rates.iter().find(|r| !r.is_finite()) {
            return bad(format!("the rates must be finite, got {r}"));
        }
        let medium = match (&medium, medium.clone()) {
            (Medium::Interface { coefficients, .. }, _) => {
                let start = self.shots.last().map_or(&self.start, |s| &s.end);
                let contacts = medium.contacts(start.positions()).collect();
                Medium::Mixed { contacts, coefficients: coefficients.clone() }
            }
            (_, m) => m,
        };
        self.shots.push(Shot { medium, flow, rates, end, context, event });
        Ok(())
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
    pub fn params(&self) -> &RobotValidParams {
        &self.params
    }
}
