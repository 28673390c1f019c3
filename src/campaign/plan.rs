//! The campaign plan as written (`rig-configs/campaigns/*.toml`): its TOML types, their
//! validation, and the pure parts of resolving it: defaults, document order, seeds, and the list
//! of runs in the order they are made. Loading from disk (the rig config, the suspension files)
//! is in `plan_load`.
//!
//! ```toml
//! [campaign]
//! name = "paper-protocol"
//! rig = "../3wpg-3000.toml"     # relative to this file
//! repeats = 20                  # default: the rig's test_protocol.repeats
//! rest_s = 60.0                 # default: the rig's test_protocol.rest_s
//! rest_until_oil_c = 40.0       # optional: a rest also waits until the oil is below this
//! rest_max_s = 1800.0           # with rest_until_oil_c: the longest rest; then the campaign stops
//! excitation_s = 10.0           # duration of excitations that set none; default: the rig's
//! confirm = true                # wait for the technician before each variant
//! on_failure = "retry"          # "retry" | "skip" | "stop"
//! max_retries = 2
//! seed = 2024                   # base seed of the simulated bench's sensor noise
//!
//! [[variants]]                  # run in this order
//! name = "original"
//! suspension = "../suspensions/original.toml"
//!
//! [excitations."step-0.05m"]    # run in the order written
//! kind = "step"
//! height_m = 0.05
//! ```
//!
//! Runs are ordered variant by variant (a variant change is a hardware swap), then excitation by
//! excitation, then repeat by repeat. Excitations run in the order the file writes them; TOML
//! tables are unordered maps to serde, so the order is recovered from the keys' positions in the
//! text ([`excitation_order`]).

use std::collections::BTreeMap;
use std::path::PathBuf;

use rig_core::config::{Issue, Validate, join_path, path_key};
use rig_core::excitation::ExcitationSpec;
use rig_core::limits;
use serde::{Deserialize, Serialize};

/// A campaign plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// The `[campaign]` section: name, rig, protocol and failure policy.
    pub campaign: CampaignSection,
    /// Absent reads as empty, which validation refuses with a message saying what is needed.
    #[serde(default)]
    pub variants: Vec<VariantEntry>,
    /// By name; the order of the file is kept separately (serde sees an unordered map).
    #[serde(default)]
    pub excitations: BTreeMap<String, ExcitationSpec>,
}

/// The plan file's `[campaign]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSection {
    /// Names the campaign folder (`campaigns/<name>-<UTC time>/`) and the recordings.
    pub name: String,
    /// Free text for the report; optional.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The rig config, relative to the plan file.
    pub rig: PathBuf,
    /// Repeats of each variant and excitation; default: the rig's `test_protocol.repeats`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repeats: Option<u32>,
    /// Rest between two runs of the same variant, s; default: the rig's `test_protocol.rest_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_s: Option<f64>,
    /// A rest also lasts until the oil (the rig's `[oil_temperature]` sensor) reads below this,
    /// degC, and a run never starts with the oil at or above it; absent: rests are `rest_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_until_oil_c: Option<f64>,
    /// With `rest_until_oil_c`: the longest a rest waits for the oil, s (at least `rest_s`);
    /// past it with the oil still hot the campaign stops, journaling why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_max_s: Option<f64>,
    /// Length of every excitation that does not set its own `duration_s`; default: the rig's
    /// `test_protocol.excitation_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub excitation_s: Option<f64>,
    /// Wait for the technician to confirm each variant is fitted. On the simulated bench
    /// `false` skips the prompt; on the real bench it is always asked.
    #[serde(default = "default_confirm")]
    pub confirm: bool,
    /// What to do when a run fails; default `stop`.
    #[serde(default)]
    pub on_failure: FailurePolicy,
    /// With `on_failure = "retry"`: attempts after the first before the campaign stops.
    #[serde(default)]
    pub max_retries: u32,
    /// Base seed of the simulated bench's sensor noise; each run's seed is derived from it and
    /// the run's index ([`noise_seed`](super::schedule::noise_seed)).
    pub seed: u64,
}

fn default_confirm() -> bool {
    true
}

/// What the campaign does when a run fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailurePolicy {
    /// Run it again after the rest, up to `max_retries` times; then stop.
    Retry,
    /// Record it as failed and go on with the next run.
    Skip,
    /// Stop the campaign (resume redoes the run).
    #[default]
    Stop,
}

/// One suspension variant to test, a `[[variants]]` entry; tested in the file's order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantEntry {
    /// Must be the suspension file's `[variant] name`; names the run folders.
    pub name: String,
    /// The suspension file, relative to the plan file.
    pub suspension: PathBuf,
}

const MAX_NAME_LEN: usize = 64;

/// A name that becomes a folder or file name: letters, digits, `.`, `_`, `-`, not starting with
/// a dot. `None` if fine, else why not.
pub fn name_problem(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("must not be empty".into());
    }
    if name.len() > MAX_NAME_LEN {
        return Some(format!(
            "is {} characters long, at most {MAX_NAME_LEN}",
            name.len()
        ));
    }
    if name.starts_with('.') {
        return Some(format!(
            "`{name}` must not start with a dot (it names a folder)"
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-')))
    {
        return Some(format!(
            "`{name}` has `{c}`: use letters, digits, `.`, `_` and `-` only (it names a folder)"
        ));
    }
    None
}

fn check_name(issues: &mut Vec<Issue>, field: String, name: &str) {
    if let Some(problem) = name_problem(name) {
        issues.push(Issue::new(field, problem));
    }
}

impl Validate for PlanFile {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        self.campaign.validate(&join_path(path, "campaign"), issues);
        if self.variants.is_empty() {
            issues.push(Issue::new(
                join_path(path, "variants"),
                "at least one [[variants]] is needed",
            ));
        } else {
            let n = self.variants.len() as f64;
            limits::VARIANTS.check(issues, join_path(path, "variants"), n);
        }
        for (i, v) in self.variants.iter().enumerate() {
            let vpath = join_path(path, &format!("variants[{i}]"));
            check_name(issues, join_path(&vpath, "name"), &v.name);
            if self.variants[..i].iter().any(|w| w.name == v.name) {
                issues.push(Issue::new(
                    join_path(&vpath, "name"),
                    format!("variant `{}` is listed twice", v.name),
                ));
            }
            if v.suspension.as_os_str().is_empty() {
                issues.push(Issue::new(
                    join_path(&vpath, "suspension"),
                    "must name a suspension file",
                ));
            }
        }
        if self.excitations.is_empty() {
            issues.push(Issue::new(
                join_path(path, "excitations"),
                "at least one [excitations.<name>] is needed",
            ));
        } else {
            let n = self.excitations.len() as f64;
            limits::EXCITATIONS.check(issues, join_path(path, "excitations"), n);
        }
        for (name, spec) in &self.excitations {
            let epath = join_path(path, &format!("excitations.{}", path_key(name)));
            check_name(issues, epath.clone(), name);
            spec.validate(&epath, issues);
            if let ExcitationSpec::Road(road) = spec
                && road.seed.is_none()
            {
                issues.push(Issue::new(
                    epath,
                    "a campaign's road needs its own `seed`, so that every repeat and every \
                     variant is driven over the same profile (e.g. seed = 8608)",
                ));
            }
        }
    }
}

impl Validate for CampaignSection {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        check_name(issues, join_path(path, "name"), &self.name);
        if self.rig.as_os_str().is_empty() {
            issues.push(Issue::new(
                join_path(path, "rig"),
                "must name the rig config file",
            ));
        }
        let field = |key: &str| join_path(path, key);
        if let Some(r) = self.repeats {
            limits::REPEATS.check(issues, field("repeats"), f64::from(r));
        }
        if let Some(r) = self.rest_s {
            limits::REST_S.check(issues, field("rest_s"), r);
        }
        if let Some(c) = self.rest_until_oil_c {
            limits::REST_UNTIL_OIL_C.check(issues, field("rest_until_oil_c"), c);
        }
        match (self.rest_until_oil_c, self.rest_max_s) {
            (Some(_), None) => issues.push(Issue::new(
                field("rest_max_s"),
                "rest_until_oil_c needs rest_max_s: how long a rest may wait for the oil before \
                 the campaign stops (e.g. rest_max_s = 1800.0)",
            )),
            (None, Some(_)) => issues.push(Issue::new(
                field("rest_max_s"),
                "bounds the wait for the oil: set rest_until_oil_c too, or leave rest_max_s out",
            )),
            (Some(_), Some(m)) => {
                if limits::REST_MAX_S.check(issues, field("rest_max_s"), m)
                    && let Some(r) = self.rest_s
                    && m < r
                {
                    issues.push(Issue::new(
                        field("rest_max_s"),
                        format!(
                            "{m} s is shorter than rest_s = {r} s: a rest lasts at least rest_s"
                        ),
                    ));
                }
            }
            (None, None) => {}
        }
        if let Some(d) = self.excitation_s {
            limits::EXCITATION_S.check(issues, field("excitation_s"), d);
        }
        let retries = f64::from(self.max_retries);
        limits::MAX_RETRIES.check(issues, field("max_retries"), retries);
        if self.on_failure == FailurePolicy::Retry && self.max_retries == 0 {
            issues.push(Issue::new(
                join_path(path, "max_retries"),
                "on_failure = \"retry\" needs max_retries of 1 or more",
            ));
        }
    }
}

/// The excitation names in the order the text writes them (`text` must parse as TOML; names
/// not found in it, which cannot happen for text that deserialised, go last).
pub fn excitation_order(text: &str, names: impl IntoIterator<Item = String>) -> Vec<String> {
    let doc = toml::de::DeTable::parse(text).ok();
    let positions: BTreeMap<String, usize> = doc
        .as_ref()
        .and_then(|doc| sub_table(doc.get_ref(), "excitations"))
        .map(|t| {
            t.iter()
                .map(|(k, _)| (k.get_ref().to_string(), k.span().start))
                .collect()
        })
        .unwrap_or_default();
    let mut names: Vec<String> = names.into_iter().collect();
    names.sort_by_key(|n| positions.get(n).copied().unwrap_or(usize::MAX));
    names
}

/// Whether the excitation table `name` in `text` writes `duration_s` itself (else the campaign
/// default applies).
pub fn sets_duration(text: &str, name: &str) -> bool {
    let Ok(doc) = toml::de::DeTable::parse(text) else {
        return false;
    };
    sub_table(doc.get_ref(), "excitations")
        .and_then(|e| sub_table(e, name))
        .is_some_and(|t| t.iter().any(|(k, _)| k.get_ref().as_ref() == "duration_s"))
}

fn sub_table<'a, 'i>(
    table: &'a toml::de::DeTable<'i>,
    key: &str,
) -> Option<&'a toml::de::DeTable<'i>> {
    table
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .and_then(|(_, v)| match v.get_ref() {
            toml::de::DeValue::Table(t) => Some(t),
            _ => None,
        })
}

/// The duration an excitation spec declares, if its kind has one (a drive file's length is the
/// file's).
pub fn spec_duration_s(spec: &ExcitationSpec) -> Option<f64> {
    match spec {
        ExcitationSpec::Step(s) => Some(s.duration_s),
        ExcitationSpec::Sine(s) => Some(s.duration_s),
        ExcitationSpec::Road(s) => Some(s.duration_s),
        ExcitationSpec::Sweep(s) => Some(s.duration_s),
        ExcitationSpec::Replay(_) => None,
    }
}

/// Sets the duration of a spec whose kind has one.
pub fn set_spec_duration_s(spec: &mut ExcitationSpec, duration_s: f64) {
    match spec {
        ExcitationSpec::Step(s) => s.duration_s = duration_s,
        ExcitationSpec::Sine(s) => s.duration_s = duration_s,
        ExcitationSpec::Road(s) => s.duration_s = duration_s,
        ExcitationSpec::Sweep(s) => s.duration_s = duration_s,
        ExcitationSpec::Replay(_) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_become_folders() {
        assert_eq!(name_problem("step-0.05m"), None);
        assert_eq!(name_problem("road_class-D.2"), None);
        assert!(name_problem("").is_some());
        assert!(name_problem(".hidden").unwrap().contains("dot"));
        assert!(name_problem("a/b").unwrap().contains('/'));
        assert!(name_problem("a b").is_some());
        assert!(name_problem(&"x".repeat(65)).is_some());
    }

    #[test]
    fn order_is_the_text_order() {
        let text = "[excitations.\"step-0.05m\"]\nkind='step'\n[excitations.road-class-d]\nkind='road'\n\
                    [excitations.a-sine]\nkind='sine'\n";
        let names = ["a-sine", "road-class-d", "step-0.05m"].map(String::from);
        assert_eq!(
            excitation_order(text, names),
            ["step-0.05m", "road-class-d", "a-sine"]
        );
    }

    #[test]
    fn explicit_durations_are_seen() {
        let text = "[excitations.a]\nkind='step'\nduration_s = 3.0\n[excitations.b]\nkind='step'\n";
        assert!(sets_duration(text, "a"));
        assert!(!sets_duration(text, "b"));
        assert!(!sets_duration(text, "c"));
    }
}
