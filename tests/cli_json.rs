//! `--json` (issue 17 item 7): every command that prints a result prints it as JSON with
//! `--json`, written from a Rust type that reads it back whole: each output here parses as its
//! command's type, and that type written again is the same JSON (no field the type does not
//! know). docs/cli-json.md names each type. A command given a `--json` flag without a row here
//! fails [`every_json_output_parses_as_its_type`].

mod support;

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;
use support::daemon::{LIVENESS, Served};
use support::process::{rigd_output, sim_campaign_args};
use support::scratch;

/// `text` parsed as `T`, checked to be exactly what `T` writes.
fn parses_as<T: DeserializeOwned + Serialize>(what: &str, text: &str) -> T {
    let value: serde_json::Value =
        serde_json::from_str(text).unwrap_or_else(|e| panic!("{what}: not JSON ({e}): {text}"));
    let typed: T = serde_json::from_str(text)
        .unwrap_or_else(|e| panic!("{what}: not a {} ({e}): {text}", std::any::type_name::<T>()));
    assert_eq!(
        serde_json::to_value(&typed).unwrap(),
        value,
        "{what}: the type does not write back what was printed"
    );
    typed
}

/// Runs `rigd args` to a successful end: its stdout.
fn ok(args: &[&str]) -> String {
    let (code, out, err) = rigd_output(args);
    assert_eq!(code, 0, "rigd {args:?}: {err}");
    out
}

/// The commands whose clap definition has a `--json` flag, by full name (`rigd-campaign-run`).
fn commands_with_json() -> Vec<String> {
    fn walk(cmd: &clap::Command, name: &str, out: &mut Vec<String>) {
        if cmd.get_arguments().any(|a| a.get_long() == Some("json")) {
            out.push(name.to_string());
        }
        for sub in cmd.get_subcommands() {
            walk(sub, &format!("{name}-{}", sub.get_name()), out);
        }
    }
    let mut names = Vec::new();
    walk(&rigd::cli::app::command(), "rigd", &mut names);
    names
}

#[test]
fn every_json_output_parses_as_its_type() {
    use rigd::cli::campaign::{CampaignRunReport, CampaignStatusReport};
    let dir = scratch("json");
    let mut covered: Vec<&str> = Vec::new();

    let check: rigd::cli::check::CheckReport = parses_as(
        "check",
        &ok(&["check", "rig-configs/3wpg-3000.toml", "--json"]),
    );
    assert_eq!(check.rig, "3wpg-3000");
    assert!(check.messages.iter().any(|m| m.name == "ActuatorCmd"));
    assert!(check.bus_load_fraction < check.bus_load_limit_fraction);
    covered.push("rigd-check");

    let limits = [
        "--stroke-mm",
        "600",
        "--home-mm",
        "300",
        "--max-velocity-mps",
        "1",
        "--max-acceleration-mps2",
        "30",
    ];
    let mut road = vec![
        "signal",
        "road",
        "--class",
        "D",
        "--speed-mps",
        "3",
        "--fade-in-s",
        "0.5",
        "--json",
    ];
    road.extend(limits);
    let signal: rigd::cli::signal::SignalReport = parses_as("signal", &ok(&road));
    let stats = signal.stats.unwrap();
    assert_eq!(stats.kind, "road");
    assert!(stats.road.is_some() && signal.feasibility.is_some());
    let step: rigd::cli::signal::SignalReport = parses_as(
        "signal step",
        &ok(&["signal", "step", "--height-m", "0.05", "--json"]),
    );
    assert!(step.feasibility.is_none() && step.stats.unwrap().road.is_none());
    covered.push("rigd-signal");

    let rec = dir.join("run.mcap");
    let mut run_args = support::process::sim_run_args(rec.to_str().unwrap()).to_vec();
    run_args.push("--json");
    let run: rigd::run::RunSummary = parses_as("run", &ok(&run_args));
    assert!(run.trips.is_empty());
    covered.push("rigd-run");

    let log = dir.join("run.log");
    ok(&[
        "export",
        "--candump",
        rec.to_str().unwrap(),
        "--out",
        log.to_str().unwrap(),
    ]);
    let imported = dir.join("imported.mcap");
    let import: rigd::cli::import::ImportSummary = parses_as(
        "import",
        &ok(&[
            "import",
            log.to_str().unwrap(),
            "--config",
            "rig-configs/3wpg-3000.toml",
            "--suspension",
            "rig-configs/suspensions/original.toml",
            "--excitation",
            "tests/vcan/step-short.toml",
            "--out",
            imported.to_str().unwrap(),
            "--json",
        ]),
    );
    assert!(import.counts.samples > 0 && import.out_path.exists());
    covered.push("rigd-import");

    let plan = support::campaign::short_steps("json", false).write(dir.join("json.toml"));
    let out = dir.join("campaigns");
    let ran: CampaignRunReport = parses_as(
        "campaign run",
        &ok(&[
            &sim_campaign_args(plan.to_str().unwrap(), out.to_str().unwrap())[..],
            &["--json"],
        ]
        .concat()),
    );
    assert_eq!(ran.exit_code, 0);
    let summary = ran.report.expect("the report of a complete campaign");
    assert!(summary.html.is_file());
    covered.push("rigd-campaign-run");
    let campaign = support::campaign::the_campaign(&dir);
    let campaign_arg = campaign.to_str().unwrap();

    let status: CampaignStatusReport = parses_as(
        "campaign status",
        &ok(&["campaign", "status", "--json", campaign_arg]),
    );
    assert_eq!((status.total_runs, status.completed.len()), (2, 2));
    // The frozen plan's protocol, defaults written out: short_steps sets these.
    assert_eq!((status.protocol.repeats, status.protocol.rest_s), (1, 0.5));
    assert_eq!(status.protocol.rest_until_oil_c, None);
    let (_, text, _) = rigd_output(&["campaign", "status", campaign_arg]);
    assert!(
        text.contains("  protocol: 1 repeats, rest 0.5 s, on failure stop, "),
        "{text}"
    );
    covered.push("rigd-campaign-status");

    let resumed: CampaignRunReport = parses_as(
        "campaign resume",
        &ok(&["campaign", "resume", "--json", campaign_arg]),
    );
    assert_eq!(resumed.dir, campaign);
    covered.push("rigd-campaign-resume");

    let report: rigd::report::ReportSummary =
        parses_as("report", &ok(&["report", "--json", campaign_arg]));
    assert_eq!(report.runs_used, 2);
    covered.push("rigd-report");

    covered.extend(client_verbs(&dir));
    let missing: Vec<String> = commands_with_json()
        .into_iter()
        .filter(|n| !covered.contains(&n.as_str()))
        .collect();
    assert!(missing.is_empty(), "no --json row for {missing:?}");
}

/// Every client verb with `--json`, each parsed as the daemon's answer type.
fn client_verbs(dir: &Path) -> Vec<&'static str> {
    use rigd::service::api::{Accepted, ApiEvent, ResumeAnswer, Started, Status};
    let served = Served::start(&dir.join("daemon"), &[]);
    let mut covered = Vec::new();
    let mut watches = Vec::new();
    support::daemon::every_verb(&served, dir, |args| {
        let mut args = args.to_vec();
        args.push("--json");
        let name = match args[0] {
            "status" => {
                parses_as::<Status>("status", &served.ok(&args));
                "rigd-status"
            }
            "start" => {
                parses_as::<Started>("start", &served.ok(&args));
                "rigd-start"
            }
            "resume" => {
                parses_as::<ResumeAnswer>("resume", &served.ok(&args));
                "rigd-resume"
            }
            "watch" => {
                // It follows a running campaign to its end: read once every verb is done.
                let child = std::process::Command::new(support::process::RIGD)
                    .args(&args)
                    .arg("--socket")
                    .arg(&served.socket)
                    .stdin(std::process::Stdio::null())
                    .stdout(std::process::Stdio::piped())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap();
                watches.push(child);
                "rigd-watch"
            }
            verb => {
                let a: Accepted = parses_as(verb, &served.ok(&args));
                assert!(a.ok);
                match verb {
                    "confirm" => "rigd-confirm",
                    "pause" => "rigd-pause",
                    "abort" => "rigd-abort",
                    "abandon" => "rigd-abandon",
                    _ => panic!("a verb this test does not know: {verb}"),
                }
            }
        };
        covered.push(name);
    });
    // Each watch ended with the campaign (or at once, when none ran): every line is an event.
    for watch in watches {
        let out = support::process::output_within(watch, LIVENESS, "rigd watch --json");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{text}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut kinds = Vec::new();
        for line in text.lines() {
            let w: rigd::cli::client::WatchLine = parses_as("watch", line);
            let data = serde_json::to_string(&w.data).unwrap();
            match ApiEvent::parse(&w.event, &data) {
                Some(Ok(_)) => kinds.push(w.event),
                other => panic!("watch: {line}: {other:?}"),
            }
        }
        assert_eq!(
            kinds.first().map(String::as_str),
            Some("daemon_status"),
            "{text}"
        );
    }
    covered
}
