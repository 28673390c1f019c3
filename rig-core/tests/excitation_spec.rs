//! Excitations declared in TOML: parsing with defaults, unknown keys refused, validation with
//! field paths, and the build step.

use rig_core::config::{Issue, Validate};
use rig_core::excitation::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, Deserialize)]
struct Plan {
    excitations: BTreeMap<String, ExcitationSpec>,
}

const PLAN: &str = r#"
# Quoted: a bare key with a dot would be a nested table (step-0 -> 05m).
[excitations."step-0.05m"]
kind = "step"
height_m = 0.05

[excitations.road-class-d]
kind = "road"
class = "D"
speed_mps = 3.0
seed = 11
fade_in_s = 0.5
fade_out_s = 0.5

[excitations.sine-3hz]
kind = "sine"
amplitude_m = 0.05
frequency_hz = 3
fade_in_s = 1.0
fade_out_s = 1.0

[excitations.sweep]
kind = "sweep"
amplitude_m = 0.005
start_frequency_hz = 0.5
end_frequency_hz = 25.0
duration_s = 60.0
law = "log"
"#;

fn ctx() -> BuildContext {
    BuildContext {
        seed: 1,
        rate_hz: 1000.0,
        base_dir: PathBuf::from("."),
    }
}

fn issues_of(spec: &ExcitationSpec, path: &str) -> Vec<Issue> {
    let mut issues = Vec::new();
    spec.validate(path, &mut issues);
    issues
}

#[test]
fn a_plan_s_excitations_parse_with_their_defaults_and_build() {
    let plan: Plan = toml::from_str(PLAN).unwrap();
    let step = &plan.excitations["step-0.05m"];
    assert_eq!(step, &ExcitationSpec::Step(StepSpec::new(0.05)));
    let ExcitationSpec::Road(road) = &plan.excitations["road-class-d"] else {
        panic!("not a road");
    };
    assert_eq!(road.class, RoadClass::D);
    assert_eq!(road.duration_s, 10.0);
    assert_eq!(
        (road.band_min_cycles_per_m, road.band_max_cycles_per_m),
        (0.011, 2.83)
    );
    assert_eq!(road.method, RoadMethod::Harmonic);
    let ExcitationSpec::Sweep(sweep) = &plan.excitations["sweep"] else {
        panic!("not a sweep");
    };
    assert_eq!(sweep.law, SweepLaw::Logarithmic);
    for (name, spec) in &plan.excitations {
        assert!(issues_of(spec, name).is_empty(), "{name}");
        let built = spec.build(&ctx()).unwrap();
        assert!(built.duration_s() > 0.0, "{name}");
    }
    let road = plan.excitations["road-class-d"].build(&ctx()).unwrap();
    assert_eq!(road.seed(), Some(11));
    assert_eq!(road.fade().fade_in_s, 0.5);
    assert_eq!(
        plan.excitations["step-0.05m"].build(&ctx()).unwrap().seed(),
        None
    );
}

#[test]
fn specs_round_trip_through_toml() {
    let plan: Plan = toml::from_str(PLAN).unwrap();
    for spec in plan.excitations.values() {
        let text = toml::to_string(spec).unwrap();
        let back: ExcitationSpec = toml::from_str(&text).unwrap();
        assert_eq!(&back, spec, "{text}");
        assert!(
            text.contains(&format!("kind = \"{}\"", spec.kind())),
            "{text}"
        );
    }
}

#[test]
fn unknown_keys_wrong_kinds_and_missing_keys_are_refused_by_name() {
    let err = |text: &str| {
        toml::from_str::<ExcitationSpec>(text)
            .unwrap_err()
            .to_string()
    };
    let e = err("kind = \"step\"\nheigth_m = 0.05");
    assert!(e.contains("unknown field `heigth_m`"), "{e}");
    let e = err("kind = \"road\"\nclass = \"D\"\nspeed = 3.0");
    assert!(e.contains("unknown field `speed`"), "{e}");
    let e = err("kind = \"road\"\nclass = \"D\"");
    assert!(e.contains("missing field `speed_mps`"), "{e}");
    let e = err("kind = \"road\"\nclass = \"Z\"\nspeed_mps = 3.0");
    assert!(e.contains("unknown variant `Z`"), "{e}");
    let e = err("kind = \"ramp\"\nheight_m = 0.05");
    assert!(e.contains("unknown variant `ramp`"), "{e}");
    let e = err(
        "kind = \"sweep\"\namplitude_m = 0.01\nstart_frequency_hz = 1\nend_frequency_hz = 2\nduration_s = 5\nlaw = \"cubic\"",
    );
    assert!(e.contains("unknown variant `cubic`"), "{e}");
}

#[test]
fn validation_reports_every_problem_with_its_field_path() {
    let spec: ExcitationSpec = toml::from_str(
        r#"kind = "step"
           height_m = nan
           start_s = -1.0
           rise_time_s = 0.0
           duration_s = 10.0"#,
    )
    .unwrap();
    let issues = issues_of(&spec, "excitations.bad-step");
    let fields: Vec<&str> = issues.iter().map(|i| i.field.as_str()).collect();
    assert_eq!(
        fields,
        [
            "excitations.bad-step.height_m",
            "excitations.bad-step.start_s",
            "excitations.bad-step.rise_time_s"
        ]
    );
    assert_eq!(issues[0].message, "must be a finite number, got NaN");
    assert_eq!(issues[1].message, "must not be negative, got -1");

    let mut road = RoadSpec::new(RoadClass::D, 3.0, 10.0);
    road.band_min_cycles_per_m = 3.0;
    road.fade_in_s = 6.0;
    road.fade_out_s = 6.0;
    let issues = issues_of(&ExcitationSpec::Road(road), "r");
    assert_eq!(issues.len(), 2, "{issues:?}");
    assert_eq!(issues[0].field, "r.band_max_cycles_per_m");
    assert_eq!(
        issues[0].message,
        "2.83 must be above band_min_cycles_per_m (3)"
    );
    assert_eq!(issues[1].field, "r.fade_out_s");
    assert!(
        issues[1].message.contains("the fades would overlap"),
        "{:?}",
        issues[1]
    );

    let mut step = StepSpec::new(0.05);
    step.start_s = 9.99;
    let issues = issues_of(&ExcitationSpec::Step(step), "");
    assert_eq!(issues[0].field, "duration_s");
    assert!(
        issues[0].message.contains("ends before the rise does"),
        "{:?}",
        issues[0]
    );

    // An absurdly long road is refused before anything is allocated: by its duration, or
    // within it by its length (540 km at 300 m/s).
    let road = RoadSpec::new(RoadClass::D, 30.0, 1e6);
    let issues = issues_of(&ExcitationSpec::Road(road), "");
    assert_eq!(
        issues[0].message, "1000000 s: must be above 0 s, at most 1800 s",
        "{issues:?}"
    );
    let road = RoadSpec::new(RoadClass::D, 300.0, 1800.0);
    let issues = issues_of(&ExcitationSpec::Road(road), "");
    assert!(issues[0].message.contains("synthesis grid"), "{issues:?}");
}

#[test]
fn build_refuses_invalid_specs_and_content_above_the_control_nyquist() {
    let mut sine = SineSpec::new(0.05, 3.0);
    sine.duration_s = -1.0;
    let err = ExcitationSpec::Sine(sine).build(&ctx()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid excitation: duration_s: -1 s: must be above 0 s, at most 1800 s"
    );

    let err = ExcitationSpec::Sine(SineSpec::new(0.001, 600.0))
        .build(&ctx())
        .unwrap_err();
    assert!(matches!(err, ExcitationError::AboveNyquist { .. }));
    assert!(
        err.to_string()
            .starts_with("the sine reaches 600.0 Hz, at or above 500.0 Hz"),
        "{err}"
    );

    // 2.83 cycles/m at 200 m/s is 566 Hz.
    let road = RoadSpec::new(RoadClass::A, 200.0, 1.0);
    let err = ExcitationSpec::Road(road).build(&ctx()).unwrap_err();
    assert!(
        err.to_string()
            .contains("the road (2.83 cycles/m at 200 m/s) reaches 566.0 Hz"),
        "{err}"
    );

    let bad_rate = BuildContext {
        rate_hz: 0.0,
        ..ctx()
    };
    let err = ExcitationSpec::Step(StepSpec::new(0.05))
        .build(&bad_rate)
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "control rate 0 Hz: must be a positive number"
    );
}

#[test]
fn a_road_without_its_own_seed_takes_the_context_s() {
    let spec = ExcitationSpec::Road(RoadSpec::new(RoadClass::D, 3.0, 10.0));
    let a = spec.build(&BuildContext { seed: 7, ..ctx() }).unwrap();
    let b = spec.build(&BuildContext { seed: 8, ..ctx() }).unwrap();
    assert_eq!((a.seed(), b.seed()), (Some(7), Some(8)));
    assert_ne!(a.displacement_m(5.0), b.displacement_m(5.0));
}
