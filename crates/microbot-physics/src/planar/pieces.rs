//! The crawl of a step on a substrate or in a mixed medium, and the smooth pieces it is cut
//! into: the motion is smooth in `t` while the set of sticking spheres stays the same
//! ([`super`], *On a dry substrate*).

use super::linkage::body_shape;
use super::{Linkage, PlanarMedium, PlanarSwimmer, friction};
use crate::PhysicsError;

impl PlanarSwimmer {
    /// The crawl of the shape held in `s` and `sdot`, on a substrate or in a mixed medium.
    pub(super) fn crawl(&mut self) -> Result<friction::Crawl, PhysicsError> {
        match &self.stepping {
            PlanarMedium::Friction { coefficients } => Ok(friction::crawl(&self.s, &self.sdot, coefficients)),
            PlanarMedium::Mixed { contacts, coefficients, pairwise } => {
                let (mut s, mut sdot, mut c) = (vec![], vec![], vec![0.0; self.n]);
                for (i, contact) in contacts.iter().enumerate() {
                    if contact.in_fluid() {
                        s.push(self.s[i]);
                        sdot.push(self.sdot[i]);
                    }
                    if contact.on_substrate() {
                        c[i] = coefficients[i];
                    }
                }
                self.wet.load(0, &s, &sdot);
                self.wet.pad(1);
                let fluid =
                    self.wet.viscous(self.params.radius(), *pairwise, 0).ok_or(PhysicsError::MobilityNotPositive)?;
                Ok(friction::crawl_mixed(&self.s, &self.sdot, &c, Some(&fluid)))
            }
            PlanarMedium::Viscous(_) | PlanarMedium::Interface { .. } => {
                unreachable!("a fluid's motion is the batch solve's; an interface steps as a mixture")
            }
        }
    }

    /// The spheres that stick at time `t` of the step (on a substrate or in a mixed medium).
    fn stuck_at(&mut self, linkage: &Linkage, t: f64) -> Result<Vec<usize>, PhysicsError> {
        self.shape_at(linkage, t);
        body_shape(&self.lengths, &self.joints, &self.length_rates, &self.joint_rates, &mut self.s, &mut self.sdot);
        Ok(self.crawl()?.stuck)
    }

    /// Pushes onto `breaks` the times `0 < t_1 < … < dt` at which the set of sticking spheres
    /// changes in the step: found on a grid of 8 pieces, then bisected to 1e-9 of the step (a change
    /// between two grid points that changes back before the next is not seen).
    pub(super) fn stick_slip_breaks(
        &mut self,
        linkage: &Linkage,
        dt: f64,
        breaks: &mut Vec<f64>,
    ) -> Result<(), PhysicsError> {
        const GRID: usize = 8;
        let mut prev = self.stuck_at(linkage, 0.0)?;
        for g in 1..=GRID {
            let t = dt * g as f64 / GRID as f64;
            let here = self.stuck_at(linkage, t)?;
            if here != prev {
                // The motion is continuous across the change and only its rate jumps, so a
                // piece that overruns the change by `δ` integrates with an error `O(δ²)`: `δ`
                // of 1e-9 `Δt` is below round-off.
                let (mut lo, mut hi) = (dt * (g - 1) as f64 / GRID as f64, t);
                while hi - lo > 1e-9 * dt {
                    let mid = 0.5 * (lo + hi);
                    if self.stuck_at(linkage, mid)? == prev { lo = mid } else { hi = mid }
                }
                breaks.push(0.5 * (lo + hi));
                prev = here;
            }
        }
        Ok(())
    }
}
