//! The rig config's optional `[oil_temperature]` table: the bench's loads and agrees with its
//! DBC; a config without it (an older one, a bench without the sensor) loads and neither sends
//! nor expects the message; every bad value is refused at its key with its bound.

use std::path::Path;

use rig_core::config::*;

const BENCH: &str = "../rig-configs/3wpg-3000.toml";

fn bench_text() -> String {
    std::fs::read_to_string(BENCH).unwrap()
}

/// The bench config with its `[oil_temperature]` table and detectors cut off (they are last).
fn without_table(text: &str) -> String {
    let start = text.find("\n[oil_temperature]").unwrap();
    // Keep the comment block above the table: it is only comments.
    text[..start].to_string() + "\n"
}

fn load(text: &str) -> Result<Rig, String> {
    Rig::from_str("rig.toml", text, Path::new("../rig-configs")).map_err(|e| e.to_string())
}

#[test]
fn the_bench_has_an_oil_sensor_with_three_tiers() {
    let rig = load(&bench_text()).unwrap();
    let oil = rig.config.oil_temperature.as_ref().unwrap();
    assert_eq!((oil.period_ms, oil.timeout_ms), (100, 1000));
    let tiers: Vec<_> = oil
        .detectors
        .iter()
        .map(|d| (d.above.unwrap(), d.action))
        .collect();
    assert_eq!(
        tiers,
        [
            (60.0, Action::Indicate),
            (80.0, Action::StopRun),
            (100.0, Action::EStop)
        ]
    );
    let load = bus_load(&rig.config, &rig.protocol);
    let i = rig.protocol.message_index(0x281, false).unwrap();
    assert_eq!(load.messages[i].rate_hz, Some(10.0));
}

#[test]
fn a_config_without_the_table_loads_and_sends_no_oil_message() {
    let rig = load(&without_table(&bench_text())).unwrap();
    assert_eq!(rig.config.oil_temperature, None);
    // The DBC still has the message, cyclic at 100 ms: nobody sends it, and that is no mismatch.
    assert_eq!(
        cycle_time_mismatches(&rig.config, &rig.protocol),
        Vec::<String>::new()
    );
    let load = bus_load(&rig.config, &rig.protocol);
    let i = rig.protocol.message_index(0x281, false).unwrap();
    assert_eq!(load.messages[i].rate_hz, None);
}

#[test]
fn a_period_that_differs_from_the_dbc_is_a_cycle_time_mismatch() {
    let text = bench_text().replace("period_ms = 100 #", "period_ms = 200 #");
    let rig = load(&text).unwrap();
    assert_eq!(
        cycle_time_mismatches(&rig.config, &rig.protocol),
        [
            "DaqOilTemperature: GenMsgCycleTime is 100 ms but oil_temperature.period_ms = 200 gives \
          200 ms"
        ]
    );
}

#[test]
fn bad_values_are_refused_at_their_keys_with_their_bounds() {
    let cases = [
        (
            "period_ms = 100 #",
            "period_ms = 5 #",
            "oil_temperature.period_ms: 5 ms: must be 10 to 10000 ms",
        ),
        (
            "timeout_ms = 1000 #",
            "timeout_ms = 100 #",
            "oil_temperature.timeout_ms: 100 ms must exceed period_ms (100 ms)",
        ),
        (
            "timeout_ms = 1000 #",
            "timeout_ms = 700000 #",
            "oil_temperature.timeout_ms: 700000 ms: must be 1 to 600000 ms",
        ),
        (
            "plausible_range_c = { min = -30.0, max = 150.0 }",
            "plausible_range_c = { min = -30.0, max = 400.0 }",
            "oil_temperature.plausible_range_c.max: 400 C: must be -60 to 250 C",
        ),
        (
            "plausible_range_c = { min = -30.0, max = 150.0 }",
            "plausible_range_c = { min = -30.0, max = 90.0 }",
            "oil_temperature.detectors[2].above: threshold 100 degC is outside the plausible range -30 to 90",
        ),
        (
            "name = \"oil-hot\"",
            "name = \"oil-warm\"",
            "oil_temperature.detectors[1].name: detector name oil-warm is used twice",
        ),
    ];
    for (from, to, error) in cases {
        let text = bench_text();
        assert!(text.contains(from), "{from}");
        let e = load(&text.replacen(from, to, 1)).unwrap_err();
        assert!(e.contains(error), "{to}: {e}");
    }
}

#[test]
fn a_table_without_the_dbc_message_is_refused() {
    let dir = std::env::temp_dir().join(format!("rigd-config-oil-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dbc = std::fs::read_to_string("../rig-configs/3wpg-3000.dbc").unwrap();
    let without: Vec<&str> = dbc
        .lines()
        .filter(|l| !l.contains(" 641 ") && !l.contains("SG_ OilTemperature"))
        .collect();
    std::fs::write(dir.join("3wpg-3000.dbc"), without.join("\n")).unwrap();
    let e = Rig::from_str("rig.toml", &bench_text(), &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("oil_temperature: the bench has an oil-temperature sensor, but ",)
            && e.contains("has no DaqOilTemperature message"),
        "{e}"
    );
    // Without the table, that DBC is fine.
    Rig::from_str("rig.toml", &without_table(&bench_text()), &dir).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}
