//! Where a planar linkage is and what shape it has: the body frame of [`super`] (sphere 1 at the
//! origin, arm 1 along `x`) and the lab pose `(X, θ)`.

use crate::error::PhysicsParam;
use crate::{PhysicsError, RobotValidParams};

/// Where a planar linkage is and what shape it has.
#[derive(Debug, Clone, PartialEq)]
pub struct Linkage {
    /// Sphere 1's position `X` in the lab.
    pub origin: [f64; 2],
    /// Arm 1's direction `θ` in the lab (radians).
    pub heading: f64,
    pub(super) lengths: Vec<f64>,
    pub(super) joints: Vec<f64>,
    /// The clock a background flow reads: 0 (or what [`Linkage::at_time`] set) plus the time of
    /// every step taken.
    pub(super) time: f64,
}

impl Linkage {
    /// A linkage at `origin` with `heading`, arm `lengths` (`N − 1`, each in `[L_min, L_max]`) and
    /// `joints` (`N − 2`, each in `[−β_max, β_max]`).
    ///
    /// ```
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage};
    /// let p = RobotValidParams::default();
    /// let l = Linkage::new([0.0, 0.0], 0.0, &[1.0, 1.0], &[std::f64::consts::FRAC_PI_2], &p, DEFAULT_JOINT_MAX).unwrap();
    /// let s = l.positions();
    /// assert!((s[2][0] - 1.0).abs() < 1e-15 && (s[2][1] - 1.0).abs() < 1e-15); // an L shape
    /// assert!(Linkage::new([0.0, 0.0], 0.0, &[1.0, 1.0], &[3.0], &p, DEFAULT_JOINT_MAX).is_err());
    /// ```
    pub fn new(
        origin: [f64; 2],
        heading: f64,
        lengths: &[f64],
        joints: &[f64],
        params: &RobotValidParams,
        joint_max: f64,
    ) -> Result<Self, PhysicsError> {
        if lengths.len() < 2 {
            return Err(PhysicsError::TooFewSpheres { spheres: lengths.len() + 1 });
        }
        if joints.len() + 1 != lengths.len() {
            return Err(PhysicsError::LengthMismatch {
                what: "joints",
                expected: lengths.len() - 1,
                got: joints.len(),
            });
        }
        if !(origin.iter().all(|v| v.is_finite()) && heading.is_finite()) {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::Origin,
                reason: format!("origin and heading must be finite, got {origin:?}, {heading}"),
            });
        }
        params.check_arms(lengths)?;
        if let Some(b) = joints.iter().find(|b| !(b.is_finite() && b.abs() <= joint_max)) {
            return Err(PhysicsError::InvalidParam {
                field: PhysicsParam::JointAngle,
                reason: format!("joint angles must lie in [−{joint_max}, {joint_max}], got {b}"),
            });
        }
        Ok(Self { origin, heading, lengths: lengths.to_vec(), joints: joints.to_vec(), time: 0.0 })
    }

    /// The linkage's clock `t`: its start (0, or what [`Linkage::at_time`] set) plus the time of
    /// each step (`Δt`, or the part of it a cut-short step took).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The same linkage with its clock at `t` (a robot that starts a new episode in a flow that
    /// has been running since `t = 0`).
    ///
    /// ```
    /// use microbot_physics::RobotValidParams;
    /// use microbot_physics::planar::{DEFAULT_JOINT_MAX, Linkage};
    /// let p = RobotValidParams::default();
    /// let l = Linkage::new([0.0, 0.0], 0.0, &[1.0, 1.0], &[0.0], &p, DEFAULT_JOINT_MAX).unwrap();
    /// assert_eq!(l.clone().at_time(12.5).unwrap().time(), 12.5);
    /// assert!(l.at_time(f64::INFINITY).is_err());
    /// ```
    pub fn at_time(mut self, t: f64) -> Result<Self, PhysicsError> {
        self.time = crate::chain::check_clock(t)?;
        Ok(self)
    }

    /// Arm lengths `L_1 … L_{N−1}`.
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }

    /// Joint angles `β_2 … β_{N−1}` (joint `k` between arms `k − 1` and `k`).
    pub fn joints(&self) -> &[f64] {
        &self.joints
    }

    /// The spheres' positions in the lab.
    pub fn positions(&self) -> Vec<[f64; 2]> {
        body_points(&self.lengths, &self.joints).map(|b| self.to_lab(b)).collect()
    }

    /// The centroid of the spheres in the lab (no allocation).
    pub fn centroid(&self) -> [f64; 2] {
        let n = (self.lengths.len() + 1) as f64;
        let sum = body_points(&self.lengths, &self.joints).fold([0.0; 2], |a, b| [a[0] + b[0], a[1] + b[1]]);
        self.to_lab([sum[0] / n, sum[1] / n])
    }

    /// A body-frame point in the lab.
    fn to_lab(&self, b: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.heading.sin_cos();
        [self.origin[0] + c * b[0] - s * b[1], self.origin[1] + s * b[0] + c * b[1]]
    }
}

/// The body-frame positions `s_1 = 0, s_2, …, s_N` of the shape `(lengths, joints)`. (The
/// solver's [`body_shape`] walks the same chain fused with the velocities, which measured 1.5×
/// faster per step than building on this iterator.)
pub(super) fn body_points<'a>(lengths: &'a [f64], joints: &'a [f64]) -> impl Iterator<Item = [f64; 2]> + 'a {
    let mut phi = 0.0;
    std::iter::once([0.0, 0.0]).chain(lengths.iter().enumerate().scan([0.0, 0.0], move |p, (k, l)| {
        if k > 0 {
            phi += joints[k - 1];
        }
        let (s, c) = if k == 0 { (0.0, 1.0) } else { phi.sin_cos() };
        *p = [p[0] + l * c, p[1] + l * s];
        Some(*p)
    }))
}

/// Body-frame positions `s` of the shape `(lengths, joints)` and, if `velocities` is not empty,
/// their shape velocities `ṡ` for the rates `(length_rates, joint_rates)` (module documentation).
pub(super) fn body_shape(
    lengths: &[f64],
    joints: &[f64],
    length_rates: &[f64],
    joint_rates: &[f64],
    positions: &mut [[f64; 2]],
    velocities: &mut [[f64; 2]],
) {
    let (mut phi, mut phi_dot) = (0.0, 0.0);
    positions[0] = [0.0, 0.0];
    if !velocities.is_empty() {
        velocities[0] = [0.0, 0.0];
    }
    for k in 0..lengths.len() {
        if k > 0 {
            phi += joints[k - 1];
            if !velocities.is_empty() {
                phi_dot += joint_rates[k - 1];
            }
        }
        // Arm 1 lies along x: no trigonometry for it.
        let (s, c) = if k == 0 { (0.0, 1.0) } else { phi.sin_cos() };
        positions[k + 1] = [positions[k][0] + lengths[k] * c, positions[k][1] + lengths[k] * s];
        if !velocities.is_empty() {
            let (ld, l) = (length_rates[k], lengths[k]);
            velocities[k + 1] =
                [velocities[k][0] + ld * c - l * phi_dot * s, velocities[k][1] + ld * s + l * phi_dot * c];
        }
    }
}
