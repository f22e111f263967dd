//! `[[media]]`: the named media of an experiment, each checked against the robot into a
//! [`MediumDef`] (its physics validated by building a simulator of it).
//!
//! A medium's physics is a tagged enum, [`MediumPhysics`], one variant per physics of
//! [`microbot_physics::Medium`] with exactly the keys that physics reads: a key another
//! physics reads is an unknown key of this one, refused when the text is read. Every medium
//! also has a `name`, an optional `description` and its Brownian `kt`.

use microbot_physics::{Contact, Flow, Medium, RobotValidParams};
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::text::abbreviated;
use crate::world::MediumDef;

/// `[[media]]`: one named medium — its name, words and noise, and its physics.
///
/// ```
/// use experiments::config::{ExperimentConfig, MediumPhysics};
/// let cfg = ExperimentConfig::from_toml(
///     "[[media]]\nname = \"fluid\"\nkind = \"viscous\"\n\
///      [[media]]\nname = \"shore\"\nkind = \"interface\"\nboundaries = [0.0]\nregions = [\"fluid\", \"substrate\"]\n\
///      [training]\ncycle = [\"fluid\"]\n\
///      [[evaluation.tests]]\nname = \"crossing\"\ntitle = \"crossing\"\nschedule = { kind = \"fixed\", medium = \"shore\" }\n",
/// )
/// .unwrap();
/// assert!(matches!(cfg.media[1].physics, MediumPhysics::Interface { .. }));
/// let exp = cfg.check().unwrap();
/// assert_eq!(exp.media()[1].medium.name(), "interface");
/// // A key of another physics is refused as the text is read:
/// let err = ExperimentConfig::from_toml("[[media]]\nname = \"water\"\nkind = \"viscous\"\ncoefficients = [1.0]\n");
/// assert!(err.unwrap_err().to_string().contains("unknown field `coefficients`"));
/// // A medium the schedules do not know is named with its key:
/// let err = ExperimentConfig::from_toml("[training]\ncycle = [\"honey\"]\n").unwrap().check().unwrap_err();
/// assert!(err.to_string().contains("training.cycle[0]") && err.to_string().contains("honey"), "{err}");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MediumConfig {
    /// How schedules refer to it (letters, digits, `_`, `-`).
    pub name: String,
    /// What figures call it (default: from the physics).
    pub description: Option<String>,
    /// `k_BT` of the Brownian noise in this medium, scaled units (default 0: none).
    pub kt: f64,
    /// Its physics, with the keys that physics reads.
    pub physics: MediumPhysics,
}

/// The physics of a `[[media]]` entry (its `kind`), with exactly the keys it reads.
#[derive(Debug, Clone, PartialEq)]
pub enum MediumPhysics {
    /// `viscous`: a viscous fluid (1D Oseen, force-free), optionally in a background `flow`
    /// along the axis (docs/physics.md §10).
    Viscous {
        /// The background flow, e.g. `flow = { kind = "oscillatory", amplitude = 0.02, period = 5.0 }`.
        flow: Option<Flow>,
    },
    /// `friction`: dry Coulomb friction.
    Friction {
        /// Per-sphere friction coefficients `Fc_i > 0` (default 1 each).
        coefficients: Option<Vec<f64>>,
    },
    /// `mixed`: per-sphere contacts (`fluid`, `substrate`, `both`: a lubricated substrate is
    /// `both`).
    Mixed {
        /// One contact per sphere.
        contacts: Vec<Contact>,
        /// Per-sphere friction coefficients (default 1 each).
        coefficients: Option<Vec<f64>>,
    },
    /// `interface`: regions along x, each with its contact.
    Interface {
        /// Region boundaries along x, strictly increasing.
        boundaries: Vec<f64>,
        /// One contact per region (one more than the boundaries).
        regions: Vec<Contact>,
        /// Per-sphere friction coefficients (default 1 each).
        coefficients: Option<Vec<f64>>,
    },
    /// `viscoelastic`: a Jeffreys fluid (docs/physics.md §9), optionally in a background flow.
    Viscoelastic {
        /// The solvent's share `η_s/η_0 ∈ (0, 1]`.
        beta: f64,
        /// The polymer relaxation time `λ ≥ 0`, units `L/V_c`.
        relaxation_time: f64,
        /// Exponential-midpoint pieces per step (default 4).
        substeps: Option<usize>,
        /// The background flow.
        flow: Option<Flow>,
    },
}

impl MediumPhysics {
    /// The physics' name in configuration files (its `kind`).
    pub fn name(&self) -> &'static str {
        match self {
            MediumPhysics::Viscous { .. } => "viscous",
            MediumPhysics::Friction { .. } => "friction",
            MediumPhysics::Mixed { .. } => "mixed",
            MediumPhysics::Interface { .. } => "interface",
            MediumPhysics::Viscoelastic { .. } => "viscoelastic",
        }
    }

    /// The simulator's medium for `n` spheres (friction coefficients 1 where none are given),
    /// its flow, and what figures call it by default.
    fn medium(&self, n: usize) -> (Medium, Option<Flow>, &'static str) {
        let ones = |c: &Option<Vec<f64>>| c.clone().unwrap_or_else(|| vec![1.0; n]);
        match self {
            MediumPhysics::Viscous { flow } => (Medium::Viscous, flow.clone(), "viscous fluid"),
            MediumPhysics::Friction { coefficients } => {
                (Medium::Friction { coefficients: ones(coefficients) }, None, "dry friction")
            }
            MediumPhysics::Mixed { contacts, coefficients } => {
                let medium = Medium::Mixed { contacts: contacts.clone(), coefficients: ones(coefficients) };
                (medium, None, "mixed contacts")
            }
            MediumPhysics::Interface { boundaries, regions, coefficients } => {
                let (boundaries, regions) = (boundaries.clone(), regions.clone());
                (Medium::Interface { boundaries, regions, coefficients: ones(coefficients) }, None, "interface")
            }
            MediumPhysics::Viscoelastic { beta, relaxation_time, substeps, flow } => {
                let substeps = substeps.unwrap_or(microbot_physics::viscoelastic::DEFAULT_SUBSTEPS);
                let medium = Medium::Viscoelastic { beta: *beta, relaxation_time: *relaxation_time, substeps };
                (medium, flow.clone(), "viscoelastic fluid")
            }
        }
    }
}

/// A medium's or test's name: 1 to 64 letters, digits, `_` or `-` (it names files and columns).
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.len() <= 64 && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl MediumConfig {
    /// A medium named `name` of physics `physics`, without noise or description.
    ///
    /// ```
    /// use experiments::config::{MediumConfig, MediumPhysics};
    /// let water = MediumConfig::new("water", MediumPhysics::Viscous { flow: None });
    /// assert_eq!((water.physics.name(), water.kt), ("viscous", 0.0));
    /// ```
    pub fn new(name: &str, physics: MediumPhysics) -> Self {
        Self { name: name.into(), description: None, kt: 0.0, physics }
    }

    /// The paper's media: `viscous` and `friction`.
    pub fn paper() -> Vec<MediumConfig> {
        vec![
            MediumConfig::new("viscous", MediumPhysics::Viscous { flow: None }),
            MediumConfig::new("friction", MediumPhysics::Friction { coefficients: None }),
        ]
    }

    /// The checked medium for a robot of `n` spheres; errors name `key` (`media[i]`).
    pub(crate) fn check(&self, key: &str, n: usize, params: RobotValidParams) -> Result<MediumDef, ExperimentError> {
        let bad = |field: &str, why: String| Err(ExperimentError::config(format!("{key}.{field}"), why));
        if !valid_name(&self.name) {
            return bad("name", format!("{:?}: 1 to 64 letters, digits, `_` or `-`", abbreviated(&self.name)));
        }
        if !(self.kt.is_finite() && self.kt >= 0.0) {
            return bad("kt", format!("must be finite and ≥ 0, got {}", self.kt));
        }
        let (medium, flow, description) = self.physics.medium(n);
        let sim = microbot_physics::Simulator::new(params, medium.clone(), n)
            .and_then(|s| s.with_thermal_noise(self.kt, 0))
            .map_err(|e| ExperimentError::config(format!("{key} ({})", self.name), e.to_string()))?;
        if let Some(flow) = &flow {
            sim.with_flow(flow.clone())
                .map_err(|e| ExperimentError::config(format!("{key}.flow ({})", self.name), e.to_string()))?;
        }
        let description = self.description.clone().unwrap_or_else(|| description.into());
        Ok(MediumDef { name: self.name.clone(), description, medium, kt: self.kt, flow })
    }
}

/// A `[[media]]` entry as read: one variant per physics, each with the common keys beside its
/// own, so that serde refuses every other key (`deny_unknown_fields` cannot see through a
/// flattened enum).
#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
enum Written {
    Viscous {
        name: String,
        #[serde(default)]
        description: Option<String>,
        #[serde(default)]
        kt: f64,
        #[serde(default)]
        flow: Option<Flow>,
    },
    Friction {
        name: String,
        #[serde(default)]
        description: Option<String>,
        #[serde(default)]
        kt: f64,
        #[serde(default)]
        coefficients: Option<Vec<f64>>,
    },
    Mixed {
        name: String,
        #[serde(default)]
        description: Option<String>,
        #[serde(default)]
        kt: f64,
        contacts: Vec<Contact>,
        #[serde(default)]
        coefficients: Option<Vec<f64>>,
    },
    Interface {
        name: String,
        #[serde(default)]
        description: Option<String>,
        #[serde(default)]
        kt: f64,
        boundaries: Vec<f64>,
        regions: Vec<Contact>,
        #[serde(default)]
        coefficients: Option<Vec<f64>>,
    },
    Viscoelastic {
        name: String,
        #[serde(default)]
        description: Option<String>,
        #[serde(default)]
        kt: f64,
        beta: f64,
        relaxation_time: f64,
        #[serde(default)]
        substeps: Option<usize>,
        #[serde(default)]
        flow: Option<Flow>,
    },
}

impl<'de> Deserialize<'de> for MediumConfig {
    /// Read as the per-physics `Written` inside the entry's own map, so that an error (a missing or unknown
    /// key) is one of this entry's: TOML then points at this `[[media]]`, not the first.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Entry;
        impl<'de> serde::de::Visitor<'de> for Entry {
            type Value = MediumConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a medium: a table with `name` and `kind`")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<MediumConfig, A::Error> {
                Written::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(MediumConfig::from)
            }
        }
        d.deserialize_map(Entry)
    }
}

impl From<Written> for MediumConfig {
    fn from(w: Written) -> Self {
        let (name, description, kt, physics) = match w {
            Written::Viscous { name, description, kt, flow } => {
                (name, description, kt, MediumPhysics::Viscous { flow })
            }
            Written::Friction { name, description, kt, coefficients } => {
                (name, description, kt, MediumPhysics::Friction { coefficients })
            }
            Written::Mixed { name, description, kt, contacts, coefficients } => {
                (name, description, kt, MediumPhysics::Mixed { contacts, coefficients })
            }
            Written::Interface { name, description, kt, boundaries, regions, coefficients } => {
                (name, description, kt, MediumPhysics::Interface { boundaries, regions, coefficients })
            }
            Written::Viscoelastic { name, description, kt, beta, relaxation_time, substeps, flow } => {
                (name, description, kt, MediumPhysics::Viscoelastic { beta, relaxation_time, substeps, flow })
            }
        };
        MediumConfig { name, description, kt, physics }
    }
}

/// A `[[media]]` entry as written: its keys in one fixed order whatever its physics, each
/// left out when unset — the text every run folder's `config.toml` and every job key has held,
/// so that old runs resume.
#[derive(Serialize)]
struct Text<'a> {
    name: &'a str,
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    description: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    coefficients: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    contacts: Option<&'a [Contact]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    boundaries: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    regions: Option<&'a [Contact]>,
    #[serde(skip_serializing_if = "is_zero")]
    kt: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    beta: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    relaxation_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    substeps: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    flow: Option<&'a Flow>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Serialize for MediumConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut text = Text {
            name: &self.name,
            kind: self.physics.name(),
            description: self.description.as_deref(),
            coefficients: None,
            contacts: None,
            boundaries: None,
            regions: None,
            kt: self.kt,
            beta: None,
            relaxation_time: None,
            substeps: None,
            flow: None,
        };
        match &self.physics {
            MediumPhysics::Viscous { flow } => text.flow = flow.as_ref(),
            MediumPhysics::Friction { coefficients } => text.coefficients = coefficients.as_deref(),
            MediumPhysics::Mixed { contacts, coefficients } => {
                (text.contacts, text.coefficients) = (Some(contacts.as_slice()), coefficients.as_deref());
            }
            MediumPhysics::Interface { boundaries, regions, coefficients } => {
                (text.boundaries, text.regions) = (Some(boundaries.as_slice()), Some(regions.as_slice()));
                text.coefficients = coefficients.as_deref();
            }
            MediumPhysics::Viscoelastic { beta, relaxation_time, substeps, flow } => {
                (text.beta, text.relaxation_time, text.substeps) = (Some(*beta), Some(*relaxation_time), *substeps);
                text.flow = flow.as_ref();
            }
        }
        text.serialize(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every profile's media read back from the text they write, unchanged: the written order
    /// is the one the enum reads.
    #[test]
    fn every_shipped_medium_round_trips_through_its_text() {
        for (name, _) in crate::config::profiles::SHIPPED {
            let cfg = crate::ExperimentConfig::profile(name).unwrap();
            for m in &cfg.media {
                let text = toml::to_string(m).unwrap();
                let back: MediumConfig = toml::from_str(&text).unwrap();
                assert_eq!(&back, m, "{name}: {text}");
            }
        }
    }

    /// A physics' own required keys are required, and its text starts `name`, `kind` as every
    /// committed `config.toml` does.
    #[test]
    fn a_physics_needs_its_keys_and_writes_name_then_kind() {
        let err = toml::from_str::<MediumConfig>("name = \"m\"\nkind = \"mixed\"\n").unwrap_err();
        assert!(err.to_string().contains("missing field `contacts`"), "{err}");
        let err = toml::from_str::<MediumConfig>("name = \"m\"\nkind = \"viscoelastic\"\nbeta = 0.5\n").unwrap_err();
        assert!(err.to_string().contains("missing field `relaxation_time`"), "{err}");
        let m: MediumConfig =
            toml::from_str("kind = \"viscoelastic\"\nrelaxation_time = 1\nname = \"mucus\"\nbeta = 0.5\n").unwrap();
        assert_eq!(
            toml::to_string(&m).unwrap(),
            "name = \"mucus\"\nkind = \"viscoelastic\"\nbeta = 0.5\nrelaxation_time = 1.0\n"
        );
    }
}
