//! The drive-file replay's interpolant against scipy's `PchipInterpolator`: on a few files
//! (the sparse rise-and-plateau that made the old spline overshoot, uneven steps with sign
//! changes and plateaus, a sampled sine, two and three samples) the replayed displacement,
//! velocity and acceleration must equal scipy's value and first and second derivatives within
//! 1e-12 of each quantity's largest magnitude on that file, at the samples and between them.
//! Needs `python3` with scipy (`pip install scipy`; pymoo, which CI installs, brings it); it
//! fails, not skips, when they are missing, unless `RIGD_SKIP_SCIPY=1`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use rig_core::excitation::{BuildContext, ExcitationSpec, ReplaySpec, Signal};
use serde_json::{Value, json};

/// Relative to the largest magnitude of the quantity on the file.
const TOLERANCE: f64 = 1e-12;

fn files() -> Vec<(&'static str, Vec<f64>, Vec<f64>)> {
    let uneven_t = vec![0.0, 0.013, 0.05, 0.051, 0.2, 0.35, 0.36, 0.6, 0.9, 1.0];
    let uneven_x = vec![
        0.0, 0.004, -0.002, -0.002, 0.01, 0.03, 0.029, 0.029, -0.015, 0.0,
    ];
    let sine_t: Vec<f64> = (0..=200).map(|k| k as f64 / 100.0).collect();
    let sine_x = sine_t
        .iter()
        .map(|t| 0.02 * (2.0 * std::f64::consts::PI * 1.3 * t).sin())
        .collect();
    vec![
        ("sparse", vec![0.0, 0.05, 1.0], vec![0.0, 0.01, 0.01]),
        ("uneven", uneven_t, uneven_x),
        ("sine", sine_t, sine_x),
        ("two", vec![0.0, 0.5], vec![0.01, -0.02]),
        ("three", vec![0.0, 0.2, 1.0], vec![0.0, 0.03, 0.01]),
    ]
}

fn scipy(request: &Value) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/pchip_scipy.py");
    let mut child = Command::new("python3")
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 is needed for the scipy cross-check (or set RIGD_SKIP_SCIPY=1)");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(request.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "pchip_scipy.py failed (pip install scipy, or set RIGD_SKIP_SCIPY=1):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_replay_interpolant_is_scipy_s_pchip() {
    if std::env::var("RIGD_SKIP_SCIPY").is_ok_and(|v| v == "1") {
        eprintln!("SKIPPED scipy cross-check: RIGD_SKIP_SCIPY=1");
        return;
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pchip-scipy");
    std::fs::create_dir_all(&dir).unwrap();
    let mut request = Vec::new();
    let mut replays = Vec::new();
    for (name, t, x) in files() {
        let text: String = t
            .iter()
            .zip(&x)
            .map(|(t, x)| format!("{t},{x}\n"))
            .collect();
        let file = format!("{name}.csv");
        std::fs::write(dir.join(&file), text).unwrap();
        let replay = ExcitationSpec::Replay(ReplaySpec::new(&file))
            .build(&BuildContext {
                seed: 0,
                rate_hz: 1000.0,
                base_dir: dir.clone(),
            })
            .unwrap();
        // Every sample, and 997 points between them (not on the control grid).
        let end = replay.duration_s();
        let mut at: Vec<f64> = t.iter().copied().filter(|s| *s <= end).collect();
        at.extend((0..997).map(|k| end * (k as f64 + 0.37) / 997.0));
        request.push(json!({"t": t, "x": x, "at": at}));
        replays.push((name, replay, at));
    }
    let answers = scipy(&Value::Array(request));
    for ((name, replay, at), answer) in replays.iter().zip(answers.as_array().unwrap()) {
        let column = |key: &str| -> Vec<f64> {
            answer[key]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        };
        let mine: Vec<_> = at.iter().map(|&s| replay.kinematics(s)).collect();
        let quantities: [(&str, Vec<f64>, Vec<f64>); 3] = [
            (
                "x",
                mine.iter().map(|k| k.displacement_m).collect(),
                column("x"),
            ),
            (
                "v",
                mine.iter().map(|k| k.velocity_mps).collect(),
                column("v"),
            ),
            (
                "a",
                mine.iter().map(|k| k.acceleration_mps2).collect(),
                column("a"),
            ),
        ];
        for (key, ours, theirs) in quantities {
            let scale = theirs
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1e-300);
            let (worst, k) = ours
                .iter()
                .zip(&theirs)
                .map(|(a, b)| (a - b).abs())
                .enumerate()
                .fold(
                    (0.0f64, 0),
                    |(w, wk), (k, d)| if d > w { (d, k) } else { (w, wk) },
                );
            eprintln!("{name} {key}: worst {:.2e} of {scale:.3e}", worst / scale);
            assert!(
                worst <= TOLERANCE * scale,
                "{name}: {key} at t = {} is {} here, {} in scipy ({:.1e} of the largest |{key}|)",
                at[k],
                ours[k],
                theirs[k],
                worst / scale
            );
        }
    }
}
