//! Output to a closed pipe (`rigd ... | head`): every command that prints a result ends quietly
//! with its own exit code, never a panic and never a hang (issue 15 finding 7, issue 17 item 6).
//! Rust ignores SIGPIPE, so a write to a closed pipe returns EPIPE, which `println!` turned into a
//! panic and exit 101; a command that follows a stream (`watch`, `monitor`) must stop following.
//!
//! The child's stdout is a pipe whose read end is closed before the child starts, so its first
//! write fails with EPIPE whatever the timing. One table of command lines covers every subcommand
//! of the command tree (`rigd::cli::app`): a subcommand added without a row here fails
//! [`every_subcommand_that_prints_ends_quietly_on_a_closed_pipe`].

mod support;

use std::path::Path;
use std::process::{Command, Stdio};

use support::daemon::{LIVENESS, Served};
use support::process::{RIGD, sim_campaign_args, sim_run_args};
use support::{repo, scratch};

/// The commands that print nothing on stdout, and why: no row of the table needs them.
const SILENT: [(&str, &str); 2] = [
    (
        "rigd-serve",
        "the daemon logs on stderr (or to the journal)",
    ),
    (
        "rigd-man",
        "writes the pages into --out-dir, says so on stderr",
    ),
];

/// Runs `program args` (with `--socket` when a daemon is given) with stdout a closed pipe: its
/// exit code and stderr. A command that does not end within the liveness limit fails the test.
fn with_closed_stdout(
    program: &str,
    args: &[&str],
    socket: Option<&Path>,
) -> (Option<i32>, String) {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let mut cmd = Command::new(program);
    cmd.args(args);
    if let Some(socket) = socket {
        cmd.arg("--socket").arg(socket);
    }
    let child = cmd
        .current_dir(repo())
        .stdin(Stdio::null())
        .stdout(writer)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let what = format!("{program} {args:?} with a closed stdout");
    let out = support::process::output_within(child, LIVENESS, &what);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The full name of the (sub)command `args` runs, as the man pages name it (`rigd-campaign-run`).
fn command_name(args: &[&str]) -> String {
    let mut cmd = rigd::cli::app::command();
    let mut name = "rigd".to_string();
    for arg in args {
        let Some(sub) = cmd.find_subcommand(arg).cloned() else {
            continue;
        };
        name = format!("{name}-{}", sub.get_name());
        cmd = sub;
    }
    name
}

/// One row: the command line and the exit code it has with an open stdout too.
struct Row {
    args: Vec<String>,
    code: i32,
}

fn row(args: &[&str], code: i32) -> Row {
    Row {
        args: args.iter().map(|a| a.to_string()).collect(),
        code,
    }
}

/// Runs each row with a closed stdout; the names of the commands run.
fn run_rows(rows: &[Row], socket: Option<&Path>) -> Vec<String> {
    let mut names = Vec::new();
    for Row { args, code } in rows {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (status, stderr) = with_closed_stdout(RIGD, &args, socket);
        assert!(!stderr.contains("panicked"), "rigd {args:?}: {stderr}");
        assert_eq!(status, Some(*code), "rigd {args:?}: {stderr}");
        names.push(command_name(&args));
    }
    names
}

#[test]
fn every_subcommand_that_prints_ends_quietly_on_a_closed_pipe() {
    let dir = scratch("closed-pipe");
    let rec = dir.join("run.mcap");
    let rec_arg = rec.to_str().unwrap();
    let drive = dir.join("drive.csv");
    std::fs::write(&drive, "t_s,displacement_m\n0,0\n0.5,0.01\n1,0\n").unwrap();
    let plan = support::campaign::short_steps("pipes", false).write(dir.join("pipes.toml"));
    let campaigns = dir.join("campaigns");
    let mut run = sim_run_args(rec_arg).to_vec();
    run.push("--json");
    let mut rows = vec![
        row(&["--help"], 0),
        row(&["--version"], 0),
        row(&["check", "rig-configs/3wpg-3000.toml"], 0),
        row(&["signal", "--stats", "step", "--height-m", "0.05"], 0),
        row(
            &[
                "signal",
                "--stats",
                "sine",
                "--amplitude-m",
                "0.01",
                "--frequency-hz",
                "2",
            ],
            0,
        ),
        row(
            &[
                "signal",
                "--stats",
                "road",
                "--class",
                "D",
                "--speed-mps",
                "3",
            ],
            0,
        ),
        row(
            &[
                "signal",
                "--stats",
                "sweep",
                "--amplitude-m",
                "0.01",
                "--start-frequency-hz",
                "0.5",
                "--end-frequency-hz",
                "5",
                "--duration-s",
                "5",
            ],
            0,
        ),
        row(
            &[
                "signal",
                "--stats",
                "replay",
                "--file",
                drive.to_str().unwrap(),
            ],
            0,
        ),
        row(&["signal", "--help"], 0),
        row(&run, 0),
        row(&["export", "--candump", rec_arg], 0),
        // Follows the bus until its reader is gone: without that, until --count.
        row(
            &[
                "monitor",
                "--bus",
                "virtual",
                "--config",
                "rig-configs/3wpg-3000.toml",
                "--no-demo",
                "--count",
                "1000000000",
            ],
            0,
        ),
        row(
            &sim_campaign_args(plan.to_str().unwrap(), campaigns.to_str().unwrap()),
            0,
        ),
        row(&["campaign", "--help"], 0),
        row(&["completions", "bash"], 0),
    ];
    let mut covered = run_rows(&rows, None);
    // The run's bus as a log, for `rigd import` and `rigd monitor --file`.
    let log = dir.join("run.log");
    let log_arg = log.to_str().unwrap();
    let imported = dir.join("imported.mcap");
    let (code, _, err) =
        support::process::rigd_output(&["export", "--candump", rec_arg, "--out", log_arg]);
    assert_eq!(code, 0, "{err}");
    rows = vec![
        row(
            &[
                "import",
                log_arg,
                "--config",
                "rig-configs/3wpg-3000.toml",
                "--suspension",
                "rig-configs/suspensions/original.toml",
                "--excitation",
                "tests/vcan/step-short.toml",
                "--out",
                imported.to_str().unwrap(),
            ],
            0,
        ),
        row(
            &[
                "monitor",
                "--file",
                log_arg,
                "--config",
                "rig-configs/3wpg-3000.toml",
            ],
            0,
        ),
    ];
    covered.extend(run_rows(&rows, None));
    let campaign = support::campaign::the_campaign(&dir);
    let campaign_arg = campaign.to_str().unwrap();
    rows = vec![
        row(&["campaign", "status", campaign_arg], 0),
        row(&["campaign", "status", "--json", campaign_arg], 0),
        row(&["campaign", "resume", campaign_arg], 0),
        row(&["report", campaign_arg], 0),
    ];
    covered.extend(run_rows(&rows, None));
    covered.extend(client_verbs(&dir));

    let missing: Vec<String> = rigd::cli::app::command_names()
        .into_iter()
        .filter(|n| !covered.contains(n) && !SILENT.iter().any(|(s, _)| s == n))
        .collect();
    assert!(missing.is_empty(), "no closed-pipe row for {missing:?}");
}

/// The daemon's client verbs, each run with a closed stdout where it succeeds.
fn client_verbs(dir: &Path) -> Vec<String> {
    let served = Served::start(&dir.join("daemon"), &[]);
    let mut names = Vec::new();
    support::daemon::every_verb(&served, dir, |args| {
        names.extend(run_rows(&[row(args, 0)], Some(served.socket.as_path())));
    });
    names
}

#[test]
fn export_to_dev_stdout_writes_the_log_without_fsyncing_a_pipe() {
    let dir = scratch("export-dev-stdout");
    let rec = dir.join("run.mcap");
    let (code, _, err) = support::process::rigd_output(&sim_run_args(rec.to_str().unwrap()));
    assert_eq!(code, 0, "{err}");
    let plain = support::process::rigd_output(&["export", "--candump", rec.to_str().unwrap()]);
    let to_dev = support::process::rigd_output(&[
        "export",
        "--candump",
        rec.to_str().unwrap(),
        "--out",
        "/dev/stdout",
    ]);
    assert_eq!(to_dev.0, 0, "{}", to_dev.2);
    assert!(!plain.1.is_empty());
    assert_eq!(to_dev.1, plain.1);
}
