//! The integrator's step is chosen for accuracy: halving the default 1 ms RK4 step changes none
//! of a run's RMS figures by as much as 0.1 %, for the paper's two excitations, both forms and
//! both shipped variants.

mod model_support;

use model_support::{Road, Step, load};
use rig_core::excitation::Signal;
use sim_rig::model::{Form, QuarterCar, RunMetrics, RunSettings, simulate};

fn rms_figures(m: &RunMetrics) -> [(&'static str, f64); 4] {
    [
        ("body acceleration", m.body_acceleration_mps2.rms),
        ("suspension deflection", m.suspension_deflection_m.rms),
        ("tire deflection", m.tire_deflection_m.rms),
        ("tire dynamic load", m.tire_dynamic_load_n.rms),
    ]
}

#[test]
fn halving_the_step_changes_every_rms_by_less_than_a_tenth_of_a_percent() {
    let road = Road::class_d(3.0, 10.0, 7);
    let step = Step {
        height_m: 0.05,
        start_s: 1.0,
        rise_s: 0.05,
        duration_s: 10.0,
    };
    let signals: [(&str, &dyn Signal); 2] = [("road", &road), ("step", &step)];
    for name in ["original", "optimized"] {
        let p = load(name);
        for (excitation, signal) in signals {
            for form in [Form::Paper, Form::Physical] {
                let run = |max_step_s: f64| {
                    let settings = RunSettings {
                        form,
                        duration_s: 10.0,
                        rate_hz: 1000.0,
                        max_step_s,
                    };
                    simulate(&p, signal, &settings).unwrap().metrics
                };
                let h = QuarterCar::DEFAULT_MAX_STEP_S;
                let (coarse, fine) = (run(h), run(h / 2.0));
                for ((what, a), (_, b)) in rms_figures(&coarse).into_iter().zip(rms_figures(&fine))
                {
                    let rel = (a - b).abs() / b;
                    println!(
                        "{name} {excitation} {form:?} {what}: {a:.6e} vs {b:.6e}, rel {rel:.1e}"
                    );
                    assert!(
                        rel < 1e-3,
                        "{name} {excitation} {form:?} {what}: {a} vs {b} ({rel:e})"
                    );
                }
            }
        }
    }
}
