//! Test-only folders for the service's unit tests: the repository (its rig configs and plans),
//! and a fresh scratch folder per test, named by the process so that parallel runs do not meet.

use std::path::PathBuf;

/// The repository's root (the `rigd` package).
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// An empty folder `<tmp>/rigd-<what>-<pid>-<name>`, emptied if a previous run left it.
pub fn scratch(what: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigd-{what}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
