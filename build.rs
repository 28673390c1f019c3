//! Tells the build where it came from, for every recording's `software` metadata, every report's
//! traceability block (`record::SoftwareInfo::current`) and `rigd --version`:
//!
//! - `RIGD_GIT_REVISION`: the git commit (`git rev-parse HEAD` of the checkout, a worktree too);
//! - `RIGD_GIT_DIRTY`: `true` when the sources compiled into rigd differ from that commit
//!   (uncommitted changes to [`SOURCES`]; untracked files are not sources), `false` when not;
//! - `RIGD_BUILD_PROFILE`: cargo's profile, `debug` or `release`;
//! - `RIGD_VERSION_LINE`: the three in one line, what `rigd --version` prints after the name.
//!
//! A packager that builds outside a checkout sets `RIGD_GIT_REVISION` (and `RIGD_GIT_DIRTY`, if it
//! knows) itself. Without git, or outside a checkout, the build has no commit and says so ("commit
//! not recorded"); nothing fails.

use std::path::Path;
use std::process::Command;

/// What goes into the binary, relative to the workspace root: a change to any of them makes the
/// build "modified". Tests, docs and the shipped configs are not compiled in (rigd reads configs
/// at run time and records each one's sha256).
const SOURCES: &[&str] = &[
    "Cargo.toml",
    "Cargo.lock",
    "build.rs",
    "src",
    "rig-core/Cargo.toml",
    "rig-core/src",
    "sim-rig/Cargo.toml",
    "sim-rig/src",
    "optim/Cargo.toml",
    "optim/src",
];

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?;
    Some(text.trim().to_string())
}

/// The commit of the checkout, or `None` outside one (or without git).
fn commit_from_git() -> Option<String> {
    let commit = git(&["rev-parse", "HEAD"])?;
    (commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit())).then_some(commit)
}

/// Whether the tracked [`SOURCES`] differ from HEAD (staged or not).
fn dirty_from_git() -> Option<bool> {
    let mut args = vec!["status", "--porcelain", "--untracked-files=no", "--"];
    args.extend_from_slice(SOURCES);
    git(&args).map(|status| !status.is_empty())
}

/// Build again when HEAD moves (HEAD itself, the branch it points to, packed-refs), when the index
/// changes (a `git add` or commit can clear or set the dirty flag) and when a source changes.
/// Only paths that exist: a missing one would rerun every build.
fn watch_checkout() {
    let mut watched = vec![
        git(&["rev-parse", "--git-path", "HEAD"]),
        git(&["rev-parse", "--git-path", "index"]),
        git(&["rev-parse", "--git-path", "packed-refs"]),
    ];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(git(&["rev-parse", "--git-path", &branch]));
    }
    watched.extend(SOURCES.iter().map(|s| Some(s.to_string())));
    for path in watched.into_iter().flatten() {
        if Path::new(&path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}

fn main() {
    println!("cargo:rerun-if-env-changed=RIGD_GIT_REVISION");
    println!("cargo:rerun-if-env-changed=RIGD_GIT_DIRTY");
    let (commit, dirty) = match std::env::var("RIGD_GIT_REVISION") {
        Ok(commit) => (
            Some(commit),
            std::env::var("RIGD_GIT_DIRTY").ok().map(|d| d == "true"),
        ),
        Err(_) => {
            let commit = commit_from_git();
            if commit.is_some() {
                watch_checkout();
            }
            let dirty = commit.as_ref().and_then(|_| dirty_from_git());
            (commit, dirty)
        }
    };
    // Cargo gives a build script `PROFILE`: `release` for the release profile and profiles that
    // inherit it, `debug` otherwise.
    let profile = std::env::var("PROFILE").unwrap_or_else(|_| "unknown".to_string());

    if let Some(commit) = &commit {
        println!("cargo:rustc-env=RIGD_GIT_REVISION={commit}");
    }
    if let Some(dirty) = dirty {
        println!("cargo:rustc-env=RIGD_GIT_DIRTY={dirty}");
    }
    println!("cargo:rustc-env=RIGD_BUILD_PROFILE={profile}");
    // For tests/build_info.rs, which checks the flag against `git status` of the same paths.
    println!("cargo:rustc-env=RIGD_SOURCE_PATHS={}", SOURCES.join(" "));
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    let origin = match (&commit, dirty) {
        (Some(c), Some(true)) => format!("commit {c}, modified"),
        (Some(c), _) => format!("commit {c}"),
        (None, _) => "commit not recorded".to_string(),
    };
    println!("cargo:rustc-env=RIGD_VERSION_LINE={version} ({origin}, {profile} build)");
}
