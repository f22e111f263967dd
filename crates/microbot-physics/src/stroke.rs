//! Harmonic strokes `L_k(t) = ℓ_k + d_k cos(ωt + φ_k)`: the prescribed gaits of swimming theory,
//! driven through the simulator and compared with the small-amplitude formula of
//! [`crate::viscoelastic::small_amplitude_velocity`].
//!
//! The simulator's actions are rates held for a step, so the stroke is followed by its chords:
//! the rates of step `[t_0, t_1]` are `(L(t_1) − L(t_0))/Δt`, landing every arm on the path at each
//! step's end. The chord path differs from the harmonic one by `O((ωΔt)²)`.

use crate::viscoelastic::small_amplitude_velocity;
use crate::{Chain, Medium, PhysicsError, RobotParams, Simulator};

/// A harmonic stroke of `N − 1` arms.
///
/// ```
/// use microbot_physics::{Medium, RobotParams, stroke::HarmonicStroke};
/// let ng = HarmonicStroke::new(vec![0.8; 2], vec![0.02; 2], vec![std::f64::consts::FRAC_PI_2, 0.0], 2.0).unwrap();
/// let params = RobotParams::default();
/// let measured = ng.mean_velocity(&params, Medium::Viscous, 200, 0, 1).unwrap();
/// let predicted = ng.predicted(&params.check().unwrap(), (1.0, 0.0)).unwrap();
/// assert!((measured / predicted - 1.0).abs() < 0.01);
/// let bad = HarmonicStroke::new(vec![0.8; 2], vec![0.02; 2], vec![0.0; 2], 0.0).unwrap_err();
/// assert!(bad.to_string().contains("`period`"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicStroke {
    ell: Vec<f64>,
    amplitudes: Vec<f64>,
    phases: Vec<f64>,
    period: f64,
}

impl HarmonicStroke {
    /// A stroke of mean arms `ell`, amplitudes and phases (one per arm) and `period > 0`.
    pub fn new(ell: Vec<f64>, amplitudes: Vec<f64>, phases: Vec<f64>, period: f64) -> Result<Self, PhysicsError> {
        let n = ell.len();
        for (what, v) in [("amplitudes", &amplitudes), ("phases", &phases)] {
            if v.len() != n {
                return Err(PhysicsError::LengthMismatch { what, expected: n + 1, got: v.len() + 1 });
            }
        }
        if !(period.is_finite() && period > 0.0) {
            return Err(PhysicsError::InvalidParam {
                field: crate::PhysicsParam::Period,
                reason: format!("a stroke's period must be finite and > 0, got {period}"),
            });
        }
        Ok(Self { ell, amplitudes, phases, period })
    }

    /// `ω = 2π / period`.
    pub fn omega(&self) -> f64 {
        std::f64::consts::TAU / self.period
    }

    /// The stroke's period.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Arm `k`'s length at time `t`.
    pub fn arm(&self, k: usize, t: f64) -> f64 {
        self.ell[k] + self.amplitudes[k] * (self.omega() * t + self.phases[k]).cos()
    }

    /// The small-amplitude mean velocity in a medium of complex viscosity `eta = (η', η'')` at
    /// the stroke's frequency.
    pub fn predicted(&self, params: &crate::RobotValidParams, eta: (f64, f64)) -> Result<f64, PhysicsError> {
        small_amplitude_velocity(params, &self.ell, &self.amplitudes, &self.phases, self.omega(), eta)
    }

    /// The simulated mean velocity of the centroid over `measure` periods after `warm` periods
    /// (for a medium's memory to forget the start), with `steps` steps per period (`params.dt`
    /// is replaced by `period / steps`).
    pub fn mean_velocity(
        &self,
        params: &RobotParams,
        medium: Medium,
        steps: usize,
        warm: usize,
        measure: usize,
    ) -> Result<f64, PhysicsError> {
        let dt = self.period / steps.max(1) as f64;
        let p = RobotParams { dt, ..*params }.check()?;
        let n = self.ell.len();
        let mut sim = Simulator::new(p, medium, n + 1)?;
        let start: Vec<f64> = (0..n).map(|k| self.arm(k, 0.0)).collect();
        let mut chain = Chain::from_arms(0.0, &start, &p)?;
        let mut rates = vec![0.0; n];
        let mut x = 0.0;
        for step in 0..steps * (warm + measure) {
            if step == steps * warm {
                x = 0.0;
            }
            let (t0, t1) = (step as f64 * dt, (step + 1) as f64 * dt);
            for (k, r) in rates.iter_mut().enumerate() {
                *r = (self.arm(k, t1) - self.arm(k, t0)) / dt;
            }
            x += sim.step(&mut chain, &rates)?.reward;
        }
        Ok(x / (measure.max(1) as f64 * self.period))
    }
}
