//! Broken rig configs (fixtures under tests/fixtures/) give the exact `file:line:col: field:
//! message` lines, all of them.

use std::path::Path;

use rig_core::config::{ConfigError, Rig, RigConfig, from_toml_str, load_toml};

fn problems(name: &str) -> Vec<String> {
    let path = format!("tests/fixtures/{name}");
    match Rig::load(Path::new(&path)) {
        Ok(_) => panic!("{path} loaded without error"),
        Err(e) => e.to_string().lines().map(str::to_string).collect(),
    }
}

#[test]
fn the_valid_fixture_loads() {
    Rig::load(Path::new("tests/fixtures/valid.toml")).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn every_validation_issue_is_reported_at_its_key() {
    assert_eq!(
        problems("invalid_values.toml"),
        [
            "tests/fixtures/invalid_values.toml:17:1: nodes.daq: node id 2 is also used by nodes.actuator",
            "tests/fixtures/invalid_values.toml:38:1: actuator.command_watchdog_ms: 1 ms must exceed two control periods (2 ms at 1000 Hz)",
            "tests/fixtures/invalid_values.toml:50:1: test_protocol.repeats: 0 repeats: must be 1 to 999",
            "tests/fixtures/invalid_values.toml:93:1: sensors[1].detectors[0].above: threshold 35 m/s^2 is outside the plausible range -29.4 to 29.4",
            "tests/fixtures/invalid_values.toml:110:1: sensors[2].plausible_range: min 310 > max -310",
        ]
    );
}

#[test]
fn an_unknown_field_is_reported_where_it_is_written() {
    assert_eq!(
        problems("unknown_field.toml"),
        [
            "tests/fixtures/unknown_field.toml:31:1: actuator.stroke_m: unknown field `stroke_m`, expected one of \
          `stroke_mm`, `travel_mm`, `home_position_mm`, `max_velocity_mps`, `max_acceleration_mps2`, \
          `ramp_velocity_mps`, `following_error_limit_mm`, `command_watchdog_ms`, `enable_timeout_ms`"
        ]
    );
}

#[test]
fn a_wrong_type_is_reported_at_the_value() {
    assert_eq!(
        problems("wrong_type.toml"),
        [
            "tests/fixtures/wrong_type.toml:12:15: can.bitrate_bps: invalid type: string \"fast\", expected u32"
        ]
    );
}

#[test]
fn a_missing_field_is_reported_at_its_parent_table() {
    assert_eq!(
        problems("missing_field.toml"),
        [
            "tests/fixtures/missing_field.toml:30:1: actuator.home_position_mm: missing field `home_position_mm`"
        ]
    );
}

#[test]
fn every_syntax_error_is_reported() {
    assert_eq!(
        problems("syntax.toml"),
        [
            "tests/fixtures/syntax.toml:15:8: nodes.rigd: extra `=`, expected nothing",
            "tests/fixtures/syntax.toml:15:10: nodes.rigd: unexpected key or value, expected newline, `#`",
            "tests/fixtures/syntax.toml:50:11: test_protocol.repeats: string values must be quoted, expected literal string",
        ]
    );
}

#[test]
fn a_missing_or_broken_dbc_is_an_issue_at_dbc() {
    assert_eq!(
        problems("missing_dbc.toml"),
        [
            "tests/fixtures/missing_dbc.toml:8:1: dbc: tests/fixtures/no-such.dbc: cannot read the DBC: No such file or directory (os error 2)"
        ]
    );
    let broken = problems("broken_dbc.toml");
    assert_eq!(broken.len(), 1);
    assert!(
        broken[0].starts_with(
            "tests/fixtures/broken_dbc.toml:8:1: dbc: tests/fixtures/broken.dbc: DBC syntax error at line 36, column 1: expected "
        ),
        "{}",
        broken[0]
    );
}

#[test]
fn references_into_the_dbc_are_checked() {
    assert_eq!(
        problems("dbc_mismatch.toml"),
        [
            "tests/fixtures/dbc_mismatch.toml:16:1: nodes.actuator: node 5 has no heartbeat message (id 0x705) in tests/fixtures/../../../rig-configs/3wpg-3000.dbc",
            "tests/fixtures/dbc_mismatch.toml:32:1: actuator.travel_mm: -290 to 310 mm is beyond ActuatorCmd.PositionSetpoint's range -300 to 300 mm",
            "tests/fixtures/dbc_mismatch.toml:88:1: sensors[1].unit: \"g\" differs from the DBC's \"m/s^2\" for DaqSampleA.BodyAcceleration",
            "tests/fixtures/dbc_mismatch.toml:135:1: sensors[3].signal: DaqSampleB carries no sensor signal TyreDeflection (SuspensionDeflection, TireDeflection)",
        ]
    );
}

#[test]
fn an_unreadable_file_names_itself() {
    let err = Rig::load(Path::new("tests/fixtures/none.toml")).unwrap_err();
    assert!(matches!(err, ConfigError::Read { .. }));
    assert!(
        err.to_string()
            .starts_with("tests/fixtures/none.toml: cannot read: "),
        "{err}"
    );
}

#[test]
fn the_generic_loader_validates_without_the_dbc() {
    // load_toml runs RigConfig's own checks; the DBC cross-checks need Rig::load.
    let config: RigConfig = load_toml(Path::new("tests/fixtures/dbc_mismatch.toml")).unwrap();
    assert_eq!(config.nodes.actuator, 5);
    let err = load_toml::<RigConfig>(Path::new("tests/fixtures/invalid_values.toml")).unwrap_err();
    assert_eq!(err.problems().len(), 5);
}

/// The doc example of the brief: a small config type of another engineer, loaded generically.
#[test]
fn another_config_type_gets_the_same_reporting() {
    use rig_core::config::{Issue, Range, Validate, join_path};
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Variant {
        name: String,
        range_mm: Range,
    }
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Plan {
        variants: Vec<Variant>,
    }
    impl Validate for Plan {
        fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
            for (i, v) in self.variants.iter().enumerate() {
                let p = format!("{}[{i}]", join_path(path, "variants"));
                v.range_mm.validate(&join_path(&p, "range_mm"), issues);
                if v.name.is_empty() {
                    issues.push(Issue::new(join_path(&p, "name"), "must not be empty"));
                }
            }
        }
    }
    let text = "[[variants]]\nname = \"a\"\nrange_mm = { min = 1.0, max = 2.0 }\n\n[[variants]]\nname = \"\"\nrange_mm = { min = 5, max = -5 }\n";
    let err = from_toml_str::<Plan>("plan.toml", text).err().unwrap();
    assert_eq!(
        err.to_string(),
        "plan.toml:6:1: variants[1].name: must not be empty\nplan.toml:7:1: variants[1].range_mm: min 5 > max -5"
    );
}

#[test]
fn a_sensor_unit_of_another_quantity_is_refused_at_its_key() {
    // Line 61 is the sprung-displacement sensor's `unit = "mm"`.
    let text = std::fs::read_to_string("tests/fixtures/valid.toml").unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[60], "unit = \"mm\"");
    lines[60] = "unit = \"g\"";
    let err = from_toml_str::<RigConfig>("units.toml", &lines.join("\n")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "units.toml:61:1: sensors[0].unit: `g` is not a unit a sprung-displacement sensor reports \
         in (m, mm, um)"
    );
}
