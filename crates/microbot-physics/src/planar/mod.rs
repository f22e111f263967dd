//! # Swimming in the plane: a linkage of spheres that can turn
//!
//! `N ≥ 3` spheres of radius `R` with centres in one plane of an unbounded 3D Stokes flow (so no
//! 2D Stokes paradox), linked in a chain by `N − 1` arms of lengths `L_k ∈ [L_min, L_max]` that
//! meet at `N − 2` joints of angles `β_k` (`β_k` turns arm `k` from arm `k − 1`, counter-clockwise
//! positive, `|β_k| ≤ β_max`). The controller prescribes the shape rates `(L̇, β̇)`, uniform over
//! one action step `Δt`; the medium answers with the rigid motion that keeps the robot force-
//! and torque-free. With every `β_k = 0` the linkage is the collinear chain of [`crate::Chain`]
//! and moves as it does (tested to 1e-12).
//!
//! **Body frame.** Sphere 1 at the origin, arm 1 along `x`: with `Φ_1 = 0`, `Φ_k = Φ_{k−1} + β_k`
//! and `e(Φ) = (cos Φ, sin Φ)`, `e⊥ = (−sin Φ, cos Φ)`,
//!
//! ```text
//!   s_1 = 0,    s_{k+1} = s_k + L_k e(Φ_k),
//!   ṡ_1 = 0,    ṡ_{k+1} = ṡ_k + L̇_k e(Φ_k) + L_k Φ̇_k e⊥(Φ_k),    Φ̇_k = Σ_{j≤k} β̇_j.
//! ```
//!
//! **Force- and torque-free motion.** In the body frame each sphere moves at
//! `v_i = U + Ω ẑ × s_i + ṡ_i`, i.e. `v = P ξ + ṡ` with `ξ = (U_x, U_y, Ω)` and `P` the `2N × 3`
//! rigid-motion matrix (rows `(1, 0, −s_iy)`, `(0, 1, s_ix)`). The forces on the fluid are
//! `F = K v`, `K = G⁻¹` the resistance of the in-plane mobility `G` ([`mobility`]); no inertia
//! means no net force and no net torque, `Pᵀ F = 0`, so
//!
//! ```text
//!   (Pᵀ K P) ξ = − Pᵀ K ṡ,
//! ```
//!
//! a `3 × 3` symmetric positive definite system (`K` is, and `P` has full rank for `N ≥ 2`
//! distinct spheres). The rigid velocity depends on the shape and its rates only — the
//! equations are invariant under rotations and translations of the whole robot — so in the lab,
//! where the robot sits at sphere 1's position `X` with arm 1 at heading `θ`,
//! `Ẋ = R(θ) U` and `θ̇ = Ω`.
//!
//! **One step.** The shape is linear in time over a step, `q(t) = q_0 + q̇ t`, so `U(t)` and
//! `Ω(t)` are smooth functions of `t` alone. With the `n`-point Gauss–Legendre rule `(τ_k, w_k)`
//! on `[0, 1]` ([`crate::quadrature`]) and its integration matrix
//! `S_kj = ∫_0^{τ_k} ℓ_j(τ) dτ` (`ℓ_j` the Lagrange basis of the nodes):
//!
//! ```text
//!   θ(τ_k Δt) = θ_0 + Δt Σ_j S_kj Ω_j,     θ(Δt) = θ_0 + Δt Σ_k w_k Ω_k,
//!   X(Δt) = X_0 + Δt Σ_k w_k R(θ(τ_k Δt)) U_k,
//! ```
//!
//! `n` solves per step; both integrals converge exponentially in `n` (the integrands are analytic
//! on the step). For a collinear robot `Ω ≡ 0` and this is exactly the 1D simulator's rule.
//!
//! **On a dry substrate** ([`PlanarMedium::Friction`], [`friction`]) the motion is the minimiser
//! of the Coulomb dissipation. It is smooth in `t` while the set of sticking spheres stays the
//! same, so the step is cut where that set changes — found on a grid of eight pieces and bisected
//! to 1e-9 of the step — and each piece is integrated by the same rule, the heading carried across.
//!
//! **Bounds.** As in 1D, each length rate is clipped to `±a_max` and then reduced so that the arm
//! lands on its bound at the step's end; joint rates likewise to `±a_max` and `±β_max`.

mod batch;
pub mod friction;
mod linkage;
mod medium;
mod mobility;
mod pieces;
mod prox;
mod surroundings;

#[cfg(test)]
mod mixed_tests;
#[cfg(test)]
mod surroundings_tests;
#[cfg(test)]
mod tests;

pub use linkage::Linkage;
pub use medium::{PlanarMedium, Region};
pub use mobility::{Pairwise, mobility, pair_block};

use linkage::body_shape;

use crate::error::PhysicsParam;
use crate::quadrature::Rule;
use crate::{PhysicsError, RobotValidParams};

/// The default joint bound `β_max = 2π/3`: two arms of the shortest length `0.6` then keep their
/// far spheres `0.6` apart, three radii at the paper's `R = 0.1`.
pub const DEFAULT_JOINT_MAX: f64 = 2.0 * std::f64::consts::PI / 3.0;

/// The rigid motion a shape change gets from the fluid, in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// Sphere 1's velocity `U` (body frame).
    pub velocity: [f64; 2],
    /// The spin `Ω` (counter-clockwise positive).
    pub spin: f64,
}

/// What one planar step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarStep {
    /// The centroid's displacement in the lab.
    pub displacement: [f64; 2],
    /// The heading's change `Δθ`.
    pub turn: f64,
    /// What a background flow carried the robot (`[0, 0]` without one): `displacement −
    /// advection` is the displacement relative to the flow.
    pub advection: [f64; 2],
}

/// Steps planar linkages of `N` spheres in a viscous fluid: the buffers of one solve, reused.
#[derive(Debug, Clone)]
pub struct PlanarSwimmer {
    params: RobotValidParams,
    medium: PlanarMedium,
    joint_max: f64,
    n: usize,
    rule: Rule,
    /// Gauss–Legendre integration matrix `S_kj` (row-major `n_nodes × n_nodes`).
    integration: Vec<f64>,
    s: Vec<[f64; 2]>,
    sdot: Vec<[f64; 2]>,
    batch: batch::Batch,
    /// The medium of the step under way: [`Self::medium`], or at an interface the mixture of the
    /// contacts read at the step's start.
    stepping: PlanarMedium,
    /// The solve of the spheres in the fluid, in a mixed medium.
    wet: batch::Batch,
    /// The ends of a step's smooth pieces (reused: a step allocates nothing in a fluid).
    breaks: Vec<f64>,
    lengths: Vec<f64>,
    joints: Vec<f64>,
    length_rates: Vec<f64>,
    joint_rates: Vec<f64>,
    forces: Vec<f64>,
    /// A uniform background flow ([`surroundings`]), if any.
    flow: Option<surroundings::PlanarFlow>,
    /// Thermal noise ([`surroundings`]), if any.
    thermal: Option<surroundings::Thermal>,
}

impl PlanarSwimmer {
    /// A robot of `n_spheres` spheres with the robot's `params` (radius, arm bounds, rate bound,
    /// `Δt`, quadrature nodes) in `medium`, with the joint bound `β_max ∈ (0, π)`.
    pub fn new(
        params: RobotValidParams,
        medium: PlanarMedium,
        n_spheres: usize,
        joint_max: f64,
    ) -> Result<Self, PhysicsError> {
        if let PlanarMedium::Mixed { contacts, .. } = &medium
            && contacts.len() != n_spheres
        {
            return Err(PhysicsError::LengthMismatch { what: "contacts", expected: n_spheres, got: contacts.len() });
        }
        if let PlanarMedium::Interface { region, .. } = &medium {
            region.check()?;
        }
        if let PlanarMedium::Friction { coefficients }
        | PlanarMedium::Mixed { coefficients, .. }
        | PlanarMedium::Interface { coefficients, .. } = &medium
        {
            if coefficients.len() != n_spheres {
                return Err(PhysicsError::LengthMismatch {
                    what: "coefficients",
                    expected: n_spheres,
                    got: coefficients.len(),
                });
            }
            if let Some(bad) = coefficients.iter().find(|c| !(c.is_finite() && **c > 0.0)) {
                return Err(PhysicsError::InvalidParam {
                    field: PhysicsParam::Coefficients,
                    reason: format!("friction coefficients must be finite and > 0, got {bad}"),
                });
            }
        }
        if n_spheres < 3 {
            return Err(PhysicsError::TooFewSpheres { spheres: n_spheres });
        }
        if n_spheres > crate::MAX_SPHERES {
            return Err(PhysicsError::TooManySpheres { spheres: n_spheres, max: crate::MAX_SPHERES });
        }
        if !(joint_max > 0.0 && joint_max < std::f64::consts::PI) {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::JointAngle,
                reason: format!("the joint bound must lie in (0, π), got {joint_max}"),
            });
        }
        let rule = Rule::new(params.quadrature_nodes());
        let integration = integration_matrix(&rule);
        let m = 2 * n_spheres;
        let medium = medium.simplest();
        let stepping = match &medium {
            PlanarMedium::Interface { outside, coefficients, pairwise, .. } => PlanarMedium::Mixed {
                contacts: vec![*outside; n_spheres],
                coefficients: coefficients.clone(),
                pairwise: *pairwise,
            }
            .simplest(),
            other => other.clone(),
        };
        Ok(Self {
            params,
            medium,
            wet: batch::Batch::new(wet_spheres(&stepping, n_spheres)),
            stepping,
            joint_max,
            n: n_spheres,
            rule,
            integration,
            s: vec![[0.0; 2]; n_spheres],
            sdot: vec![[0.0; 2]; n_spheres],
            batch: batch::Batch::new(n_spheres),
            breaks: Vec::with_capacity(16),
            lengths: vec![0.0; n_spheres - 1],
            joints: vec![0.0; n_spheres - 2],
            length_rates: vec![0.0; n_spheres - 1],
            joint_rates: vec![0.0; n_spheres - 2],
            forces: vec![0.0; m],
            flow: None,
            thermal: None,
        })
    }

    /// The medium (a uniform [`PlanarMedium::Mixed`] as the medium it is).
    pub fn medium(&self) -> &PlanarMedium {
        &self.medium
    }

    /// Moves an interface's region (a course's shore, say); the medium is otherwise unchanged.
    ///
    /// ```
    /// use microbot_physics::{Contact, RobotValidParams};
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Pairwise, PlanarMedium, PlanarSwimmer, Region};
    /// let shore = PlanarMedium::Interface {
    ///     region: Region::HalfPlane { normal: [1.0, 0.0], offset: 0.0 },
    ///     inside: Contact::Substrate, outside: Contact::Fluid, coefficients: vec![1.0; 3], pairwise: Pairwise::Oseen,
    /// };
    /// let mut sw = PlanarSwimmer::new(RobotValidParams::default(), shore, 3, DEFAULT_JOINT_MAX).unwrap();
    /// sw.set_region(Region::Disk { centre: [4.0, 0.0], radius: 1.0 }).unwrap();
    /// assert!(sw.set_region(Region::Disk { centre: [4.0, 0.0], radius: 0.0 }).is_err());
    /// ```
    pub fn set_region(&mut self, new: Region) -> Result<(), PhysicsError> {
        let PlanarMedium::Interface { region, .. } = &mut self.medium else {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Region,
                reason: "only an interface has a region to move".into(),
            });
        };
        new.check()?;
        *region = new;
        Ok(())
    }

    /// The medium the last step was taken in: [`Self::medium`], or at an interface the
    /// [`PlanarMedium::Mixed`] of the contacts the spheres had at its start (before any step, all
    /// `outside`), simplified where they are all one.
    pub fn stepping(&self) -> &PlanarMedium {
        &self.stepping
    }

    /// The forces of the last solve (`2N`, sphere by sphere, body frame): in the fluid the
    /// robot's on the fluid; on a substrate or in a mixed medium the substrate's on the spheres.
    pub fn forces(&self) -> &[f64] {
        &self.forces
    }

    /// The body-frame rigid motion of the shape `(lengths, joints)` changing at
    /// `(length_rates, joint_rates)` in the viscous fluid (module documentation; a swimmer on a
    /// substrate gives [`friction::crawl`]'s motion, and no forces here).
    ///
    /// ```
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{Pairwise, PlanarMedium, PlanarSwimmer, DEFAULT_JOINT_MAX};
    /// let mut sw = PlanarSwimmer::new(RobotValidParams::default(), PlanarMedium::Viscous(Pairwise::Oseen), 3, DEFAULT_JOINT_MAX).unwrap();
    /// // Bending the joint of a straight robot turns it the other way, and moves it off its axis.
    /// let m = sw.rigid_motion(&[1.0, 1.0], &[0.0], &[0.0, 0.0], &[1.0]).unwrap();
    /// assert!(m.spin < 0.0);
    /// let f = sw.forces();
    /// assert!(f.iter().step_by(2).sum::<f64>().abs() < 1e-12 && f.iter().skip(1).step_by(2).sum::<f64>().abs() < 1e-12);
    /// ```
    pub fn rigid_motion(
        &mut self,
        lengths: &[f64],
        joints: &[f64],
        length_rates: &[f64],
        joint_rates: &[f64],
    ) -> Result<RigidMotion, PhysicsError> {
        let (na, nj) = (self.n - 1, self.n - 2);
        for (what, got, expected) in [
            ("lengths", lengths.len(), na),
            ("joints", joints.len(), nj),
            ("length_rates", length_rates.len(), na),
            ("joint_rates", joint_rates.len(), nj),
        ] {
            if got != expected {
                return Err(PhysicsError::LengthMismatch { what, expected, got });
            }
        }
        self.lengths.copy_from_slice(lengths);
        self.joints.copy_from_slice(joints);
        self.length_rates.copy_from_slice(length_rates);
        self.joint_rates.copy_from_slice(joint_rates);
        self.solve(true)
    }

    /// [`Self::rigid_motion`] of the shape and rates held in the buffers; the forces only if
    /// `with_forces` (a step needs the motion alone).
    fn solve(&mut self, with_forces: bool) -> Result<RigidMotion, PhysicsError> {
        body_shape(&self.lengths, &self.joints, &self.length_rates, &self.joint_rates, &mut self.s, &mut self.sdot);
        let PlanarMedium::Viscous(pairwise) = self.stepping else {
            let crawl = self.crawl()?;
            for (f, c) in self.forces.chunks_mut(2).zip(&crawl.forces) {
                f.copy_from_slice(c);
            }
            return Ok(crawl.motion);
        };
        self.batch.load(0, &self.s, &self.sdot);
        self.batch.pad(1);
        if !self.batch.solve(self.params.radius(), pairwise) {
            return Err(PhysicsError::MobilityNotPositive);
        }
        if with_forces {
            self.batch.forces(0, &mut self.forces);
        }
        let [ux, uy, spin] = self.batch.motion(0);
        Ok(RigidMotion { velocity: [ux, uy], spin })
    }

    /// One action step of `linkage` with the length rates `length_rates` (`N − 1`) and the joint
    /// rates `joint_rates` (`N − 2`), clipped (module documentation).
    pub fn step(
        &mut self,
        linkage: &mut Linkage,
        length_rates: &[f64],
        joint_rates: &[f64],
    ) -> Result<PlanarStep, PhysicsError> {
        self.step_part(linkage, length_rates, joint_rates, 1.0)
    }

    /// The first `fraction ∈ [0, 1]` of the action step [`Self::step`] would take (the rates
    /// clipped for the whole step): where a step cut short by a contact ends.
    ///
    /// ```
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium, PlanarSwimmer};
    /// let p = RobotValidParams::default();
    /// let mut sw = PlanarSwimmer::new(p, PlanarMedium::Viscous(Pairwise::Oseen), 3, DEFAULT_JOINT_MAX).unwrap();
    /// let start = Linkage::new([0.0, 0.0], 0.0, &[0.8, 0.8], &[0.2], &p, DEFAULT_JOINT_MAX).unwrap();
    /// let (mut whole, mut half, mut none) = (start.clone(), start.clone(), start.clone());
    /// sw.step(&mut whole, &[1.0, 0.0], &[0.5]).unwrap();
    /// sw.step_part(&mut half, &[1.0, 0.0], &[0.5], 0.5).unwrap();
    /// sw.step_part(&mut none, &[1.0, 0.0], &[0.5], 0.0).unwrap();
    /// assert!((whole.lengths()[0] - 0.9).abs() < 1e-12 && (half.lengths()[0] - 0.85).abs() < 1e-12);
    /// assert_eq!(none, start);
    /// ```
    pub fn step_part(
        &mut self,
        linkage: &mut Linkage,
        length_rates: &[f64],
        joint_rates: &[f64],
        fraction: f64,
    ) -> Result<PlanarStep, PhysicsError> {
        let fraction = if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 0.0 };
        let (na, nj) = (self.n - 1, self.n - 2);
        if linkage.lengths.len() != na {
            return Err(PhysicsError::LengthMismatch {
                what: "linkage arms",
                expected: na,
                got: linkage.lengths.len(),
            });
        }
        if length_rates.len() != na {
            return Err(PhysicsError::ActionLength { expected: na, got: length_rates.len() });
        }
        if joint_rates.len() != nj {
            return Err(PhysicsError::ActionLength { expected: nj, got: joint_rates.len() });
        }
        let (dt, a_max) = (self.params.dt(), self.params.rate_max());
        let clip = |x: f64, rate: f64, lo: f64, hi: f64| -> f64 {
            let r = if rate.is_finite() { rate.clamp(-a_max, a_max) } else { 0.0 };
            ((x + r * dt).clamp(lo, hi) - x) / dt
        };
        for k in 0..na {
            self.length_rates[k] =
                clip(linkage.lengths[k], length_rates[k], self.params.arm_min(), self.params.arm_max());
        }
        for k in 0..nj {
            self.joint_rates[k] = clip(linkage.joints[k], joint_rates[k], -self.joint_max, self.joint_max);
        }
        if let PlanarMedium::Interface { region, inside, outside, coefficients, pairwise } = &self.medium {
            let contacts =
                linkage.positions().iter().map(|x| if region.contains(*x) { *inside } else { *outside }).collect();
            let here =
                PlanarMedium::Mixed { contacts, coefficients: coefficients.clone(), pairwise: *pairwise }.simplest();
            if here != self.stepping {
                let wet = wet_spheres(&here, self.n);
                if wet != self.wet.spheres() {
                    self.wet = batch::Batch::new(wet);
                }
                self.stepping = here;
            }
        }
        let before = linkage.centroid();
        let horizon = fraction * dt;
        // The step's smooth pieces: the whole step in a fluid; on a substrate, cut where the set of
        // sticking spheres changes.
        let mut breaks = std::mem::take(&mut self.breaks);
        breaks.clear();
        breaks.push(0.0);
        if !matches!(self.stepping, PlanarMedium::Viscous(_)) {
            self.stick_slip_breaks(linkage, horizon, &mut breaks)?;
        }
        breaks.push(horizon);
        let nodes = self.rule.fractions.len();
        let mut spins = [0.0; 32];
        let mut velocities = [[0.0; 2]; 32];
        // The step's Gauss–Legendre mean of the rigid mobility, for the thermal kick of a wholly
        // fluid step.
        let mut mobility = [0.0; 6];
        let noisy = self.thermal.is_some() && matches!(self.stepping, PlanarMedium::Viscous(_));
        let (mut dx, mut theta) = ([0.0; 2], linkage.heading);
        for piece in breaks.windows(2) {
            let (a, h) = (piece[0], piece[1] - piece[0]);
            if h <= 0.0 {
                continue;
            }
            let m = if noisy { Some(&mut mobility) } else { None };
            self.motions_at(linkage, a, h, &mut spins[..nodes], &mut velocities[..nodes], m)?;
            for k in 0..nodes {
                let at = theta + h * (0..nodes).map(|j| self.integration[k * nodes + j] * spins[j]).sum::<f64>();
                let (s, c) = at.sin_cos();
                let u = velocities[k];
                let w = self.rule.weights[k] * h;
                dx[0] += w * (c * u[0] - s * u[1]);
                dx[1] += w * (s * u[0] + c * u[1]);
            }
            theta += h * (0..nodes).map(|k| self.rule.weights[k] * spins[k]).sum::<f64>();
        }
        self.breaks = breaks;
        if let Some(th) = self.thermal.as_mut().filter(|_| noisy && horizon > 0.0) {
            let [kx, ky, kt] = th.kick(&mobility, horizon, linkage.heading);
            dx = [dx[0] + kx, dx[1] + ky];
            theta += kt;
        }
        let advection = match self.flow.as_mut() {
            Some(f) => f.carry(linkage.time, horizon),
            None => [0.0; 2],
        };
        let turn = theta - linkage.heading;
        linkage.origin = [linkage.origin[0] + dx[0] + advection[0], linkage.origin[1] + dx[1] + advection[1]];
        linkage.heading += turn;
        linkage.time += horizon;
        for j in 0..na {
            linkage.lengths[j] = (linkage.lengths[j] + self.length_rates[j] * horizon)
                .clamp(self.params.arm_min(), self.params.arm_max());
        }
        for j in 0..nj {
            linkage.joints[j] =
                (linkage.joints[j] + self.joint_rates[j] * horizon).clamp(-self.joint_max, self.joint_max);
        }
        let after = linkage.centroid();
        Ok(PlanarStep { displacement: [after[0] - before[0], after[1] - before[1]], turn, advection })
    }
}

impl PlanarSwimmer {
    /// The body-frame motions at the quadrature nodes `a + τ_k h` of the step that starts from
    /// `linkage` with the clipped rates held in the buffers: in a fluid, [`batch::LANES`] nodes
    /// per solve, and, if asked for, the rule's weighted sum of the rigid mobility at the nodes
    /// added to `mobility` (the step's mean over a fluid step's one piece).
    fn motions_at(
        &mut self,
        linkage: &Linkage,
        a: f64,
        h: f64,
        spins: &mut [f64],
        velocities: &mut [[f64; 2]],
        mut mobility: Option<&mut [f64; 6]>,
    ) -> Result<(), PhysicsError> {
        let nodes = spins.len();
        let PlanarMedium::Viscous(pairwise) = self.stepping else {
            for k in 0..nodes {
                self.shape_at(linkage, a + self.rule.fractions[k] * h);
                let motion = self.solve(false)?;
                spins[k] = motion.spin;
                velocities[k] = motion.velocity;
            }
            return Ok(());
        };
        for first in (0..nodes).step_by(batch::LANES) {
            let used = (nodes - first).min(batch::LANES);
            for lane in 0..used {
                self.shape_at(linkage, a + self.rule.fractions[first + lane] * h);
                body_shape(
                    &self.lengths,
                    &self.joints,
                    &self.length_rates,
                    &self.joint_rates,
                    &mut self.s,
                    &mut self.sdot,
                );
                self.batch.load(lane, &self.s, &self.sdot);
            }
            self.batch.pad(used);
            if !self.batch.solve(self.params.radius(), pairwise) {
                return Err(PhysicsError::MobilityNotPositive);
            }
            for lane in 0..used {
                let [ux, uy, spin] = self.batch.motion(lane);
                spins[first + lane] = spin;
                velocities[first + lane] = [ux, uy];
                if let Some(mean) = mobility.as_deref_mut() {
                    let w = self.rule.weights[first + lane];
                    mean.iter_mut().zip(self.batch.rigid_mobility(lane)).for_each(|(a, v)| *a += w * v);
                }
            }
        }
        Ok(())
    }

    /// The shape at time `t` of the step that starts from `linkage`, into the buffers.
    fn shape_at(&mut self, linkage: &Linkage, t: f64) {
        for (l, (l0, r)) in self.lengths.iter_mut().zip(linkage.lengths.iter().zip(&self.length_rates)) {
            *l = l0 + r * t;
        }
        for (b, (b0, r)) in self.joints.iter_mut().zip(linkage.joints.iter().zip(&self.joint_rates)) {
            *b = b0 + r * t;
        }
    }
}

/// The spheres in the fluid of a mixed `medium` (all `n` otherwise): the size of its wet solve.
fn wet_spheres(medium: &PlanarMedium, n: usize) -> usize {
    match medium {
        PlanarMedium::Mixed { contacts, .. } => contacts.iter().filter(|c| c.in_fluid()).count(),
        _ => n,
    }
}

/// `S_kj = ∫_0^{τ_k} ℓ_j(τ) dτ` for the rule's nodes `τ` on `[0, 1]`, by the same rule scaled to
/// `[0, τ_k]` (exact: `ℓ_j` has degree `n − 1`).
fn integration_matrix(rule: &Rule) -> Vec<f64> {
    let tau = &rule.fractions;
    let n = tau.len();
    let lagrange =
        |j: usize, x: f64| -> f64 { (0..n).filter(|&m| m != j).map(|m| (x - tau[m]) / (tau[j] - tau[m])).product() };
    let mut s = vec![0.0; n * n];
    for k in 0..n {
        for j in 0..n {
            s[k * n + j] = tau[k] * (0..n).map(|m| rule.weights[m] * lagrange(j, tau[k] * tau[m])).sum::<f64>();
        }
    }
    s
}
