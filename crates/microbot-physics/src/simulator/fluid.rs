//! The fluid step with memory or a straining flow (module docs of [`crate::viscoelastic`] and
//! [`crate::flow`]): the Newtonian part by Gauss–Legendre with the growth factor `e^{E(Δt−t)}`,
//! then the polymer stresses by exponential-midpoint pieces.

use super::Simulator;
use crate::error::PhysicsParam;
use crate::flow::FlowState;
use crate::oseen;
use crate::{Chain, Flow, PhysicsError};

/// Scratch of the fluid step (sized once).
#[derive(Debug)]
pub(crate) struct FluidBuffers {
    /// Columns `1, b, σ, X` and, after [`Simulator::apply_k`], `K` times each.
    cols: Vec<f64>,
    /// Sphere offsets `X_i = x_i − x_1` at the current instant.
    offsets: Vec<f64>,
    /// The stresses being stepped; copied onto the chain when the step succeeds.
    pub(crate) sigma: Vec<f64>,
    force: Vec<f64>,
    /// The step's displacement of sphere 1.
    pub(crate) dx1: f64,
}

impl FluidBuffers {
    pub(crate) fn new(n: usize) -> Self {
        Self { cols: vec![0.0; 4 * n], offsets: vec![0.0; n], sigma: vec![0.0; n], force: vec![0.0; n], dx1: 0.0 }
    }
}

impl Simulator {
    /// The same simulator with a background `flow` along the axis ([`crate::flow`]); only a
    /// fluid medium (viscous or viscoelastic) takes one.
    ///
    /// ```
    /// use microbot_physics::{Chain, Flow, Medium, RobotValidParams, Simulator};
    /// let p = RobotValidParams::default();
    /// let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap().with_flow(Flow::Constant { speed: 0.5 }).unwrap();
    /// let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    /// let rep = sim.step(&mut chain, &[0.0, 0.0]).unwrap(); // a rigid chain drifts with the flow
    /// assert!((rep.reward - 0.05).abs() < 1e-15 && (rep.advection - 0.05).abs() < 1e-15);
    /// let on_ground = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap().with_flow(Flow::Constant { speed: 0.5 });
    /// assert!(on_ground.unwrap_err().to_string().contains("fluid"));
    /// ```
    pub fn with_flow(mut self, flow: Flow) -> Result<Self, PhysicsError> {
        if !self.medium.is_fluid() {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Flow,
                reason: format!("a flow needs a fluid medium (viscous or viscoelastic), not `{}`", self.medium.name()),
            });
        }
        flow.validate(&self.params)?;
        self.flow = Some(FlowState::new(flow));
        Ok(self)
    }

    /// The background flow, if any.
    pub fn flow(&self) -> Option<&Flow> {
        self.flow.as_ref().map(|f| &f.flow)
    }

    /// The flow's speed at time `t` at `x = 0`, and its strain rate (`(0, 0)` without a flow):
    /// `u(x, t) = speed + strain_rate · x`.
    pub fn flow_at(&mut self, t: f64) -> (f64, f64) {
        self.flow.as_mut().map_or((0.0, 0.0), |f| (f.speed_at(t), f.strain_rate()))
    }

    /// Offsets at time `t` of the step into `fl.offsets`, and columns `1, b, σ, X` times `K`
    /// (the first `nc` of them).
    fn apply_k(&mut self, arms: &[f64], t: f64, nc: usize) -> Result<(), PhysicsError> {
        let n = self.n;
        let fl = &mut self.fl;
        fl.offsets[0] = 0.0;
        for i in 1..n {
            fl.offsets[i] = fl.offsets[i - 1] + arms[i - 1] + self.rates[i - 1] * t;
        }
        for i in 0..n {
            fl.cols[i] = 1.0;
            fl.cols[n + i] = self.b[i];
            fl.cols[2 * n + i] = fl.sigma[i];
            fl.cols[3 * n + i] = fl.offsets[i];
        }
        if n == 3 {
            let k = oseen::resistance3_matrix(fl.offsets[1], fl.offsets[2] - fl.offsets[1], self.params.radius());
            for c in 0..nc {
                let v = [fl.cols[3 * c], fl.cols[3 * c + 1], fl.cols[3 * c + 2]];
                for (i, row) in k.iter().enumerate() {
                    fl.cols[3 * c + i] = row[0] * v[0] + row[1] * v[1] + row[2] * v[2];
                }
            }
            Ok(())
        } else {
            self.oseen.apply_resistance(&fl.offsets, self.params.radius(), &mut fl.cols[..nc * n])
        }
    }

    /// One fluid step of `chain`: writes the displacement of sphere 1 into `fl.dx1`, the new
    /// stresses into `fl.sigma` and the forces; returns the displacement.
    pub(super) fn fluid(&mut self, chain: &Chain) -> Result<f64, PhysicsError> {
        let (n, dt) = (self.n, self.params.dt());
        let e = self.flow.as_ref().map_or(0.0, |f| f.strain_rate());
        let arms = chain.arms();
        self.fl.sigma.iter_mut().for_each(|s| *s = 0.0);
        if self.jeffreys.is_some() {
            self.fl.sigma[..chain.stress().len()].copy_from_slice(chain.stress());
        }
        // Newtonian part: ẋ_1 = E x_1 + v_N + E pᵀX, integrated with the growth factor.
        let mut newton = 0.0;
        if e == 0.0 {
            // No strain: the viscous step's own rule (its forces are replaced below).
            newton = dt * if n == 3 { self.viscous3(arms) } else { self.viscous(arms)? };
        } else {
            let mut mob = 0.0;
            self.acc.iter_mut().for_each(|f| *f = 0.0);
            for q in 0..self.rule.fractions.len() {
                let (s, w) = (self.rule.fractions[q], self.rule.weights[q]);
                let t = s * dt;
                self.apply_k(arms, t, 4)?;
                let c = &self.fl.cols;
                let (y, z, kx) = (&c[..n], &c[n..2 * n], &c[3 * n..]);
                let sy: f64 = y.iter().sum();
                let v_n = -z.iter().sum::<f64>() / sy;
                let px = y.iter().zip(&self.fl.offsets).map(|(a, b)| a * b).sum::<f64>() / sy;
                newton += w * dt * (e * (dt - t)).exp() * (v_n + e * px);
                mob += w / sy;
                for i in 0..n {
                    self.acc[i] += w * (v_n * y[i] + z[i] + e * (px * y[i] - kx[i]));
                }
            }
            self.mobility = mob;
            for i in 0..n {
                self.forces[i] = -self.acc[i];
            }
        }
        let x1 = chain.x1();
        let mut dx1 = (e * dt).exp_m1() * x1 + newton;
        if let Some(j) = self.jeffreys {
            let h = dt / j.substeps as f64;
            self.fl.force.iter_mut().for_each(|f| *f = 0.0);
            let nc = if e == 0.0 { 3 } else { 4 };
            for m in 0..j.substeps {
                let t = (m as f64 + 0.5) * h;
                self.apply_k(arms, t, nc)?;
                let fl = &mut self.fl;
                let c = &fl.cols;
                let (y, z, ks, kx) = (&c[..n], &c[n..2 * n], &c[2 * n..3 * n], &c[3 * n..4 * n]);
                let sy: f64 = y.iter().sum();
                let v_n = -z.iter().sum::<f64>() / sy;
                let px = if e == 0.0 { 0.0 } else { y.iter().zip(&fl.offsets).map(|(a, b)| a * b).sum::<f64>() / sy };
                let s0 = y.iter().zip(&fl.sigma).map(|(a, b)| a * b).sum::<f64>() / sy;
                let s1 = j.decay_s * s0;
                let s_mid = 0.5 * (s0 + s1);
                let (e1, g) = (j.decay_perp, (1.0 - j.decay_perp) * j.eta_p);
                for i in 0..n {
                    // K ẋ_N, then K σ at the piece's end, then the force on the fluid.
                    let kxn = v_n * y[i] + z[i] + if e == 0.0 { 0.0 } else { e * (px * y[i] - kx[i]) };
                    let ks_end = e1 * (ks[i] - s0 * y[i]) + g * kxn + s1 * y[i];
                    fl.force[i] += (j.eta_s * kxn - s_mid * y[i] + 0.5 * (ks[i] + ks_end)) / j.substeps as f64;
                    let xn = v_n + self.b[i] + e * (px - fl.offsets[i]);
                    fl.sigma[i] = e1 * (fl.sigma[i] - s0) + g * xn + s1;
                }
                let growth = if e == 0.0 { 1.0 } else { (e * (dt - t)).exp() };
                dx1 -= growth * j.integral_s * s0 / j.eta_s;
            }
            for i in 0..n {
                self.forces[i] = -self.fl.force[i];
            }
        }
        if !(x1 + dx1).is_finite() {
            return Err(PhysicsError::PositionOverflow);
        }
        self.fl.dx1 = dx1;
        Ok(dx1)
    }
}
