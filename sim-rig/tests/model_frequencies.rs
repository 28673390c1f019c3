//! Small-amplitude behaviour against the linearised closed form: the two natural frequencies of
//! the undamped quarter car, and the damped free response against the exact solution of the
//! linearised equations (matrix exponential), in both forms and for both shipped variants.

mod model_support;

use model_support::load;
use nalgebra::{Matrix4, Vector4};
use sim_rig::model::{Form, QuarterCar, QuarterCarState, Strut, SuspensionParams};

/// Linearised strut stiffness and damping at rest, from the closed forms: k = r p A^2 / V at the
/// rest state, c = Eq. 10's laminar coefficient, damping scale included (the quadratic term has
/// zero slope at rest).
fn linear_strut(p: &SuspensionParams, form: Form) -> (f64, f64) {
    let strut = Strut::from_params(p);
    let a = p.areas().gas_m2();
    let r = p.gas.polytropic_index;
    let k = match form {
        Form::Paper => {
            r * p.gas.precharge_pressure_mpa * 1e6 * a * a / (p.gas.charge_volume_l * 1e-3)
        }
        Form::Physical => {
            let eq = sim_rig::model::static_equilibrium(p).unwrap();
            r * eq.static_pressure_pa * a * a / eq.gas_volume_m3
        }
    };
    (
        k,
        p.model.damping_scale * strut.laminar_coefficient_n_s_per_m(),
    )
}

/// Undamped natural angular frequencies (body, wheel) of the two-mass system, rad/s.
fn natural_frequencies(k: f64, p: &SuspensionParams) -> (f64, f64) {
    let (ms, mu, kt) = (
        p.masses.sprung_mass_kg,
        p.masses.unsprung_mass_kg,
        p.tire.stiffness_n_per_m,
    );
    let b = k / ms + (k + kt) / mu;
    let root = (b * b - 4.0 * k * kt / (ms * mu)).sqrt();
    (((b - root) / 2.0).sqrt(), ((b + root) / 2.0).sqrt())
}

/// Mean period from the upward zero crossings of a sampled series (linear interpolation).
fn mean_period(t: &[f64], x: &[f64]) -> f64 {
    let crossings: Vec<f64> = (1..x.len())
        .filter(|&i| x[i - 1] < 0.0 && x[i] >= 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1]))
        .collect();
    assert!(crossings.len() >= 5, "only {} crossings", crossings.len());
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// Free response from `start`, actuator at home, sampled every `dt_s` for `duration_s`.
fn free_response(
    p: &SuspensionParams,
    form: Form,
    start: QuarterCarState,
    dt_s: f64,
    duration_s: f64,
) -> (Vec<f64>, Vec<QuarterCarState>) {
    let mut car = QuarterCar::new(p, form, 1e-3).unwrap();
    car.set_state(start).unwrap();
    let n = (duration_s / dt_s).round() as usize;
    let mut t = vec![0.0];
    let mut states = vec![car.state()];
    for k in 1..=n {
        car.advance_to(k as f64 * dt_s, |_| Default::default())
            .unwrap();
        t.push(car.t_s());
        states.push(car.state());
    }
    (t, states)
}

#[test]
fn undamped_natural_frequencies_match_the_closed_form() {
    for name in ["original", "optimized"] {
        for form in [Form::Paper, Form::Physical] {
            let mut p = load(name);
            p.model.damping_scale = 0.0;
            p.tire.damping_n_s_per_m = 0.0;
            let (k, _) = linear_strut(&p, form);
            let (w_body, w_wheel) = natural_frequencies(k, &p);
            for (omega, measure_wheel) in [(w_body, false), (w_wheel, true)] {
                // Start in the mode shape: (k - w^2 m_s) x_s = k x_u; 0.1 mm on the larger coordinate.
                let ratio = (k - omega * omega * p.masses.sprung_mass_kg) / k;
                let (xs, xu) = if ratio.abs() > 1.0 {
                    (1e-4 / ratio, 1e-4)
                } else {
                    (1e-4, 1e-4 * ratio)
                };
                let start = QuarterCarState {
                    sprung_displacement_m: xs,
                    unsprung_displacement_m: xu,
                    ..Default::default()
                };
                let period_s = 2.0 * std::f64::consts::PI / omega;
                let (t, states) = free_response(&p, form, start, period_s / 200.0, 20.0 * period_s);
                let x: Vec<f64> = states
                    .iter()
                    .map(|s| {
                        if measure_wheel {
                            s.unsprung_displacement_m
                        } else {
                            s.sprung_displacement_m
                        }
                    })
                    .collect();
                let measured_hz = 1.0 / mean_period(&t, &x);
                let expected_hz = omega / (2.0 * std::f64::consts::PI);
                let rel = (measured_hz - expected_hz).abs() / expected_hz;
                println!(
                    "{name} {form:?} {}: {measured_hz:.5} Hz, closed form {expected_hz:.5} Hz, rel {rel:.1e}",
                    if measure_wheel { "wheel" } else { "body" }
                );
                assert!(
                    rel < 1e-5,
                    "{name} {form:?}: {measured_hz} Hz vs {expected_hz} Hz"
                );
            }
        }
    }
}

#[test]
fn small_damped_free_response_matches_the_linearised_solution() {
    for name in ["original", "optimized"] {
        for form in [Form::Paper, Form::Physical] {
            let mut p = load(name);
            p.tire.damping_n_s_per_m = 150.0; // exercise the tire damper too
            let (k, c) = linear_strut(&p, form);
            let (ms, mu) = (p.masses.sprung_mass_kg, p.masses.unsprung_mass_kg);
            let (kt, ct) = (p.tire.stiffness_n_per_m, p.tire.damping_n_s_per_m);
            #[rustfmt::skip]
            let a = Matrix4::new(
                0.0, 1.0, 0.0, 0.0,
                -k / ms, -c / ms, k / ms, c / ms,
                0.0, 0.0, 0.0, 1.0,
                k / mu, c / mu, -(k + kt) / mu, -(c + ct) / mu,
            );
            // 0.1 um: the quadratic damping, whose effect grows with the amplitude, is then a
            // 1e-4 effect (1e-3 at 1 um), and the gas law's curvature smaller still.
            let amplitude_m = 1e-7;
            let y0 = Vector4::new(amplitude_m, 0.0, 0.4 * amplitude_m, 0.0);
            let start = QuarterCarState {
                sprung_displacement_m: y0[0],
                unsprung_displacement_m: y0[2],
                ..Default::default()
            };
            let (t, states) = free_response(&p, form, start, 0.01, 6.0);
            let mut worst = 0.0_f64;
            for (ti, s) in t.iter().zip(&states) {
                let exact = (a * *ti).exp() * y0;
                worst = worst
                    .max((s.sprung_displacement_m - exact[0]).abs())
                    .max((s.unsprung_displacement_m - exact[2]).abs());
            }
            let rel = worst / amplitude_m;
            println!("{name} {form:?}: worst deviation {rel:.1e} of the initial amplitude");
            assert!(
                rel < 2e-4,
                "{name} {form:?}: deviates {worst:e} m from the linear solution"
            );
        }
    }
}
