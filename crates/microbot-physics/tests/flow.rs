//! Background flows: the laws of docs/physics.md §10.

use approx::assert_abs_diff_eq;
use microbot_physics::oseen::resistance3;
use microbot_physics::{Chain, Flow, Medium, RobotValidParams, Simulator};

fn action(k: usize) -> [f64; 2] {
    [((k * 7) as f64 * 0.61).sin(), ((k * 7 + 13) as f64 * 0.61).sin()]
}

/// A uniform flow adds exactly its integral to each step's displacement, in the viscous and the
/// viscoelastic media, whatever the stroke; `reward − advection` is the flow-free reward.
#[test]
fn a_uniform_flow_adds_exactly_to_the_centroid_velocity() {
    let p = RobotValidParams::default();
    let flows = [
        Flow::Constant { speed: -0.3 },
        Flow::Oscillatory { mean: 0.02, amplitude: 0.2, period: 3.0, phase: 0.5 },
        Flow::Telegraph { speed: 0.1, rate: 0.5, seed: 11 },
    ];
    for medium in [Medium::Viscous, Medium::jeffreys(0.3, 0.7)] {
        for flow in &flows {
            let mut still = Simulator::new(p, medium.clone(), 3).unwrap();
            let mut carried = Simulator::new(p, medium.clone(), 3).unwrap().with_flow(flow.clone()).unwrap();
            let (mut a, mut b) =
                (Chain::from_arms(0.0, &[0.8, 0.7], &p).unwrap(), Chain::from_arms(0.0, &[0.8, 0.7], &p).unwrap());
            for k in 0..300 {
                let r0 = still.step(&mut a, &action(k)).unwrap().reward;
                let rep = carried.step(&mut b, &action(k)).unwrap();
                assert_abs_diff_eq!(rep.reward - rep.advection, r0, epsilon = 1e-14);
                assert_eq!(a.stress(), b.stress(), "the polymer sees the velocity relative to the flow");
            }
            assert_eq!(a.arms(), b.arms());
        }
    }
}

/// An oscillatory flow of zero mean carries a chain back to where it was after each period: no
/// net drift in the Newtonian fluid (a rigid chain returns to its start to round-off).
#[test]
fn an_oscillatory_flow_gives_no_net_drift() {
    let p = RobotValidParams::default();
    let flow = Flow::Oscillatory { mean: 0.0, amplitude: 0.4, period: 2.0, phase: 0.3 };
    let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap().with_flow(flow).unwrap();
    let mut chain = Chain::from_arms(0.0, &[0.9, 0.7], &p).unwrap();
    let x0 = chain.centroid();
    let mut max_excursion: f64 = 0.0;
    for _ in 0..5 {
        for _ in 0..20 {
            sim.step(&mut chain, &[0.0, 0.0]).unwrap();
            max_excursion = max_excursion.max((chain.centroid() - x0).abs());
        }
        assert_abs_diff_eq!(chain.centroid(), x0, epsilon = 1e-13);
    }
    assert!(max_excursion > 0.2, "it is carried during the period ({max_excursion})");
}

/// The hydrodynamic centre `x_h = pᵀx` of a chain with arms `l1, l2` at `x1 = 0`.
fn x_h(l1: f64, l2: f64) -> f64 {
    let (y, _) = resistance3(l1, l2, [0.0; 3], 0.1);
    (y[1] * l1 + y[2] * (l1 + l2)) / (y[0] + y[1] + y[2])
}

/// In the extensional flow `u = E x` a rigid chain's centroid obeys `ẋ_c = E (x_c + δ)`,
/// `δ = x_h − x_c`: exponential growth about `−δ`, exactly; `δ = 0` for a symmetric chain.
#[test]
fn a_rigid_chain_in_extensional_flow_follows_the_law_exactly() {
    let p = RobotValidParams::default();
    let e = 0.05;
    for arms in [[0.8, 0.8], [0.6, 1.0]] {
        let mut sim =
            Simulator::new(p, Medium::Viscous, 3).unwrap().with_flow(Flow::Extensional { strain_rate: e }).unwrap();
        let mut chain = Chain::from_arms(0.7, &arms, &p).unwrap();
        let c0 = chain.centroid();
        let delta = x_h(arms[0], arms[1]) - (2.0 * arms[0] + arms[1]) / 3.0;
        if arms[0] == arms[1] {
            assert_abs_diff_eq!(delta, 0.0, epsilon = 1e-15);
        }
        for k in 1..=200 {
            sim.step(&mut chain, &[0.0, 0.0]).unwrap();
            let t = k as f64 * p.dt();
            let predicted = (c0 + delta) * (e * t).exp() - delta;
            assert_abs_diff_eq!(chain.centroid(), predicted, epsilon = 1e-12 * predicted.abs().max(1.0));
        }
    }
}

/// A swimming chain in extensional flow: `ẋ_c = E x_c + V_swim + E (x_h − x_c)`, with `V_swim`
/// the same stroke's velocity without the flow, step by step to second order in Δt.
#[test]
fn a_swimmer_in_extensional_flow_adds_its_swimming_to_the_strain() {
    let p = RobotValidParams::default();
    let e = 0.2;
    let mut free = Simulator::new(p, Medium::Viscous, 3).unwrap();
    let mut sim =
        Simulator::new(p, Medium::Viscous, 3).unwrap().with_flow(Flow::Extensional { strain_rate: e }).unwrap();
    let (mut a, mut b) =
        (Chain::from_arms(0.0, &[0.8, 0.8], &p).unwrap(), Chain::from_arms(0.5, &[0.8, 0.8], &p).unwrap());
    let strokes = [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
    let mut worst: f64 = 0.0;
    for k in 0..160 {
        let act = strokes[(k / 4) % 4];
        let swim = free.step(&mut a, &act).unwrap().reward;
        let (c0, l0) = (b.centroid(), b.arms().to_vec());
        let rep = sim.step(&mut b, &act).unwrap();
        // Midpoint values of x_c and δ = x_h − x_c over the step.
        let mid = [0.5 * (l0[0] + b.arms()[0]), 0.5 * (l0[1] + b.arms()[1])];
        let delta = x_h(mid[0], mid[1]) - (2.0 * mid[0] + mid[1]) / 3.0;
        let predicted = swim + e * (c0 + 0.5 * rep.reward + delta) * p.dt();
        worst = worst.max((rep.reward - predicted).abs());
    }
    // Each step's error is O(E Δt · |ẋ| Δt) ≈ 0.2 · 0.1 · 0.1 · 0.1 ≈ 2e-4 at most.
    assert!(worst < 2e-4, "worst step mismatch {worst:e}");
}

/// The flow's clock is the chain's: two chains at different times see different flows, and a
/// chain's clock advances by Δt per step.
#[test]
fn the_flow_is_read_at_the_chains_time() {
    let p = RobotValidParams::default();
    let flow = Flow::Oscillatory { mean: 0.0, amplitude: 0.1, period: 4.0, phase: 0.0 };
    let mut sim = Simulator::new(p, Medium::Viscous, 3).unwrap().with_flow(flow).unwrap();
    let mut early = Chain::from_arms(0.0, &[0.8, 0.8], &p).unwrap();
    let mut late = early.clone().at_time(2.0).unwrap();
    let r_early = sim.step(&mut early, &[0.0, 0.0]).unwrap().reward;
    let r_late = sim.step(&mut late, &[0.0, 0.0]).unwrap().reward;
    assert!(r_early > 0.0 && r_late < 0.0, "{r_early} {r_late}");
    assert_abs_diff_eq!(early.time(), 0.1, epsilon = 1e-15);
    assert_abs_diff_eq!(late.time(), 2.1, epsilon = 1e-15);
}

/// A flow is refused on a medium with a substrate, and noise on a viscoelastic medium.
#[test]
fn hostile_combinations_are_refused_by_name() {
    let p = RobotValidParams::default();
    for m in [
        Medium::uniform_friction(3),
        Medium::Mixed { contacts: vec![microbot_physics::Contact::Fluid; 3], coefficients: vec![1.0; 3] },
    ] {
        let e = Simulator::new(p, m, 3).unwrap().with_flow(Flow::Constant { speed: 0.1 }).unwrap_err();
        assert!(e.to_string().contains("`flow`"), "{e}");
    }
    let e = Simulator::new(p, Medium::jeffreys(0.5, 1.0), 3).unwrap().with_thermal_noise(1e-4, 0).unwrap_err();
    assert!(e.to_string().contains("`kt`") && e.to_string().contains("viscoelastic"), "{e}");
    for (m, field) in [
        (Medium::jeffreys(0.0, 1.0), "`beta`"),
        (Medium::jeffreys(1.5, 1.0), "`beta`"),
        (Medium::jeffreys(f64::NAN, 1.0), "`beta`"),
        (Medium::jeffreys(0.5, -1.0), "`relaxation_time`"),
        (Medium::jeffreys(0.5, f64::INFINITY), "`relaxation_time`"),
        (Medium::Viscoelastic { beta: 0.5, relaxation_time: 1.0, substeps: 0 }, "`substeps`"),
    ] {
        let e = Simulator::new(p, m, 3).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
}

/// A strong extensional flow carrying a chain out of the range of f64 is an error, and the
/// chain is left as it was.
#[test]
fn an_extensional_flow_overflow_is_an_error() {
    let p = RobotValidParams::default();
    let mut sim =
        Simulator::new(p, Medium::Viscous, 3).unwrap().with_flow(Flow::Extensional { strain_rate: 10.0 }).unwrap();
    let mut chain = Chain::from_arms(1e300, &[0.8, 0.8], &p).unwrap();
    let before = chain.clone();
    let mut err = None;
    for _ in 0..100 {
        match sim.step(&mut chain, &[0.0, 0.0]) {
            Ok(_) => {}
            Err(e) => {
                err = Some(e);
                break;
            }
        }
    }
    assert_eq!(err, Some(microbot_physics::PhysicsError::PositionOverflow));
    assert!(chain.x1().is_finite() && chain.x1() >= before.x1());
}
