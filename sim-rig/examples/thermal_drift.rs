//! The thermal model's drift over a variant's repeats: one strut driven through `repeats` runs of
//! the paper-protocol plan's class D road (10 s, 3 m/s, seed 8608, 0.5 s fades), the actuator held
//! at home for `rest_s` after each, with no rest and with the paper's 1 min. Prints, per repeat,
//! the oil temperature at the run's start and end and the RMS figures as rigd's report computes
//! them (about the sensors' zero, set on the cold strut), and the displacement figures about
//! each run's starting value (a bench that re-zeroed its sensors before every run).
//!
//! ```sh
//! cargo run --release -p sim-rig --example thermal_drift -- \
//!     rig-configs/suspensions/original.toml [physical|paper] [repeats] [thermal|isothermal] [rest_s ...]
//! ```
//!
//! `thermal` (the default) switches the file's `[thermal]` section on whatever its `enabled`
//! says; `isothermal` removes it, to tell the drift the heat makes from what a run starting
//! before the strut has settled makes. Only the excitation and the rests are modelled: not the
//! runs' pre- and post-rolls or ramps.

use std::path::PathBuf;

use rig_core::excitation::{BuildContext, ExcitationSpec, Signal};
use rig_core::metrics::rms;
use sim_rig::model::{ActuatorInput, Form, QuarterCar, SuspensionParams};

const RATE_HZ: f64 = 1000.0;
const RUN_S: f64 = 10.0;

/// One run's figures.
struct Repeat {
    oil_start_c: f64,
    oil_end_c: f64,
    body_acceleration_mps2: f64,
    suspension_deflection_m: f64,
    tire_deflection_m: f64,
    /// Suspension deflection about its value at the run's start.
    suspension_deflection_tared_m: f64,
    /// Sprung displacement at the run's start (the warm strut's rise), m.
    offset_m: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = PathBuf::from(
        args.first()
            .map_or("rig-configs/suspensions/original.toml", String::as_str),
    );
    let form = match args.get(1).map(String::as_str) {
        None | Some("physical") => Form::Physical,
        Some("paper") => Form::Paper,
        Some(other) => return Err(format!("form {other}: physical or paper").into()),
    };
    let repeats: usize = args.get(2).map_or(Ok(20), |s| s.parse())?;
    let thermal = match args.get(3).map(String::as_str) {
        None | Some("thermal") => true,
        Some("isothermal") => false,
        Some(other) => return Err(format!("{other}: thermal or isothermal").into()),
    };
    let rests_s: Vec<f64> = if args.len() > 4 {
        args[4..]
            .iter()
            .map(|s| s.parse())
            .collect::<Result<_, _>>()?
    } else {
        vec![0.0, 60.0]
    };
    let mut params = SuspensionParams::load(&path)?;
    if thermal {
        params
            .thermal
            .as_mut()
            .ok_or("the suspension file has no [thermal] section")?
            .enabled = true;
    } else {
        params.thermal = None;
    }
    let spec: ExcitationSpec = toml::from_str(
        "kind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\nseed = 8608\nfade_in_s = 0.5\n\
         fade_out_s = 0.5\nduration_s = 10.0\n",
    )?;
    let road = spec.build(&BuildContext {
        seed: 1,
        rate_hz: RATE_HZ,
        base_dir: PathBuf::from("."),
    })?;
    println!(
        "{} ({form:?} form, {}), {repeats} x {RUN_S} s class D at 3 m/s",
        params.variant.name,
        if thermal {
            "thermal model on"
        } else {
            "isothermal"
        }
    );
    for rest_s in rests_s {
        let runs = campaign(&params, form, &road, repeats, rest_s)?;
        println!("\nrest {rest_s} s");
        println!(
            "repeat  oil start C  oil end C  body acc m/s^2  susp defl mm  tire defl mm  susp defl tared mm  offset mm"
        );
        for (i, r) in runs.iter().enumerate() {
            println!(
                "{:>6}  {:>11.3}  {:>9.3}  {:>14.5}  {:>12.4}  {:>12.4}  {:>18.4}  {:>9.3}",
                i + 1,
                r.oil_start_c,
                r.oil_end_c,
                r.body_acceleration_mps2,
                r.suspension_deflection_m * 1e3,
                r.tire_deflection_m * 1e3,
                r.suspension_deflection_tared_m * 1e3,
                r.offset_m * 1e3
            );
        }
        // From the first run (which starts at rest) and from the second (the first to start
        // where a previous run left the strut: without a rest, still moving).
        for (label, first) in [
            ("first", &runs[0]),
            ("second", &runs[1.min(runs.len() - 1)]),
        ] {
            let last = &runs[runs.len() - 1];
            let change = |f: fn(&Repeat) -> f64| (f(last) - f(first)) / f(first) * 100.0;
            println!(
                "last vs {label}: oil {:+.3} K, body acc {:+.3} %, susp defl {:+.3} %, tire defl \
                 {:+.3} %, susp defl tared {:+.3} %",
                last.oil_end_c - first.oil_start_c,
                change(|r| r.body_acceleration_mps2),
                change(|r| r.suspension_deflection_m),
                change(|r| r.tire_deflection_m),
                change(|r| r.suspension_deflection_tared_m)
            );
        }
    }
    Ok(())
}

/// `repeats` runs of `road` on one strut, each followed by `rest_s` at home.
fn campaign(
    params: &SuspensionParams,
    form: Form,
    road: &dyn Signal,
    repeats: usize,
    rest_s: f64,
) -> Result<Vec<Repeat>, Box<dyn std::error::Error>> {
    let mut car = QuarterCar::new(params, form, QuarterCar::DEFAULT_MAX_STEP_S)?;
    let home = ActuatorInput::default();
    car.reset_at_rest(0.0, home)?;
    let mut runs = Vec::with_capacity(repeats);
    let samples = (RUN_S * RATE_HZ) as usize;
    for _ in 0..repeats {
        let t0 = car.t_s();
        let oil_c = |car: &QuarterCar| car.temperatures().map_or(f64::NAN, |t| t.oil_c());
        let oil_start_c = oil_c(&car);
        let start = car.sensors();
        let on_road = |ts: f64| ActuatorInput {
            w_m: road.displacement_m(ts - t0),
            w_dot_mps: road.velocity_mps(ts - t0),
        };
        let (mut acc, mut susp, mut tire, mut tared) = (vec![], vec![], vec![], vec![]);
        for k in 0..samples {
            if k > 0 {
                car.advance_to(t0 + k as f64 / RATE_HZ, on_road)?;
            }
            let s = car.sensors();
            acc.push(s.body_acceleration_mps2);
            susp.push(s.suspension_deflection_m);
            tire.push(s.tire_deflection_m);
            tared.push(s.suspension_deflection_m - start.suspension_deflection_m);
        }
        // The road ends faded out at home, where the actuator stays for the rest.
        car.advance_to(t0 + RUN_S, on_road)?;
        runs.push(Repeat {
            oil_start_c,
            oil_end_c: oil_c(&car),
            body_acceleration_mps2: rms(&acc),
            suspension_deflection_m: rms(&susp),
            tire_deflection_m: rms(&tire),
            suspension_deflection_tared_m: rms(&tared),
            offset_m: start.sprung_displacement_m,
        });
        if rest_s > 0.0 {
            car.advance_to(car.t_s() + rest_s, |_| home)?;
        }
    }
    Ok(runs)
}
