//! Robot parameters, validated once.
//!
//! All quantities are scaled as in the paper: lengths by the fully extended arm length `L`,
//! velocities by the maximal actuation rate `V_c`, time by `L / V_c`, forces by `μ L V_c`.

use serde::{Deserialize, Serialize};

use crate::PhysicsError;
use crate::error::PhysicsParam;

/// Raw, user-facing parameters of a sphere chain (serde; defaults are the paper's).
///
/// Validate with [`RobotParams::check`] to obtain the [`RobotValidParams`] every solver takes
/// (the convention of every crate of the workspace: `XxxParams::check() -> Result<XxxValidParams, _>`).
///
/// ```
/// use microbot_physics::RobotParams;
/// let p = RobotParams::default().check().unwrap();
/// assert_eq!(p.dt(), 0.1);
/// assert_eq!((p.arm_min(), p.arm_max()), (0.6, 1.0));
/// let bad = RobotParams { radius: -1.0, ..RobotParams::default() };
/// assert!(bad.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotParams {
    /// Sphere radius `R` (default 0.1, inferred: the group's earlier three-sphere papers use arms 10 ↔ 6 with radius 1, and it gives the paper's ≈ 0.1 episode reward in the fluid; docs/physics.md).
    pub radius: f64,
    /// Shortest arm length (default 0.6).
    pub arm_min: f64,
    /// Longest arm length (default 1.0).
    pub arm_max: f64,
    /// Largest arm actuation rate magnitude (default 1.0).
    pub rate_max: f64,
    /// Duration of one action step `Δt` (default 0.1).
    pub dt: f64,
    /// Number of Gauss–Legendre nodes for the viscous time integral of one step (default 6).
    pub quadrature_nodes: usize,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self { radius: 0.1, arm_min: 0.6, arm_max: 1.0, rate_max: 1.0, dt: 0.1, quadrature_nodes: 6 }
    }
}

impl RobotParams {
    /// Validate every field and return the checked parameters.
    ///
    /// Rules: all lengths and durations finite and positive, `arm_min < arm_max`,
    /// `radius < arm_min / 2` (spheres may not overlap), and `1 ≤ quadrature_nodes ≤ 32`.
    pub fn check(&self) -> Result<RobotValidParams, PhysicsError> {
        fn positive(field: PhysicsParam, v: f64) -> Result<(), PhysicsError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(PhysicsError::InvalidParam { field, reason: format!("must be finite and > 0, got {v}") })
            }
        }
        positive(PhysicsParam::Radius, self.radius)?;
        positive(PhysicsParam::ArmMin, self.arm_min)?;
        positive(PhysicsParam::ArmMax, self.arm_max)?;
        positive(PhysicsParam::RateMax, self.rate_max)?;
        positive(PhysicsParam::Dt, self.dt)?;
        if self.arm_min >= self.arm_max {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::ArmMax,
                reason: format!("must exceed arm_min = {}, got {}", self.arm_min, self.arm_max),
            });
        }
        if 2.0 * self.radius >= self.arm_min {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Radius,
                reason: format!("spheres would overlap: 2 R = {} ≥ arm_min = {}", 2.0 * self.radius, self.arm_min),
            });
        }
        if !(1..=32).contains(&self.quadrature_nodes) {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::QuadratureNodes,
                reason: format!("must be in 1..=32, got {}", self.quadrature_nodes),
            });
        }
        Ok(RobotValidParams { raw: *self })
    }
}

/// Validated robot parameters (see [`RobotParams`]); cheap to copy.
///
/// ```
/// use microbot_physics::{RobotParams, RobotValidParams};
/// let p: RobotValidParams = RobotParams::default().check().unwrap();
/// assert_eq!(p, RobotValidParams::default());
/// assert!(RobotParams { dt: 0.0, ..RobotParams::default() }.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(transparent)]
pub struct RobotValidParams {
    raw: RobotParams,
}

impl RobotValidParams {
    /// Sphere radius `R`.
    pub fn radius(&self) -> f64 {
        self.raw.radius
    }
    /// Shortest arm length.
    pub fn arm_min(&self) -> f64 {
        self.raw.arm_min
    }
    /// Longest arm length.
    pub fn arm_max(&self) -> f64 {
        self.raw.arm_max
    }
    /// Largest arm rate magnitude.
    pub fn rate_max(&self) -> f64 {
        self.raw.rate_max
    }
    /// Action step duration `Δt`.
    pub fn dt(&self) -> f64 {
        self.raw.dt
    }
    /// Gauss–Legendre nodes per step.
    pub fn quadrature_nodes(&self) -> usize {
        self.raw.quadrature_nodes
    }
    /// The parameters as written (every field checked).
    pub fn params(&self) -> &RobotParams {
        &self.raw
    }
    /// Every arm length finite and in `[L_min, L_max]`, or the first that is not (1-based).
    pub(crate) fn check_arms(&self, arms: &[f64]) -> Result<(), PhysicsError> {
        match arms.iter().position(|&l| !(l.is_finite() && l >= self.arm_min() && l <= self.arm_max())) {
            Some(i) => Err(PhysicsError::ArmOutOfBounds {
                index: i + 1,
                length: arms[i],
                min: self.arm_min(),
                max: self.arm_max(),
            }),
            None => Ok(()),
        }
    }
}

impl Default for RobotValidParams {
    fn default() -> Self {
        RobotParams::default().check().expect("the paper's parameters are valid")
    }
}
