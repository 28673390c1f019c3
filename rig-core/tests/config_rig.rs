//! The bench's rig config: it loads with its DBC, its bus load is what the rates imply, and the
//! DBC's cycle-time attributes are its rates.

use std::path::Path;

use rig_core::config::*;

#[test]
fn the_bench_config_loads_with_its_dbc() {
    let rig =
        Rig::load(Path::new("../rig-configs/3wpg-3000.toml")).unwrap_or_else(|e| panic!("{e}"));
    let c = &rig.config;
    assert_eq!(c.name, "3wpg-3000");
    assert_eq!(c.can.bitrate_bps, 1_000_000);
    assert_eq!(c.tire.stiffness_n_per_m, 650_000.0);
    assert_eq!(c.sensors.len(), 4);
    assert_eq!(rig.dbc_path, Path::new("../rig-configs/3wpg-3000.dbc"));
    for s in &c.sensors {
        assert!(
            rig.protocol.daq_channel(&s.message, &s.signal).is_some(),
            "{}",
            s.name
        );
    }
}

#[test]
fn bus_load_of_the_bench_is_the_sum_of_worst_case_frames() {
    let rig = Rig::load(Path::new("../rig-configs/3wpg-3000.toml")).unwrap();
    let load = bus_load(&rig.config, &rig.protocol);
    // Worst-case frame bits (34 + 8n stuffed region, + floor((34 + 8n - 1) / 4) stuff bits, + 13):
    // cmd 5 B = 105, status 6 B = 115, two 8 B DAQ frames = 135 each, at 1 kHz;
    // DaqStatus and DaqOilTemperature 3 B = 85 at 10 Hz; three 1 B heartbeats = 65 at 10 Hz;
    // EStop is an event.
    let expected = 1000.0 * (105.0 + 115.0 + 2.0 * 135.0) + 2.0 * 10.0 * 85.0 + 3.0 * 10.0 * 65.0;
    assert_eq!(load.total_bits_per_s, expected);
    assert!((load.fraction() - 0.49365).abs() < 1e-12);
    assert!(load.is_acceptable());
    let estop = rig.protocol.message_index(1, false).unwrap();
    assert_eq!(load.messages[estop].rate_hz, None);
}

#[test]
fn doubling_the_rates_goes_over_the_limit() {
    let mut rig = Rig::load(Path::new("../rig-configs/3wpg-3000.toml")).unwrap();
    rig.config.timing.control_rate_hz = 2000.0;
    rig.config.timing.sample_rate_hz = 2000.0;
    let load = bus_load(&rig.config, &rig.protocol);
    assert!(load.fraction() > MAX_BUS_LOAD, "{}", load.fraction());
    assert!(!load.is_acceptable());
}

#[test]
fn the_dbc_cycle_times_are_the_config_rates() {
    let rig = Rig::load(Path::new("../rig-configs/3wpg-3000.toml")).unwrap();
    assert_eq!(
        cycle_time_mismatches(&rig.config, &rig.protocol),
        Vec::<String>::new()
    );
    let cmd = &rig.protocol.messages()[rig.protocol.message_index(0x100, false).unwrap()];
    assert_eq!(cmd.cycle_time_ms, Some(1));
    assert_eq!(cmd.send_type.as_deref(), Some(CYCLIC));
    let estop = &rig.protocol.messages()[rig.protocol.message_index(1, false).unwrap()];
    assert_eq!(estop.cycle_time_ms, None);
    assert_eq!(estop.send_type.as_deref(), Some("Spontaneous"));
}

#[test]
fn a_rate_the_dbc_does_not_give_is_named() {
    let mut rig = Rig::load(Path::new("../rig-configs/3wpg-3000.toml")).unwrap();
    rig.config.timing.control_rate_hz = 2000.0;
    rig.config.timing.heartbeat_period_ms = 50;
    let problems = cycle_time_mismatches(&rig.config, &rig.protocol);
    assert_eq!(
        problems,
        [
            "ActuatorCmd: GenMsgCycleTime is 1 ms but timing.control_rate_hz = 2000 gives 0.5 ms",
            "ActuatorStatus: GenMsgCycleTime is 1 ms but timing.control_rate_hz = 2000 gives 0.5 ms",
            "RigdHeartbeat: GenMsgCycleTime is 100 ms but timing.heartbeat_period_ms = 50 gives 50 ms",
            "ActuatorHeartbeat: GenMsgCycleTime is 100 ms but timing.heartbeat_period_ms = 50 gives 50 ms",
            "DaqHeartbeat: GenMsgCycleTime is 100 ms but timing.heartbeat_period_ms = 50 gives 50 ms",
        ]
    );
}
