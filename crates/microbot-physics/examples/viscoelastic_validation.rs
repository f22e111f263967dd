//! The Jeffreys medium against its small-amplitude theory: prints the tables of
//! docs/physics.md §9 (`cargo run --release -p microbot-physics --example viscoelastic_validation`).

use microbot_physics::stroke::HarmonicStroke;
use microbot_physics::viscoelastic::complex_viscosity;
use microbot_physics::{Chain, Medium, PhysicsError, RobotParams, Simulator};
use std::f64::consts::{FRAC_PI_2, TAU};

const BETA: f64 = 0.3;
const PERIOD: f64 = 2.0;

fn stroke(d: [f64; 2], phi: [f64; 2]) -> Result<HarmonicStroke, PhysicsError> {
    HarmonicStroke::new(vec![0.8; 2], d.to_vec(), phi.to_vec(), PERIOD)
}

fn main() -> Result<(), PhysicsError> {
    let params = RobotParams::default();
    let valid = params.check()?;
    let lambda = PERIOD / TAU; // ωλ = 1
    let mucus = |lambda: f64| Medium::Viscoelastic { beta: BETA, relaxation_time: lambda, substeps: 4 };
    let ng = stroke([0.02, 0.02], [FRAC_PI_2, 0.0])?;
    let reciprocal = stroke([0.03, 0.01], [0.0, 0.0])?;
    let equal = stroke([0.02, 0.02], [0.0, 0.0])?;
    println!("# Viscoelastic medium: measured against the small-amplitude formula\n");
    println!("Command: `cargo run --release -p microbot-physics --example viscoelastic_validation`.");
    println!("Three spheres, R = 0.1, ℓ = 0.8, period {PERIOD}, 200 steps per period; Jeffreys β = {BETA}, ωλ = 1;");
    println!("mean centroid velocity over 4 periods after 10 (Newtonian: 2 periods from the start).\n");
    println!("| stroke | medium | predicted | measured | measured / predicted − 1 |");
    println!("|---|---|---|---|---|");
    let ve = complex_viscosity(BETA, lambda, ng.omega());
    for (name, s) in [
        ("Najafi–Golestanian d = (0.02, 0.02), φ1 − φ2 = π/2", &ng),
        ("reciprocal d = (0.03, 0.01), in phase", &reciprocal),
        ("equal amplitudes d = (0.02, 0.02), in phase", &equal),
    ] {
        for (medium, m, eta, warm, measure) in
            [("Newtonian", Medium::Viscous, (1.0, 0.0), 0, 2), ("Jeffreys", mucus(lambda), ve, 10, 4)]
        {
            let p = s.predicted(&valid, eta)?;
            let v = s.mean_velocity(&params, m, 200, warm, measure)?;
            let rel = if p.abs() < 1e-15 {
                "— (predicted 0 by symmetry)".to_string()
            } else {
                format!("{:+.2e}", v / p - 1.0)
            };
            println!("| {name} | {medium} | {p:.6e} | {v:.6e} | {rel} |");
        }
    }
    println!("\n## Convergence in the step (Najafi–Golestanian stroke, Jeffreys)\n");
    println!("| steps per period | Δt | measured | change from the coarser | ratio of changes |");
    println!("|---|---|---|---|---|");
    let (mut prev, mut prev_change) = (None::<f64>, None::<f64>);
    for steps in [25, 50, 100, 200, 400] {
        let v = ng.mean_velocity(&params, mucus(lambda), steps, 10, 4)?;
        let change = prev.map(|p| v - p);
        let ratio = match (prev_change, change) {
            (Some(a), Some(b)) => format!("{:.2}", a / b),
            _ => "—".into(),
        };
        let ch = change.map_or("—".into(), |c| format!("{c:+.3e}"));
        println!("| {steps} | {:.4} | {v:.8e} | {ch} | {ratio} |", PERIOD / steps as f64);
        prev = Some(v);
        prev_change = change;
    }
    println!("\n## The reciprocal stroke against the Deborah number De = λ/T\n");
    println!("| De | ωλ | η' | η'' | predicted | measured | measured / predicted − 1 |");
    println!("|---|---|---|---|---|---|---|");
    for de in [0.01, 0.03, 0.1, 0.16, 0.3, 1.0, 3.0, 10.0] {
        let l = de * PERIOD;
        let eta = complex_viscosity(BETA, l, reciprocal.omega());
        let p = reciprocal.predicted(&valid, eta)?;
        let warm = (10.0 * l / PERIOD).ceil() as usize + 10;
        let v = reciprocal.mean_velocity(&params, mucus(l), 200, warm, 4)?;
        println!(
            "| {de} | {:.3} | {:.4} | {:.4} | {p:.6e} | {v:.6e} | {:+.2e} |",
            reciprocal.omega() * l,
            eta.0,
            eta.1,
            v / p - 1.0
        );
    }
    println!("\n## The Najafi–Golestanian stroke at the learned gait's period (docs/studies.md §9)\n");
    println!("ℓ = 0.8, d = (0.2, 0.2), φ1 − φ2 = π/2, T = 1.2 (12 steps of Δt = 0.1), the learned gait's period and");
    println!(
        "amplitude; the formula's speed and the simulated one (12 chords per period, 20 periods after 20 + 10 De),"
    );
    println!(
        "each over the Newtonian speed of the same kind (formula: η'; the elastic term vanishes for equal amplitudes).\n"
    );
    println!("| β | De | ωλ | η' | η'' | formula V / V_N | simulated V / V_N |");
    println!("|---|---|---|---|---|---|---|");
    let big = HarmonicStroke::new(vec![0.8; 2], vec![0.2; 2], vec![FRAC_PI_2, 0.0], 1.2)?;
    let newton_formula = big.predicted(&valid, (1.0, 0.0))?;
    let newton_sim = big.mean_velocity(&params, Medium::Viscous, 12, 0, 20)?;
    for beta in [0.1, 0.5] {
        for de in [0.1, 0.3, 1.0, 3.0, 10.0] {
            let l = de * 1.2;
            let eta = complex_viscosity(beta, l, big.omega());
            let f = big.predicted(&valid, eta)? / newton_formula;
            let medium = Medium::Viscoelastic { beta, relaxation_time: l, substeps: 4 };
            let v = big.mean_velocity(&params, medium, 12, 20 + (10.0 * de) as usize, 20)? / newton_sim;
            println!("| {beta} | {de} | {:.3} | {:.4} | {:.4} | {f:.4} | {v:.4} |", big.omega() * l, eta.0, eta.1);
        }
    }
    println!("\n## Substeps at the robot's Δt = 0.1\n");
    println!("Square gait (contract L1, contract L2, extend L1, extend L2; four steps each), 160 steps from (1, 1):");
    println!("displacement with 256 substeps, and the relative error of fewer.\n");
    println!("| λ | β | displacement (256) | 1 | 2 | 4 (default) | 8 |");
    println!("|---|---|---|---|---|---|---|");
    let square = [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
    for l in [0.01, 0.05, 0.3, 1.0, 3.0] {
        for beta in [0.1, 0.5] {
            let run = |substeps: usize| -> Result<f64, PhysicsError> {
                let medium = Medium::Viscoelastic { beta, relaxation_time: l, substeps };
                let mut sim = Simulator::new(valid, medium, 3)?;
                let mut c = Chain::from_arms(0.0, &[1.0, 1.0], &valid)?;
                let mut x = 0.0;
                for k in 0..160 {
                    x += sim.step(&mut c, &square[(k / 4) % 4])?.reward;
                }
                Ok(x)
            };
            let exact = run(256)?;
            let errs: Vec<String> = [1, 2, 4, 8]
                .iter()
                .map(|&s| run(s).map(|x| format!("{:+.1e}", x / exact - 1.0)))
                .collect::<Result<_, _>>()?;
            println!("| {l} | {beta} | {exact:.6} | {} |", errs.join(" | "));
        }
    }
    Ok(())
}
