//! `rigd run` as a process: bad input is refused with exit code 2 and a reason, before any bus is
//! opened.

use std::process::Command;

fn rigd(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rigd"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const BASE: [&str; 6] = [
    "run",
    "--config",
    "rig-configs/3wpg-3000.toml",
    "--suspension",
    "rig-configs/suspensions/original.toml",
    "--bus",
];

#[test]
fn an_infeasible_excitation_is_refused_with_exit_code_2() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-infeasible");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("fast-sine.toml");
    std::fs::write(
        &spec,
        "kind = \"sine\"\namplitude_m = 0.2\nfrequency_hz = 5.0\nduration_s = 10.0\n",
    )
    .unwrap();
    let out = dir.join("x.mcap");
    let mut args = BASE.to_vec();
    args.extend([
        "vcan9",
        "--excitation",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let (code, err) = rigd(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not feasible") && err.contains("velocity"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn an_unknown_excitation_and_a_bad_config_are_refused_with_exit_code_2() {
    let mut args = BASE.to_vec();
    args.extend([
        "vcan9",
        "--excitation",
        "wobble",
        "--out",
        "/tmp/never.mcap",
    ]);
    let (code, err) = rigd(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--excitation wobble"), "{err}");

    let (code, err) = rigd(&[
        "run",
        "--config",
        "rig-core/tests/fixtures/unknown_field.toml",
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--excitation",
        "step",
        "--out",
        "/tmp/never.mcap",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown_field.toml:"), "{err}");
}

#[test]
fn a_missing_bus_is_a_runtime_failure_with_exit_code_1() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-nobus");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("x.mcap");
    let mut args = BASE.to_vec();
    args.extend([
        "vcan9",
        "--excitation",
        "step",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (code, err) = rigd(&args);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("vcan9"), "{err}");
}
