//! Energy: with the actuator held still the quarter car is passive. Undamped, its mechanical
//! energy is conserved (a check of the force laws against their closed-form potentials and of
//! the integrator); damped, it only falls, and by exactly the work the dampers do.

mod model_support;

use model_support::load;
use sim_rig::model::{ActuatorInput, Form, QuarterCar, QuarterCarState};

const START: QuarterCarState = QuarterCarState {
    sprung_displacement_m: 0.04,
    sprung_velocity_mps: -0.3,
    unsprung_displacement_m: -0.01,
    unsprung_velocity_mps: 0.5,
};

/// The actuator is held at this offset from home: the energy is taken about that position.
const HOLD_M: f64 = 0.02;

fn held(_: f64) -> ActuatorInput {
    ActuatorInput {
        w_m: HOLD_M,
        w_dot_mps: 0.0,
    }
}

fn car(name: &str, form: Form, damped: bool) -> QuarterCar {
    let mut p = load(name);
    if damped {
        p.tire.damping_n_s_per_m = 200.0; // exercise the tire damper too
    } else {
        p.model.damping_scale = 0.0;
        p.tire.damping_n_s_per_m = 0.0;
    }
    let mut car = QuarterCar::new(&p, form, 1e-3).unwrap();
    car.reset_at_rest(0.0, held(0.0)).unwrap();
    car.set_state(START).unwrap();
    car
}

#[test]
fn undamped_energy_is_conserved() {
    for name in ["original", "optimized"] {
        for form in [Form::Paper, Form::Physical] {
            let mut car = car(name, form, false);
            let e0 = car.energy_j();
            assert!(e0 > 100.0, "{name} {form:?}: start energy {e0} J");
            let mut worst = 0.0_f64;
            for k in 1..=20_000 {
                car.advance_to(k as f64 * 1e-3, held).unwrap();
                worst = worst.max((car.energy_j() - e0).abs() / e0);
            }
            println!("{name} {form:?}: E0 = {e0:.2} J, worst relative drift over 20 s {worst:.1e}");
            assert!(worst < 2e-6, "{name} {form:?}: energy drifts by {worst:e}");
        }
    }
}

#[test]
fn damped_energy_only_falls_and_by_the_dampers_work() {
    for name in ["original", "optimized"] {
        for form in [Form::Paper, Form::Physical] {
            let mut car = car(name, form, true);
            let tire_damping = 200.0;
            let e0 = car.energy_j();
            let mut previous = e0;
            // Dissipated power at the output instants, integrated with Simpson's rule.
            let power = |c: &QuarterCar| {
                let s = c.strut();
                let v_u = c.state().unsprung_velocity_mps;
                s.damping_force_n * s.compression_rate_mps + tire_damping * v_u * v_u
            };
            let dt = 1e-4;
            let mut powers = vec![power(&car)];
            for k in 1..=30_000 {
                car.advance_to(k as f64 * dt, held).unwrap();
                let e = car.energy_j();
                assert!(
                    e <= previous + 1e-9 * e0,
                    "{name} {form:?}: energy rose from {previous} to {e} J at t = {}",
                    car.t_s()
                );
                previous = e;
                let p_now = power(&car);
                assert!(
                    p_now >= 0.0,
                    "{name} {form:?}: the dampers deliver power {p_now} W"
                );
                powers.push(p_now);
            }
            let dissipated: f64 = powers
                .windows(3)
                .step_by(2)
                .map(|w| (w[0] + 4.0 * w[1] + w[2]) * dt / 3.0)
                .sum();
            let e_end = car.energy_j();
            let balance = (e0 - e_end - dissipated).abs() / e0;
            println!(
                "{name} {form:?}: E {e0:.2} -> {e_end:.4} J in 3 s, damper work {dissipated:.2} J, balance error {balance:.1e}"
            );
            assert!(
                e_end < 0.2 * e0,
                "{name} {form:?}: only fell to {e_end} of {e0} J"
            );
            assert!(
                balance < 1e-4,
                "{name} {form:?}: energy balance off by {balance:e}"
            );
        }
    }
}
