//! The media a chain can move in.
//!
//! * [`Medium::Viscous`] — a Newtonian fluid at zero Reynolds number, spheres coupled by the
//!   1D Oseen tensor (see [`crate::oseen`]).
//! * [`Medium::Friction`] — a dry substrate with Coulomb friction, quasi-static
//!   (see [`crate::friction`]).
//! * [`Medium::Mixed`] — each sphere in the fluid, on the substrate, or both: the transition
//!   phase the paper leaves to future work (see [`crate::mixed`]).

use serde::{Deserialize, Serialize};

use crate::PhysicsError;

/// How one sphere touches its surroundings in a [`Medium::Mixed`] medium.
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
/// use microbot_physics::{Params, Simulator};
/// assert!(Simulator::new(Params::default(), Medium::uniform_friction(3), 3).is_ok());
/// let err = Simulator::new(Params::default(), Medium::uniform_friction(3), 4).unwrap_err();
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
}

impl Medium {
    /// Friction with the same coefficient 1 on each of `n` spheres (the paper's substrate;
    /// with a shared coefficient its magnitude does not affect the motion).
    pub fn uniform_friction(n: usize) -> Self {
        Medium::Friction { coefficients: vec![1.0; n] }
    }

    /// Short name: `viscous`, `friction` or `mixed`.
    pub fn name(&self) -> &'static str {
        match self {
            Medium::Viscous => "viscous",
            Medium::Friction { .. } => "friction",
            Medium::Mixed { .. } => "mixed",
        }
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
                    field: "coefficients",
                    reason: format!("friction coefficients must be finite and > 0, got {bad}"),
                });
            }
            Ok(())
        };
        match self {
            Medium::Viscous => Ok(()),
            Medium::Friction { coefficients } => check_coeffs(coefficients),
            Medium::Mixed { contacts, coefficients } => {
                if contacts.len() != n {
                    return Err(PhysicsError::LengthMismatch { what: "contacts", expected: n, got: contacts.len() });
                }
                check_coeffs(coefficients)
            }
        }
    }
}
