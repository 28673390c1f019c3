//! `rigd run` as a process: bad input is refused with exit code 2 and a reason, before any bus is
//! opened.

mod support;

use std::path::{Path, PathBuf};

use support::process::{rigd_output, stderr_lines, wait_for_line};
use support::{rig_configs, scratch};

/// The rig config of the repository, relative to it.
const RIG: &str = "rig-configs/3wpg-3000.toml";
/// The rig config of the VM test (250 Hz, 1 s timeouts: a loaded test machine must not trip a
/// 10 ms timeout).
const VM_RIG: &str = "tests/vcan/3wpg-3000-vm.toml";

/// `rigd run --config <config> --suspension original.toml --excitation <excitation> <flags>
/// --out <out>`.
fn run_args<'a>(
    config: &'a str,
    excitation: &'a str,
    flags: &[&'a str],
    out: &'a str,
) -> Vec<&'a str> {
    let mut args = vec!["run", "--config", config];
    args.extend(["--suspension", "rig-configs/suspensions/original.toml"]);
    args.extend(["--excitation", excitation]);
    args.extend(flags);
    args.extend(["--out", out]);
    args
}

/// [`run_args`] run to its end: the exit code and stderr.
fn rigd_run(config: &str, excitation: &str, flags: &[&str], out: &Path) -> (i32, String) {
    let args = run_args(config, excitation, flags, out.to_str().unwrap());
    let (code, _, stderr) = rigd_output(&args);
    (code, stderr)
}

/// An excitation spec file `name` in `dir`.
fn spec_file(dir: &Path, name: &str, toml: &str) -> PathBuf {
    let spec = dir.join(name);
    std::fs::write(&spec, toml).unwrap();
    spec
}

#[test]
fn an_infeasible_excitation_is_refused_with_exit_code_2() {
    let dir = scratch("infeasible");
    let spec = spec_file(
        &dir,
        "fast-sine.toml",
        "kind = \"sine\"\namplitude_m = 0.2\nfrequency_hz = 5.0\nduration_s = 10.0\n",
    );
    let out = dir.join("x.mcap");
    let (code, err) = rigd_run(RIG, spec.to_str().unwrap(), &["--bus", "vcan9"], &out);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not feasible") && err.contains("velocity"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn an_unknown_excitation_and_a_bad_config_are_refused_with_exit_code_2() {
    let never = Path::new("/tmp/never.mcap");
    let (code, err) = rigd_run(RIG, "wobble", &["--bus", "vcan9"], never);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--excitation wobble"), "{err}");

    let bad_config = "rig-core/tests/fixtures/unknown_field.toml";
    let (code, err) = rigd_run(bad_config, "step", &[], never);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown_field.toml:"), "{err}");
}

#[test]
fn a_missing_bus_is_a_runtime_failure_with_exit_code_1() {
    let dir = scratch("nobus");
    let (code, err) = rigd_run(RIG, "step", &["--bus", "vcan9"], &dir.join("x.mcap"));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("vcan9"), "{err}");
}

/// The rig config with a small disk-space requirement (the test machine's disk is nearly full),
/// next to a copy of its DBC.
fn small_disk_config(dir: &Path) -> PathBuf {
    let root = rig_configs();
    let shipped = std::fs::read_to_string(root.join("3wpg-3000.toml")).unwrap();
    let text = shipped.replace("min_free_disk_mb = 1024", "min_free_disk_mb = 1");
    // The shipped value changed once and this replace silently did nothing: say so instead.
    assert_ne!(
        text, shipped,
        "the rig config's min_free_disk_mb is no longer 1024"
    );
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
    let (code, err) = rigd_run(config.to_str().unwrap(), "step", &["--sim"], &out);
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
/// against the emulated bench, as on the bench but for the bus. The rig config is the VM test's,
/// the excitation its 2 s step: about 8 s of wall time.
#[test]
fn a_real_time_run_on_the_timerfd_tick_completes() {
    let dir = scratch("realtime");
    let out = dir.join("rt.mcap");
    let step = "tests/vcan/step-short.toml";
    let (code, err) = rigd_run(VM_RIG, step, &["--sim", "--realtime"], &out);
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
    let dir = scratch("sigterm-run");
    let spec = spec_file(
        &dir,
        "long-sine.toml",
        "kind = \"sine\"\namplitude_m = 0.01\nfrequency_hz = 1.0\nduration_s = 600.0\n\
         fade_in_s = 1.0\nfade_out_s = 1.0\n",
    );
    let out = dir.join("run.mcap");
    let args = run_args(
        VM_RIG,
        spec.to_str().unwrap(),
        &["--sim", "--realtime"],
        out.to_str().unwrap(),
    );
    let mut child = support::process::rigd()
        .args(args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = stderr_lines(&mut child);
    let mut seen = wait_for_line(&mut lines, "stops the run safely");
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
