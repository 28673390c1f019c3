//! The physical form's static equilibrium: the gas carries the sprung weight, the model stays put
//! there, returns there after a disturbance, and refuses an equilibrium the accumulator cannot hold.

mod model_support;

use model_support::load;
use sim_rig::model::params::PrechargeMode;
use sim_rig::model::{
    EquilibriumError, Form, ModelError, QuarterCar, QuarterCarState, Strut, static_equilibrium,
};

/// Root of a monotonic function on [lo, hi] by bisection: an independent check of the closed form.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn derived_precharge_carries_the_sprung_weight_at_the_chosen_compression() {
    for name in ["original", "optimized"] {
        let p = load(name);
        let eq = static_equilibrium(&p).unwrap();
        let strut = Strut::from_params(&p).with_precharge(eq.precharge_pa);
        let weight_n = p.masses.sprung_mass_kg * p.model.gravity_mps2;
        let x_m = bisect(|x| strut.elastic_force_n(x) - weight_n, -0.2, 0.9);
        assert!(
            (x_m - p.gas.static_compression_mm * 1e-3).abs() < 1e-9,
            "{name}: gas force balances the weight at {x_m} m"
        );
        assert!((eq.compression_m - x_m).abs() < 1e-9);
        assert!((strut.elastic_force_n(eq.compression_m) - weight_n).abs() < 1e-6 * weight_n);
        let tire_n = p.tire.stiffness_n_per_m * eq.tire_compression_m;
        let total_n = (p.masses.sprung_mass_kg + p.masses.unsprung_mass_kg) * p.model.gravity_mps2;
        assert!((tire_n - total_n).abs() < 1e-6 * total_n);
    }
}

#[test]
fn as_given_precharge_below_the_static_pressure_rests_where_bisection_says() {
    let mut p = load("original");
    p.gas.precharge_mode = PrechargeMode::AsGiven;
    p.gas.precharge_pressure_mpa = 9.0; // below the 10.92 MPa the weight needs
    let eq = static_equilibrium(&p).unwrap();
    let strut = Strut::from_params(&p);
    let weight_n = p.masses.sprung_mass_kg * p.model.gravity_mps2;
    let x_m = bisect(|x| strut.elastic_force_n(x) - weight_n, 0.0, 1.0);
    assert!(
        (eq.compression_m - x_m).abs() < 1e-9,
        "{} vs {x_m}",
        eq.compression_m
    );
    assert!((eq.precharge_pa - 9e6).abs() < 1e-6);
    // Eq. 11 at rest, from the gas state there.
    assert!(
        (eq.stiffness_n_per_m - strut.stiffness_n_per_m(x_m)).abs() < 1e-6 * eq.stiffness_n_per_m
    );
}

#[test]
fn the_papers_precharge_is_refused_with_the_extension_it_implies() {
    // Closed form: V_s = V0 (P0 / p_s)^(1/r); extension (V_s - V0) / (A2 - A1).
    for (name, expected_mm) in [("original", 81.0), ("optimized", 473.0)] {
        let mut p = load(name);
        p.gas.precharge_mode = PrechargeMode::AsGiven;
        let err = static_equilibrium(&p).unwrap_err();
        let EquilibriumError::AccumulatorEmptyAtRest {
            extension_mm,
            gas_volume_l,
            charge_volume_l,
            ..
        } = err.clone();
        assert!(
            (extension_mm - expected_mm).abs() < 1.0,
            "{name}: {extension_mm} mm"
        );
        assert!(gas_volume_l > charge_volume_l);
        let message = err.to_string();
        assert!(
            message.contains(name) && message.contains("precharge_mode"),
            "{message}"
        );
        // The quarter car refuses to build on it, with the same reason.
        let built = QuarterCar::new(&p, Form::Physical, 1e-3);
        assert!(matches!(built, Err(ModelError::Equilibrium(_))));
        // The paper form has no gravity and no such problem.
        assert!(QuarterCar::new(&p, Form::Paper, 1e-3).is_ok());
    }
}

#[test]
fn the_physical_form_stays_at_rest_and_returns_to_rest() {
    for name in ["original", "optimized"] {
        let p = load(name);
        let mut car = QuarterCar::new(&p, Form::Physical, 1e-3).unwrap();
        let s = car.sensors();
        assert!(s.body_acceleration_mps2.abs() < 1e-9, "{name}: {s:?}");
        for k in 1..=5000 {
            car.step(1e-3, 0.0, 0.0).unwrap();
            if k % 1000 == 0 {
                let st = car.state();
                assert!(
                    st.sprung_displacement_m.abs() < 1e-12,
                    "{name}: drifted {st:?}"
                );
                assert!(
                    st.unsprung_displacement_m.abs() < 1e-12,
                    "{name}: drifted {st:?}"
                );
            }
        }
        // Disturbed by 20 mm, it comes back to the same equilibrium.
        car.set_state(QuarterCarState {
            sprung_displacement_m: 0.02,
            ..Default::default()
        })
        .unwrap();
        for _ in 0..60_000 {
            car.step(1e-3, 0.0, 0.0).unwrap();
        }
        let st = car.state();
        assert!(
            st.sprung_displacement_m.abs() < 1e-4 && st.unsprung_displacement_m.abs() < 1e-4,
            "{name}: after 60 s {st:?}"
        );
        assert!(car.energy_j() < 1e-3, "{name}: energy {}", car.energy_j());
    }
}
