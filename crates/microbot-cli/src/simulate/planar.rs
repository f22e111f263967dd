//! `microbot simulate --planar`: a linkage of spheres in the plane, swimming or crawling
//! (`microbot_physics::planar`), through a table of length and joint rates.
//!
//! Input: a CSV with header `a1,…,a(N−1),w2,…,w(N−1)` (the arm length rates, then the joint
//! rates), one row per action step. Output: a CSV with header
//! `step,x1,y1,…,xN,yN,heading,L1,…,L(N−1),b2,…,b(N−1),dx,dy,turn` — the spheres' positions, arm
//! 1's heading, the shape, and the step's centroid displacement and turn — the initial state as
//! step 0, then one row per action; floats in Rust's shortest round-trip form.

use std::fmt::Write as _;

use microbot_physics::RobotParams;
use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage, Pairwise, PlanarMedium, PlanarSwimmer};

use super::{MediumChoice, SimulateError};
use crate::csvio::Table;

/// What `simulate --planar` needs besides the action table.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarSpec {
    /// `viscous` or `friction`.
    pub medium: MediumChoice,
    /// The pair interaction in the fluid.
    pub pairwise: Pairwise,
    /// Sphere radius (default: the paper's 0.1).
    pub radius: Option<f64>,
    /// Per-sphere friction coefficients (default 1 each).
    pub friction: Option<Vec<f64>>,
    /// Initial arm lengths.
    pub init: Vec<f64>,
    /// Initial joint angles (default straight).
    pub joints: Option<Vec<f64>>,
}

/// Runs the simulation and returns the output CSV (nothing is written unless every step
/// succeeded).
///
/// ```
/// use microbot_cli::simulate::planar::{planar_csv, PlanarSpec};
/// use microbot_cli::simulate::MediumChoice;
/// use microbot_physics::planar::Pairwise;
/// let spec = PlanarSpec { medium: MediumChoice::Viscous, pairwise: Pairwise::Oseen, radius: None, friction: None, init: vec![1.0, 1.0], joints: None };
/// let actions = microbot_cli::csvio::parse_table("a1,a2,w2\n0,0,1\n", "actions").unwrap();
/// let out = planar_csv(&spec, &actions).unwrap();
/// assert!(out.starts_with("step,x1,y1,x2,y2,x3,y3,heading,L1,L2,b2,dx,dy,turn\n0,0,0,1,0,2,0,0,1,1,0,0,0,0\n1,"));
/// ```
pub fn planar_csv(spec: &PlanarSpec, actions: &Table) -> Result<String, SimulateError> {
    let n = spec.init.len() + 1;
    let mut out = String::from("step");
    for i in 1..=n {
        let _ = write!(out, ",x{i},y{i}");
    }
    out.push_str(",heading");
    for i in 1..n {
        let _ = write!(out, ",L{i}");
    }
    for i in 2..n {
        let _ = write!(out, ",b{i}");
    }
    out.push_str(",dx,dy,turn\n");
    walk(spec, actions, |k, link, d, turn| row(&mut out, k, link, d, turn))?;
    Ok(out)
}

/// Steps the linkage of `spec` through `actions` (their header checked, as [`planar_csv`]
/// reads them): `each(k, linkage, displacement, turn)` sees the start (`k = 0`, no motion),
/// then the linkage after each step `k`. Returns the swimmer it stepped with.
pub fn walk(
    spec: &PlanarSpec,
    actions: &Table,
    mut each: impl FnMut(usize, &Linkage, [f64; 2], f64),
) -> Result<PlanarSwimmer, SimulateError> {
    let (mut sw, mut link) = build(spec)?;
    let n = spec.init.len() + 1;
    let expected: Vec<String> = (1..n).map(|i| format!("a{i}")).chain((2..n).map(|i| format!("w{i}"))).collect();
    if actions.header != expected {
        return Err(SimulateError::Header {
            expected: expected.join(","),
            found: experiments::text::abbreviated(&actions.header.join(",")),
        });
    }
    each(0, &link, [0.0, 0.0], 0.0);
    for (k, (rates, &line)) in actions.rows.iter().zip(&actions.lines).enumerate() {
        let (lengths, joint_rates) = rates.split_at(n - 1);
        let step = sw.step(&mut link, lengths, joint_rates).map_err(|error| SimulateError::Step { line, error })?;
        each(k + 1, &link, step.displacement, step.turn);
    }
    Ok(sw)
}

/// The swimmer and the linkage of `spec` (its options checked: what `simulate --planar` reports
/// before it reads the actions).
pub fn build(spec: &PlanarSpec) -> Result<(PlanarSwimmer, Linkage), SimulateError> {
    let n = spec.init.len() + 1;
    let mut raw = RobotParams::default();
    if let Some(r) = spec.radius {
        raw.radius = r;
    }
    let params = raw.check()?;
    let medium = match spec.medium {
        MediumChoice::Viscous if spec.friction.is_some() => {
            return Err(SimulateError::Usage("--friction is not meaningful with --medium viscous".into()));
        }
        MediumChoice::Viscous => PlanarMedium::Viscous(spec.pairwise),
        MediumChoice::Friction => {
            PlanarMedium::Friction { coefficients: spec.friction.clone().unwrap_or_else(|| vec![1.0; n]) }
        }
        other => {
            let name = format!("{other:?}").to_lowercase();
            return Err(SimulateError::Usage(format!(
                "--planar: --medium {name} is not planar yet (viscous or friction)"
            )));
        }
    };
    let joints = spec.joints.clone().unwrap_or_else(|| vec![0.0; n.saturating_sub(2)]);
    let sw = PlanarSwimmer::new(params, medium, n, DEFAULT_JOINT_MAX)?;
    let link = Linkage::new([0.0, 0.0], 0.0, &spec.init, &joints, &params, DEFAULT_JOINT_MAX)?;
    Ok((sw, link))
}

fn row(out: &mut String, step: usize, link: &Linkage, d: [f64; 2], turn: f64) {
    let _ = write!(out, "{step}");
    for p in link.positions() {
        let _ = write!(out, ",{},{}", p[0], p[1]);
    }
    let _ = write!(out, ",{}", link.heading);
    for l in link.lengths().iter().chain(link.joints()) {
        let _ = write!(out, ",{l}");
    }
    let _ = writeln!(out, ",{},{},{turn}", d[0], d[1]);
}
