//! `rigd run` as a process: bad input is refused with exit code 2 and a reason, before any bus is
//! opened.

mod support;

use std::path::{Path, PathBuf};

use support::{rig_configs, scratch};

/// `rigd <args>` in the repository: its exit code and stderr.
fn rigd(args: &[&str]) -> (i32, String) {
    let (code, _, stderr) = support::process::rigd_output(args);
    (code, stderr)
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
    let dir = scratch("infeasible");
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
    let dir = scratch("nobus");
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

/// The rig config with a small disk-space requirement (the test machine's disk is nearly full),
/// next to a copy of its DBC.
fn small_disk_config(dir: &Path) -> PathBuf {
    let root = rig_configs();
    let text = std::fs::read_to_string(root.join("3wpg-3000.toml"))
        .unwrap()
        .replace("min_free_disk_mb = 2048", "min_free_disk_mb = 1");
    std::fs::write(dir.join("rig.toml"), text).unwrap();
    std::fs::copy(root.join("3wpg-3000.dbc"), dir.join("3wpg-3000.dbc")).unwrap();
    dir.join("rig.toml")
}

#[test]
fn a_sim_run_in_virtual_time_completes_with_a_summary() {
    let dir = scratch("sim");
    let config = small_disk_config(&dir);
    let out = dir.join("step.mcap");
    // 17.5 s of virtual time; how fast is for the benchmarks (benches/), not for a test.
    let (code, err) = rigd(&[
        "run",
        "--config",
        config.to_str().unwrap(),
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--excitation",
        "step",
        "--sim",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("no trips"), "{err}");
    assert!(
        err.contains("RMS over 1.55-11.55 s: body acceleration"),
        "{err}"
    );
    let rec = rigd::record::Recording::open(&out).unwrap();
    assert!(rec.is_complete());
}

/// `--sim --realtime`: the run engine on its real-time tick (a timerfd, `src/run/ticker.rs`)
/// against the emulated bench, as on the bench but for the bus. The rig config is the VM test's
/// (250 Hz, 1 s timeouts: a loaded test machine must not trip a 10 ms timeout), the excitation
/// its 2 s step: about 8 s of wall time.
#[test]
fn a_real_time_run_on_the_timerfd_tick_completes() {
    let dir = scratch("realtime");
    let out = dir.join("rt.mcap");
    let (code, err) = rigd(&[
        "run",
        "--sim",
        "--realtime",
        "--config",
        "tests/vcan/3wpg-3000-vm.toml",
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--excitation",
        "tests/vcan/step-short.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("no trips"), "{err}");
    let rec = rigd::record::Recording::open(&out).unwrap();
    assert!(rec.is_complete(), "{}", rec.end);
    // At most one command per tick of the 250 Hz schedule over the whole run (about 8 s), never
    // two for one deadline: the tick skips what it missed instead of catching up in a burst, and
    // keeps the schedule instead of drifting. Each command records the tick it was sent on, so
    // this is exact (the time it was sent is not: a thread preempted between the timer's wake
    // and reading the clock puts a tick's time in the next period). How many ticks a loaded
    // machine served is a figure, not a correctness property: at least half is asserted only so
    // that a loop that stopped ticking fails (the VM e2e test prints the share it served,
    // tests/vcan/distortion.py).
    let times: Vec<f64> = rec.commands.iter().map(|c| c.msg.t_s).collect();
    let ticks: Vec<u64> = rec.commands.iter().map(|c| c.msg.tick.unwrap()).collect();
    let last = *times.last().unwrap();
    let scheduled = (last / 0.004).floor() as usize + 1;
    assert!(
        times.len() <= scheduled,
        "{} commands for {scheduled} ticks",
        times.len()
    );
    assert!(
        ticks.windows(2).all(|w| w[0] < w[1]),
        "two commands for one tick, or ticks out of order"
    );
    // A tick never runs before its deadline.
    assert!(
        ticks
            .iter()
            .zip(&times)
            .all(|(&k, &t)| t >= k as f64 * 0.004 - 1e-9),
        "a command sent before its tick's deadline"
    );
    assert!(
        times.len() * 2 >= scheduled && scheduled > 1800,
        "{} commands for {scheduled} ticks scheduled",
        times.len()
    );
}

#[test]
fn sigterm_stops_a_real_time_run_safely() {
    // Issue 15, finding 4: SIGTERM ended `rigd run` at once (exit 143) with the actuator left to
    // its watchdog. Now it is a safe stop: ramp home, disable, the recording closed, exit 130.
    // The sine lasts 10 minutes, so the signal always lands mid-run; a run that ignored it would
    // hit the liveness limit below.
    use std::io::BufRead;
    let dir = scratch("sigterm-run");
    let spec = dir.join("long-sine.toml");
    std::fs::write(
        &spec,
        "kind = \"sine\"\namplitude_m = 0.01\nfrequency_hz = 1.0\nduration_s = 600.0\n\
         fade_in_s = 1.0\nfade_out_s = 1.0\n",
    )
    .unwrap();
    let out = dir.join("run.mcap");
    let mut child = support::process::rigd()
        .args([
            "run",
            "--sim",
            "--realtime",
            "--config",
            "tests/vcan/3wpg-3000-vm.toml",
            "--suspension",
            "rig-configs/suspensions/original.toml",
            "--excitation",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = std::io::BufReader::new(child.stderr.take().unwrap()).lines();
    let mut seen = Vec::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        let started = line.contains("stops the run safely");
        seen.push(line);
        if started {
            break;
        }
    }
    assert!(
        seen.last()
            .is_some_and(|l| l.contains("stops the run safely")),
        "{seen:?}"
    );
    support::process::signal(&child, "TERM");
    let status = support::process::wait_exit(
        &mut child,
        std::time::Duration::from_secs(120),
        "rigd run stops after SIGTERM (liveness limit)",
    );
    seen.extend(lines.map(|l| l.unwrap()));
    assert_eq!(status.code(), Some(130), "{seen:?}");
    assert!(
        seen.iter().any(|l| l.contains("stopping safely (SIGTERM)")),
        "{seen:?}"
    );
    let rec = rigd::record::Recording::open(&out).unwrap();
    assert!(rec.is_complete(), "{}", rec.end);
    // The stop is journaled in the recording, and the actuator was disabled at the end.
    assert!(
        rec.events
            .iter()
            .any(|e| e.msg.text.contains("stop requested by the operator")),
        "{:?}",
        rec.events.iter().map(|e| &e.msg.text).collect::<Vec<_>>()
    );
    assert!(rec.commands.last().is_some_and(|c| !c.msg.enable));
}
