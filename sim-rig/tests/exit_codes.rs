//! sim-rig's exit codes (issue 15, finding 8), as the binary gives them: 2 for a file or flag it
//! refuses (it was 1), 1 for what fails at run time, 0 when done. `sim_rig::cli::exit` decides.

use std::process::Command;

const SIM_RIG: &str = env!("CARGO_BIN_EXE_sim-rig");
const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../rig-configs/3wpg-3000.toml");
const ORIGINAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../rig-configs/suspensions/original.toml"
);

fn sim_rig(args: &[&str]) -> (i32, String) {
    let out = Command::new(SIM_RIG).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_input_exits_2_naming_it() {
    let (code, stderr) = sim_rig(&[
        "simulate",
        "--suspension",
        "/no/such/suspension.toml",
        "--excitation",
        "step",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("/no/such/suspension.toml"), "{stderr}");
    let (code, stderr) = sim_rig(&[
        "simulate",
        "--suspension",
        ORIGINAL,
        "--excitation",
        "road",
        "--class",
        "Z",
        "--speed-mps",
        "3",
    ]);
    assert_eq!(code, 2, "{stderr}");
    let (code, stderr) = sim_rig(&[
        "run",
        "--bus",
        "virtual",
        "--config",
        RIG,
        "--suspension",
        ORIGINAL,
        "--duration-s",
        "-1",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--duration-s"), "{stderr}");
}

#[test]
fn a_bus_that_cannot_be_opened_is_a_runtime_failure() {
    let (code, stderr) = sim_rig(&[
        "run",
        "--bus",
        "nosuchcan9",
        "--config",
        RIG,
        "--suspension",
        ORIGINAL,
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("nosuchcan9"), "{stderr}");
}
