//! Physical units: where a real robot sits in the simulator's scaled units.
//!
//! The simulator works in the paper's scaled units (docs/physics.md): lengths in the fully
//! extended arm length `L`, velocities in the largest actuation rate `V_c`, times in `L/V_c`,
//! forces in `μ L V_c` (μ the fluid's dynamic viscosity) and so energies in `μ L² V_c`. A robot
//! of arm length `L` (m) driven at `V_c` (m/s) in a fluid of viscosity `μ` (Pa s) at temperature
//! `T` (K) therefore has
//!
//! * thermal energy `k_BT* = k_B T / (μ L² V_c)` — the `kt` of the configuration and of
//!   `microbot simulate --kt`;
//! * Reynolds number `Re = ρ V_c L / μ` (the simulator assumes `Re = 0`);
//! * Péclet number of one sphere `Pe = V_c L / D₀ = 6π R* / k_BT*`, `D₀ = k_BT / (6πμR)` its
//!   Stokes–Einstein diffusivity and `R* = R/L` its scaled radius;
//! * friction number `Fc* / (6π R*)`: a sliding threshold `Fc` (N) (scaled `Fc* = Fc/(μ L V_c)`)
//!   against the Stokes drag of one sphere at the actuation speed, `6πμ R V_c`.
//!
//! ```
//! use microbot_physics::units::{Fluid, Scales};
//! // A 10 µm robot in water, one arm length per second: μL²V_c = 10⁻¹⁸ J, k_BT* ≈ 4·10⁻³.
//! let s = Scales::new(Fluid::WATER, 10e-6, 10e-6).unwrap();
//! assert!((s.energy_unit() / 1.0e-18 - 1.0).abs() < 1e-12);
//! assert!((s.kt() - 4.047e-3).abs() < 1e-6);
//! assert!(s.reynolds() < 1e-3);
//! ```

use crate::PhysicsError;
use crate::error::PhysicsParam;

/// Boltzmann's constant, J/K (exact in the 2019 SI).
pub const BOLTZMANN: f64 = 1.380_649e-23;

/// A Newtonian fluid: its name, dynamic viscosity, density and temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid {
    /// What the tables call it.
    pub name: &'static str,
    /// Dynamic viscosity μ, Pa s.
    pub viscosity: f64,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Temperature T, K.
    pub temperature: f64,
}

impl Fluid {
    /// Water at 20 °C: μ = 1.0 mPa s, ρ = 998 kg/m³.
    pub const WATER: Fluid = Fluid { name: "water", viscosity: 1.0e-3, density: 998.0, temperature: 293.15 };
    /// A glycerol-like fluid at 20 °C: μ = 1 Pa s (a thousand times water's; pure glycerol is
    /// 1.4 Pa s), ρ = 1260 kg/m³.
    pub const GLYCEROL_LIKE: Fluid =
        Fluid { name: "glycerol-like", viscosity: 1.0, density: 1260.0, temperature: 293.15 };
}

/// The scales of one robot in one fluid, validated once ([`Scales::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    fluid: Fluid,
    arm_length: f64,
    speed: f64,
}

impl Scales {
    /// A robot of fully extended arm length `arm_length` (m) actuated at up to `speed` (m/s) in
    /// `fluid`; every value must be finite and positive.
    ///
    /// ```
    /// use microbot_physics::units::{Fluid, Scales};
    /// let e = Scales::new(Fluid::WATER, -1e-6, 1e-6).unwrap_err();
    /// assert_eq!(e.to_string(), "invalid parameter `arm_length`: must be finite and > 0, got -0.000001");
    /// ```
    pub fn new(fluid: Fluid, arm_length: f64, speed: f64) -> Result<Self, PhysicsError> {
        for (field, v) in [
            (PhysicsParam::Viscosity, fluid.viscosity),
            (PhysicsParam::Density, fluid.density),
            (PhysicsParam::Temperature, fluid.temperature),
            (PhysicsParam::ArmLength, arm_length),
            (PhysicsParam::Speed, speed),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PhysicsError::InvalidParam { field, reason: format!("must be finite and > 0, got {v}") });
            }
        }
        Ok(Self { fluid, arm_length, speed })
    }

    /// The fluid.
    pub fn fluid(&self) -> Fluid {
        self.fluid
    }
    /// The length unit `L`, m.
    pub fn length_unit(&self) -> f64 {
        self.arm_length
    }
    /// The time unit `L / V_c`, s (an action step is `Δt` of them).
    pub fn time_unit(&self) -> f64 {
        self.arm_length / self.speed
    }
    /// The force unit `μ L V_c`, N.
    pub fn force_unit(&self) -> f64 {
        self.fluid.viscosity * self.arm_length * self.speed
    }
    /// The energy unit `μ L² V_c`, J.
    pub fn energy_unit(&self) -> f64 {
        self.force_unit() * self.arm_length
    }
    /// The thermal energy in scaled units, `k_BT* = k_B T / (μ L² V_c)`.
    pub fn kt(&self) -> f64 {
        BOLTZMANN * self.fluid.temperature / self.energy_unit()
    }
    /// The Reynolds number `ρ V_c L / μ`.
    pub fn reynolds(&self) -> f64 {
        self.fluid.density * self.speed * self.arm_length / self.fluid.viscosity
    }
    /// The Péclet number of one sphere of scaled radius `radius` (`R/L`), `6π R* / k_BT*`.
    ///
    /// ```
    /// use microbot_physics::units::{Fluid, Scales};
    /// let s = Scales::new(Fluid::WATER, 10e-6, 10e-6).unwrap();
    /// assert!((s.peclet(0.1) - 6.0 * std::f64::consts::PI * 0.1 / s.kt()).abs() < 1e-9);
    /// ```
    pub fn peclet(&self, radius: f64) -> f64 {
        6.0 * std::f64::consts::PI * radius / self.kt()
    }
    /// A sliding threshold of `fc` newtons in scaled units, `Fc / (μ L V_c)`.
    pub fn friction(&self, fc: f64) -> f64 {
        fc / self.force_unit()
    }
    /// The arm length (m) at which this fluid's thermal energy is `kt` scaled units, the speed
    /// kept as `rate` arm lengths per second (`V_c = rate · L`, so `k_BT* ∝ 1/L³`).
    ///
    /// ```
    /// use microbot_physics::units::{Fluid, Scales};
    /// let l = Scales::arm_length_at(Fluid::WATER, 1.0, 5e-5);
    /// let s = Scales::new(Fluid::WATER, l, l).unwrap();
    /// assert!((s.kt() / 5e-5 - 1.0).abs() < 1e-12);
    /// ```
    pub fn arm_length_at(fluid: Fluid, rate: f64, kt: f64) -> f64 {
        (BOLTZMANN * fluid.temperature / (fluid.viscosity * rate * kt)).cbrt()
    }
}

/// The friction number `Fc* / (6π R*)`: a sphere's sliding threshold against its Stokes drag at
/// the actuation speed (the paper's `Fc* = 1`, `R* = 0.1` give 0.53).
///
/// ```
/// assert!((microbot_physics::units::friction_number(1.0, 0.1) - 0.5305).abs() < 1e-4);
/// ```
pub fn friction_number(fc: f64, radius: f64) -> f64 {
    fc / (6.0 * std::f64::consts::PI * radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The unit of energy is a force unit times a length unit, and k_BT* falls as 1/L³ when the
    /// robot is driven at a fixed number of arm lengths per second.
    #[test]
    fn thermal_energy_scales_as_the_inverse_cube_of_size_at_fixed_rate() {
        let at = |l: f64| Scales::new(Fluid::WATER, l, l).unwrap();
        assert_relative_eq!(at(1e-5).kt() / at(1e-4).kt(), 1000.0, max_relative = 1e-12);
        let s = at(3e-5);
        assert_relative_eq!(s.energy_unit(), s.force_unit() * 3e-5, max_relative = 1e-15);
        assert_relative_eq!(s.time_unit(), 1.0, max_relative = 1e-15);
    }

    /// The worked example of docs/units.md: water, L = 10 µm, V_c = 10 µm/s; μL²V_c = 10⁻¹⁸ J
    /// for μ = 1 mPa s, so k_BT* ≈ 4·10⁻³ (k_BT = 4.05·10⁻²¹ J at 20 °C).
    #[test]
    fn the_worked_example_of_water_at_ten_microns() {
        let s = Scales::new(Fluid::WATER, 10e-6, 10e-6).unwrap();
        assert_relative_eq!(s.energy_unit(), 1e-18, max_relative = 1e-12);
        assert_relative_eq!(s.kt(), 4.047e-3, max_relative = 1e-3);
        assert_relative_eq!(s.reynolds(), 9.98e-5, max_relative = 1e-12);
    }

    /// Every scale must be finite and positive, and the refusal names the field.
    #[test]
    fn bad_scales_are_refused_by_name() {
        let nan = Fluid { viscosity: f64::NAN, ..Fluid::WATER };
        assert!(Scales::new(nan, 1e-5, 1e-5).unwrap_err().to_string().contains("`viscosity`"));
        assert!(Scales::new(Fluid::WATER, 1e-5, 0.0).unwrap_err().to_string().contains("`speed`"));
        let cold = Fluid { temperature: -1.0, ..Fluid::WATER };
        assert!(Scales::new(cold, 1e-5, 1e-5).unwrap_err().to_string().contains("`temperature`"));
    }
}
