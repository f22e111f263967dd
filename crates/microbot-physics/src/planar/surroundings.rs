//! What the surroundings add to a planar step: a uniform background flow and thermal noise.
//!
//! **A uniform flow** `u(t) = U(t) e(φ)` along a fixed lab direction `φ`, with `U(t)` any of the
//! chain's uniform flows ([`crate::Flow`]: constant, oscillatory, telegraph). The spheres are point
//! forces without Faxén corrections, so each moves at the flow plus what the forces give it, and
//! the balance of force and torque reads `Pᵀ K (P ξ + ṡ − u) = 0` (module [`super`]'s notation,
//! `ξ` in the lab's orientation for the moment). A uniform velocity is a rigid translation,
//! `u 1 = P (u, 0)`, so the solution is the flow-free `ξ` plus `(u, 0)`: the flow carries the
//! whole robot and turns it not at all. The step adds
//!
//! ```text
//!     ΔX_flow = e(φ) ∫_{t_0}^{t_0 + h} U(t) dt
//! ```
//!
//! to the origin, exactly (the integral in closed form, as in 1D), `t_0` the linkage's clock.
//! As in 1D, only the viscous fluid takes a flow.
//!
//! **Thermal noise.** The shape is prescribed, so thermal forces move only the robot's three rigid
//! coordinates `q = (X, Y, θ)` (sphere 1's position and the heading). Their mobility is the rigid
//! one, `M = (Pᵀ K P)⁻¹` in the body frame about sphere 1, and in the lab
//! `M_lab(θ) = Q(θ) M Q(θ)ᵀ` with `Q = diag(R(θ), 1)`. Overdamped Langevin dynamics in Itô's form
//! is
//!
//! ```text
//!     dq = q̇_det dt + k_BT ∇·M_lab dt + √(2 k_BT) M_lab^{1/2} dW,
//!     ∇·M_lab = ∂_θ (M_lab)_{·θ} = (R(θ + π/2) m, 0),     m = (M_xθ, M_yθ),
//! ```
//!
//! the divergence coming from the translation–rotation coupling `m`: sphere 1 is not the
//! robot's centre of mobility `r_c = ẑ × m / M_θθ`, and the drift makes the mean of sphere 1
//! relax towards it, `E[X(t) − X(0)] = (1 − e^{−D_θ t}) R(θ_0) r_c` with `D_θ = k_BT M_θθ` for a
//! rigid shape (tested). A step of length `h` draws one Gaussian increment: body-frame
//! covariance `2 k_BT h M̄` and drift `k_BT h R(θ_0 + π/2) m̄`, `M̄` the step's Gauss–Legendre
//! mean of `M` along the prescribed shape (as the 1D step averages its diffusivity), rotated by
//! the heading `θ_0` at the step's start. That is Euler–Maruyama in the heading: exact for the
//! shape's change over the step, first order for the turn within it.
//!
//! Only a wholly fluid step is noisy. On a substrate the contact is athermal, as in 1D; a mixed
//! step of the plane is athermal too (the 1D mixed step's thermal force on the fluid spheres is
//! not carried over to the plane). `k_BT = 0` is the deterministic step, bit for bit.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

use super::linkage::body_shape;
use super::{PlanarMedium, PlanarSwimmer};
use crate::error::PhysicsParam;
use crate::flow::FlowState;
use crate::{Flow, PhysicsError};

/// A uniform background flow along a lab direction.
#[derive(Debug, Clone)]
pub(super) struct PlanarFlow {
    pub(super) state: FlowState,
    /// `φ`, radians.
    pub(super) angle: f64,
    /// `e(φ) = (cos φ, sin φ)`.
    pub(super) direction: [f64; 2],
}

impl PlanarFlow {
    /// What the flow carries the robot over `[t0, t0 + h]`: `e(φ) ∫ U dt`.
    pub(super) fn carry(&mut self, t0: f64, h: f64) -> [f64; 2] {
        let along = self.state.uniform_integral(t0, t0 + h);
        [along * self.direction[0], along * self.direction[1]]
    }
}

/// The thermal bath: `k_BT > 0` and the seeded stream of its kicks.
#[derive(Debug, Clone)]
pub(super) struct Thermal {
    pub(super) kt: f64,
    rng: Pcg64,
}

impl Thermal {
    pub(super) fn new(kt: f64, seed: u64) -> Self {
        Self { kt, rng: Pcg64::seed_from_u64(seed) }
    }

    /// The lab increment `(ΔX, ΔY, Δθ)` of a step of length `h` that starts at heading `theta0`,
    /// with the step's mean rigid mobility `m` (`(00, 01, 02, 11, 12, 22)`, body frame; module
    /// documentation). Three normal draws per call.
    pub(super) fn kick(&mut self, m: &[f64; 6], h: f64, theta0: f64) -> [f64; 3] {
        let s = 2.0 * self.kt * h;
        // Cholesky factor of the body-frame covariance s M (positive definite: M is).
        let l00 = (s * m[0]).sqrt();
        let (l10, l20) = (s * m[1] / l00, s * m[2] / l00);
        let l11 = (s * m[3] - l10 * l10).sqrt();
        let l21 = (s * m[4] - l20 * l10) / l11;
        let l22 = (s * m[5] - l20 * l20 - l21 * l21).max(0.0).sqrt();
        let z: [f64; 3] = std::array::from_fn(|_| StandardNormal.sample(&mut self.rng));
        let (bx, by, bt) = (l00 * z[0], l10 * z[0] + l11 * z[1], l20 * z[0] + l21 * z[1] + l22 * z[2]);
        let (sn, cs) = theta0.sin_cos();
        // k_BT h R(θ_0 + π/2) m̄, with R(θ + π/2) = [[−sin θ, −cos θ], [cos θ, −sin θ]].
        let d = self.kt * h;
        let drift = [d * (-sn * m[2] - cs * m[4]), d * (cs * m[2] - sn * m[4])];
        [cs * bx - sn * by + drift[0], sn * bx + cs * by + drift[1], bt]
    }
}

impl PlanarSwimmer {
    /// The same swimmer in a uniform background `flow` blowing along the lab direction
    /// `direction` (radians): `u(t) = U(t) (cos φ, sin φ)` with `U(t)` the flow's speed (module
    /// documentation). Only the viscous fluid takes one, and only a uniform flow (constant,
    /// oscillatory or telegraph; a straining flow is not carried over to the plane).
    ///
    /// ```
    /// use microbot_physics::{Flow, RobotValidParams};
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium, PlanarSwimmer};
    /// let p = RobotValidParams::default();
    /// let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    /// let mut sw = PlanarSwimmer::new(p, fluid, 3, DEFAULT_JOINT_MAX).unwrap()
    ///     .with_flow(Flow::Constant { speed: 0.5 }, std::f64::consts::FRAC_PI_2).unwrap();
    /// let mut robot = Linkage::new([0.0, 0.0], 0.0, &[1.0, 1.0], &[0.3], &p, DEFAULT_JOINT_MAX).unwrap();
    /// let step = sw.step(&mut robot, &[0.0, 0.0], &[0.0]).unwrap(); // a rigid robot drifts with the flow
    /// assert!(step.displacement[0].abs() < 1e-15 && (step.displacement[1] - 0.05).abs() < 1e-15);
    /// assert!((step.advection[1] - 0.05).abs() < 1e-15 && step.turn == 0.0 && robot.time() == 0.1);
    /// let ground = PlanarSwimmer::new(p, PlanarMedium::Friction { coefficients: vec![1.0; 3] }, 3, DEFAULT_JOINT_MAX).unwrap();
    /// assert!(ground.with_flow(Flow::Constant { speed: 0.5 }, 0.0).unwrap_err().to_string().contains("fluid"));
    /// ```
    pub fn with_flow(mut self, flow: Flow, direction: f64) -> Result<Self, PhysicsError> {
        let bad = |reason: String| Err(PhysicsError::InvalidParam { field: PhysicsParam::Flow, reason });
        if !matches!(self.medium, PlanarMedium::Viscous(_)) {
            return bad(format!("a flow in the plane needs the viscous fluid, not `{}`", self.medium.name()));
        }
        if flow.is_extensional() {
            return bad("a straining (extensional) flow is not carried over to the plane: use a uniform one".into());
        }
        if !direction.is_finite() {
            return bad(format!("the flow's direction must be finite, got {direction}"));
        }
        flow.validate(&self.params)?;
        let (s, c) = direction.sin_cos();
        self.flow = Some(PlanarFlow { state: FlowState::new(flow), angle: direction, direction: [c, s] });
        Ok(self)
    }

    /// The background flow and its direction (radians), if any.
    pub fn flow(&self) -> Option<(&Flow, f64)> {
        self.flow.as_ref().map(|f| (&f.state.flow, f.angle))
    }

    /// The same swimmer with thermal noise at `k_BT = kt ≥ 0` (scaled units), its kicks drawn
    /// from a stream seeded by `seed` (module documentation). `kt = 0` is no noise: the steps are
    /// bit for bit those without it. Only wholly fluid steps are noisy.
    ///
    /// ```
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium, PlanarSwimmer};
    /// let p = RobotValidParams::default();
    /// let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    /// let mut sw = PlanarSwimmer::new(p, fluid.clone(), 3, DEFAULT_JOINT_MAX).unwrap().with_thermal_noise(0.01, 7).unwrap();
    /// let mut robot = Linkage::new([0.0, 0.0], 0.0, &[1.0, 1.0], &[0.3], &p, DEFAULT_JOINT_MAX).unwrap();
    /// let step = sw.step(&mut robot, &[0.0, 0.0], &[0.0]).unwrap();
    /// assert!(step.turn != 0.0); // a rigid robot diffuses, and turns
    /// assert_eq!(sw.thermal_noise(), 0.01);
    /// assert!(PlanarSwimmer::new(p, fluid, 3, DEFAULT_JOINT_MAX).unwrap().with_thermal_noise(-1.0, 7).is_err());
    /// ```
    pub fn with_thermal_noise(mut self, kt: f64, seed: u64) -> Result<Self, PhysicsError> {
        if !(kt.is_finite() && kt >= 0.0) {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Kt,
                reason: format!("must be finite and ≥ 0, got {kt}"),
            });
        }
        self.thermal = (kt > 0.0).then(|| Thermal::new(kt, seed));
        Ok(self)
    }

    /// `k_BT` of the thermal noise (0 without noise).
    pub fn thermal_noise(&self) -> f64 {
        self.thermal.as_ref().map_or(0.0, |t| t.kt)
    }

    /// The rigid mobility `M = (Pᵀ K P)⁻¹` of the shape `(lengths, joints)` in the fluid: the
    /// symmetric `3 × 3` that maps an external force and torque about sphere 1 to `(U_x, U_y, Ω)`
    /// in the body frame (module documentation; `k_BT M` is the robot's diffusion). The medium
    /// must be the viscous fluid.
    ///
    /// ```
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium, PlanarSwimmer};
    /// let fluid = PlanarMedium::Viscous(Pairwise::Oseen);
    /// let mut sw = PlanarSwimmer::new(RobotValidParams::default(), fluid, 3, DEFAULT_JOINT_MAX).unwrap();
    /// let m = sw.rigid_mobility(&[1.0, 1.0], &[0.0]).unwrap();
    /// // Straight: pushing along the axis neither turns it nor moves it sideways.
    /// assert!(m[0][1].abs() < 1e-15 && m[0][2].abs() < 1e-15 && m[0][0] > 0.0);
    /// ```
    pub fn rigid_mobility(&mut self, lengths: &[f64], joints: &[f64]) -> Result<[[f64; 3]; 3], PhysicsError> {
        let PlanarMedium::Viscous(pairwise) = self.medium else {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Coefficients,
                reason: format!("the rigid mobility is the fluid's; the medium is `{}`", self.medium.name()),
            });
        };
        for (what, got, expected) in [("lengths", lengths.len(), self.n - 1), ("joints", joints.len(), self.n - 2)] {
            if got != expected {
                return Err(PhysicsError::LengthMismatch { what, expected, got });
            }
        }
        // The shape held still (a step sets its own rates before it reads them).
        self.length_rates.iter_mut().for_each(|r| *r = 0.0);
        self.joint_rates.iter_mut().for_each(|r| *r = 0.0);
        body_shape(lengths, joints, &self.length_rates, &self.joint_rates, &mut self.s, &mut self.sdot);
        self.batch.load(0, &self.s, &self.sdot);
        self.batch.pad(1);
        if !self.batch.solve(self.params.radius(), pairwise) {
            return Err(PhysicsError::MobilityNotPositive);
        }
        let [m00, m01, m02, m11, m12, m22] = self.batch.rigid_mobility(0);
        Ok([[m00, m01, m02], [m01, m11, m12], [m02, m12, m22]])
    }
}
