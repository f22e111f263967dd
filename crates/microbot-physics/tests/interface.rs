//! Interface media (`Medium::Interface`): regions along x, each sphere's contact following its own
//! position as the chain crosses a shoreline.

use microbot_physics::Contact::{Both, Fluid, Substrate};
use microbot_physics::{Chain, Contact, Medium, PhysicsError, RobotValidParams, Simulator};

/// The crawling gait: a contraction wave moving +x on the substrate (0.4 per 12 steps, exactly).
fn crawl(step: usize) -> [f64; 2] {
    match step % 12 {
        0..4 => [-1.0, 0.0],
        4..8 => [1.0, -1.0],
        _ => [0.0, 1.0],
    }
}

fn shore(coefficients: Vec<f64>) -> Medium {
    // Substrate for x < 0, fluid for x ≥ 0.
    Medium::Interface { boundaries: vec![0.0], regions: vec![Substrate, Fluid], coefficients }
}

/// A chain crawling from the substrate across the shoreline: at every step each sphere's contact is
/// the region it stood in at the step's start, the spheres enter the fluid front first (sphere 3,
/// then 2, then 1; the contraction strokes may pull a sphere back across for a few steps), and the step is bit for bit the step of the uniform medium
/// (all on the substrate: dry friction; all in the fluid: viscous) or of the mixed medium with
/// those contacts.
#[test]
fn each_spheres_contact_follows_its_position_across_the_interface() {
    let p = RobotValidParams::default();
    let w = vec![0.4, 0.7, 0.5];
    let mut sim = Simulator::new(p, shore(w.clone()), 3).unwrap();
    let mut chain = Chain::from_arms(-3.0, &[1.0, 1.0], &p).unwrap();
    let (mut first_in_fluid, mut saw_mixed, mut saw_fluid) = ([None; 3], false, false);
    for k in 0..400 {
        let mut x = vec![chain.x1()];
        for l in chain.arms() {
            x.push(x.last().unwrap() + l);
        }
        let expected: Vec<Contact> = x.iter().map(|&xi| if xi < 0.0 { Substrate } else { Fluid }).collect();
        let reference_medium = match expected.iter().filter(|c| **c == Fluid).count() {
            0 => Medium::Friction { coefficients: w.clone() },
            3 => Medium::Viscous,
            _ => Medium::Mixed { contacts: expected.clone(), coefficients: w.clone() },
        };
        let mut reference = Simulator::new(p, reference_medium, 3).unwrap();
        let mut twin = chain.clone();
        let want = reference.step(&mut twin, &crawl(k)).unwrap().reward;
        let got = sim.step(&mut chain, &crawl(k)).unwrap().reward;
        assert_eq!(sim.contacts(), expected.as_slice(), "step {k}");
        assert_eq!(got.to_bits(), want.to_bits(), "step {k}");
        let in_fluid = expected.iter().filter(|c| **c == Fluid).count();
        for (i, c) in expected.iter().enumerate() {
            if *c == Fluid && first_in_fluid[i].is_none() {
                first_in_fluid[i] = Some(k);
            }
        }
        // Front first: the fluid spheres are always the last ones of the chain.
        assert!(expected.windows(2).all(|c| !(c[0] == Fluid && c[1] == Substrate)), "step {k}");
        saw_mixed |= (1..3).contains(&in_fluid);
        saw_fluid |= in_fluid == 3;
    }
    let [s1, s2, s3] = first_in_fluid.map(|k| k.expect("every sphere reached the fluid"));
    assert!(s3 < s2 && s2 < s1, "front first: spheres 3, 2, 1 entered at steps {s3}, {s2}, {s1}");
    assert!(saw_mixed && saw_fluid, "the chain crossed: mixed steps {saw_mixed}, all in the fluid {saw_fluid}");
}

/// A map whose regions all have one contact is that medium; a lubricated region (`both`) is the
/// mixed medium with every sphere in it.
#[test]
fn uniform_maps_are_the_uniform_media() {
    let p = RobotValidParams::default();
    let w = vec![1.0, 1.3, 0.8];
    for (regions, plain) in [
        (vec![Fluid, Fluid], Medium::Viscous),
        (vec![Substrate, Substrate], Medium::Friction { coefficients: w.clone() }),
        (vec![Both, Both], Medium::Mixed { contacts: vec![Both; 3], coefficients: w.clone() }),
    ] {
        let map = Medium::Interface { boundaries: vec![0.5], regions, coefficients: w.clone() };
        let (mut a, mut b) = (Simulator::new(p, map, 3).unwrap(), Simulator::new(p, plain, 3).unwrap());
        let (mut ca, mut cb) =
            (Chain::from_arms(0.0, &[0.9, 0.8], &p).unwrap(), Chain::from_arms(0.0, &[0.9, 0.8], &p).unwrap());
        for k in 0..60 {
            let (ra, rb) = (a.step(&mut ca, &crawl(k)).unwrap().reward, b.step(&mut cb, &crawl(k)).unwrap().reward);
            assert_eq!(ra.to_bits(), rb.to_bits());
        }
    }
}

/// Boundaries must be finite and strictly increasing, with one more region than boundaries.
#[test]
fn interface_maps_are_validated() {
    let p = RobotValidParams::default();
    let bad = |boundaries: Vec<f64>, regions: Vec<Contact>| {
        Simulator::new(p, Medium::Interface { boundaries, regions, coefficients: vec![1.0; 3] }, 3).unwrap_err()
    };
    assert!(matches!(
        bad(vec![1.0, 1.0], vec![Fluid; 3]),
        PhysicsError::InvalidParam { field: microbot_physics::PhysicsParam::Boundaries, .. }
    ));
    assert!(matches!(
        bad(vec![f64::NAN], vec![Fluid; 2]),
        PhysicsError::InvalidParam { field: microbot_physics::PhysicsParam::Boundaries, .. }
    ));
    assert!(matches!(bad(vec![0.0], vec![Fluid; 3]), PhysicsError::LengthMismatch { .. }));
    let err = Simulator::new(
        p,
        Medium::Interface { boundaries: vec![], regions: vec![Fluid], coefficients: vec![1.0; 2] },
        3,
    )
    .unwrap_err();
    assert!(err.to_string().contains("coefficients"), "{err}");
}
