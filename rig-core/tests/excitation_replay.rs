//! Drive-file replay: the CSV reader's errors name file and line, scaling, the interpolant
//! between samples (never beyond them, finite or refused, its derivatives exact).

use proptest::prelude::*;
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
fn a_coarse_file_is_replayed_smoothly_at_the_control_rate() {
    // A 2 Hz raised sine (at rest, but accelerating, at both ends) at 100 Hz, replayed at
    // 1 kHz. The monotone interpolant is O(h^2) next to the extrema (its slope there is a
    // one-sided estimate): 5.9e-6 m at worst here, as scipy's PchipInterpolator gives on the
    // same samples.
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
    assert!(worst < 1e-5, "worst error {worst:e} m");
    // Velocity and acceleration are the interpolant's own derivatives (off the samples, where
    // the acceleration jumps).
    let h = 1e-6;
    for k in 1..290 {
        let t = k as f64 * 0.0101 + 3e-5;
        let (before, after) = (replay.kinematics(t - h), replay.kinematics(t + h));
        let dx = (after.displacement_m - before.displacement_m) / (2.0 * h);
        assert!((dx - replay.velocity_mps(t)).abs() < 1e-6, "v at {t}");
        let dv = (after.velocity_mps - before.velocity_mps) / (2.0 * h);
        assert!((dv - replay.acceleration_mps2(t)).abs() < 1e-3, "a at {t}");
        let v_true = 0.01 * 4.0 * PI * (4.0 * PI * t).sin();
        assert!(
            (replay.velocity_mps(t) - v_true).abs() < 5e-3,
            "v vs the sine at {t}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_sparse_file_is_never_commanded_beyond_its_samples() {
    // Issue 15, finding 5: a rise to 10 mm and a hold. The not-a-knot spline through these
    // three samples swung to 55 mm, and the feasibility check passed it.
    let dir = scratch("sparse");
    std::fs::write(dir.join("sparse.csv"), "0,0\n0.05,0.01\n1,0.01\n").unwrap();
    let replay = build(&dir, ReplaySpec::new("sparse.csv"), 1000.0).unwrap();
    let envelope = motion_envelope(&replay, 1000.0);
    assert_eq!(envelope.max_displacement_m.value, 0.01, "{envelope:?}");
    assert_eq!(envelope.min_displacement_m.value, 0.0, "{envelope:?}");
    let samples = sample(&replay, 1000.0);
    assert!(samples.displacement_m[50..].iter().all(|&x| x == 0.01));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interpolant_that_is_not_finite_is_refused_naming_the_line() {
    // Issue 15, finding 5: a 5e-324 s step gave an all-NaN signal.
    let dir = scratch("nan");
    std::fs::write(
        dir.join("tiny.csv"),
        "t_s,displacement_m\n0,0\n5e-324,0.01\n1,0.01\n",
    )
    .unwrap();
    let e = build(&dir, ReplaySpec::new("tiny.csv"), 1000.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with(
            "tiny.csv:3: from the previous sample (line 2, t_s = 0, displacement_m = 0) the \
             replay's velocity is not finite: a 5e-324 s step is too short for a 0.01 m move"
        ),
        "{e}"
    );
    // A finite velocity (1e297 m/s) whose acceleration overflows.
    std::fs::write(dir.join("steep.csv"), "0,0\n1e-300,0.001\n1,0.001\n").unwrap();
    let e = build(&dir, ReplaySpec::new("steep.csv"), 1000.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("steep.csv:2: ") && e.contains("acceleration is not finite"),
        "{e}"
    );
    // A scale that overflows a displacement.
    std::fs::write(dir.join("big.csv"), "0,0\n0.5,1e10\n1,0\n").unwrap();
    let mut spec = ReplaySpec::new("big.csv");
    spec.scale = 1e300;
    let e = build(&dir, spec, 1000.0).unwrap_err().to_string();
    assert!(
        e.contains("big.csv:2: the scaled displacement is not a finite number"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Whatever the samples, every point of the replay lies between the two samples around it,
    /// so the commanded extremes are the file's.
    #[test]
    fn the_replay_stays_within_each_interval_s_samples(
        steps in proptest::collection::vec((1e-4f64..0.2, -0.05f64..0.05), 2..40),
        rate_hz in prop_oneof![Just(1000.0), Just(500.0), Just(2048.0)],
    ) {
        let mut drive = DriveSamples::default();
        let (mut t, mut x) = (0.0, 0.0);
        drive.t_s.push(t);
        drive.displacement_m.push(x);
        for (dt, dx) in steps {
            t += dt;
            // Plateaus too: a third of the steps hold the level.
            x += if dx.abs() < 0.0167 { 0.0 } else { dx };
            drive.t_s.push(t);
            drive.displacement_m.push(x);
        }
        prop_assume!(t * rate_hz >= 1.0);
        let replay = Replay::resample(&drive, rate_hz, PathBuf::from("p.csv")).unwrap();
        let n = (replay.duration_s() * 4.0 * rate_hz) as usize;
        for k in 0..=n {
            let s = replay.duration_s() * k as f64 / n as f64;
            let i = drive.t_s.partition_point(|&ti| ti <= s).clamp(1, drive.t_s.len() - 1);
            let (a, b) = (drive.displacement_m[i - 1], drive.displacement_m[i]);
            let v = replay.displacement_m(s);
            let slack = 1e-15 * (a.abs() + b.abs());
            prop_assert!(
                v >= a.min(b) - slack && v <= a.max(b) + slack,
                "x({}) = {} outside {}..{}", s, v, a.min(b), a.max(b)
            );
            prop_assert!(replay.kinematics(s).acceleration_mps2.is_finite());
        }
    }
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
