//! The campaign folder's layout: where the plan, the journal, the recordings and the report are,
//! and which run a recording's path names (`runs/<variant>/<excitation>/run-NN.mcap`).
//!
//! [`scan`] is the only function here that touches the disk: it lists what is there, sorted, reads
//! the plan and the journal and hashes the inputs (each through `rig_core::input_file`, with the
//! size bound of its kind), so that everything after it is a pure function of the listing and the
//! files' contents.

use std::path::{Path, PathBuf};

use rig_core::digest::sha256_hex;
use rig_core::input_file;

use super::model::RunId;

/// The campaign folder's names, as the campaign writes them.
pub use crate::campaign::folder::{INPUTS_DIR, JOURNAL_FILE, PLAN_FILE, REPORT_DIR, RUNS_DIR};
/// The plots' folder in the report folder.
pub const PLOTS_DIR: &str = "plots";

/// What a file under `runs/` is, by its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FileKind {
    /// `run-NN.mcap`: a run that ended and was closed.
    Finished,
    /// `run-NN.mcap.partial`: a run that did not end cleanly (the writer never renamed it).
    Partial,
    /// `run-NN.mcap.interrupted-<k>`: a `.partial` the campaign moved aside before redoing the run.
    Interrupted,
    /// Anything else.
    Other,
}

impl FileKind {
    /// The kind of a file under `runs/`, by its name.
    pub fn of(file_name: &str) -> FileKind {
        if file_name.ends_with(".mcap") {
            FileKind::Finished
        } else if file_name.ends_with(".mcap.partial") {
            FileKind::Partial
        } else if file_name.contains(".mcap.interrupted-") {
            FileKind::Interrupted
        } else {
            FileKind::Other
        }
    }
}

/// One file found under `runs/`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FoundFile {
    /// Path relative to the campaign folder, `/`-separated: how the report names it.
    pub rel_path: String,
    /// The file's path (the campaign folder joined with `rel_path`).
    pub path: PathBuf,
    /// What it is, by its name.
    pub kind: FileKind,
    /// `runs/<variant>/<excitation>/<name>`: the variant and excitation folders; `None` for a file
    /// at another depth.
    pub variant: Option<String>,
    /// The excitation folder, as for `variant`.
    pub excitation: Option<String>,
}

/// A file under `inputs/` (the copies of the rig config, DBC, suspension and drive files the
/// campaign froze) and its sha256 now.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// Path relative to the campaign folder, `/`-separated (`inputs/suspensions/original.toml`).
    pub rel_path: String,
    /// Its sha256, lowercase hex, or why it could not be read.
    pub sha256: Result<String, String>,
}

/// The campaign folder as found on disk.
#[derive(Debug, Clone, PartialEq)]
pub struct Listing {
    /// The text of `plan.toml`, if it is there and is UTF-8.
    pub plan: Option<String>,
    /// The sha256 of `plan.toml`'s bytes, when it was read.
    pub plan_sha256: Option<String>,
    /// Every file under `inputs/`, sorted by path, hashed.
    pub inputs: Vec<InputFile>,
    /// The text of `journal.jsonl`, if it is there and is UTF-8.
    pub journal: Option<String>,
    /// Sorted by `rel_path`.
    pub files: Vec<FoundFile>,
    /// Problems reading the folder that do not stop the report (an unreadable plan, say).
    pub notes: Vec<String>,
}

/// Lists the campaign folder. Errors only when `runs/` exists but cannot be listed.
pub fn scan(campaign_dir: &Path) -> Result<Listing, (PathBuf, std::io::Error)> {
    let mut notes = Vec::new();
    let mut read_text = |name: &str, max_bytes: u64| -> Option<String> {
        match input_file::read_to_string(&campaign_dir.join(name), max_bytes) {
            Ok(text) => Some(text),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => {
                notes.push(format!("{name}: cannot be read ({e}), ignored"));
                None
            }
        }
    };
    let plan = read_text(PLAN_FILE, input_file::CONFIG_MAX_BYTES);
    let journal = read_text(JOURNAL_FILE, input_file::JOURNAL_MAX_BYTES);

    let mut inputs = Vec::new();
    let inputs_dir = campaign_dir.join(INPUTS_DIR);
    if inputs_dir.is_dir() {
        let mut found = Vec::new();
        // inputs/, inputs/suspensions/ and the drive files' folders: a few levels at most.
        walk(&inputs_dir, INPUTS_DIR, 0, 4, &mut found)?;
        for file in found {
            // The largest kind of input is a drive file: every input is within its bound.
            let sha256 = input_file::read(&file.path, input_file::DRIVE_FILE_MAX_BYTES)
                .map(|bytes| sha256_hex(&bytes))
                .map_err(|e| e.to_string());
            inputs.push(InputFile {
                rel_path: file.rel_path,
                sha256,
            });
        }
        inputs.sort_by(|a, b| a.rel_path.cmp(&b.rel_path));
    }

    let mut files = Vec::new();
    let runs = campaign_dir.join(RUNS_DIR);
    if runs.is_dir() {
        // runs/<variant>/<excitation>/: deeper folders are not part of the layout.
        walk(&runs, RUNS_DIR, 0, 2, &mut files)?;
    }
    files.sort_by(|a, b| a.rel_path.cmp(&b.rel_path));
    Ok(Listing {
        plan_sha256: plan.as_deref().map(|t| sha256_hex(t.as_bytes())),
        plan,
        journal,
        inputs,
        files,
        notes,
    })
}

/// Every file under `dir` (named `rel` in the report), descending `max_depth` folders at most.
fn walk(
    dir: &Path,
    rel: &str,
    depth: usize,
    max_depth: usize,
    out: &mut Vec<FoundFile>,
) -> Result<(), (PathBuf, std::io::Error)> {
    let entries = std::fs::read_dir(dir).map_err(|e| (dir.to_path_buf(), e))?;
    for entry in entries {
        let entry = entry.map_err(|e| (dir.to_path_buf(), e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let rel_path = format!("{rel}/{name}");
        let path = entry.path();
        if path.is_dir() {
            if depth < max_depth {
                walk(&path, &rel_path, depth + 1, max_depth, out)?;
            }
            continue;
        }
        let (variant, excitation) = match layout_parts(&rel_path) {
            Some((v, e, _)) => (Some(v.to_string()), Some(e.to_string())),
            None => (None, None),
        };
        out.push(FoundFile {
            kind: FileKind::of(&name),
            rel_path,
            path,
            variant,
            excitation,
        });
    }
    Ok(())
}

/// `runs/<variant>/<excitation>/<file>` split into its three parts.
fn layout_parts(rel_path: &str) -> Option<(&str, &str, &str)> {
    let mut parts = rel_path.split('/');
    match (
        parts.next(),
        parts.next(),
        parts.next(),
        parts.next(),
        parts.next(),
    ) {
        (Some(RUNS_DIR), Some(v), Some(e), Some(f), None) => Some((v, e, f)),
        _ => None,
    }
}

/// The repeat a file name gives: `run-07.mcap`, `run-07.mcap.partial` -> 7.
pub fn repeat_from_file_name(file_name: &str) -> Option<u32> {
    let digits: String = file_name
        .strip_prefix("run-")?
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// The run a path in the layout names, if it follows the layout.
pub fn run_id_from_path(rel_path: &str) -> Option<RunId> {
    let (variant, excitation, file) = layout_parts(rel_path)?;
    Some(RunId {
        variant: variant.to_string(),
        excitation: excitation.to_string(),
        repeat: repeat_from_file_name(file)?,
    })
}

/// A path as some other tool wrote it (absolute, or relative to the campaign folder, with either
/// separator) in the report's form: relative to the campaign folder, `/`-separated.
pub fn normalize_path(path: &str, campaign_dir: &Path) -> String {
    let p = Path::new(path);
    let rel = p.strip_prefix(campaign_dir).unwrap_or(p);
    let text = rel.to_string_lossy().replace('\\', "/");
    text.trim_start_matches("./").to_string()
}

/// A name made safe for a file name: letters, digits, `.`, `-` and `_` kept, the rest `_`.
pub fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_in_the_layout_name_their_run() {
        assert_eq!(
            run_id_from_path("runs/original/step-0.05m/run-07.mcap"),
            Some(RunId {
                variant: "original".into(),
                excitation: "step-0.05m".into(),
                repeat: 7
            })
        );
        assert_eq!(
            run_id_from_path("runs/original/road/run-12.mcap.interrupted-1").map(|r| r.repeat),
            Some(12)
        );
        assert_eq!(run_id_from_path("runs/original/run-01.mcap"), None);
        assert_eq!(run_id_from_path("runs/a/b/notes.txt"), None);
    }

    #[test]
    fn file_kinds_follow_the_writer_and_the_campaign_runner() {
        assert_eq!(FileKind::of("run-01.mcap"), FileKind::Finished);
        assert_eq!(FileKind::of("run-01.mcap.partial"), FileKind::Partial);
        assert_eq!(
            FileKind::of("run-01.mcap.interrupted-2"),
            FileKind::Interrupted
        );
        assert_eq!(FileKind::of("notes.txt"), FileKind::Other);
    }

    #[test]
    fn the_plan_and_journal_are_read_as_text_and_the_inputs_hashed() {
        let dir = std::env::temp_dir().join(format!("rigd-folder-scan-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("inputs/suspensions")).unwrap();
        std::fs::write(dir.join(PLAN_FILE), b"na\xffme").unwrap();
        std::fs::write(dir.join(JOURNAL_FILE), "{}\n").unwrap();
        std::fs::write(dir.join("inputs/suspensions/a.toml"), "abc").unwrap();
        let listing = scan(&dir).unwrap();
        assert_eq!(listing.plan, None);
        assert_eq!(listing.plan_sha256, None);
        assert_eq!(listing.journal.as_deref(), Some("{}\n"));
        assert_eq!(
            listing.notes,
            ["plan.toml: cannot be read (not UTF-8 text (byte 2 is not valid UTF-8)), ignored"]
        );
        assert_eq!(
            listing.inputs,
            [InputFile {
                rel_path: "inputs/suspensions/a.toml".into(),
                sha256: Ok(sha256_hex(b"abc")),
            }]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn journal_paths_are_made_relative_to_the_campaign() {
        let dir = Path::new("/data/campaigns/paper");
        assert_eq!(
            normalize_path("/data/campaigns/paper/runs/a/b/run-01.mcap", dir),
            "runs/a/b/run-01.mcap"
        );
        assert_eq!(
            normalize_path("./runs/a/b/run-01.mcap", dir),
            "runs/a/b/run-01.mcap"
        );
        assert_eq!(file_safe("step 0.05m/x"), "step_0.05m_x");
    }
}
