//! What a planar robot moves in: a fluid, a substrate, a mixture of the two sphere by sphere, or
//! two regions of the plane side by side ([`super`] steps each).

use super::Pairwise;
use crate::error::PhysicsParam;
use crate::{Contact, PhysicsError};

/// What the planar robot moves in.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanarMedium {
    /// A viscous fluid: 3D Stokes flow with the given pair interaction.
    Viscous(Pairwise),
    /// A dry substrate: isotropic Coulomb friction, one coefficient `c_i > 0` per sphere
    /// ([`super::friction`]).
    Friction {
        /// `c_i`, one per sphere.
        coefficients: Vec<f64>,
    },
    /// Each sphere in the fluid, on the substrate, or both ([`Contact`]): the motion minimises
    /// `½ v_Fᵀ K_FF v_F + Σ_{i on the substrate} c_i |v_i|`, `K_FF` the resistance of the spheres
    /// in the fluid alone ([`super::friction::crawl_mixed`]). All in the fluid it is
    /// [`PlanarMedium::Viscous`], all on the substrate alone [`PlanarMedium::Friction`], and a
    /// swimmer made with it steps as those do.
    Mixed {
        /// One contact per sphere.
        contacts: Vec<Contact>,
        /// `c_i > 0`, one per sphere (ignored for the spheres in the fluid only).
        coefficients: Vec<f64>,
        /// The pair interaction among the spheres in the fluid.
        pairwise: Pairwise,
    },
    /// Two media side by side: a sphere whose centre lies in `region` has the contact `inside`,
    /// any other `outside`. Each sphere's contact is read off its position at the start of a step
    /// and held through it (as the 1D interfaces are, docs/physics.md §5b), and the step is the
    /// [`PlanarMedium::Mixed`] one of those contacts.
    Interface {
        /// Where the contact is `inside`.
        region: Region,
        /// The contact there.
        inside: Contact,
        /// The contact elsewhere.
        outside: Contact,
        /// `c_i > 0`, one per sphere (used where a sphere touches the substrate).
        coefficients: Vec<f64>,
        /// The pair interaction among the spheres in the fluid.
        pairwise: Pairwise,
    },
}

/// A region of the plane, for [`PlanarMedium::Interface`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// The half-plane `n · x ≥ offset` (`n` a unit normal): a straight shore.
    HalfPlane {
        /// The unit normal `n`, pointing into the region.
        normal: [f64; 2],
        /// Where the shore lies along `n`.
        offset: f64,
    },
    /// The disk `|x − centre| ≤ radius`: an island, or a pool.
    Disk {
        /// Its centre.
        centre: [f64; 2],
        /// Its radius.
        radius: f64,
    },
}

impl Region {
    /// Whether the lab point `x` lies in the region.
    ///
    /// ```
    /// use microbot_physics::planar::Region;
    /// let shore = Region::HalfPlane { normal: [1.0, 0.0], offset: 2.0 };
    /// assert!(shore.contains([2.5, -9.0]) && !shore.contains([1.9, 0.0]));
    /// assert!(Region::Disk { centre: [0.0, 0.0], radius: 1.0 }.contains([0.6, 0.8]));
    /// ```
    pub fn contains(&self, x: [f64; 2]) -> bool {
        match *self {
            Region::HalfPlane { normal, offset } => normal[0] * x[0] + normal[1] * x[1] >= offset,
            Region::Disk { centre, radius } => (x[0] - centre[0]).hypot(x[1] - centre[1]) <= radius,
        }
    }

    pub(super) fn check(&self) -> Result<(), PhysicsError> {
        let bad = |reason: String| Err(PhysicsError::InvalidParam { field: PhysicsParam::Region, reason });
        match *self {
            Region::HalfPlane { normal, offset } => {
                let size = normal[0].hypot(normal[1]);
                if !(offset.is_finite() && (size - 1.0).abs() <= 1e-9) {
                    return bad(format!(
                        "a half-plane needs a unit normal and a finite offset, got {normal:?}, {offset}"
                    ));
                }
            }
            Region::Disk { centre, radius } => {
                if !(centre.iter().all(|c| c.is_finite()) && radius.is_finite() && radius > 0.0) {
                    return bad(format!("a disk needs a finite centre and a radius > 0, got {centre:?}, {radius}"));
                }
            }
        }
        Ok(())
    }
}

impl PlanarMedium {
    /// Short name: `viscous`, `friction`, `mixed` or `interface`.
    ///
    /// ```
    /// use microbot_physics::planar::{Pairwise, PlanarMedium};
    /// assert_eq!(PlanarMedium::Viscous(Pairwise::Oseen).name(), "viscous");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            PlanarMedium::Viscous(_) => "viscous",
            PlanarMedium::Friction { .. } => "friction",
            PlanarMedium::Mixed { .. } => "mixed",
            PlanarMedium::Interface { .. } => "interface",
        }
    }

    /// The medium itself where a mixed one is uniform: all in the fluid only, the viscous fluid;
    /// all on the substrate only, the substrate.
    pub(super) fn simplest(self) -> Self {
        match self {
            PlanarMedium::Mixed { contacts, coefficients, pairwise } => {
                if contacts.iter().all(|c| *c == Contact::Fluid) {
                    PlanarMedium::Viscous(pairwise)
                } else if contacts.iter().all(|c| *c == Contact::Substrate) {
                    PlanarMedium::Friction { coefficients }
                } else {
                    PlanarMedium::Mixed { contacts, coefficients, pairwise }
                }
            }
            other => other,
        }
    }
}
