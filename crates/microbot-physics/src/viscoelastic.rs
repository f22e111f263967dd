//! A linear viscoelastic medium: the Jeffreys fluid (linearised Oldroyd-B) on the chain.
//!
//! A solvent of viscosity `η_s` carries polymers of viscosity `η_p` relaxing in the time `λ`
//! (scaled units: the total `η_0 = η_s + η_p = 1`, the viscous medium's viscosity, and
//! `β = η_s / η_0 ∈ (0, 1]`). Its complex viscosity is
//!
//! ```text
//!     η*(ω) = η_s + η_p / (1 + iωλ) = η' − i η'',
//!     η' = η_s + η_p / (1 + ω²λ²),     η'' = η_p ωλ / (1 + ω²λ²).
//! ```
//!
//! By the correspondence principle applied with the chain's instantaneous geometry, each sphere
//! carries a polymer stress `σ_i` (units of `η v`) and, with `M = G` the unit-viscosity 1D
//! Oseen mobility of [`crate::oseen`] and `w = ẋ − u(x)` the velocity relative to a background
//! flow (0 without one, [`crate::flow`]):
//!
//! ```text
//!     η_s w_i + σ_i = Σ_j G_ij F_j,      λ σ̇_i + σ_i = η_p w_i,      Σ_j F_j = 0.
//! ```
//!
//! `λ = 0` gives `σ = η_p w` and `β = 1` gives `σ ≡ 0`: both are the viscous medium, and the
//! simulator then takes the viscous step itself, bit for bit.
//!
//! **The step.** With `y = K 1`, `p = y / 1ᵀy`, `s = pᵀσ` and `v_N` the Newtonian velocity of
//! sphere 1, the force balance `yᵀ(η_s w + σ) = 0` gives `ẋ_1 = v_N + pᵀu − s / η_s`, and the
//! stress splits into `s` along `1` and `σ_⊥ = σ − s 1` with `pᵀσ_⊥ = 0`:
//!
//! ```text
//!     ṡ = −s / (βλ) + ṗᵀσ,          σ̇_⊥ = (η_p ẋ_N − σ_⊥) / λ,
//! ```
//!
//! `ẋ_N = (v_N + pᵀu) 1 + b − u` the Newtonian relative velocity (`pᵀẋ_N = 0`). The two rates
//! `1/λ` and `1/(βλ)` make the system stiff when `λ ≪ Δt`, so each step is cut into `substeps`
//! pieces of length `h` and on each the geometry is frozen at the piece's midpoint and the
//! frozen linear system is solved exactly (the exponential midpoint rule, second order in `h`,
//! stable for every `λ`):
//!
//! ```text
//!     s ← e^{−h/(βλ)} s,      σ_⊥ ← e^{−h/λ} σ_⊥ + (1 − e^{−h/λ}) η_p ẋ_N,
//!     Δx_1 ← Δx_1 − βλ (1 − e^{−h/(βλ)}) s / η_s.
//! ```
//!
//! The Newtonian part `∫ v_N dt` keeps the step's Gauss–Legendre rule. docs/physics.md §9
//! derives the small-amplitude mean velocity ([`small_amplitude_velocity`]) that the tests match.
//!
//! **State.** The stresses live on the chain ([`crate::Chain::stress`]); a new chain has none.
//! Thermal noise is not implemented in this medium: the fluctuation–dissipation theorem of a
//! fluid with memory needs coloured noise, and [`crate::Simulator::with_thermal_noise`] refuses
//! it rather than add the Newtonian white noise.

use crate::error::PhysicsParam;
use crate::oseen::OseenSolver;
use crate::{PhysicsError, RobotValidParams};

/// Default number of exponential-midpoint pieces per action step.
pub const DEFAULT_SUBSTEPS: usize = 4;

/// Most pieces per step.
pub const MAX_SUBSTEPS: usize = 1024;

/// `(η', η'')` of the Jeffreys fluid with solvent share `beta` and relaxation time `lambda` at
/// angular frequency `omega` (`η_0 = 1`).
///
/// ```
/// use microbot_physics::viscoelastic::complex_viscosity;
/// let (e1, e2) = complex_viscosity(0.5, 1.0, 1.0);
/// assert_eq!((e1, e2), (0.75, 0.25));
/// assert_eq!(complex_viscosity(0.5, 1.0, 0.0), (1.0, 0.0)); // steady shear: η_0
/// ```
pub fn complex_viscosity(beta: f64, lambda: f64, omega: f64) -> (f64, f64) {
    let eta_p = 1.0 - beta;
    let wl = omega * lambda;
    let den = 1.0 + wl * wl;
    (beta + eta_p / den, eta_p * wl / den)
}

/// The checked constants of a Jeffreys medium for steps of `Δt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Jeffreys {
    pub(crate) eta_s: f64,
    pub(crate) eta_p: f64,
    pub(crate) substeps: usize,
    /// `e^{−h/λ}`, `e^{−h/(βλ)}` and `βλ (1 − e^{−h/(βλ)})`, `h = Δt / substeps`.
    pub(crate) decay_perp: f64,
    pub(crate) decay_s: f64,
    pub(crate) integral_s: f64,
}

impl Jeffreys {
    /// Validate `β`, `λ` and the substeps; `None` when the medium is the viscous one (`λ = 0` or
    /// `β = 1`).
    pub(crate) fn new(beta: f64, lambda: f64, substeps: usize, dt: f64) -> Result<Option<Self>, PhysicsError> {
        let bad = |field, reason: String| Err(PhysicsError::InvalidParam { field, reason });
        if !(beta.is_finite() && beta > 0.0 && beta <= 1.0) {
            return bad(PhysicsParam::Beta, format!("the solvent's share η_s/η_0 must be in (0, 1], got {beta}"));
        }
        if !(lambda.is_finite() && lambda >= 0.0) {
            return bad(PhysicsParam::RelaxationTime, format!("must be finite and ≥ 0, got {lambda}"));
        }
        if !(1..=MAX_SUBSTEPS).contains(&substeps) {
            return bad(PhysicsParam::Substeps, format!("must be in 1..={MAX_SUBSTEPS}, got {substeps}"));
        }
        if lambda == 0.0 || beta == 1.0 {
            return Ok(None);
        }
        let h = dt / substeps as f64;
        let decay_s = (-h / (beta * lambda)).exp();
        Ok(Some(Self {
            eta_s: beta,
            eta_p: 1.0 - beta,
            substeps,
            decay_perp: (-h / lambda).exp(),
            decay_s,
            // βλ (1 − e^{−h/(βλ)}) without cancellation when h ≪ βλ.
            integral_s: -(beta * lambda) * (-h / (beta * lambda)).exp_m1(),
        }))
    }
}

/// The small-amplitude mean velocity of a chain with arms `L_k = ℓ_k + d_k cos(ωt + φ_k)` in a
/// medium of complex viscosity `(η', η'')` (docs/physics.md §9):
///
/// ```text
///     V = −ω / (2 Σy₀) Σ_{k,j} A_kj d_k d_j [η' sin(φ_k − φ_j) + η'' cos(φ_k − φ_j)],
///     A = Yᵀ (I − 1 p₀ᵀ) B,      Y_{:,k} = ∂y/∂L_k = −K (∂G/∂L_k) y₀,
/// ```
///
/// exact in `R/ℓ`, to leading order `d²` in the amplitudes. `η' = 1, η'' = 0` is the Newtonian
/// (Najafi–Golestanian) velocity; the `η''` term is the elastic one, which vanishes for equal
/// amplitudes on a symmetric chain.
///
/// ```
/// use microbot_physics::RobotValidParams;
/// use microbot_physics::viscoelastic::small_amplitude_velocity;
/// let p = RobotValidParams::default();
/// let half_pi = std::f64::consts::FRAC_PI_2;
/// // Newtonian, arm 1 leading by a quarter period: swims towards +x.
/// let v = small_amplitude_velocity(&p, &[0.8, 0.8], &[0.05, 0.05], &[half_pi, 0.0], 1.0, (1.0, 0.0)).unwrap();
/// assert!(v > 0.0);
/// // A reciprocal stroke (in phase) in a Newtonian fluid: no net motion (the scallop theorem).
/// let r = small_amplitude_velocity(&p, &[0.8, 0.8], &[0.05, 0.02], &[0.0, 0.0], 1.0, (1.0, 0.0)).unwrap();
/// assert!(r.abs() < 1e-15);
/// ```
pub fn small_amplitude_velocity(
    params: &RobotValidParams,
    ell: &[f64],
    amplitudes: &[f64],
    phases: &[f64],
    omega: f64,
    eta: (f64, f64),
) -> Result<f64, PhysicsError> {
    let na = ell.len();
    if amplitudes.len() != na || phases.len() != na {
        let got = if amplitudes.len() != na { amplitudes.len() } else { phases.len() };
        return Err(PhysicsError::LengthMismatch {
            what: "amplitudes and phases (one per arm)",
            expected: na + 1,
            got: got + 1,
        });
    }
    let n = na + 1;
    let mut x = vec![0.0; n];
    for k in 0..na {
        x[k + 1] = x[k] + ell[k];
    }
    // K column by column (K e_i), MAX_COLUMNS at a time.
    let mut solver = OseenSolver::new(n);
    let mut kmat = vec![0.0; n * n]; // column-major
    let mut col = 0;
    while col < n {
        let nc = (n - col).min(crate::oseen::MAX_COLUMNS);
        let mut cols = vec![0.0; nc * n];
        for c in 0..nc {
            cols[c * n + col + c] = 1.0;
        }
        solver.apply_resistance(&x, params.radius(), &mut cols)?;
        kmat[col * n..(col + nc) * n].copy_from_slice(&cols);
        col += nc;
    }
    let k = |i: usize, j: usize| kmat[j * n + i];
    let y0: Vec<f64> = (0..n).map(|i| (0..n).map(|j| k(i, j)).sum()).collect();
    let sy: f64 = y0.iter().sum();
    let p0: Vec<f64> = y0.iter().map(|v| v / sy).collect();
    // Q = (I − 1 p₀ᵀ) B, B_{i,a} = 1 if a < i.
    let b = |i: usize, a: usize| if a < i { 1.0 } else { 0.0 };
    let q = |i: usize, a: usize| b(i, a) - (0..n).map(|m| p0[m] * b(m, a)).sum::<f64>();
    // Y_{:,a} = −K (∂G/∂L_a) y₀; ∂G_ij/∂L_a = −1/(4π d_ij²) when arm a lies between i and j.
    let four_pi = 4.0 * std::f64::consts::PI;
    let mut ymat = vec![0.0; n * na];
    for a in 0..na {
        let mut dg_y = vec![0.0; n];
        for i in 0..n {
            for j in 0..n {
                let (lo, hi) = (i.min(j), i.max(j));
                if i != j && lo <= a && a < hi {
                    let d = x[hi] - x[lo];
                    dg_y[i] += -1.0 / (four_pi * d * d) * y0[j];
                }
            }
        }
        for i in 0..n {
            ymat[a * n + i] = -(0..n).map(|m| k(i, m) * dg_y[m]).sum::<f64>();
        }
    }
    let mut v = 0.0;
    for kk in 0..na {
        for j in 0..na {
            let akj: f64 = (0..n).map(|i| ymat[kk * n + i] * q(i, j)).sum();
            let dphi = phases[kk] - phases[j];
            v += akj * amplitudes[kk] * amplitudes[j] * (eta.0 * dphi.sin() + eta.1 * dphi.cos());
        }
    }
    Ok(-omega / (2.0 * sy) * v)
}
