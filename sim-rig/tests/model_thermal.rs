//! The thermal model (`[thermal]` in a suspension file, `sim_rig::model::thermal`): off, it is
//! the isothermal model bit for bit; on, the oil's heat is the damper's work, it cools to the
//! ambient with its closed-form time constant, the damping follows the viscosity law, the gas
//! law moves the strut's rest exactly as its closed form says, and with no heat and no gas heat
//! exchange it is the isothermal model again.

mod model_support;

use model_support::{Road, load, settings_10s as settings, suspension_path};
use sim_rig::model::params::Thermal;
use sim_rig::model::thermal::ZERO_CELSIUS_K;
use sim_rig::model::{ActuatorInput, Form, QuarterCar, SuspensionParams, Temperatures, simulate};

/// A shipped file with its thermal model switched on.
fn thermal_on(name: &str) -> SuspensionParams {
    let mut p = load(name);
    p.thermal
        .as_mut()
        .expect("shipped files have [thermal]")
        .enabled = true;
    p
}

fn thermal(p: &mut SuspensionParams) -> &mut Thermal {
    p.thermal.as_mut().unwrap()
}

fn still(w_m: f64) -> impl Fn(f64) -> ActuatorInput {
    move |_| ActuatorInput {
        w_m,
        w_dot_mps: 0.0,
    }
}

#[test]
fn off_or_absent_is_the_isothermal_model_bit_for_bit() {
    let road = Road::class_d(3.0, 10.0, 1);
    for name in ["original", "optimized"] {
        for form in [Form::Paper, Form::Physical] {
            let present_off = load(name);
            assert!(!present_off.thermal.as_ref().unwrap().enabled);
            let mut absent = present_off.clone();
            absent.thermal = None;
            let a = simulate(&absent, &road, &settings(form)).unwrap();
            let b = simulate(&present_off, &road, &settings(form)).unwrap();
            // Bit for bit, every column (PartialEq on f64 vectors).
            assert_eq!(a.trace, b.trace, "{name} {form:?}");
            // And on: a different run (the check has teeth).
            let on = simulate(&thermal_on(name), &road, &settings(form)).unwrap();
            assert_ne!(
                a.trace.body_acceleration_mps2,
                on.trace.body_acceleration_mps2
            );
        }
    }
}

/// Steps a car through the road at `rate_hz`, returning (damper work by the trapezoid rule,
/// heat lost to the ambient by the trapezoid rule, oil temperature at the start and end).
fn heat_run(p: &SuspensionParams, form: Form, rate_hz: f64) -> (f64, f64, f64, f64) {
    let road = Road::class_d(3.0, 10.0, 3);
    // Substeps of 0.25 ms at both sampling rates, so that only the quadrature differs.
    let mut car = QuarterCar::new(p, form, 0.25e-3).unwrap();
    let input = |t: f64| ActuatorInput {
        w_m: rig_core::excitation::Signal::displacement_m(&road, t),
        w_dot_mps: rig_core::excitation::Signal::velocity_mps(&road, t),
    };
    car.reset_at_rest(0.0, input(0.0)).unwrap();
    let model = car.thermal_model().unwrap().clone();
    let power = |car: &QuarterCar| {
        let s = car.strut();
        s.damping_force_n * s.compression_rate_mps
    };
    let loss = |car: &QuarterCar| {
        model.conductance_w_per_k() * (car.temperatures().unwrap().oil_k - model.ambient_k())
    };
    let t0 = car.temperatures().unwrap().oil_k;
    let (mut work, mut lost) = (0.0, 0.0);
    let (mut p_prev, mut l_prev) = (power(&car), loss(&car));
    let n = (10.0 * rate_hz) as usize;
    for k in 1..=n {
        car.advance_to(k as f64 / rate_hz, input).unwrap();
        let (p_now, l_now) = (power(&car), loss(&car));
        assert!(p_now >= 0.0, "the damper only dissipates");
        work += 0.5 * (p_prev + p_now) / rate_hz;
        lost += 0.5 * (l_prev + l_now) / rate_hz;
        (p_prev, l_prev) = (p_now, l_now);
    }
    (work, lost, t0, car.temperatures().unwrap().oil_k)
}

#[test]
fn the_oils_heat_is_the_dampers_work() {
    for form in [Form::Paper, Form::Physical] {
        let p = thermal_on("original");
        let c = p.thermal.as_ref().unwrap().heat_capacity_j_per_k(&p.oil);
        // The quadrature's own error, from the same run sampled four times finer.
        let (work, lost, t0, t1) = heat_run(&p, form, 1000.0);
        let (work_fine, lost_fine, _, t1_fine) = heat_run(&p, form, 4000.0);
        assert!(
            (t1 - t1_fine).abs() < 1e-9,
            "sampling does not change the integration"
        );
        let heat = c * (t1 - t0) + lost;
        let heat_fine = c * (t1 - t0) + lost_fine;
        let error = (heat - work).abs() / work;
        let error_fine = (heat_fine - work_fine).abs() / work_fine;
        println!(
            "{form:?}: damper work {work:.3} J (4x finer sampling {work_fine:.3} J), oil +{:.4} K, \
             heat C dT + lost {heat:.3} J; relative difference {error:.2e} (finer {error_fine:.2e})",
            t1 - t0
        );
        assert!(work > 50.0, "{form:?}: a class D run does work: {work} J");
        // The trapezoid rule's error falls by 16 at 4x the rate (second order): what is left
        // at the finer rate is the integration's.
        assert!(error < 1e-6, "{form:?}: {error:e}");
        assert!(error_fine < 1e-7, "{form:?}: {error_fine:e}");
    }
}

/// A strut whose oil cools in seconds (large h, no steel), for closed-form checks.
fn fast(form_name: &str, initial_c: f64, ambient_c: f64) -> SuspensionParams {
    let mut p = thermal_on(form_name);
    let t = thermal(&mut p);
    t.initial_temperature_c = initial_c;
    t.ambient_temperature_c = ambient_c;
    t.wall_heat_capacity_j_per_k = 0.0;
    t.heat_transfer_coefficient_w_per_m2_k = 1000.0;
    p
}

#[test]
fn the_oil_cools_with_its_closed_form_time_constant() {
    let mut p = fast("original", 60.0, 20.0);
    // No expansion: the gas's volume is then still too, and its lag has a closed form.
    thermal(&mut p).oil_expansion_per_k = 0.0;
    let tau_s = p.thermal.as_ref().unwrap().cooling_time_constant_s(&p.oil);
    let tau_g = thermal(&mut p).gas_time_constant_s;
    assert!((tau_s - 12.586).abs() < 1e-3, "{tau_s}");
    // The paper form rests at x = 0 whatever the gas does (its spring is k_s(x) x): nothing
    // moves, no damper power, and the oil's balance is the linear one exactly.
    let mut car = QuarterCar::new(&p, Form::Paper, 1e-3).unwrap();
    let (d, amb) = (40.0, 20.0 + ZERO_CELSIUS_K);
    let mut worst = (0.0_f64, 0.0_f64);
    for k in 1..=40 {
        let t = k as f64;
        car.advance_to(t, still(0.0)).unwrap();
        let temps = car.temperatures().unwrap();
        let oil = amb + d * (-t / tau_s).exp();
        // Two first-order lags in cascade, both starting at 60 C.
        let gas =
            amb + d * (tau_s * (-t / tau_s).exp() - tau_g * (-t / tau_g).exp()) / (tau_s - tau_g);
        worst.0 = worst.0.max((temps.oil_k - oil).abs());
        worst.1 = worst.1.max((temps.gas_k - gas).abs());
    }
    println!(
        "paper form: worst |T_oil - closed form| {:.1e} K, |T_g - closed form| {:.1e} K",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-9 && worst.1 < 1e-9, "{worst:?}");

    // The physical form sinks as its gas cools, a slow motion whose damper power is tiny.
    let p = fast("original", 60.0, 20.0);
    let tau_s = p.thermal.as_ref().unwrap().cooling_time_constant_s(&p.oil);
    let mut car = QuarterCar::new(&p, Form::Physical, 1e-3).unwrap();
    let mut worst = 0.0_f64;
    for k in 1..=40 {
        let t = k as f64;
        car.advance_to(t, still(0.0)).unwrap();
        let oil = amb + d * (-t / tau_s).exp();
        worst = worst.max((car.temperatures().unwrap().oil_k - oil).abs());
    }
    println!("physical form: worst |T_oil - closed form| {worst:.1e} K");
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn standing_off_the_clock_cools_by_the_same_law_as_a_run_at_rest() {
    // A campaign's bench between sessions (`QuarterCar::stand`): the paper form at rest, where
    // the closed form above is exact, against the cascade of two lags.
    let mut p = fast("original", 60.0, 20.0);
    thermal(&mut p).oil_expansion_per_k = 0.0;
    let tau_s = p.thermal.as_ref().unwrap().cooling_time_constant_s(&p.oil);
    let tau_g = thermal(&mut p).gas_time_constant_s;
    let (d, amb) = (40.0, 20.0 + ZERO_CELSIUS_K);
    for t in [0.5, 7.0, 30.0] {
        let mut car = QuarterCar::new(&p, Form::Paper, 1e-3).unwrap();
        let before = car.state();
        car.stand(t).unwrap();
        let temps = car.temperatures().unwrap();
        let oil = amb + d * (-t / tau_s).exp();
        let gas =
            amb + d * (tau_s * (-t / tau_s).exp() - tau_g * (-t / tau_g).exp()) / (tau_s - tau_g);
        // RK4 in steps of a tenth of the gas's 10 s: within a hundredth of the sensor's 0.01 C.
        assert!(
            (temps.oil_k - oil).abs() < 1e-4,
            "{t} s: {temps:?} vs {oil}"
        );
        assert!(
            (temps.gas_k - gas).abs() < 1e-4,
            "{t} s: {temps:?} vs {gas}"
        );
        // Off the clock: the time and the masses are as they were.
        assert_eq!(car.t_s(), 0.0);
        assert_eq!(car.state(), before);
    }
    // The shipped strut (an hour's time constant) after a minute, to the exponential.
    let p = thermal_on("original");
    let mut car = QuarterCar::new(&p, Form::Physical, 1e-3).unwrap();
    let hot = Temperatures {
        oil_k: 45.0 + ZERO_CELSIUS_K,
        gas_k: 45.0 + ZERO_CELSIUS_K,
    };
    car.set_temperatures(hot).unwrap();
    car.stand(60.0).unwrap();
    let tau_s = p.thermal.as_ref().unwrap().cooling_time_constant_s(&p.oil);
    let expected_c = 20.0 + 25.0 * (-60.0 / tau_s).exp();
    let oil_c = car.temperatures().unwrap().oil_c();
    assert!((oil_c - expected_c).abs() < 1e-3, "{oil_c} vs {expected_c}");
    // Without the thermal model standing does nothing, and has nothing to report.
    let mut iso = QuarterCar::new(&load("original"), Form::Physical, 1e-3).unwrap();
    iso.stand(600.0).unwrap();
    assert_eq!(iso.temperatures(), None);
}

#[test]
fn the_damping_follows_the_viscosity_law() {
    // At rest Eq. 12 is its laminar term alone, proportional to the viscosity.
    let p = thermal_on("original");
    let mut car = QuarterCar::new(&p, Form::Physical, 1e-3).unwrap();
    let at = |car: &mut QuarterCar, oil_c: f64| {
        let k = oil_c + ZERO_CELSIUS_K;
        car.set_temperatures(Temperatures {
            oil_k: k,
            gas_k: car.temperatures().unwrap().gas_k,
        })
        .unwrap();
        car.strut().damping_coefficient_n_s_per_m
    };
    let c40 = at(&mut car, 40.0);
    let c100 = at(&mut car, 100.0);
    // The isothermal model's laminar coefficient at the [oil] values (40 C).
    let mut off = p.clone();
    off.thermal = None;
    let c_file = QuarterCar::new(&off, Form::Physical, 1e-3)
        .unwrap()
        .strut()
        .damping_coefficient_n_s_per_m;
    assert!((c40 - c_file).abs() < 1e-12 * c_file, "{c40} vs {c_file}");
    // 6.8 mm^2/s at 100 C, at the density thermal expansion gives there.
    let rho_100 = 870.0 / (1.0 + 7.0e-4 * 60.0);
    let expected = c_file * (6.8e-6 * rho_100) / 0.040;
    assert!(
        (c100 - expected).abs() < 1e-9 * expected,
        "{c100} vs {expected}"
    );
}

#[test]
fn a_warm_strut_rests_where_the_gas_law_puts_it() {
    // Warmed from 20 C to a 60 C ambient: at rest the gas is at the oil's temperature and at
    // the static pressure, so its volume is V_rest T / T_0; the oil's expansion takes
    // V_oil beta (T - T_0) more of the accumulator. The body rises by their sum over A2 - A1.
    let p = fast("original", 20.0, 60.0);
    let mut car = QuarterCar::new(&p, Form::Physical, 1e-3).unwrap();
    let cold = car.strut();
    let eq = *car.equilibrium().unwrap();
    car.advance_to(400.0, still(0.0)).unwrap();
    let hot = car.strut();
    let temps = car.temperatures().unwrap();
    let (t0, t1) = (20.0 + ZERO_CELSIUS_K, 60.0 + ZERO_CELSIUS_K);
    assert!(
        (temps.oil_k - t1).abs() < 1e-9 && (temps.gas_k - t1).abs() < 1e-9,
        "{temps:?}"
    );
    let a_m2 = p.areas().gas_m2();
    let t = p.thermal.as_ref().unwrap();
    let gas_growth = eq.gas_volume_m3 * (t1 / t0 - 1.0);
    let oil_growth = t.oil_volume_l * 1e-3 * t.oil_expansion_per_k * (t1 - t0);
    let rise_m = (gas_growth + oil_growth) / a_m2;
    let s = car.sensors();
    println!(
        "rest at 60 C: body {:.3} mm higher (closed form {:.3} mm), gas {:.4} L (closed form {:.4} L), \
         stiffness {:.0} -> {:.0} N/m",
        s.sprung_displacement_m * 1e3,
        rise_m * 1e3,
        hot.gas_volume_m3 * 1e3,
        eq.gas_volume_m3 * t1 / t0 * 1e3,
        cold.stiffness_n_per_m,
        hot.stiffness_n_per_m
    );
    assert!(
        (s.sprung_displacement_m - rise_m).abs() < 1e-6,
        "{} vs {rise_m}",
        s.sprung_displacement_m
    );
    assert!(
        s.tire_deflection_m.abs() < 1e-9,
        "the tire carries the same load"
    );
    assert!((hot.gas_pressure_pa - eq.static_pressure_pa).abs() < 1e-6 * eq.static_pressure_pa);
    // At the same pressure and a larger volume the gas spring is softer: k = r p A^2 / V.
    let k_expected = cold.stiffness_n_per_m * t0 / t1;
    assert!((hot.stiffness_n_per_m - k_expected).abs() < 1e-6 * k_expected);

    // The paper form has no weight to carry: it rests at x = 0, and heat stiffens it there.
    let p = fast("original", 20.0, 60.0);
    let mut car = QuarterCar::new(&p, Form::Paper, 1e-3).unwrap();
    let cold = car.strut();
    car.advance_to(400.0, still(0.0)).unwrap();
    let hot = car.strut();
    let v_hot = cold.gas_volume_m3 - t.oil_volume_l * 1e-3 * t.oil_expansion_per_k * (t1 - t0);
    let k_expected = cold.stiffness_n_per_m * (t1 / t0) * (cold.gas_volume_m3 / v_hot).powi(2);
    assert!(car.sensors().sprung_displacement_m.abs() < 1e-12);
    assert!((hot.stiffness_n_per_m - k_expected).abs() < 1e-6 * k_expected);
}

#[test]
fn without_heat_the_thermal_model_is_the_isothermal_one() {
    // At 40 C (the [oil] values), no expansion, a gas that never exchanges heat and an oil
    // that barely warms: the ideal gas with its adiabatic energy balance is the polytropic law.
    let road = Road::class_d(3.0, 10.0, 2);
    for form in [Form::Paper, Form::Physical] {
        let mut p = thermal_on("original");
        let t = thermal(&mut p);
        t.initial_temperature_c = 40.0;
        t.ambient_temperature_c = 40.0;
        t.oil_expansion_per_k = 0.0;
        t.gas_time_constant_s = 86_400.0;
        t.wall_heat_capacity_j_per_k = 1.0e6;
        let on = simulate(&p, &road, &settings(form)).unwrap();
        p.thermal = None;
        let off = simulate(&p, &road, &settings(form)).unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        let (a, b) = (on.metrics, off.metrics);
        let worst = rel(a.body_acceleration_mps2.rms, b.body_acceleration_mps2.rms)
            .max(rel(
                a.suspension_deflection_m.rms,
                b.suspension_deflection_m.rms,
            ))
            .max(rel(a.tire_deflection_m.rms, b.tire_deflection_m.rms));
        println!("{form:?}: largest relative RMS difference to the isothermal model {worst:.1e}");
        assert!(worst < 1e-4, "{form:?}: {worst:e}");
    }
}

#[test]
fn bad_thermal_values_are_refused_with_file_line_and_field() {
    let path = suspension_path("original");
    let text = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            "gas_time_constant_s = 10.0",
            "gas_time_constant_s = 0.0",
            "thermal.gas_time_constant_s: 0 s: must be 0.01 to 86400 s",
        ),
        (
            "oil_viscosity_100c_mm2_s = 6.8",
            "oil_viscosity_100c_mm2_s = 50.0",
            "thermal.oil_viscosity_100c_mm2_s: 50 mm^2/s must be below the oil's 40 C viscosity, 45.98 mm^2/s",
        ),
        (
            "ambient_temperature_c = 20.0",
            "ambient_temperature_c = 200.0",
            "thermal.ambient_temperature_c: 200 C: must be -40 to 60 C",
        ),
        (
            "surface_area_m2 = 0.31",
            "surface_area_m2 = 0.0",
            "thermal.surface_area_m2: 0 m^2: must be above 0 m^2, at most 10 m^2",
        ),
        (
            "heat_transfer_coefficient_w_per_m2_k = 10.0",
            "heat_transfer_coefficient_w_per_m2_k = 1000.0\noil_volume_l_unused = 1",
            "unknown field `oil_volume_l_unused`",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(text.contains(from), "{from}");
        let bad = text.replace(from, to);
        let line = bad
            .lines()
            .position(|l| l.starts_with(to.lines().last().unwrap()))
            .unwrap()
            + 1;
        let err = SuspensionParams::from_toml_str("original.toml", &bad)
            .unwrap_err()
            .to_string();
        assert!(err.contains(expected), "{err}");
        assert!(
            err.starts_with(&format!("original.toml:{line}:")),
            "{err} (line {line})"
        );
    }
    // A cooling time constant below ten substeps: the message gives the capacity and h A.
    let bad = text
        .replace("oil_volume_l = 2.3", "oil_volume_l = 0.001")
        .replace(
            "wall_heat_capacity_j_per_k = 8460.0",
            "wall_heat_capacity_j_per_k = 0.0",
        )
        .replace(
            "heat_transfer_coefficient_w_per_m2_k = 10.0",
            "heat_transfer_coefficient_w_per_m2_k = 1000.0",
        );
    let err = SuspensionParams::from_toml_str("original.toml", &bad)
        .unwrap_err()
        .to_string();
    assert!(err.ends_with("s: must be at least 0.01 s"), "{err}");
    assert!(
        err.contains("thermal.heat_transfer_coefficient_w_per_m2_k: with 1.7 J/K of heat capacity and h A = 310.000 W/K the oil's cooling time constant is 0.00547258064516129"),
        "{err}"
    );
}
