//! The Goal Babbling config file (`configs/goal-babbling-5dof.toml`): the learner's parameters
//! only, in a `[goal_babbling]` table; the world is the paper's setup's.

use std::path::Path;

use goal_babbling::{GoalBabblingError, GoalBabblingParams};
use runs::config::{ConfigError, parse_file, read_file};
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalBabblingFile {
    goal_babbling: GoalBabblingParams,
}

/// Reads, parses and validates a Goal Babbling config file; an error names the file and the
/// field (`goal_babbling.radius`).
pub fn load(path: &Path) -> Result<GoalBabblingParams, ConfigError> {
    parse(&read_file(path)?, path)
}

/// [`load`] from text; `path` only names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<GoalBabblingParams, ConfigError> {
    let params = parse_file::<GoalBabblingFile>(text, path)?.goal_babbling;
    params.validate().map_err(|e| match e {
        GoalBabblingError::Invalid {
            field,
            expected,
            got,
        } => ConfigError::Invalid {
            path: path.to_owned(),
            field: format!("goal_babbling.{field}"),
            message: format!("expected {expected}, got {got}"),
        },
        other => ConfigError::Invalid {
            path: path.to_owned(),
            field: "goal_babbling".into(),
            message: other.to_string(),
        },
    })?;
    Ok(params)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "hand-written.toml";

    #[test]
    fn the_repository_config_is_the_five_joint_default() {
        let name = "goal-babbling-5dof.toml";
        let text = include_str!("../../../../../configs/goal-babbling-5dof.toml");
        let p = parse(text, Path::new(name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(p, GoalBabblingParams::five_joint_default());
    }

    /// A bad Goal Babbling config names the file and the field.
    #[test]
    fn goal_babbling_config_errors_name_the_file_and_field() {
        let text = include_str!("../../../../../configs/goal-babbling-5dof.toml");
        let err = |text: &str| parse(text, Path::new(FILE)).unwrap_err().to_string();
        let e = err(&text.replace("radius = 0.04", "radius = -1.0"));
        assert!(
            e.contains(FILE) && e.contains("goal_babbling.radius"),
            "{e}"
        );
        let e = err(&text.replace("radius = 0.04", "radiuss = 0.04"));
        assert!(e.contains(FILE) && e.contains("radius"), "{e}");
        let e = err(&text.replace("steps_per_line = 5", "steps_per_line = 0"));
        assert!(e.contains("goal_babbling.steps_per_line"), "{e}");
    }
}
