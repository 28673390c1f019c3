//! `sim_rig::bench::spawn` refuses what it cannot emulate, with an error naming the problem.

mod nodes_support;

use std::sync::Arc;

use nodes_support::{original, rig};
use rig_core::can::VirtualBus;
use sim_rig::bench::{self, BenchError, BenchOptions, ServoParams};
use sim_rig::model::{Form, SuspensionParams, params::PrechargeMode};

fn try_spawn(
    config: rig_core::config::RigConfig,
    suspension: SuspensionParams,
    options: BenchOptions,
) -> Result<bench::BenchHandle, BenchError> {
    let rig = rig();
    let vbus = VirtualBus::new(Default::default());
    bench::spawn(
        vbus.connect("bench").unwrap(),
        &config,
        Arc::new(rig.protocol.clone()),
        suspension,
        options,
    )
}

#[tokio::test]
async fn refusals_name_the_problem() {
    let good = rig().config;

    let mut soft_tire = original();
    soft_tire.tire.stiffness_n_per_m = 600_000.0;
    let e = try_spawn(good.clone(), soft_tire, BenchOptions::default()).unwrap_err();
    assert!(matches!(e, BenchError::TireMismatch { .. }), "{e}");
    assert!(e.to_string().contains("600000 N/m"), "{e}");

    // The paper's 12 MPa as given cannot rest in the physical form (docs/model.md, decision 10).
    let mut as_given = original();
    as_given.gas.precharge_mode = PrechargeMode::AsGiven;
    let e = try_spawn(good.clone(), as_given.clone(), BenchOptions::default()).unwrap_err();
    assert!(matches!(e, BenchError::Model(_)), "{e}");
    // The paper form has no rest state to find: it runs.
    let paper = BenchOptions {
        form: Form::Paper,
        ..BenchOptions::default()
    };
    try_spawn(good.clone(), as_given, paper)
        .unwrap()
        .shutdown()
        .await;

    let mut fast_control = good.clone();
    fast_control.timing.control_rate_hz = 2000.0;
    let e = try_spawn(fast_control, original(), BenchOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("timing.control_rate_hz = 2000"),
        "{e}"
    );

    let bad_servo = BenchOptions {
        servo: ServoParams {
            natural_frequency_hz: -1.0,
            ..ServoParams::default()
        },
        ..BenchOptions::default()
    };
    let e = try_spawn(good.clone(), original(), bad_servo).unwrap_err();
    assert!(e.to_string().contains("natural_frequency_hz"), "{e}");

    let mut no_node = good;
    no_node.nodes.daq = 9;
    let e = try_spawn(no_node, original(), BenchOptions::default()).unwrap_err();
    assert!(e.to_string().contains("heartbeat 0x709"), "{e}");
}
