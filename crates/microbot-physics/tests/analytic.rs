//! The viscous and frictional steps against closed-form results of locomotion theory.

use microbot_physics::{Chain, Medium, RobotParams, RobotValidParams, Simulator};

fn params(radius: f64, dt: f64) -> RobotValidParams {
    RobotParams { radius, dt, ..RobotParams::default() }.check().unwrap()
}

/// Net centroid displacement over one cycle of the harmonic stroke
/// `L_i = ℓ + u cos(ω t + φ_i)`, driven by piecewise-constant rates that follow it exactly at
/// the step ends (the rates are the chords of the harmonic path).
fn harmonic_cycle(radius: f64, ell: f64, u: f64, dphi: f64, steps: usize) -> f64 {
    let omega = 1.0;
    let period = 2.0 * std::f64::consts::PI / omega;
    let dt = period / steps as f64;
    let p = params(radius, dt);
    let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let arm = |i: usize, t: f64| ell + u * (omega * t + if i == 0 { dphi } else { 0.0 }).cos();
    let mut chain = Chain::from_arms(0.0, &[arm(0, 0.0), arm(1, 0.0)], &p).unwrap();
    let mut net = 0.0;
    for k in 0..steps {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let a: Vec<f64> = (0..2).map(|i| (arm(i, t1) - arm(i, t0)) / dt).collect();
        net += sim.step(&mut chain, &a).unwrap().reward;
    }
    net
}

/// Golestanian & Ajdari (2008): small harmonic strokes swim at
/// `V̄ = K u1 u2 ω sin(φ1 − φ2)`, `K = (R/6)[1/ℓ1² + 1/ℓ2² − 1/(ℓ1+ℓ2)²]`, to leading order in
/// `R/ℓ` and `u/ℓ`. The exact 1D Oseen chain must approach it as `R → 0` (with `u` small).
#[test]
fn golestanian_ajdari_velocity_is_the_small_radius_limit() {
    let (ell, u, dphi) = (0.8, 0.01, std::f64::consts::FRAC_PI_2);
    let mut errors = vec![];
    for &r in &[0.1, 0.03, 0.01, 0.003] {
        let k = r / 6.0 * (2.0 / (ell * ell) - 1.0 / (4.0 * ell * ell));
        let predicted = k * u * u * dphi.sin() * 2.0 * std::f64::consts::PI;
        let measured = harmonic_cycle(r, ell, u, dphi, 400);
        let ratio = measured / predicted;
        println!("R = {r}: measured {measured:e}, GA {predicted:e}, ratio {ratio:.5}");
        errors.push((ratio - 1.0).abs());
    }
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "ratio must converge monotonically: {errors:?}");
    assert!(errors[3] < 0.01, "within 1 % at R = 0.003: {errors:?}");
}

/// Net displacement of one square-gait cycle (contract L1, contract L2, extend L1, extend L2,
/// between 1 and 1 − ε at unit rate).
fn square_cycle(sim: &mut Simulator, eps: f64) -> f64 {
    let p = *sim.params();
    let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    let n = (eps / p.dt()).round() as usize;
    let mut net = 0.0;
    for a in [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]] {
        for _ in 0..n {
            net += sim.step(&mut chain, &a).unwrap().reward;
        }
    }
    assert_eq!(chain.arms(), &[1.0, 1.0]);
    net
}

/// The square gait's leading-order displacement, exact in ε (docs/physics.md, analytic checks):
/// `Δ = (R/3)[2ε²/(1−ε) − ln((2−ε)²/(4(1−ε)))]`, towards arm 2; the exact chain converges to it
/// as `R → 0`.
#[test]
fn square_gait_matches_leading_order_formula_as_radius_vanishes() {
    let eps: f64 = 0.4;
    let shape = 2.0 * eps * eps / (1.0 - eps) - ((2.0 - eps).powi(2) / (4.0 * (1.0 - eps))).ln();
    let mut errors = vec![];
    for &r in &[0.1, 0.03, 0.01, 0.003, 0.001] {
        let mut sim = Simulator::new(params(r, 0.1), Medium::Viscous, 3).unwrap();
        let measured = square_cycle(&mut sim, eps);
        let predicted = r / 3.0 * shape;
        let ratio = measured / predicted;
        println!("R = {r}: measured {measured:e}, formula {predicted:e}, ratio {ratio:.5}");
        assert!(measured > 0.0, "the square gait swims towards +x");
        errors.push((ratio - 1.0).abs());
    }
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "must converge monotonically: {errors:?}");
    assert!(errors[4] < 0.005, "{errors:?}");
    // At the paper's radius the exact value is about 10 % above the leading order (the next order in R/ℓ).
    assert!(errors[0] > 0.05 && errors[0] < 0.15, "{errors:?}");
}

/// On a dry substrate the four-stroke (Najafi–Golestanian square) gait gets nowhere: each
/// single-arm stroke moves the lone sphere against the two that stick, and the cycle undoes it.
#[test]
fn square_gait_gives_zero_net_displacement_on_friction() {
    let mut sim = Simulator::new(params(0.1, 0.1), Medium::uniform_friction(3), 3).unwrap();
    assert_eq!(square_cycle(&mut sim, 0.4).abs(), 0.0);
}

/// The contraction wave (contract L1; extend L1 while contracting L2; extend L2) moves each
/// sphere by ε per cycle: 0.4 per 12 steps, the friction speed bound max|a|/3 for N = 3.
#[test]
fn contraction_wave_crawls_at_the_speed_bound() {
    let p = RobotValidParams::default();
    let mut sim = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
    let mut chain = Chain::from_arms(0.0, &[1.0, 1.0], &p).unwrap();
    for cycle in 1..=5 {
        for (a, n) in [([-1.0, 0.0], 4), ([1.0, -1.0], 4), ([0.0, 1.0], 4)] {
            for _ in 0..n {
                let r = sim.step(&mut chain, &a).unwrap().reward;
                approx::assert_abs_diff_eq!(r, 0.1 / 3.0, epsilon = 1e-15);
            }
        }
        approx::assert_abs_diff_eq!(chain.centroid() - 1.0 - 0.4 * cycle as f64, 0.0, epsilon = 1e-12);
    }
}
