//! # microbot-physics — exact inertia-less locomotion of sphere chains
//!
//! A chain of `N ≥ 3` spheres of radius `R` on a line, linked by `N − 1` extensible arms
//! `L_i = x_{i+1} − x_i ∈ [L_min, L_max]` (the paper: `N = 3`, `[0.6, 1]`, `R = 0.1`). The
//! controller sets the arm rates `a_i = L̇_i ∈ [−1, 1]`, held uniform for one action step
//! `Δt = 0.1`; the reward of a step is the centroid displacement `r = x̄(t + Δt) − x̄(t)`.
//!
//! ## Kinematics and force balance
//! Fixing the rates fixes every velocity but one: `ẋ = v 1 + b`, `b_1 = 0`,
//! `b_{i+1} = b_i + a_i`. With no inertia the forces of the medium on the spheres balance,
//! `Σ_i F_i = 0`, and this one scalar condition fixes `v`:
//!
//! | medium | law | `v` | module |
//! |---|---|---|---|
//! | viscous | `ẋ = G F`, 1D Oseen `G` | `−(1ᵀ K b)/(1ᵀ K 1)`, `K = G⁻¹` | [`oseen`] |
//! | friction | stick `|f_i| ≤ Fc_i` or slide `F_i = −Fc_i sign ẋ_i` | weighted median of `−b_i` | [`friction`] |
//! | mixed | per-sphere contact | exact minimiser of a convex piecewise-quadratic potential | [`mixed`] |
//! | viscoelastic | Jeffreys fluid, stresses on the spheres | `v_N − pᵀσ/η_s`, exponential midpoint | [`viscoelastic`] |
//!
//! A background flow along the axis ([`Flow`], [`Simulator::with_flow`]) acts in the fluid media.
//!
//! [`planar`] puts the spheres in a plane: a linkage with joints that turns as it swims, force-
//! and torque-free in 3D Stokes flow (viscous only so far; docs/physics.md §11).
//!
//! The step integral is in [`simulator`]; derivations are in `docs/physics.md`, and [`units`]
//! converts the scaled units to SI for a robot of a given size in a given fluid (`docs/units.md`).
//!
//! ## Example: swimming needs a non-reciprocal stroke
//! ```
//! use microbot_physics::{Chain, Medium, RobotValidParams, Simulator};
//! let p = RobotValidParams::default();
//! let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
//! let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
//! // Square gait: contract L1, contract L2, extend L1, extend L2 (four steps each).
//! let strokes = [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
//! let mut net = 0.0;
//! for a in strokes {
//!     for _ in 0..4 {
//!         net += sim.step(&mut chain, &a).unwrap().reward;
//!     }
//! }
//! assert!(net > 0.0, "the square gait swims towards arm 2");
//! assert_eq!(chain.arms(), &[1.0, 1.0]); // back where it started: a closed cycle
//! ```
//!
//! ## Performance
//! Measured with `cargo bench -p microbot-physics` on one core of the 2-core development
//! machine (see `docs/physics.md` for the table and the command).

pub mod chain;
pub mod error;
pub mod flow;
pub mod friction;
pub mod medium;
pub mod mixed;
pub mod oseen;
pub mod params;
pub mod planar;
pub mod quadrature;
pub mod simulator;
pub mod stroke;
pub mod units;
pub mod viscoelastic;

pub use chain::{Chain, MAX_SPHERES};
pub use error::{PhysicsError, PhysicsParam};
pub use flow::Flow;
pub use medium::{Contact, Medium};
pub use params::{RobotParams, RobotValidParams};
pub use simulator::{Simulator, StepReport};
