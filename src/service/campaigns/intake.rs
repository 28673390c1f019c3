//! A plan as the daemon receives it, text from a client, turned into a [`Plan`] for this daemon's
//! bench: where its relative paths point ([`plan_base_dir`]), the check that it names the rig
//! config the daemon runs ([`RigIdentity`]: the daemon owns one bench), and an error told only as
//! far as the client may know the files it describes ([`super::disclosure`]).

use std::path::{Path, PathBuf};

use rig_core::config::{ConfigError, Issue, locate_issues};

use super::disclosure;
use crate::campaign::{Plan, load_plan_text};
use crate::service::peer::Peer;

/// The directory a posted plan's relative paths (rig config, suspension files, drive files) are
/// resolved against: the directory of the client's `source` path when that is absolute and the
/// daemon can read the file there (the technician runs `rigd start` on the daemon's machine,
/// outside a sandbox that hides it), else `fallback` (`<rig config dir>/campaigns/`, so that a
/// plan kept beside the bench config, like `rig-configs/campaigns/paper-protocol.toml`, works
/// either way).
pub fn plan_base_dir(source: &str, fallback: &Path) -> PathBuf {
    let path = Path::new(source);
    let readable = path.is_absolute() && path.is_file() && std::fs::File::open(path).is_ok();
    match path.parent() {
        Some(parent) if readable => parent.to_path_buf(),
        _ => fallback.to_path_buf(),
    }
}

/// The rig config the daemon was started with: a plan must name this file, or an identical copy.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RigIdentity {
    /// Canonical path.
    pub path: PathBuf,
    /// sha256 of the file (hex): an identical copy elsewhere is the same rig.
    pub sha256: String,
}

/// The daemon's rig config cannot be resolved or read.
#[derive(Debug, thiserror::Error)]
#[error("{}: {why}", path.display())]
pub struct RigIdentityError {
    /// The path given.
    pub path: PathBuf,
    /// The operating system's error.
    pub why: String,
}

impl RigIdentity {
    /// The identity of the rig config at `path`: its canonical path and sha256.
    pub fn of(path: &Path) -> Result<Self, RigIdentityError> {
        let err = |why: String| RigIdentityError {
            path: path.to_path_buf(),
            why,
        };
        let canonical = std::fs::canonicalize(path).map_err(|e| err(e.to_string()))?;
        let sha256 = config_sha256(&canonical).map_err(|e| err(e.to_string()))?;
        Ok(Self {
            path: canonical,
            sha256,
        })
    }

    /// Why `rig_path` is not this rig config, or `None` if it is (the same file, or the same bytes).
    pub fn mismatch(&self, rig_path: &Path) -> Option<String> {
        if std::fs::canonicalize(rig_path).is_ok_and(|p| p == self.path) {
            return None;
        }
        let found = match config_sha256(rig_path) {
            Ok(sha) if sha == self.sha256 => return None,
            Ok(sha) => format!("sha256 {}", short(&sha)),
            Err(e) => format!("unreadable: {e}"),
        };
        Some(format!(
            "`{}` ({found}) is not this daemon's rig config {} (sha256 {}): the daemon runs one \
             bench; name that file or an identical copy",
            rig_path.display(),
            self.path.display(),
            short(&self.sha256)
        ))
    }
}

/// sha256 of a config file, read as every config is ([`rig_core::input_file`]: a FIFO swapped in
/// after the plan loaded is refused, not waited on).
fn config_sha256(path: &Path) -> std::io::Result<String> {
    let bytes = rig_core::input_file::read(path, rig_core::input_file::CONFIG_MAX_BYTES)?;
    Ok(rig_core::digest::sha256_hex(&bytes))
}

fn short(sha: &str) -> &str {
    sha.get(..12).unwrap_or(sha)
}

/// Loads a plan `peer` posted (`source` names it in messages; see [`plan_base_dir`] for
/// `fallback`) and checks it names this daemon's rig config; every problem is placed at its
/// file:line:column, and described only as far as `peer` may be told ([`disclosure`]).
///
/// [`disclosure`]: super::disclosure
pub fn load_posted_plan(
    text: &str,
    source: &str,
    fallback: &Path,
    rig: &RigIdentity,
    peer: &Peer,
) -> Result<Plan, ConfigError> {
    let base = plan_base_dir(source, fallback);
    let (loaded, read) = rig_core::input_file::noting_opened(|| {
        let plan = load_plan_text(text, source, &base)?;
        match rig.mismatch(&plan.rig_path) {
            None => Ok(plan),
            Some(why) => Err(locate_issues(
                source,
                text,
                &[Issue::new("campaign.rig", why)],
            )),
        }
    });
    loaded.map_err(|e| disclosure::for_client(e, text, source, &base, &read, peer))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        crate::service::test_dirs::scratch("intake", name)
    }

    #[test]
    fn relative_paths_follow_a_readable_absolute_source_else_the_fallback() {
        let dir = scratch("base");
        let plan = dir.join("plan.toml");
        std::fs::write(&plan, "x").unwrap();
        let fallback = Path::new("/etc/rigd/campaigns");
        assert_eq!(plan_base_dir(plan.to_str().unwrap(), fallback), dir);
        // Relative, missing, or a name that is no path at all: the fallback.
        assert_eq!(plan_base_dir("plan.toml", fallback), fallback);
        assert_eq!(
            plan_base_dir(dir.join("missing.toml").to_str().unwrap(), fallback),
            fallback
        );
        assert_eq!(plan_base_dir("posted plan", fallback), fallback);
        // A directory is not a plan file.
        assert_eq!(plan_base_dir(dir.to_str().unwrap(), fallback), fallback);
    }

    #[test]
    fn the_rig_is_the_same_file_or_the_same_bytes() {
        let dir = scratch("rig");
        let rig = dir.join("rig.toml");
        std::fs::write(&rig, "name = \"bench\"\n").unwrap();
        let id = RigIdentity::of(&rig).unwrap();
        assert_eq!(id.mismatch(&rig), None);
        // Through a different spelling of the same path.
        assert_eq!(id.mismatch(&dir.join(".").join("rig.toml")), None);
        let copy = dir.join("copy.toml");
        std::fs::copy(&rig, &copy).unwrap();
        assert_eq!(id.mismatch(&copy), None);
        let other = dir.join("other.toml");
        std::fs::write(&other, "name = \"bench\"\n# edited\n").unwrap();
        let why = id.mismatch(&other).unwrap();
        assert!(why.contains("other.toml") && why.contains("not this daemon's rig config"));
        assert!(
            id.mismatch(&dir.join("missing.toml"))
                .unwrap()
                .contains("unreadable")
        );
    }
}
