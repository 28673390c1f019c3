//! The actuator feasibility check: what it refuses, with which message, and what it lets through.

use rig_core::config::{Issue, Validate};
use rig_core::excitation::*;

const RATE_HZ: f64 = 1000.0;

/// A 600 mm stroke actuator homed at mid-stroke, generous on velocity and acceleration.
fn mid_stroke() -> ActuatorLimits {
    ActuatorLimits {
        stroke_mm: 600.0,
        home_mm: 300.0,
        max_velocity_mps: 2.0,
        max_acceleration_mps2: 200.0,
    }
}

fn faded_sine(amplitude_m: f64, frequency_hz: f64) -> Faded<Sine> {
    Faded::new(
        Sine::new(amplitude_m, frequency_hz, 0.0, 10.0),
        Fade {
            fade_in_s: 1.0,
            fade_out_s: 1.0,
        },
    )
}

#[test]
fn a_half_metre_step_overtravels_a_600_mm_stroke_homed_at_mid_stroke() {
    let step = StepSpec::new(0.5);
    let mut spec = step.clone();
    spec.rise_time_s = 1.0; // slow enough that only the stroke is at stake
    let err = check_feasibility(&spec.signal(), &mid_stroke(), RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::StrokeExtend);
    assert!((err.required - 0.5).abs() < 1e-12 && (err.allowed - 0.3).abs() < 1e-12);
    // The step first reaches 0.5 m at the end of its rise, at 2.0 s.
    assert!((err.at_t_s - 2.0).abs() < 1e-3, "{}", err.at_t_s);
    assert_eq!(
        err.to_string(),
        "displacement +0.500 m at t = 2.000 s takes the actuator to 800.0 mm, past the extended \
         end of its 600.0 mm stroke by 200.0 mm (home is at 300.0 mm)"
    );
    // Homed 100 mm from the retracted end, the same step fits the stroke exactly.
    let low_home = ActuatorLimits {
        home_mm: 100.0,
        ..mid_stroke()
    };
    check_feasibility(&spec.signal(), &low_home, RATE_HZ).unwrap();
    // Downwards it overtravels the retracted end.
    spec.height_m = -0.5;
    let err = check_feasibility(&spec.signal(), &mid_stroke(), RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::StrokeRetract);
    assert!(
        err.to_string()
            .contains("-200.0 mm, past the retracted end"),
        "{err}"
    );
    assert!(err.to_string().contains("by 200.0 mm"), "{err}");
}

#[test]
fn the_default_step_rise_is_refused_by_a_slow_actuator_with_why() {
    // 0.05 m over 0.05 s peaks at pi/2 m/s at mid-rise (t = 1.025 s).
    let slow = ActuatorLimits {
        max_velocity_mps: 1.0,
        ..mid_stroke()
    };
    let err = check_feasibility(&StepSpec::new(0.05).signal(), &slow, RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::Velocity);
    assert!((err.required - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    assert!((err.at_t_s - 1.025).abs() < 1e-9);
    assert_eq!(
        err.to_string(),
        "velocity 1.57 m/s at t = 1.025 s exceeds the actuator limit 1.00 m/s by 57 %"
    );
    // and its 98.7 m/s^2 (10 pi^2) at the start of the rise by one limited to 50.
    let weak = ActuatorLimits {
        max_acceleration_mps2: 50.0,
        ..mid_stroke()
    };
    let err = check_feasibility(&StepSpec::new(0.05).signal(), &weak, RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::Acceleration);
    assert!((err.required - 98.696).abs() < 0.01, "{}", err.required);
    assert!(
        err.to_string()
            .contains("exceeds the actuator limit 50.0 m/s^2 by 97 %"),
        "{err}"
    );
}

#[test]
fn a_sine_beyond_the_velocity_limit_is_refused() {
    // 0.05 m at 3 Hz: peak velocity 0.05 * 2 pi * 3 = 0.942 m/s.
    let limits = ActuatorLimits {
        max_velocity_mps: 0.5,
        ..mid_stroke()
    };
    let err = check_feasibility(&faded_sine(0.05, 3.0), &limits, RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::Velocity);
    assert!(
        (err.required - 0.942_477_8).abs() < 1e-6,
        "{}",
        err.required
    );
    assert!(
        (1.0..=9.0).contains(&err.at_t_s),
        "peak is in the unfaded part: {}",
        err.at_t_s
    );
    let text = err.to_string();
    assert!(
        text.starts_with("velocity 0.94 m/s at t = ")
            && text.ends_with("exceeds the actuator limit 0.50 m/s by 88 %"),
        "{text}"
    );
    // The same sine is fine for an actuator that can do 1 m/s.
    let env = check_feasibility(&faded_sine(0.05, 3.0), &mid_stroke(), RATE_HZ).unwrap();
    assert!((env.peak_velocity_mps.value.abs() - 0.942_477_8).abs() < 1e-6);
    assert!((env.max_displacement_m.value - 0.05).abs() < 1e-6);
    assert!((env.peak_acceleration_mps2.value.abs() - 17.765_29).abs() < 1e-4);
}

#[test]
fn the_message_reads_as_the_design_asks() {
    let e = FeasibilityError {
        limit: Limit::Velocity,
        required: 1.41,
        allowed: 1.0,
        at_t_s: 2.35,
        limits: mid_stroke(),
        rate_hz: RATE_HZ,
    };
    assert_eq!(
        e.to_string(),
        "velocity 1.41 m/s at t = 2.350 s exceeds the actuator limit 1.00 m/s by 41 %"
    );
    assert!((e.excess() - 0.41).abs() < 1e-12);
}

#[test]
fn a_signal_that_starts_or_ends_moving_is_refused_with_the_fix() {
    // Unfaded, the sine starts at 0.94 m/s: from rest the actuator gains at most
    // 200 m/s^2 * 1 ms = 0.2 m/s in one control period.
    let sine = Sine::new(0.05, 3.0, 0.0, 10.0);
    let err = check_feasibility(&sine, &mid_stroke(), RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::StartAtRest);
    assert!((err.allowed - 0.2).abs() < 1e-12);
    assert!(err.to_string().contains("fade it in (fade_in_s)"), "{err}");
    let faded_in = Faded::new(
        sine,
        Fade {
            fade_in_s: 1.0,
            fade_out_s: 0.0,
        },
    );
    let err = check_feasibility(&faded_in, &mid_stroke(), RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::EndAtRest);
    assert_eq!(err.at_t_s, 10.0);
    assert!(
        err.to_string().contains("fade it out (fade_out_s)"),
        "{err}"
    );
}

#[test]
fn peaks_between_control_ticks_are_seen() {
    // A 2 Hz sine phased to crest every 0.5 s at 125.5 ms past the tick, half way between two
    // 1 kHz control ticks, where it is 2e-5 of its amplitude below the crest. A stroke limit
    // 1e-6 below the crest passes a check at the control ticks alone, not the oversampled one.
    use std::f64::consts::PI;
    let (a, f) = (0.1, 2.0);
    let phase = PI / 2.0 - 2.0 * PI * f * 0.1255;
    let sine = Faded::new(
        Sine::new(a, f, phase, 10.0),
        Fade {
            fade_in_s: 1.0,
            fade_out_s: 1.0,
        },
    );
    let crest_at_ticks = (0..=10_000)
        .map(|k| sine.displacement_m(k as f64 / RATE_HZ))
        .fold(f64::MIN, f64::max);
    let limit_m = a * (1.0 - 1e-6);
    assert!(
        crest_at_ticks < limit_m,
        "the control ticks alone would miss it"
    );
    let limits = ActuatorLimits {
        stroke_mm: 300.0 + 1000.0 * limit_m,
        ..mid_stroke()
    };
    let err = check_feasibility(&sine, &limits, RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::StrokeExtend);
    let crests = (err.at_t_s - 0.1255) * f;
    assert!(
        (crests - crests.round()).abs() < 1e-9,
        "found at {} s",
        err.at_t_s
    );
}

#[test]
fn every_violation_is_listed_and_nan_never_passes() {
    let tight = ActuatorLimits {
        stroke_mm: 60.0,
        home_mm: 30.0,
        max_velocity_mps: 0.1,
        max_acceleration_mps2: 1.0,
    };
    let env = motion_envelope(&Sine::new(0.05, 3.0, 0.0, 10.0), RATE_HZ);
    let limits: Vec<Limit> = env.violations(&tight).iter().map(|e| e.limit).collect();
    assert_eq!(
        limits,
        [
            Limit::StrokeExtend,
            Limit::StrokeRetract,
            Limit::Velocity,
            Limit::Acceleration,
            Limit::StartAtRest,
            Limit::EndAtRest
        ]
    );

    struct Broken;
    impl Signal for Broken {
        fn displacement_m(&self, t_s: f64) -> f64 {
            if t_s > 1.0 { f64::NAN } else { 0.0 }
        }
        fn velocity_mps(&self, _: f64) -> f64 {
            0.0
        }
        fn acceleration_mps2(&self, _: f64) -> f64 {
            0.0
        }
        fn duration_s(&self) -> f64 {
            2.0
        }
    }
    let err = check_feasibility(&Broken, &mid_stroke(), RATE_HZ).unwrap_err();
    assert_eq!(err.limit, Limit::StrokeExtend);
    assert!(err.required.is_nan() && err.at_t_s > 1.0);
}

#[test]
fn limits_validate_with_field_names() {
    let mut issues: Vec<Issue> = Vec::new();
    ActuatorLimits {
        stroke_mm: 600.0,
        home_mm: 700.0,
        max_velocity_mps: 0.0,
        max_acceleration_mps2: f64::NAN,
    }
    .validate("rig.actuator", &mut issues);
    let fields: Vec<&str> = issues.iter().map(|i| i.field.as_str()).collect();
    assert_eq!(
        fields,
        [
            "rig.actuator.max_velocity_mps",
            "rig.actuator.max_acceleration_mps2",
            "rig.actuator.home_mm"
        ]
    );
    assert!(
        issues[2].message.contains("700 is not within the stroke"),
        "{:?}",
        issues[2]
    );
    let mut none = Vec::new();
    mid_stroke().validate("", &mut none);
    assert!(none.is_empty());
}
