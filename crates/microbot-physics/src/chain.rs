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
/// `N − 1` arm lengths `L_i = x_{i+1} − x_i` (so an arm that lands on a bound is exactly on it).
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
        for (i, &l) in arms.iter().enumerate() {
            if !(l.is_finite() && l >= params.arm_min() && l <= params.arm_max()) {
                return Err(PhysicsError::ArmOutOfBounds {
                    index: i + 1,
                    length: l,
                    min: params.arm_min(),
                    max: params.arm_max(),
                });
            }
        }
        Ok(Self { x1, arms: arms.to_vec() })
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

    pub(crate) fn arms_mut(&mut self) -> &mut [f64] {
        &mut self.arms
    }

    pub(crate) fn set_x1(&mut self, x1: f64) {
        self.x1 = x1;
    }
}
