//! `sim-rig optimize` (issue 14 part 5): a small run writes the front, history, summary and a
//! chosen design that loads as a suspension file and re-evaluates to the figures reported; the
//! same seed gives the same front on one thread or two; bad input names the flag or file and
//! exits 2; Ctrl-C keeps the front found so far.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use clap::Parser;
use sim_rig::cli::optimize::{OptimizeArgs, run_with_stop};
use sim_rig::cli::{Cli, Command as SimCommand};
use sim_rig::model::SuspensionParams;
use sim_rig::optimize::Design;

fn original_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../rig-configs/suspensions/original.toml")
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sim-rig-optimize-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn args(extra: &[&str], out: &Path) -> OptimizeArgs {
    let path = original_path();
    let mut argv = vec![
        "sim-rig",
        "optimize",
        "--suspension",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    argv.extend_from_slice(extra);
    let SimCommand::Optimize(a) = Cli::try_parse_from(argv).unwrap().command else {
        panic!("not optimize")
    };
    a
}

#[test]
fn a_small_run_writes_every_file_and_a_chosen_design_that_loads() {
    let out = out_dir("small");
    let a = args(
        &[
            "--algorithm",
            "improved-mopso",
            "--population",
            "12",
            "--iterations",
            "3",
            "--seed",
            "5",
        ],
        &out,
    );
    let report = run_with_stop(&a, Arc::new(AtomicBool::new(false))).unwrap();
    assert_eq!(report.outcome.iterations, 3);
    assert!(!report.outcome.stopped_early);
    for file in [
        "front.csv",
        "front.json",
        "front.svg",
        "history.csv",
        "summary.md",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let csv = std::fs::read_to_string(out.join("front.csv")).unwrap();
    assert_eq!(csv.lines().count(), report.outcome.front.len() + 1);
    assert!(csv.starts_with("piston_diameter_mm,rod_diameter_mm,"));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(history.lines().count(), 1 + 4, "iterations 0 to 3");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("front.json")).unwrap()).unwrap();
    assert_eq!(
        json["points"].as_array().unwrap().len(),
        report.outcome.front.len()
    );
    assert_eq!(json["algorithm"], "improved-mopso");

    let choice = report.choice.expect("a design is chosen on this problem");
    let chosen = SuspensionParams::load(&out.join("chosen.toml")).unwrap();
    assert_eq!(chosen.variant.name, "own-design");
    assert!(chosen.variant.description.contains("--seed 5"));
    assert_eq!(Design::of(&chosen), choice.rounded);
    // Steps: whole mm diameters, half mm holes, half litres.
    for (v, step) in choice
        .rounded
        .to_vector()
        .iter()
        .zip([1.0, 1.0, 0.5, 0.5, 0.5])
    {
        assert!(
            ((v / step).round() * step - v).abs() < 1e-12,
            "{v} on {step}"
        );
    }
    assert!(choice.rounded_assessment.objectives[2] <= choice.original_assessment.objectives[2]);
    // Everything but the five variables and the variant is the base file's.
    let mut base = SuspensionParams::load(&original_path()).unwrap();
    base.variant = chosen.variant.clone();
    assert_eq!(choice.rounded.apply(&base), chosen);
}

#[test]
fn the_same_seed_gives_the_same_front_on_one_thread_or_two() {
    let one = out_dir("one");
    let two = out_dir("two");
    let common = [
        "--algorithm",
        "nsga2",
        "--population",
        "8",
        "--iterations",
        "2",
        "--seed",
        "9",
    ];
    let mut a = common.to_vec();
    a.extend(["--threads", "1"]);
    run_with_stop(&args(&a, &one), Arc::new(AtomicBool::new(false))).unwrap();
    let mut b = common.to_vec();
    b.extend(["--threads", "2"]);
    run_with_stop(&args(&b, &two), Arc::new(AtomicBool::new(false))).unwrap();
    assert_eq!(
        std::fs::read_to_string(one.join("front.csv")).unwrap(),
        std::fs::read_to_string(two.join("front.csv")).unwrap()
    );
}

#[test]
fn a_stop_keeps_the_front_so_far() {
    let out = out_dir("stop");
    let a = args(
        &[
            "--algorithm",
            "mopso",
            "--population",
            "8",
            "--iterations",
            "50",
        ],
        &out,
    );
    let report = run_with_stop(&a, Arc::new(AtomicBool::new(true))).unwrap();
    assert!(report.outcome.stopped_early);
    assert!(report.outcome.iterations < 50);
    assert!(!report.outcome.front.is_empty());
    assert!(out.join("front.csv").is_file());
    assert!(
        std::fs::read_to_string(out.join("summary.md"))
            .unwrap()
            .contains("stopped early")
    );
}

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sim-rig"))
}

#[test]
fn bad_input_names_the_file_or_flag_and_exits_2() {
    let out = out_dir("bad");
    let original = original_path();
    let cases: [(&[&str], &str); 6] = [
        (
            &["--suspension", "/nonexistent/base.toml"],
            "/nonexistent/base.toml",
        ),
        (
            &[
                "--suspension",
                original.to_str().unwrap(),
                "--population",
                "1",
            ],
            "--population",
        ),
        (
            &[
                "--suspension",
                original.to_str().unwrap(),
                "--road-speed-mps",
                "-3",
            ],
            "--road-speed-mps",
        ),
        (
            &[
                "--suspension",
                original.to_str().unwrap(),
                "--algorithm",
                "nsga2",
                "--population",
                "9",
            ],
            "--population",
        ),
        (
            &[
                "--suspension",
                original.to_str().unwrap(),
                "--rig",
                "/nonexistent/rig.toml",
            ],
            "/nonexistent/rig.toml",
        ),
        (
            &[
                "--suspension",
                original.to_str().unwrap(),
                "--max-step-overshoot-pct",
                "-1",
            ],
            "--max-step-overshoot-pct",
        ),
    ];
    for (flags, named) in cases {
        let o = binary()
            .arg("optimize")
            .args(flags)
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(named), "{flags:?}: {stderr}");
    }
}

#[test]
fn ctrl_c_keeps_the_front_found_so_far_and_exits_130() {
    let out = out_dir("sigint");
    let mut child = binary()
        .args([
            "optimize",
            "--suspension",
            original_path().to_str().unwrap(),
        ])
        .args([
            "--population",
            "8",
            "--iterations",
            "100000",
            "--threads",
            "1",
        ])
        .args(["--out", out.to_str().unwrap()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    // Wait for a couple of iterations: the handler is installed before the first.
    for _ in 0..2 {
        lines.next().unwrap().unwrap();
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    let code = child.wait().unwrap().code();
    assert_eq!(code, Some(130), "{rest:?}");
    assert!(rest.iter().any(|l| l.contains("Ctrl-C")), "{rest:?}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("front.json")).unwrap()).unwrap();
    assert_eq!(json["stopped_early"], true);
    assert!(!json["points"].as_array().unwrap().is_empty());
}

#[test]
fn repeats_merge_their_fronts_and_record_each_in_the_history() {
    let out = out_dir("repeats");
    let a = args(
        &[
            "--algorithm",
            "nsga2",
            "--population",
            "8",
            "--iterations",
            "2",
            "--repeats",
            "2",
            "--seed",
            "4",
        ],
        &out,
    );
    let report = run_with_stop(&a, Arc::new(AtomicBool::new(false))).unwrap();
    assert_eq!(report.repeats_done, 2);
    assert_eq!(report.outcome.evaluations, 2 * 8 * 3);
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(history.starts_with("repeat,iteration,"));
    assert_eq!(history.lines().filter(|l| l.starts_with("1,")).count(), 3);
    // The merged front is non-dominated.
    let f = &report.outcome.front;
    for a in f {
        for b in f {
            assert!(!rig_optim::problem::constrained_dominates(
                &a.evaluation,
                &b.evaluation
            ));
        }
    }
}

/// `--rig` and `--max-step-overshoot-pct`: the run records both constraints in its files, and the
/// chosen design keeps them (the re-evaluation of the rounded design is feasible under them).
#[test]
fn bench_and_step_constraints_are_recorded_and_kept_by_the_choice() {
    let out = out_dir("constrained");
    let rig = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../rig-configs/3wpg-3000.toml");
    let a = args(
        &[
            "--algorithm",
            "mopso",
            "--population",
            "8",
            "--iterations",
            "2",
            "--seed",
            "3",
            "--form",
            "physical",
            "--rig",
            rig.to_str().unwrap(),
            "--max-step-overshoot-pct",
            "40",
        ],
        &out,
    );
    let report = run_with_stop(&a, Arc::new(AtomicBool::new(false))).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("front.json")).unwrap()).unwrap();
    assert_eq!(json["max_step_overshoot_pct"], 40.0);
    assert!(
        json["rig_file"]
            .as_str()
            .unwrap()
            .ends_with("3wpg-3000.toml")
    );
    assert_eq!(json["step"]["height_m"], 0.05);
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        summary.contains("within the limits of rig 3wpg-3000"),
        "{summary}"
    );
    let original = report.step_overshoot_pct.original.clone().unwrap();
    assert!(original > 0.0 && original < 40.0, "{original}");
    let choice = report.choice.as_ref().expect("a design is chosen");
    assert!(choice.rounded_assessment.is_feasible());
    let chosen = report.step_overshoot_pct.chosen.clone().unwrap().unwrap();
    assert!(chosen <= 40.0, "{chosen}");
    assert_eq!(choice.rounded_assessment.step_overshoot_pct, Some(chosen));
    assert!(summary.contains("(limit 40 %)"), "{summary}");
    let toml = std::fs::read_to_string(out.join("chosen.toml")).unwrap();
    assert!(toml.contains("step overshoot at most 40 %"), "{toml}");
    assert!(
        toml.contains("# Step overshoot (0.05 m step, 0.1 s rise"),
        "{toml}"
    );
}
