//! Brownian noise in the viscous medium (`Simulator::with_thermal_noise`): the statistical facts
//! of overdamped Langevin dynamics that the step must reproduce.

use microbot_physics::oseen::{OseenSolver, resistance3};
use microbot_physics::{Chain, Medium, PhysicsError, RobotValidParams, Simulator};

/// A deterministic, non-reciprocal gait (rates in [−1, 1]) for `arms` arms.
fn gait(step: usize, arms: usize) -> Vec<f64> {
    (0..arms).map(|i| ((step as f64 * 0.7 + i as f64 * 1.9).sin() * 1.3).clamp(-1.0, 1.0)).collect()
}

/// `k_BT = 0` is no noise: every reward and position is bit for bit the deterministic step's.
#[test]
fn zero_noise_is_the_deterministic_step_bit_for_bit() {
    let p = RobotValidParams::default();
    for n in [3, 5] {
        let mut plain = Simulator::new(p, Medium::Viscous, n).unwrap();
        let mut quiet = Simulator::new(p, Medium::Viscous, n).unwrap().with_thermal_noise(0.0, 9).unwrap();
        assert_eq!(quiet.kt(), 0.0);
        let arms = vec![0.8; n - 1];
        let (mut a, mut b) = (Chain::from_arms(0.3, &arms, &p).unwrap(), Chain::from_arms(0.3, &arms, &p).unwrap());
        for k in 0..300 {
            let act = gait(k, n - 1);
            let ra = plain.step(&mut a, &act).unwrap().reward;
            let rb = quiet.step(&mut b, &act).unwrap().reward;
            assert_eq!(ra.to_bits(), rb.to_bits());
        }
        assert_eq!(a.x1().to_bits(), b.x1().to_bits());
        assert_eq!(a.arms(), b.arms());
    }
}

/// The noise is additive: with noise the arms follow the same path, and the reward differs from
/// the deterministic one only by the translation's random increment.
#[test]
fn noise_moves_the_chain_as_a_whole_and_leaves_the_arms_alone() {
    let p = RobotValidParams::default();
    let mut plain = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let mut noisy = Simulator::new(p, Medium::Viscous, 3).unwrap().with_thermal_noise(0.05, 1).unwrap();
    let (mut a, mut b) =
        (Chain::from_arms(0.0, &[1.0, 0.7], &p).unwrap(), Chain::from_arms(0.0, &[1.0, 0.7], &p).unwrap());
    let mut noise_sum = 0.0;
    for k in 0..200 {
        let act = gait(k, 2);
        let ra = plain.step(&mut a, &act).unwrap().reward;
        let rb = noisy.step(&mut b, &act).unwrap().reward;
        noise_sum += rb - ra;
        assert_eq!(a.arms(), b.arms());
    }
    approx::assert_abs_diff_eq!(b.centroid() - a.centroid(), noise_sum, epsilon = 1e-9);
    assert!(noise_sum.abs() > 1e-3, "the noise moved the chain: {noise_sum}");
}

/// Mean-square displacement of a rigid chain (all rates zero) against `2 D t` with the
/// Stokes–Einstein diffusivity `D = k_BT / (1ᵀK1)`, at lags of 1, 10 and 100 steps, for 3 spheres
/// (closed form) and 5 spheres (faer): each estimate within 5 standard errors (the relative
/// standard error of a mean of `m` squared Gaussians is √(2/m)), and no drift.
#[test]
fn the_mean_square_displacement_of_a_rigid_chain_grows_as_2_d_t() {
    let p = RobotValidParams::default();
    let kt = 0.02;
    for n in [3, 5] {
        let arms: Vec<f64> = (0..n - 1).map(|i| 0.7 + 0.1 * (i % 3) as f64).collect();
        let mut pos = vec![0.0; n];
        for i in 1..n {
            pos[i] = pos[i - 1] + arms[i - 1];
        }
        let (mut y, mut z) = (vec![0.0; n], vec![0.0; n]);
        if n == 3 {
            y.copy_from_slice(&resistance3(arms[0], arms[1], [0.0; 3], p.radius()).0);
        } else {
            OseenSolver::new(n).resistance(&pos, &vec![0.0; n], p.radius(), &mut y, &mut z).unwrap();
        }
        let d = kt / y.iter().sum::<f64>();
        let mut sim = Simulator::new(p, Medium::Viscous, n).unwrap().with_thermal_noise(kt, 42).unwrap();
        let mut chain = Chain::from_arms(0.0, &arms, &p).unwrap();
        let rest = vec![0.0; n - 1];
        let steps = 20_000;
        let x: Vec<f64> = (0..steps).map(|_| sim.step(&mut chain, &rest).unwrap().reward).collect();
        for lag in [1usize, 10, 100] {
            let windows: Vec<f64> = x.chunks_exact(lag).map(|w| w.iter().sum::<f64>()).collect();
            let m = windows.len() as f64;
            let msd = windows.iter().map(|s| s * s).sum::<f64>() / m;
            let expected = 2.0 * d * lag as f64 * p.dt();
            let ratio = msd / expected;
            assert!((ratio - 1.0).abs() < 5.0 * (2.0 / m).sqrt(), "n = {n}, lag {lag}: MSD / 2Dt = {ratio}");
            let mean = windows.iter().sum::<f64>() / m;
            assert!(mean.abs() < 5.0 * (expected / m).sqrt(), "n = {n}, lag {lag}: drift {mean}");
        }
    }
}

/// The same seed gives the same noise, another seed another.
#[test]
fn the_noise_is_seeded() {
    let p = RobotValidParams::default();
    let run = |seed| {
        let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap().with_thermal_noise(0.01, seed).unwrap();
        let mut c = Chain::from_arms(0.0, &[0.9, 0.8], &p).unwrap();
        (0..50).map(|k| sim.step(&mut c, &gait(k, 2)).unwrap().reward.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}

/// Invalid strengths are errors naming `kt`.
#[test]
fn noise_is_validated() {
    let p = RobotValidParams::default();
    let viscous = || Simulator::new(p, Medium::Viscous, 3).unwrap();
    for kt in [-1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            viscous().with_thermal_noise(kt, 0),
            Err(PhysicsError::InvalidParam { field: microbot_physics::PhysicsParam::Kt, .. })
        ));
    }
}

/// The dry Coulomb contact is athermal (docs/physics.md §6): a chain wholly on the substrate
/// moves exactly as without noise.
#[test]
fn a_chain_on_the_dry_substrate_feels_no_thermal_noise() {
    let p = RobotValidParams::default();
    let medium = Medium::Friction { coefficients: vec![1.0, 2.0, 1.5] };
    let mut plain = Simulator::new(p, medium.clone(), 3).unwrap();
    let mut noisy = Simulator::new(p, medium, 3).unwrap().with_thermal_noise(1.0, 5).unwrap();
    let (mut a, mut b) =
        (Chain::from_arms(0.0, &[0.9, 0.7], &p).unwrap(), Chain::from_arms(0.0, &[0.9, 0.7], &p).unwrap());
    for k in 0..200 {
        let act = gait(k, 2);
        let (ra, rb) = (plain.step(&mut a, &act).unwrap().reward, noisy.step(&mut b, &act).unwrap().reward);
        assert_eq!(ra.to_bits(), rb.to_bits());
    }
}

/// In a mixed medium the thermal forces of the fluid spheres enter the force balance as one
/// step-averaged force of variance `2 k_BT (1ᵀK_ff1)/Δt`. With every sphere in the fluid and the
/// arms at rest, the chain diffuses with the Stokes–Einstein `D = k_BT/(1ᵀK1)`: the MSD at lag 1
/// and 10 steps is `2 D t` within 5 standard errors. With a sphere on the substrate, thermal
/// forces below its friction threshold cannot move the chain (it sticks), and zero noise is the
/// deterministic mixed step bit for bit.
#[test]
fn mixed_media_noise_is_the_fluid_spheres_thermal_force() {
    use microbot_physics::Contact::{Both, Fluid, Substrate};
    let p = RobotValidParams::default();
    let kt = 0.02;
    let arms = [0.8, 0.9];
    let y = resistance3(arms[0], arms[1], [0.0; 3], p.radius()).0;
    let d = kt / y.iter().sum::<f64>();
    let fluid = Medium::Mixed { contacts: vec![Fluid; 3], coefficients: vec![1.0; 3] };
    let mut sim = Simulator::new(p, fluid, 3).unwrap().with_thermal_noise(kt, 8).unwrap();
    let mut chain = Chain::from_arms(0.0, &arms, &p).unwrap();
    let x: Vec<f64> = (0..20_000).map(|_| sim.step(&mut chain, &[0.0, 0.0]).unwrap().reward).collect();
    for lag in [1usize, 10] {
        let windows: Vec<f64> = x.chunks_exact(lag).map(|w| w.iter().sum::<f64>()).collect();
        let m = windows.len() as f64;
        let ratio = windows.iter().map(|s| s * s).sum::<f64>() / m / (2.0 * d * lag as f64 * p.dt());
        assert!((ratio - 1.0).abs() < 5.0 * (2.0 / m).sqrt(), "lag {lag}: MSD / 2Dt = {ratio}");
    }
    // One sphere on a substrate with a threshold far above the thermal force: stuck.
    let anchored = Medium::Mixed { contacts: vec![Fluid, Both, Fluid], coefficients: vec![1e6; 3] };
    let mut sim = Simulator::new(p, anchored.clone(), 3).unwrap().with_thermal_noise(kt, 8).unwrap();
    let mut chain = Chain::from_arms(0.0, &arms, &p).unwrap();
    for _ in 0..100 {
        assert_eq!(sim.step(&mut chain, &[0.0, 0.0]).unwrap().reward, 0.0);
    }
    let mixed = Medium::Mixed { contacts: vec![Fluid, Substrate, Both], coefficients: vec![0.3, 0.5, 0.2] };
    let mut plain = Simulator::new(p, mixed.clone(), 3).unwrap();
    let mut quiet = Simulator::new(p, mixed, 3).unwrap().with_thermal_noise(0.0, 1).unwrap();
    let (mut a, mut b) = (Chain::from_arms(0.0, &arms, &p).unwrap(), Chain::from_arms(0.0, &arms, &p).unwrap());
    for k in 0..200 {
        let act = gait(k, 2);
        assert_eq!(
            plain.step(&mut a, &act).unwrap().reward.to_bits(),
            quiet.step(&mut b, &act).unwrap().reward.to_bits()
        );
    }
}
