//! `microbot simulate` as a user runs it: output format, and one-line errors on bad input.

mod common;
use common::microbot;

/// The contraction wave on friction crawls 0.4 in 12 steps; the output has the documented
/// header, a step-0 row and one row per action, and re-reads exactly.
#[test]
fn simulate_prints_every_step_in_round_trip_form() {
    let mut actions = String::from("a1,a2\n");
    for _ in 0..4 {
        actions.push_str("-1,0\n");
    }
    for _ in 0..4 {
        actions.push_str("1,-1\n");
    }
    for _ in 0..4 {
        actions.push_str("0,1\n");
    }
    let (code, out, err) = microbot(&["simulate", "--medium", "friction", "--init", "1,1", "--actions", "-"], &actions);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "step,x1,x2,x3,L1,L2,reward");
    assert_eq!(lines[1], "0,0,1,2,1,1,0");
    assert_eq!(lines.len(), 14);
    let last: Vec<f64> = lines[13].split(',').map(|c| c.parse().unwrap()).collect();
    let centroid = (last[1] + last[2] + last[3]) / 3.0;
    approx::assert_abs_diff_eq!(centroid - 1.0, 0.4, epsilon = 1e-12);
    let total: f64 = lines[2..].iter().map(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap()).sum();
    approx::assert_abs_diff_eq!(total, 0.4, epsilon = 1e-12);
}

/// Four spheres in a mixed medium: N follows from --init, contacts and friction are per sphere.
#[test]
fn simulate_mixed_medium_with_four_spheres() {
    let (code, out, err) = microbot(
        &[
            "simulate",
            "--medium",
            "mixed",
            "--contacts",
            "f,s,b,f",
            "--friction",
            "0.2,0.2,0.3,1",
            "--init",
            "0.8,0.8,0.8",
            "--actions",
            "-",
        ],
        "a1,a2,a3\n1,-1,0.5\n",
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("step,x1,x2,x3,x4,L1,L2,L3,reward\n"));
    assert_eq!(out.lines().count(), 3);
}

/// Every kind of bad input gives exactly one line on standard error naming the problem, no
/// standard output, and a non-zero exit.
#[test]
fn bad_input_is_one_line_and_non_zero() {
    let cases: [(&[&str], &str, &str); 10] = [
        // A negative number after its flag is the flag's value, rejected for its range.
        (
            &["simulate", "--medium", "viscous", "--radius", "-0.1", "--init", "1,1", "--actions", "-"],
            "a1,a2\n",
            "radius",
        ),
        (
            &["simulate", "--medium", "friction", "--friction", "-1,1,1", "--init", "1,1", "--actions", "-"],
            "a1,a2\n",
            "friction coefficients must be finite and > 0, got -1",
        ),
        (&["simulate", "--medium", "water", "--init", "1,1", "--actions", "-"], "a1,a2\n", "water"),
        (&["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "-"], "a1\n0\n", "expected columns a1,a2"),
        (
            &["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "-"],
            "a1,a2\n0,zero\n",
            "line 2, column `a2`",
        ),
        (&["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "-"], "a1,a2\n0,1\n0\n", "line 3"),
        (&["simulate", "--medium", "viscous", "--init", "1,1.3", "--actions", "-"], "a1,a2\n", "arm 2 has length 1.3"),
        (
            &["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "/no/such/file.csv"],
            "",
            "/no/such/file.csv",
        ),
        (&["simulate", "--medium", "mixed", "--init", "1,1", "--actions", "-"], "a1,a2\n", "--contacts"),
        (
            &["simulate", "--medium", "friction", "--friction", "1,1", "--init", "1,1", "--actions", "-"],
            "a1,a2\n",
            "coefficients",
        ),
    ];
    for (args, stdin, needle) in cases {
        assert_refused(args, stdin, needle);
    }
}

/// `microbot ARGS` with `stdin` fails with one line naming `needle`, prints nothing and does not
/// panic.
fn assert_refused(args: &[&str], stdin: &str, needle: &str) {
    let (code, out, err) = microbot(args, stdin);
    assert_ne!(code, 0, "{args:?}");
    assert!(out.is_empty(), "{args:?} printed {out}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: `{err}` lacks `{needle}`");
    assert!(!err.contains("panicked"));
}

/// Brownian noise (`--kt`, viscous medium): `--kt 0` prints exactly the deterministic output; with
/// noise the arm columns are unchanged, every sphere moves by the same random amount, the same
/// seed repeats the output and another seed changes it.
#[test]
fn simulate_with_brownian_noise() {
    let actions = "a1,a2\n-1,0\n0,-1\n1,0\n0,1\n0,0\n0,0\n";
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "-"];
        args.extend_from_slice(extra);
        let (code, out, err) = microbot(&args, actions);
        assert_eq!(code, 0, "{err}");
        out
    };
    let rows = |out: &str| -> Vec<Vec<f64>> {
        out.lines().skip(1).map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect()
    };
    let plain = run(&[]);
    assert_eq!(run(&["--kt", "0"]), plain);
    let noisy = run(&["--kt", "0.01", "--noise-seed", "3"]);
    assert_eq!(run(&["--kt", "0.01", "--noise-seed", "3"]), noisy);
    assert_ne!(run(&["--kt", "0.01", "--noise-seed", "4"]), noisy);
    let (p, q) = (rows(&plain), rows(&noisy));
    for (a, b) in p.iter().zip(&q).skip(1) {
        assert_eq!(a[4..6], b[4..6], "arm lengths follow the rates");
        let shift = b[1] - a[1];
        assert!(shift != 0.0);
        for i in 1..3 {
            approx::assert_abs_diff_eq!(b[1 + i] - a[1 + i], shift, epsilon = 1e-12);
        }
    }
}

/// The viscoelastic medium and a flow from the command line: the stress and advection columns,
/// `reward − advection` equal to the same run without the flow, and hostile options refused in
/// one line.
#[test]
fn simulate_in_mucus_and_in_a_flow() {
    let actions = "a1,a2\n-1,0\n0,-1\n1,0\n0,1\n";
    let mucus = [
        "simulate",
        "--medium",
        "viscoelastic",
        "--beta",
        "0.3",
        "--relaxation-time",
        "0.5",
        "--init",
        "1,1",
        "--actions",
        "-",
    ];
    let (code, still, err) = microbot(&mucus, actions);
    assert_eq!(code, 0, "{err}");
    assert!(still.starts_with("step,x1,x2,x3,L1,L2,reward,sigma1,sigma2,sigma3\n"), "{still}");
    let mut flowing = mucus.to_vec();
    flowing.extend(["--flow", "kind = \"constant\", speed = 0.2"]);
    let (code, carried, err) = microbot(&flowing, actions);
    assert_eq!(code, 0, "{err}");
    assert!(carried.starts_with("step,x1,x2,x3,L1,L2,reward,advection,sigma1,sigma2,sigma3\n"), "{carried}");
    for (a, b) in still.lines().skip(2).zip(carried.lines().skip(2)) {
        let a: Vec<f64> = a.split(',').map(|c| c.parse().unwrap()).collect();
        let b: Vec<f64> = b.split(',').map(|c| c.parse().unwrap()).collect();
        approx::assert_abs_diff_eq!(b[6] - b[7], a[6], epsilon = 1e-14);
        approx::assert_abs_diff_eq!(b[7], 0.02, epsilon = 1e-15);
        assert_eq!(&a[7..], &b[8..], "the stresses do not see a uniform flow");
        assert!(a[7..].iter().any(|s| *s != 0.0));
    }
    // `simulate --medium M OPTIONS --init 1,1 --actions -`.
    let run = |medium: &str, options: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["simulate", "--medium", medium].map(String::from).to_vec();
        v.extend(options.iter().map(|o| o.to_string()));
        v.extend(["--init", "1,1", "--actions", "-"].map(String::from));
        v
    };
    let bad = [
        (run("viscoelastic", &["--beta", "1.5", "--relaxation-time", "1"]), "beta"),
        (run("viscoelastic", &["--beta", "0.5", "--relaxation-time", "-1"]), "relaxation_time"),
        (run("viscoelastic", &["--beta", "NaN", "--relaxation-time", "1"]), "beta"),
        (run("viscoelastic", &["--beta", "0.5"]), "--relaxation-time"),
        (run("friction", &["--flow", "kind = \"constant\", speed = 0.1"]), "a flow needs a fluid medium"),
        (run("viscous", &["--flow", "kind = \"vortex\""]), "--flow"),
        (run("viscous", &["--beta", "0.5"]), "only meaningful with --medium viscoelastic"),
    ];
    for (args, needle) in bad {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_refused(&args, "a1,a2\n", needle);
    }
}

/// `--planar`: the documented columns; a straight linkage moves as the chain on a line does (the
/// same x positions and rewards, y and heading 0); a bent stroke turns it; options that are not
/// planar yet, a joint beyond ±2π/3 and a header without the joint rates are refused in one line.
#[test]
fn simulate_planar_is_the_line_when_straight_and_turns_when_bent() {
    let line_actions = "a1,a2\n-1,0\n0,-1\n1,0\n0,1\n";
    let planar_actions = "a1,a2,w2\n-1,0,0\n0,-1,0\n1,0,0\n0,1,0\n";
    let (code, line, err) =
        microbot(&["simulate", "--medium", "viscous", "--init", "1,1", "--actions", "-"], line_actions);
    assert_eq!(code, 0, "{err}");
    let (code, plane, err) =
        microbot(&["simulate", "--planar", "--medium", "viscous", "--init", "1,1", "--actions", "-"], planar_actions);
    assert_eq!(code, 0, "{err}");
    let plane: Vec<&str> = plane.lines().collect();
    assert_eq!(plane[0], "step,x1,y1,x2,y2,x3,y3,heading,L1,L2,b2,dx,dy,turn");
    for (l, p) in line.lines().skip(1).zip(plane.iter().skip(1)) {
        let l: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
        let p: Vec<f64> = p.split(',').map(|c| c.parse().unwrap()).collect();
        for i in 0..3 {
            approx::assert_abs_diff_eq!(p[1 + 2 * i], l[1 + i], epsilon = 1e-12);
            approx::assert_abs_diff_eq!(p[2 + 2 * i], 0.0, epsilon = 1e-15);
        }
        approx::assert_abs_diff_eq!(p[11], l[6], epsilon = 1e-12); // dx is the reward
        assert_eq!((p[7], p[12], p[13]), (0.0, 0.0, 0.0));
    }
    let bent = "a1,a2,w2\n-1,0,0\n0,0,1\n1,0,0\n0,0,-1\n";
    for medium in [&["--medium", "viscous"][..], &["--medium", "friction", "--friction", "1,2,1"]] {
        let mut args = vec!["simulate", "--planar", "--init", "1,1", "--actions", "-"];
        args.extend(medium);
        let (code, out, err) = microbot(&args, bent);
        let medium = medium[1];
        assert_eq!(code, 0, "{medium}: {err}");
        let last: Vec<f64> = out.lines().last().unwrap().split(',').map(|c| c.parse().unwrap()).collect();
        assert!(last[7].abs() > 1e-4, "{medium}: a closed bent cycle turns the robot ({})", last[7]);
        assert_eq!(&last[8..11], &[1.0, 1.0, 0.0], "{medium}: back to its shape");
    }
    for (args, words) in [
        (vec!["--medium", "mixed", "--contacts", "f,s,b"], "not planar yet"),
        (vec!["--medium", "viscous", "--kt", "1e-4"], "not planar yet"),
        (vec!["--medium", "viscous", "--joints", "3"], "joint_angle"),
    ] {
        let mut all = vec!["simulate", "--planar", "--init", "1,1", "--actions", "-"];
        all.extend(args);
        let (code, _, err) = microbot(&all, planar_actions);
        assert_eq!(code, 1);
        assert!(err.contains(words) && err.lines().count() == 1, "{err}");
    }
    let (code, _, err) =
        microbot(&["simulate", "--planar", "--medium", "viscous", "--init", "1,1", "--actions", "-"], line_actions);
    assert_eq!(code, 1);
    assert!(err.contains("a1,a2,w2"), "{err}");
}
