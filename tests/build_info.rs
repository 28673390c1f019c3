//! The build's traceability (issue 16 item 4): the commit, the dirty flag and the profile that
//! `build.rs` gives the build are the checkout's, and `rigd --version` and every recording's
//! `software` metadata say them.

mod support;

use rigd::record::SoftwareInfo;
use support::process::rigd_output;

/// `git` in the workspace, or `None` when there is no git or no checkout (a packager's build).
fn git(args: &[&str]) -> Option<String> {
    let out = std::process::Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

#[test]
fn the_build_names_the_checkouts_commit_and_whether_its_sources_were_modified() {
    let this = SoftwareInfo::current();
    assert_eq!(this.rigd_version, env!("CARGO_PKG_VERSION"));
    // Tests build with the dev profile.
    assert_eq!(this.build_profile.as_deref(), Some("debug"));
    if std::env::var_os("RIGD_GIT_REVISION").is_some() {
        return; // a packager's build: the revision is theirs
    }
    let Some(head) = git(&["rev-parse", "HEAD"]) else {
        assert_eq!(this.git_revision, None);
        return;
    };
    assert_eq!(this.git_revision.as_deref(), Some(head.as_str()));
    // The paths build.rs counts as the binary's sources.
    let mut args = vec!["status", "--porcelain", "--untracked-files=no", "--"];
    args.extend(env!("RIGD_SOURCE_PATHS").split(' '));
    let status = git(&args).unwrap();
    assert_eq!(
        this.git_dirty,
        Some(!status.is_empty()),
        "git status: {status}"
    );
}

#[test]
fn version_says_the_commit_the_dirty_flag_and_the_profile() {
    let (code, out, err) = rigd_output(&["--version"]);
    assert_eq!(code, 0, "{err}");
    let this = SoftwareInfo::current();
    let line = out.trim_end();
    assert!(
        line.starts_with(&format!("rigd {} (", this.rigd_version)),
        "{line}"
    );
    assert!(line.ends_with(", debug build)"), "{line}");
    match &this.git_revision {
        Some(commit) => assert!(line.contains(&format!("commit {commit}")), "{line}"),
        None => assert!(line.contains("commit not recorded"), "{line}"),
    }
    assert_eq!(
        line.contains(", modified"),
        this.git_dirty == Some(true),
        "{line}"
    );
}

#[test]
fn describe_says_what_is_not_known() {
    let old = SoftwareInfo {
        rigd_version: "0.1.0".into(),
        git_revision: Some("abc1234".into()),
        git_dirty: None,
        build_profile: None,
    };
    assert_eq!(
        old.describe(),
        "rigd 0.1.0, commit abc1234 (whether modified not recorded), build profile not recorded"
    );
    let modified = SoftwareInfo {
        git_dirty: Some(true),
        build_profile: Some("release".into()),
        ..old
    };
    assert_eq!(
        modified.describe(),
        "rigd 0.1.0, commit abc1234 with uncommitted changes, release build"
    );
}
