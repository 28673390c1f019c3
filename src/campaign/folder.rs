//! The campaign folder on disk, `campaigns/<name>-<UTC time>/`:
//!
//! ```text
//! plan.toml        the resolved plan, frozen: defaults written out, paths into inputs/
//! inputs/          copies of every file the plan uses: the rig config and its DBC, the
//!                  suspension files (inputs/suspensions/<variant>.toml), drive files
//! journal.jsonl    see `journal`
//! runs/<variant>/<excitation>/run-NN.mcap
//! report/          written by the report at the end
//! ```
//!
//! Freezing copies the inputs in, so that resuming depends neither on the working directory nor
//! on later edits to the files, and the folder can be moved as a whole. Nothing here deletes a
//! file: what is in a run's way is renamed aside.

use rig_core::input_file;
use std::collections::BTreeMap;
use std::fs;
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

use rig_core::excitation::ExcitationSpec;
use serde::Serialize;
use sha2::{Digest as _, Sha256};

use super::journal::sync_parent;
use super::plan::{CampaignSection, PlanFile, VariantEntry};
use super::plan_load::Plan;
use super::resume::{MoveAside, RunFiles};
use super::schedule::PlannedRun;
use super::utc;

/// The frozen plan's file name in the campaign folder.
pub const PLAN_FILE: &str = "plan.toml";
/// The journal's file name in the campaign folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";
/// The folder the inputs are copied into, in the campaign folder.
pub const INPUTS_DIR: &str = "inputs";
/// The folder the report is written to, in the campaign folder.
pub const REPORT_DIR: &str = "report";
/// The recordings' folder in the campaign folder (`runs/<variant>/<excitation>/run-NN.mcap`).
pub const RUNS_DIR: &str = "runs";

/// A file operation on the campaign folder failed, or the plan cannot be frozen.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// A file operation failed.
    #[error("{path}: cannot {action}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done (`copy the input`, `move aside`, ...).
        action: &'static str,
        /// The operating system's error.
        source: io::Error,
    },
    /// The rig config's DBC is not below the rig config's folder, so it cannot be copied into
    /// the campaign at the same place relative to the rig config.
    #[error(
        "{rig}: the DBC `{dbc}` is not below the rig config's folder, so it cannot be copied into \
         the campaign beside it; move it there or give the campaign a rig config that names it so"
    )]
    DbcOutside {
        /// The rig config file.
        rig: PathBuf,
        /// The DBC path as the rig config gives it.
        dbc: PathBuf,
    },
    /// A file to move aside cannot go where it is meant to: that name is already there (never
    /// overwritten).
    #[error("{path}: cannot move aside: {to} already exists")]
    AsideTaken {
        /// The file to move.
        path: PathBuf,
        /// The name already taken.
        to: PathBuf,
    },
}

fn io_err<'a>(path: &'a Path, action: &'static str) -> impl FnOnce(io::Error) -> FolderError + 'a {
    move |source| FolderError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// Creates `<root>/<name>-<UTC time>` (with `-2`, `-3`... if that exists already).
pub fn create_folder(root: &Path, name: &str, now_ns: u64) -> Result<PathBuf, FolderError> {
    fs::create_dir_all(root).map_err(io_err(root, "create the campaigns folder"))?;
    let stem = format!("{name}-{}", utc::compact_s(now_ns));
    for k in 1u32.. {
        let dir = if k == 1 {
            root.join(&stem)
        } else {
            root.join(format!("{stem}-{k}"))
        };
        match fs::create_dir(&dir) {
            Ok(()) => {
                sync_parent(&dir).map_err(io_err(&dir, "sync the campaigns folder"))?;
                return Ok(dir);
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io_err(&dir, "create the campaign folder")(e)),
        }
    }
    unreachable!("an unbounded range ends only by returning")
}

/// Checksums of what freezing wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frozen {
    /// sha256 of `plan.toml`.
    pub plan_sha256: String,
    /// Path relative to the folder (`inputs/...`) to sha256, for every copied input.
    pub inputs: BTreeMap<String, String>,
}

/// Copies the plan's inputs into `dir/inputs` and writes `dir/plan.toml`: the plan with every
/// default written out and every path pointing at the copies.
pub fn freeze(plan: &Plan, dir: &Path) -> Result<Frozen, FolderError> {
    let mut inputs = BTreeMap::new();
    let mut copy = |from: &Path, rel: PathBuf| -> Result<String, FolderError> {
        let to = dir.join(&rel);
        if let Some(parent) = to.parent() {
            fs::create_dir_all(parent).map_err(io_err(parent, "create a folder for the inputs"))?;
        }
        // The largest input is a drive file; configs are far smaller.
        let bytes = input_file::read(from, input_file::DRIVE_FILE_MAX_BYTES)
            .map_err(io_err(from, "read an input of the plan"))?;
        write_durable(&to, &bytes)?;
        let rel_text = rel_string(&rel);
        inputs.insert(rel_text.clone(), sha256_hex(&bytes));
        Ok(rel_text)
    };

    let inputs_dir = PathBuf::from(INPUTS_DIR);
    let rig_name = plan.rig_path.file_name().unwrap_or_default();
    let rig_rel = copy(&plan.rig_path, inputs_dir.join(rig_name))?;
    if !plan
        .rig
        .dbc
        .components()
        .all(|c| matches!(c, Component::Normal(_)))
    {
        return Err(FolderError::DbcOutside {
            rig: plan.rig_path.clone(),
            dbc: plan.rig.dbc.clone(),
        });
    }
    copy(&plan.dbc_path, inputs_dir.join(&plan.rig.dbc))?;

    let mut variants = Vec::new();
    for v in &plan.variants {
        let rel = copy(
            &v.suspension_path,
            inputs_dir
                .join("suspensions")
                .join(format!("{}.toml", v.name)),
        )?;
        variants.push(VariantEntry {
            name: v.name.clone(),
            suspension: PathBuf::from(rel),
        });
    }
    let mut excitations = Vec::new();
    for e in &plan.excitations {
        let mut spec = e.spec.clone();
        if let ExcitationSpec::Replay(replay) = &mut spec {
            let file_name = replay
                .file
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let rel = copy(
                &replay.file,
                inputs_dir
                    .join("drives")
                    .join(format!("{}-{file_name}", e.name)),
            )?;
            replay.file = PathBuf::from(rel);
        }
        excitations.push((e.name.clone(), spec));
    }
    let campaign = CampaignSection {
        name: plan.name.clone(),
        description: plan.description.clone(),
        rig: PathBuf::from(rig_rel),
        repeats: Some(plan.repeats),
        rest_s: Some(plan.rest_s),
        rest_until_oil_c: plan.rest_until_oil_c,
        rest_max_s: plan.rest_until_oil_c.map(|_| plan.rest_max_s),
        excitation_s: None,
        confirm: plan.confirm,
        on_failure: plan.on_failure,
        max_retries: plan.max_retries,
        seed: plan.seed,
    };
    let header = format!(
        "# Frozen by rigd from {} when the campaign started: defaults written out, paths into inputs/.\n\
         # Do not edit: resume refuses a plan whose sha256 differs from the journal's.\n\n",
        plan.path.display()
    );
    let text = header + &plan_text(&campaign, &variants, &excitations);
    let plan_path = dir.join(PLAN_FILE);
    write_durable(&plan_path, text.as_bytes())?;
    Ok(Frozen {
        plan_sha256: sha256_hex(text.as_bytes()),
        inputs,
    })
}

/// A plan file's text with the excitations in the given order (a TOML map would sort them).
pub fn plan_text(
    campaign: &CampaignSection,
    variants: &[VariantEntry],
    excitations: &[(String, ExcitationSpec)],
) -> String {
    #[derive(Serialize)]
    struct Head<'a> {
        campaign: &'a CampaignSection,
        variants: &'a [VariantEntry],
    }
    let mut text = toml::to_string(&Head { campaign, variants })
        .expect("a campaign section and variants serialise to TOML");
    for (name, spec) in excitations {
        // Names are restricted to letters, digits, `.`, `_`, `-`: quoting needs no escapes.
        text.push_str(&format!("\n[excitations.\"{name}\"]\n"));
        text.push_str(&toml::to_string(spec).expect("an excitation spec serialises to TOML"));
    }
    text
}

/// The frozen plan file as the type the loader reads (for tests and `status`).
pub fn read_plan_file(dir: &Path) -> Result<PlanFile, rig_core::config::ConfigError> {
    rig_core::config::load_toml(&dir.join(PLAN_FILE))
}

/// Writes a new file and makes it durable (data and directory entry).
fn write_durable(path: &Path, bytes: &[u8]) -> Result<(), FolderError> {
    fs::write(path, bytes)
        .and_then(|()| fs::File::open(path)?.sync_all())
        .and_then(|()| sync_parent(path))
        .map_err(io_err(path, "write"))
}

pub use rig_core::digest::sha256_hex;

/// sha256 of a file, read in blocks.
pub fn sha256_file(path: &Path) -> Result<String, FolderError> {
    let mut file = fs::File::open(path).map_err(io_err(path, "open to checksum"))?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = file
            .read(&mut buf)
            .map_err(io_err(path, "read to checksum"))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(rig_core::digest::hex(&hasher.finalize()))
}

/// A relative path as journal text, `/`-separated.
pub fn rel_string(path: &Path) -> String {
    path.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// What is on disk for `run` in the campaign folder `dir`.
pub fn run_files(dir: &Path, run: &PlannedRun) -> Result<RunFiles, FolderError> {
    let file = dir.join(&run.file);
    let run_dir = file.parent().unwrap_or(dir);
    let mut taken = std::collections::BTreeSet::new();
    match fs::read_dir(run_dir) {
        Ok(entries) => {
            for entry in entries {
                let entry = entry.map_err(io_err(run_dir, "list"))?;
                taken.insert(entry.file_name().to_string_lossy().into_owned());
            }
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(io_err(run_dir, "list")(e)),
    }
    let name = file
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let final_sha256 = if taken.contains(&name) {
        Some(sha256_file(&file)?)
    } else {
        None
    };
    Ok(RunFiles {
        final_sha256,
        partial: taken.contains(&format!("{name}.partial")),
        taken,
    })
}

/// Renames a file aside (refusing to replace anything) and syncs its folder.
pub fn move_aside(dir: &Path, m: &MoveAside) -> Result<(), FolderError> {
    let (from, to) = (dir.join(&m.from), dir.join(&m.to));
    if to.symlink_metadata().is_ok() {
        return Err(FolderError::AsideTaken { path: from, to });
    }
    fs::rename(&from, &to).map_err(io_err(&from, "move aside"))?;
    sync_parent(&to).map_err(io_err(&to, "sync the run folder"))
}

/// Creates the folder of a run's recording.
pub fn create_run_dir(dir: &Path, run: &PlannedRun) -> Result<(), FolderError> {
    let run_dir = dir.join(&run.file);
    let run_dir = run_dir.parent().unwrap_or(dir);
    fs::create_dir_all(run_dir).map_err(io_err(run_dir, "create the run folder"))
}
