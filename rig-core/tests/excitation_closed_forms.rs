//! Step, sine, sweep and fades against their closed forms: values, derivatives, and fades
//! continuous in position and velocity.

use rig_core::excitation::*;
use std::f64::consts::PI;
use std::path::PathBuf;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Central differences of displacement and velocity agree with the analytic derivatives at
/// `times` (chosen away from acceleration jumps).
fn assert_derivatives_consistent(s: &dyn Signal, times: impl Iterator<Item = f64>, what: &str) {
    let h = 1e-5;
    for t in times {
        let dx = (s.displacement_m(t + h) - s.displacement_m(t - h)) / (2.0 * h);
        let dv = (s.velocity_mps(t + h) - s.velocity_mps(t - h)) / (2.0 * h);
        let (v, a) = (s.velocity_mps(t), s.acceleration_mps2(t));
        assert!(
            close(dx, v, 1e-6 * (1.0 + v.abs())),
            "{what}: v {v} vs dx/dt {dx} at {t}"
        );
        assert!(
            close(dv, a, 1e-4 * (1.0 + a.abs())),
            "{what}: a {a} vs dv/dt {dv} at {t}"
        );
    }
}

#[test]
fn step_matches_the_raised_cosine_closed_form() {
    // The paper's step with the defaults: 0.05 m at 1 s, 0.05 s rise, 10 s.
    let s = StepSpec::new(0.05).signal();
    assert_eq!((s.start_s, s.rise_time_s, s.duration_s), (1.0, 0.05, 10.0));
    let (h, t_r) = (0.05, 0.05);
    assert_eq!(s.displacement_m(0.0), 0.0);
    assert_eq!(s.displacement_m(0.999), 0.0);
    assert!(close(s.displacement_m(1.025), h / 2.0, 1e-15));
    assert!(close(s.displacement_m(1.05), h, 1e-15));
    assert!(close(
        s.displacement_m(1.0125),
        h * (1.0 - (PI / 4.0).cos()) / 2.0,
        1e-15
    ));
    assert_eq!(s.displacement_m(9.0), h);
    assert_eq!(s.displacement_m(25.0), h);
    // Peak velocity pi h / (2 T) = pi/2 m/s at mid-rise; peak acceleration pi^2 h / (2 T^2)
    // = 10 pi^2 m/s^2 at both ends of the rise.
    assert!(close(s.velocity_mps(1.025), PI * h / (2.0 * t_r), 1e-12));
    assert!(close(
        s.acceleration_mps2(1.0),
        PI * PI * h / (2.0 * t_r * t_r),
        1e-9
    ));
    assert!(close(
        s.acceleration_mps2(1.05 - 1e-12),
        -10.0 * PI * PI,
        1e-9
    ));
    assert!(close(s.acceleration_mps2(1.025), 0.0, 1e-12));
    // At rest before and after, velocity continuous through both ends of the rise.
    for t in [0.5, 1.0, 1.05, 2.0, 12.0] {
        assert!(close(s.velocity_mps(t), 0.0, 1e-12), "v at {t}");
    }
    assert!(s.velocity_mps(1.0 + 1e-9) < 1e-6 && s.velocity_mps(1.05 - 1e-9) < 1e-6);
    assert_eq!(s.acceleration_mps2(0.5), 0.0);
    assert_eq!(s.acceleration_mps2(3.0), 0.0);
    assert_derivatives_consistent(&s, (1..50).map(|i| 1.0 + i as f64 * 0.001), "step");

    // From a hold level, downwards.
    let mut spec = StepSpec::new(-0.02);
    spec.hold_m = 0.1;
    spec.start_s = 2.0;
    spec.rise_time_s = 0.2;
    let s = spec.signal();
    assert_eq!(s.displacement_m(1.0), 0.1);
    assert!(close(s.displacement_m(2.1), 0.09, 1e-15));
    assert!(close(s.displacement_m(5.0), 0.08, 1e-15));
    assert!(close(s.velocity_mps(2.1), -PI * 0.02 / 0.4, 1e-12));
}

#[test]
fn sine_matches_its_closed_form() {
    // The paper's section 2.1.2 excitation: 0.05 m at 3 Hz.
    let s = SineSpec::new(0.05, 3.0).signal();
    let w = 2.0 * PI * 3.0;
    for i in 0..=1000 {
        let t = i as f64 * 0.01;
        assert!(close(s.displacement_m(t), 0.05 * (w * t).sin(), 1e-15));
        assert!(close(s.velocity_mps(t), 0.05 * w * (w * t).cos(), 1e-13));
        assert!(close(
            s.acceleration_mps2(t),
            -0.05 * w * w * (w * t).sin(),
            1e-11
        ));
    }
    // Quarter period: at the crest, at rest, peak deceleration A w^2 = 17.77 m/s^2.
    assert!(close(s.displacement_m(1.0 / 12.0), 0.05, 1e-15));
    assert!(close(s.velocity_mps(1.0 / 12.0), 0.0, 1e-13));
    assert!(close(
        s.acceleration_mps2(1.0 / 12.0),
        -17.765_287_921_960_84,
        1e-9
    ));
    assert!(close(s.velocity_mps(0.0), 0.942_477_796_076_938, 1e-13));
    // Phase in degrees; outside the duration the end value is held at rest.
    let mut spec = SineSpec::new(0.05, 3.0);
    spec.phase_deg = 90.0;
    spec.duration_s = 1.1;
    let s = spec.signal();
    assert!(close(s.displacement_m(0.0), 0.05, 1e-15));
    assert_eq!(s.displacement_m(5.0), s.displacement_m(1.1));
    assert_eq!((s.velocity_mps(5.0), s.acceleration_mps2(-1.0)), (0.0, 0.0));
}

#[test]
fn linear_sweep_matches_its_closed_form() {
    let s = Sweep::new(0.01, 1.0, 11.0, SweepLaw::Linear, 10.0);
    // f(t) = 1 + t Hz, phi(t) = 2 pi (t + t^2 / 2).
    for i in 0..=1000 {
        let t = i as f64 * 0.01;
        let phi = 2.0 * PI * (t + t * t / 2.0);
        let dphi = 2.0 * PI * (1.0 + t);
        assert!(
            close(s.displacement_m(t), 0.01 * phi.sin(), 1e-13),
            "x at {t}"
        );
        assert!(
            close(s.velocity_mps(t), 0.01 * dphi * phi.cos(), 1e-11),
            "v at {t}"
        );
        let a = 0.01 * (2.0 * PI * phi.cos() - dphi * dphi * phi.sin());
        assert!(close(s.acceleration_mps2(t), a, 1e-9), "a at {t}");
    }
    assert!(close(s.frequency_hz(5.0), 6.0, 1e-12));
    assert!(close(s.frequency_hz(10.0), 11.0, 1e-12));
    assert_derivatives_consistent(&s, (1..200).map(|i| i as f64 * 0.0499), "linear sweep");
}

#[test]
fn logarithmic_sweep_matches_its_closed_form() {
    // 1 to 16 Hz over 8 s: one octave every 2 s, f(t) = 2^(t/2).
    let s = Sweep::new(0.01, 1.0, 16.0, SweepLaw::Logarithmic, 8.0);
    for i in 0..=800 {
        let t = i as f64 * 0.01;
        let phi = 2.0 * PI * 8.0 * (2f64.powf(t / 2.0) - 1.0) / 16f64.ln();
        let f = 2f64.powf(t / 2.0);
        assert!(
            close(s.displacement_m(t), 0.01 * phi.sin(), 1e-12),
            "x at {t}"
        );
        assert!(
            close(s.velocity_mps(t), 0.01 * 2.0 * PI * f * phi.cos(), 1e-10),
            "v at {t}"
        );
    }
    for (t, f) in [(0.0, 1.0), (2.0, 2.0), (4.0, 4.0), (8.0, 16.0)] {
        assert!(close(s.frequency_hz(t), f, 1e-12), "f at {t}");
    }
    assert_derivatives_consistent(&s, (1..200).map(|i| i as f64 * 0.0399), "log sweep");
    // Equal start and end frequencies: the closed form's limit, a plain sine.
    let flat = Sweep::new(0.01, 3.0, 3.0, SweepLaw::Logarithmic, 2.0);
    let sine = Sine::new(0.01, 3.0, 0.0, 2.0);
    for i in 0..100 {
        let t = i as f64 * 0.02;
        assert!(close(flat.displacement_m(t), sine.displacement_m(t), 1e-15));
    }
}

#[test]
fn fades_match_the_raised_cosine_and_are_continuous() {
    let mut spec = SineSpec::new(0.05, 3.0);
    spec.fade_in_s = 0.5;
    spec.fade_out_s = 1.0;
    let ctx = BuildContext {
        seed: 0,
        rate_hz: 1000.0,
        base_dir: PathBuf::from("."),
    };
    let s = ExcitationSpec::Sine(spec).build(&ctx).unwrap();
    let x = |t: f64| 0.05 * (6.0 * PI * t).sin();
    // Closed form: w = (1 - cos(pi t / T)) / 2, half way through the fade-in w = 1/2.
    assert!(close(s.displacement_m(0.25), 0.5 * x(0.25), 1e-15));
    assert!(close(
        s.displacement_m(0.1),
        0.5 * (1.0 - (PI * 0.2).cos()) * x(0.1),
        1e-15
    ));
    assert!(close(s.displacement_m(9.5), 0.5 * x(9.5), 1e-15));
    assert!(close(s.displacement_m(5.0), x(5.0), 1e-15));
    // Starts and ends at rest at home.
    for t in [0.0, 10.0] {
        assert!(close(s.displacement_m(t), 0.0, 1e-15), "x at {t}");
        assert!(close(s.velocity_mps(t), 0.0, 1e-15), "v at {t}");
    }
    // Position and velocity continuous across the joints with the unfaded part.
    for joint in [0.5, 9.0] {
        // Across 2 ns: x may change by v * 2 ns (~2e-9 m), v by the finite acceleration jump
        // times 2 ns (~2e-7 m/s); a jump in either would be orders of magnitude larger.
        let e = 1e-9;
        let (a, b) = (joint - e, joint + e);
        let dx = s.displacement_m(b) - s.displacement_m(a) - s.velocity_mps(joint) * 2.0 * e;
        assert!(dx.abs() < 1e-12, "x jumps by {dx:e} m at {joint}");
        let dv = s.velocity_mps(b) - s.velocity_mps(a);
        assert!(dv.abs() < 1e-6, "v jumps by {dv:e} m/s at {joint}");
    }
    let away_from_joints = (1..500)
        .map(|i| i as f64 * 0.0201)
        .filter(|t| (t - 0.5).abs() > 1e-3 && (t - 9.0).abs() > 1e-3);
    assert_derivatives_consistent(&s, away_from_joints, "faded sine");
}

#[test]
fn every_kind_can_be_faded_to_start_and_end_at_rest_at_home() {
    let dir = std::env::temp_dir().join(format!("rigd-fade-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let drive: String = std::iter::once("t_s,displacement_m\n".to_string())
        .chain((0..=400).map(|k| {
            let t = k as f64 * 0.01;
            format!("{t},{}\n", 0.02 + 0.01 * (2.0 * PI * t).sin())
        }))
        .collect();
    std::fs::write(dir.join("drive.csv"), drive).unwrap();
    let specs = [
        r#"kind = "step"
           height_m = 0.05
           hold_m = 0.01
           fade_in_s = 0.5
           fade_out_s = 1.0"#,
        r#"kind = "sine"
           amplitude_m = 0.05
           frequency_hz = 3.0
           fade_in_s = 0.5
           fade_out_s = 0.5"#,
        r#"kind = "sweep"
           amplitude_m = 0.01
           start_frequency_hz = 0.5
           end_frequency_hz = 20.0
           duration_s = 20.0
           fade_in_s = 1.0
           fade_out_s = 1.0"#,
        r#"kind = "road"
           class = "D"
           speed_mps = 3.0
           fade_in_s = 1.0
           fade_out_s = 1.0"#,
        r#"kind = "replay"
           file = "drive.csv"
           fade_in_s = 0.5
           fade_out_s = 0.5"#,
    ];
    let ctx = BuildContext {
        seed: 4,
        rate_hz: 1000.0,
        base_dir: dir.clone(),
    };
    for text in specs {
        let spec: ExcitationSpec = toml::from_str(text).unwrap();
        let s = spec.build(&ctx).unwrap();
        let d = s.duration_s();
        for t in [0.0, d] {
            assert!(
                close(s.displacement_m(t), 0.0, 1e-15),
                "{}: x({t})",
                spec.kind()
            );
            assert!(
                close(s.velocity_mps(t), 0.0, 1e-12),
                "{}: v({t})",
                spec.kind()
            );
        }
        // kinematics() is the three calls at once, inside and outside the excitation.
        for i in -10..=110 {
            let t = d * i as f64 / 100.0 + 0.000_37;
            let k = s.kinematics(t);
            assert_eq!(
                k.displacement_m,
                s.displacement_m(t),
                "{}: x({t})",
                spec.kind()
            );
            assert_eq!(k.velocity_mps, s.velocity_mps(t), "{}: v({t})", spec.kind());
            assert_eq!(
                k.acceleration_mps2,
                s.acceleration_mps2(t),
                "{}: a({t})",
                spec.kind()
            );
        }
        // It does move in between.
        let moved = (0..100).any(|i| s.displacement_m(d * i as f64 / 100.0).abs() > 1e-3);
        assert!(moved, "{}", spec.kind());
        let limits = ActuatorLimits {
            stroke_mm: 600.0,
            home_mm: 300.0,
            max_velocity_mps: 2.0,
            max_acceleration_mps2: 200.0,
        };
        check_feasibility(&s, &limits, 1000.0).unwrap();
    }
    std::fs::remove_dir_all(&dir).ok();
}
