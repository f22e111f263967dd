//! Flows and noise in the plane ([`super::surroundings`]).

use approx::{assert_abs_diff_eq, assert_relative_eq};
use proptest::prelude::*;

use super::*;
use crate::{Contact, Flow};

fn params() -> RobotValidParams {
    RobotValidParams::default()
}

fn fluid() -> PlanarSwimmer {
    PlanarSwimmer::new(params(), PlanarMedium::Viscous(Pairwise::Oseen), 3, DEFAULT_JOINT_MAX).unwrap()
}

fn robot(joint: f64) -> Linkage {
    Linkage::new([0.3, -0.2], 0.4, &[0.9, 0.75], &[joint], &params(), DEFAULT_JOINT_MAX).unwrap()
}

/// A swimming, turning gait: the rates of step `t`.
fn gait(t: usize) -> ([f64; 2], [f64; 1]) {
    let t = t as f64;
    ([(0.9 * t).sin(), (0.9 * t + 1.3).cos()], [0.8 * (0.5 * t).sin()])
}

/// `k_BT = 0` is no noise: the same steps, bit for bit, whatever the seed.
#[test]
fn zero_temperature_is_the_deterministic_step() {
    let (mut a, mut b) = (robot(0.3), robot(0.3));
    let mut cold = fluid().with_thermal_noise(0.0, 99).unwrap();
    let mut plain = fluid();
    for t in 0..50 {
        let (l, j) = gait(t);
        assert_eq!(cold.step(&mut a, &l, &j).unwrap(), plain.step(&mut b, &l, &j).unwrap());
    }
    assert_eq!(a, b);
}

/// On the substrate the contact is athermal: a noisy swimmer crawls as a quiet one, bit for bit.
#[test]
fn a_substrate_step_is_athermal() {
    let ground =
        || PlanarSwimmer::new(params(), PlanarMedium::Friction { coefficients: vec![1.0; 3] }, 3, DEFAULT_JOINT_MAX);
    let (mut noisy, mut quiet) = (ground().unwrap().with_thermal_noise(0.05, 3).unwrap(), ground().unwrap());
    let (mut a, mut b) = (robot(0.3), robot(0.3));
    for t in 0..30 {
        let (l, j) = gait(t);
        assert_eq!(noisy.step(&mut a, &l, &j).unwrap(), quiet.step(&mut b, &l, &j).unwrap());
    }
}

/// A uniform flow carries the robot by exactly its integral and turns it not at all: with a
/// constant flow the run is the flow-free run shifted by `U t e(φ)` (to 1e-12), the headings and
/// shapes bit for bit the same, and each step reports the advection; an oscillatory flow of zero
/// mean leaves the robot where the flow-free one is after each whole period.
#[test]
fn a_uniform_flow_carries_the_robot_and_turns_it_not() {
    let phi = 2.2f64;
    let e = [phi.cos(), phi.sin()];
    let mut plain = fluid();
    let mut constant = fluid().with_flow(Flow::Constant { speed: 0.35 }, phi).unwrap();
    let period = 2.0; // 20 steps of Δt = 0.1
    let swing = Flow::Oscillatory { mean: 0.0, amplitude: 0.6, period, phase: 0.4 };
    let mut oscillating = fluid().with_flow(swing, phi).unwrap();
    let (mut a, mut b, mut c) = (robot(0.3), robot(0.3), robot(0.3));
    let mut swung = 0.0f64;
    for t in 0..60 {
        let (l, j) = gait(t);
        let sa = plain.step(&mut a, &l, &j).unwrap();
        let sb = constant.step(&mut b, &l, &j).unwrap();
        let sc = oscillating.step(&mut c, &l, &j).unwrap();
        assert_eq!((sb.turn, sc.turn), (sa.turn, sa.turn));
        for k in 0..2 {
            assert_abs_diff_eq!(sb.advection[k], 0.35 * 0.1 * e[k], epsilon = 1e-15);
            assert_abs_diff_eq!(sb.displacement[k] - sb.advection[k], sa.displacement[k], epsilon = 1e-13);
            let shift = 0.35 * 0.1 * (t + 1) as f64 * e[k];
            assert_abs_diff_eq!(b.origin[k], a.origin[k] + shift, epsilon = 1e-12);
        }
        swung = swung.max((c.origin[0] - a.origin[0]).hypot(c.origin[1] - a.origin[1]));
        if (t + 1) % 20 == 0 {
            assert_abs_diff_eq!(c.origin[0], a.origin[0], epsilon = 1e-12);
            assert_abs_diff_eq!(c.origin[1], a.origin[1], epsilon = 1e-12);
        }
        assert_eq!((b.heading, b.lengths(), b.joints()), (a.heading, a.lengths(), a.joints()));
    }
    assert!(swung > 0.1, "the swing carried the robot away in between: {swung}");
}

/// The flow reads the linkage's clock: a robot started at `t_0` feels what a robot that has
/// stepped up to `t_0` feels next (a telegraph flow, whose flips are a function of the seed).
#[test]
fn the_flow_is_read_at_the_linkage_clock() {
    let flow = Flow::Telegraph { speed: 0.4, rate: 1.5, seed: 11 };
    let mut early = fluid().with_flow(flow.clone(), 0.7).unwrap();
    let mut late = fluid().with_flow(flow, 0.7).unwrap();
    let mut a = robot(0.0);
    for _ in 0..37 {
        early.step(&mut a, &[0.0, 0.0], &[0.0]).unwrap();
    }
    assert_abs_diff_eq!(a.time(), 3.7, epsilon = 1e-12);
    let mut b = robot(0.0).at_time(a.time()).unwrap();
    let next_a = early.step(&mut a, &[0.0, 0.0], &[0.0]).unwrap().advection;
    let next_b = late.step(&mut b, &[0.0, 0.0], &[0.0]).unwrap().advection;
    assert_eq!(next_a, next_b);
}

/// What the plane does not take is refused by name: a flow outside the viscous fluid, a
/// straining flow, a direction that is not a number, a flow the chain would refuse, a negative or
/// infinite temperature, the rigid mobility of a substrate.
#[test]
fn hostile_surroundings_are_refused_by_name() {
    let p = params();
    let shore = PlanarMedium::Interface {
        region: Region::HalfPlane { normal: [1.0, 0.0], offset: 0.0 },
        inside: Contact::Substrate,
        outside: Contact::Fluid,
        coefficients: vec![1.0; 3],
        pairwise: Pairwise::Oseen,
    };
    let mixed = PlanarMedium::Mixed {
        contacts: vec![Contact::Fluid, Contact::Substrate, Contact::Fluid],
        coefficients: vec![1.0; 3],
        pairwise: Pairwise::Oseen,
    };
    let flow = Flow::Constant { speed: 0.1 };
    for medium in [shore, mixed, PlanarMedium::Friction { coefficients: vec![1.0; 3] }] {
        let name = medium.name();
        let err =
            PlanarSwimmer::new(p, medium, 3, DEFAULT_JOINT_MAX).unwrap().with_flow(flow.clone(), 0.0).unwrap_err();
        assert!(err.to_string().contains("viscous fluid") && err.to_string().contains(name), "{err}");
    }
    let err = fluid().with_flow(Flow::Extensional { strain_rate: 0.1 }, 0.0).unwrap_err();
    assert!(err.to_string().contains("extensional"), "{err}");
    assert!(fluid().with_flow(flow, f64::NAN).unwrap_err().to_string().contains("direction"));
    let wild = Flow::Oscillatory { mean: 0.0, amplitude: 0.1, period: -1.0, phase: 0.0 };
    assert!(fluid().with_flow(wild, 0.0).unwrap_err().to_string().contains("period"));
    for kt in [-1e-3, f64::INFINITY, f64::NAN] {
        assert!(fluid().with_thermal_noise(kt, 0).unwrap_err().to_string().contains("kt"), "{kt}");
    }
    let mut ground =
        PlanarSwimmer::new(p, PlanarMedium::Friction { coefficients: vec![1.0; 3] }, 3, DEFAULT_JOINT_MAX).unwrap();
    assert!(ground.rigid_mobility(&[1.0, 1.0], &[0.0]).unwrap_err().to_string().contains("friction"));
    assert!(fluid().rigid_mobility(&[1.0, 1.0], &[]).is_err());
}

/// A straight robot's rigid mobility along its axis is the chain's `1 / (1ᵀ K 1)` (the 1D
/// diffusivity over `k_BT`) to 1e-12, and the axis decouples from the sideways motion and the
/// turn.
#[test]
fn a_straight_robots_axial_mobility_is_the_chains() {
    let r = params().radius();
    for (l1, l2) in [(1.0, 1.0), (0.7, 0.95), (0.6, 0.6), (1.0, 0.8)] {
        let m = fluid().rigid_mobility(&[l1, l2], &[0.0]).unwrap();
        let (y, _) = crate::oseen::resistance3(l1, l2, [0.0; 3], r);
        assert_relative_eq!(m[0][0], 1.0 / (y[0] + y[1] + y[2]), max_relative = 1e-12);
        assert_abs_diff_eq!(m[0][1], 0.0, epsilon = 1e-14);
        assert_abs_diff_eq!(m[0][2], 0.0, epsilon = 1e-14);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// The rigid mobility is symmetric positive definite for every shape, with either pair
    /// interaction.
    #[test]
    fn the_rigid_mobility_is_positive_definite(l1 in 0.6f64..1.0, l2 in 0.6f64..1.0, beta in -2.0f64..2.0, rpy in any::<bool>()) {
        let pairwise = if rpy { Pairwise::Rpy } else { Pairwise::Oseen };
        let mut sw = PlanarSwimmer::new(params(), PlanarMedium::Viscous(pairwise), 3, DEFAULT_JOINT_MAX).unwrap();
        let m = sw.rigid_mobility(&[l1, l2], &[beta]).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                prop_assert_eq!(m[i][j], m[j][i]);
            }
        }
        let d1 = m[0][0];
        let d2 = m[0][0] * m[1][1] - m[0][1] * m[0][1];
        let d3 = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[1][2]) - m[0][1] * (m[0][1] * m[2][2] - m[1][2] * m[0][2])
            + m[0][2] * (m[0][1] * m[1][2] - m[1][1] * m[0][2]);
        prop_assert!(d1 > 0.0 && d2 > 0.0 && d3 > 0.0, "{m:?}");
    }

    /// Noise keeps frame invariance: the same seed from a robot turned by `α` about the origin
    /// gives the same path turned by `α` (to 1e-12), in a flow turned by `α` too.
    #[test]
    fn a_noisy_path_turns_with_its_start(alpha in -3.0f64..3.0, seed in 0u64..1000) {
        let phi = 0.9;
        let mk = |turn: f64| fluid().with_thermal_noise(0.02, seed).unwrap().with_flow(Flow::Constant { speed: 0.2 }, phi + turn).unwrap();
        let (mut one, mut two) = (mk(0.0), mk(alpha));
        let mut a = robot(0.5);
        let (s, c) = alpha.sin_cos();
        let o = a.origin;
        let mut b = Linkage::new([c * o[0] - s * o[1], s * o[0] + c * o[1]], a.heading + alpha, a.lengths(), a.joints(), &params(), DEFAULT_JOINT_MAX).unwrap();
        for t in 0..25 {
            let (l, j) = gait(t);
            one.step(&mut a, &l, &j).unwrap();
            two.step(&mut b, &l, &j).unwrap();
        }
        prop_assert!((b.heading - a.heading - alpha).abs() < 1e-12);
        for (p, q) in a.positions().iter().zip(b.positions()) {
            prop_assert!((q[0] - (c * p[0] - s * p[1])).abs() < 1e-12 && (q[1] - (s * p[0] + c * p[1])).abs() < 1e-12);
        }
    }
}

/// The statistics of a rigid robot's Brownian motion, from 2000 robots of 200 steps at
/// `D_θ t = 1`: the heading's variance is `2 D_θ t`, `D_θ = k_BT M_θθ` (exact for a rigid shape:
/// its kicks do not depend on the heading), and the mean of sphere 1 relaxes towards the centre
/// of mobility `r_c = ẑ × m / M_θθ`, `E[X(t) − X(0)] = (1 − e^{−D_θ t}) R(θ_0) r_c` — the Itô
/// drift's doing (without it the mean would not move). Both within five standard errors of the
/// estimate.
#[test]
fn a_rigid_robot_diffuses_as_the_langevin_equation_says() {
    let (robots, steps) = (2000, 200);
    let joint = 1.2;
    let m = fluid().rigid_mobility(&[0.9, 0.75], &[joint]).unwrap();
    let dt = params().dt();
    let kt = 1.0 / (m[2][2] * dt * steps as f64); // D_θ t = 1
    let dtheta_t = kt * m[2][2] * dt * steps as f64;
    let rc = [-m[1][2] / m[2][2], m[0][2] / m[2][2]];
    assert!(rc[0].hypot(rc[1]) > 0.2, "a bent robot's sphere 1 is off its centre of mobility: {rc:?}");
    let start = robot(joint);
    let (s0, c0) = start.heading.sin_cos();
    let expect =
        [(1.0 - (-dtheta_t).exp()) * (c0 * rc[0] - s0 * rc[1]), (1.0 - (-dtheta_t).exp()) * (s0 * rc[0] + c0 * rc[1])];
    let (mut sum, mut sq, mut turn, mut turn_sq) = ([0.0; 2], [0.0; 2], 0.0, 0.0);
    for seed in 0..robots {
        let mut sw = fluid().with_thermal_noise(kt, seed).unwrap();
        let mut r = start.clone();
        for _ in 0..steps {
            sw.step(&mut r, &[0.0, 0.0], &[0.0]).unwrap();
        }
        for k in 0..2 {
            let d = r.origin[k] - start.origin[k];
            sum[k] += d;
            sq[k] += d * d;
        }
        let h = r.heading - start.heading;
        turn += h;
        turn_sq += h * h;
    }
    let n = robots as f64;
    let mut errors = [0.0; 2];
    for k in 0..2 {
        let mean = sum[k] / n;
        let se = ((sq[k] / n - mean * mean) / n).sqrt();
        errors[k] = se;
        assert!((mean - expect[k]).abs() < 5.0 * se, "axis {k}: mean {mean} against {} (se {se})", expect[k]);
    }
    let (drift, error) = (expect[0].hypot(expect[1]), errors[0].hypot(errors[1]));
    assert!(drift > 5.0 * error, "the test resolves the drift: {drift} against a standard error of {error}");
    let var = turn_sq / n - (turn / n).powi(2);
    let se = var * (2.0 / n).sqrt();
    assert!((var - 2.0 * dtheta_t).abs() < 5.0 * se, "heading variance {var} against {} (se {se})", 2.0 * dtheta_t);
}
