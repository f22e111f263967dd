//! The Jeffreys medium against its small-amplitude theory (docs/physics.md §9) and its limits.

use microbot_physics::stroke::HarmonicStroke;
use microbot_physics::viscoelastic::complex_viscosity;
use microbot_physics::{Chain, Medium, RobotParams, RobotValidParams, Simulator};
use std::f64::consts::{FRAC_PI_2, TAU};

/// A two-arm harmonic stroke at the default robot parameters.
#[derive(Clone, Copy)]
struct Stroke {
    ell: f64,
    d: [f64; 2],
    phi: [f64; 2],
    period: f64,
}

impl Stroke {
    fn harmonic(&self) -> HarmonicStroke {
        HarmonicStroke::new(vec![self.ell; 2], self.d.to_vec(), self.phi.to_vec(), self.period).unwrap()
    }
    fn omega(&self) -> f64 {
        TAU / self.period
    }
    fn predicted(&self, p: &RobotValidParams, eta: (f64, f64)) -> f64 {
        self.harmonic().predicted(p, eta).unwrap()
    }
    fn measured(&self, medium: Medium, steps: usize, warm: usize, measure: usize) -> f64 {
        self.harmonic().mean_velocity(&RobotParams::default(), medium, steps, warm, measure).unwrap()
    }
}

const BETA: f64 = 0.3;

fn mucus(lambda: f64) -> Medium {
    Medium::Viscoelastic { beta: BETA, relaxation_time: lambda, substeps: 8 }
}

/// The Najafi–Golestanian stroke (equal amplitudes, a quarter period apart) and a reciprocal one
/// (in phase, unequal amplitudes), at small amplitude `d/ℓ ≤ 3.75 %`, period 2, `ωλ = 1`.
const NG: Stroke = Stroke { ell: 0.8, d: [0.02, 0.02], phi: [FRAC_PI_2, 0.0], period: 2.0 };
const RECIPROCAL: Stroke = Stroke { ell: 0.8, d: [0.03, 0.01], phi: [0.0, 0.0], period: 2.0 };
const LAMBDA: f64 = 2.0 / TAU;

/// The time-stepped mean velocity matches the small-amplitude formula to 1 % — Newtonian and
/// viscoelastic, for the Najafi–Golestanian stroke and for the reciprocal one.
#[test]
fn the_mean_velocity_matches_the_small_amplitude_formula_to_one_percent() {
    let p = RobotValidParams::default();
    for s in [NG, RECIPROCAL] {
        let eta = complex_viscosity(BETA, LAMBDA, s.omega());
        let predicted = s.predicted(&p, eta);
        let measured = s.measured(mucus(LAMBDA), 200, 10, 4);
        assert!((measured / predicted - 1.0).abs() < 0.01, "viscoelastic: {measured:e} vs {predicted:e}");
    }
    let predicted = NG.predicted(&p, (1.0, 0.0));
    let measured = NG.measured(Medium::Viscous, 200, 0, 2);
    assert!((measured / predicted - 1.0).abs() < 0.01, "Newtonian: {measured:e} vs {predicted:e}");
}

/// Halving the step divides the change of the measured velocity by ≈ 4: the time stepping
/// converges at second order in Δt (ratios of successive differences between 3 and 5).
#[test]
fn the_velocity_converges_at_second_order_in_the_step() {
    let v: Vec<f64> = [25, 50, 100, 200].iter().map(|&n| NG.measured(mucus(LAMBDA), n, 10, 4)).collect();
    for w in v.windows(3) {
        let ratio = (w[1] - w[0]) / (w[2] - w[1]);
        assert!((3.0..5.0).contains(&ratio), "convergence ratio {ratio} from {v:?}");
    }
}

/// The formula's residual is the next order in the amplitude: halving the amplitudes divides
/// the relative mismatch by about 4.
#[test]
fn the_residual_is_of_higher_order_in_the_amplitude() {
    let p = RobotValidParams::default();
    let rel = |s: Stroke| {
        s.measured(mucus(LAMBDA), 400, 10, 4) / s.predicted(&p, complex_viscosity(BETA, LAMBDA, s.omega())) - 1.0
    };
    let big = Stroke { d: [0.06, 0.02], ..RECIPROCAL };
    let small = Stroke { d: [0.03, 0.01], ..RECIPROCAL };
    let ratio = rel(big) / rel(small);
    assert!((3.0..5.5).contains(&ratio), "residual ratio {ratio}");
}

/// The scallop theorem: a reciprocal stroke does not swim in the Newtonian fluid; in the
/// viscoelastic one it swims, towards +x when the first arm beats wider (the formula's sign),
/// with a speed ∝ d1² − d2²; equal amplitudes in phase do not swim.
#[test]
fn a_reciprocal_stroke_swims_only_with_elasticity_and_unequal_amplitudes() {
    let p = RobotValidParams::default();
    let newtonian = RECIPROCAL.measured(Medium::Viscous, 200, 0, 2);
    let elastic = RECIPROCAL.measured(mucus(LAMBDA), 200, 10, 4);
    assert!(newtonian.abs() < 1e-6 * elastic.abs(), "Newtonian {newtonian:e} vs elastic {elastic:e}");
    let predicted = RECIPROCAL.predicted(&p, complex_viscosity(BETA, LAMBDA, RECIPROCAL.omega()));
    assert!(predicted > 0.0 && elastic > 0.0, "sign: predicted {predicted:e}, measured {elastic:e}");
    let flipped = Stroke { d: [0.01, 0.03], ..RECIPROCAL }.measured(mucus(LAMBDA), 200, 10, 4);
    assert!((flipped / elastic + 1.0).abs() < 0.01, "mirror: {flipped:e} vs {elastic:e}");
    // d1² − d2² scaling: (0.03² − 0.01²) / (0.02² − 0.01²) = 8/3.
    let narrower = Stroke { d: [0.02, 0.01], ..RECIPROCAL }.measured(mucus(LAMBDA), 200, 10, 4);
    assert!((elastic / narrower / (8.0 / 3.0) - 1.0).abs() < 0.01, "scaling {}", elastic / narrower);
    let equal = Stroke { d: [0.02, 0.02], ..RECIPROCAL }.measured(mucus(LAMBDA), 200, 10, 4);
    assert!(equal.abs() < 1e-6 * elastic.abs(), "equal amplitudes in phase: {equal:e}");
}

/// The elastic term peaks at ωλ = 1: the reciprocal swimmer is fastest there, slower at De
/// a tenth and ten times that, as η'' = η_p ωλ/(1 + ω²λ²) says.
#[test]
fn the_reciprocal_speed_follows_the_loss_modulus() {
    let p = RobotValidParams::default();
    let at = |lambda: f64| RECIPROCAL.measured(mucus(lambda), 200, 40, 4);
    let (low, mid, high) = (at(LAMBDA / 10.0), at(LAMBDA), at(LAMBDA * 10.0));
    assert!(mid > low && mid > high, "{low:e} {mid:e} {high:e}");
    for (lambda, v) in [(LAMBDA / 10.0, low), (LAMBDA * 10.0, high)] {
        let predicted = RECIPROCAL.predicted(&p, complex_viscosity(BETA, lambda, RECIPROCAL.omega()));
        assert!((v / predicted - 1.0).abs() < 0.01, "λ = {lambda}: {v:e} vs {predicted:e}");
    }
}

/// Random actions from a few starting shapes, with 3 and 5 spheres.
fn rollout(medium: Medium, n: usize, steps: usize) -> Vec<(f64, Vec<f64>, Vec<f64>)> {
    let p = RobotValidParams::default();
    let mut sim = Simulator::new(p, medium, n).unwrap();
    let mut chain = Chain::from_arms(0.3, &vec![0.8; n - 1], &p).unwrap();
    (0..steps)
        .map(|k| {
            let a: Vec<f64> = (0..n - 1).map(|i| ((k * 7 + i * 13) as f64 * 0.61).sin()).collect();
            let r = sim.step(&mut chain, &a).unwrap();
            (r.reward, r.forces.to_vec(), chain.arms().to_vec())
        })
        .collect()
}

/// β = 1 or λ = 0 is the viscous medium bit for bit (rewards, forces, shapes).
#[test]
fn no_memory_is_the_viscous_medium_bit_for_bit() {
    for n in [3, 5] {
        let viscous = rollout(Medium::Viscous, n, 200);
        for m in [Medium::jeffreys(1.0, 2.0), Medium::jeffreys(0.2, 0.0)] {
            assert_eq!(rollout(m, n, 200), viscous);
        }
    }
}

/// λ → 0, β → 1, and a long stroke period approach the viscous medium.
#[test]
fn the_limits_approach_the_viscous_medium() {
    for n in [3, 5] {
        let viscous = rollout(Medium::Viscous, n, 300);
        let total = |r: &[(f64, Vec<f64>, Vec<f64>)]| r.iter().map(|s| s.0.abs()).sum::<f64>();
        for (m, tol) in [(Medium::jeffreys(0.2, 1e-6), 1e-4), (Medium::jeffreys(1.0 - 1e-6, 2.0), 1e-4)] {
            let r = rollout(m.clone(), n, 300);
            let diff: f64 = r.iter().zip(&viscous).map(|(a, b)| (a.0 - b.0).abs()).sum();
            assert!(diff < tol * total(&viscous), "{m:?}, {n} spheres: {diff:e}");
        }
    }
    // A stroke period 200 λ: De = 0.005, the Newtonian speed within 1 %.
    let slow = Stroke { period: 40.0, ..NG };
    let (ve, newton) = (slow.measured(mucus(0.2), 100, 2, 2), slow.measured(Medium::Viscous, 100, 0, 2));
    assert!((ve / newton - 1.0).abs() < 0.01, "{ve:e} vs {newton:e}");
}

/// The chain stays force-free in the viscoelastic medium, and its stress is reported.
#[test]
fn the_viscoelastic_chain_is_force_free() {
    for n in [3, 6] {
        for (reward, forces, _) in rollout(Medium::jeffreys(0.3, 0.5), n, 100) {
            let scale = forces.iter().map(|f| f.abs()).sum::<f64>().max(1e-300);
            assert!(forces.iter().sum::<f64>().abs() < 1e-9 * scale, "{forces:?}");
            assert!(reward.is_finite());
        }
    }
}
