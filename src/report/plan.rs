//! What the report takes from the frozen `plan.toml`: the campaign's name, its variants and
//! excitations in order, and the repeats, so that planned runs without a recording are listed.
//!
//! The plan is read with its one schema, [`crate::campaign::plan::PlanFile`] (what the campaign
//! froze it with, defaults written out); a plan that does not parse is a warning naming the line
//! and field, and the report then checks no planned run.

use crate::campaign::plan::{PlanFile, excitation_order};

/// The plan's outline, as the report needs it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// The campaign's name, `[campaign] name`.
    pub name: Option<String>,
    /// The variants' names, in the plan's order.
    pub variants: Vec<String>,
    /// In the order the plan writes them (the order runs are made in).
    pub excitations: Vec<String>,
    /// Repeats of each variant and excitation, if the plan sets them (else the rig's default).
    pub repeats: Option<u32>,
}

/// The plan's outline, or why it could not be read.
pub fn parse(text: &str) -> Result<Plan, String> {
    let file: PlanFile =
        rig_core::config::parse_toml("plan.toml", text).map_err(|e| e.to_string())?;
    Ok(Plan {
        name: Some(file.campaign.name),
        variants: file.variants.into_iter().map(|v| v.name).collect(),
        excitations: excitation_order(text, file.excitations.into_keys()),
        repeats: file.campaign.repeats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outline_of_a_plan() {
        let plan = parse(include_str!(
            "../../rig-configs/campaigns/paper-protocol.toml"
        ))
        .unwrap();
        assert_eq!(plan.name.as_deref(), Some("paper-protocol"));
        assert_eq!(plan.variants, ["original", "optimized"]);
        // The order the file writes, not the names' order.
        assert_eq!(plan.excitations, ["step-0.05m", "road-class-d"]);
        assert_eq!(plan.repeats, Some(20));
    }

    #[test]
    fn a_bad_plan_says_what_is_wrong() {
        let head = "[campaign]\nname = \"x\"\nrig = \"r\"\nseed = 1\n";
        let e = parse(&format!("{head}repeats = \n")).unwrap_err();
        assert!(e.contains("plan.toml:5"), "{e}");
        let e = parse(&format!("{head}repeats = -1\n")).unwrap_err();
        assert!(e.contains("plan.toml:5") && e.contains("repeats"), "{e}");
        let e = parse(&format!("{head}[[variants]]\nsuspension = \"a\"\n")).unwrap_err();
        assert!(e.contains("plan.toml:5") && e.contains("name"), "{e}");
    }
}
