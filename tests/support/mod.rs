//! Test support for the rigd package's integration tests and benches, as ripgrep's `testutil`:
//! where the repository and its rig configs are, a scratch folder per test, and one submodule per
//! kind of set-up the tests share (the `rigd` binary as a process, campaign plans and journals,
//! the recording fixture, the synthetic campaign of the report tests, runs against the emulated
//! bench, a test's child process, a `rigd serve` daemon driven through the client). A test uses it as `mod support;`, a bench as
//! `#[path = "../tests/support/mod.rs"] mod support;`.

// Every test binary compiles this whole module and uses only a part of it; what one leaves unused
// another uses.
#![allow(dead_code)]

pub mod campaign;
pub mod child;
pub mod daemon;
pub mod process;
pub mod record;
pub mod report;
pub mod run;

use std::path::PathBuf;

/// The repository (the rigd package's folder).
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The repository's `rig-configs/`: the 3WPG-3000 rig, its DBC, the suspensions, the campaigns.
pub fn rig_configs() -> PathBuf {
    repo().join("rig-configs")
}

/// A fresh, empty folder for one test, named after the test binary, its process and `name`: two
/// test binaries, or two checkouts testing at once, never share one. It is under the system's
/// temporary folder, which every uid can traverse (the daemon tests reach a socket in it as
/// another user) and where a socket path stays well under its 108-byte limit.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "rigd-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
