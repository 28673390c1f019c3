//! Where the report's numbers come from, for its first page: which bench (the simulated one, with
//! its model form, or the real one on its CAN interface), which clock, the campaign's id and
//! dates, the software that recorded the runs and the one that wrote the report, and the sha256
//! of every input (checked now against what the journal recorded when the campaign froze them).
//! Pure: built from the journal, the listing's hashes and the recordings' metadata.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::folder::InputFile;
use super::journal::Journal;
use super::model::UsedRun;
use crate::campaign::journal::ClockKind;
use crate::campaign::session::SIMULATED_BENCH;
use crate::campaign::utc::rfc3339_ns;
use crate::record::SoftwareInfo;

/// The bench the campaign ran on, as its journal says.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Bench {
    /// sim-rig's emulated bench, in process.
    Simulated {
        /// The model's equations (`physical` or `paper`, sim-rig's `Form`).
        model_form: String,
    },
    /// The real bench on a CAN interface.
    Can {
        /// The interface (`can0`).
        interface: String,
    },
    /// No journal (or no `campaign_started` in it): the report cannot say.
    Unknown,
}

/// One input file: its sha256 now and when the campaign froze it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct InputCheck {
    /// Relative to the campaign folder.
    pub file: String,
    /// Its sha256 now, when it could be read.
    pub sha256: Option<String>,
    /// Why it could not be read, when it could not.
    pub unreadable: Option<String>,
    /// What the journal's `campaign_started` recorded for it, if it names it.
    pub journaled: Option<String>,
}

impl InputCheck {
    fn new(file: &str, sha256: Result<String, String>, journaled: Option<String>) -> Self {
        let (sha256, unreadable) = match sha256 {
            Ok(s) => (Some(s), None),
            Err(e) => (None, Some(e)),
        };
        Self {
            file: file.to_string(),
            sha256,
            unreadable,
            journaled,
        }
    }

    /// The file is there and has the sha256 the journal recorded.
    pub fn matches(&self) -> bool {
        matches!((&self.sha256, &self.journaled), (Some(now), Some(then)) if now == then)
    }
}

/// A build of rigd and the runs it recorded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Build {
    /// Which rigd, built from what.
    #[serde(flatten)]
    pub software: SoftwareInfo,
    /// Runs in the figures recorded by it (0 for the report's own build).
    pub runs: usize,
}

/// The report's traceability block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Traceability {
    /// The campaign folder's name: the campaign's id (`<plan name>-<UTC start>`).
    pub campaign_id: String,
    /// The bench.
    pub bench: Bench,
    /// The campaign clock, when the journal says.
    pub clock: Option<ClockKind>,
    /// Processes that resumed the campaign.
    pub resumed: usize,
    /// The journal's first and last line, UTC (on the campaign clock: virtual in virtual time).
    pub first_utc: Option<String>,
    /// See `first_utc`.
    pub last_utc: Option<String>,
    /// The plan file the campaign was started from.
    pub plan_source: Option<String>,
    /// `plan.toml`: its sha256 now and the journal's.
    pub plan: InputCheck,
    /// Every file under `inputs/` and every input the journal names.
    pub inputs: Vec<InputCheck>,
    /// The builds that recorded the runs in the figures, by version and commit.
    pub recorded_by: Vec<Build>,
    /// The build that wrote this report.
    pub reported_by: Build,
}

impl Traceability {
    /// Whether the bench was the simulated one.
    pub fn simulated(&self) -> bool {
        matches!(self.bench, Bench::Simulated { .. })
    }

    /// Inputs whose sha256 now differs from the journal's, or that are missing or unreadable.
    pub fn mismatched(&self) -> impl Iterator<Item = &InputCheck> {
        std::iter::once(&self.plan)
            .chain(&self.inputs)
            .filter(|c| c.journaled.is_some() && !c.matches())
    }
}

/// The traceability of a campaign from what the report read.
pub fn traceability(
    campaign_id: &str,
    journal: Option<&Journal>,
    plan_sha256: Option<&str>,
    inputs: &[InputFile],
    runs: &[UsedRun],
) -> Traceability {
    let started = journal.and_then(|j| j.started.as_ref());
    let bench = match started {
        Some(s) if s.bench == SIMULATED_BENCH => Bench::Simulated {
            model_form: simulated_model_form(),
        },
        Some(s) => Bench::Can {
            interface: s.bench.clone(),
        },
        None => Bench::Unknown,
    };
    let utc = |ns: u64| {
        let text = rfc3339_ns(ns);
        format!("{} {} UTC", &text[..10], &text[11..19])
    };
    let journaled = started.map(|s| &s.inputs);
    let mut names: BTreeSet<&str> = inputs.iter().map(|i| i.rel_path.as_str()).collect();
    names.extend(
        journaled
            .into_iter()
            .flat_map(|m| m.keys().map(String::as_str)),
    );
    let now: BTreeMap<&str, &Result<String, String>> = inputs
        .iter()
        .map(|i| (i.rel_path.as_str(), &i.sha256))
        .collect();
    let inputs = names
        .into_iter()
        .map(|name| {
            InputCheck::new(
                name,
                now.get(name).map_or_else(
                    || Err("it is not in the folder".to_string()),
                    |r| (*r).clone(),
                ),
                journaled.and_then(|m| m.get(name)).cloned(),
            )
        })
        .collect();

    let mut builds: BTreeMap<SoftwareInfo, usize> = BTreeMap::new();
    for run in runs {
        *builds.entry(run.metadata.software.clone()).or_default() += 1;
    }
    Traceability {
        campaign_id: campaign_id.to_string(),
        bench,
        clock: started.map(|s| s.clock),
        resumed: journal.map_or(0, |j| j.resumed.len()),
        first_utc: journal.and_then(|j| j.span_unix_ns).map(|(a, _)| utc(a)),
        last_utc: journal.and_then(|j| j.span_unix_ns).map(|(_, b)| utc(b)),
        plan_source: started.map(|s| s.source.clone()),
        plan: InputCheck::new(
            super::folder::PLAN_FILE,
            plan_sha256
                .map(str::to_string)
                .ok_or_else(|| "it could not be read".to_string()),
            started.map(|s| s.plan_sha256.clone()),
        ),
        inputs,
        recorded_by: builds
            .into_iter()
            .map(|(software, runs)| Build { software, runs })
            .collect(),
        reported_by: Build {
            software: SoftwareInfo::current(),
            runs: 0,
        },
    }
}

/// The form of the model a `--sim` campaign's bench integrates: the emulated bench's default,
/// which every simulated campaign uses (`campaign::bench`); the recordings do not store it.
fn simulated_model_form() -> String {
    match sim_rig::bench::BenchOptions::default().form {
        sim_rig::model::Form::Physical => "physical".to_string(),
        sim_rig::model::Form::Paper => "paper".to_string(),
    }
}

/// What a model form means, for the reader.
pub fn describe_form(form: &str) -> &'static str {
    match form {
        "physical" => {
            "the paper's force laws (Eqs. 7 and 10) with gravity, about the computed static \
             equilibrium"
        }
        "paper" => "Eq. 13 as printed: no gravity, k_s(x) and c_s(x') about P0 and V0 at rest",
        _ => "a form this build does not know",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::journal::Started;

    fn journal(bench: &str) -> Journal {
        Journal {
            started: Some(Started {
                line: 1,
                bench: bench.into(),
                clock: ClockKind::Virtual,
                plan_sha256: "aa".into(),
                inputs: [("inputs/rig.toml".to_string(), "11".to_string())].into(),
                source: "/plans/p.toml".into(),
            }),
            span_unix_ns: Some((1_700_000_000_000_000_000, 1_700_000_060_500_000_000)),
            ..Journal::default()
        }
    }

    #[test]
    fn inputs_are_checked_against_the_journal_and_the_bench_is_named() {
        let listed = [
            InputFile {
                rel_path: "inputs/rig.toml".into(),
                sha256: Ok("11".into()),
            },
            InputFile {
                rel_path: "inputs/extra.toml".into(),
                sha256: Ok("22".into()),
            },
        ];
        let j = journal(SIMULATED_BENCH);
        let t = traceability("p-20231114T221320Z", Some(&j), Some("bb"), &listed, &[]);
        assert!(t.simulated());
        assert_eq!(t.first_utc.as_deref(), Some("2023-11-14 22:13:20 UTC"));
        assert_eq!(t.last_utc.as_deref(), Some("2023-11-14 22:14:20 UTC"));
        assert_eq!(t.inputs.len(), 2);
        let rig = t
            .inputs
            .iter()
            .find(|i| i.file == "inputs/rig.toml")
            .unwrap();
        assert!(rig.matches());
        // An input the journal does not name is listed, not a mismatch; the plan's changed sha is.
        let mismatched: Vec<&str> = t.mismatched().map(|c| c.file.as_str()).collect();
        assert_eq!(mismatched, ["plan.toml"]);

        let t = traceability("p", Some(&journal("can0")), None, &[], &[]);
        assert_eq!(
            t.bench,
            Bench::Can {
                interface: "can0".into()
            }
        );
        // The journaled input is gone from the folder.
        assert_eq!(
            t.inputs[0].unreadable.as_deref(),
            Some("it is not in the folder")
        );
        assert_eq!(t.mismatched().count(), 2);
        assert_eq!(
            traceability("p", None, None, &[], &[]).bench,
            Bench::Unknown
        );
    }
}
