//! The single-factor trends of the paper's Fig. 7: how the elastic force (Eq. 7) and the damping
//! force (Eq. 10) change with P0, V0, d2, d1, d_z and d_j under a 0.05 m, 3 Hz sine. First on the
//! strut stroked kinematically (x = 0.05 sin(6 pi t), as a damper test machine would), where the
//! rough size of each trend has a closed-form scaling to check against; then in the quarter car
//! driven by the same sine at the actuator, for the directions.

mod model_support;

use std::f64::consts::PI;

use model_support::{Sine, load};
use sim_rig::model::params::AreaReading;
use sim_rig::model::{Form, RunSettings, Strut, SuspensionParams, simulate};

const AMPLITUDE_M: f64 = 0.05;
const FREQUENCY_HZ: f64 = 3.0;

/// Elastic force at full compression, elastic swing over the stroke, and the damping force in
/// compression and rebound at the sine's peak velocity.
#[derive(Debug, Clone, Copy)]
struct Characteristics {
    elastic_at_bump_n: f64,
    elastic_swing_n: f64,
    damping_bump_n: f64,
    damping_rebound_n: f64,
}

fn characteristics(p: &SuspensionParams) -> Characteristics {
    let s = Strut::from_params(p);
    let v = AMPLITUDE_M * 2.0 * PI * FREQUENCY_HZ;
    Characteristics {
        elastic_at_bump_n: s.elastic_force_n(AMPLITUDE_M),
        elastic_swing_n: s.elastic_force_n(AMPLITUDE_M) - s.elastic_force_n(-AMPLITUDE_M),
        damping_bump_n: s.damping_force_n(v),
        damping_rebound_n: -s.damping_force_n(-v),
    }
}

/// Factor by which each characteristic changes when `change` is applied to the original.
fn ratios(reading: AreaReading, change: impl Fn(&mut SuspensionParams)) -> [f64; 4] {
    let mut base = load("original");
    base.model.area_reading = reading;
    let mut changed = base.clone();
    change(&mut changed);
    let (a, b) = (characteristics(&base), characteristics(&changed));
    [
        b.elastic_at_bump_n / a.elastic_at_bump_n,
        b.elastic_swing_n / a.elastic_swing_n,
        b.damping_bump_n / a.damping_bump_n,
        b.damping_rebound_n / a.damping_rebound_n,
    ]
}

fn close(actual: f64, expected: f64, tol: f64) -> bool {
    (actual - expected).abs() <= tol * expected.abs()
}

#[test]
fn strut_trends_have_the_directions_and_sizes_of_the_printed_equations() {
    let up = 1.2;
    let annulus = AreaReading::Annulus;

    // P0: Eq. 7 is proportional to P0; Eq. 10 does not contain it.
    let r = ratios(annulus, |p| p.gas.precharge_pressure_mpa *= up);
    println!("P0 x1.2: {r:?}");
    assert!(close(r[0], up, 1e-12) && close(r[1], up, 1e-12));
    assert!(close(r[2], 1.0, 1e-12) && close(r[3], 1.0, 1e-12));

    // V0: a larger gas volume gives a flatter spring (the swing shrinks about as 1/V0 for a small
    // stroke) and the same force at rest; no effect on damping.
    let r = ratios(annulus, |p| p.gas.charge_volume_l *= up);
    println!("V0 x1.2: {r:?}");
    assert!(r[0] < 1.0 && close(r[1], 1.0 / up, 0.03));
    assert!(close(r[2], 1.0, 1e-12));

    // d1 (annulus reading): the annulus shrinks, the force level with it and the swing with its
    // square; on damping only the small laminar term sees A1, so the curves nearly coincide
    // (Fig. 7b: "the curve of the piston rod diameter is also coincident").
    let area = |d2: f64, d1: f64| d2 * d2 - d1 * d1;
    let a_ratio = area(63.0, 35.0 * up) / area(63.0, 35.0);
    let r = ratios(annulus, |p| p.strut.rod_diameter_mm *= up);
    println!("d1 x1.2: {r:?} (annulus ratio {a_ratio:.4})");
    assert!(close(r[0], a_ratio, 0.03) && close(r[1], a_ratio * a_ratio, 0.05));
    assert!(close(r[2], 1.0, 0.01) && close(r[3], 1.0, 0.01));

    // d2: Eq. 10's quadratic term grows as A2^3 = d2^6; the elastic force with the annulus (and a
    // few percent more at full bump, where the larger area has compressed the gas further).
    let a_ratio = area(63.0 * up, 35.0) / area(63.0, 35.0);
    let r = ratios(annulus, |p| p.strut.piston_diameter_mm *= up);
    println!(
        "d2 x1.2: {r:?} (annulus ratio {a_ratio:.4}, d2^6 {:.4})",
        up.powi(6)
    );
    assert!(close(r[0], a_ratio, 0.05));
    assert!(close(r[2], up.powi(6), 0.03) && close(r[3], up.powi(6), 0.03));

    // d_z: the thick orifice's area enters squared in the denominator: d_z^-4; no elastic effect.
    let r = ratios(annulus, |p| p.orifices.thick_diameter_mm *= up);
    println!("d_z x1.2: {r:?} (d_z^-4 {:.4})", up.powi(-4));
    assert!(close(r[0], 1.0, 1e-12));
    assert!(close(r[2], up.powi(-4), 0.03) && close(r[3], up.powi(-4), 0.03));

    // d_j: only the laminar term (d_j^-4) and the negligible conductance: a small decrease.
    let r = ratios(annulus, |p| p.orifices.slender_diameter_mm *= up);
    println!("d_j x1.2: {r:?}");
    assert!(close(r[0], 1.0, 1e-12));
    assert!(r[2] < 1.0 && r[3] < 1.0 && close(r[2], 1.0, 0.01));

    // Fig. 7a: "the change curve of the hydraulic cylinder inner diameter is coincident". Under
    // the annulus reading it is not (above); under the rod reading, A2 - A1 = pi d1^2 / 4 and d2
    // drops out of Eq. 7 exactly: the figure was evidently drawn with the rod reading.
    let r = ratios(AreaReading::Rod, |p| p.strut.piston_diameter_mm *= up);
    println!("d2 x1.2, rod reading: {r:?}");
    assert!(close(r[0], 1.0, 1e-12) && close(r[1], 1.0, 1e-12));
}

/// Peak spring and damping force of the strut in the quarter car under the sine, paper form,
/// after the start-up transient.
fn quarter_car_peaks(p: &SuspensionParams) -> (f64, f64) {
    let sine = Sine {
        amplitude_m: AMPLITUDE_M,
        frequency_hz: FREQUENCY_HZ,
        duration_s: 6.0,
    };
    let settings = RunSettings::at_daq_rate(Form::Paper, 6.0);
    let run = simulate(p, &sine, &settings).unwrap();
    let settled = 3000; // the last 3 s
    let peak = |x: &[f64]| x[settled..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    (
        peak(&run.trace.spring_force_n),
        peak(&run.trace.damping_force_n),
    )
}

/// A single-factor change to a parameter set.
type Change = fn(&mut SuspensionParams);

#[test]
fn quarter_car_trends_have_the_same_directions() {
    let base = load("original");
    let (spring0, damping0) = quarter_car_peaks(&base);
    println!("original: spring {spring0:.0} N, damping {damping0:.0} N");
    let cases: [(&str, Change, f64, f64); 4] = [
        // (factor, change, sign of the spring-force change, sign of the damping-force change)
        ("V0 x1.2", |p| p.gas.charge_volume_l *= 1.2, -1.0, 0.0),
        ("d2 x1.2", |p| p.strut.piston_diameter_mm *= 1.2, 0.0, 1.0),
        (
            "d_z x1.2",
            |p| p.orifices.thick_diameter_mm *= 1.2,
            0.0,
            -1.0,
        ),
        ("P0 x1.2", |p| p.gas.precharge_pressure_mpa *= 1.2, 1.0, 0.0),
    ];
    for (what, change, spring_sign, damping_sign) in cases {
        let mut p = base.clone();
        change(&mut p);
        let (spring, damping) = quarter_car_peaks(&p);
        let (ds, dd) = (spring / spring0 - 1.0, damping / damping0 - 1.0);
        println!("{what}: spring {ds:+.3}, damping {dd:+.3}");
        if spring_sign != 0.0 {
            assert!(
                ds * spring_sign > 0.02,
                "{what}: spring force changed by {ds:+.3}"
            );
        }
        if damping_sign != 0.0 {
            assert!(
                dd * damping_sign > 0.02,
                "{what}: damping force changed by {dd:+.3}"
            );
        }
    }
}
