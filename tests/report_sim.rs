//! The report over recordings of the paper's model (sim-rig's offline simulation of the original
//! and optimized suspension files under a class D road and a 0.05 m step), written with the real
//! recorder: real dynamics instead of sines. Each run's figures must be those of its own samples
//! after the trip through MCAP and JSON (same window, same static reference), and the report must
//! hold every part for such data (plots, PSDs, step figures).

mod support;

use std::path::{Path, PathBuf};

use rig_core::excitation::{Fade, Faded, RoadClass, RoadSpec, Signal, Step};
use rig_core::metrics::{mean, rms};
use rig_core::sample::PerSensor;
use rigd::record::*;
use sim_rig::model::{Form, RunSettings, SuspensionParams, Trace, simulate};
use support::report::{PRE_ROLL_S, RUN_S, T0_NS, WINDOW_S, WINDOW_START_S};
use support::scratch;

const FS_HZ: f64 = 1000.0;
const ROAD_SPEED_MPS: f64 = 3.0;

/// A signal held at its start value until `delay_s`, then played: the run's pre-roll.
struct Delayed<'a> {
    inner: &'a dyn Signal,
    delay_s: f64,
}

impl Signal for Delayed<'_> {
    fn displacement_m(&self, t_s: f64) -> f64 {
        self.inner.displacement_m((t_s - self.delay_s).max(0.0))
    }
    fn velocity_mps(&self, t_s: f64) -> f64 {
        if t_s < self.delay_s {
            0.0
        } else {
            self.inner.velocity_mps(t_s - self.delay_s)
        }
    }
    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        if t_s < self.delay_s {
            0.0
        } else {
            self.inner.acceleration_mps2(t_s - self.delay_s)
        }
    }
    fn duration_s(&self) -> f64 {
        self.delay_s + self.inner.duration_s()
    }
}

/// Deterministic sensor noise, uniform in [-amplitude, amplitude).
struct Noise(u64);

impl Noise {
    fn next(&mut self, amplitude: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        amplitude * (2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
    }
}

fn suspension(name: &str) -> SuspensionParams {
    let path = support::rig_configs().join(format!("suspensions/{name}.toml"));
    SuspensionParams::load(&path).unwrap()
}

/// The samples as recorded: the model's sensor truth plus noise.
struct Recorded {
    accel: Vec<f64>,
    suspension: Vec<f64>,
    tire: Vec<f64>,
}

fn record(path: &Path, meta: &RunMetadata, trace: &Trace, seed: u64) -> Recorded {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let options = RecorderOptions {
        fsync_chunks: false,
        ..RecorderOptions::default()
    };
    let mut rec = RunRecorder::create_with(path, meta, &options).unwrap();
    let mut noise = Noise(seed);
    let mut out = Recorded {
        accel: Vec::new(),
        suspension: Vec::new(),
        tire: Vec::new(),
    };
    for k in 0..trace.t_s.len() {
        let a = trace.body_acceleration_mps2[k] + noise.next(0.02);
        let s = trace.suspension_deflection_m[k] + noise.next(2e-5);
        let w = trace.tire_deflection_m[k] + noise.next(2e-5);
        out.accel.push(a);
        out.suspension.push(s);
        out.tire.push(w);
        let sprung = trace.sprung_displacement_m[k] + noise.next(2e-5);
        let sample = SensorSample {
            counter: k as u64,
            t_s: k as f64 / FS_HZ,
            values: PerSensor([Some(sprung), Some(a), Some(s), Some(w)]),
        };
        rec.write_sensor(T0_NS + k as u64 * 1_000_000, &sample)
            .unwrap();
    }
    rec.finish().unwrap();
    out
}

fn metadata(
    params: &SuspensionParams,
    variant: &str,
    excitation: &str,
    repeat: u32,
) -> RunMetadata {
    let step = excitation.starts_with("step");
    RunMetadata {
        rig: RigInfo {
            name: "3wpg-3000".into(),
            tire_stiffness_n_per_m: params.tire.stiffness_n_per_m,
            static_tire_load_n: (params.masses.sprung_mass_kg + params.masses.unsprung_mass_kg)
                * params.model.gravity_mps2,
            sample_rate_hz: FS_HZ,
            control_rate_hz: FS_HZ,
            can_interface: "virtual".into(),
            bitrate_bps: 1_000_000,
        },
        variant: VariantInfo {
            name: variant.into(),
            parameters: Default::default(),
        },
        excitation: ExcitationInfo {
            kind: if step { "step" } else { "road" }.into(),
            seed: (!step).then_some(7),
            start_s: WINDOW_START_S,
            duration_s: WINDOW_S,
            pre_roll_s: PRE_ROLL_S,
            step_start_s: step.then_some(WINDOW_START_S + Step::DEFAULT_START_S),
            parameters: Default::default(),
        },
        run: RunInfo {
            campaign: "sim".into(),
            run_id: format!("{variant}/{excitation}/run-{repeat:02}"),
            repeat_index: repeat,
            t0_unix_ns: T0_NS,
        },
        software: SoftwareInfo::current(),
    }
}

#[test]
fn the_report_of_simulated_runs_gives_each_run_its_own_figures() {
    let dir: PathBuf = scratch("report_sim");
    let mut road = RoadSpec::new(RoadClass::D, ROAD_SPEED_MPS, WINDOW_S);
    road.seed = Some(7);
    let road = Faded::new(
        road.build(7).unwrap(),
        Fade {
            fade_in_s: 0.5,
            fade_out_s: 0.5,
        },
    );
    let step = Step::new(
        0.0,
        0.05,
        Step::DEFAULT_START_S,
        Step::DEFAULT_RISE_TIME_S,
        WINDOW_S,
    );
    let signals: [(&str, &dyn Signal); 2] = [("step-0.05m", &step), ("road-class-d", &road)];
    let settings = RunSettings {
        form: Form::Physical,
        duration_s: RUN_S,
        rate_hz: FS_HZ,
        max_step_s: 5e-4,
    };
    let mut expected = Vec::new();
    for variant in ["original", "optimized"] {
        let params = suspension(variant);
        for (excitation, signal) in signals {
            let delayed = Delayed {
                inner: signal,
                delay_s: WINDOW_START_S,
            };
            let run = simulate(&params, &delayed, &settings).unwrap();
            for repeat in 1..=3u32 {
                let path = dir.join(format!("runs/{variant}/{excitation}/run-{repeat:02}.mcap"));
                let meta = metadata(&params, variant, excitation, repeat);
                let recorded = record(&path, &meta, &run.trace, 1000 * repeat as u64);
                // The figures by hand: the window's samples about the pre-roll's mean.
                let pre = (PRE_ROLL_S * FS_HZ) as usize..(WINDOW_START_S * FS_HZ) as usize;
                let window = (WINDOW_START_S * FS_HZ) as usize
                    ..((WINDOW_START_S + WINDOW_S) * FS_HZ) as usize;
                let about = |x: &[f64], scale: f64| -> f64 {
                    let level = mean(&x[pre.clone()]);
                    let d: Vec<f64> = x[window.clone()]
                        .iter()
                        .map(|v| scale * (v - level))
                        .collect();
                    rms(&d)
                };
                expected.push((
                    format!("runs/{variant}/{excitation}/run-{repeat:02}.mcap"),
                    about(&recorded.accel, 1.0),
                    about(&recorded.suspension, 1.0),
                    about(&recorded.tire, params.tire.stiffness_n_per_m),
                ));
            }
        }
    }

    let summary = rigd::report::generate(&dir).unwrap();
    assert_eq!(summary.runs_used, 12);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary.json).unwrap()).unwrap();
    for (file, accel, suspension, load) in &expected {
        let run = json["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["file"] == file.as_str())
            .unwrap();
        let m = &run["metrics"];
        for (name, want) in [
            ("body_acceleration_rms_mps2", accel),
            ("suspension_deflection_rms_m", suspension),
            ("tire_dynamic_load_rms_n", load),
        ] {
            let got = m[name].as_f64().unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "{file} {name}: {got} vs {want}"
            );
        }
        if file.contains("step") {
            assert!(
                m["step_sprung_displacement_peak_m"].as_f64().unwrap() > 0.04,
                "{run}"
            );
        }
    }
    // Every plot of both excitations was drawn from these runs, PSDs included.
    assert_eq!(summary.plots.len(), 15);
    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert!(html.contains("road-class-d: PSD of body acceleration, best runs"));
}
