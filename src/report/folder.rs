//! The campaign folder's layout: where the plan, the journal, the recordings and the report are,
//! and which run a recording's path names (`runs/<variant>/<excitation>/run-NN.mcap`).
//!
//! [`scan`] is the only function here that touches the disk: it lists what is there, sorted, so that
//! everything after it is a pure function of the listing and the files' contents.

use std::path::{Path, PathBuf};

use super::model::RunId;

/// The campaign folder's names, as the campaign writes them.
pub use crate::campaign::folder::{JOURNAL_FILE, PLAN_FILE, REPORT_DIR, RUNS_DIR};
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

/// The campaign folder as found on disk.
#[derive(Debug, Clone, PartialEq)]
pub struct Listing {
    /// The text of `plan.toml`, if it is there and is UTF-8.
    pub plan: Option<String>,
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
    let mut read_text = |name: &str| -> Option<String> {
        let path = campaign_dir.join(name);
        let max_bytes = if name.ends_with(".jsonl") {
            rig_core::input_file::JOURNAL_MAX_BYTES
        } else {
            rig_core::input_file::CONFIG_MAX_BYTES
        };
        match rig_core::input_file::read(&path, max_bytes) {
            Ok(bytes) => match String::from_utf8(bytes) {
                Ok(text) => Some(text),
                Err(_) => {
                    notes.push(format!("{name}: not UTF-8 text, ignored"));
                    None
                }
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => {
                notes.push(format!("{name}: cannot be read ({e}), ignored"));
                None
            }
        }
    };
    let plan = read_text(PLAN_FILE);
    let journal = read_text(JOURNAL_FILE);

    let mut files = Vec::new();
    let runs = campaign_dir.join(RUNS_DIR);
    if runs.is_dir() {
        walk(&runs, RUNS_DIR, 0, &mut files)?;
    }
    files.sort_by(|a, b| a.rel_path.cmp(&b.rel_path));
    Ok(Listing {
        plan,
        journal,
        files,
        notes,
    })
}

fn walk(
    dir: &Path,
    rel: &str,
    depth: usize,
    out: &mut Vec<FoundFile>,
) -> Result<(), (PathBuf, std::io::Error)> {
    let entries = std::fs::read_dir(dir).map_err(|e| (dir.to_path_buf(), e))?;
    for entry in entries {
        let entry = entry.map_err(|e| (dir.to_path_buf(), e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let rel_path = format!("{rel}/{name}");
        let path = entry.path();
        if path.is_dir() {
            // runs/<variant>/<excitation>/: deeper folders are not part of the layout.
            if depth < 2 {
                walk(&path, &rel_path, depth + 1, out)?;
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
