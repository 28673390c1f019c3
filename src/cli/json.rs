//! How the commands write their `--json` output: a command's result is one JSON document
//! ([`document`]), a stream (`rigd watch --json`) one compact JSON object per line ([`line()`]).
//! Every document is written from a Rust type that also reads it back; docs/cli-json.md lists the
//! type of each command and the rule that keeps them stable (fields are added, never renamed or
//! removed, within a major version).

use serde::Serialize;

/// `value` as an indented JSON document ending in a newline.
pub fn document<T: Serialize>(value: &T) -> String {
    // The types written here have no map with non-string keys, the one thing serde_json refuses.
    let mut text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.push('\n');
    text
}

/// `value` as one line of JSON (JSON Lines), newline included.
pub fn line<T: Serialize>(value: &T) -> String {
    let mut text = serde_json::to_string(value).unwrap_or_default();
    text.push('\n');
    text
}
