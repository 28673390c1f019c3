//! `sim-rig run` in-process: the `--bus virtual` self-test (real time, briefly) shows the injected
//! faults in its observer's account, and bad options are refused with a message naming them.

use clap::Parser;
use sim_rig::cli::{Cli, Command, run};

const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../rig-configs/3wpg-3000.toml");
const ORIGINAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../rig-configs/suspensions/original.toml"
);

fn sim_rig_run(args: &[&str]) -> Result<String, String> {
    let argv = ["sim-rig", "run", "--config", RIG, "--suspension", ORIGINAL]
        .into_iter()
        .chain(args.iter().copied());
    let cli = Cli::try_parse_from(argv).map_err(|e| e.to_string())?;
    let Command::Run(args) = cli.command else {
        unreachable!("parsed as run")
    };
    let mut out = Vec::new();
    run::run(&args, &mut out).map_err(|e| e.to_string())?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn the_virtual_self_test_shows_the_injected_faults() {
    let out = sim_rig_run(&[
        "--bus",
        "virtual",
        "--duration-s",
        "0.5",
        "--json",
        "--nan",
        "tire-deflection@0.1",
        "--actuator-fault",
        "Internal@0.2",
        "--silent",
        "daq@0.3",
    ])
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let bench = &v["bench"];
    assert_eq!(bench["faults"][0]["code"], "Internal");
    let observed = &v["observed"];
    let tire = &observed["channels"]["TireDeflection"];
    // Samples 0 to 99 valid, then invalid until the DAQ fell silent at sample 300: fault times
    // and --duration-s are bench time, so the counts are exact however loaded the machine.
    let (valid, invalid) = (
        tire["valid"].as_u64().unwrap(),
        tire["invalid"].as_u64().unwrap(),
    );
    assert_eq!(valid, 100, "{tire}");
    assert_eq!(invalid, 200, "{tire}");
    assert_eq!(
        bench["samples"], 501,
        "ticks 0 to 500: up to 0.5 s of bench time"
    );
    let states = observed["actuator_states"].as_array().unwrap();
    assert_eq!(states.last().unwrap()["fault"], "Internal");
    assert!(bench["frames"]["silenced"].as_u64().unwrap() > 0);
}

#[test]
fn bad_options_are_refused_with_what_is_wrong() {
    let e = sim_rig_run(&["--bus", "virtual", "--freeze", "wheel@1"]).unwrap_err();
    assert!(
        e.contains("--freeze \"wheel@1\"") && e.contains("sprung-displacement"),
        "{e}"
    );
    let e = sim_rig_run(&["--bus", "virtual", "--frame-loss", "daq=2@1"]).unwrap_err();
    assert!(e.contains("between 0 and 1"), "{e}");
    let e = sim_rig_run(&["--bus", "virtual", "--duration-s", "-1"]).unwrap_err();
    assert!(e.contains("--duration-s -1"), "{e}");
    let e = sim_rig_run(&[
        "--bus",
        "virtual",
        "--out-of-range",
        "body-acceleration=99@0",
    ])
    .unwrap_err();
    assert!(e.contains("-32.768 to 32.767"), "{e}");
}
