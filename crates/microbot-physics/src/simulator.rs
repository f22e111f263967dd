//! One action step: clip, integrate, report.
//!
//! During a step of duration `Δt` the arm rates are uniform, so every arm length is linear in
//! time, `L_i(t) = L_i + a_i t`, and so are all sphere separations. The velocity `v(t)` of
//! sphere 1 depends only on those lengths, which makes the step's displacement a 1D integral:
//!
//! ```text
//!     Δx_1 = ∫_0^Δt v(L(t)) dt,        Δx̄ = Δx_1 + Σ_j (N − j) ΔL_j / N.
//! ```
//!
//! * viscous: `v(t)` is a rational function of `t` with poles far from the step; `n`-point
//!   Gauss–Legendre quadrature converges exponentially (≤ 1e-10 absolute per step with the
//!   default 6 nodes, proven against an independent RK4 integration in the tests);
//! * friction: `v` depends on the rates only, constant over the step: exact;
//! * mixed: piecewise smooth in `t`; the step is bisected where the stick/slip regime changes
//!   and each smooth piece is integrated by Gauss–Legendre;
//! * interface: each sphere's contact is read off its position at the step's start, then the
//!   step is the viscous, friction or mixed one of those contacts.
//!
//! **Brownian noise** ([`Simulator::with_thermal_noise`]). Thermal forces `ξ_i` of
//! the fluid at temperature `T` act on every sphere, white in time with the covariance the
//! fluctuation–dissipation theorem gives the resistance `K = G⁻¹`: `⟨ξ(t) ξ(t')ᵀ⟩ = 2 k_BT K
//! δ(t − t')`. The arms are prescribed, so the chain's only free coordinate is its translation, and
//! the force balance `1ᵀ(F + ξ) = 0` adds `1ᵀξ/(1ᵀK1)` to `v`: overdamped Langevin dynamics
//!
//! ```text
//!     dx_1 = v(t) dt + √(2 D(t)) dW,     D(t) = k_BT / (1ᵀ K(t) 1),
//! ```
//!
//! with the Stokes–Einstein diffusivity of the rigid chain at the step's instantaneous shape. `D`
//! depends on `t` only through the prescribed arm lengths, so the noise of a step is Gaussian with
//! variance `2 ∫_0^Δt D dt` — the limit of Euler–Maruyama sub-steps, sampled exactly here (the
//! integral by the step's Gauss–Legendre rule). `k_BT = 0` is the deterministic step bit for bit.
//! In a mixed step only the fluid spheres feel thermal forces (the dry contact is athermal): one
//! step-averaged force `F` of variance `2 k_BT (1ᵀK_ff1)/Δt`, taken at the step's start, enters the
//! force balance (`B → B − F` in [`crate::mixed`]); a step wholly on the substrate has no noise.
//!
//! **Viscoelastic media and flows** ([`crate::viscoelastic`], [`crate::flow`]) take the fluid
//! step: the Newtonian part by the same Gauss–Legendre rule (with the growth factor
//! of an extensional flow), the polymer stresses by exponential-midpoint pieces. A uniform flow
//! adds its exact integral to any fluid step. Every step advances the chain's clock by `Δt`.
//!
//! **Bounds.** Each rate is clipped to `[−a_max, a_max]`, then reduced so that the arm lands
//! exactly on its bound at the end of the step, keeping the rate uniform:
//! `a_eff = (clamp(L + a Δt, L_min, L_max) − L) / Δt`.

use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use crate::error::PhysicsParam;
use crate::flow::FlowState;
use crate::friction;
use crate::oseen::{self, OseenSolver};
use crate::quadrature::Rule;
use crate::viscoelastic::Jeffreys;
use crate::{Chain, Contact, Medium, PhysicsError, RobotValidParams};

mod fluid;
mod mixed_step;

use mixed_step::MixedBuffers;

/// What one step did (borrowed from the simulator's buffers: nothing is allocated).
///
/// ```
/// use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
/// let p = RobotValidParams::default();
/// let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
/// let mut chain = Chain::from_arms(0.0, &[0.8, 0.8], &p).unwrap();
/// let report = sim.step(&mut chain, &[1.0, -1.0]).unwrap();
/// assert_eq!(report.rates, &[1.0, -1.0]);
/// assert!(report.forces.iter().sum::<f64>().abs() < 1e-12, "force-free");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport<'a> {
    /// Centroid displacement `x̄(t + Δt) − x̄(t)` (the paper's reward).
    pub reward: f64,
    /// Arm rates actually applied after clipping.
    pub rates: &'a [f64],
    /// Step-averaged force of the medium on each sphere (impulse over `Δt`, units `μ L V_c`).
    /// Their sum vanishes: the chain is force-free.
    pub forces: &'a [f64],
    /// What a background flow carried the centroid, `∫ u(x̄(t)) dt` (0 without a flow):
    /// `reward − advection` is the displacement relative to the flow.
    pub advection: f64,
}

/// Advances chains of a fixed number of spheres in one medium; owns every scratch buffer, so
/// stepping allocates nothing.
///
/// ```
/// use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
/// let p = RobotValidParams::default();
/// let mut sim = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
/// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
/// // The contraction wave: contract arm 1; extend it while contracting arm 2; extend arm 2.
/// let gait = [[-1.0, 0.0]; 4].into_iter().chain([[1.0, -1.0]; 4]).chain([[0.0, 1.0]; 4]);
/// let x0 = chain.centroid();
/// for a in gait {
///     sim.step(&mut chain, &a).unwrap();
/// }
/// assert!((chain.centroid() - x0 - 0.4).abs() < 1e-12);
/// ```
#[derive(Debug)]
pub struct Simulator {
    params: RobotValidParams,
    medium: Medium,
    n: usize,
    rule: Rule,
    rates: Vec<f64>,
    b: Vec<f64>,
    forces: Vec<f64>,
    acc: Vec<f64>,
    order: Vec<usize>,
    oseen: OseenSolver,
    pos: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    mix: MixedBuffers,
    /// Each sphere's contact during the last step (fixed except in an interface medium).
    contacts: Vec<Contact>,
    thermal: Option<Thermal>,
    /// Step mean of the chain's translational mobility `1/(1ᵀK1)` (viscous steps).
    mobility: f64,
    /// The Jeffreys constants of a viscoelastic medium with memory (`None`: no memory).
    jeffreys: Option<Jeffreys>,
    flow: Option<FlowState>,
    fl: fluid::FluidBuffers,
}

/// Thermal noise: `k_BT` and the seeded stream of its Gaussian increments.
#[derive(Debug, Clone)]
struct Thermal {
    kt: f64,
    rng: Pcg64,
}

impl Simulator {
    /// A simulator for chains of `n_spheres` spheres in `medium`.
    pub fn new(params: RobotValidParams, medium: Medium, n_spheres: usize) -> Result<Self, PhysicsError> {
        if n_spheres < 3 {
            return Err(PhysicsError::TooFewSpheres { spheres: n_spheres });
        }
        if n_spheres > crate::MAX_SPHERES {
            return Err(PhysicsError::TooManySpheres { spheres: n_spheres, max: crate::MAX_SPHERES });
        }
        medium.validate(n_spheres)?;
        let jeffreys = match medium {
            Medium::Viscoelastic { beta, relaxation_time, substeps } => {
                Jeffreys::new(beta, relaxation_time, substeps, params.dt())?
            }
            _ => None,
        };
        let n = n_spheres;
        let mut mix = MixedBuffers::with_capacity(n);
        let contacts = match &medium {
            Medium::Viscous | Medium::Viscoelastic { .. } => vec![Contact::Fluid; n],
            Medium::Friction { .. } => vec![Contact::Substrate; n],
            Medium::Mixed { contacts, coefficients } => {
                mix.set(contacts, coefficients);
                contacts.clone()
            }
            // Set from the spheres' positions at every step.
            Medium::Interface { regions, .. } => vec![regions[0]; n],
        };
        Ok(Self {
            params,
            medium,
            n,
            rule: Rule::new(params.quadrature_nodes()),
            rates: vec![0.0; n - 1],
            b: vec![0.0; n],
            forces: vec![0.0; n],
            acc: vec![0.0; n],
            order: vec![0; n],
            oseen: OseenSolver::new(n),
            pos: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
            mix,
            contacts,
            thermal: None,
            mobility: 0.0,
            jeffreys,
            flow: None,
            fl: fluid::FluidBuffers::new(n),
        })
    }

    /// The same simulator with Brownian noise of strength `kt` (`k_BT` in units of `μ L² V_c`,
    /// the energy scale of the scaled units) from a stream seeded by `seed` (module docs). `kt = 0`
    /// is no noise: the steps are bit for bit those without it. The thermal forces act on the
    /// spheres in the fluid; the dry contact is athermal, so a chain wholly on the substrate
    /// moves as without noise (docs/physics.md §6).
    ///
    /// ```
    /// use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
    /// let p = RobotValidParams::default();
    /// let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap().with_thermal_noise(0.01, 7).unwrap();
    /// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    /// let r = sim.step(&mut chain, &[0.0, 0.0]).unwrap().reward; // a rigid chain diffuses
    /// assert!(r != 0.0 && r.abs() < 0.1);
    /// assert!(Simulator::new(p, Medium::Viscous, 3).unwrap().with_thermal_noise(-1.0, 7).is_err());
    /// ```
    pub fn with_thermal_noise(mut self, kt: f64, seed: u64) -> Result<Self, PhysicsError> {
        if !(kt.is_finite() && kt >= 0.0) {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Kt,
                reason: format!("must be finite and ≥ 0, got {kt}"),
            });
        }
        if kt > 0.0 && self.jeffreys.is_some() {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Kt,
                reason: "thermal noise is not implemented in a viscoelastic medium (its fluctuation–dissipation \
                         theorem needs coloured noise)"
                    .into(),
            });
        }
        self.thermal = (kt > 0.0).then(|| Thermal { kt, rng: Pcg64::seed_from_u64(seed) });
        Ok(self)
    }

    /// `k_BT` of the thermal noise (0 without noise).
    pub fn kt(&self) -> f64 {
        self.thermal.as_ref().map_or(0.0, |t| t.kt)
    }

    /// The parameters.
    pub fn params(&self) -> &RobotValidParams {
        &self.params
    }

    /// The medium.
    pub fn medium(&self) -> &Medium {
        &self.medium
    }

    /// Number of spheres.
    pub fn n_spheres(&self) -> usize {
        self.n
    }

    /// Each sphere's contact during the last step (in an interface medium, where each sphere
    /// was at the step's start; before any step, the first region's).
    ///
    /// ```
    /// use microbot_physics::{Chain, Contact, Medium, RobotValidParams, Simulator};
    /// let p = RobotValidParams::default();
    /// let shore = Medium::Interface {
    ///     boundaries: vec![1.5],
    ///     regions: vec![Contact::Fluid, Contact::Substrate],
    ///     coefficients: vec![1.0; 3],
    /// };
    /// let mut sim = Simulator::new(p, shore, 3).unwrap();
    /// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap(); // spheres at 0, 1, 2
    /// sim.step(&mut chain, &[0.0, 0.0]).unwrap();
    /// assert_eq!(sim.contacts(), &[Contact::Fluid, Contact::Fluid, Contact::Substrate]);
    /// ```
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Clip the rates of `action` (docs/physics.md, bounds) for a chain with arms `arms`, into `self.rates`.
    fn clip(&mut self, arms: &[f64], action: &[f64]) -> Result<(), PhysicsError> {
        if action.len() != self.n - 1 {
            return Err(PhysicsError::ActionLength { expected: self.n - 1, got: action.len() });
        }
        if arms.len() != self.n - 1 {
            return Err(PhysicsError::LengthMismatch { what: "chain", expected: self.n, got: arms.len() + 1 });
        }
        let (amax, dt) = (self.params.rate_max(), self.params.dt());
        for (i, (&a, &l)) in action.iter().zip(arms).enumerate() {
            if !a.is_finite() {
                return Err(PhysicsError::NonFiniteAction { index: i + 1, value: a });
            }
            let a = a.clamp(-amax, amax);
            let free = l + a * dt;
            let target = free.clamp(self.params.arm_min(), self.params.arm_max());
            // Unclipped rates are kept bit-exact; a clipped one lands its arm on the bound.
            self.rates[i] = if target == free { a } else { (target - l) / dt };
        }
        Ok(())
    }

    /// Advance `chain` by one action step with arm rates `action` (clipped as documented in the
    /// module). On error the chain is left unchanged.
    pub fn step(&mut self, chain: &mut Chain, action: &[f64]) -> Result<StepReport<'_>, PhysicsError> {
        self.clip(chain.arms(), action)?;
        let dt = self.params.dt();
        self.b[0] = 0.0;
        for i in 1..self.n {
            self.b[i] = self.b[i - 1] + self.rates[i - 1];
        }
        let strain = self.flow.as_ref().map_or(0.0, |f| f.strain_rate());
        let fluid_step = self.medium.is_fluid() && (self.jeffreys.is_some() || strain != 0.0);
        // (mean v, whether the step was the viscous one, whose noise is added exactly below)
        let (mean_v, viscous) = match self.medium {
            _ if fluid_step => (self.fluid(chain)? / dt, self.jeffreys.is_none()),
            Medium::Viscous | Medium::Viscoelastic { .. } if self.n == 3 => (self.viscous3(chain.arms()), true),
            Medium::Viscous | Medium::Viscoelastic { .. } => (self.viscous(chain.arms())?, true),
            Medium::Friction { ref coefficients } => {
                (friction::solve(&self.b, coefficients, &mut self.forces, &mut self.order), false)
            }
            Medium::Mixed { .. } => (self.mixed(chain.arms())?, false),
            Medium::Interface { ref coefficients, .. } => {
                // Each sphere's contact where it stands at the step's start.
                let mut changed = false;
                for (c, here) in self.contacts.iter_mut().zip(self.medium.contacts(chain.positions())) {
                    changed |= *c != here;
                    *c = here;
                }
                let fluid = self.contacts.iter().filter(|c| c.in_fluid()).count();
                let sub = self.contacts.iter().filter(|c| c.on_substrate()).count();
                if sub == 0 {
                    (if self.n == 3 { self.viscous3(chain.arms()) } else { self.viscous(chain.arms())? }, true)
                } else if fluid == 0 {
                    (friction::solve(&self.b, coefficients, &mut self.forces, &mut self.order), false)
                } else {
                    // (`w_all` is empty until the first mixed step indexes the spheres)
                    if changed || self.mix.w_all.is_empty() {
                        self.mix.set(&self.contacts, coefficients);
                    }
                    (self.mixed(chain.arms())?, false)
                }
            }
        };
        let t0 = chain.time();
        // (the centroid is only needed for an extensional flow's advection)
        let c0 = if strain != 0.0 { chain.centroid() } else { 0.0 };
        let before = chain.centroid_offset();
        let (lmin, lmax) = (self.params.arm_min(), self.params.arm_max());
        for (l, a) in chain.arms_mut().iter_mut().zip(&self.rates) {
            *l = (*l + a * dt).clamp(lmin, lmax);
        }
        let mut dx1 = if fluid_step { self.fl.dx1 } else { mean_v * dt };
        let mut advection = 0.0;
        if let Some(f) = &mut self.flow
            && strain == 0.0
        {
            // A uniform flow adds its integral exactly (crate::flow).
            advection = f.uniform_integral(t0, t0 + dt);
            dx1 += advection;
        }
        if self.jeffreys.is_some() {
            chain.stress_mut().clone_from(&self.fl.sigma);
        } else if !chain.stress().is_empty() {
            chain.stress_mut().iter_mut().for_each(|s| *s = 0.0); // no memory here
        }
        if let Some(th) = &mut self.thermal
            && viscous
        {
            // Exact Gaussian increment of variance 2 ∫ D dt = 2 k_BT ⟨1/(1ᵀK1)⟩ Δt (module docs).
            let z: f64 = th.rng.sample(StandardNormal);
            dx1 += (2.0 * th.kt * self.mobility * dt).sqrt() * z;
        }
        chain.set_x1(chain.x1() + dx1);
        chain.advance_time(dt);
        let reward = dx1 + (chain.centroid_offset() - before);
        if strain != 0.0 {
            advection = strain * (c0 + 0.5 * reward) * dt; // the trapezoid of E x̄
        }
        Ok(StepReport { reward, rates: &self.rates, forces: &self.forces, advection })
    }

    /// Three spheres in the fluid: adjugate closed form at each node. Returns the mean `v`.
    fn viscous3(&mut self, arms: &[f64]) -> f64 {
        let dt = self.params.dt();
        let (l1, l2, a1, a2) = (arms[0], arms[1], self.rates[0], self.rates[1]);
        let b = [0.0, self.b[1], self.b[2]];
        let r = self.params.radius();
        let (mut mv, mut f, mut mob) = (0.0, [0.0; 3], 0.0);
        let noisy = self.thermal.is_some(); // the mobility is only needed for the noise
        for (&s, &w) in self.rule.fractions.iter().zip(&self.rule.weights) {
            let t = s * dt;
            let (y, z) = oseen::resistance3(l1 + a1 * t, l2 + a2 * t, b, r);
            let sy = y[0] + y[1] + y[2];
            let v = -(z[0] + z[1] + z[2]) / sy;
            mv += w * v;
            if noisy {
                mob += w / sy;
            }
            for i in 0..3 {
                f[i] += w * (v * y[i] + z[i]);
            }
        }
        for i in 0..3 {
            self.forces[i] = -f[i];
        }
        self.mobility = mob;
        mv
    }

    /// Any number of spheres in the fluid: faer Cholesky at each node. Returns the mean `v`.
    fn viscous(&mut self, arms: &[f64]) -> Result<f64, PhysicsError> {
        let dt = self.params.dt();
        let r = self.params.radius();
        self.acc.iter_mut().for_each(|f| *f = 0.0);
        let (mut mv, mut mob) = (0.0, 0.0);
        let noisy = self.thermal.is_some(); // the mobility is only needed for the noise
        for k in 0..self.rule.fractions.len() {
            let (s, w) = (self.rule.fractions[k], self.rule.weights[k]);
            let t = s * dt;
            self.pos[0] = 0.0;
            for i in 1..self.n {
                self.pos[i] = self.pos[i - 1] + arms[i - 1] + self.rates[i - 1] * t;
            }
            self.oseen.resistance(&self.pos, &self.b, r, &mut self.y, &mut self.z)?;
            let sy = self.y.iter().sum::<f64>();
            let v = -self.z.iter().sum::<f64>() / sy;
            mv += w * v;
            if noisy {
                mob += w / sy;
            }
            for i in 0..self.n {
                self.acc[i] += w * (v * self.y[i] + self.z[i]);
            }
        }
        for i in 0..self.n {
            self.forces[i] = -self.acc[i];
        }
        self.mobility = mob;
        Ok(mv)
    }
}
