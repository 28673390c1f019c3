//! `rigd import` (issue 16 item 5): a bus log of a run to a recording `rigd report` reads, and
//! `rigd monitor --file`. The round trip: `rigd run --sim`, `rigd export --candump`, `rigd import`,
//! then the report's figures of the imported recording equal the original's to the last digit
//! the log keeps (candump times are microseconds, the data bytes exact: every amplitude figure is
//! bit for bit the original's, a time figure within a microsecond). python-can's writers
//! (`CanutilsLogWriter`, `ASCWriter`, `tests/python/can_logs.py`) give logs that import to the
//! same samples, and python-can reads rigd's export; those fail (not skip) without python-can,
//! unless `RIGD_SKIP_PYTHON=1`.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use rigd::record::{ImportInfo, Recording, metadata};
use support::process::{rigd_output, sim_run_args};
use support::scratch;

const EXCITATION: &str = "tests/vcan/step-short.toml";

fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn ok(args: &[&str]) -> String {
    let (code, out, err) = rigd_output(args);
    assert_eq!(code, 0, "rigd {args:?}: {err}");
    out
}

/// `runs/original/step-short/run-01.mcap` under `campaign`.
fn run_path(campaign: &Path) -> PathBuf {
    let dir = campaign.join("runs/original/step-short");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("run-01.mcap")
}

fn import_args<'a>(log: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "import",
        log,
        "--config",
        "rig-configs/3wpg-3000.toml",
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--excitation",
        EXCITATION,
        "--out",
        out,
    ]
}

/// A simulated run in `dir/original/`, and its export as a candump log: (recording, log).
fn original(dir: &Path) -> (PathBuf, PathBuf) {
    let rec = run_path(&dir.join("original"));
    ok(&sim_run_args(arg(&rec)));
    let log = dir.join("run.log");
    ok(&["export", "--candump", arg(&rec), "--out", arg(&log)]);
    (rec, log)
}

/// Every number of `metrics.json`, by its path in the document.
fn numbers(value: &serde_json::Value, path: String, out: &mut Vec<(String, f64)>) {
    match value {
        serde_json::Value::Number(n) => out.push((path, n.as_f64().unwrap())),
        serde_json::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                numbers(v, format!("{path}[{i}]"), out);
            }
        }
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                numbers(v, format!("{path}.{k}"), out);
            }
        }
        _ => {}
    }
}

fn report_numbers(campaign: &Path) -> Vec<(String, f64)> {
    ok(&["report", arg(campaign)]);
    let text = std::fs::read_to_string(campaign.join("report/metrics.json")).unwrap();
    let mut out = Vec::new();
    numbers(
        &serde_json::from_str(&text).unwrap(),
        String::new(),
        &mut out,
    );
    out
}

/// The figures the log cannot keep to the bit: times (the log's microseconds) and what is taken
/// from the commands (the wire's 1 um setpoint, where the run recorded the setpoint it computed:
/// half a micrometre). Measured: the times came out bit for bit too, only the two tracking
/// figures differed (by 1e-9 and 2.9e-7 m).
fn tolerance(path: &str) -> f64 {
    if path.contains("tracking") {
        0.5e-6
    } else if path.ends_with("_s") || path.contains("time") {
        1e-6
    } else {
        0.0
    }
}

#[test]
fn run_export_import_report_gives_the_original_figures() {
    let dir = scratch("roundtrip");
    let (rec, log) = original(&dir);
    let imported = run_path(&dir.join("imported"));
    let out = ok(&[import_args(arg(&log), arg(&imported)), vec!["--json"]].concat());
    let summary: rigd::cli::import::ImportSummary = serde_json::from_str(&out).unwrap();

    let a = Recording::open(&rec).unwrap();
    let b = Recording::open(&imported).unwrap();
    assert!(b.is_complete());
    assert_eq!(summary.counts.frames as usize, a.frames.len());
    assert_eq!(summary.counts.before_t0, 0);
    // The same frames, bytes and directions (inferred: the log has no direction suffix).
    assert_eq!(a.frames.len(), b.frames.len());
    for (x, y) in a.frames.iter().zip(&b.frames) {
        assert_eq!(
            (
                x.msg.id,
                x.msg.extended,
                x.msg.error,
                x.msg.data,
                x.msg.direction
            ),
            (
                y.msg.id,
                y.msg.extended,
                y.msg.error,
                y.msg.data,
                y.msg.direction
            )
        );
        assert_eq!(y.log_time_ns, x.log_time_ns / 1000 * 1000);
        assert!((x.msg.t_s - y.msg.t_s).abs() <= 1e-6, "{x:?} {y:?}");
    }
    // The same samples: counters and values exact, times within the log's microsecond.
    assert_eq!(a.sensors.len(), b.sensors.len());
    assert!(!a.sensors.is_empty());
    for (x, y) in a.sensors.iter().zip(&b.sensors) {
        assert_eq!(x.msg.counter, y.msg.counter);
        assert_eq!(x.msg.values, y.msg.values);
        assert!((x.msg.t_s - y.msg.t_s).abs() <= 1e-6);
    }
    assert_eq!(a.commands.len(), b.commands.len());
    for (x, y) in a.commands.iter().zip(&b.commands) {
        assert_eq!(
            (x.msg.enable, x.msg.mode, x.msg.alive),
            (y.msg.enable, y.msg.mode, y.msg.alive)
        );
        assert_eq!(x.msg.tick, y.msg.tick);
        assert!((x.msg.setpoint_m - y.msg.setpoint_m).abs() <= 0.5e-6);
    }
    assert_eq!(a.statuses.len(), b.statuses.len());
    for (x, y) in a.statuses.iter().zip(&b.statuses) {
        assert_eq!(
            (x.msg.measured_m, x.msg.state, x.msg.fault_code, x.msg.alive),
            (y.msg.measured_m, y.msg.state, y.msg.fault_code, y.msg.alive)
        );
    }
    assert_eq!(a.oil_temperatures.len(), b.oil_temperatures.len());
    // The run's parameters are the original's; the time base is within the log's microsecond.
    let (ma, mb) = (&a.metadata, &b.metadata);
    assert_eq!(ma.rig, mb.rig);
    assert_eq!(ma.variant, mb.variant);
    assert_eq!(ma.excitation, mb.excitation);
    assert_eq!(mb.run.t0_unix_ns, ma.run.t0_unix_ns / 1000 * 1000);
    assert_eq!(a.attachments, b.attachments);
    // Traceability: where the bus came from.
    let info = ImportInfo::from_record(&b.raw_metadata[metadata::IMPORT]).unwrap();
    let log_bytes = std::fs::read(&log).unwrap();
    assert_eq!(info.source_sha256, rig_core::digest::sha256_hex(&log_bytes));
    assert_eq!(info.source_format, "candump");
    assert!(
        b.events[0]
            .msg
            .text
            .contains("imported from the candump log")
    );

    // Exporting the import gives the log back, byte for byte.
    let again = dir.join("again.log");
    ok(&["export", "--candump", arg(&imported), "--out", arg(&again)]);
    assert!(
        std::fs::read(&again).unwrap() == log_bytes,
        "the re-export differs"
    );

    // The report's figures.
    let fa = report_numbers(&dir.join("original"));
    let fb = report_numbers(&dir.join("imported"));
    assert_eq!(fa.len(), fb.len());
    assert!(fa.len() > 20, "{fa:?}");
    for ((pa, va), (pb, vb)) in fa.iter().zip(&fb) {
        assert_eq!(pa, pb);
        let tol = tolerance(pa);
        assert!(
            (va - vb).abs() <= tol || (va.is_nan() && vb.is_nan()),
            "{pa}: original {va}, imported {vb} (tolerance {tol})"
        );
    }
}

#[test]
fn a_log_that_does_not_parse_names_the_file_line_and_field() {
    let dir = scratch("bad");
    let log = dir.join("bad.log");
    std::fs::write(
        &log,
        "(1700000000.000001) can0 123#DEADBEEF\n(17x) can0 123#00\n",
    )
    .unwrap();
    let out = dir.join("run.mcap");
    let (code, stdout, err) = rigd_output(&import_args(arg(&log), arg(&out)));
    assert_eq!(code, 2, "{err}");
    assert!(stdout.is_empty());
    assert!(
        err.contains(&format!("{}: line 2: timestamp: `17x`", log.display())),
        "{err}"
    );
    assert!(!out.exists());
    // A log without a run in it (no enabled command) says so.
    std::fs::write(&log, "(1700000000.000001) can0 123#DEADBEEF\n").unwrap();
    let (code, _, err) = rigd_output(&import_args(arg(&log), arg(&out)));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no ActuatorCmd with Enable set"), "{err}");
    // Not a regular file.
    let (code, _, err) = rigd_output(&import_args("/dev/zero", arg(&out)));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("/dev/zero"), "{err}");
}

#[test]
fn monitor_replays_a_log_through_the_decoder() {
    let dir = scratch("monitor");
    let log = dir.join("x.log");
    std::fs::write(
        &log,
        "(1700000000.000000) can0 7FF#\n(1700000000.250000) can0 123#R\n\
         (1700000000.500000) can0 20000040#0000000000000000\n",
    )
    .unwrap();
    let args = [
        "monitor",
        "--file",
        arg(&log),
        "--config",
        "rig-configs/3wpg-3000.toml",
    ];
    let (code, out, err) = rigd_output(&args);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "{out}");
    assert!(lines[0].starts_with("    0.000000  7FF#"), "{out}");
    assert!(lines[0].ends_with("(not in the DBC)"), "{out}");
    assert!(lines[1].starts_with("    0.500000  ERROR"), "{out}");
    assert!(err.contains("skipped 1 remote frames"), "{err}");
    // --bus given a file says to use --file, instead of the interface-name error.
    let (code, _, err) = rigd_output(&[
        "monitor",
        "--bus",
        arg(&log),
        "--config",
        "rig-configs/3wpg-3000.toml",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--file"), "{err}");
}

#[test]
fn monitor_file_prints_the_live_monitors_lines_for_a_recorded_run() {
    let dir = scratch("monitor-run");
    let (_, log) = original(&dir);
    let args = [
        "monitor",
        "--file",
        arg(&log),
        "--config",
        "rig-configs/3wpg-3000.toml",
        "--count",
        "5000",
    ];
    let out = ok(&args);
    assert_eq!(out.lines().count(), 5000);
    assert!(out.contains("ActuatorCmd "), "{out}");
    assert!(out.contains("ActuatorStatus "), "{out}");
    assert!(out.contains("DaqSample"), "{out}");
    assert!(
        !out.contains("!!"),
        "a recorded frame failed its checks:\n{out}"
    );
}

fn skip_python() -> bool {
    let skip = std::env::var("RIGD_SKIP_PYTHON").as_deref() == Ok("1");
    if skip {
        eprintln!("RIGD_SKIP_PYTHON=1: not running the python-can checks");
    }
    skip
}

/// `tests/python/can_logs.py args`: panics when python3 or python-can is missing.
fn can_logs(args: &[&str]) -> String {
    let output = Command::new("python3")
        .arg(support::repo().join("tests/python/can_logs.py"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run python3 ({e}); or set RIGD_SKIP_PYTHON=1"));
    assert!(
        output.status.success(),
        "can_logs.py {args:?} (pip install python-can, or RIGD_SKIP_PYTHON=1):\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap()
}

#[test]
fn python_can_logs_import_to_the_same_samples() {
    if skip_python() {
        return;
    }
    let dir = scratch("python-can");
    let (rec, _) = original(&dir);
    let a = Recording::open(&rec).unwrap();
    // With the direction suffix, which python-can keeps.
    let log = dir.join("run-dir.log");
    ok(&[
        "export",
        "--candump",
        arg(&rec),
        "--out",
        arg(&log),
        "--direction",
    ]);
    // python-can reads rigd's export: its frames, ids and bytes.
    let read = can_logs(&["read", arg(&log)]);
    assert_eq!(read.trim(), format!("{} frames", a.frames.len()));
    for (fmt, ext) in [("candump", "log"), ("asc", "asc")] {
        let written = dir.join(format!("python.{ext}"));
        can_logs(&["convert", arg(&log), arg(&written)]);
        let out = dir.join(format!("from-{ext}.mcap"));
        let json = ok(&[
            import_args(arg(&written), arg(&out)),
            vec!["--format", fmt, "--json"],
        ]
        .concat());
        let summary: rigd::cli::import::ImportSummary = serde_json::from_str(&json).unwrap();
        let b = Recording::open(&out).unwrap();
        assert_eq!(summary.counts.frames as usize, a.frames.len(), "{fmt}");
        assert_eq!(a.sensors.len(), b.sensors.len(), "{fmt}");
        for (x, y) in a.sensors.iter().zip(&b.sensors) {
            assert_eq!(x.msg.counter, y.msg.counter, "{fmt}");
            assert_eq!(x.msg.values, y.msg.values, "{fmt}");
            assert!((x.msg.t_s - y.msg.t_s).abs() <= 1e-6, "{fmt}: {x:?} {y:?}");
        }
        assert_eq!(a.commands.len(), b.commands.len(), "{fmt}");
        assert_eq!(a.statuses.len(), b.statuses.len(), "{fmt}");
        // python-can writes the direction (candump ` R`/` T`, ASC `Rx`/`Tx`): as rigd recorded it.
        for (x, y) in a.frames.iter().zip(&b.frames) {
            assert_eq!(x.msg.direction, y.msg.direction, "{fmt}");
            assert_eq!(x.msg.data, y.msg.data, "{fmt}");
        }
        assert_eq!(
            b.metadata.excitation, a.metadata.excitation,
            "{fmt}: the run's window"
        );
    }
}

mod lines {
    use proptest::prelude::*;
    use rig_core::can::BusEvent;
    use rig_core::can::log::{Line, LogDirection, parse_candump_line};
    use rigd::cli::export::candump_line;
    use rigd::record::{CanData, CanFrameMsg, Direction, Stamped};

    proptest! {
        /// Every line `rigd export` writes reads back (rig_core::can::log) as the frame it was:
        /// id, format, error flag and class, bytes, direction, and the time to the microsecond.
        #[test]
        fn export_lines_read_back_as_their_frames(
            log_time_ns in 0u64..4_000_000_000_000_000_000,
            kind in 0u8..3,
            id_bits in any::<u32>(),
            data in proptest::collection::vec(any::<u8>(), 0..=8),
            tx in any::<bool>(),
            with_direction in any::<bool>(),
        ) {
            let (id, extended, error) = match kind {
                0 => (id_bits & 0x7FF, false, false),
                1 => (id_bits & 0x1FFF_FFFF, true, false),
                _ => (id_bits & 0x3FF, false, true),
            };
            // An error frame has its eight detail bytes.
            let data = if error { vec![data.first().copied().unwrap_or(0); 8] } else { data };
            let direction = if tx { Direction::Tx } else { Direction::Rx };
            let frame = Stamped {
                log_time_ns,
                msg: CanFrameMsg {
                    t_s: 0.0,
                    id,
                    extended,
                    error,
                    dlc: data.len() as u8,
                    data: CanData::from_slice(&data).unwrap(),
                    direction,
                },
            };
            let mut text = String::new();
            candump_line(&frame, "can0", with_direction, &mut text).unwrap();
            let Line::Record(r) = parse_candump_line(1, &text).unwrap() else {
                panic!("{text} is not a frame");
            };
            prop_assert_eq!(r.time_ns, log_time_ns / 1000 * 1000);
            prop_assert_eq!(r.channel.as_str(), "can0");
            let want_dir = with_direction.then_some(if tx { LogDirection::Tx } else { LogDirection::Rx });
            prop_assert_eq!(r.direction, want_dir);
            match r.event {
                BusEvent::Frame(f) => {
                    prop_assert!(!error);
                    prop_assert_eq!((f.id(), f.is_extended(), f.data()), (id, extended, &data[..]));
                }
                BusEvent::Error(e) => {
                    prop_assert!(error);
                    prop_assert_eq!(e.class().bits(), id);
                    prop_assert_eq!(&e.data()[..], &data[..]);
                }
            }
        }
    }
}
