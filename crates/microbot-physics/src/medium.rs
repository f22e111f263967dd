//! The media a chain can move in.
//!
//! * [`Medium::Viscous`] — a Newtonian fluid at zero Reynolds number, spheres coupled by the
//!   1D Oseen tensor (see [`crate::oseen`]).
//! * [`Medium::Friction`] — a dry substrate with Coulomb friction, quasi-static
//!   (see [`crate::friction`]).
//! * [`Medium::Mixed`] — each sphere in the fluid, on the substrate, or both: the transition
//!   phase the paper leaves to future work (see [`crate::mixed`]).
//! * [`Medium::Viscoelastic`] — a Jeffreys (linearised Oldroyd-B) fluid: solvent share `β` and
//!   polymer relaxation time `λ`, the stresses kept on the chain (see [`crate::viscoelastic`]).
//! * [`Medium::Interface`] — a map along `x` of regions, each a [`Contact`]: every sphere's
//!   contact follows its own position, so a chain crossing a shoreline goes through the mixed
//!   configurations one sphere at a time. Sphere `i` at `x_i` lies in region `k` when
//!   `b_{k−1} ≤ x_i < b_k` (`b_{−1} = −∞`, `b_K = +∞`); contacts are taken at the start of each
//!   step and held during it (a step moves a sphere by at most `a_max Δt` + the step's
//!   displacement, small against the regions).

use serde::{Deserialize, Serialize};

use crate::PhysicsError;
use crate::error::PhysicsParam;

/// How one sphere touches its surroundings in a [`Medium::Mixed`] medium (or a region of a
/// [`Medium::Interface`]).
///
/// ```
/// use microbot_physics::Contact;
/// let lubricated = Contact::from_code("b").unwrap();
/// assert_eq!(lubricated, Contact::Both);
/// assert!(lubricated.in_fluid() && lubricated.on_substrate());
/// assert!(!Contact::Fluid.on_substrate());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Contact {
    /// Immersed in the fluid only (`f`).
    Fluid,
    /// Resting on the dry substrate only (`s`).
    Substrate,
    /// Immersed and touching the substrate (`b`).
    Both,
}

impl Contact {
    /// Whether the sphere feels the fluid.
    pub fn in_fluid(self) -> bool {
        matches!(self, Contact::Fluid | Contact::Both)
    }
    /// Whether the sphere feels substrate friction.
    pub fn on_substrate(self) -> bool {
        matches!(self, Contact::Substrate | Contact::Both)
    }
    /// Parse the one-letter code `f`, `s` or `b`.
    ///
    /// ```
    /// use microbot_physics::Contact;
    /// assert_eq!(Contact::from_code("b"), Some(Contact::Both));
    /// assert_eq!(Contact::from_code("x"), None);
    /// ```
    pub fn from_code(code: &str) -> Option<Self> {
        match code.trim() {
            "f" | "fluid" => Some(Contact::Fluid),
            "s" | "substrate" => Some(Contact::Substrate),
            "b" | "both" => Some(Contact::Both),
            _ => None,
        }
    }
}

/// A medium, with its per-sphere data (serde, tagged by `kind`).
///
/// ```
/// use microbot_physics::Medium;
/// let m: Medium = toml::from_str("kind = \"friction\"\ncoefficients = [1.0, 1.0, 2.0]").unwrap();
/// assert_eq!(m, Medium::Friction { coefficients: vec![1.0, 1.0, 2.0] });
/// // A medium is validated where it is used, by the constructor that takes it:
/// use microbot_physics::{RobotValidParams, Simulator};
/// assert!(Simulator::new(RobotValidParams::default(), Medium::uniform_friction(3), 3).is_ok());
/// let err = Simulator::new(RobotValidParams::default(), Medium::uniform_friction(3), 4).unwrap_err();
/// assert!(err.to_string().contains("coefficients"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Medium {
    /// Viscous fluid (1D Oseen, force-free).
    Viscous,
    /// Dry Coulomb friction with one sliding-force magnitude `Fc_i` per sphere.
    Friction {
        /// `Fc_i > 0`, one per sphere.
        coefficients: Vec<f64>,
    },
    /// Per-sphere contacts; `coefficients[i]` is used for spheres on the substrate, in units
    /// of `μ L V_c` (here their magnitude matters, relative to the viscous drag).
    Mixed {
        /// One contact per sphere.
        contacts: Vec<Contact>,
        /// `Fc_i > 0`, one per sphere (ignored for fluid-only spheres).
        coefficients: Vec<f64>,
    },
    /// A Jeffreys viscoelastic fluid of total viscosity 1 (the viscous medium's): solvent share
    /// `beta = η_s/η_0 ∈ (0, 1]`, polymer relaxation time `relaxation_time = λ ≥ 0`, stepped in
    /// `substeps` exponential-midpoint pieces per action step (default 4). `λ = 0` or `β = 1` is
    /// [`Medium::Viscous`] bit for bit.
    Viscoelastic {
        /// `β = η_s / η_0`.
        beta: f64,
        /// `λ`, in units of `L / V_c`.
        relaxation_time: f64,
        /// Pieces per step (1 to 1024).
        #[serde(default = "default_substeps")]
        substeps: usize,
    },
    /// Regions along `x` separated by `boundaries` (strictly increasing), region `k` with
    /// contact `regions[k]`; `coefficients` as in [`Medium::Mixed`] (a sphere carries its own).
    Interface {
        /// `b_0 < b_1 < …`, finite (at most [`MAX_BOUNDARIES`]).
        boundaries: Vec<f64>,
        /// One contact per region: `boundaries.len() + 1` of them.
        regions: Vec<Contact>,
        /// `Fc_i > 0`, one per sphere.
        coefficients: Vec<f64>,
    },
}

fn default_substeps() -> usize {
    crate::viscoelastic::DEFAULT_SUBSTEPS
}

/// Most boundaries a [`Medium::Interface`] may have.
pub const MAX_BOUNDARIES: usize = 1024;

impl Medium {
    /// Friction with the same coefficient 1 on each of `n` spheres (the paper's substrate;
    /// with a shared coefficient its magnitude does not affect the motion).
    pub fn uniform_friction(n: usize) -> Self {
        Medium::Friction { coefficients: vec![1.0; n] }
    }

    /// A mucus-like Jeffreys fluid with the default substeps.
    ///
    /// ```
    /// use microbot_physics::Medium;
    /// assert_eq!(Medium::jeffreys(0.5, 1.0).name(), "viscoelastic");
    /// assert!(Medium::jeffreys(0.5, 1.0).is_fluid() && !Medium::uniform_friction(3).is_fluid());
    /// ```
    pub fn jeffreys(beta: f64, relaxation_time: f64) -> Self {
        Medium::Viscoelastic { beta, relaxation_time, substeps: default_substeps() }
    }

    /// Whether every sphere is in a fluid (viscous or viscoelastic): where a background flow
    /// can act.
    pub fn is_fluid(&self) -> bool {
        matches!(self, Medium::Viscous | Medium::Viscoelastic { .. })
    }

    /// Short name: `viscous`, `friction`, `mixed`, `viscoelastic` or `interface`.
    pub fn name(&self) -> &'static str {
        match self {
            Medium::Viscous => "viscous",
            Medium::Viscoelastic { .. } => "viscoelastic",
            Medium::Friction { .. } => "friction",
            Medium::Mixed { .. } => "mixed",
            Medium::Interface { .. } => "interface",
        }
    }

    /// The contact of a sphere at `x` (for [`Medium::Interface`]; the fixed contact of the
    /// other media, `None` for [`Medium::Mixed`], whose contacts are per sphere).
    ///
    /// ```
    /// use microbot_physics::{Contact, Medium};
    /// // Fluid for x < 0, substrate for x ≥ 0: a shoreline.
    /// let shore = Medium::Interface {
    ///     boundaries: vec![0.0],
    ///     regions: vec![Contact::Fluid, Contact::Substrate],
    ///     coefficients: vec![1.0; 3],
    /// };
    /// assert_eq!(shore.contact_at(-0.5), Some(Contact::Fluid));
    /// assert_eq!(shore.contact_at(0.0), Some(Contact::Substrate));
    /// assert_eq!(Medium::Viscous.contact_at(3.0), Some(Contact::Fluid));
    /// ```
    pub fn contact_at(&self, x: f64) -> Option<Contact> {
        // Every medium but the mixed one gives each sphere the contact of where it stands.
        (!matches!(self, Medium::Mixed { .. })).then(|| self.contact_of(0, x))
    }

    /// The contact of sphere `i` standing at `x`: its region's for [`Medium::Interface`], its own
    /// for [`Medium::Mixed`] (`i` below the medium's spheres), the medium's one contact otherwise.
    ///
    /// ```
    /// use microbot_physics::{Contact, Medium};
    /// let wet_head = Medium::Mixed { contacts: vec![Contact::Fluid, Contact::Both], coefficients: vec![1.0; 2] };
    /// assert_eq!(wet_head.contact_of(1, -7.0), Contact::Both);
    /// assert_eq!(Medium::uniform_friction(3).contact_of(2, 0.0), Contact::Substrate);
    /// ```
    pub fn contact_of(&self, i: usize, x: f64) -> Contact {
        match self {
            Medium::Viscous | Medium::Viscoelastic { .. } => Contact::Fluid,
            Medium::Friction { .. } => Contact::Substrate,
            Medium::Mixed { contacts, .. } => contacts[i],
            Medium::Interface { boundaries, regions, .. } => regions[boundaries.partition_point(|&b| b <= x)],
        }
    }

    /// Each sphere's contact, the spheres standing at `positions` ([`Medium::contact_of`]): what
    /// a simulator of this medium uses for the step that starts there.
    ///
    /// ```
    /// use microbot_physics::{Contact, Medium};
    /// let shore = Medium::Interface {
    ///     boundaries: vec![0.0],
    ///     regions: vec![Contact::Fluid, Contact::Substrate],
    ///     coefficients: vec![1.0; 3],
    /// };
    /// let on_shore: Vec<Contact> = shore.contacts([-1.5, -0.5, 0.5].into_iter()).collect();
    /// assert_eq!(on_shore, [Contact::Fluid, Contact::Fluid, Contact::Substrate]);
    /// ```
    pub fn contacts<'a>(&'a self, positions: impl Iterator<Item = f64> + 'a) -> impl Iterator<Item = Contact> + 'a {
        positions.enumerate().map(|(i, x)| self.contact_of(i, x))
    }

    /// Check the medium against a chain of `n` spheres ([`crate::Simulator::new`] does, and
    /// is the one way to use a medium).
    pub(crate) fn validate(&self, n: usize) -> Result<(), PhysicsError> {
        let check_coeffs = |c: &[f64]| -> Result<(), PhysicsError> {
            if c.len() != n {
                return Err(PhysicsError::LengthMismatch { what: "coefficients", expected: n, got: c.len() });
            }
            if let Some(bad) = c.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(PhysicsError::InvalidParam {
                    field: PhysicsParam::Coefficients,
                    reason: format!("friction coefficients must be finite and > 0, got {bad}"),
                });
            }
            Ok(())
        };
        match self {
            Medium::Viscous | Medium::Viscoelastic { .. } => Ok(()), // Jeffreys::new checks the latter
            Medium::Friction { coefficients } => check_coeffs(coefficients),
            Medium::Mixed { contacts, coefficients } => {
                if contacts.len() != n {
                    return Err(PhysicsError::LengthMismatch { what: "contacts", expected: n, got: contacts.len() });
                }
                check_coeffs(coefficients)
            }
            Medium::Interface { boundaries, regions, coefficients } => {
                let bad = |field, reason: String| Err(PhysicsError::InvalidParam { field, reason });
                if boundaries.len() > MAX_BOUNDARIES {
                    return bad(
                        PhysicsParam::Boundaries,
                        format!("at most {MAX_BOUNDARIES}, got {}", boundaries.len()),
                    );
                }
                if let Some(b) = boundaries.iter().find(|b| !b.is_finite()) {
                    return bad(PhysicsParam::Boundaries, format!("must be finite, got {b}"));
                }
                if let Some(w) = boundaries.windows(2).find(|w| w[0] >= w[1]) {
                    return bad(
                        PhysicsParam::Boundaries,
                        format!("must increase strictly, got {} then {}", w[0], w[1]),
                    );
                }
                if regions.len() != boundaries.len() + 1 {
                    return Err(PhysicsError::LengthMismatch {
                        what: "regions (one more than boundaries)",
                        expected: boundaries.len() + 1,
                        got: regions.len(),
                    });
                }
                check_coeffs(coefficients)
            }
        }
    }
}
