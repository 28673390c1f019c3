//! The model's API as the emulated bench nodes and the CLI use it: stepping sample by sample,
//! the errors it gives for bad input and for states outside the model, and the suspension file's
//! errors.

mod model_support;

use model_support::{Sine, load, suspension_path};
use rig_core::excitation::Signal;
use sim_rig::model::{
    ActuatorInput, ConfigError, Form, ModelError, QuarterCar, QuarterCarState, SuspensionParams,
};

#[test]
fn stepping_on_actuator_samples_follows_the_exact_signal() {
    // The servo's position and velocity known only every 1 ms versus the signal at every stage.
    let sine = Sine {
        amplitude_m: 0.05,
        frequency_hz: 3.0,
        duration_s: 4.0,
    };
    for form in [Form::Paper, Form::Physical] {
        let p = load("original");
        let mut sampled = QuarterCar::new(&p, form, 1e-3).unwrap();
        let mut exact = sampled.clone();
        let mut worst = 0.0_f64;
        let mut scale = 0.0_f64;
        for k in 1..=4000 {
            let t = k as f64 * 1e-3;
            sampled
                .step(1e-3, sine.displacement_m(t), sine.velocity_mps(t))
                .unwrap();
            exact
                .advance_to(t, |t| ActuatorInput {
                    w_m: sine.displacement_m(t),
                    w_dot_mps: sine.velocity_mps(t),
                })
                .unwrap();
            let (a, b) = (sampled.sensors(), exact.sensors());
            worst = worst.max((a.body_acceleration_mps2 - b.body_acceleration_mps2).abs());
            scale = scale.max(b.body_acceleration_mps2.abs());
            // The model sits exactly on the sample the servo reported.
            let tire_m = a.unsprung_displacement_m - sine.displacement_m(t);
            assert!((a.tire_deflection_m - tire_m).abs() < 1e-15);
        }
        println!(
            "{form:?}: worst body acceleration difference {worst:.2e} of a {scale:.2} m/s^2 peak"
        );
        assert!(worst < 1e-4 * scale, "{form:?}: {worst} m/s^2");
    }
}

#[test]
fn bad_steps_and_inputs_are_refused_and_leave_the_state_alone() {
    let p = load("original");
    let mut car = QuarterCar::new(&p, Form::Paper, 1e-3).unwrap();
    car.step(1e-3, 0.001, 0.0).unwrap();
    let before = (car.t_s(), car.state(), car.input());
    assert!(matches!(
        car.step(0.0, 0.0, 0.0),
        Err(ModelError::InvalidStep { .. })
    ));
    assert!(matches!(
        car.step(f64::NAN, 0.0, 0.0),
        Err(ModelError::InvalidStep { .. })
    ));
    let err = car.step(1e-3, f64::NAN, 0.0).unwrap_err();
    assert!(matches!(err, ModelError::InvalidInput { .. }), "{err}");
    assert!(err.to_string().contains("not finite"), "{err}");
    assert_eq!(before, (car.t_s(), car.state(), car.input()));
    let nan = ActuatorInput {
        w_m: f64::NAN,
        w_dot_mps: 0.0,
    };
    assert!(matches!(
        car.reset_at_rest(0.0, nan),
        Err(ModelError::InvalidInput { .. })
    ));
    assert_eq!(before, (car.t_s(), car.state(), car.input()));
    assert!(matches!(
        QuarterCar::new(&p, Form::Paper, 0.0),
        Err(ModelError::InvalidMaxStep { .. })
    ));
}

#[test]
fn running_past_the_end_of_the_stroke_is_an_error_naming_the_travel() {
    let p = load("original"); // 600 mm stroke, resting at 300 mm
    let mut car = QuarterCar::new(&p, Form::Paper, 1e-3).unwrap();
    let err = car
        .set_state(QuarterCarState {
            unsprung_displacement_m: 0.31,
            ..Default::default()
        })
        .unwrap_err();
    assert!(matches!(err, ModelError::StrokeExceeded { .. }), "{err}");
    // Driven into the bump stop: 2 m/s of closing speed at 1 mm from the end.
    car.set_state(QuarterCarState {
        unsprung_displacement_m: 0.299,
        unsprung_velocity_mps: 2.0,
        ..Default::default()
    })
    .unwrap();
    let before = car.state();
    let err = car.step(1e-3, 0.0, 0.0).unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(err, ModelError::StrokeExceeded { .. }),
        "{message}"
    );
    assert!(
        message.contains("stroke") && message.contains("300 mm"),
        "{message}"
    );
    assert_eq!(before, car.state());
}

#[test]
fn the_physical_form_refuses_to_rebound_past_an_empty_accumulator() {
    let mut p = load("original");
    p.gas.static_compression_mm = 5.0; // only 5 mm of gas travel in rebound
    let mut car = QuarterCar::new(&p, Form::Physical, 1e-3).unwrap();
    car.set_state(QuarterCarState {
        sprung_displacement_m: 0.004,
        sprung_velocity_mps: 2.0,
        ..Default::default()
    })
    .unwrap();
    let mut result = Ok(());
    for _ in 0..10 {
        result = car.step(1e-3, 0.0, 0.0);
        if result.is_err() {
            break;
        }
    }
    let err = result.unwrap_err();
    assert!(
        matches!(err, ModelError::AccumulatorEmptied { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("emptied"), "{err}");
}

fn original_text() -> String {
    std::fs::read_to_string(suspension_path("original")).unwrap()
}

/// 1-based number of the first line of `text` that starts with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines().position(|l| l.starts_with(prefix)).unwrap() + 1
}

#[test]
fn an_unknown_key_is_reported_with_file_line_and_column() {
    let text = original_text().replace("stroke_mm = 600.0", "stroke_mm = 600.0\nstroke_in = 23.6");
    let err = SuspensionParams::from_toml_str("bad.toml", &text).unwrap_err();
    let message = err.to_string();
    assert_eq!(err.problems().len(), 1, "{message}");
    let problem = &err.problems()[0];
    assert_eq!(
        (problem.file.as_str(), problem.line),
        ("bad.toml", line_of(&text, "stroke_in"))
    );
    assert!(message.contains("stroke_in"), "{message}");
}

#[test]
fn a_missing_constant_is_an_error_not_a_default() {
    let text = original_text().replace("polytropic_index = 1.4\n", "");
    let err = SuspensionParams::from_toml_str("bad.toml", &text).unwrap_err();
    assert_eq!(err.problems()[0].field, "gas.polytropic_index", "{err}");
}

#[test]
fn every_invalid_value_is_named_by_its_field_and_line() {
    let text = original_text()
        .replace("unsprung_mass_kg = 470.0", "unsprung_mass_kg = 0.0")
        .replace("polytropic_index = 1.4", "polytropic_index = 2.5")
        .replace("sprung_mass_kg = 2400.0", "sprung_mass_kg = -1.0")
        .replace(
            "discharge_coefficient = 0.82",
            "discharge_coefficient = 1.3",
        )
        .replace(
            "static_compression_mm = 300.0",
            "static_compression_mm = 2000.0",
        );
    let err = SuspensionParams::from_toml_str("bad.toml", &text).unwrap_err();
    let problems = err.problems();
    for (field, key) in [
        ("masses.unsprung_mass_kg", "unsprung_mass_kg"),
        ("gas.polytropic_index", "polytropic_index"),
        ("masses.sprung_mass_kg", "sprung_mass_kg"),
        ("orifices.discharge_coefficient", "discharge_coefficient"),
        ("gas.static_compression_mm", "static_compression_mm"),
    ] {
        let problem = problems
            .iter()
            .find(|p| p.field == field)
            .unwrap_or_else(|| panic!("{field} missing from {err}"));
        assert_eq!(problem.line, line_of(&text, key), "{problem}");
    }
    let message = err.to_string();
    assert!(
        message.contains("bad.toml:")
            && message.contains("must be between 1 (isothermal) and 1.67, got 2.5"),
        "{message}"
    );
}

#[test]
fn a_rod_wider_than_the_piston_is_refused() {
    let text = original_text().replace("rod_diameter_mm = 35.0", "rod_diameter_mm = 70.0");
    let message = SuspensionParams::from_toml_str("bad.toml", &text)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("strut.rod_diameter_mm: rod diameter 70 mm must be smaller"),
        "{message}"
    );
}

#[test]
fn a_rest_beyond_the_stroke_is_refused_with_the_numbers() {
    // Issue 15, finding 10: both ran without a word. Derived: 1100 mm of a 600 mm stroke (the
    // 2.5 L charge alone would allow 1160 mm).
    let text = original_text().replace(
        "static_compression_mm = 300.0",
        "static_compression_mm = 1100.0",
    );
    let err = SuspensionParams::from_toml_str("deep.toml", &text).unwrap_err();
    let p = &err.problems()[0];
    assert_eq!(
        (p.field.as_str(), p.line),
        (
            "gas.static_compression_mm",
            line_of(&text, "static_compression_mm")
        )
    );
    assert!(
        err.to_string().contains(
            "gas.static_compression_mm: 1100 mm of compression at rest is beyond the 600 mm \
             stroke ([strut] stroke_mm)"
        ),
        "{err}"
    );
    // As given: 0.45 MPa carries the 23.5 kN weight only 1041 mm in. Closed form: V_s = V0
    // (P0 / p_s)^(1/r), compression (V0 - V_s) / (A2 - A1); the least precharge inside the
    // stroke is p_s ((V0 - A S) / V0)^r.
    let text = original_text()
        .replace(
            "precharge_mode = \"derived\"",
            "precharge_mode = \"as_given\"",
        )
        .replace(
            "precharge_pressure_mpa = 12.0",
            "precharge_pressure_mpa = 0.45",
        );
    let err = SuspensionParams::from_toml_str("soft.toml", &text).unwrap_err();
    let p = &err.problems()[0];
    assert_eq!(
        (p.field.as_str(), p.line),
        (
            "gas.precharge_pressure_mpa",
            line_of(&text, "precharge_pressure_mpa")
        )
    );
    let area_m2 = std::f64::consts::PI / 4.0 * (0.063f64.powi(2) - 0.035f64.powi(2));
    let p_s = 2400.0 * 9.80665 / area_m2;
    let v_s = 2.5e-3 * (0.45e6 / p_s).powf(1.0 / 1.4);
    let compression_mm = (2.5e-3 - v_s) / area_m2 * 1e3;
    let least_mpa = p_s * ((2.5e-3 - area_m2 * 0.6) / 2.5e-3).powf(1.4) * 1e-6;
    let expected = format!(
        "{:.3} L of its 2.5 L, {compression_mm:.0} mm of compression at rest, beyond the 600 mm \
         stroke ([strut] stroke_mm); a precharge of at least {least_mpa:.2} MPa rests inside it",
        v_s * 1e3
    );
    assert_eq!(format!("{compression_mm:.0}"), "1041");
    assert!(
        err.to_string().contains(&expected),
        "{err}\nwanted {expected}"
    );
    // Just inside the stroke, as given, it loads (and the paper form runs on it).
    let text = text.replace(
        "precharge_pressure_mpa = 0.45",
        &format!("precharge_pressure_mpa = {:.2}", least_mpa + 0.01),
    );
    SuspensionParams::from_toml_str("firm.toml", &text).unwrap();
}

#[test]
fn an_unreadable_file_names_its_path() {
    let err = SuspensionParams::load("no/such/suspension.toml".as_ref()).unwrap_err();
    assert!(matches!(err, ConfigError::Read { .. }));
    assert!(err.to_string().contains("no/such/suspension.toml"), "{err}");
}

#[test]
fn the_shipped_files_are_tables_2_and_5() {
    let o = load("original");
    let n = load("optimized");
    assert_eq!(
        (
            o.strut.piston_diameter_mm,
            o.strut.rod_diameter_mm,
            o.orifices.thick_diameter_mm
        ),
        (63.0, 35.0, 4.0)
    );
    assert_eq!(
        (o.orifices.slender_diameter_mm, o.gas.charge_volume_l),
        (4.0, 2.5)
    );
    assert_eq!(
        (
            n.strut.piston_diameter_mm,
            n.strut.rod_diameter_mm,
            n.orifices.thick_diameter_mm
        ),
        (80.0, 40.0, 6.0)
    );
    assert_eq!(
        (n.orifices.slender_diameter_mm, n.gas.charge_volume_l),
        (4.5, 3.0)
    );
    for p in [&o, &n] {
        assert_eq!(p.gas.precharge_pressure_mpa, 12.0);
        assert_eq!(
            (p.masses.sprung_mass_kg, p.masses.unsprung_mass_kg),
            (2400.0, 470.0)
        );
        assert_eq!(p.tire.stiffness_n_per_m, 650e3);
    }
    // The annulus reading puts the paper's static force P0 (A2 - A1) at 1.10 and 1.92 times the
    // sprung weight.
    let ratio = |p: &SuspensionParams| {
        p.gas.precharge_pressure_mpa * 1e6 * p.areas().gas_m2() / p.sprung_weight_n()
    };
    assert!((ratio(&o) - 1.10).abs() < 0.005, "{}", ratio(&o));
    assert!((ratio(&n) - 1.92).abs() < 0.005, "{}", ratio(&n));
}
