//! `rigd completions` and `rigd man`: generated from the clap definitions, so every subcommand and
//! flag is there; the bash script parses, and every page is a man page `man -l` could show. And
//! every `rigd` command line the docs show names real subcommands and flags (issue 17 item 9).

mod support;

use clap::Parser;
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

#[test]
fn the_man_pages_and_the_bash_completion_cover_every_subcommand() {
    let dir = scratch("man-every");
    let (code, _, err) = rigd_output(&["man", "--out-dir", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, bash, err) = rigd_output(&["completions", "bash"]);
    assert_eq!(code, 0, "{err}");
    let names = rigd::cli::app::command_names();
    assert!(names.len() > 20, "{names:?}");
    for name in &names {
        let page = std::fs::read_to_string(dir.join(format!("{name}.1")))
            .unwrap_or_else(|e| panic!("no man page {name}.1: {e}"));
        assert!(
            page.contains(&format!(".TH {name}")),
            "{name}.1: {page:.300}"
        );
        // Listed on its parent's page, and completed by bash after its parent's words.
        if let Some((parent, sub)) = name.rsplit_once('-') {
            let parent_page = std::fs::read_to_string(dir.join(format!("{parent}.1"))).unwrap();
            assert!(
                parent_page.contains(&format!("{}\\-{sub}(1)", parent.replace('-', "\\-"))),
                "{parent}.1 does not list {name}(1)"
            );
            assert!(
                bash.contains(&format!("{})", name.replace('-', "__subcmd__"))),
                "the bash completion has no case for {name}"
            );
        }
    }
}

/// The Markdown files whose `rigd` command lines are checked.
const DOCS: [&str; 3] = ["README.md", "deploy/README.md", "docs"];

/// Every Markdown file of [`DOCS`], with its text.
fn docs() -> Vec<(String, String)> {
    let mut files = Vec::new();
    for entry in DOCS {
        let path = support::repo().join(entry);
        let paths: Vec<std::path::PathBuf> = if path.is_dir() {
            let mut found: Vec<_> = std::fs::read_dir(&path)
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "md"))
                .collect();
            found.sort();
            found
        } else {
            vec![path]
        };
        for p in paths {
            let name = p
                .strip_prefix(support::repo())
                .unwrap()
                .display()
                .to_string();
            files.push((name, std::fs::read_to_string(&p).unwrap()));
        }
    }
    files
}

/// `text` without its usage notation: `<placeholder>` becomes one word, `[optional parts]` go
/// (the command must parse without them).
fn without_usage_notation(text: &str) -> String {
    let mut out = String::new();
    let mut depth = 0usize;
    let mut in_angle = false;
    for c in text.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth = depth.saturating_sub(1),
            '<' if depth == 0 => in_angle = true,
            '>' if in_angle => {
                in_angle = false;
                out.push_str("PLACEHOLDER");
            }
            _ if depth > 0 || in_angle => {}
            _ => out.push(c),
        }
    }
    out
}

/// The `rigd` command lines of `text`: every inline code span that starts with `rigd `, and every
/// command in a fenced block (continuation lines joined, comments dropped, split at `&&`, `;` and
/// pipes, redirections cut), `cargo run --release -- ARGS` read as `rigd ARGS`. Each with whether
/// it is complete (from a fenced block, no `...`): those must parse, the others only name real
/// subcommands and flags.
fn command_lines(text: &str) -> Vec<(String, bool)> {
    let mut found = Vec::new();
    let mut fenced = false;
    let mut pending = String::new();
    let mut prose = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            let line = line.split(" #").next().unwrap_or("").trim_end();
            if let Some(head) = line.strip_suffix('\\') {
                pending.push_str(head);
                pending.push(' ');
                continue;
            }
            pending.push_str(line);
            // Before the split: `<a>` and `[a|b]` are notation, not redirections and pipes.
            let command = without_usage_notation(&std::mem::take(&mut pending));
            for part in command
                .split("&&")
                .flat_map(|p| p.split(';'))
                .flat_map(|p| p.split('|'))
            {
                let part = part.split('>').next().unwrap_or("").trim();
                let part = match part.strip_prefix("cargo run --release -- ") {
                    Some(rest) => format!("rigd {rest}"),
                    None => part.to_string(),
                };
                if part.starts_with("rigd ") || part == "rigd" {
                    found.push((words(&part), !part.contains("...")));
                }
            }
        } else {
            prose.push_str(line);
            prose.push(' ');
        }
    }
    // Inline code spans may run over a line break.
    for (k, span) in prose.split('`').enumerate() {
        if k % 2 == 1 && span.starts_with("rigd ") {
            found.push((words(span), false));
        }
    }
    found
}

/// `text` with its whitespace runs made single spaces.
fn words(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Why `line` is wrong: an unknown subcommand or flag, or (when `complete`) a refusal by the
/// parser itself.
fn problem(line: &str, complete: bool) -> Option<String> {
    let words: Vec<String> = without_usage_notation(line)
        .split_whitespace()
        .map(|w| w.trim_matches(|c| c == '"' || c == '\'').to_string())
        .collect();
    let mut cmd = rigd::cli::app::command();
    cmd.build();
    let mut path = vec!["rigd".to_string()];
    let mut descending = true;
    for w in &words[1..] {
        if let Some(flag) = w.strip_prefix("--") {
            let flag = flag.split('=').next().unwrap_or(flag);
            if !cmd.get_arguments().any(|a| a.get_long() == Some(flag)) && flag != "help" {
                return Some(format!("`{}` has no --{flag}", path.join(" ")));
            }
            descending = false;
        } else if descending {
            match cmd.find_subcommand(w).cloned() {
                Some(sub) => {
                    path.push(w.clone());
                    cmd = sub;
                }
                None => descending = false,
            }
        }
    }
    if complete && let Err(e) = rigd::cli::app::Cli::try_parse_from(&words) {
        return Some(e.to_string());
    }
    None
}

#[test]
fn every_rigd_command_line_in_the_docs_names_real_subcommands_and_flags() {
    let mut problems = Vec::new();
    let mut checked = 0;
    for (file, text) in docs() {
        for (line, complete) in command_lines(&text) {
            checked += 1;
            if let Some(p) = problem(&line, complete) {
                problems.push(format!("{file}: `{line}`: {p}"));
            }
        }
    }
    assert!(checked > 50, "only {checked} command lines found");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_checker_finds_a_wrong_flag_and_a_line_that_does_not_parse() {
    assert!(problem("rigd check --config FILE", false).is_some());
    assert_eq!(problem("rigd check FILE", true), None);
    assert!(problem("rigd campaign run", true).is_some(), "no plan");
    assert_eq!(
        problem(
            "rigd campaign run <plan> [--sim [--realtime]] [--bus can0]",
            true
        ),
        None
    );
    let doc =
        "x `rigd run\n--bus vcan0 ...` y\n```sh\nrigd a \\\n  --b # c\nls | rigd d > f\n```\n";
    assert_eq!(
        command_lines(doc),
        [
            ("rigd a --b".to_string(), true),
            ("rigd d".to_string(), true),
            ("rigd run --bus vcan0 ...".to_string(), false),
        ]
    );
}
