//! The mixed step (module docs of [`crate::mixed`]): each sphere's contact, the exact
//! minimiser of the convex potential at each instant, Gauss–Legendre on pieces of constant
//! stick/slip regime.

use super::Simulator;
use crate::friction;
use crate::mixed;
use crate::{Contact, PhysicsError};
use rand::RngExt;
use rand_distr::StandardNormal;

#[derive(Debug)]
pub(super) struct MixedBuffers {
    fluid: Vec<usize>,
    sub: Vec<usize>,
    w_sub: Vec<f64>,
    c_sub: Vec<f64>,
    b_f: Vec<f64>,
    hyd: Vec<f64>,
    pub(super) w_all: Vec<f64>,
    piece_f: Vec<f64>,
    total_f: Vec<f64>,
    /// `A = 1ᵀ K_ff 1` at the last evaluation (for the noise's strength).
    last_a: f64,
    /// Step-averaged thermal force on the chain (0 without noise).
    noise_force: f64,
}

impl MixedBuffers {
    pub(super) fn with_capacity(n: usize) -> Self {
        Self {
            fluid: Vec::with_capacity(n),
            sub: Vec::with_capacity(n),
            w_sub: Vec::with_capacity(n),
            c_sub: Vec::with_capacity(n),
            b_f: Vec::with_capacity(n),
            hyd: vec![0.0; n],
            w_all: Vec::with_capacity(n),
            piece_f: vec![0.0; n],
            total_f: vec![0.0; n],
            last_a: 0.0,
            noise_force: 0.0,
        }
    }

    /// Index the fluid and substrate spheres of `contacts` (within the capacity: no allocation).
    pub(super) fn set(&mut self, contacts: &[Contact], coefficients: &[f64]) {
        let n = contacts.len();
        self.fluid.clear();
        self.fluid.extend((0..n).filter(|&i| contacts[i].in_fluid()));
        self.sub.clear();
        self.sub.extend((0..n).filter(|&i| contacts[i].on_substrate()));
        self.w_sub.clear();
        self.w_sub.extend(self.sub.iter().map(|&i| coefficients[i]));
        self.c_sub.clear();
        self.c_sub.resize(self.sub.len(), 0.0);
        self.b_f.clear();
        self.b_f.resize(self.fluid.len(), 0.0);
        self.w_all.clear();
        self.w_all.extend((0..n).map(|i| if contacts[i].on_substrate() { coefficients[i] } else { 0.0 }));
    }
}

/// Largest bisection depth of a mixed-medium step (pieces shorter than `Δt / 2^48` are
/// integrated by the midpoint rule; their contribution is below round-off).
const MAX_DEPTH: u32 = 48;

impl Simulator {
    /// Velocity of sphere 1 at time `t` of the step in the mixed medium, its regime, and (into
    /// `mix.hyd`) the hydrodynamic force of each sphere on the fluid.
    fn mixed_at(&mut self, arms: &[f64], t: f64) -> Result<(f64, usize), PhysicsError> {
        let r = self.params.radius();
        let mix = &mut self.mix;
        let m = mix.fluid.len();
        let (mut a, mut bq) = (0.0, 0.0);
        mix.hyd.iter_mut().for_each(|h| *h = 0.0);
        if m > 0 {
            // Positions at time t of all spheres, then gather the fluid ones.
            self.acc[0] = 0.0;
            for i in 1..self.n {
                self.acc[i] = self.acc[i - 1] + arms[i - 1] + self.rates[i - 1] * t;
            }
            for (k, &i) in mix.fluid.iter().enumerate() {
                self.pos[k] = self.acc[i];
                mix.b_f[k] = self.b[i];
            }
            self.oseen.resistance(&self.pos[..m], &mix.b_f, r, &mut self.y[..m], &mut self.z[..m])?;
            a = self.y[..m].iter().sum::<f64>();
            bq = self.z[..m].iter().sum::<f64>();
        }
        for (k, &i) in mix.sub.iter().enumerate() {
            mix.c_sub[k] = -self.b[i];
        }
        mix.last_a = a;
        // The step's thermal force F enters the force balance A v + B + Σ Fc sign(·) = F.
        let (v, regime) = mixed::minimise(a, bq - mix.noise_force, &mix.c_sub, &mix.w_sub, &mut self.order);
        for (k, &i) in mix.fluid.iter().enumerate() {
            mix.hyd[i] = v * self.y[k] + self.z[k];
        }
        Ok((v, regime))
    }

    /// Mixed medium: Gauss–Legendre on pieces of constant stick/slip regime. A piece whose
    /// endpoints and nodes share a regime is integrated directly; one with a single regime change
    /// has its switching instant located by bisection (to `Δt·2⁻⁴⁸`) and is integrated on both
    /// sides; anything else is halved.
    pub(super) fn mixed(&mut self, arms: &[f64]) -> Result<f64, PhysicsError> {
        let dt = self.params.dt();
        let nq = self.rule.fractions.len();
        // (t0, t1, depth, trusted): a trusted piece is known to have one regime.
        let mut stack = [(0.0f64, 0.0f64, 0u32, false); 2 * MAX_DEPTH as usize + 4];
        let mut top = 1;
        stack[0] = (0.0, dt, 0, false);
        let mut integral = 0.0;
        self.mix.noise_force = 0.0;
        if let Some(th) = &mut self.thermal {
            // Euler–Maruyama over the step: one step-averaged thermal force of variance
            // 2 k_BT (1ᵀ K_ff 1) / Δt from the fluid spheres at the step's start (module docs).
            let (z, kt): (f64, f64) = (th.rng.sample(StandardNormal), th.kt);
            self.mixed_at(arms, 0.0)?;
            self.mix.noise_force = (2.0 * kt * self.mix.last_a / dt).sqrt() * z;
        }
        self.mix.total_f.iter_mut().for_each(|f| *f = 0.0);
        while top > 0 {
            top -= 1;
            let (t0, t1, depth, trusted) = stack[top];
            let h = t1 - t0;
            let (r0, r1) = if trusted { (0, 0) } else { (self.mixed_at(arms, t0)?.1, self.mixed_at(arms, t1)?.1) };
            let mut same = r0 == r1;
            // Single change r0 → r1 between node `last0` and node `last0 + 1`?
            let (mut last0, mut monotone) = (None, true);
            let mut piece = 0.0;
            self.mix.piece_f.iter_mut().for_each(|f| *f = 0.0);
            for k in 0..nq {
                let t = t0 + self.rule.fractions[k] * h;
                let (v, rk) = self.mixed_at(arms, t)?;
                if !trusted {
                    same &= rk == r0;
                    if rk == r0 {
                        monotone &= last0 == Some(k.wrapping_sub(1)) || (k == 0 && last0.is_none());
                        last0 = Some(k);
                    } else {
                        monotone &= rk == r1;
                    }
                }
                let wk = self.rule.weights[k] * h;
                piece += wk * v;
                let mix = &mut self.mix;
                let hyd = &mix.hyd;
                friction::coulomb_forces(v, &self.b, &mix.w_all, &mut self.forces, |i| -hyd[i]);
                for i in 0..self.n {
                    mix.piece_f[i] += wk * (self.forces[i] - hyd[i]);
                }
            }
            if trusted || same || depth >= MAX_DEPTH {
                integral += piece;
                for i in 0..self.n {
                    self.mix.total_f[i] += self.mix.piece_f[i];
                }
            } else if monotone {
                // Locate the switch between the last r0 sample and the next (an r1 sample).
                let frac = |k: Option<usize>| k.map_or(0.0, |k| self.rule.fractions[k]);
                let mut lo = t0 + frac(last0) * h;
                let mut hi = match last0 {
                    Some(k) if k + 1 < nq => t0 + self.rule.fractions[k + 1] * h,
                    _ => t1,
                };
                for _ in 0..MAX_DEPTH {
                    let mid = 0.5 * (lo + hi);
                    if self.mixed_at(arms, mid)?.1 == r0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let ts = 0.5 * (lo + hi);
                stack[top] = (ts, t1, depth + 1, true);
                stack[top + 1] = (t0, ts, depth + 1, true);
                top += 2;
            } else {
                let mid = 0.5 * (t0 + t1);
                stack[top] = (mid, t1, depth + 1, false);
                stack[top + 1] = (t0, mid, depth + 1, false);
                top += 2;
            }
        }
        for i in 0..self.n {
            self.forces[i] = self.mix.total_f[i] / dt;
        }
        Ok(integral / dt)
    }
}
