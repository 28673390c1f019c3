//! What a recording says about its run: the rig, the suspension variant with its parameters, the
//! excitation with its seed and window, the run (campaign, repeat index, time origin) and the
//! software. Stored as MCAP metadata records (string maps), one per struct here, so that a report
//! can recompute every metric from the recording alone.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so they read back exactly.

use std::collections::BTreeMap;

/// One MCAP metadata record: a name and a string map.
pub type MetadataRecord = BTreeMap<String, String>;

/// Metadata record names.
pub const RIG: &str = "rig";
/// The `variant` record: [`VariantInfo`].
pub const VARIANT: &str = "variant";
/// The `excitation` record: [`ExcitationInfo`].
pub const EXCITATION: &str = "excitation";
/// The `run` record: [`RunInfo`].
pub const RUN: &str = "run";
/// The `software` record: [`SoftwareInfo`].
pub const SOFTWARE: &str = "software";
/// Written when the file is created: format version.
pub const RECORDING: &str = "recording";
/// Written by `rigd import` only: [`ImportInfo`], where the recording's bus came from.
pub const IMPORT: &str = "import";
/// Written by `finish`: message counts and drops. Absent in a file that was never finished.
pub const RECORDING_END: &str = "recording_end";

/// Version of the recording layout (channels, schemas, metadata keys) written by this code
/// (docs/recording.md). Every earlier format is still read (`super::legacy`).
/// - 3: schemas generated from the message types, one JSON type per field (a non-finite or
///   absent value is left out, never `null`), so that Foxglove reads every channel; `/events` is
///   a `foxglove.Log` (schema `foxglove.Log`, `level` 2 to 5); `/can/frames` data is base64.
/// - 2: `/sensors` names the body acceleration `body_acceleration_mps2` /
///   `body_acceleration_valid` (format 1: `body_accel_m_s2` / `body_accel_valid`).
pub const FORMAT_VERSION: u32 = 3;

/// Everything about a run that is not a message.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetadata {
    /// The bench as configured, record [`RIG`].
    pub rig: RigInfo,
    /// The suspension variant under test, record [`VARIANT`].
    pub variant: VariantInfo,
    /// The excitation and its window, record [`EXCITATION`].
    pub excitation: ExcitationInfo,
    /// Which run of which campaign, and the run time base's origin, record [`RUN`].
    pub run: RunInfo,
    /// The build that wrote the file, record [`SOFTWARE`].
    pub software: SoftwareInfo,
}

/// The bench as configured for the run.
#[derive(Debug, Clone, PartialEq)]
pub struct RigInfo {
    /// The rig config's name.
    pub name: String,
    /// Tire spring stiffness k_t: tire dynamic load = k_t * tire deflection.
    pub tire_stiffness_n_per_m: f64,
    /// Static load on the tire spring, (m_s + m_u) g of the fitted variant, N: the reference of
    /// the dynamic load coefficient (DLC = std of the dynamic load / static load).
    pub static_tire_load_n: f64,
    /// DAQ sample rate f_s: sample time = t0 + counter / f_s.
    pub sample_rate_hz: f64,
    /// Control-loop rate, Hz: one actuator command per tick.
    pub control_rate_hz: f64,
    /// The CAN interface the run used (`can0`, or the virtual bus's name).
    pub can_interface: String,
    /// The bus bitrate, bit/s.
    pub bitrate_bps: u32,
}

/// The suspension variant under test, with every parameter as the config gave it.
#[derive(Debug, Clone, PartialEq)]
pub struct VariantInfo {
    /// The variant's name (the suspension file's `[variant] name`, or the campaign's).
    pub name: String,
    /// Parameter name (with its unit, e.g. `sprung_mass_kg`) to value, as text.
    pub parameters: BTreeMap<String, String>,
}

/// The excitation signal and the window the metrics are taken over.
#[derive(Debug, Clone, PartialEq)]
pub struct ExcitationInfo {
    /// `step`, `iso8608`, `sine`, ...
    pub kind: String,
    /// Seed of a random excitation (road profile), if it has one.
    pub seed: Option<u64>,
    /// Start of the excitation on the run time base, s.
    pub start_s: f64,
    /// Length of the excitation, s; its window is `[start_s, start_s + duration_s)`.
    pub duration_s: f64,
    /// The rest at the start position just before `start_s`, s: each channel's mean over
    /// `[start_s - pre_roll_s, start_s)` is its static level. 0 when the run had no pre-roll.
    pub pre_roll_s: f64,
    /// For a step excitation, when the step is applied on the run time base, s.
    pub step_start_s: Option<f64>,
    /// The signal's own parameters (e.g. `class = D`, `amplitude_m = 0.05`), as text.
    pub parameters: BTreeMap<String, String>,
}

impl ExcitationInfo {
    /// The metrics window `[start_s, start_s + duration_s)` on the run time base.
    pub fn window_s(&self) -> (f64, f64) {
        (self.start_s, self.start_s + self.duration_s)
    }
}

/// Which run of the campaign this is.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// The campaign's name; empty for a run outside a campaign.
    pub campaign: String,
    /// e.g. `original/step/run-01`.
    pub run_id: String,
    /// 1-based repeat index within its variant and excitation.
    pub repeat_index: u32,
    /// Origin of the run time base (`t_s = 0`), ns since the Unix epoch.
    pub t0_unix_ns: u64,
}

/// The software that wrote the recording: which rigd, built from what (`build.rs`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub struct SoftwareInfo {
    /// rigd's package version (`CARGO_PKG_VERSION`).
    pub rigd_version: String,
    /// The git commit rigd was built from, if the build knew it.
    pub git_revision: Option<String>,
    /// Whether the sources compiled in had uncommitted changes to `git_revision`; `None` when the
    /// build did not know (no git) or the recording predates the key.
    pub git_dirty: Option<bool>,
    /// Cargo's build profile, `debug` or `release`; `None` in recordings that predate the key.
    pub build_profile: Option<String>,
}

impl SoftwareInfo {
    /// This build, as `build.rs` described it.
    pub fn current() -> Self {
        Self {
            rigd_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: option_env!("RIGD_GIT_REVISION").map(str::to_string),
            git_dirty: option_env!("RIGD_GIT_DIRTY").map(|d| d == "true"),
            build_profile: Some(env!("RIGD_BUILD_PROFILE").to_string()),
        }
    }

    /// One line for people: `rigd 0.1.0, commit <sha> (modified), release build`; what is not
    /// known is said so.
    pub fn describe(&self) -> String {
        let mut text = format!("rigd {}, ", self.rigd_version);
        match &self.git_revision {
            Some(c) => text.push_str(&format!("commit {c}")),
            None => text.push_str("commit not recorded (built outside a git checkout)"),
        }
        match self.git_dirty {
            Some(true) => text.push_str(" with uncommitted changes"),
            Some(false) => {}
            None if self.git_revision.is_some() => {
                text.push_str(" (whether modified not recorded)")
            }
            None => {}
        }
        match &self.build_profile {
            Some(p) => text.push_str(&format!(", {p} build")),
            None => text.push_str(", build profile not recorded"),
        }
        text
    }
}

/// The traceability of a recording `rigd import` made from a bus log (record [`IMPORT`]): a
/// reader that does not know the record ignores it, so the format did not change.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImportInfo {
    /// The log's path as given to `rigd import`.
    pub source: String,
    /// The log's sha256, lowercase hex.
    pub source_sha256: String,
    /// `candump` or `asc`.
    pub source_format: String,
    /// How the run time base's origin was found (`run.t0_unix_ns`).
    pub time_base: String,
}

impl ImportInfo {
    /// The `import` record.
    pub fn to_record(&self) -> MetadataRecord {
        record([
            ("source", self.source.clone()),
            ("source_sha256", self.source_sha256.clone()),
            ("source_format", self.source_format.clone()),
            ("time_base", self.time_base.clone()),
        ])
    }

    /// Parses an `import` record written by [`ImportInfo::to_record`].
    pub fn from_record(r: &MetadataRecord) -> Result<Self, MetadataError> {
        let f = Fields {
            name: IMPORT,
            map: r,
        };
        Ok(Self {
            source: f.text("source")?,
            source_sha256: f.text("source_sha256")?,
            source_format: f.text("source_format")?,
            time_base: f.text("time_base")?,
        })
    }
}

/// What `finish` writes: totals as the writer counted them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingEnd {
    /// Messages written, per topic name.
    pub messages: BTreeMap<String, u64>,
    /// Messages the writer task's queue dropped (0 when the recorder was used directly).
    pub dropped_messages: u64,
}

/// A metadata record that is missing or malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetadataError {
    /// A record is not in the file.
    #[error("metadata record `{record}` is missing")]
    MissingRecord {
        /// The record's name.
        record: &'static str,
    },
    /// A record lacks a key it must have.
    #[error("metadata record `{record}` has no key `{key}`")]
    MissingKey {
        /// The record's name.
        record: &'static str,
        /// The missing key.
        key: String,
    },
    /// A key's value does not parse as its type.
    #[error("metadata record `{record}`, key `{key}`: `{value}` is not {expected}")]
    BadValue {
        /// The record's name.
        record: &'static str,
        /// The key.
        key: String,
        /// The value as written.
        value: String,
        /// What it should be (`a number`, `an unsigned 64-bit integer`, ...).
        expected: &'static str,
    },
    /// A variant or excitation parameter has the name of one of the record's own keys.
    #[error(
        "metadata record `{record}`: parameter `{key}` clashes with a key the record uses itself"
    )]
    ReservedKey {
        /// The record's name.
        record: &'static str,
        /// The parameter's name.
        key: String,
    },
}

const VARIANT_KEYS: [&str; 1] = ["name"];
const EXCITATION_KEYS: [&str; 6] = [
    "kind",
    "seed",
    "start_s",
    "duration_s",
    "pre_roll_s",
    "step_start_s",
];

impl RunMetadata {
    /// The metadata records, by name, in the order they are written.
    pub fn to_records(&self) -> Result<Vec<(&'static str, MetadataRecord)>, MetadataError> {
        let rig = &self.rig;
        let rig_record = record([
            ("name", rig.name.clone()),
            (
                "tire_stiffness_n_per_m",
                rig.tire_stiffness_n_per_m.to_string(),
            ),
            ("static_tire_load_n", rig.static_tire_load_n.to_string()),
            ("sample_rate_hz", rig.sample_rate_hz.to_string()),
            ("control_rate_hz", rig.control_rate_hz.to_string()),
            ("can_interface", rig.can_interface.clone()),
            ("bitrate_bps", rig.bitrate_bps.to_string()),
        ]);

        let mut variant = record([("name", self.variant.name.clone())]);
        merge_parameters(
            VARIANT,
            &mut variant,
            &VARIANT_KEYS,
            &self.variant.parameters,
        )?;

        let ex = &self.excitation;
        let mut excitation = record([
            ("kind", ex.kind.clone()),
            ("start_s", ex.start_s.to_string()),
            ("duration_s", ex.duration_s.to_string()),
            ("pre_roll_s", ex.pre_roll_s.to_string()),
        ]);
        if let Some(seed) = ex.seed {
            excitation.insert("seed".into(), seed.to_string());
        }
        if let Some(step_start_s) = ex.step_start_s {
            excitation.insert("step_start_s".into(), step_start_s.to_string());
        }
        merge_parameters(
            EXCITATION,
            &mut excitation,
            &EXCITATION_KEYS,
            &ex.parameters,
        )?;

        let run = record([
            ("campaign", self.run.campaign.clone()),
            ("run_id", self.run.run_id.clone()),
            ("repeat_index", self.run.repeat_index.to_string()),
            ("t0_unix_ns", self.run.t0_unix_ns.to_string()),
        ]);

        let mut software = record([("rigd_version", self.software.rigd_version.clone())]);
        if let Some(rev) = &self.software.git_revision {
            software.insert("git_revision".into(), rev.clone());
        }
        if let Some(dirty) = self.software.git_dirty {
            software.insert("git_dirty".into(), dirty.to_string());
        }
        if let Some(profile) = &self.software.build_profile {
            software.insert("build_profile".into(), profile.clone());
        }

        Ok(vec![
            (RIG, rig_record),
            (VARIANT, variant),
            (EXCITATION, excitation),
            (RUN, run),
            (SOFTWARE, software),
        ])
    }

    /// Parses the records written by [`RunMetadata::to_records`].
    pub fn from_records(records: &BTreeMap<String, MetadataRecord>) -> Result<Self, MetadataError> {
        let rig = Fields::of(records, RIG)?;
        let variant = Fields::of(records, VARIANT)?;
        let excitation = Fields::of(records, EXCITATION)?;
        let run = Fields::of(records, RUN)?;
        let software = Fields::of(records, SOFTWARE)?;
        Ok(Self {
            rig: RigInfo {
                name: rig.text("name")?,
                tire_stiffness_n_per_m: rig.number("tire_stiffness_n_per_m")?,
                static_tire_load_n: rig.number("static_tire_load_n")?,
                sample_rate_hz: rig.number("sample_rate_hz")?,
                control_rate_hz: rig.number("control_rate_hz")?,
                can_interface: rig.text("can_interface")?,
                bitrate_bps: rig.parse("bitrate_bps", "an unsigned 32-bit integer")?,
            },
            variant: VariantInfo {
                name: variant.text("name")?,
                parameters: variant.rest(&VARIANT_KEYS),
            },
            excitation: ExcitationInfo {
                kind: excitation.text("kind")?,
                seed: excitation.optional("seed", "an unsigned 64-bit integer")?,
                start_s: excitation.number("start_s")?,
                duration_s: excitation.number("duration_s")?,
                pre_roll_s: excitation.number("pre_roll_s")?,
                step_start_s: excitation.optional("step_start_s", "a number")?,
                parameters: excitation.rest(&EXCITATION_KEYS),
            },
            run: RunInfo {
                campaign: run.text("campaign")?,
                run_id: run.text("run_id")?,
                repeat_index: run.parse("repeat_index", "an unsigned 32-bit integer")?,
                t0_unix_ns: run.parse("t0_unix_ns", "an unsigned 64-bit integer")?,
            },
            software: SoftwareInfo {
                rigd_version: software.text("rigd_version")?,
                git_revision: software.optional("git_revision", "text")?,
                git_dirty: software.optional("git_dirty", "`true` or `false`")?,
                build_profile: software.optional("build_profile", "text")?,
            },
        })
    }
}

impl RecordingEnd {
    /// The `recording_end` record: `dropped_messages` and `messages <topic>` per topic.
    pub fn to_record(&self) -> MetadataRecord {
        let mut r = record([("dropped_messages", self.dropped_messages.to_string())]);
        for (topic, n) in &self.messages {
            r.insert(format!("messages {topic}"), n.to_string());
        }
        r
    }

    /// Parses a `recording_end` record written by [`RecordingEnd::to_record`].
    pub fn from_record(r: &MetadataRecord) -> Result<Self, MetadataError> {
        let fields = Fields {
            name: RECORDING_END,
            map: r,
        };
        let mut messages = BTreeMap::new();
        for (key, value) in r {
            if let Some(topic) = key.strip_prefix("messages ") {
                let n = value.parse().map_err(|_| MetadataError::BadValue {
                    record: RECORDING_END,
                    key: key.clone(),
                    value: value.clone(),
                    expected: "an unsigned 64-bit integer",
                })?;
                messages.insert(topic.to_string(), n);
            }
        }
        Ok(Self {
            messages,
            dropped_messages: fields.parse("dropped_messages", "an unsigned 64-bit integer")?,
        })
    }
}

fn record<const N: usize>(pairs: [(&str, String); N]) -> MetadataRecord {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

fn merge_parameters(
    name: &'static str,
    into: &mut MetadataRecord,
    reserved: &[&str],
    parameters: &BTreeMap<String, String>,
) -> Result<(), MetadataError> {
    for (key, value) in parameters {
        if reserved.contains(&key.as_str()) {
            return Err(MetadataError::ReservedKey {
                record: name,
                key: key.clone(),
            });
        }
        into.insert(key.clone(), value.clone());
    }
    Ok(())
}

/// Typed access to one record, with errors that name the record and key.
struct Fields<'a> {
    name: &'static str,
    map: &'a MetadataRecord,
}

impl<'a> Fields<'a> {
    fn of(
        records: &'a BTreeMap<String, MetadataRecord>,
        name: &'static str,
    ) -> Result<Self, MetadataError> {
        records
            .get(name)
            .map(|map| Fields { name, map })
            .ok_or(MetadataError::MissingRecord { record: name })
    }

    fn text(&self, key: &str) -> Result<String, MetadataError> {
        self.map
            .get(key)
            .cloned()
            .ok_or_else(|| MetadataError::MissingKey {
                record: self.name,
                key: key.to_string(),
            })
    }

    fn parse<T: std::str::FromStr>(
        &self,
        key: &str,
        expected: &'static str,
    ) -> Result<T, MetadataError> {
        let value = self.text(key)?;
        value.parse().map_err(|_| MetadataError::BadValue {
            record: self.name,
            key: key.to_string(),
            value: value.clone(),
            expected,
        })
    }

    fn number(&self, key: &str) -> Result<f64, MetadataError> {
        self.parse(key, "a number")
    }

    fn optional<T: std::str::FromStr>(
        &self,
        key: &str,
        expected: &'static str,
    ) -> Result<Option<T>, MetadataError> {
        if self.map.contains_key(key) {
            self.parse(key, expected).map(Some)
        } else {
            Ok(None)
        }
    }

    fn rest(&self, reserved: &[&str]) -> BTreeMap<String, String> {
        self.map
            .iter()
            .filter(|(k, _)| !reserved.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recording_end_round_trips() {
        let end = RecordingEnd {
            messages: [
                ("/sensors".to_string(), 10_000),
                ("/can/frames".to_string(), 40_000),
            ]
            .into(),
            dropped_messages: 3,
        };
        assert_eq!(RecordingEnd::from_record(&end.to_record()).unwrap(), end);
    }
}
