//! Config files: TOML to typed structs, and validation that reports every problem with the file,
//! line, column and field it concerns.
//!
//! Every config type (rig config, campaign plan, suspension file, excitation spec) implements
//! [`Validate`]: it pushes one [`Issue`] per problem, naming the field by its path from the file's
//! root (`sensors[2].range_mm`). The loader maps that path back to a line and column.

/// One problem found while validating a config value.
#[derive(Debug, Clone, PartialEq)]
pub struct Issue {
    /// Path of the offending field from the root of the file: `table.key`, `array[index].key`.
    pub field: String,
    /// What is wrong, in words a technician understands, e.g. `min 5 > max -5`.
    pub message: String,
}

impl Issue {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// A config value that can check itself beyond what its types already guarantee.
pub trait Validate {
    /// Pushes one issue per problem found; `path` is this value's own field path (empty at the root),
    /// to be prefixed to the fields it reports (see [`join_path`]).
    fn validate(&self, path: &str, issues: &mut Vec<Issue>);
}

/// `join_path("sensors[2]", "range_mm")` is `sensors[2].range_mm`; an empty parent gives the child.
pub fn join_path(parent: &str, child: &str) -> String {
    if parent.is_empty() {
        child.to_string()
    } else {
        format!("{parent}.{child}")
    }
}
