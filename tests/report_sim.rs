//! The report over recordings of the paper's model (sim-rig's offline simulation of the original
//! and optimized suspension files under a class D road and a 0.05 m step), written with the real
//! recorder: real dynamics instead of sines. Each run's figures must be those of its own samples
//! after the trip through MCAP and JSON (same window, same static reference), and the report must
//! hold every part for such data (plots, PSDs, step figures, the road input's ISO 8608 class, the
//! actuator's tracking error, and transmissibilities that scipy computes the same). A sweep of a
//! nearly linear variant of the model gives the resonances of the linear quarter car's closed
//! form.

mod support;

use std::path::{Path, PathBuf};

use rig_core::excitation::{Fade, Faded, RoadClass, RoadSpec, Signal, Step, Sweep, SweepLaw};
use rig_core::metrics::{mean, rms};
use rig_core::sample::PerSensor;
use rigd::record::*;
use rigd::report::spectra::resonances;
use rigd::report::two_dof::TwoDof;
use sim_rig::model::{
    Form, RunSettings, Strut, SuspensionParams, Trace, simulate, static_equilibrium,
};
use support::report::{PRE_ROLL_S, RUN_S, T0_NS, WINDOW_S, WINDOW_START_S, check_spectra};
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
        let t_s = k as f64 / FS_HZ;
        let sample = SensorSample {
            counter: k as u64,
            t_s,
            values: PerSensor([Some(sprung), Some(a), Some(s), Some(w)]),
        };
        let log = T0_NS + k as u64 * 1_000_000;
        rec.write_sensor(log, &sample).unwrap();
        // The actuator: commanded to the trace's input, reporting 0.3 ms later the position it
        // was commanded one tick before (a servo one tick behind).
        rec.write_command(
            log,
            &ActuatorCommandMsg {
                t_s,
                setpoint_m: trace.actuator_m[k],
                enable: true,
                mode: 1,
                alive: (k % 16) as u8,
                tick: Some(k as u64),
            },
        )
        .unwrap();
        rec.write_status(
            log + 300_000,
            &ActuatorStatusMsg {
                t_s: t_s + 3e-4,
                measured_m: trace.actuator_m[k.saturating_sub(1)],
                state: 2,
                fault_code: 0,
                alive: (k % 16) as u8,
            },
        )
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
            // What the run engine records of a road's spec (`spec.` keys): its class, speed, band.
            parameters: if step {
                Default::default()
            } else {
                [
                    ("spec.class", "D".to_string()),
                    ("spec.speed_mps", ROAD_SPEED_MPS.to_string()),
                    ("spec.band_min_cycles_per_m", "0.011".to_string()),
                    ("spec.band_max_cycles_per_m", "2.83".to_string()),
                ]
                .map(|(k, v)| (k.to_string(), v))
                .into()
            },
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
                // The tracking error by hand: each status reports the setpoint before the last.
                let errors: Vec<f64> = window
                    .clone()
                    .map(|k| run.trace.actuator_m[k] - run.trace.actuator_m[k - 1])
                    .collect();
                expected.push((
                    format!("runs/{variant}/{excitation}/run-{repeat:02}.mcap"),
                    about(&recorded.accel, 1.0),
                    about(&recorded.suspension, 1.0),
                    about(&recorded.tire, params.tire.stiffness_n_per_m),
                    rms(&errors),
                ));
            }
        }
    }

    let summary = rigd::report::generate(&dir).unwrap();
    assert_eq!(summary.runs_used, 12);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary.json).unwrap()).unwrap();
    for (file, accel, suspension, load, tracking) in &expected {
        let run = json["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["file"] == file.as_str())
            .unwrap();
        let m = &run["metrics"];
        for (got, want, name) in [
            (&m["body_acceleration_rms_mps2"], accel, "body acceleration"),
            (
                &m["suspension_deflection_rms_m"],
                suspension,
                "suspension deflection",
            ),
            (&m["tire_dynamic_load_rms_n"], load, "tire load"),
            (&run["tracking"]["rms_m"], tracking, "tracking error"),
        ] {
            let got = got.as_f64().unwrap();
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
    // The road's input is the class D profile the runs were driven over: every repeat's fitted
    // level is in class D (its mean 1024e-6 m^3; the fades and one 30 m profile's scatter move
    // it, within the class's factor-2 bounds).
    let inputs = json["road_inputs"].as_array().unwrap();
    assert_eq!(inputs.len(), 2);
    for input in inputs {
        assert_eq!(input["claimed"], "D");
        for fit in input["fits"].as_array().unwrap() {
            assert_eq!(fit[2], "D", "{fit}");
        }
    }
    // Transmissibility over the road's band (0.011 to 2.83 cycles/m at 3 m/s), for both.
    let responses = json["responses"].as_array().unwrap();
    assert_eq!(responses.len(), 2);
    for r in responses {
        assert_eq!(r["excitation"], "road-class-d");
        let f = r["frequencies_hz"].as_array().unwrap();
        assert!(f[0].as_f64().unwrap() >= 0.033 && f.last().unwrap().as_f64().unwrap() <= 8.49);
        assert_eq!(r["runs"].as_array().unwrap().len(), 3);
    }
    // scipy.signal.csd and welch on the same recordings give the same curves.
    for variant in ["original", "optimized"] {
        let runs: Vec<PathBuf> = (1..=3)
            .map(|k| dir.join(format!("runs/{variant}/road-class-d/run-{k:02}.mcap")))
            .collect();
        check_spectra(&summary.json, "road-class-d", variant, &runs);
    }

    // Per excitation: the time histories (3, + the step response), 3 metrics against run order,
    // the body PSD and the tracking error; the road also its 2 transmissibilities and its input
    // PSD.
    assert_eq!(summary.plots.len(), (4 + 3 + 2) + (3 + 3 + 2 + 2 + 1));
    let html = std::fs::read_to_string(&summary.html).unwrap();
    for text in [
        "road-class-d: PSD of body acceleration, best runs",
        "road-class-d: Body over input",
        "road-class-d: road input PSD against ISO 8608",
        "class D bounds",
        "actuator tracking error",
    ] {
        assert!(html.contains(text), "{text} not in the HTML");
    }
}

/// Length of the sweep's window, s: a 50 s Welch segment resolves 0.02 Hz, a tenth of the body
/// mode's half-power band.
const SWEEP_S: f64 = 100.0;

/// A sine sweep over a nearly linear variant of the original suspension (Eq. 10's quadratic term
/// made negligible by opening the thick orifice to 30 mm, the laminar term made a 2.5 kN s/m
/// damper by slender orifices 100 mm long), recorded and reported: the resonances the report
/// reads from its transmissibilities (H1, half-power) must be those of the linear quarter car of
/// the model's linearised constants (the gas spring's tangent stiffness at rest, Eq. 11, and the
/// laminar coefficient, Eq. 12 at rest), in closed form.
#[test]
fn a_sweep_gives_the_resonances_of_the_linear_closed_form() {
    let dir = scratch("report_sweep");
    let mut params = suspension("original");
    params.orifices.thick_diameter_mm = 30.0;
    params.orifices.slender_length_mm = 100.0;
    let rest = static_equilibrium(&params).unwrap();
    let linear = TwoDof {
        sprung_mass_kg: params.masses.sprung_mass_kg,
        unsprung_mass_kg: params.masses.unsprung_mass_kg,
        suspension_stiffness_n_per_m: rest.stiffness_n_per_m,
        suspension_damping_n_s_per_m: Strut::from_params(&params).laminar_coefficient_n_s_per_m(),
        tire_stiffness_n_per_m: params.tire.stiffness_n_per_m,
        tire_damping_n_s_per_m: params.tire.damping_n_s_per_m,
    };
    let modes = linear.modes();
    assert_eq!(modes.len(), 2);

    let (f0, f1) = (0.2, 20.0);
    let sweep = Faded::new(
        Sweep::new(0.002, f0, f1, SweepLaw::Logarithmic, SWEEP_S),
        Fade {
            fade_in_s: 1.0,
            fade_out_s: 1.0,
        },
    );
    let delayed = Delayed {
        inner: &sweep,
        delay_s: WINDOW_START_S,
    };
    let settings = RunSettings {
        form: Form::Physical,
        duration_s: WINDOW_START_S + SWEEP_S + 1.0,
        rate_hz: FS_HZ,
        max_step_s: 5e-4,
    };
    let run = simulate(&params, &delayed, &settings).unwrap();
    for repeat in 1..=2u32 {
        let mut meta = metadata(&params, "linearised", "sweep", repeat);
        meta.excitation.kind = "sweep".into();
        meta.excitation.seed = None;
        meta.excitation.duration_s = SWEEP_S;
        meta.excitation.parameters = [
            ("spec.start_frequency_hz", f0.to_string()),
            ("spec.end_frequency_hz", f1.to_string()),
        ]
        .map(|(k, v)| (k.to_string(), v))
        .into();
        let path = dir.join(format!("runs/linearised/sweep/run-{repeat:02}.mcap"));
        record(&path, &meta, &run.trace, 77 + repeat as u64);
    }

    let summary = rigd::report::generate(&dir).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary.json).unwrap()).unwrap();
    let response = &json["responses"][0];
    let read = |curve: &str| -> Vec<(f64, f64, String)> {
        response[curve]["resonances"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                (
                    r["frequency_hz"].as_f64().unwrap(),
                    r["damping_ratio"].as_f64().unwrap(),
                    r["method"].as_str().unwrap().to_string(),
                )
            })
            .collect()
    };
    let (body, tire) = (read("body"), read("tire"));
    eprintln!(
        "closed form: body {:.4} Hz zeta {:.4}, wheel hop {:.4} Hz zeta {:.4}",
        modes[0].natural_frequency_hz,
        modes[0].damping_ratio,
        modes[1].natural_frequency_hz,
        modes[1].damping_ratio
    );
    eprintln!("report: body/input {body:?}; tire/input {tire:?}");
    // The closed form's own curves read the same way, on a fine grid: the half-power method's
    // own error (first order in zeta, the peak of a transmissibility below fn) is in both.
    let grid: Vec<f64> = (1..40_000).map(|k| k as f64 * 0.0005).collect();
    let closed = |m: &dyn Fn(f64) -> f64| {
        let h: Vec<f64> = grid.iter().map(|&f| m(f)).collect();
        resonances(&grid, &h, f0, f1)
    };
    let closed_body = closed(&|f| linear.body_over_input(f).norm());
    let closed_tire = closed(&|f| linear.tire_deflection_over_input(f).norm());
    eprintln!("closed form read by half-power: body {closed_body:?}; tire {closed_tire:?}");
    // Only the two modes: the body curve has the body mode (and the wheel hop's shoulder), the
    // tire curve both.
    assert!(body.len() <= 2 && tire.len() == 2, "{body:?} {tire:?}");
    for ((f, zeta, method), reference, mode, name) in [
        (&body[0], closed_body[0], modes[0], "body mode"),
        (&tire[1], closed_tire[1], modes[1], "wheel hop"),
    ] {
        assert_eq!(method, "two_sided", "{name}");
        let rel = |a: f64, b: f64| (a - b) / b;
        eprintln!(
            "{name}: against the closed form's curve, frequency {:+.4} and damping ratio {:+.4}; \
             against its mode, {:+.4} and {:+.4} (relative)",
            rel(*f, reference.frequency_hz),
            rel(*zeta, reference.damping_ratio),
            rel(*f, mode.natural_frequency_hz),
            rel(*zeta, mode.damping_ratio),
        );
        // The estimate against the same reading of the exact curve; the method's own bias on top
        // against the modes.
        for (got, want, tolerance, what) in [
            (
                *f,
                reference.frequency_hz,
                0.01,
                "frequency against the closed form's curve",
            ),
            (
                *zeta,
                reference.damping_ratio,
                0.10,
                "damping ratio against the closed form's curve",
            ),
            (
                *f,
                mode.natural_frequency_hz,
                0.03,
                "frequency against the mode",
            ),
            (
                *zeta,
                mode.damping_ratio,
                0.15,
                "damping ratio against the mode",
            ),
        ] {
            assert!(
                rel(got, want).abs() < tolerance,
                "{name}, {what}: {got} vs {want}"
            );
        }
    }
    // A sweep is not a road: no input PSD, and no paper comparison.
    assert!(json["road_inputs"].as_array().unwrap().is_empty());
    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert!(!html.contains("The paper's figures"));
    assert!(!html.contains("Table 7"));
}
