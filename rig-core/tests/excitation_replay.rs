//! Drive-file replay: the CSV reader's errors name file and line, scaling, and resampling to the
//! control rate.

use rig_core::excitation::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A scratch directory of its own per test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigd-replay-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn parse(text: &str) -> Result<DriveSamples, DriveFileError> {
    parse_drive_csv(text, Path::new("drive.csv"))
}

fn build(dir: &Path, spec: ReplaySpec, rate_hz: f64) -> Result<Excitation, ExcitationError> {
    ExcitationSpec::Replay(spec).build(&BuildContext {
        seed: 0,
        rate_hz,
        base_dir: dir.to_path_buf(),
    })
}

#[test]
fn reads_headers_comments_extra_columns_and_bare_numbers() {
    let with_header = "# drive file\r\nt_s,displacement_m\r\n0,0.0\r\n\r\n0.5,0.01\r\n1.0,0.02\r\n";
    let d = parse(with_header).unwrap();
    assert_eq!(d.t_s, [0.0, 0.5, 1.0]);
    assert_eq!(d.displacement_m, [0.0, 0.01, 0.02]);
    // Columns found by name: what `rigd signal` writes replays as is.
    let reordered = "velocity_mps,displacement_m,t_s\n9,1.5,0\n9,2.5,0.1\n";
    assert_eq!(parse(reordered).unwrap().displacement_m, [1.5, 2.5]);
    let bare = "0, 1\n0.25, 2\n";
    assert_eq!(parse(bare).unwrap().t_s, [0.0, 0.25]);
}

#[test]
fn bad_drive_files_are_refused_with_file_line_and_field() {
    let err = |text: &str| parse(text).unwrap_err().to_string();
    assert_eq!(
        err("t_s,displacement_m\n0,0\n0.1,abc\n"),
        "drive.csv:3: `displacement_m` (column 2): `abc` is not a finite number"
    );
    assert_eq!(
        err("t_s,displacement_m\n0,0\n0.1,0\n0.1,0\n"),
        "drive.csv:4: t_s = 0.1 does not come after the previous sample's 0.1"
    );
    assert_eq!(
        err("0.5,0\n1,0\n"),
        "drive.csv:1: first sample at t_s = 0.5: a drive file starts at t_s = 0"
    );
    assert_eq!(
        err("time,x\n0,0\n"),
        "drive.csv:1: header has no `t_s` column (found: time, x); expected `t_s,displacement_m`"
    );
    assert_eq!(
        err("t_s,displacement_m\n0,0\n0.1\n"),
        "drive.csv:3: 1 fields, no `displacement_m` (column 2)"
    );
    assert_eq!(
        err("t_s,displacement_m\n0,inf\n"),
        "drive.csv:2: `displacement_m` (column 2): `inf` is not a finite number"
    );
    assert_eq!(
        err("t_s,displacement_m\n0,0\n"),
        "drive file drive.csv: 1 samples, at least 2 needed"
    );

    let drive = parse("0,0\n10,0\n").unwrap();
    let e = Replay::resample(&drive, 1e9, PathBuf::from("drive.csv")).unwrap_err();
    assert!(
        e.to_string()
            .contains("more than the 4194304 a replay holds"),
        "{e}"
    );

    let dir = scratch("missing");
    let e = build(&dir, ReplaySpec::new("nope.csv"), 1000.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("drive file ") && e.contains("nope.csv"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_file_at_the_control_rate_replays_its_samples_exactly_with_rpc_scaling() {
    let dir = scratch("exact");
    let values: Vec<f64> = (0..=2000)
        .map(|k| 0.01 * ((k as f64) * 0.013).sin() + 1e-4 * (k % 7) as f64)
        .collect();
    let text: String = std::iter::once("t_s,displacement_m\n".to_string())
        .chain(
            values
                .iter()
                .enumerate()
                .map(|(k, x)| format!("{},{x}\n", k as f64 / 1000.0)),
        )
        .collect();
    std::fs::write(dir.join("drive.csv"), text).unwrap();
    let mut spec = ReplaySpec::new("drive.csv");
    spec.scale = 0.5;
    spec.offset_m = 0.002;
    let replay = build(&dir, spec, 1000.0).unwrap();
    assert_eq!(replay.duration_s(), 2.0);
    for (k, x) in values.iter().enumerate() {
        let got = replay.displacement_m(k as f64 / 1000.0);
        assert!(
            (got - (0.5 * x + 0.002)).abs() < 1e-15,
            "tick {k}: {got} vs {}",
            0.5 * x + 0.002
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_coarse_file_is_resampled_smoothly_to_the_control_rate() {
    // A 2 Hz raised sine (at rest, but accelerating, at both ends) at 100 Hz, replayed at
    // 1 kHz: the not-a-knot spline's error is O(h^4) up to the ends, 5/384 h^4 max|x''''|
    // = 3e-8 m in the interior, about twice that in the end intervals (a natural spline's
    // would be 8e-6 m there).
    let dir = scratch("coarse");
    let x = |t: f64| 0.01 * (1.0 - (2.0 * PI * 2.0 * t).cos());
    let text: String = (0..=300)
        .map(|k| format!("{},{}\n", k as f64 / 100.0, x(k as f64 / 100.0)))
        .collect();
    std::fs::write(dir.join("coarse.csv"), text).unwrap();
    let replay = build(&dir, ReplaySpec::new("coarse.csv"), 1000.0).unwrap();
    assert_eq!(replay.duration_s(), 3.0);
    let Waveform::Replay(inner) = replay.inner() else {
        panic!("not a replay")
    };
    assert_eq!(inner.file_samples(), 301);
    let mut worst = 0.0f64;
    for k in 0..3000 {
        let t = k as f64 / 1000.0 + 0.0003;
        worst = worst.max((replay.displacement_m(t) - x(t)).abs());
    }
    assert!(worst < 1e-7, "worst error {worst:e} m");
    // Velocity and acceleration are those of the interpolant, continuous and consistent.
    let h = 1e-5;
    for k in 1..290 {
        let t = k as f64 * 0.0101;
        let dx = (replay.displacement_m(t + h) - replay.displacement_m(t - h)) / (2.0 * h);
        assert!((dx - replay.velocity_mps(t)).abs() < 1e-6, "v at {t}");
        let v_true = 0.01 * 4.0 * PI * (4.0 * PI * t).sin();
        assert!(
            (replay.velocity_mps(t) - v_true).abs() < 2e-3,
            "v vs the sine at {t}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fades_are_checked_against_the_file_s_length() {
    let dir = scratch("fade");
    std::fs::write(dir.join("short.csv"), "0,0\n0.5,0.01\n1.0,0\n").unwrap();
    let mut spec = ReplaySpec::new("short.csv");
    spec.fade_in_s = 0.8;
    spec.fade_out_s = 0.8;
    let e = build(&dir, spec, 1000.0).unwrap_err().to_string();
    assert!(e.contains("the fades would overlap"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
