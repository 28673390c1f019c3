//! `sim-rig simulate` end to end: options reach the excitation, the printed figures are rig-core's
//! RMS and peak of the written trace, and bad options are refused with a message.

mod model_support;

use clap::Parser;
use model_support::suspension_path;
use rig_core::metrics::{peak_abs, rms};
use sim_rig::cli::{Cli, Command, simulate};

/// Runs `sim-rig simulate <args>` in-process; returns its stdout or its error message.
fn run(args: &[&str]) -> Result<String, String> {
    let argv = ["sim-rig", "simulate"].iter().chain(args);
    let cli = Cli::try_parse_from(argv).map_err(|e| e.to_string())?;
    let Command::Simulate(args) = cli.command else {
        unreachable!("parsed as simulate")
    };
    let mut out = Vec::new();
    simulate::run(&args, &mut out).map_err(|e| e.to_string())?;
    Ok(String::from_utf8(out).unwrap())
}

fn original() -> String {
    suspension_path("original").display().to_string()
}

/// Reads one column of a trace CSV.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn step_options_reach_the_signal_and_the_figures_are_the_traces_rms() {
    let csv_path = std::env::temp_dir().join(format!("sim-rig-cli-{}.csv", std::process::id()));
    let csv_arg = csv_path.display().to_string();
    let original = original();
    let out = run(&[
        "--suspension",
        &original,
        "--excitation",
        "step",
        "--height-m",
        "0.04",
        "--start-s",
        "0.5",
        "--rise-time-s",
        "0.1",
        "--duration-s",
        "4",
        "--out",
        &csv_arg,
        "--json",
    ])
    .unwrap();
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["excitation"]["kind"], "step");
    assert_eq!(report["excitation"]["height_m"], 0.04);
    assert_eq!(report["excitation"]["start_s"], 0.5);
    assert_eq!(report["excitation"]["rise_time_s"], 0.1);
    assert_eq!(report["form"], "paper");
    assert!(report.get("equilibrium").is_none());

    let csv = std::fs::read_to_string(&csv_path).unwrap();
    std::fs::remove_file(&csv_path).unwrap();
    let w = column(&csv, "actuator_m");
    assert_eq!(w.len(), 4000);
    assert!(
        w[499].abs() < 1e-12 && (w[3999] - 0.04).abs() < 1e-12,
        "the step starts at 0.5 s and rises to 0.04 m"
    );
    for (json, csv_name) in [
        ("body_acceleration_mps2", "body_acceleration_mps2"),
        ("suspension_deflection_m", "suspension_deflection_m"),
        ("tire_deflection_m", "tire_deflection_m"),
        ("tire_dynamic_load_n", "tire_load_n"),
    ] {
        let x = column(&csv, csv_name);
        let (r, p) = (
            report["metrics"][json]["rms"].as_f64().unwrap(),
            report["metrics"][json]["peak"].as_f64().unwrap(),
        );
        // The CSV carries 10 significant digits.
        assert!(
            (r - rms(&x)).abs() <= 1e-8 * r,
            "{json}: {r} vs {}",
            rms(&x)
        );
        assert!(
            (p - peak_abs(&x)).abs() <= 1e-8 * p,
            "{json}: {p} vs {}",
            peak_abs(&x)
        );
    }
}

#[test]
fn sine_and_road_options_and_the_physical_forms_equilibrium() {
    let original = original();
    let out = run(&[
        "--suspension",
        &original,
        "--excitation",
        "sine",
        "--amplitude-m",
        "0.01",
        "--frequency-hz",
        "1.5",
        "--duration-s",
        "2",
        "--form",
        "physical",
        "--json",
    ])
    .unwrap();
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["excitation"]["amplitude_m"], 0.01);
    assert_eq!(report["excitation"]["frequency_hz"], 1.5);
    let eq = &report["equilibrium"];
    assert!(
        (eq["compression_m"].as_f64().unwrap() - 0.3).abs() < 1e-12,
        "{eq}"
    );

    let out = run(&[
        "--suspension",
        &original,
        "--excitation",
        "road",
        "--class",
        "E",
        "--speed-mps",
        "2",
        "--seed",
        "5",
        "--duration-s",
        "2",
        "--json",
    ])
    .unwrap();
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["excitation"]["class"], "E");
    assert_eq!(report["excitation"]["speed_mps"], 2.0);
    assert!(
        report["metrics"]["body_acceleration_mps2"]["rms"]
            .as_f64()
            .unwrap()
            > 0.0
    );

    // Without --json: a table with the four indicators.
    let text = run(&[
        "--suspension",
        &original,
        "--excitation",
        "step",
        "--duration-s",
        "3",
    ])
    .unwrap();
    for row in [
        "body acceleration",
        "suspension deflection",
        "tire deflection",
        "tire dynamic load",
    ] {
        assert!(text.contains(row), "{text}");
    }
}

/// The error of `sim-rig simulate --suspension <original> --excitation <excitation> <options>`.
fn refused(excitation: &str, options: &[&str]) -> String {
    let original = original();
    let mut args = vec!["--suspension", &original, "--excitation", excitation];
    args.extend(options);
    run(&args).unwrap_err()
}

#[test]
fn bad_options_are_refused_with_a_message() {
    let err = refused("step", &["--frequency-hz", "3"]);
    assert!(
        err.contains("--frequency-hz does not apply to --excitation step"),
        "{err}"
    );
    let err = refused("sine", &["--class", "D"]);
    assert!(err.contains("--class does not apply"), "{err}");
    let err = refused("road", &["--class", "Q"]);
    assert!(
        err.contains("excitation options") && err.contains("`Q`"),
        "{err}"
    );
    let err = refused("sine", &["--frequency-hz", "-2"]);
    assert!(err.contains("frequency_hz"), "{err}");
    let err = run(&["--suspension", "no/such.toml", "--excitation", "step"]).unwrap_err();
    assert!(
        err.contains("no/such.toml") && err.contains("cannot read"),
        "{err}"
    );
    let err = refused("step", &["--max-step-ms", "0"]);
    assert!(err.contains("maximum integration step"), "{err}");
}

#[test]
fn a_closed_stdout_ends_the_output_quietly() {
    // `sim-rig simulate ... | head`: the write to the closed pipe is the end of the output, not a
    // panic (exit 101). The read end is closed before the process starts, so its first write
    // fails whatever the timing.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sim-rig"))
        .args([
            "simulate",
            "--suspension",
            &original(),
            "--excitation",
            "step",
        ])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

#[test]
fn tire_lift_off_is_flagged_in_the_json_from_the_trace() {
    // Issue 15, finding 10: the 0.05 m / 3 Hz sine unloads the tire a third of the time and
    // nothing said so. The flag is recomputed here from the trace: the samples whose tire
    // deflection exceeds the spring's static compression (m_s + m_u) g / k_t.
    let csv_path = std::env::temp_dir().join(format!("sim-rig-lift-{}.csv", std::process::id()));
    let csv_arg = csv_path.display().to_string();
    let original = original();
    let sine = [
        "--suspension",
        &original,
        "--excitation",
        "sine",
        "--form",
        "physical",
        "--out",
        &csv_arg,
        "--json",
    ];
    let report: serde_json::Value = serde_json::from_str(&run(&sine).unwrap()).unwrap();
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    std::fs::remove_file(&csv_path).unwrap();
    let (t, x) = (column(&csv, "t_s"), column(&csv, "tire_deflection_m"));
    let static_load_n = 2870.0 * 9.80665;
    let lifted: Vec<usize> = (0..x.len())
        .filter(|&k| 650_000.0 * x[k] > static_load_n)
        .collect();
    let lift = &report["tire_lift_off"];
    assert!(
        (lift["static_load_n"].as_f64().unwrap() - static_load_n).abs() < 1e-9,
        "{lift}"
    );
    // The CSV rounds to 10 digits: a sample within that of the threshold could flip.
    let fraction = lift["lifted_off_fraction"].as_f64().unwrap();
    assert!(
        (fraction - lifted.len() as f64 / x.len() as f64).abs() <= 1e-4,
        "{lift}"
    );
    assert!((0.3..0.45).contains(&fraction), "{lift}");
    assert_eq!(lift["first_lift_off_s"].as_f64(), Some(t[lifted[0]]));
    let peak_n = x.iter().fold(0.0f64, |m, v| m.max(650_000.0 * v.abs()));
    assert!((lift["peak_dynamic_load_n"].as_f64().unwrap() - peak_n).abs() < 1e-3 * peak_n);
    assert!(lift["peak_over_static"].as_f64().unwrap() > 2.0, "{lift}");
    let text = run(&sine[..6]).unwrap();
    assert!(
        text.contains("warning: the tire leaves the ground: first at"),
        "{text}"
    );
    // A class D road keeps it on the ground, and says so.
    let road = run(&[
        "--suspension",
        &original,
        "--excitation",
        "road",
        "--form",
        "physical",
        "--json",
    ])
    .unwrap();
    let report: serde_json::Value = serde_json::from_str(&road).unwrap();
    assert_eq!(
        report["tire_lift_off"]["first_lift_off_s"],
        serde_json::Value::Null
    );
    assert_eq!(report["tire_lift_off"]["lifted_off_fraction"], 0.0);
}
