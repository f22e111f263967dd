//! The state of a sphere chain.

use serde::{Deserialize, Serialize};

use crate::error::PhysicsParam;
use crate::{PhysicsError, RobotValidParams};

/// Most spheres a chain may have: the viscous step factorises an `N × N` mobility matrix
/// (1024² · 8 B = 8 MiB) several times per step, so larger chains are not a simulation this
/// crate can run in useful time.
///
/// ```
/// use microbot_physics::{Chain, MAX_SPHERES, RobotValidParams};
/// let p = RobotValidParams::default();
/// assert!(Chain::from_arms(0.0, &vec![1.0; MAX_SPHERES - 1], &p).is_ok());
/// assert!(Chain::from_arms(0.0, &vec![1.0; MAX_SPHERES], &p).is_err());
/// ```
pub const MAX_SPHERES: usize = 1024;

/// Positions of a chain of `N` spheres on the line, stored as the position of sphere 1 and the
/// `N − 1` arm lengths `L_i = x_{i+1} − x_i` (so an arm that lands on a bound is exactly on it),
/// with the chain's clock `t` (what a time-dependent background flow reads) and the polymer
/// stresses `σ_i` a viscoelastic medium keeps on its spheres (see [`crate::viscoelastic`]).
///
/// A new chain starts at `t = 0` with no stress. A step in a medium without memory leaves no
/// stress behind (the chain has left the polymer). The state a step depends on is all here:
/// a copy of the chain and of the simulator continues identically.
///
/// ```
/// use microbot_physics::{Chain, RobotValidParams};
/// let c = Chain::from_arms(0.0, &[1.0, 0.6], &RobotValidParams::default()).unwrap();
/// assert_eq!(c.positions().collect::<Vec<_>>(), vec![0.0, 1.0, 1.6]);
/// assert!((c.centroid() - 2.6 / 3.0).abs() < 1e-15);
/// assert!(Chain::from_arms(0.0, &[1.2, 0.6], &RobotValidParams::default()).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    x1: f64,
    arms: Vec<f64>,
    /// `σ_i`, one per sphere, or empty for none (every stress zero).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    stress: Vec<f64>,
    /// The chain's clock.
    #[serde(default, skip_serializing_if = "is_zero")]
    time: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Chain {
    /// A chain with sphere 1 at `x1` and the given arm lengths, each within the bounds of `params`.
    pub fn from_arms(x1: f64, arms: &[f64], params: &RobotValidParams) -> Result<Self, PhysicsError> {
        if arms.len() < 2 {
            return Err(PhysicsError::TooFewSpheres { spheres: arms.len() + 1 });
        }
        if arms.len() + 1 > MAX_SPHERES {
            return Err(PhysicsError::TooManySpheres { spheres: arms.len() + 1, max: MAX_SPHERES });
        }
        if !x1.is_finite() {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::X1,
                reason: format!("must be finite, got {x1}"),
            });
        }
        params.check_arms(arms)?;
        Ok(Self { x1, arms: arms.to_vec(), stress: Vec::new(), time: 0.0 })
    }

    /// Number of spheres `N`.
    pub fn n_spheres(&self) -> usize {
        self.arms.len() + 1
    }

    /// Number of arms `N − 1`.
    pub fn n_arms(&self) -> usize {
        self.arms.len()
    }

    /// Arm lengths `L_1 … L_{N−1}`.
    pub fn arms(&self) -> &[f64] {
        &self.arms
    }

    /// Position of sphere 1.
    pub fn x1(&self) -> f64 {
        self.x1
    }

    /// Sphere positions `x_1 < … < x_N`.
    pub fn positions(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(self.x1).chain(self.arms.iter().scan(self.x1, |x, l| {
            *x += l;
            Some(*x)
        }))
    }

    /// Centroid `x̄ = Σ x_i / N`.
    pub fn centroid(&self) -> f64 {
        self.x1 + self.centroid_offset()
    }

    /// `x̄ − x_1 = Σ_j (N − j) L_j / N`.
    pub(crate) fn centroid_offset(&self) -> f64 {
        let n = self.n_spheres();
        self.arms.iter().enumerate().map(|(j, l)| (n - 1 - j) as f64 * l).sum::<f64>() / n as f64
    }

    /// Translate the whole chain by `dx` (the dynamics are translation invariant).
    pub fn translate(&mut self, dx: f64) {
        self.x1 += dx;
    }

    /// The chain's clock `t`: its start (0, or what [`Chain::at_time`] set) plus `Δt` per step.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The same chain with its clock at `t` (a robot that starts a new episode in a flow that
    /// has been running since `t = 0`).
    ///
    /// ```
    /// use microbot_physics::{Chain, RobotValidParams};
    /// let c = Chain::from_arms(0.0, &[1.0, 1.0], &RobotValidParams::default()).unwrap().at_time(12.5).unwrap();
    /// assert_eq!(c.time(), 12.5);
    /// assert!(Chain::from_arms(0.0, &[1.0, 1.0], &RobotValidParams::default()).unwrap().at_time(f64::NAN).is_err());
    /// ```
    pub fn at_time(mut self, t: f64) -> Result<Self, PhysicsError> {
        self.time = check_clock(t)?;
        Ok(self)
    }

    /// The polymer stresses `σ_1 … σ_N` a viscoelastic medium left on the spheres (units of
    /// `μ V_c`, like `η v`), or an empty slice when there is none.
    ///
    /// ```
    /// use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
    /// let p = RobotValidParams::default();
    /// let mucus = Medium::Viscoelastic { beta: 0.5, relaxation_time: 1.0, substeps: 8 };
    /// let mut sim = Simulator::new(p, mucus, 3).unwrap();
    /// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    /// assert!(chain.stress().is_empty());
    /// sim.step(&mut chain, &[-1.0, 0.0]).unwrap();
    /// assert_eq!(chain.stress().len(), 3);
    /// assert!(chain.stress().iter().any(|s| *s != 0.0), "a moving sphere loads the polymer");
    /// ```
    pub fn stress(&self) -> &[f64] {
        &self.stress
    }

    pub(crate) fn stress_mut(&mut self) -> &mut Vec<f64> {
        &mut self.stress
    }

    pub(crate) fn advance_time(&mut self, dt: f64) {
        self.time += dt;
    }

    pub(crate) fn arms_mut(&mut self) -> &mut [f64] {
        &mut self.arms
    }

    pub(crate) fn set_x1(&mut self, x1: f64) {
        self.x1 = x1;
    }
}

/// A robot's clock `t`, which must be finite (what [`Chain::at_time`] and
/// [`crate::planar::Linkage::at_time`] accept).
pub(crate) fn check_clock(t: f64) -> Result<f64, PhysicsError> {
    if !t.is_finite() {
        return Err(PhysicsError::InvalidParam {
            field: PhysicsParam::Time,
            reason: format!("must be finite, got {t}"),
        });
    }
    Ok(t)
}
