//! Loading any config type from TOML: parse with serde, validate with [`Validate`], and report
//! every problem as `file:line:column: field: message`.
//!
//! How to use it for a new config type (a suspension file, an excitation spec, a campaign plan):
//! derive `Deserialize` with `#[serde(deny_unknown_fields)]` on every struct, implement
//! [`Validate`] pushing one [`Issue`] per problem with the field's path from the file's root
//! (`variants[1].damping_hole_mm`, built with [`join_path`](super::join_path)), then call
//! [`load_toml`] (or [`from_toml_str`] in tests). The loader finds where each path is written
//! and reports all of them at once; for a field that is absent from the file it points at the
//! parent table. When validation needs more than the value itself (another file, say), parse
//! with [`parse_toml`], collect issues, and turn them into a [`ConfigError`] with
//! [`locate_issues`], as the rig config does for its DBC.

use std::fmt;
use std::path::Path;

use serde::de::DeserializeOwned;
use toml::de::DeTable;

use super::spans::{line_column, offset_of, path_at};
use super::{Issue, Validate};

/// One problem, placed in its file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The file the problem is in, as given to the loader (`rig-configs/x.toml`).
    pub file: String,
    /// 1-based line and column (in characters).
    pub line: usize,
    /// 1-based column, counted in characters.
    pub column: usize,
    /// Path of the field from the file's root; empty when the problem is in no field.
    pub field: String,
    /// What is wrong, e.g. `min 5 > max -5`.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.file, self.line, self.column)?;
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        f.write_str(&self.message)
    }
}

/// A config file could not be read, or it has problems. Displays one problem per line.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file's path as displayed.
        file: String,
        /// The I/O error from reading it.
        source: std::io::Error,
    },
    /// The file was read, but it does not parse or does not validate: every problem found, in
    /// file order.
    #[error("{}", Lines(.0))]
    Invalid(Vec<Problem>),
}

impl ConfigError {
    /// The located problems (none for a file that could not be read).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ConfigError::Read { .. } => &[],
            ConfigError::Invalid(p) => p,
        }
    }
}

struct Lines<'a>(&'a [Problem]);

impl fmt::Display for Lines<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, p) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            write!(f, "{p}")?;
        }
        Ok(())
    }
}

/// Reads a config file as text (a regular file of at most
/// [`CONFIG_MAX_BYTES`](crate::input_file::CONFIG_MAX_BYTES)); the error names the file.
pub fn read_config(path: &Path) -> Result<String, ConfigError> {
    crate::input_file::read_to_string(path, crate::input_file::CONFIG_MAX_BYTES).map_err(|source| {
        ConfigError::Read {
            file: path.display().to_string(),
            source,
        }
    })
}

/// Loads a config file: parse, then validate; every problem is reported, placed in the file.
pub fn load_toml<T: DeserializeOwned + Validate>(path: &Path) -> Result<T, ConfigError> {
    let text = read_config(path)?;
    from_toml_str(&path.display().to_string(), &text)
}

/// [`load_toml`] on text; `file` names it in the problems (`rig-configs/x.toml`).
pub fn from_toml_str<T: DeserializeOwned + Validate>(
    file: &str,
    text: &str,
) -> Result<T, ConfigError> {
    let value: T = parse_toml(file, text)?;
    let mut issues = Vec::new();
    value.validate("", &mut issues);
    if issues.is_empty() {
        Ok(value)
    } else {
        Err(locate_issues(file, text, &issues))
    }
}

/// Parses TOML into `T` without validating it. Syntax errors are all reported (the parser
/// recovers); a type error (unknown field, wrong type, missing field) stops serde at the first.
pub fn parse_toml<T: DeserializeOwned>(file: &str, text: &str) -> Result<T, ConfigError> {
    let (doc, syntax_errors) = DeTable::parse_recoverable(text);
    if !syntax_errors.is_empty() {
        let problems = syntax_errors
            .iter()
            .map(|e| place(file, text, doc.get_ref(), e.span(), e.message()))
            .collect();
        return Err(ConfigError::Invalid(problems));
    }
    toml::from_str(text).map_err(|e| {
        let mut problem = place(file, text, doc.get_ref(), e.span(), e.message());
        // serde names a missing field only in the message; put it in the path, as validation does.
        if let Some(name) = e
            .message()
            .strip_prefix("missing field `")
            .and_then(|m| m.split('`').next())
        {
            problem.field = super::join_path(&problem.field, name);
        }
        ConfigError::Invalid(vec![problem])
    })
}

/// Places validation issues in the text they came from, sorted by line and column (issues at the
/// same place keep their order).
pub fn locate_issues(file: &str, text: &str, issues: &[Issue]) -> ConfigError {
    let mut problems: Vec<Problem> = match DeTable::parse(text) {
        Ok(doc) => issues
            .iter()
            .map(|issue| {
                let (line, column) = line_column(text, offset_of(doc.get_ref(), &issue.field));
                Problem {
                    file: file.to_string(),
                    line,
                    column,
                    field: issue.field.clone(),
                    message: issue.message.clone(),
                }
            })
            .collect(),
        // Only reachable if the issues came from some other text: report them unplaced.
        Err(_) => issues
            .iter()
            .map(|issue| Problem {
                file: file.to_string(),
                line: 1,
                column: 1,
                field: issue.field.clone(),
                message: issue.message.clone(),
            })
            .collect(),
    };
    problems.sort_by_key(|p| (p.line, p.column));
    ConfigError::Invalid(problems)
}

/// A parser error as a problem: line and column of its span, the field it falls in.
fn place(
    file: &str,
    text: &str,
    doc: &DeTable<'_>,
    span: Option<std::ops::Range<usize>>,
    message: &str,
) -> Problem {
    let mut offset = span.map_or(0, |s| s.start).min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let (line, column) = line_column(text, offset);
    let mut field = path_at(doc, offset);
    if field.is_empty() {
        // A syntax error between the parts of an entry (`key = = 1`): name the key the line
        // starts with, if the parser recovered it.
        let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
        let indent = text[line_start..].len() - text[line_start..].trim_start().len();
        field = path_at(doc, line_start + indent);
    }
    Problem {
        file: file.to_string(),
        line,
        column,
        field,
        message: message.to_string(),
    }
}
