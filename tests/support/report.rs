//! Shared by the `report_*` tests and `benches/report.rs`: synthetic campaign folders written with
//! the real recorder, whose figures are known in closed form.
//!
//! Every run is 13 s at 1 kHz (counters 0..13 000, `t_s = counter / 1000`), a 1 s pre-roll at
//! 1..2 s and the excitation window at 2..12 s. Before the window every channel sits at its static
//! level; in the window each carries a sine of a whole number of periods about it, so its RMS about
//! the static level is amplitude / sqrt(2) exactly (to round-off): body acceleration at 2 Hz,
//! suspension deflection at 1.5 Hz, tire deflection at 5 Hz. A step run's sprung displacement is a
//! first-order response `0.05 (1 - exp(-(t - 3 s) / tau))` from t = 3 s, which settles into the
//! 2 % band at `tau ln 50` and does not overshoot.

use std::collections::BTreeMap;
use std::f64::consts::{PI, SQRT_2};
use std::path::Path;

use rig_core::sample::PerSensor;
use rigd::record::*;

pub const T0_NS: u64 = 1_700_000_000_000_000_000;
pub const FS_HZ: f64 = 1000.0;
pub const RUN_S: f64 = 13.0;
pub const PRE_ROLL_S: f64 = 1.0;
pub const WINDOW_START_S: f64 = 2.0;
pub const WINDOW_S: f64 = 10.0;
pub const STEP_START_S: f64 = 3.0;
pub const STEP_M: f64 = 0.05;
pub const STEP_TAU_S: f64 = 0.2;
pub const K_T: f64 = 650_000.0;
pub const STATIC_LOAD_N: f64 = 28_153.5;
pub const BODY_HZ: f64 = 2.0;
pub const SUSPENSION_HZ: f64 = 1.5;
pub const TIRE_HZ: f64 = 5.0;

/// Static levels (what the pre-roll sees): an accelerometer bias, the strut's and the tire
/// spring's positions, the mass block's height.
pub const STATIC_ACCEL: f64 = 0.05;
pub const STATIC_SUSPENSION_M: f64 = 0.30;
pub const STATIC_TIRE_M: f64 = 0.043;
pub const STATIC_SPRUNG_M: f64 = 0.01;

pub const ROAD: &str = "road-class-d";
pub const STEP: &str = "step-0.05m";

/// The RMS figures a synthetic run is built to have.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthRun {
    pub variant: String,
    pub excitation: String,
    /// Metadata kind: `road` or `step`.
    pub kind: &'static str,
    pub repeat: u32,
    pub body_rms_mps2: f64,
    pub suspension_rms_m: f64,
    pub tire_load_rms_n: f64,
}

impl SynthRun {
    pub fn rel_path(&self) -> String {
        format!(
            "runs/{}/{}/run-{:02}.mcap",
            self.variant, self.excitation, self.repeat
        )
    }

    pub fn is_step(&self) -> bool {
        self.kind == "step"
    }

    pub fn metadata(&self) -> RunMetadata {
        RunMetadata {
            rig: RigInfo {
                name: "3wpg-3000".into(),
                tire_stiffness_n_per_m: K_T,
                static_tire_load_n: STATIC_LOAD_N,
                sample_rate_hz: FS_HZ,
                control_rate_hz: FS_HZ,
                can_interface: "virtual".into(),
                bitrate_bps: 1_000_000,
            },
            variant: VariantInfo {
                name: self.variant.clone(),
                parameters: BTreeMap::new(),
            },
            excitation: ExcitationInfo {
                kind: self.kind.into(),
                seed: (!self.is_step()).then_some(7),
                start_s: WINDOW_START_S,
                duration_s: WINDOW_S,
                pre_roll_s: PRE_ROLL_S,
                step_start_s: self.is_step().then_some(STEP_START_S),
                parameters: BTreeMap::new(),
            },
            run: RunInfo {
                campaign: "synthetic".into(),
                run_id: format!(
                    "{}/{}/run-{:02}",
                    self.variant, self.excitation, self.repeat
                ),
                repeat_index: self.repeat,
                t0_unix_ns: T0_NS,
            },
            software: SoftwareInfo::current(),
        }
    }

    /// The sample at `counter`.
    pub fn sample(&self, counter: u64) -> SensorSample {
        let t = counter as f64 / FS_HZ;
        let in_window = (WINDOW_START_S..WINDOW_START_S + WINDOW_S).contains(&t);
        let sine = |rms: f64, f_hz: f64| {
            if in_window {
                rms * SQRT_2 * (2.0 * PI * f_hz * (t - WINDOW_START_S)).sin()
            } else {
                0.0
            }
        };
        let sprung = if self.is_step() {
            if t >= STEP_START_S {
                STEP_M * (1.0 - (-(t - STEP_START_S) / STEP_TAU_S).exp())
            } else {
                0.0
            }
        } else {
            sine(0.004, 1.0)
        };
        SensorSample {
            counter,
            t_s: t,
            values: PerSensor([
                Some(STATIC_SPRUNG_M + sprung),
                Some(STATIC_ACCEL + sine(self.body_rms_mps2, BODY_HZ)),
                Some(STATIC_SUSPENSION_M + sine(self.suspension_rms_m, SUSPENSION_HZ)),
                Some(STATIC_TIRE_M + sine(self.tire_load_rms_n / K_T, TIRE_HZ)),
            ]),
        }
    }
}

/// Repeat-to-repeat spread: run r's figures are the nominal times (1 + spread[r - 1]).
pub const ORIGINAL_SPREAD: [f64; 3] = [0.0, -0.02, 0.02];
pub const OPTIMIZED_SPREAD: [f64; 3] = [0.01, -0.01, 0.0];

/// The paper's Table 7 figures as the nominal values: (body, suspension, tire load).
pub const ORIGINAL_NOMINAL: (f64, f64, f64) = (0.97, 0.0191, 4245.06);
pub const OPTIMIZED_NOMINAL: (f64, f64, f64) = (0.81, 0.0172, 4207.64);

/// 2 variants x 2 excitations x `repeats` runs (`repeats` <= 3 uses the spreads above, more
/// repeat them).
pub fn synthetic_runs(repeats: u32) -> Vec<SynthRun> {
    let mut runs = Vec::new();
    for (variant, nominal, spread) in [
        ("original", ORIGINAL_NOMINAL, ORIGINAL_SPREAD),
        ("optimized", OPTIMIZED_NOMINAL, OPTIMIZED_SPREAD),
    ] {
        for (excitation, kind) in [(STEP, "step"), (ROAD, "road")] {
            for repeat in 1..=repeats {
                let f = 1.0 + spread[(repeat as usize - 1) % spread.len()];
                runs.push(SynthRun {
                    variant: variant.into(),
                    excitation: excitation.into(),
                    kind,
                    repeat,
                    body_rms_mps2: nominal.0 * f,
                    suspension_rms_m: nominal.1 * f,
                    tire_load_rms_n: nominal.2 * f,
                });
            }
        }
    }
    runs
}

/// How a synthetic recording is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WriteOptions {
    /// Also the raw bus (four frames per millisecond), commands and status at 1 kHz, as a real
    /// recording has: what the reader must wade through.
    pub bus_traffic: bool,
    /// Counters to leave out (a DAQ gap).
    pub gap: Option<(u64, u64)>,
}

impl WriteOptions {
    /// Only the sensor samples, none left out: what the report reads, and quick to write.
    pub const SENSORS_ONLY: Self = Self {
        bus_traffic: false,
        gap: None,
    };
}

/// Writes the run's recording at `path`, finished.
pub fn write_recording(path: &Path, run: &SynthRun, options: WriteOptions) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let opts = RecorderOptions {
        fsync_chunks: false,
        ..RecorderOptions::default()
    };
    let mut rec = RunRecorder::create_with(path, &run.metadata(), &opts).unwrap();
    let samples = (RUN_S * FS_HZ) as u64;
    for counter in 0..samples {
        let log = T0_NS + counter * 1_000_000;
        let t_s = counter as f64 / FS_HZ;
        if options.bus_traffic {
            for k in 0..4u8 {
                let data = [counter as u8, (counter >> 8) as u8, k, 0xA5, 0, 0, 0, k];
                rec.write_frame(
                    log + u64::from(k) * 1000,
                    &CanFrameMsg {
                        t_s: t_s + f64::from(k) * 1e-6,
                        id: [0x100, 0x180, 0x200, 0x201][k as usize],
                        extended: false,
                        error: false,
                        dlc: 8,
                        data: CanData::from_slice(&data).unwrap(),
                        direction: if k == 0 { Direction::Tx } else { Direction::Rx },
                    },
                )
                .unwrap();
            }
            rec.write_command(
                log,
                &ActuatorCommandMsg {
                    t_s,
                    setpoint_m: 0.0,
                    enable: true,
                    mode: 1,
                    alive: (counter % 16) as u8,
                    tick: Some(counter),
                },
            )
            .unwrap();
            rec.write_status(
                log + 300_000,
                &ActuatorStatusMsg {
                    t_s: t_s + 3e-4,
                    measured_m: 0.0,
                    state: 2,
                    fault_code: 0,
                    alive: (counter % 16) as u8,
                },
            )
            .unwrap();
        }
        if let Some((from, to)) = options.gap
            && (from..to).contains(&counter)
        {
            continue;
        }
        rec.write_sensor(log, &run.sample(counter)).unwrap();
    }
    rec.finish().unwrap();
}

/// A frozen plan as the campaign writes it (one schema: `rigd::campaign::plan::PlanFile`).
pub const PLAN: &str = r#"
[campaign]
name = "synthetic"
rig = "/abs/rig.toml"
seed = 1
repeats = 3
rest_s = 60.0

[[variants]]
name = "original"
suspension = "/abs/original.toml"

[[variants]]
name = "optimized"
suspension = "/abs/optimized.toml"

[excitations."step-0.05m"]
kind = "step"
height_m = 0.05

[excitations.road-class-d]
kind = "road"
class = "D"
speed_mps = 3.0
"#;

/// Runs `tests/python/check_spectra.py` on a report's `metrics.json` and the `runs` of one
/// variant under one excitation: scipy.signal's csd and welch must give the report's
/// transmissibility and coherence (the script's tolerance). Prints what it measured. Fails when
/// python3 or its packages are missing, unless `RIGD_SKIP_PYTHON=1`.
pub fn check_spectra(
    metrics_json: &Path,
    excitation: &str,
    variant: &str,
    runs: &[std::path::PathBuf],
) {
    if std::env::var("RIGD_SKIP_PYTHON").as_deref() == Ok("1") {
        eprintln!("RIGD_SKIP_PYTHON=1: not running check_spectra.py");
        return;
    }
    let output = std::process::Command::new("python3")
        .arg(super::repo().join("tests/python/check_spectra.py"))
        .arg(metrics_json)
        .args([excitation, variant])
        .args(runs)
        .output()
        .unwrap_or_else(|e| panic!("cannot run python3 ({e}); or set RIGD_SKIP_PYTHON=1"));
    let text = String::from_utf8_lossy(&output.stdout);
    eprintln!("check_spectra.py {excitation} {variant}:\n{text}");
    assert!(
        output.status.success(),
        "check_spectra.py failed ({}; set RIGD_SKIP_PYTHON=1 to skip):\n{text}{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
}
