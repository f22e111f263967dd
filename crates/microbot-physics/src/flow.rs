//! Background flows along the chain's axis.
//!
//! The spheres are point forces without Faxén corrections: a sphere moves with the flow at its
//! centre plus what the forces on the fluid give it,
//!
//! ```text
//!     ẋ_i = u(x_i, t) + Σ_j G_ij F_j,      Σ_j F_j = 0.
//! ```
//!
//! With `y = K 1`, `p = y / 1ᵀy` (so `pᵀ1 = 1`) the force balance gives sphere 1's velocity
//! `v = v_N + pᵀu`: the flow enters through its *resistance-weighted mean* over the spheres
//! (docs/physics.md §10 derives it).
//!
//! * **Uniform** `u = U(t)`: `pᵀu = U`, so the flow adds exactly `∫U dt` to every sphere's
//!   displacement, whatever the medium's memory ([`Flow::Constant`], [`Flow::Oscillatory`],
//!   [`Flow::Telegraph`]). An oscillatory flow of zero mean gives no net drift.
//! * **Extensional** `u = E x` ([`Flow::Extensional`]): `pᵀu = E x_h` with `x_h = pᵀx` the
//!   chain's *hydrodynamic centre*, so the centroid obeys
//!   `ẋ_c = E x_c + V_swim + E (x_h − x_c)`. For a mirror-symmetric chain `x_h = x_c` and
//!   `ẋ_c = E x_c + V_swim` — the law of a swimmer carried by a straining flow. The step
//!   integrates `ẋ_1 = E x_1 + g(t)` exactly in the growth factor, `x_1(Δt) = e^{EΔt} x_1 +
//!   ∫ e^{E(Δt−t)} g dt`, the integral by the step's Gauss–Legendre rule.
//!
//! The reward stays the centroid's displacement over the ground; [`crate::StepReport::advection`]
//! is what the flow at the centroid carried it, `∫ u(x_c(t)) dt` (exact for uniform flows, the
//! trapezoid for the extensional one), so `reward − advection` is the displacement relative to
//! the flow.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::error::PhysicsParam;
use crate::{PhysicsError, RobotValidParams};

/// A background flow along the axis (serde, tagged by `kind`; scaled units: speeds in `V_c`,
/// times in `L / V_c`).
///
/// ```
/// use microbot_physics::Flow;
/// let f: Flow = toml::from_str("kind = \"oscillatory\"\namplitude = 0.05\nperiod = 4.0").unwrap();
/// assert_eq!(f, Flow::Oscillatory { mean: 0.0, amplitude: 0.05, period: 4.0, phase: 0.0 });
/// assert!(!f.is_extensional());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Flow {
    /// `U(t) = speed`.
    Constant {
        /// The flow speed (signed: positive towards `+x`).
        speed: f64,
    },
    /// `U(t) = mean + amplitude · sin(2π t / period + phase)`.
    Oscillatory {
        /// The mean speed (default 0).
        #[serde(default)]
        mean: f64,
        /// The amplitude.
        amplitude: f64,
        /// The period, `> 0`.
        period: f64,
        /// The phase at `t = 0`, radians (default 0).
        #[serde(default)]
        phase: f64,
    },
    /// `U(t) = ± speed`, `+speed` at `t ≤ 0`, flipping at the events of a Poisson process of
    /// `rate` per unit time drawn from a stream seeded by `seed` (a random telegraph process:
    /// mean 0, correlation `speed² e^{−2 rate |τ|}`).
    Telegraph {
        /// The magnitude of the speed.
        speed: f64,
        /// Flips per unit time, `≥ 0` and at most 100 per step.
        rate: f64,
        /// Seed of the flips.
        seed: u64,
    },
    /// `u(x) = strain_rate · x`: an extensional (straining) flow about `x = 0`.
    Extensional {
        /// `E`, per unit time; `|E| Δt ≤ 1`.
        strain_rate: f64,
    },
}

impl Flow {
    /// Short name: `constant`, `oscillatory`, `telegraph` or `extensional`.
    pub fn name(&self) -> &'static str {
        match self {
            Flow::Constant { .. } => "constant",
            Flow::Oscillatory { .. } => "oscillatory",
            Flow::Telegraph { .. } => "telegraph",
            Flow::Extensional { .. } => "extensional",
        }
    }

    /// Whether the flow varies in space (`u = E x`) rather than being uniform.
    pub fn is_extensional(&self) -> bool {
        matches!(self, Flow::Extensional { .. })
    }

    /// Check the flow for steps of `params` (the simulator does, in [`crate::Simulator::with_flow`]).
    pub(crate) fn validate(&self, params: &RobotValidParams) -> Result<(), PhysicsError> {
        let bad = |reason: String| Err(PhysicsError::InvalidParam { field: PhysicsParam::Flow, reason });
        let finite = |name: &str, v: f64| -> Result<(), PhysicsError> {
            if v.is_finite() { Ok(()) } else { bad(format!("{} `{name}` must be finite, got {v}", self.name())) }
        };
        match *self {
            Flow::Constant { speed } => finite("speed", speed),
            Flow::Oscillatory { mean, amplitude, period, phase } => {
                finite("mean", mean)?;
                finite("amplitude", amplitude)?;
                finite("phase", phase)?;
                if !(period.is_finite() && period > 0.0) {
                    return bad(format!("oscillatory `period` must be finite and > 0, got {period}"));
                }
                Ok(())
            }
            Flow::Telegraph { speed, rate, .. } => {
                finite("speed", speed)?;
                if !(rate.is_finite() && rate >= 0.0 && rate * params.dt() <= 100.0) {
                    return bad(format!(
                        "telegraph `rate` must be ≥ 0 and at most 100 flips per step ({} per unit time), got {rate}",
                        100.0 / params.dt()
                    ));
                }
                Ok(())
            }
            Flow::Extensional { strain_rate } => {
                if !(strain_rate.is_finite() && strain_rate.abs() * params.dt() <= 1.0) {
                    return bad(format!("extensional `strain_rate` must be finite with |E| Δt ≤ 1, got {strain_rate}"));
                }
                Ok(())
            }
        }
    }
}

/// A flow in use: its law and, for the telegraph process, the flips drawn so far (a pure
/// function of the seed and of `t`, whatever order the steps ask for them in).
#[derive(Debug, Clone)]
pub(crate) struct FlowState {
    pub(crate) flow: Flow,
    /// Telegraph: flip instants drawn so far, increasing.
    flips: Vec<f64>,
    rng: Pcg64,
}

impl FlowState {
    pub(crate) fn new(flow: Flow) -> Self {
        let seed = if let Flow::Telegraph { seed, .. } = flow { seed } else { 0 };
        Self { flow, flips: Vec::new(), rng: Pcg64::seed_from_u64(seed) }
    }

    /// The strain rate `E` (0 for a uniform flow).
    pub(crate) fn strain_rate(&self) -> f64 {
        if let Flow::Extensional { strain_rate } = self.flow { strain_rate } else { 0.0 }
    }

    /// Draw telegraph flips until past `t`.
    fn extend_to(&mut self, rate: f64, t: f64) {
        let mut last = self.flips.last().copied().unwrap_or(0.0);
        while last <= t {
            let u: f64 = self.rng.random();
            last += -(1.0 - u).ln() / rate;
            self.flips.push(last);
        }
    }

    /// `∫_{t0}^{t1} U dt` of a uniform flow (0 for the extensional one).
    pub(crate) fn uniform_integral(&mut self, t0: f64, t1: f64) -> f64 {
        match self.flow {
            Flow::Constant { speed } => speed * (t1 - t0),
            Flow::Oscillatory { mean, amplitude, period, phase } => {
                let w = std::f64::consts::TAU / period;
                mean * (t1 - t0) - amplitude / w * ((w * t1 + phase).cos() - (w * t0 + phase).cos())
            }
            Flow::Telegraph { speed, rate, .. } => {
                if rate == 0.0 || t1 <= 0.0 {
                    return speed * (t1 - t0);
                }
                self.extend_to(rate, t1);
                // Flips in (max(t0, 0), t1]: the sign before the first is (−1)^(flips ≤ t0).
                let a = t0.max(0.0);
                let k = self.flips.partition_point(|&f| f <= a);
                let mut sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let mut total = speed * (a - t0); // t < 0: +speed
                let mut from = a;
                for &f in self.flips[k..].iter().take_while(|&&f| f < t1) {
                    total += sign * speed * (f - from);
                    sign = -sign;
                    from = f;
                }
                total + sign * speed * (t1 - from)
            }
            Flow::Extensional { .. } => 0.0,
        }
    }

    /// `U(t)` of a uniform flow, the speed at `x = 0` of the extensional one (for pictures).
    pub(crate) fn speed_at(&mut self, t: f64) -> f64 {
        match self.flow {
            Flow::Telegraph { speed, rate, .. } => {
                if rate == 0.0 || t <= 0.0 {
                    return speed;
                }
                self.extend_to(rate, t);
                let k = self.flips.partition_point(|&f| f <= t);
                if k % 2 == 0 { speed } else { -speed }
            }
            Flow::Constant { speed } => speed,
            Flow::Oscillatory { mean, amplitude, period, phase } => {
                mean + amplitude * (std::f64::consts::TAU * t / period + phase).sin()
            }
            Flow::Extensional { .. } => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// The oscillatory flow's integral over a period is its mean times the period.
    #[test]
    fn an_oscillatory_flow_of_zero_mean_carries_nothing_over_a_period() {
        let mut f = FlowState::new(Flow::Oscillatory { mean: 0.0, amplitude: 0.3, period: 2.5, phase: 0.4 });
        assert_abs_diff_eq!(f.uniform_integral(1.0, 3.5), 0.0, epsilon = 1e-14);
        let mut g = FlowState::new(Flow::Oscillatory { mean: 0.1, amplitude: 0.3, period: 2.5, phase: 0.4 });
        assert_abs_diff_eq!(g.uniform_integral(1.0, 3.5), 0.25, epsilon = 1e-14);
    }

    /// The telegraph integral over [t0, t1] is additive, is the same whichever order the
    /// intervals are asked in, and matches the speed integrated on a fine grid.
    #[test]
    fn telegraph_integrals_are_additive_and_order_free() {
        let flow = Flow::Telegraph { speed: 0.2, rate: 0.7, seed: 3 };
        let mut a = FlowState::new(flow.clone());
        let forward: Vec<f64> = (0..200).map(|k| a.uniform_integral(k as f64 * 0.1, (k + 1) as f64 * 0.1)).collect();
        let mut b = FlowState::new(flow.clone());
        let whole = b.uniform_integral(0.0, 20.0);
        assert_abs_diff_eq!(forward.iter().sum::<f64>(), whole, epsilon = 1e-12);
        let mut c = FlowState::new(flow);
        assert_eq!(c.uniform_integral(199.0 * 0.1, 200.0 * 0.1), forward[199]);
        assert_eq!(c.uniform_integral(0.0, 0.1), forward[0]);
        let fine: f64 = (0..200_000).map(|k| c.speed_at((k as f64 + 0.5) * 1e-4) * 1e-4).sum();
        assert_abs_diff_eq!(fine, whole, epsilon = 1e-4);
        assert!(a.flips.len() > 5, "flips at rate 0.7 over 20 time units");
    }

    /// Hostile flows are refused by name.
    #[test]
    fn bad_flows_are_refused() {
        let p = RobotValidParams::default();
        for f in [
            Flow::Constant { speed: f64::NAN },
            Flow::Oscillatory { mean: 0.0, amplitude: 1.0, period: 0.0, phase: 0.0 },
            Flow::Telegraph { speed: 1.0, rate: -1.0, seed: 0 },
            Flow::Telegraph { speed: 1.0, rate: 1e9, seed: 0 },
            Flow::Extensional { strain_rate: 50.0 },
        ] {
            let e = f.validate(&p).unwrap_err();
            assert!(e.to_string().contains("flow"), "{e}");
        }
    }
}
