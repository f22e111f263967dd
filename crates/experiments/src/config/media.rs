//! `[[media]]`: the named media of an experiment, each checked against the robot into a
//! [`MediumDef`] (its physics validated by building a simulator of it).

use microbot_physics::{Contact, Flow, Medium, RobotValidParams};
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::text::abbreviated;
use crate::world::MediumDef;

/// The physics of a `[[media]]` entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MediumKind {
    /// Viscous fluid (1D Oseen, force-free).
    Viscous,
    /// Dry Coulomb friction (`coefficients`, default 1 on every sphere).
    Friction,
    /// Per-sphere `contacts` (`fluid`, `substrate`, `both`: a lubricated substrate is `both`) and
    /// `coefficients`.
    Mixed,
    /// Regions along x: `boundaries` and one contact per region (`regions`), `coefficients`.
    Interface,
    /// A Jeffreys viscoelastic fluid: `beta` (the solvent's share of the viscosity, in (0, 1]),
    /// `relaxation_time` (λ ≥ 0) and optionally `substeps` (docs/physics.md §9).
    Viscoelastic,
}

impl MediumKind {
    /// The kind's name in configuration files.
    pub fn name(self) -> &'static str {
        match self {
            MediumKind::Viscous => "viscous",
            MediumKind::Friction => "friction",
            MediumKind::Mixed => "mixed",
            MediumKind::Interface => "interface",
            MediumKind::Viscoelastic => "viscoelastic",
        }
    }
}

/// `[[media]]`: one named medium.
///
/// ```
/// use experiments::config::ExperimentConfig;
/// let cfg = ExperimentConfig::from_toml(
///     "[[media]]\nname = \"fluid\"\nkind = \"viscous\"\n\
///      [[media]]\nname = \"shore\"\nkind = \"interface\"\nboundaries = [0.0]\nregions = [\"fluid\", \"substrate\"]\n\
///      [training]\ncycle = [\"fluid\"]\n\
///      [[evaluation.tests]]\nname = \"crossing\"\ntitle = \"crossing\"\nschedule = { kind = \"fixed\", medium = \"shore\" }\n",
/// )
/// .unwrap();
/// let exp = cfg.check().unwrap();
/// assert_eq!(exp.media()[1].medium.name(), "interface");
/// // A medium the schedules do not know is named with its key:
/// let err = ExperimentConfig::from_toml("[training]\ncycle = [\"honey\"]\n").unwrap().check().unwrap_err();
/// assert!(err.to_string().contains("training.cycle[0]") && err.to_string().contains("honey"), "{err}");
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediumConfig {
    /// How schedules refer to it (letters, digits, `_`, `-`).
    pub name: String,
    /// Its physics.
    pub kind: MediumKind,
    /// What figures call it (default: from the kind).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Per-sphere friction coefficients `Fc_i > 0` (friction, mixed, interface; default 1 each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<Vec<f64>>,
    /// Per-sphere contacts (mixed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<Contact>>,
    /// Region boundaries along x, strictly increasing (interface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boundaries: Option<Vec<f64>>,
    /// One contact per region (interface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regions: Option<Vec<Contact>>,
    /// `k_BT` of the Brownian noise in this medium, scaled units (default 0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kt: f64,
    /// The solvent's share `η_s/η_0 ∈ (0, 1]` (viscoelastic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// The polymer relaxation time `λ ≥ 0`, units `L/V_c` (viscoelastic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxation_time: Option<f64>,
    /// Exponential-midpoint pieces per step (viscoelastic; default 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substeps: Option<usize>,
    /// A background flow along the axis, e.g. `flow = { kind = "oscillatory", amplitude = 0.02,
    /// period = 5.0 }` (viscous or viscoelastic media; docs/physics.md §10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flow: Option<Flow>,
}

/// A medium's or test's name: 1 to 64 letters, digits, `_` or `-` (it names files and columns).
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.len() <= 64 && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl MediumConfig {
    /// A medium of `kind` named `name` with every option at its default.
    pub fn new(name: &str, kind: MediumKind) -> Self {
        Self {
            name: name.into(),
            kind,
            description: None,
            coefficients: None,
            contacts: None,
            boundaries: None,
            regions: None,
            kt: 0.0,
            beta: None,
            relaxation_time: None,
            substeps: None,
            flow: None,
        }
    }

    /// The paper's media: `viscous` and `friction`.
    pub fn paper() -> Vec<MediumConfig> {
        vec![MediumConfig::new("viscous", MediumKind::Viscous), MediumConfig::new("friction", MediumKind::Friction)]
    }

    /// The checked medium for a robot of `n` spheres; errors name `key` (`media[i]`).
    pub(crate) fn check(&self, key: &str, n: usize, params: RobotValidParams) -> Result<MediumDef, ExperimentError> {
        let bad = |field: &str, why: String| Err(ExperimentError::config(format!("{key}.{field}"), why));
        if !valid_name(&self.name) {
            return bad("name", format!("{:?}: 1 to 64 letters, digits, `_` or `-`", abbreviated(&self.name)));
        }
        let unused = |field: &str, set: bool| -> Result<(), ExperimentError> {
            if set {
                return Err(ExperimentError::config(
                    format!("{key}.{field}"),
                    format!("not used by a `{}` medium", self.kind.name()),
                ));
            }
            Ok(())
        };
        let coefficients = self.coefficients.clone().unwrap_or_else(|| vec![1.0; n]);
        if self.kind != MediumKind::Viscoelastic {
            unused("beta", self.beta.is_some())?;
            unused("relaxation_time", self.relaxation_time.is_some())?;
            unused("substeps", self.substeps.is_some())?;
        }
        let (medium, description) = match self.kind {
            MediumKind::Viscous => {
                unused("coefficients", self.coefficients.is_some())?;
                unused("contacts", self.contacts.is_some())?;
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                (Medium::Viscous, "viscous fluid")
            }
            MediumKind::Friction => {
                unused("contacts", self.contacts.is_some())?;
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                (Medium::Friction { coefficients }, "dry friction")
            }
            MediumKind::Mixed => {
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                let Some(contacts) = self.contacts.clone() else {
                    return bad("contacts", "a mixed medium needs one contact per sphere".into());
                };
                (Medium::Mixed { contacts, coefficients }, "mixed contacts")
            }
            MediumKind::Interface => {
                unused("contacts", self.contacts.is_some())?;
                let (Some(boundaries), Some(regions)) = (self.boundaries.clone(), self.regions.clone()) else {
                    return bad("boundaries", "an interface needs `boundaries` and `regions`".into());
                };
                (Medium::Interface { boundaries, regions, coefficients }, "interface")
            }
            MediumKind::Viscoelastic => {
                unused("coefficients", self.coefficients.is_some())?;
                unused("contacts", self.contacts.is_some())?;
                unused("boundaries", self.boundaries.is_some())?;
                unused("regions", self.regions.is_some())?;
                let (Some(beta), Some(relaxation_time)) = (self.beta, self.relaxation_time) else {
                    return bad("beta", "a viscoelastic medium needs `beta` and `relaxation_time`".into());
                };
                let substeps = self.substeps.unwrap_or(microbot_physics::viscoelastic::DEFAULT_SUBSTEPS);
                (Medium::Viscoelastic { beta, relaxation_time, substeps }, "viscoelastic fluid")
            }
        };
        if !(self.kt.is_finite() && self.kt >= 0.0) {
            return bad("kt", format!("must be finite and ≥ 0, got {}", self.kt));
        }
        let sim = microbot_physics::Simulator::new(params, medium.clone(), n)
            .and_then(|s| s.with_thermal_noise(self.kt, 0))
            .map_err(|e| ExperimentError::config(format!("{key} ({})", self.name), e.to_string()))?;
        if let Some(flow) = &self.flow {
            sim.with_flow(flow.clone())
                .map_err(|e| ExperimentError::config(format!("{key}.flow ({})", self.name), e.to_string()))?;
        }
        let description = self.description.clone().unwrap_or_else(|| description.into());
        Ok(MediumDef { name: self.name.clone(), description, medium, kt: self.kt, flow: self.flow.clone() })
    }
}
