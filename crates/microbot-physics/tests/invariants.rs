//! Exactness, symmetries and conservation laws of the step, each against an independent
//! computation written here (never the production path).

use approx::assert_abs_diff_eq;
use microbot_physics::{Chain, Contact, Medium, PhysicsError, RobotParams, RobotValidParams, Simulator};
use proptest::prelude::*;

/// Velocity of sphere 1 by the textbook route: solve the N×N system
/// `[G_{i+1} − G_i rows for each arm; a row of ones] F = [a; 0]` by Gaussian elimination with
/// partial pivoting, then `ẋ_1 = (G F)_1`.
fn reference_velocity(arms: &[f64], rates: &[f64], radius: f64) -> f64 {
    let n = arms.len() + 1;
    let mut x = vec![0.0; n];
    for i in 1..n {
        x[i] = x[i - 1] + arms[i - 1];
    }
    let g = |i: usize, j: usize| {
        if i == j {
            1.0 / (6.0 * std::f64::consts::PI * radius)
        } else {
            1.0 / (4.0 * std::f64::consts::PI * (x[i] - x[j]).abs())
        }
    };
    let mut m = vec![vec![0.0; n + 1]; n];
    for i in 0..n - 1 {
        for j in 0..n {
            m[i][j] = g(i + 1, j) - g(i, j);
        }
        m[i][n] = rates[i];
    }
    for j in 0..n {
        m[n - 1][j] = 1.0;
    }
    for c in 0..n {
        let p = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())).unwrap();
        m.swap(c, p);
        for r in 0..n {
            if r != c {
                let f = m[r][c] / m[c][c];
                for k in c..=n {
                    m[r][k] -= f * m[c][k];
                }
            }
        }
    }
    let f: Vec<f64> = (0..n).map(|i| m[i][n] / m[i][i]).collect();
    (0..n).map(|j| g(0, j) * f[j]).sum()
}

/// Δx_1 over one step by classical RK4 with `substeps` substeps of the reference velocity.
fn reference_dx1(arms: &[f64], rates: &[f64], radius: f64, dt: f64, substeps: usize) -> f64 {
    let h = dt / substeps as f64;
    let at = |t: f64| -> Vec<f64> { arms.iter().zip(rates).map(|(l, a)| l + a * t).collect() };
    let mut x = 0.0;
    for k in 0..substeps {
        let t = k as f64 * h;
        let k1 = reference_velocity(&at(t), rates, radius);
        let k2 = reference_velocity(&at(t + h / 2.0), rates, radius);
        let k4 = reference_velocity(&at(t + h), rates, radius);
        x += h / 6.0 * (k1 + 4.0 * k2 + k4);
    }
    x
}

fn dx1_of_step(sim: &mut Simulator, arms: &[f64], rates: &[f64]) -> f64 {
    let mut chain = Chain::from_arms(0.0, arms, sim.params()).unwrap();
    sim.step(&mut chain, rates).unwrap();
    chain.x1()
}

/// The production quadrature of the viscous step agrees with an independent tight-tolerance
/// RK4 integration to ≤ 1e-10 absolute per step, for N = 3 (closed form) and N = 5 (faer),
/// at full actuation rates (the worst case).
#[test]
fn viscous_step_matches_independent_rk4_to_1e_10() {
    let p = RobotValidParams::default();
    let cases: [(&[f64], &[f64]); 6] = [
        (&[0.6, 0.6], &[1.0, 1.0]),
        (&[1.0, 1.0], &[-1.0, -1.0]),
        (&[0.6, 1.0], &[1.0, -1.0]),
        (&[0.75, 0.72], &[0.3, -0.9]),
        (&[0.6, 0.9, 0.7, 0.6], &[1.0, -1.0, 1.0, 1.0]),
        (&[1.0, 0.6, 0.8, 0.95], &[-1.0, 1.0, -0.5, -1.0]),
    ];
    for (arms, rates) in cases {
        let mut sim = Simulator::new(p, Medium::Viscous, arms.len() + 1).unwrap();
        let got = dx1_of_step(&mut sim, arms, rates);
        let want = reference_dx1(arms, rates, p.radius(), p.dt(), 400);
        assert_abs_diff_eq!(got, want, epsilon = 1e-10);
    }
}

/// Quadrature error falls exponentially with the node count (and the default of 6 is far
/// inside the 1e-10 budget).
#[test]
fn quadrature_error_decays_exponentially() {
    let (arms, rates) = ([0.6, 0.6], [1.0, 1.0]);
    let want = reference_dx1(&arms, &rates, 0.1, 0.1, 400);
    let mut prev = f64::INFINITY;
    for nodes in 1..=4 {
        let p = RobotParams { quadrature_nodes: nodes, ..RobotParams::default() }.check().unwrap();
        let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
        let err = (dx1_of_step(&mut sim, &arms, &rates) - want).abs();
        println!("{nodes} node(s): error {err:e}");
        assert!(err < prev / 20.0 || err < 1e-15, "no exponential decay at {nodes} nodes");
        prev = err;
    }
}

/// Brute-force Coulomb solution: every sphere k tried as the one that sticks (v = −b_k), plus
/// all-sliding balances; a candidate is admissible when the forces balance with the sticking
/// force within its friction cone.
fn friction_admissible(b: &[f64], w: &[f64], v: f64) -> bool {
    let xdot: Vec<f64> = b.iter().map(|bi| v + bi).collect();
    let sticks = |x: f64| x.abs() < 1e-12;
    let sliding: f64 = xdot.iter().zip(w).filter(|(x, _)| !sticks(**x)).map(|(x, w)| -w * x.signum()).sum();
    let stick_cap: f64 = xdot.iter().zip(w).filter(|(x, _)| sticks(**x)).map(|(_, w)| *w).sum();
    sliding.abs() <= stick_cap + 1e-12
}

/// The weighted-median solution is an admissible stick/slip state, and the admissible states
/// found by enumeration all have that same velocity (unique where the weights do not balance).
#[test]
fn friction_matches_brute_force_stick_slip_enumeration() {
    let mut rng = 0x1234_5678_u64;
    let mut next = || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((rng >> 11) as f64) / ((1u64 << 53) as f64)
    };
    for n in 3..=6 {
        for _ in 0..200 {
            let arms: Vec<f64> = (0..n - 1).map(|_| 0.6 + 0.4 * next()).collect();
            let rates: Vec<f64> = (0..n - 1).map(|_| 2.0 * next() - 1.0).collect();
            let w: Vec<f64> = (0..n).map(|_| 0.5 + next()).collect();
            let p = RobotValidParams::default();
            let mut sim = Simulator::new(p, Medium::Friction { coefficients: w.clone() }, n).unwrap();
            let mut chain = Chain::from_arms(0.0, &arms, &p).unwrap();
            let report = sim.step(&mut chain, &rates).unwrap();
            let v = chain.x1() / p.dt();
            let mut b = vec![0.0; n];
            for i in 1..n {
                b[i] = b[i - 1] + report.rates[i - 1];
            }
            assert!(friction_admissible(&b, &w, v), "production solution violates Coulomb's law");
            for k in 0..n {
                let cand = -b[k];
                if friction_admissible(&b, &w, cand) {
                    assert_abs_diff_eq!(cand, v, epsilon = 1e-12);
                }
            }
        }
    }
}

/// Centroid velocity in the mixed medium by brute force: golden-section minimisation of the
/// dissipation potential Ψ(v), with K_ff from the reference solver.
fn reference_mixed_velocity(arms: &[f64], rates: &[f64], contacts: &[Contact], w: &[f64], radius: f64) -> f64 {
    let n = arms.len() + 1;
    let mut x = vec![0.0; n];
    let mut b = vec![0.0; n];
    for i in 1..n {
        x[i] = x[i - 1] + arms[i - 1];
        b[i] = b[i - 1] + rates[i - 1];
    }
    let fl: Vec<usize> = (0..n).filter(|&i| contacts[i].in_fluid()).collect();
    // K_ff by Gauss–Jordan inversion of the fluid block of G.
    let m = fl.len();
    let g = |i: usize, j: usize| {
        if i == j {
            1.0 / (6.0 * std::f64::consts::PI * radius)
        } else {
            1.0 / (4.0 * std::f64::consts::PI * (x[i] - x[j]).abs())
        }
    };
    let mut aug = vec![vec![0.0; 2 * m]; m];
    for r in 0..m {
        for c in 0..m {
            aug[r][c] = g(fl[r], fl[c]);
        }
        aug[r][m + r] = 1.0;
    }
    for c in 0..m {
        let piv = aug[c][c];
        for k in 0..2 * m {
            aug[c][k] /= piv;
        }
        for r in 0..m {
            if r != c {
                let f = aug[r][c];
                for k in 0..2 * m {
                    aug[r][k] -= f * aug[c][k];
                }
            }
        }
    }
    let psi = |v: f64| {
        let mut s = 0.0;
        for r in 0..m {
            for c in 0..m {
                s += 0.5 * (v + b[fl[r]]) * aug[r][m + c] * (v + b[fl[c]]);
            }
        }
        for i in 0..n {
            if contacts[i].on_substrate() {
                s += w[i] * (v + b[i]).abs();
            }
        }
        s
    };
    let (mut lo, mut hi) = (-3.0f64, 3.0f64);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if psi(c) < psi(d) { hi = d } else { lo = c }
    }
    0.5 * (lo + hi)
}

/// The mixed step (exact minimiser, regime-aware quadrature) against brute-force minimisation
/// of Ψ and a fine midpoint rule in time, including steps whose stick/slip regime changes.
#[test]
fn mixed_step_matches_brute_force_minimisation() {
    use Contact::*;
    let p = RobotValidParams::default();
    type Case<'a> = (&'a [Contact], &'a [f64], &'a [f64], &'a [f64]);
    let cases: [Case; 4] = [
        (&[Fluid, Substrate, Fluid], &[0.6, 0.6], &[1.0, 1.0], &[0.3; 3]),
        (&[Both, Fluid, Substrate], &[0.9, 0.7], &[-1.0, 0.4], &[0.05, 0.05, 0.05]),
        (&[Fluid, Fluid, Both], &[0.6, 1.0], &[1.0, -1.0], &[0.2, 0.2, 0.11]),
        (&[Substrate, Both, Fluid, Fluid], &[0.7, 0.8, 0.6], &[0.5, -1.0, 1.0], &[0.1, 0.3, 1.0, 1.0]),
    ];
    for (contacts, arms, rates, w) in cases {
        let medium = Medium::Mixed { contacts: contacts.to_vec(), coefficients: w.to_vec() };
        let mut sim = Simulator::new(p, medium, arms.len() + 1).unwrap();
        let got = dx1_of_step(&mut sim, arms, rates);
        let pieces = 2000;
        let h = p.dt() / pieces as f64;
        let want: f64 = (0..pieces)
            .map(|k| {
                let t = (k as f64 + 0.5) * h;
                let l: Vec<f64> = arms.iter().zip(rates).map(|(l, a)| l + a * t).collect();
                h * reference_mixed_velocity(&l, rates, contacts, w, p.radius())
            })
            .sum();
        assert_abs_diff_eq!(got, want, epsilon = 1e-8);
    }
}

/// A mixed medium with every sphere in the fluid is the viscous medium, and with every sphere on
/// the substrate it is the friction medium.
#[test]
fn mixed_medium_reduces_to_pure_media() {
    let p = RobotValidParams::default();
    let (arms, rates) = ([0.7, 0.9], [0.8, -0.6]);
    let mut visc = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let mut mixf =
        Simulator::new(p, Medium::Mixed { contacts: vec![Contact::Fluid; 3], coefficients: vec![1.0; 3] }, 3).unwrap();
    assert_abs_diff_eq!(dx1_of_step(&mut visc, &arms, &rates), dx1_of_step(&mut mixf, &arms, &rates), epsilon = 1e-13);
    let w = vec![1.0, 2.0, 0.7];
    let mut fric = Simulator::new(p, Medium::Friction { coefficients: w.clone() }, 3).unwrap();
    let mut mixs =
        Simulator::new(p, Medium::Mixed { contacts: vec![Contact::Substrate; 3], coefficients: w }, 3).unwrap();
    assert_abs_diff_eq!(dx1_of_step(&mut fric, &arms, &rates), dx1_of_step(&mut mixs, &arms, &rates), epsilon = 1e-15);
}

/// NaN or infinite rates are an error value and leave the chain untouched.
#[test]
fn non_finite_action_is_an_error_not_a_state() {
    let p = RobotValidParams::default();
    let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let mut chain = Chain::from_arms(0.0, &[0.8, 0.8], &p).unwrap();
    let before = chain.clone();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(sim.step(&mut chain, &[0.1, bad]), Err(PhysicsError::NonFiniteAction { index: 2, .. })));
        assert_eq!(chain, before);
    }
    assert!(matches!(sim.step(&mut chain, &[0.1]), Err(PhysicsError::ActionLength { expected: 2, got: 1 })));
}

/// Clipping keeps the rate uniform and lands the arm exactly on its bound.
#[test]
fn clipped_arm_lands_exactly_on_its_bound() {
    let p = RobotValidParams::default();
    let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let mut chain = Chain::from_arms(0.0, &[0.65, 0.97], &p).unwrap();
    let rates = sim.step(&mut chain, &[-7.0, 3.0]).unwrap().rates.to_vec();
    assert_eq!(chain.arms(), &[0.6, 1.0]);
    assert_abs_diff_eq!(rates[0], -0.5, epsilon = 1e-12);
    assert_abs_diff_eq!(rates[1], 0.3, epsilon = 1e-12);
}

/// With one shared friction coefficient its magnitude does not change the motion.
#[test]
fn shared_friction_magnitude_is_irrelevant() {
    let p = RobotValidParams::default();
    let (arms, rates) = ([0.7, 0.9], [0.8, -0.3]);
    let mut a = Simulator::new(p, Medium::Friction { coefficients: vec![1.0; 3] }, 3).unwrap();
    let mut b = Simulator::new(p, Medium::Friction { coefficients: vec![123.0; 3] }, 3).unwrap();
    assert_eq!(dx1_of_step(&mut a, &arms, &rates), dx1_of_step(&mut b, &arms, &rates));
}

fn media(n: usize) -> Vec<Medium> {
    vec![
        Medium::Viscous,
        Medium::uniform_friction(n),
        Medium::Friction { coefficients: (0..n).map(|i| 1.0 + 0.3 * i as f64).collect() },
        Medium::Mixed {
            contacts: (0..n).map(|i| [Contact::Fluid, Contact::Substrate, Contact::Both][i % 3]).collect(),
            coefficients: vec![0.2; n],
        },
        Medium::jeffreys(0.3, 0.5),
    ]
}

/// The media in which only the path in arm space matters, not the time taken along it.
fn memoryless(n: usize) -> Vec<Medium> {
    media(n).into_iter().filter(|m| !matches!(m, Medium::Viscoelastic { .. })).collect()
}

fn arb_arms(n_arms: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.6f64..=1.0, n_arms)
}
fn arb_rates(n_arms: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.5f64..=1.5, n_arms)
}
fn arb_case() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (2usize..=5).prop_flat_map(|k| (arb_arms(k), arb_rates(k)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// No inertia: the medium's forces on the spheres sum to zero (to 1e-12), in every medium.
    #[test]
    fn chain_is_force_free((arms, rates) in arb_case()) {
        let n = arms.len() + 1;
        for m in media(n) {
            let mut sim = Simulator::new(RobotValidParams::default(), m, n).unwrap();
            let mut chain = Chain::from_arms(0.0, &arms, sim.params()).unwrap();
            let f = sim.step(&mut chain, &rates).unwrap().forces.to_vec();
            let scale = f.iter().map(|x| x.abs()).fold(1.0, f64::max);
            prop_assert!(f.iter().sum::<f64>().abs() <= 1e-12 * scale);
        }
    }

    /// Mirror symmetry: reversing the chain (x → −x, arms and rates reversed) negates the step.
    #[test]
    fn mirrored_chain_moves_the_other_way((arms, rates) in arb_case()) {
        let n = arms.len() + 1;
        let (ra, rr): (Vec<f64>, Vec<f64>) = (arms.iter().rev().copied().collect(), rates.iter().rev().copied().collect());
        let mirror = |m: &Medium| match m {
            Medium::Viscous => Medium::Viscous,
            m @ Medium::Viscoelastic { .. } => m.clone(),
            Medium::Friction { coefficients } => Medium::Friction { coefficients: coefficients.iter().rev().copied().collect() },
            Medium::Mixed { contacts, coefficients } => Medium::Mixed {
                contacts: contacts.iter().rev().copied().collect(),
                coefficients: coefficients.iter().rev().copied().collect(),
            },
            Medium::Interface { .. } => unreachable!("media(n) has no interface map"),
        };
        for m in media(n) {
            let mut s1 = Simulator::new(RobotValidParams::default(), m.clone(), n).unwrap();
            let mut s2 = Simulator::new(RobotValidParams::default(), mirror(&m), n).unwrap();
            let mut c1 = Chain::from_arms(0.0, &arms, s1.params()).unwrap();
            let mut c2 = Chain::from_arms(0.0, &ra, s2.params()).unwrap();
            let r1 = s1.step(&mut c1, &rates).unwrap().reward;
            let r2 = s2.step(&mut c2, &rr).unwrap().reward;
            prop_assert!((r1 + r2).abs() <= 1e-12, "{} : {r1} vs {r2}", m.name());
        }
    }

    /// Translation invariance: the step does not depend on where the chain is.
    #[test]
    fn step_is_translation_invariant((arms, rates) in arb_case(), shift in -1e3f64..1e3) {
        let n = arms.len() + 1;
        for m in media(n) {
            let mut sim = Simulator::new(RobotValidParams::default(), m, n).unwrap();
            let mut c1 = Chain::from_arms(0.0, &arms, sim.params()).unwrap();
            let mut c2 = Chain::from_arms(shift, &arms, sim.params()).unwrap();
            let r1 = sim.step(&mut c1, &rates).unwrap().reward;
            let r2 = sim.step(&mut c2, &rates).unwrap().reward;
            prop_assert_eq!(r1, r2);
            prop_assert_eq!(c1.arms(), c2.arms());
        }
    }

    /// Scallop theorem: a reciprocal arm path (any stroke, then the same stroke backwards)
    /// returns the chain to where it started, in every medium without memory (a viscoelastic
    /// fluid breaks it: tests/viscoelastic.rs).
    #[test]
    fn reciprocal_stroke_gives_no_net_motion(arms in arb_arms(2), strokes in prop::collection::vec(arb_rates(2), 1..12)) {
        for m in memoryless(3) {
            let mut sim = Simulator::new(RobotValidParams::default(), m, 3).unwrap();
            let mut chain = Chain::from_arms(0.0, &arms, sim.params()).unwrap();
            let mut applied = vec![];
            for a in &strokes {
                applied.push(sim.step(&mut chain, a).unwrap().rates.to_vec());
            }
            for a in applied.iter().rev() {
                let back: Vec<f64> = a.iter().map(|x| -x).collect();
                sim.step(&mut chain, &back).unwrap();
            }
            prop_assert!(chain.x1().abs() <= 1e-12, "{}: {}", sim.medium().name(), chain.x1());
            for (l, l0) in chain.arms().iter().zip(&arms) {
                prop_assert!((l - l0).abs() <= 1e-12);
            }
        }
    }

    /// Rate independence: one step at rates a equals two steps at a/2 (same straight path in
    /// arm space) — exactly so on friction, to quadrature precision in the fluid.
    #[test]
    fn motion_depends_on_the_path_not_the_rate(arms in arb_arms(2), rates in arb_rates(2)) {
        for (m, tol) in [(Medium::Viscous, 1e-12), (Medium::uniform_friction(3), 1e-15)] {
            let mut sim = Simulator::new(RobotValidParams::default(), m, 3).unwrap();
            let mut c1 = Chain::from_arms(0.0, &arms, sim.params()).unwrap();
            let applied = sim.step(&mut c1, &rates).unwrap().rates.to_vec();
            let half: Vec<f64> = applied.iter().map(|a| a / 2.0).collect();
            let mut c2 = Chain::from_arms(0.0, &arms, sim.params()).unwrap();
            sim.step(&mut c2, &half).unwrap();
            sim.step(&mut c2, &half).unwrap();
            prop_assert!((c1.centroid() - c2.centroid()).abs() <= tol);
        }
    }

    /// Bounds: arms never leave [L_min, L_max], and on friction the centroid speed of a
    /// three-sphere chain never exceeds max|a|/3.
    #[test]
    fn arms_stay_in_bounds_and_crawling_obeys_the_speed_bound(arms in arb_arms(2), strokes in prop::collection::vec(arb_rates(2), 1..30)) {
        let p = RobotValidParams::default();
        let mut sim = Simulator::new(p, Medium::uniform_friction(3), 3).unwrap();
        let mut chain = Chain::from_arms(0.0, &arms, &p).unwrap();
        for a in &strokes {
            let rep = sim.step(&mut chain, a).unwrap();
            let amax = rep.rates.iter().fold(0.0f64, |m, r| m.max(r.abs()));
            prop_assert!(rep.reward.abs() <= amax * p.dt() / 3.0 + 1e-15);
            prop_assert!(chain.arms().iter().all(|l| (0.6..=1.0).contains(l)));
        }
    }

    /// Coulomb friction only dissipates: the power of the substrate forces is ≤ 0.
    #[test]
    fn friction_dissipates(arms in arb_arms(3), rates in arb_rates(3)) {
        let w = vec![1.0, 0.5, 2.0, 1.3];
        let mut sim = Simulator::new(RobotValidParams::default(), Medium::Friction { coefficients: w }, 4).unwrap();
        let mut chain = Chain::from_arms(0.0, &arms, sim.params()).unwrap();
        let dt = sim.params().dt();
        let rep = sim.step(&mut chain, &rates).unwrap();
        let v = chain.x1() / dt;
        let mut b = 0.0;
        let mut power = 0.0;
        for i in 0..4 {
            if i > 0 { b += rep.rates[i - 1]; }
            power += rep.forces[i] * (v + b);
        }
        prop_assert!(power <= 1e-12);
    }
}
