//! A scenario written as changes to another (`extends = "<name>"`, a file in the same folder): a
//! new name, tasks added to named keyframes, and the interventions replaced. The live daemons use
//! one for the robot's own timing (`calibration/scenarios/linear_pour_live.toml`) while the study
//! keeps the paper's scenario.

use serde::Deserialize;

use crate::error::ScenarioError;
use crate::spec::{InterventionSpec, ScenarioSpec, TaskSpec};

/// A variant scenario file, as parsed.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VariantSpec {
    /// The base scenario's name (its file beside this one, without `.toml`; not itself a variant).
    pub extends: String,
    /// Short name of the variant.
    pub name: String,
    /// One line for people (the base's when empty).
    #[serde(default)]
    pub description: String,
    /// Tasks appended to keyframes of the base.
    #[serde(rename = "add_tasks", default)]
    pub add_tasks: Vec<AddTasks>,
    /// When present, replaces every intervention of the base.
    #[serde(rename = "intervention")]
    pub interventions: Option<Vec<InterventionSpec>>,
}

/// Tasks appended to one keyframe.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AddTasks {
    /// Keyframe name in the base scenario.
    pub keyframe: String,
    /// The tasks, as in a scenario file.
    pub tasks: Vec<TaskSpec>,
}

impl VariantSpec {
    /// Whether a scenario file's text is a variant (has a top-level `extends` key).
    pub fn is_variant(text: &str) -> bool {
        text.parse::<toml::Table>()
            .is_ok_and(|t| assist_world::spec::is_variant(&t))
    }

    /// The base scenario with this variant's changes; `source_name` names the variant in errors.
    pub fn apply(self, mut base: ScenarioSpec, source_name: &str) -> Result<ScenarioSpec, ScenarioError> {
        for add in self.add_tasks {
            let kf = base
                .keyframes
                .iter_mut()
                .find(|k| k.name == add.keyframe)
                .ok_or_else(|| ScenarioError::UnknownName {
                    context: format!("scenario {source_name}, add_tasks"),
                    what: "keyframe",
                    name: add.keyframe.clone(),
                })?;
            kf.tasks.extend(add.tasks);
        }
        if let Some(interventions) = self.interventions {
            base.interventions = interventions;
        }
        base.name = self.name;
        if !self.description.is_empty() {
            base.description = self.description;
        }
        Ok(base)
    }
}
