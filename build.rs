//! Gives the build its git commit, `RIGD_GIT_REVISION`, which every recording's `software`
//! metadata and every report's traceability block carry (`record::SoftwareInfo::current`).
//!
//! A packager that builds outside a checkout sets `RIGD_GIT_REVISION` itself; otherwise it is
//! `git rev-parse HEAD` of the checkout (a worktree too). Without git, or outside a checkout, the
//! build has no commit and says so ("not recorded"); nothing fails. Uncommitted changes are not
//! detected: the commit names what the tree was built from only for a clean tree.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?;
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=RIGD_GIT_REVISION");
    if std::env::var_os("RIGD_GIT_REVISION").is_some() {
        // `option_env!` reads it from the environment directly.
        return;
    }
    let Some(commit) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    if commit.len() != 40 || !commit.bytes().all(|b| b.is_ascii_hexdigit()) {
        return;
    }
    println!("cargo:rustc-env=RIGD_GIT_REVISION={commit}");
    // Build again when HEAD moves: HEAD itself (a checkout), the branch it points to (a commit)
    // and packed-refs (a gc). Only files that exist: a missing one would rerun every build.
    let mut watched = vec![git(&["rev-parse", "--git-path", "HEAD"])];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(git(&["rev-parse", "--git-path", &branch]));
    }
    watched.push(git(&["rev-parse", "--git-path", "packed-refs"]));
    for path in watched.into_iter().flatten() {
        if Path::new(&path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
