//! What the report takes from the frozen `plan.toml`: the campaign's name, its variants and
//! excitations in order, and the repeats, so that planned runs without a recording are listed.
//!
//! Read loosely on purpose (the campaign runner owns and validates the plan): `[campaign]` with
//! `name` and `repeats`; variants as `[[variants]]` with `name` (in file order) or as
//! `[variants.<name>]`; excitations as `[excitations.<name>]` or `[[excitations]]` with `name`.
//! Keyed tables come out in name order.

use toml::Value;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    pub name: Option<String>,
    pub variants: Vec<String>,
    pub excitations: Vec<String>,
    pub repeats: Option<u32>,
}

/// The plan's outline, or why it could not be read.
pub fn parse(text: &str) -> Result<Plan, String> {
    let root: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("not valid TOML: {}", e.message()))?;
    let campaign = root.get("campaign").and_then(Value::as_table);
    let lookup = |key: &str| campaign.and_then(|c| c.get(key)).or_else(|| root.get(key));
    let repeats = match lookup("repeats") {
        None => None,
        Some(v) => Some(
            v.as_integer()
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(|| format!("`repeats` = {v} is not a count of runs"))?,
        ),
    };
    Ok(Plan {
        name: lookup("name").and_then(Value::as_str).map(str::to_string),
        variants: names(root.get("variants"), "variants")?,
        excitations: names(root.get("excitations"), "excitations")?,
        repeats,
    })
}

/// The names of an array of tables with `name`, or the keys of a table of tables.
fn names(value: Option<&Value>, what: &str) -> Result<Vec<String>, String> {
    match value {
        None => Ok(Vec::new()),
        Some(Value::Table(t)) => Ok(t.keys().cloned().collect()),
        Some(Value::Array(items)) => items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                item.get("name")
                    .and_then(Value::as_str)
                    .map(str::to_string)
                    .ok_or_else(|| format!("`{what}[{i}]` has no `name`"))
            })
            .collect(),
        Some(other) => Err(format!(
            "`{what}` is a {}, expected a table or an array of tables",
            other.type_str()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outline_of_a_plan() {
        let plan = parse(
            r#"
            [campaign]
            name = "paper-protocol"
            repeats = 20
            [[variants]]
            name = "original"
            suspension = "x.toml"
            [[variants]]
            name = "optimized"
            suspension = "y.toml"
            [excitations.step-005m]
            kind = "step"
            [excitations.road-class-d]
            kind = "road"
            "#,
        )
        .unwrap();
        assert_eq!(plan.name.as_deref(), Some("paper-protocol"));
        assert_eq!(plan.variants, ["original", "optimized"]);
        assert_eq!(plan.excitations, ["road-class-d", "step-005m"]);
        assert_eq!(plan.repeats, Some(20));
    }

    #[test]
    fn a_bad_plan_says_what_is_wrong() {
        assert!(
            parse("[campaign\n")
                .unwrap_err()
                .starts_with("not valid TOML")
        );
        assert_eq!(
            parse("[campaign]\nrepeats = -1\n").unwrap_err(),
            "`repeats` = -1 is not a count of runs"
        );
        assert_eq!(
            parse("[[variants]]\nsuspension = \"a\"\n").unwrap_err(),
            "`variants[0]` has no `name`"
        );
    }
}
