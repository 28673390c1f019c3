//! `rigd completions` and `rigd man`: generated from the clap definitions, so every subcommand and
//! flag is there; the bash script parses, and every page is a man page `man -l` could show.

mod support;

use support::process::rigd_output;
use support::scratch;

#[test]
fn the_completion_scripts_name_every_subcommand_and_bash_parses_them() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let (code, out, err) = rigd_output(&["completions", shell]);
        assert_eq!(code, 0, "{shell}: {err}");
        for sub in ["campaign", "report", "serve", "watch", "--realtime"] {
            assert!(out.contains(sub), "{shell} completion lacks {sub}");
        }
    }
    let dir = scratch("completions");
    let (_, bash, _) = rigd_output(&["completions", "bash"]);
    let script = dir.join("rigd.bash");
    std::fs::write(&script, bash).unwrap();
    let check = std::process::Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}

#[test]
fn one_man_page_per_command() {
    let dir = scratch("man");
    let (code, _, err) = rigd_output(&["man", "--out-dir", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for page in [
        "rigd",
        "rigd-campaign",
        "rigd-campaign-run",
        "rigd-report",
        "rigd-serve",
    ] {
        let text = std::fs::read_to_string(dir.join(format!("{page}.1"))).unwrap();
        assert!(
            text.starts_with(".ie") || text.contains(".TH"),
            "{page}: {text:.200}"
        );
        assert!(text.contains(&format!(".TH {page}")), "{page}");
    }
    let run = std::fs::read_to_string(dir.join("rigd-campaign-run.1")).unwrap();
    assert!(run.contains("realtime") && run.contains("PLAN"), "{run}");
}
